//! The evaluation suite (DESIGN §9, after the smart base-isolated benchmark of Narasimhan et
//! al., 2006): every controller × every record × every intensity, each against the fixed base
//! and against the best constant current of the same record and level.
//!
//! The runs are independent and run in parallel (rayon); each is deterministic and the rows
//! keep the order of the job list, so the results do not depend on the number of threads.

use std::fmt::Write as _;
use std::path::Path;

use mre_control::registry::{self, FIXED_BASE};
use rayon::prelude::*;

use crate::catalogue::{self, RecordSet};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::indices::{
    best_per_index, csv_num, md_num, median, ratio, vs_best_per_index, Indices, INDEX_NAMES,
    REFERENCED,
};
use crate::report::Summary;
use crate::scenario::Scenario;

// The sweep grid lives with the indices (shared by suite, robust, tune and the bound).
pub use crate::indices::{sweep_currents, SWEEP_STEP_A};
/// Default intensities: target peak ground accelerations (g).
pub const DEFAULT_LEVELS_G: [f64; 3] = [0.1, 0.2, 0.3];

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteSpec {
    /// Record names (bundled names or paths).
    pub records: Vec<String>,
    /// Controller names (of [`registry::NAMES`]).
    pub controllers: Vec<String>,
    /// Target PGAs (g).
    pub levels_g: Vec<f64>,
}

impl Default for SuiteSpec {
    /// Every bundled record, every controller but `passive` (the constant-current sweep runs
    /// it at every current), PGA 0.1, 0.2 and 0.3 g.
    fn default() -> Self {
        Self {
            records: catalogue::BUNDLED.iter().map(|b| b.name.into()).collect(),
            controllers: registry::NAMES
                .iter()
                .filter(|n| **n != mre_control::baselines::PASSIVE)
                .map(|n| n.to_string())
                .collect(),
            levels_g: DEFAULT_LEVELS_G.to_vec(),
        }
    }
}

/// The role of a run in its case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The fixed-base reference.
    FixedBase,
    /// A constant current of the sweep.
    Sweep,
    /// The sweep's J1-chosen best constant current (lowest J1, the floor-peak acceleration;
    /// the reference of the `_vs_J1_best_constant` columns). The constant best for each other
    /// index is named in [`Row::best_current_a`].
    BestConstant,
    /// A controller.
    Controller,
    /// A clairvoyant current schedule (`suite --bound`, [`crate::suite_bound`]).
    Clairvoyant,
}

impl Role {
    /// Label in `suite.csv`.
    pub fn label(self) -> &'static str {
        match self {
            Role::FixedBase => "fixed-base",
            Role::Sweep => "sweep",
            Role::BestConstant => "best-constant",
            Role::Controller => "controller",
            Role::Clairvoyant => "clairvoyant",
        }
    }
}

/// How the coil and the inverse behaved over a run (columns after the indices in
/// `suite.csv`): what the issue-12 targets on continuity, idle current and saturation read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopStats {
    /// Mean current over the run's last 5 s (A); NaN on the fixed base.
    pub idle_current_a: f64,
    /// Fraction of control steps at 0 A or at the safe ceiling (–); NaN on the fixed base.
    pub at_limit_fraction: f64,
    /// RMS desired − produced isolator force (N); NaN without a desired force.
    pub rms_force_error_n: f64,
    /// Control steps handed by the network's guard to the analytic inverse.
    pub inverse_handed_off_steps: u64,
    /// Control steps whose wanted force lay below the achievable band.
    pub saturated_low_steps: u64,
    /// Control steps whose wanted force lay above the achievable band.
    pub saturated_high_steps: u64,
}

impl LoopStats {
    /// The loop statistics of a run's summary.
    pub fn of(s: &Summary) -> Self {
        Self {
            idle_current_a: s.idle_current_a.unwrap_or(f64::NAN),
            at_limit_fraction: s.current_at_limit_fraction.unwrap_or(f64::NAN),
            rms_force_error_n: s.rms_force_error_n.unwrap_or(f64::NAN),
            inverse_handed_off_steps: s.counters.inverse_handed_off_steps,
            saturated_low_steps: s.counters.saturated_low_steps,
            saturated_high_steps: s.counters.saturated_high_steps,
        }
    }
}

/// One row of `suite.csv`: one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Record name.
    pub record: String,
    /// Tuning or held-out (user records count as held-out).
    pub set: RecordSet,
    /// Target PGA (g).
    pub level_g: f64,
    /// Scale factor applied to the record.
    pub scale: f64,
    /// Configuration label (`fixed-base`, `passive-1.25A`, a controller name).
    pub configuration: String,
    /// Role in the case.
    pub role: Role,
    /// The constant current of a sweep run (A).
    pub current_a: Option<f64>,
    /// Time of divergence (s).
    pub diverged_at_s: Option<f64>,
    /// The indices.
    pub j: Indices,
    /// Coil and inverse behaviour.
    pub stats: LoopStats,
    /// J1, J2, J3, J6 divided by the fixed base's.
    pub vs_fixed: [f64; 4],
    /// J1, J2, J3, J4, J5, J6 divided by the J1-chosen best constant current's (the one
    /// run with [`Role::BestConstant`]); kept for comparison with earlier tables.
    pub vs_passive: [f64; 6],
    /// J1 … J6, each divided by the constant current best FOR THAT INDEX (DESIGN §9: the fair
    /// reference; J2 against the J2-best constant, …).
    pub vs_best: [f64; 6],
    /// The constant currents best for J1 and for J2 in this row's case (A).
    pub best_current_a: [f64; 2],
    /// Gap closed of J1 and J2 (`suite --bound`, [`crate::suite_bound::gap_closed`]); NaN
    /// without the bound.
    pub gap_closed: [f64; 2],
}

/// The result of a suite.
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteResult {
    /// Every run, case by case (record, then level), in job order.
    pub rows: Vec<Row>,
}

#[derive(Debug, Clone)]
enum Job {
    FixedBase,
    Sweep(f64),
    Controller(String),
}

/// One record at one level, ready to run.
#[derive(Debug, Clone)]
pub struct Case {
    /// Record name.
    pub record: String,
    /// Its set.
    pub set: RecordSet,
    /// Target PGA (g).
    pub level_g: f64,
    /// The scenario: `base` with the record scaled to the level.
    pub scenario: Scenario,
}

/// The cases of `records` × `levels` on the base configuration, each checked (a bad record or
/// level fails here, before any run).
pub fn cases(base: &Config, records: &[String], levels: &[f64]) -> Result<Vec<Case>> {
    let mut out = Vec::new();
    for r in records {
        let record = crate::record::resolve(r)?;
        let set = catalogue::find(r).map_or(RecordSet::HeldOut, |b| b.set);
        for &level in levels {
            let mut cfg = base.clone();
            cfg.record.scale = 1.0;
            cfg.record.pga_g = Some(level);
            // A setting valid for one record may not be for another (a fault time beyond
            // its end): say which case refused it.
            let scenario = Scenario::with_record(cfg, record.clone()).map_err(|e| {
                Error::config(
                    format!("record `{r}` at PGA {level} g"),
                    crate::error::report(&e),
                )
            })?;
            out.push(Case {
                record: r.clone(),
                set,
                level_g: level,
                scenario,
            });
        }
    }
    Ok(out)
}

/// The best constant current of a sweep, given the indices of its runs in sweep order: the
/// index of the lowest J1 among the runs that did not diverge (ties to the lower current;
/// 0 when every run diverged).
pub fn best_constant(sweep: &[Indices]) -> usize {
    (0..sweep.len())
        .filter(|&k| !sweep[k].diverged)
        .min_by(|&a, &b| sweep[a].peak_accel.total_cmp(&sweep[b].peak_accel))
        .unwrap_or(0)
}

/// Runs the suite on the base configuration `base` (structure, isolator, settings); `progress`
/// is called once per finished run with the number of runs in all.
pub fn run_suite(
    base: &Config,
    spec: &SuiteSpec,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<SuiteResult> {
    if spec.records.is_empty() || spec.controllers.is_empty() || spec.levels_g.is_empty() {
        return Err(Error::config(
            "suite",
            "needs at least one record, one controller and one level",
        ));
    }
    for c in &spec.controllers {
        if c == registry::FIXED_BASE {
            return Err(Error::config(
                "suite.controllers",
                "`fixed-base` is the reference every case runs anyway; list only controllers \
                 of the isolator",
            ));
        }
        if !registry::NAMES.contains(&c.as_str()) {
            return Err(registry::RegistryError::Unknown { name: c.clone() }.into());
        }
    }
    for &l in &spec.levels_g {
        crate::magnitudes::check_level("suite.levels", l)?;
    }
    let i_max = base.limits.i_max;
    let sweep = sweep_currents(i_max);
    let mut jobs: Vec<Job> = vec![Job::FixedBase];
    jobs.extend(sweep.iter().map(|&i| Job::Sweep(i)));
    jobs.extend(spec.controllers.iter().cloned().map(Job::Controller));
    let cases: Vec<(String, RecordSet, f64, Scenario)> =
        cases(base, &spec.records, &spec.levels_g)?
            .into_iter()
            .map(|c| (c.record, c.set, c.level_g, c.scenario))
            .collect();
    let total = cases.len() * jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let work: Vec<(usize, &Job)> = (0..cases.len())
        .flat_map(|c| jobs.iter().map(move |j| (c, j)))
        .collect();
    let results: Vec<Result<(Summary, Indices)>> = work
        .par_iter()
        .map(|&(c, job)| {
            let sc = &cases[c].3;
            let r = match job {
                Job::FixedBase => sc.run(FIXED_BASE),
                Job::Sweep(i) => sc
                    .with_passive_current(*i)
                    .run(mre_control::baselines::PASSIVE),
                Job::Controller(name) => sc.run(name),
            }
            .map(|(s, out)| {
                let j = Indices::of(&s, &out.trace);
                (s, j)
            });
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(total.max(n));
            r
        })
        .collect();
    let mut rows = Vec::with_capacity(total);
    for (c, chunk) in results.chunks(jobs.len()).enumerate() {
        let (record, set, level, sc) = &cases[c];
        let mut runs = Vec::with_capacity(chunk.len());
        for r in chunk {
            runs.push(
                r.as_ref()
                    .map_err(|e| {
                        Error::Compare(format!(
                            "{record} at {level} g: {}",
                            crate::error::report(e)
                        ))
                    })?
                    .clone(),
            );
        }
        let fixed = runs[0].1;
        let swept: Vec<Indices> = runs[1..=sweep.len()].iter().map(|r| r.1).collect();
        let best = 1 + best_constant(&swept);
        let passive = runs[best].1;
        let per_index = best_per_index(&swept);
        let best_current_a = [sweep[per_index[0]], sweep[per_index[1]]];
        for (k, (s, j)) in runs.iter().enumerate() {
            let (configuration, role, current_a) = match &jobs[k] {
                Job::FixedBase => (FIXED_BASE.to_string(), Role::FixedBase, None),
                Job::Sweep(i) => (
                    format!("passive-{i:.2}A"),
                    if k == best {
                        Role::BestConstant
                    } else {
                        Role::Sweep
                    },
                    Some(*i),
                ),
                Job::Controller(n) => (n.clone(), Role::Controller, None),
            };
            rows.push(Row {
                record: record.clone(),
                set: *set,
                level_g: *level,
                scale: sc.scale(),
                configuration,
                role,
                current_a,
                diverged_at_s: s.diverged_at_s,
                j: *j,
                stats: LoopStats::of(s),
                vs_fixed: [
                    ratio(j.peak_accel, fixed.peak_accel),
                    ratio(j.rms_accel, fixed.rms_accel),
                    ratio(j.peak_drift, fixed.peak_drift),
                    ratio(j.peak_base_shear, fixed.peak_base_shear),
                ],
                vs_passive: [
                    ratio(j.peak_accel, passive.peak_accel),
                    ratio(j.rms_accel, passive.rms_accel),
                    ratio(j.peak_drift, passive.peak_drift),
                    ratio(j.peak_stroke, passive.peak_stroke),
                    ratio(j.rms_stroke, passive.rms_stroke),
                    ratio(j.peak_base_shear, passive.peak_base_shear),
                ],
                vs_best: vs_best_per_index(j, &swept, &per_index),
                best_current_a,
                gap_closed: [f64::NAN; 2],
            });
        }
    }
    Ok(SuiteResult { rows })
}

/// `suite.csv` header.
pub fn csv_header() -> Vec<String> {
    let mut h: Vec<String> = [
        "record",
        "set",
        "level_g",
        "scale",
        "configuration",
        "role",
        "current_a",
        "diverged_at_s",
    ]
    .map(String::from)
    .to_vec();
    let keys = [
        "J1_peak_accel_mps2",
        "J2_rms_accel_mps2",
        "J3_peak_drift_mm",
        "J4_peak_stroke_mm",
        "J5_rms_stroke_mm",
        "J6_peak_base_shear_n",
        "J7_peak_current_a",
        "J8_rms_current_a",
        "J9_current_tv_a_per_s",
        "J10_coil_energy_j",
        "J11_time_outside_envelope_s",
        "J12_diverged",
    ];
    h.extend(keys.map(String::from));
    h.extend(["J1", "J2", "J3", "J6"].map(|j| format!("{j}_vs_fixed")));
    // Two references, named so they cannot be confused: each index against the constant best
    // for that index (the fair one, DESIGN §9), and every index against the J1-chosen constant.
    h.extend(REFERENCED.map(|j| format!("{j}_vs_best_constant_for_{j}")));
    h.extend(REFERENCED.map(|j| format!("{j}_vs_J1_best_constant")));
    h.extend(["best_constant_for_J1_a", "best_constant_for_J2_a"].map(String::from));
    h.extend(["J1_gap_closed", "J2_gap_closed"].map(String::from));
    h.extend(
        [
            "idle_current_a",
            "current_at_limit_fraction",
            "rms_force_error_n",
            "inverse_handed_off_steps",
            "saturated_low_steps",
            "saturated_high_steps",
        ]
        .map(String::from),
    );
    h
}

/// The rows as `suite.csv` text (one row per run, tidy).
pub fn csv_text(res: &SuiteResult) -> String {
    let mut s = csv_header().join(",");
    s.push('\n');
    for r in &res.rows {
        let mut cells = vec![
            r.record.clone(),
            r.set.label().into(),
            format!("{}", r.level_g),
            csv_num(r.scale),
            r.configuration.clone(),
            r.role.label().into(),
            r.current_a.map_or(String::new(), |i| format!("{i}")),
            r.diverged_at_s.map_or(String::new(), csv_num),
        ];
        cells.extend(r.j.values().iter().map(|v| csv_num(*v)));
        cells.extend(
            r.vs_fixed
                .iter()
                .chain(&r.vs_best)
                .chain(&r.vs_passive)
                .map(|v| csv_num(*v)),
        );
        cells.extend(r.best_current_a.map(|i| format!("{i}")));
        cells.extend(r.gap_closed.map(csv_num));
        let st = &r.stats;
        cells.extend(
            [
                st.idle_current_a,
                st.at_limit_fraction,
                st.rms_force_error_n,
            ]
            .map(csv_num),
        );
        cells.extend(
            [
                st.inverse_handed_off_steps,
                st.saturated_low_steps,
                st.saturated_high_steps,
            ]
            .map(|n| n.to_string()),
        );
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// Label of the J1-chosen best constant current in the tables.
pub const BEST_J1_LABEL: &str = "best-constant-j1";
/// Label of the J2-chosen best constant current in the tables.
pub const BEST_J2_LABEL: &str = "best-constant-j2";

/// The configurations reported in the tables: the controllers, the constant currents best
/// for J1 and for J2, and the fixed base, in that order.
fn reported(res: &SuiteResult) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for r in &res.rows {
        if r.role == Role::Controller && !names.contains(&r.configuration) {
            names.push(r.configuration.clone());
        }
    }
    for r in &res.rows {
        if r.role == Role::Clairvoyant && !names.contains(&r.configuration) {
            names.push(r.configuration.clone());
        }
    }
    names.push(BEST_J1_LABEL.into());
    names.push(BEST_J2_LABEL.into());
    names.push(FIXED_BASE.into());
    names
}

/// Whether row `r` is the run the tables call `name` (a sweep run can be both the J1- and
/// the J2-best constant current).
fn is_named(r: &Row, name: &str) -> bool {
    match name {
        BEST_J1_LABEL => r.role == Role::BestConstant,
        BEST_J2_LABEL => {
            matches!(r.role, Role::Sweep | Role::BestConstant)
                && r.current_a == Some(r.best_current_a[1])
        }
        _ => r.role != Role::Sweep && r.role != Role::BestConstant && r.configuration == name,
    }
}

/// The table label of a run: its configuration, or which best constant current it is.
fn label_of(r: &Row) -> String {
    let j1 = r.role == Role::BestConstant;
    let j2 = is_named(r, BEST_J2_LABEL);
    match (j1, j2) {
        (true, true) => format!("{BEST_J1_LABEL} = {BEST_J2_LABEL}"),
        (true, false) => BEST_J1_LABEL.into(),
        (false, true) => BEST_J2_LABEL.into(),
        _ => r.configuration.clone(),
    }
}

/// Aggregates over the records of `set` at `level`: per configuration, the median and worst
/// (largest) of J1 against the J1-best constant current and of J2 against the J2-best one
/// (each index against the constant best for it), medians of J1, J2, J9, J10, and the count
/// of divergences. Rows: (configuration, values).
pub fn aggregate(res: &SuiteResult, set: RecordSet, level: f64) -> Vec<(String, [f64; 9])> {
    reported(res)
        .into_iter()
        .filter_map(|name| {
            let rows: Vec<&Row> = res
                .rows
                .iter()
                .filter(|r| r.set == set && r.level_g == level && is_named(r, &name))
                .collect();
            if rows.is_empty() {
                return None;
            }
            let col = |f: &dyn Fn(&Row) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<_>>();
            let worst = |v: Vec<f64>| v.iter().copied().fold(f64::NAN, f64::max);
            let div = rows.iter().filter(|r| r.j.diverged).count() as f64;
            Some((
                name,
                [
                    median(&col(&|r| r.j.peak_accel)),
                    median(&col(&|r| r.vs_best[0])),
                    worst(col(&|r| r.vs_best[0])),
                    median(&col(&|r| r.j.rms_accel)),
                    median(&col(&|r| r.vs_best[1])),
                    worst(col(&|r| r.vs_best[1])),
                    median(&col(&|r| r.j.current_tv)),
                    median(&col(&|r| r.j.coil_energy)),
                    div,
                ],
            ))
        })
        .collect()
}

/// `summary.md`: the aggregates per set and level, then every record and level.
pub fn summary_markdown(res: &SuiteResult, levels: &[f64]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Evaluation suite\n");
    let _ = writeln!(
        s,
        "Each record scaled to each target PGA; every controller against the fixed base and \
         against the **best constant current for each index** of the same record and level \
         (sweep 0 to i_max in {SWEEP_STEP_A} A steps): J1 is judged against the constant with \
         the lowest J1 (`{BEST_J1_LABEL}`), J2 against the constant with the lowest J2 \
         (`{BEST_J2_LABEL}`), each among the runs that did not diverge. Ratios below 1 beat \
         that constant. `suite.csv` also has every index against the J1-chosen constant \
         (`J*_vs_J1_best_constant`). Indices:\n"
    );
    let _ = writeln!(s, "| index | definition | unit |\n|---|---|---|");
    for (j, d, u) in INDEX_NAMES {
        // A bar inside a cell is escaped, else it splits the cell (`|Σ m_i a_i|`).
        let _ = writeln!(s, "| {j} | {} | {u} |", d.replace('|', "\\|"));
    }
    for set in [RecordSet::HeldOut, RecordSet::Tuning] {
        let records: Vec<&str> = {
            let mut v: Vec<&str> = Vec::new();
            for r in res.rows.iter().filter(|r| r.set == set) {
                if !v.contains(&r.record.as_str()) {
                    v.push(&r.record);
                }
            }
            v
        };
        if records.is_empty() {
            continue;
        }
        let _ = writeln!(
            s,
            "\n## {} records ({}): median and worst over records\n",
            set.label(),
            records.join(", ")
        );
        for &level in levels {
            let _ = writeln!(s, "\n### PGA {level} g\n");
            let _ = writeln!(
                s,
                "| configuration | J1 median (m/s²) | J1/J1-best median | J1/J1-best worst | J2 median (m/s²) | J2/J2-best median | J2/J2-best worst | J9 median (A/s) | J10 median (J) | diverged |"
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
            for (name, v) in aggregate(res, set, level) {
                let _ = writeln!(
                    s,
                    "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    md_num(v[0], 2),
                    md_num(v[1], 3),
                    md_num(v[2], 3),
                    md_num(v[3], 3),
                    md_num(v[4], 3),
                    md_num(v[5], 3),
                    md_num(v[6], 1),
                    md_num(v[7], 1),
                    v[8]
                );
            }
        }
    }
    let _ = writeln!(s, "\n## Every record and level\n");
    let mut cases: Vec<(&str, f64)> = Vec::new();
    for r in &res.rows {
        if !cases.contains(&(r.record.as_str(), r.level_g)) {
            cases.push((&r.record, r.level_g));
        }
    }
    for (record, level) in cases {
        let rows: Vec<&Row> = res
            .rows
            .iter()
            .filter(|r| {
                r.record == record
                    && r.level_g == level
                    && (r.role != Role::Sweep || is_named(r, BEST_J2_LABEL))
            })
            .collect();
        let [b1, b2] = rows.first().map_or([f64::NAN; 2], |r| r.best_current_a);
        let _ = writeln!(
            s,
            "\n### {record} at PGA {level} g (scale {:.3}; best constant current for J1 {b1:.2} A, \
             for J2 {b2:.2} A)\n",
            rows.first().map_or(f64::NAN, |r| r.scale)
        );
        let _ = writeln!(
            s,
            "| configuration | J1 | J2 | J3 | J4 | J6 | J8 | J9 | J10 | J11 | J1/fixed | J2/fixed | J1/J1-best | J2/J2-best |"
        );
        let _ = writeln!(
            s,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for r in rows {
            let v = r.j.values();
            let mark = if r.j.diverged { " **diverged**" } else { "" };
            let _ = writeln!(
                s,
                "| {}{mark} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                label_of(r),
                md_num(v[0], 2),
                md_num(v[1], 3),
                md_num(v[2], 2),
                md_num(v[3], 2),
                md_num(v[5], 0),
                md_num(v[7], 2),
                md_num(v[8], 1),
                md_num(v[9], 1),
                md_num(v[10], 2),
                md_num(r.vs_fixed[0], 3),
                md_num(r.vs_fixed[1], 3),
                md_num(r.vs_best[0], 3),
                md_num(r.vs_best[1], 3),
            );
        }
    }
    s
}

/// Writes `suite.csv` and `summary.md` into `dir`. `summary.md` is the suite's tables, then
/// `extra_md` (the caller's sections, e.g. the bound's gap-closed table; may be empty), then
/// what shaped the runs (from `cfg`).
pub fn write_outputs(
    dir: &Path,
    res: &SuiteResult,
    levels: &[f64],
    cfg: &Config,
    extra_md: &str,
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
    // Whole files or none (issue 21, class 11).
    crate::atomic::write_text(&dir.join("suite.csv"), &csv_text(res))?;
    let md = summary_markdown(res, levels) + extra_md + &crate::provenance::shaped_by_markdown(cfg);
    crate::atomic::write_text(&dir.join("summary.md"), &md)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_even_and_nan() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(median(&[f64::NAN, 1.0]), 1.0);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn bad_specs_are_refused() {
        let cfg = Config::default();
        let spec = SuiteSpec {
            levels_g: vec![0.0],
            ..Default::default()
        };
        let e = run_suite(&cfg, &spec, &|_| {}).unwrap_err();
        assert!(e.to_string().contains("positive"), "{e}");
        let spec = SuiteSpec {
            controllers: vec!["pid".into()],
            ..Default::default()
        };
        assert!(run_suite(&cfg, &spec, &|_| {}).is_err());
        let spec = SuiteSpec {
            records: vec!["atlantis".into()],
            ..Default::default()
        };
        let e = run_suite(&cfg, &spec, &|_| {}).unwrap_err();
        assert!(e.to_string().contains("pacoima-164"), "{e}");
    }
}
