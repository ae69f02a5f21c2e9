//! The pages of the jobs: `run`, `compare`, `suite`, `robust`, `tune` (`bound`'s is in
//! [`super::bound`]). Each reads back the
//! tables its job wrote (so the page's numbers are the CSV's), inlines the figures the job
//! wrote and adds the in-memory ones ([`super::figures`]).

use std::path::{Path, PathBuf};

use crate::compare::Entry;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::floor_spectrum::{default_floor_spectra, write_csv, FloorSpectra};

use super::figures::{
    current_envelope_figure, display_label, floor_spectra_figure, strong_motion_figure,
};
use super::{write_report, Block, Figure, Page, Provenance, Section, Table, FILE_NAME};

/// Figure captions of the files the jobs write, by file name (prefix for per-case files).
fn caption_of(file: &str) -> String {
    let known = [
        ("acceleration", "Absolute floor acceleration over the whole record (m/s²)."),
        ("displacement", "Floor displacement relative to the ground over the whole record (mm)."),
        ("drift", "Relative displacement between floors over the whole record (mm)."),
        ("transmissibility", "Acceleration transmissibility per floor, log-band smoothed."),
        ("force", "Desired and produced isolator force, their difference, and the coil current over the whole record."),
        ("heatmap_j1", "J1 (peak floor acceleration) over the best constant current's, per controller and record."),
        ("heatmap_j2", "J2 (RMS floor acceleration) over the best constant current's, per controller and record."),
        ("pga_", "Peak floor acceleration against the target PGA, every configuration."),
        ("box_", "Distribution over the perturbed runs."),
        ("peak_accel_", "Peak floor acceleration of the perturbed runs."),
    ];
    known
        .iter()
        .find(|(k, _)| file.starts_with(k))
        .map_or_else(|| file.to_string(), |(_, c)| format!("{c} ({file})"))
}

/// The inline figures of the SVG files a job wrote into `dir` (in the order given).
pub fn file_figures(dir: &Path, files: &[String]) -> Result<Vec<Block>> {
    files
        .iter()
        .filter(|f| f.ends_with(".svg"))
        .map(|f| Figure::from_svg_file(&dir.join(f), &caption_of(f)).map(Block::Figure))
        .collect()
}

/// The `Figures` section of a batch job: the SVG files it wrote, or a line saying there are
/// none.
fn figures_section(dir: &Path, figure_files: &[String]) -> Result<Section> {
    let mut figs = file_figures(dir, figure_files)?;
    if figs.is_empty() {
        figs.push(Block::Text("No figures (run with --no-plots).".into()));
    }
    Ok(Section::new("Figures", figs))
}

/// The `Summary` section of a batch job: its `summary.md`, read back.
fn summary_section(dir: &Path) -> Result<Section> {
    let path = dir.join("summary.md");
    let md = std::fs::read_to_string(&path).map_err(|e| Error::read(&path, e))?;
    Ok(Section::new("Summary", vec![Block::Markdown(md)]))
}

/// A CSV file the job wrote, folded: `<file>: <rows> runs`, open when asked.
fn folded_csv(dir: &Path, file: &str, rows: usize, open: bool) -> Result<Block> {
    Ok(Block::Details {
        summary: format!("{file}: {rows} runs"),
        open,
        blocks: vec![Block::Table(Table::from_csv_path(&dir.join(file), file)?)],
    })
}

/// Writes the page as `<dir>/report.html`; returns its path.
pub(super) fn write_page(dir: &Path, page: &Page) -> Result<PathBuf> {
    let path = dir.join(FILE_NAME);
    write_report(&path, page)?;
    Ok(path)
}

/// The warnings of a set of runs: each scenario warning once, then every divergence and every
/// run that left the isolator's envelope.
pub(super) fn run_warnings(entries: &[&Entry]) -> Vec<String> {
    let mut w: Vec<String> = Vec::new();
    for e in entries {
        for s in &e.summary.warnings {
            if !w.contains(s) {
                w.push(s.clone());
            }
        }
    }
    for e in entries {
        let l = display_label(&e.label);
        if let Some(t) = e.summary.diverged_at_s {
            w.push(format!(
                "{l}: DIVERGED at t = {t:.3} s (its peaks cover the run up to then)"
            ));
        }
        if e.summary.left_envelope == Some(true) {
            w.push(format!(
                "{l}: the isolator stroke left its envelope (peak {:.1} mm)",
                e.summary.peak_isolator_stroke_m.unwrap_or(f64::NAN) * 1e3
            ));
        }
    }
    w
}

/// Computes each entry's floor response spectra and writes `<dir>/<label>/floor_spectra.csv`
/// (the run folders `compare` writes); returns them in entry order.
pub fn write_floor_spectra(dir: &Path, entries: &[Entry]) -> Result<Vec<(String, FloorSpectra)>> {
    entries
        .iter()
        .map(|e| {
            let s = default_floor_spectra(&e.output.trace)?;
            let sub = dir.join(&e.label);
            std::fs::create_dir_all(&sub).map_err(|err| Error::write(&sub, err))?;
            write_csv(&sub.join("floor_spectra.csv"), &s)?;
            Ok((e.label.clone(), s))
        })
        .collect()
}

/// A table of each run's peak floor pseudo-acceleration and its period.
pub(super) fn spectra_peaks_table(runs: &[(String, FloorSpectra)]) -> Result<Table> {
    let Some((_, first)) = runs.first() else {
        return Err(Error::Input("floor spectra: no run".into()));
    };
    let n = first.floors_mps2.len();
    let mut csv = String::from("configuration");
    for i in 1..=n {
        csv.push_str(&format!(",floor{i}_peak_psa_mps2,floor{i}_at_period_s"));
    }
    csv.push('\n');
    let peak = |v: &[f64], t: &[f64]| -> (f64, f64) {
        v.iter()
            .zip(t)
            .fold((f64::NAN, f64::NAN), |(m, tm), (x, tt)| {
                if m.is_nan() || *x > m {
                    (*x, *tt)
                } else {
                    (m, tm)
                }
            })
    };
    for (label, s) in runs {
        csv.push_str(label);
        for f in &s.floors_mps2 {
            let (m, t) = peak(f, &s.periods_s);
            csv.push_str(&format!(",{m:.4},{t:.3}"));
        }
        csv.push('\n');
    }
    Table::from_csv_text(
        &csv,
        "Peak of each floor's response spectrum (m/s²) and the period (s) where it occurs",
        None,
    )
}

/// The `compare` page: `table.csv`, the strong-motion window, the whole-record figures the
/// job wrote (`figure_files`, inlined), the current envelope and the floor response spectra.
/// `chosen` is the variant plotted against the fixed base. Writes `<dir>/report.html`.
#[allow(clippy::too_many_arguments)]
pub fn compare_report(
    dir: &Path,
    cfg: &Config,
    entries: &[Entry],
    chosen: &Entry,
    title: &str,
    figure_files: &[String],
    spectra: &[(String, FloorSpectra)],
) -> Result<PathBuf> {
    let all: Vec<&Entry> = entries.iter().collect();
    let mut page = Page::new(
        &format!("compare: {title}"),
        "compare",
        Provenance::new(cfg, std::slice::from_ref(&cfg.record.name)),
    );
    page.warnings = run_warnings(&all);
    page.sections.push(Section::new(
        "Peak response",
        vec![
            Block::Text(
                "Every variant on the same record: peaks and RMS of the absolute floor \
                 accelerations (m/s²), floor displacements (m), drifts (m), isolator stroke (m), \
                 current (A), force-tracking error (N), and the reductions against the fixed \
                 base (%). Rows in red diverged or left the envelope. The cells are those of \
                 table.csv."
                    .into(),
            ),
            Block::Table(Table::from_csv_path(
                &dir.join("table.csv"),
                &format!("table.csv: {title}"),
            )?),
        ],
    ));
    // The figures' subjects: the fixed base, the passive variants and the chosen one.
    let mut shown: Vec<&Entry> = entries
        .iter()
        .filter(|e| e.label == mre_control::registry::FIXED_BASE || e.label.starts_with("passive"))
        .collect();
    if !shown.iter().any(|e| std::ptr::eq(*e, chosen)) {
        shown.push(chosen);
    }
    let mut figs = Vec::new();
    if let Some(f) = strong_motion_figure(&shown, title)? {
        figs.push(Block::Figure(f));
    }
    page.sections.push(Section::new("Strongest motion", figs));
    let mut whole = file_figures(dir, figure_files)?;
    let isolated: Vec<&Entry> = shown
        .iter()
        .copied()
        .filter(|e| e.label != mre_control::registry::FIXED_BASE)
        .collect();
    if let Some(f) = current_envelope_figure(&isolated)? {
        whole.push(Block::Figure(f));
    }
    if whole.is_empty() {
        whole.push(Block::Text("No figures (run with --no-plots).".into()));
    }
    page.sections.push(Section::new(
        &format!(
            "Whole record: fixed base vs {}",
            display_label(&chosen.label)
        ),
        whole,
    ));
    let sel: Vec<(String, FloorSpectra)> = spectra
        .iter()
        .filter(|(l, _)| shown.iter().any(|e| &e.label == l))
        .cloned()
        .collect();
    let mut spec_blocks = Vec::new();
    if let Some(f) = floor_spectra_figure(&sel, title)? {
        spec_blocks.push(Block::Figure(f));
    }
    if !spectra.is_empty() {
        spec_blocks.push(Block::Table(spectra_peaks_table(spectra)?));
    }
    page.sections
        .push(Section::new("Floor response spectra", spec_blocks));
    page.sections.push(Section::new(
        "Files",
        vec![Block::List(
            entries
                .iter()
                .map(|e| {
                    format!(
                        "{}/: summary.json, timeseries.csv, floor_spectra.csv",
                        e.label
                    )
                })
                .chain(["table.csv, table.md".to_string()])
                .chain(figure_files.iter().cloned())
                .collect(),
        )],
    ));
    write_page(dir, &page)
}

/// The `run` page (short): the summary table, the strong-motion window, the current envelope
/// and the floor response spectra of one run. Writes `<dir>/floor_spectra.csv` and
/// `<dir>/report.html`.
pub fn run_report(dir: &Path, cfg: &Config, entry: &Entry) -> Result<PathBuf> {
    let spectra = default_floor_spectra(&entry.output.trace)?;
    write_csv(&dir.join("floor_spectra.csv"), &spectra)?;
    let title = format!(
        "{} on {} ×{:.2}",
        display_label(&entry.label),
        entry.summary.record,
        entry.summary.scale
    );
    let mut page = Page::new(
        &format!("run: {title}"),
        "run",
        Provenance::new(cfg, std::slice::from_ref(&cfg.record.name)),
    );
    page.warnings = run_warnings(&[entry]);
    page.sections.push(Section::new(
        "Peak response",
        vec![Block::Code(entry.summary.table())],
    ));
    let mut figs = Vec::new();
    if let Some(f) = strong_motion_figure(&[entry], &title)? {
        figs.push(Block::Figure(f));
    }
    if let Some(f) = current_envelope_figure(&[entry])? {
        figs.push(Block::Figure(f));
    }
    let runs = vec![(entry.label.clone(), spectra)];
    if let Some(f) = floor_spectra_figure(&runs, &title)? {
        figs.push(Block::Figure(f));
    }
    figs.push(Block::Table(spectra_peaks_table(&runs)?));
    page.sections.push(Section::new("Figures", figs));
    write_page(dir, &page)
}

/// The `suite` page: `summary.md`, the figures the job wrote, and `suite.csv` (folded).
pub fn suite_report(
    dir: &Path,
    cfg: &Config,
    res: &crate::suite::SuiteResult,
    records: &[String],
    figure_files: &[String],
) -> Result<PathBuf> {
    let mut page = Page::new(
        &format!("suite: {} records", records.len()),
        "suite",
        Provenance::new(cfg, records),
    );
    for r in &res.rows {
        if let Some(t) = r.diverged_at_s {
            page.warnings.push(format!(
                "{} on {} at {} g: DIVERGED at t = {t:.3} s",
                display_label(&r.configuration),
                r.record,
                r.level_g
            ));
        }
    }
    page.sections.push(summary_section(dir)?);
    page.sections.push(figures_section(dir, figure_files)?);
    page.sections.push(Section::new(
        "Every run (suite.csv)",
        vec![folded_csv(
            dir,
            "suite.csv",
            res.rows.len(),
            res.rows.len() <= 60,
        )?],
    ));
    write_page(dir, &page)
}

/// Rows of `robust.csv` up to which the page holds the whole table.
pub const ROBUST_TABLE_MAX_ROWS: usize = 2000;

/// The `robust` page: `summary.md`, the figures the job wrote, and `robust.csv` (folded,
/// when it has at most [`ROBUST_TABLE_MAX_ROWS`] rows).
pub fn robust_report(
    dir: &Path,
    cfg: &Config,
    res: &crate::robust::RobustResult,
    records: &[String],
    figure_files: &[String],
) -> Result<PathBuf> {
    let mut page = Page::new(
        &format!("robust: {} runs", res.rows.len()),
        "robust",
        Provenance::new(cfg, records),
    );
    let diverged = res
        .rows
        .iter()
        .filter(|r| r.diverged_at_s.is_some())
        .count();
    if diverged > 0 {
        let mut per: Vec<(String, usize)> = Vec::new();
        for r in res.rows.iter().filter(|r| r.diverged_at_s.is_some()) {
            match per.iter_mut().find(|(c, _)| *c == r.configuration) {
                Some(p) => p.1 += 1,
                None => per.push((r.configuration.clone(), 1)),
            }
        }
        for (c, k) in per {
            page.warnings
                .push(format!("{c}: {k} perturbed runs DIVERGED"));
        }
    }
    page.sections.push(summary_section(dir)?);
    page.sections.push(figures_section(dir, figure_files)?);
    let table = if res.rows.len() <= ROBUST_TABLE_MAX_ROWS {
        folded_csv(dir, "robust.csv", res.rows.len(), false)?
    } else {
        Block::Text(format!(
            "robust.csv has {} rows (more than {ROBUST_TABLE_MAX_ROWS}); it is not copied into \
             the page.",
            res.rows.len()
        ))
    };
    page.sections
        .push(Section::new("Every run (robust.csv)", vec![table]));
    write_page(dir, &page)
}

/// The `tune` page: the candidates' table (`tune.md`) and the chosen settings (`tuned.toml`).
pub fn tune_report(
    dir: &Path,
    cfg: &Config,
    spec: &crate::tune::TuneSpec,
    res: &crate::tune::TuneResult,
    tune_md: &str,
    tuned_toml: &str,
) -> Result<PathBuf> {
    let mut page = Page::new(
        &format!("tune: {}", spec.controller),
        "tune",
        Provenance::new(cfg, &spec.records),
    );
    for c in res.candidates.iter().filter(|c| c.diverged > 0) {
        let s: Vec<String> = c
            .settings
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        page.warnings.push(format!(
            "candidate {}: {} runs DIVERGED",
            s.join(", "),
            c.diverged
        ));
    }
    let x: Vec<f64> = (1..=res.candidates.len()).map(|k| k as f64).collect();
    let score: Vec<f64> = res.candidates.iter().map(|c| c.score).collect();
    let worst: Vec<f64> = res.candidates.iter().map(|c| c.worst).collect();
    let mut blocks = vec![Block::Markdown(tune_md.into())];
    if !x.is_empty() {
        let panel = crate::plots::Panel {
            title: format!(
                "{}: candidates in grid order (chosen: {})",
                spec.controller,
                res.best + 1
            ),
            x_label: "candidate (grid order)".into(),
            y_label: format!("{} / best constant current's (–)", spec.objective.label()),
            series: vec![
                crate::plots::Series {
                    label: "median over the cases",
                    x: &x,
                    y: &score,
                },
                crate::plots::Series {
                    label: "worst case",
                    x: &x,
                    y: &worst,
                },
            ],
            log_x: false,
            log_y: false,
        };
        blocks.push(Block::Figure(Figure::from_panels(
            "candidates",
            &format!("Tuning {} on the tuning records", spec.controller),
            "Each candidate's objective over the best constant current's; below 1 beats it.",
            &[panel],
            1,
        )?));
    }
    page.sections.push(Section::new("Candidates", blocks));
    page.sections.push(Section::new(
        "Chosen settings (tuned.toml)",
        vec![Block::Code(tuned_toml.into())],
    ));
    write_page(dir, &page)
}
