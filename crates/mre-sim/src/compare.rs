//! `compare`: the article's experiment — fixed base against the isolator under every
//! controller, on one record — with the peak-response table (article, Table 2 layout).

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::config::Config;
use crate::report::Summary;
use crate::scenario::{write_run, Scenario, FLOORS};
use crate::sim::RunOutput;

/// One column of the comparison: a label, the controller it runs, and a tweak of the config.
pub struct Variant {
    /// Label in the table and folder name.
    pub label: String,
    /// Controller name (or `fixed-base`).
    pub controller: String,
    /// Change to the configuration for this variant.
    pub tweak: Box<dyn Fn(&mut Config) + Send + Sync>,
}

impl Variant {
    /// A variant running a controller with the configuration as it is.
    pub fn plain(name: &str) -> Self {
        Self {
            label: name.into(),
            controller: name.into(),
            tweak: Box::new(|_| {}),
        }
    }
}

/// One finished variant.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Label of the variant.
    pub label: String,
    /// Its summary.
    pub summary: Summary,
    /// Its time histories.
    pub output: RunOutput<FLOORS>,
}

/// A row of `table.csv`: the summary's peaks and the reductions against the fixed base (%).
#[derive(Debug, Clone, Serialize)]
pub struct TableRow {
    /// Variant label.
    pub name: String,
    /// Peak absolute acceleration, floors 1–3 (m/s²).
    pub a1_peak_mps2: f64,
    /// Floor 2.
    pub a2_peak_mps2: f64,
    /// Floor 3.
    pub a3_peak_mps2: f64,
    /// RMS absolute acceleration, floors 1–3 (m/s²).
    pub a1_rms_mps2: f64,
    /// Floor 2.
    pub a2_rms_mps2: f64,
    /// Floor 3.
    pub a3_rms_mps2: f64,
    /// Peak displacement relative to the ground, floors 1–3 (m).
    pub x1_peak_m: f64,
    /// Floor 2.
    pub x2_peak_m: f64,
    /// Floor 3.
    pub x3_peak_m: f64,
    /// Peak drift of storey 2 (x2 − x1) (m).
    pub drift2_peak_m: f64,
    /// Peak drift of storey 3 (x3 − x2) (m).
    pub drift3_peak_m: f64,
    /// Peak isolator stroke (m); empty on the fixed base.
    pub stroke_peak_m: Option<f64>,
    /// Stroke beyond the identification envelope.
    pub left_envelope: Option<bool>,
    /// Peak current (A).
    pub current_peak_a: Option<f64>,
    /// RMS current (A).
    pub current_rms_a: Option<f64>,
    /// RMS desired − produced force (N).
    pub force_error_rms_n: Option<f64>,
    /// Reduction of the peak absolute acceleration against the fixed base, floors 1–3 (%).
    pub a1_peak_reduction_pct: f64,
    /// Floor 2.
    pub a2_peak_reduction_pct: f64,
    /// Floor 3.
    pub a3_peak_reduction_pct: f64,
    /// Reduction of the RMS absolute acceleration, floors 1–3 (%).
    pub a1_rms_reduction_pct: f64,
    /// Floor 2.
    pub a2_rms_reduction_pct: f64,
    /// Floor 3.
    pub a3_rms_reduction_pct: f64,
    /// Reduction of the peak relative displacement of floor 3 (%).
    pub x3_peak_reduction_pct: f64,
    /// Reduction of the largest storey drift above the isolator, max(d2, d3) (%).
    pub drift_peak_reduction_pct: f64,
    /// Time of divergence (s), if the run diverged.
    pub diverged_at_s: Option<f64>,
}

fn reduction(value: f64, reference: f64) -> f64 {
    if reference > 0.0 {
        100.0 * (1.0 - value / reference)
    } else {
        0.0
    }
}

impl TableRow {
    /// The row of a summary against the fixed-base summary.
    pub fn new(name: &str, s: &Summary, fixed: &Summary) -> Self {
        let a = &s.peak_abs_accel_mps2;
        let r = &s.rms_abs_accel_mps2;
        let x = &s.peak_rel_disp_m;
        let d = &s.peak_drift_m;
        let (fa, fr, fx, fd) = (
            &fixed.peak_abs_accel_mps2,
            &fixed.rms_abs_accel_mps2,
            &fixed.peak_rel_disp_m,
            &fixed.peak_drift_m,
        );
        Self {
            name: name.into(),
            a1_peak_mps2: a[0],
            a2_peak_mps2: a[1],
            a3_peak_mps2: a[2],
            a1_rms_mps2: r[0],
            a2_rms_mps2: r[1],
            a3_rms_mps2: r[2],
            x1_peak_m: x[0],
            x2_peak_m: x[1],
            x3_peak_m: x[2],
            drift2_peak_m: d[1],
            drift3_peak_m: d[2],
            stroke_peak_m: s.peak_isolator_stroke_m,
            left_envelope: s.left_envelope,
            current_peak_a: s.peak_current_a,
            current_rms_a: s.rms_current_a,
            force_error_rms_n: s.rms_force_error_n,
            a1_peak_reduction_pct: reduction(a[0], fa[0]),
            a2_peak_reduction_pct: reduction(a[1], fa[1]),
            a3_peak_reduction_pct: reduction(a[2], fa[2]),
            a1_rms_reduction_pct: reduction(r[0], fr[0]),
            a2_rms_reduction_pct: reduction(r[1], fr[1]),
            a3_rms_reduction_pct: reduction(r[2], fr[2]),
            x3_peak_reduction_pct: reduction(x[2], fx[2]),
            drift_peak_reduction_pct: reduction(d[1].max(d[2]), fd[1].max(fd[2])),
            diverged_at_s: s.diverged_at_s,
        }
    }
}

/// Runs every variant on the scenario's record; `progress` is told after each run.
pub fn run_all(
    base: &Config,
    variants: &[Variant],
    mut progress: impl FnMut(&str),
) -> anyhow::Result<Vec<Entry>> {
    let mut out = Vec::with_capacity(variants.len());
    for v in variants {
        let mut cfg = base.clone();
        (v.tweak)(&mut cfg);
        let sc = Scenario::new(cfg)?;
        let (mut summary, output) = sc
            .run(&v.controller)
            .map_err(|e| anyhow::anyhow!("{}: {e:#}", v.label))?;
        summary.controller = v.label.clone();
        progress(&v.label);
        out.push(Entry {
            label: v.label.clone(),
            summary,
            output,
        });
    }
    Ok(out)
}

/// The table rows, against the entry labelled `fixed-base`.
pub fn table_rows(entries: &[Entry]) -> anyhow::Result<Vec<TableRow>> {
    let fixed = entries
        .iter()
        .find(|e| e.summary.peak_isolator_stroke_m.is_none())
        .ok_or_else(|| anyhow::anyhow!("the comparison needs the fixed-base run as reference"))?;
    Ok(entries
        .iter()
        .map(|e| TableRow::new(&e.label, &e.summary, &fixed.summary))
        .collect())
}

fn o(v: Option<f64>, scale: f64, prec: usize) -> String {
    v.map(|x| format!("{:.*}", prec, x * scale))
        .unwrap_or_else(|| "–".into())
}

/// The comparison as Markdown: peaks, then reductions against the fixed base.
pub fn table_markdown(rows: &[TableRow], title: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "### {title}\n");
    let _ = writeln!(
        s,
        "| configuration | peak a1 | peak a2 | peak a3 | rms a1 | rms a2 | rms a3 | peak x1 | peak x2 | peak x3 | drift 2 | drift 3 | stroke | I peak | I rms | F err rms |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| | m/s² | m/s² | m/s² | m/s² | m/s² | m/s² | mm | mm | mm | mm | mm | mm | A | A | N |"
    );
    for r in rows {
        let mark = match (r.diverged_at_s, r.left_envelope) {
            (Some(t), _) => format!(" **DIVERGED at {t:.2} s**"),
            (None, Some(true)) => " †".to_string(),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "| {}{} | {:.2} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} | {} |",
            r.name,
            mark,
            r.a1_peak_mps2,
            r.a2_peak_mps2,
            r.a3_peak_mps2,
            r.a1_rms_mps2,
            r.a2_rms_mps2,
            r.a3_rms_mps2,
            r.x1_peak_m * 1e3,
            r.x2_peak_m * 1e3,
            r.x3_peak_m * 1e3,
            r.drift2_peak_m * 1e3,
            r.drift3_peak_m * 1e3,
            o(r.stroke_peak_m, 1e3, 2),
            o(r.current_peak_a, 1.0, 2),
            o(r.current_rms_a, 1.0, 2),
            o(r.force_error_rms_n, 1.0, 1),
        );
    }
    let _ = writeln!(
        s,
        "\n† stroke beyond the identification envelope: the isolator model is extrapolated.\n"
    );
    let _ = writeln!(
        s,
        "Reductions against the fixed base (%; negative = worse):\n"
    );
    let _ = writeln!(s, "| configuration | peak a1 | peak a2 | peak a3 | rms a1 | rms a2 | rms a3 | peak x3 | peak drift |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for r in rows.iter().filter(|r| r.stroke_peak_m.is_some()) {
        // A diverged run's figures stop at the divergence: flag them, they are no reduction.
        let mark = if r.diverged_at_s.is_some() {
            " **(diverged)**"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "| {}{mark} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
            r.name,
            r.a1_peak_reduction_pct,
            r.a2_peak_reduction_pct,
            r.a3_peak_reduction_pct,
            r.a1_rms_reduction_pct,
            r.a2_rms_reduction_pct,
            r.a3_rms_reduction_pct,
            r.x3_peak_reduction_pct,
            r.drift_peak_reduction_pct,
        );
    }
    s
}

/// Writes `table.csv`.
pub fn write_table_csv(path: &Path, rows: &[TableRow]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_path(path)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}

/// Writes each entry's run folder `dir/<label>/`, `table.md` and `table.csv`.
pub fn write_outputs(dir: &Path, entries: &[Entry], title: &str) -> anyhow::Result<Vec<TableRow>> {
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    for e in entries {
        write_run(&dir.join(&e.label), &e.summary, &e.output)?;
    }
    let rows = table_rows(entries)?;
    std::fs::write(dir.join("table.md"), table_markdown(&rows, title))?;
    write_table_csv(&dir.join("table.csv"), &rows)?;
    Ok(rows)
}

/// The highest constant current (A, on a 0.25 A grid) that the safety clamp never has to lower
/// over the whole run and that does not diverge: "passive at the highest safe constant current".
pub fn highest_safe_constant_current(base: &Config) -> anyhow::Result<f64> {
    let i_max = base.limits.i_max;
    let steps = (i_max / 0.25).floor() as usize;
    for k in (0..=steps).rev() {
        let i = k as f64 * 0.25;
        let mut cfg = base.clone();
        cfg.controllers.passive.current_a = i;
        let (s, out) = Scenario::new(cfg)?.run("passive")?;
        if out.counters.clamped_steps == 0 && s.diverged_at_s.is_none() {
            return Ok(i);
        }
    }
    Ok(0.0)
}
