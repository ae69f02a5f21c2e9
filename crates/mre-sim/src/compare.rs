//! `compare`: the article's experiment — fixed base against the isolator under every
//! controller, on one record — with the peak-response table (article, Table 2 layout).

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::config::Config;
use crate::error::{Error, Result};
use crate::report::Summary;
use crate::scenario::{write_run, Scenario};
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
    pub output: RunOutput,
}

/// A row of `table.csv`: the summary's peaks and the reductions against the fixed base (%).
/// Per-floor vectors start at floor 1; `drift_peak_m` starts at storey 2 (the first storey
/// above the isolator).
#[derive(Debug, Clone, PartialEq)]
pub struct TableRow {
    /// Variant label.
    pub name: String,
    /// Peak absolute acceleration per floor (m/s²).
    pub a_peak_mps2: Vec<f64>,
    /// RMS absolute acceleration per floor (m/s²).
    pub a_rms_mps2: Vec<f64>,
    /// Peak displacement relative to the ground per floor (m).
    pub x_peak_m: Vec<f64>,
    /// Peak drift of storeys 2 … n (x_i − x_{i−1}) (m).
    pub drift_peak_m: Vec<f64>,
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
    /// Reduction of the peak absolute acceleration against the fixed base, per floor (%).
    pub a_peak_reduction_pct: Vec<f64>,
    /// Reduction of the RMS absolute acceleration, per floor (%).
    pub a_rms_reduction_pct: Vec<f64>,
    /// Reduction of the peak relative displacement of the top floor (%).
    pub x_top_peak_reduction_pct: f64,
    /// Reduction of the largest storey drift above the isolator, max over storeys 2 … n (%;
    /// 0 for a one-floor structure, which has none).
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

fn max_of(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(*x))
}

impl TableRow {
    /// The row of a summary against the fixed-base summary (of the same structure).
    pub fn new(name: &str, s: &Summary, fixed: &Summary) -> Self {
        let red = |v: &[f64], f: &[f64]| -> Vec<f64> {
            v.iter().zip(f).map(|(v, f)| reduction(*v, *f)).collect()
        };
        let top = |v: &[f64]| v.last().copied().unwrap_or(0.0);
        let above = |d: &[f64]| d.get(1..).unwrap_or(&[]).to_vec();
        let drift = above(&s.peak_drift_m);
        let fixed_drift = above(&fixed.peak_drift_m);
        Self {
            name: name.into(),
            a_peak_mps2: s.peak_abs_accel_mps2.clone(),
            a_rms_mps2: s.rms_abs_accel_mps2.clone(),
            x_peak_m: s.peak_rel_disp_m.clone(),
            stroke_peak_m: s.peak_isolator_stroke_m,
            left_envelope: s.left_envelope,
            current_peak_a: s.peak_current_a,
            current_rms_a: s.rms_current_a,
            force_error_rms_n: s.rms_force_error_n,
            a_peak_reduction_pct: red(&s.peak_abs_accel_mps2, &fixed.peak_abs_accel_mps2),
            a_rms_reduction_pct: red(&s.rms_abs_accel_mps2, &fixed.rms_abs_accel_mps2),
            x_top_peak_reduction_pct: reduction(
                top(&s.peak_rel_disp_m),
                top(&fixed.peak_rel_disp_m),
            ),
            drift_peak_reduction_pct: reduction(max_of(&drift), max_of(&fixed_drift)),
            drift_peak_m: drift,
            diverged_at_s: s.diverged_at_s,
        }
    }

    /// Number of floors.
    pub fn floors(&self) -> usize {
        self.a_peak_mps2.len()
    }

    /// The `table.csv` header for `n` floors.
    pub fn csv_header(n: usize) -> Vec<String> {
        let mut h = vec!["name".to_string()];
        h.extend((1..=n).map(|i| format!("a{i}_peak_mps2")));
        h.extend((1..=n).map(|i| format!("a{i}_rms_mps2")));
        h.extend((1..=n).map(|i| format!("x{i}_peak_m")));
        h.extend((2..=n).map(|i| format!("drift{i}_peak_m")));
        h.extend(
            [
                "stroke_peak_m",
                "left_envelope",
                "current_peak_a",
                "current_rms_a",
                "force_error_rms_n",
            ]
            .map(String::from),
        );
        h.extend((1..=n).map(|i| format!("a{i}_peak_reduction_pct")));
        h.extend((1..=n).map(|i| format!("a{i}_rms_reduction_pct")));
        h.push(format!("x{n}_peak_reduction_pct"));
        h.extend(["drift_peak_reduction_pct", "diverged_at_s"].map(String::from));
        h
    }

    fn csv_cells(&self) -> Vec<Cell<'_>> {
        let mut c = vec![Cell::Text(&self.name)];
        let nums = |v: &[f64]| v.iter().map(|x| Cell::Num(Some(*x))).collect::<Vec<_>>();
        c.extend(nums(&self.a_peak_mps2));
        c.extend(nums(&self.a_rms_mps2));
        c.extend(nums(&self.x_peak_m));
        c.extend(nums(&self.drift_peak_m));
        c.push(Cell::Num(self.stroke_peak_m));
        c.push(Cell::Flag(self.left_envelope));
        c.push(Cell::Num(self.current_peak_a));
        c.push(Cell::Num(self.current_rms_a));
        c.push(Cell::Num(self.force_error_rms_n));
        c.extend(nums(&self.a_peak_reduction_pct));
        c.extend(nums(&self.a_rms_reduction_pct));
        c.push(Cell::Num(Some(self.x_top_peak_reduction_pct)));
        c.push(Cell::Num(Some(self.drift_peak_reduction_pct)));
        c.push(Cell::Num(self.diverged_at_s));
        c
    }
}

impl Serialize for TableRow {
    /// A map with the `table.csv` column names as keys.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let header = Self::csv_header(self.floors());
        let cells = self.csv_cells();
        let mut m = s.serialize_map(Some(header.len()))?;
        for (k, v) in header.iter().zip(&cells) {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// One cell of `table.csv`, written by the csv crate's own number and empty-cell formats.
enum Cell<'a> {
    Text(&'a str),
    Num(Option<f64>),
    Flag(Option<bool>),
}

impl Serialize for Cell<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Cell::Text(t) => s.serialize_str(t),
            Cell::Num(v) => v.serialize(s),
            Cell::Flag(v) => v.serialize(s),
        }
    }
}

/// The variants of `mre-sim compare` (and `python -m mre`), in table order: the fixed base,
/// the passive isolator at 0 A and at the highest safe constant current, then every other
/// registered controller, with the MPC's semi-active band options after `mpc-nn`.
pub fn default_variants(cfg: &Config) -> Result<Vec<Variant>> {
    use mre_control::mpc::BandMode;
    use mre_control::registry::{self, FIXED_BASE, MPC_NN};
    let i_hi = highest_safe_constant_current(cfg)?;
    let mut v = vec![
        Variant::plain(FIXED_BASE),
        Variant {
            label: "passive-0A".into(),
            controller: "passive".into(),
            tweak: Box::new(|c| c.controllers.passive.current_a = 0.0),
        },
        Variant {
            label: format!("passive-{i_hi:.2}A"),
            controller: "passive".into(),
            tweak: Box::new(move |c| c.controllers.passive.current_a = i_hi),
        },
    ];
    for name in registry::NAMES.iter().filter(|n| **n != "passive") {
        v.push(Variant::plain(name));
        if *name == MPC_NN {
            // The semi-active band options of the MPC other than the configured one.
            let own = cfg.controllers.mpc.band;
            for band in [BandMode::None, BandMode::First, BandMode::Horizon]
                .into_iter()
                .filter(|b| *b != own)
            {
                v.push(Variant {
                    label: format!("{name}-band-{}", registry::band_label(band)),
                    controller: name.to_string(),
                    tweak: Box::new(move |c| c.controllers.mpc.band = band),
                });
            }
        }
    }
    Ok(v)
}

/// Runs every variant on the scenario's record; `progress` is told after each run.
pub fn run_all(
    base: &Config,
    variants: &[Variant],
    mut progress: impl FnMut(&str),
) -> Result<Vec<Entry>> {
    let mut out = Vec::with_capacity(variants.len());
    for v in variants {
        let mut cfg = base.clone();
        (v.tweak)(&mut cfg);
        let sc = Scenario::new(cfg)?;
        let (mut summary, output) = sc.run(&v.controller)?;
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
pub fn table_rows(entries: &[Entry]) -> Result<Vec<TableRow>> {
    let fixed = entries
        .iter()
        .find(|e| e.summary.peak_isolator_stroke_m.is_none())
        .ok_or_else(|| {
            Error::Compare("the comparison needs the fixed-base run as reference".into())
        })?;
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
    let n = rows.first().map_or(0, TableRow::floors);
    let mut s = String::new();
    let _ = writeln!(s, "### {title}\n");
    let mut head = String::from("| configuration |");
    let mut units = String::from("| |");
    for (what, unit, from) in [
        ("peak a", "m/s²", 1),
        ("rms a", "m/s²", 1),
        ("peak x", "mm", 1),
        ("drift ", "mm", 2),
    ] {
        for i in from..=n {
            let _ = write!(head, " {what}{i} |");
            let _ = write!(units, " {unit} |");
        }
    }
    head.push_str(" stroke | I peak | I rms | F err rms |");
    units.push_str(" mm | A | A | N |");
    let cols = head.matches('|').count() - 1;
    let _ = writeln!(s, "{head}");
    let _ = writeln!(s, "|{}", "---|".repeat(cols));
    let _ = writeln!(s, "{units}");
    for r in rows {
        let mark = match (r.diverged_at_s, r.left_envelope) {
            (Some(t), _) => format!(" **DIVERGED at {t:.2} s**"),
            (None, Some(true)) => " †".to_string(),
            _ => String::new(),
        };
        let mut line = format!("| {}{} |", r.name, mark);
        for v in &r.a_peak_mps2 {
            let _ = write!(line, " {v:.2} |");
        }
        for v in &r.a_rms_mps2 {
            let _ = write!(line, " {v:.3} |");
        }
        for v in r.x_peak_m.iter().chain(&r.drift_peak_m) {
            let _ = write!(line, " {:.2} |", v * 1e3);
        }
        let _ = write!(
            line,
            " {} | {} | {} | {} |",
            o(r.stroke_peak_m, 1e3, 2),
            o(r.current_peak_a, 1.0, 2),
            o(r.current_rms_a, 1.0, 2),
            o(r.force_error_rms_n, 1.0, 1),
        );
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(
        s,
        "\n† stroke beyond the identification envelope: the isolator model is extrapolated.\n"
    );
    let _ = writeln!(
        s,
        "Reductions against the fixed base (%; negative = worse):\n"
    );
    let mut head = String::from("| configuration |");
    for what in ["peak a", "rms a"] {
        for i in 1..=n {
            let _ = write!(head, " {what}{i} |");
        }
    }
    let _ = write!(head, " peak x{n} | peak drift |");
    let cols = head.matches('|').count() - 1;
    let _ = writeln!(s, "{head}");
    let _ = writeln!(s, "|{}", "---|".repeat(cols));
    for r in rows.iter().filter(|r| r.stroke_peak_m.is_some()) {
        // A diverged run's figures stop at the divergence: flag them, they are no reduction.
        let mark = if r.diverged_at_s.is_some() {
            " **(diverged)**"
        } else {
            ""
        };
        let mut line = format!("| {}{mark} |", r.name);
        for v in r
            .a_peak_reduction_pct
            .iter()
            .chain(&r.a_rms_reduction_pct)
            .chain([&r.x_top_peak_reduction_pct, &r.drift_peak_reduction_pct])
        {
            let _ = write!(line, " {v:.1} |");
        }
        let _ = writeln!(s, "{line}");
    }
    s
}

/// Writes `table.csv`.
pub fn write_table_csv(path: &Path, rows: &[TableRow]) -> Result<()> {
    let werr = |e: csv::Error| Error::write(path, std::io::Error::other(e));
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_path(path)
        .map_err(werr)?;
    let n = rows.first().map_or(0, TableRow::floors);
    w.write_record(TableRow::csv_header(n)).map_err(werr)?;
    for r in rows {
        w.serialize(r.csv_cells()).map_err(werr)?;
    }
    w.flush().map_err(|e| Error::write(path, e))?;
    Ok(())
}

/// Writes each entry's run folder `dir/<label>/`, `table.md` and `table.csv`.
pub fn write_outputs(dir: &Path, entries: &[Entry], title: &str) -> Result<Vec<TableRow>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
    for e in entries {
        write_run(&dir.join(&e.label), &e.summary, &e.output)?;
    }
    let rows = table_rows(entries)?;
    let md = dir.join("table.md");
    std::fs::write(&md, table_markdown(&rows, title)).map_err(|e| Error::write(&md, e))?;
    write_table_csv(&dir.join("table.csv"), &rows)?;
    Ok(rows)
}

/// The highest constant current (A, on a 0.25 A grid) that the safety clamp never has to lower
/// over the whole run and that does not diverge: "passive at the highest safe constant current".
pub fn highest_safe_constant_current(base: &Config) -> Result<f64> {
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
