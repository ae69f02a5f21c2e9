//! Tuning on the tuning records only (DESIGN §9): a grid over named settings of one
//! controller, each candidate judged by the median, over the tuning records and levels, of an
//! index divided by the constant current best for that index (DESIGN §9). The choice is
//! written as TOML, so it can be reproduced and used (`--config`).

use std::fmt::Write as _;

use mre_control::baselines::PASSIVE;
use rayon::prelude::*;

use crate::catalogue::{self, RecordSet};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::indices::{median, ratio, Indices};
use crate::suite::{cases, sweep_currents};

/// The index a candidate is judged by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Objective {
    /// J1, the peak floor acceleration.
    PeakAccel,
    /// J2, the RMS floor acceleration (the default: semi-active control wins on RMS first).
    RmsAccel,
    /// The mean of J1 and J2, each over its own best constant current (the lowest J1 and the
    /// lowest J2 of the sweep): peaks and RMS weighed alike.
    PeakAndRms,
}

impl Objective {
    /// The score of a run against its case's reference: each index over the constant current
    /// best for THAT index (DESIGN §9), J1 over the lowest J1 of the sweep, J2 over the lowest
    /// J2.
    fn ratio(self, j: &Indices, r: &Reference) -> f64 {
        let j1 = ratio(j.peak_accel, r.best_j1);
        let j2 = ratio(j.rms_accel, r.best_j2);
        match self {
            Objective::PeakAccel => j1,
            Objective::RmsAccel => j2,
            Objective::PeakAndRms => 0.5 * (j1 + j2),
        }
    }

    /// `J1` or `J2`.
    pub fn label(self) -> &'static str {
        match self {
            Objective::PeakAccel => "J1",
            Objective::RmsAccel => "J2",
            Objective::PeakAndRms => "(J1+J2)/2",
        }
    }
}

/// The constant-current references of one case.
#[derive(Debug, Clone, Copy)]
struct Reference {
    /// The lowest J1 of the sweep.
    best_j1: f64,
    /// The lowest J2 of the sweep.
    best_j2: f64,
}

/// What to tune.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSpec {
    /// Controller name.
    pub controller: String,
    /// Settings and the values to try: dotted configuration keys (see [`Config::set`]).
    pub grid: Vec<(String, Vec<toml::Value>)>,
    /// Records (default: the tuning set).
    pub records: Vec<String>,
    /// Target PGAs (g).
    pub levels_g: Vec<f64>,
    /// The index to minimise.
    pub objective: Objective,
}

/// The default grid of a controller, if it has one.
pub fn default_grid(controller: &str) -> Option<Vec<(String, Vec<toml::Value>)>> {
    let f = |v: &[f64]| v.iter().map(|x| toml::Value::Float(*x)).collect::<Vec<_>>();
    let s = |v: &[&str]| {
        v.iter()
            .map(|x| toml::Value::String(x.to_string()))
            .collect::<Vec<_>>()
    };
    match controller {
        "mpc-nn" | "mpc-analytic" => Some(vec![
            (
                "controllers.mpc.deflection_weight".into(),
                f(&[10.0, 30.0, 100.0, 300.0, 1000.0]),
            ),
            (
                "controllers.mpc.band".into(),
                s(&["none", "first", "horizon"]),
            ),
            (
                "controllers.inverse.stroke_guard_m".into(),
                f(&[0.0, 0.008, 0.010]),
            ),
        ]),
        "nmpc" => Some(vec![
            ("controllers.nmpc.weight_rate".into(), f(&[2.0, 10.0, 50.0])),
            (
                "controllers.nmpc.weight_stroke".into(),
                f(&[1.0, 10.0, 100.0]),
            ),
            ("controllers.nmpc.weight_peak".into(), f(&[0.0, 2.0, 10.0])),
        ]),
        "lqr-inverse" => Some(vec![(
            "controllers.lqr_inverse.weights.w_deflection".into(),
            f(&[1.0, 10.0, 100.0, 1000.0]),
        )]),
        "sliding-mode" => Some(vec![(
            "controllers.sliding_mode.lambda_1_s".into(),
            f(&[5.0, 10.0, 20.0, 40.0, 80.0]),
        )]),
        _ => None,
    }
}

impl TuneSpec {
    /// The default tuning of `controller`: its default grid, on the tuning records, at PGA
    /// 0.1, 0.2 and 0.3 g, by J2.
    pub fn new(controller: &str) -> Result<Self> {
        let grid = default_grid(controller).ok_or_else(|| {
            Error::config(
                "tune",
                format!("`{controller}` has no default grid: give the settings to try"),
            )
        })?;
        Ok(Self::with_grid(controller, grid))
    }

    /// The tuning of `controller` over `grid`, on the tuning records, at PGA 0.1, 0.2 and
    /// 0.3 g, by J2.
    pub fn with_grid(controller: &str, grid: Vec<(String, Vec<toml::Value>)>) -> Self {
        Self {
            controller: controller.into(),
            grid,
            records: catalogue::names_in(RecordSet::Tuning)
                .into_iter()
                .map(String::from)
                .collect(),
            levels_g: crate::suite::DEFAULT_LEVELS_G.to_vec(),
            objective: Objective::RmsAccel,
        }
    }
}

/// One candidate of the grid and how it did.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The settings, key by key.
    pub settings: Vec<(String, toml::Value)>,
    /// Median over the cases of the objective divided by the best constant current's for it.
    pub score: f64,
    /// Worst (largest) of those ratios.
    pub worst: f64,
    /// Runs that diverged.
    pub diverged: usize,
}

/// The result of a tuning.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneResult {
    /// Every candidate, in grid order.
    pub candidates: Vec<Candidate>,
    /// Index of the chosen one: fewest divergences first, then the lowest score, then the
    /// lowest worst case (grid order on full ties).
    pub best: usize,
}

fn grid_points(grid: &[(String, Vec<toml::Value>)]) -> Vec<Vec<(String, toml::Value)>> {
    let mut out: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
    for (key, values) in grid {
        let mut next = Vec::new();
        for p in &out {
            for v in values {
                let mut q = p.clone();
                q.push((key.clone(), v.clone()));
                next.push(q);
            }
        }
        out = next;
    }
    out
}

/// Runs the grid. Every candidate configuration is checked before any run.
pub fn tune(
    base: &Config,
    spec: &TuneSpec,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<TuneResult> {
    if spec.grid.iter().any(|(_, v)| v.is_empty()) || spec.grid.is_empty() {
        return Err(Error::config(
            "tune",
            "every setting needs at least one value",
        ));
    }
    for r in &spec.records {
        if let Some((b, how)) = crate::held_out::find(r) {
            let by = match how {
                "name" => String::new(),
                "sha256" => format!(" (its sha256 is that of data/{})", b.file),
                _ => format!(" (its samples are those of data/{})", b.file),
            };
            return Err(Error::config(
                "tune",
                format!(
                    "`{r}` is the held-out record {}{by}: tune on the tuning records only",
                    b.name
                ),
            ));
        }
    }
    let keys: Vec<&str> = spec.grid.iter().map(|(k, _)| k.as_str()).collect();
    crate::applies::check_tune_keys(&spec.controller, &keys)?;
    let cs = cases(base, &spec.records, &spec.levels_g)?;
    let points = grid_points(&spec.grid);
    let configs: Vec<Config> = points
        .iter()
        .map(|p| {
            let mut c = base.clone();
            for (k, v) in p {
                c.set(k, v.clone())?;
            }
            Ok(c)
        })
        .collect::<Result<_>>()?;
    if spec.controller == mre_control::nmpc::NMPC {
        refuse_replaced_under_lag(&configs, &keys)?;
    }
    let sweep = sweep_currents(base.limits.i_max);
    let total = cs.len() * (sweep.len() + configs.len());
    let done = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(total.max(n));
    };
    // The reference of each case: for each index, the constant current best for it (the
    // lowest J1, the lowest J2, among the sweep runs that did not diverge; infinite, so no
    // finite score, when every run diverged).
    let refs: Vec<Reference> = cs
        .par_iter()
        .map(|case| {
            let mut best_j1 = f64::INFINITY;
            let mut best_j2 = f64::INFINITY;
            for &i in &sweep {
                let (s, out) = case.scenario.with_passive_current(i).run(PASSIVE)?;
                tick();
                let j = Indices::of(&s, &out.trace);
                if !j.diverged {
                    best_j1 = best_j1.min(j.peak_accel);
                    best_j2 = best_j2.min(j.rms_accel);
                }
            }
            let finite = |x: f64| if x.is_finite() { x } else { f64::NAN };
            Ok(Reference {
                best_j1: finite(best_j1),
                best_j2: finite(best_j2),
            })
        })
        .collect::<Result<_>>()?;
    let work: Vec<(usize, usize)> = (0..configs.len())
        .flat_map(|k| (0..cs.len()).map(move |c| (k, c)))
        .collect();
    let runs: Vec<Indices> = work
        .par_iter()
        .map(|&(k, c)| {
            let sc = cs[c].scenario.with_candidate(&configs[k]);
            let (s, out) = sc.run(&spec.controller)?;
            tick();
            Ok(Indices::of(&s, &out.trace))
        })
        .collect::<Result<_>>()?;
    let candidates: Vec<Candidate> = points
        .into_iter()
        .enumerate()
        .map(|(k, settings)| {
            let js = &runs[k * cs.len()..(k + 1) * cs.len()];
            let ratios: Vec<f64> = js
                .iter()
                .zip(&refs)
                .map(|(j, r)| spec.objective.ratio(j, r))
                .collect();
            Candidate {
                settings,
                score: median(&ratios),
                worst: ratios.iter().copied().fold(f64::NAN, f64::max),
                diverged: js.iter().filter(|j| j.diverged).count(),
            }
        })
        .collect();
    // A candidate whose score is not a finite number (an objective of 0 in the reference,
    // a NaN from a run) is never chosen.
    let best = (0..candidates.len())
        .filter(|&k| candidates[k].score.is_finite() && candidates[k].worst.is_finite())
        .min_by(|&a, &b| {
            let (x, y) = (&candidates[a], &candidates[b]);
            x.diverged
                .cmp(&y.diverged)
                .then(x.score.total_cmp(&y.score))
                .then(x.worst.total_cmp(&y.worst))
        })
        .ok_or_else(|| {
            Error::config(
                "tune",
                format!(
                    "no candidate of {} has a finite score (median {} / best constant current); \
                     nothing is chosen",
                    spec.controller,
                    spec.objective.label()
                ),
            )
        })?;
    Ok(TuneResult { candidates, best })
}

/// The chosen settings as a TOML configuration fragment (errors if two grid keys collide, one
/// a table of the other).
pub fn chosen_toml(spec: &TuneSpec, res: &TuneResult) -> Result<String> {
    let c = &res.candidates[res.best];
    let mut root = toml::Table::new();
    for (key, value) in &c.settings {
        crate::config::dotted::set_dotted(&mut root, key, value.clone())
            .map_err(|m| Error::config(key.as_str(), m))?;
    }
    Ok(format!(
        "# Chosen by `mre-sim tune {}` on {} at PGA {:?} g: median {}/best constant current for the index \
         {:.4} (worst {:.4}, {} diverged runs).\n{}",
        spec.controller,
        spec.records.join(", "),
        spec.levels_g,
        spec.objective.label(),
        c.score,
        c.worst,
        c.diverged,
        toml::to_string(&root).unwrap_or_default()
    ))
}

/// The candidates as a Markdown table, best first.
pub fn table_markdown(spec: &TuneSpec, res: &TuneResult) -> String {
    let mut order: Vec<usize> = (0..res.candidates.len()).collect();
    order.sort_by(|&a, &b| {
        let (x, y) = (&res.candidates[a], &res.candidates[b]);
        x.diverged
            .cmp(&y.diverged)
            .then(x.score.total_cmp(&y.score))
            .then(x.worst.total_cmp(&y.worst))
    });
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Tuning of {} on {} (PGA {:?} g), by {} / the best constant current for each index\n",
        spec.controller,
        spec.records.join(", "),
        spec.levels_g,
        spec.objective.label()
    );
    let keys: Vec<&str> = spec.grid.iter().map(|(k, _)| k.as_str()).collect();
    let _ = writeln!(s, "| {} | median | worst | diverged |", keys.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(keys.len() + 3));
    for k in order {
        let c = &res.candidates[k];
        let vals: Vec<String> = c.settings.iter().map(|(_, v)| v.to_string()).collect();
        let mark = if k == res.best { " **chosen**" } else { "" };
        let _ = writeln!(
            s,
            "| {} | {:.4}{mark} | {:.4} | {} |",
            vals.join(" | "),
            c.score,
            c.worst,
            c.diverged
        );
    }
    s
}

/// Refuses an nmpc grid over a `[controllers.nmpc]` key that the run's coil lag replaces by
/// `[controllers.nmpc.lag]` (every candidate would run the lag's value, the same run).
fn refuse_replaced_under_lag(configs: &[Config], keys: &[&str]) -> Result<()> {
    for c in configs {
        for (key, _) in crate::applies::nmpc_lag_replaced(c) {
            let full = format!("controllers.nmpc.{key}");
            if keys.contains(&full.as_str()) {
                return Err(Error::config(
                    "tune",
                    format!(
                        "--param {full}: this run models a coil lag, where \
                         controllers.nmpc.lag.{key} replaces it (every candidate would be the \
                         same run); grid controllers.nmpc.lag.{key} instead"
                    ),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_the_cartesian_product_in_order() {
        let g = vec![
            (
                "a".to_string(),
                vec![toml::Value::Integer(1), toml::Value::Integer(2)],
            ),
            (
                "b".to_string(),
                vec![
                    toml::Value::from("x"),
                    toml::Value::from("y"),
                    toml::Value::from("z"),
                ],
            ),
        ];
        let p = grid_points(&g);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0][0].1, toml::Value::Integer(1));
        assert_eq!(p[1][1].1, toml::Value::from("y"));
        assert_eq!(p[3][0].1, toml::Value::Integer(2));
    }

    #[test]
    fn held_out_records_and_bad_keys_are_refused() {
        let mut spec = TuneSpec::new("mpc-nn").unwrap();
        spec.records = vec!["elcentro".into()];
        let e = tune(&Config::default(), &spec, &|_| {}).unwrap_err();
        assert!(e.to_string().contains("held-out"), "{e}");
        let mut spec = TuneSpec::new("mpc-nn").unwrap();
        spec.grid = vec![(
            "controllers.mpc.no_such".into(),
            vec![toml::Value::Float(1.0)],
        )];
        let e = tune(&Config::default(), &spec, &|_| {}).unwrap_err();
        assert!(e.to_string().contains("no_such"), "{e}");
        assert!(TuneSpec::new("on-off").is_err());
    }
}
