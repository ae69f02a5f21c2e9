//! `mre-sim robust`: Monte Carlo over plant–model mismatch, sensor noise and delay.
//!
//! Each run `r` draws its perturbation from its own ChaCha8 stream (seed, stream `r`), so a
//! run does not depend on the others nor on the number of threads; the same run index gives
//! the same perturbation to every controller (common random numbers). The controllers keep
//! the nominal model; the plant gets the sampled masses, storey stiffnesses and dampings,
//! isolator parameters and BTU coefficient. Sensor noise is a fraction of each channel's RMS
//! in the controller's nominal run; the delay is a whole number of control periods.
//!
//! Every controller is compared with the best constant current **of the nominal plant** (the
//! sweep of [`crate::suite`] on the nominal plant), run on the same perturbed plant: a passive
//! setting chosen without knowing the perturbation.

use std::fmt::Write as _;
use std::path::Path;

use mre_control::baselines::PASSIVE;
use mre_control::registry::{self, FIXED_BASE};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::config::PlantIsolator;
use crate::config::{Config, Distribution, RobustConfig};
use crate::error::{Error, Result};
use crate::imperfect::normal;
use crate::indices::{csv_num, md_num, ratio, rms, Indices};
use crate::scenario::Scenario;
use crate::suite;

/// One run's perturbation.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Factors on the floor masses.
    pub mass: Vec<f64>,
    /// Factors on the storey stiffnesses.
    pub stiffness: Vec<f64>,
    /// Factors on the storey dampings.
    pub damping: Vec<f64>,
    /// Factors on the isolator parameters (order of `PARAM_NAMES`).
    pub isolator: [f64; 8],
    /// Factor on the BTU coefficient.
    pub btu_mu: f64,
    /// Measurement delay (control periods).
    pub delay_periods: i64,
    /// Seed of the run's sensor noise.
    pub noise_seed: u64,
}

fn factor(rng: &mut ChaCha8Rng, d: Distribution, h: f64) -> f64 {
    // Always draw, so that the stream's layout does not depend on which ranges are zero.
    match d {
        Distribution::Uniform => 1.0 + h * (2.0 * rng.random::<f64>() - 1.0),
        Distribution::Normal => loop {
            let z = normal(rng);
            if z.abs() <= 2.0 {
                break 1.0 + 0.5 * h * z;
            }
        },
    }
}

/// The perturbation of run `run` for a structure of `floors` floors: a function of
/// (`seed`, `run`) only.
pub fn sample(cfg: &RobustConfig, seed: u64, run: u64, floors: usize) -> Sample {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(run);
    let d = cfg.distribution;
    let mass = (0..floors).map(|_| factor(&mut rng, d, cfg.mass)).collect();
    let stiffness = (0..floors)
        .map(|_| factor(&mut rng, d, cfg.stiffness))
        .collect();
    let damping = (0..floors)
        .map(|_| factor(&mut rng, d, cfg.damping))
        .collect();
    let isolator = std::array::from_fn(|_| factor(&mut rng, d, cfg.isolator));
    let btu_mu = factor(&mut rng, d, cfg.btu_mu);
    let delay_periods = rng.random_range(0..=cfg.delay_max_periods.max(0));
    let noise_seed = rng.random::<u64>();
    Sample {
        mass,
        stiffness,
        damping,
        isolator,
        btu_mu,
        delay_periods,
        noise_seed,
    }
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustSpec {
    /// Runs per controller and case.
    pub n: usize,
    /// Seed of the whole Monte Carlo.
    pub seed: u64,
    /// Controllers (of [`registry::NAMES`], not `passive`).
    pub controllers: Vec<String>,
    /// Records.
    pub records: Vec<String>,
    /// Target PGAs (g).
    pub levels_g: Vec<f64>,
}

impl Default for RobustSpec {
    /// 1000 runs of every controller but `passive` on El Centro at 0.3 g, seed 1.
    fn default() -> Self {
        Self {
            n: 1000,
            seed: 1,
            controllers: registry::NAMES
                .iter()
                .filter(|n| **n != PASSIVE)
                .map(|n| n.to_string())
                .collect(),
            records: vec!["elcentro".into()],
            levels_g: vec![0.3],
        }
    }
}

/// Label of the passive runs at the nominal plant's best constant current.
pub const BEST_CONSTANT: &str = "best-constant";

/// One perturbed run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustRow {
    /// Record.
    pub record: String,
    /// Target PGA (g).
    pub level_g: f64,
    /// Run index (the perturbation).
    pub run: usize,
    /// Controller, or [`BEST_CONSTANT`].
    pub configuration: String,
    /// The perturbation.
    pub sample: Sample,
    /// Sensor noise standard deviations used: x (m), v (m/s), a_g (m/s²).
    pub noise: [f64; 3],
    /// Time of divergence (s).
    pub diverged_at_s: Option<f64>,
    /// The suite's indices.
    pub j: Indices,
    /// J1 and J2 over the best constant current of the nominal plant on the same perturbed
    /// plant.
    pub vs_best: [f64; 2],
    /// J2 over this configuration's nominal run.
    pub j2_vs_nominal: f64,
}

/// The nominal runs of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Nominal {
    /// Record.
    pub record: String,
    /// Target PGA (g).
    pub level_g: f64,
    /// The best constant current of the nominal plant (A).
    pub best_current_a: f64,
    /// Indices of each configuration's nominal run ([`BEST_CONSTANT`] first).
    pub runs: Vec<(String, Indices)>,
}

/// The result of a Monte Carlo.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustResult {
    /// The nominal runs, case by case.
    pub nominal: Vec<Nominal>,
    /// Every perturbed run: case, then run, then configuration.
    pub rows: Vec<RobustRow>,
    /// Number of floors.
    pub floors: usize,
}

/// The scenario of one perturbed run: the plant as built (`[plant]`, else the nominal model)
/// times the sample's factors; the sensors' own `[sensors]` noise combined with the study's
/// (independent, so the standard deviations add in quadrature; issue 21, class 5: the
/// controller rows see the configured noise too) and the larger of the two delays.
fn perturbed(sc: &Scenario, s: &Sample, noise: [f64; 3]) -> Scenario {
    let mut sc = sc.clone();
    // `[plant]` was checked when the scenario was built; the nominal model is the fallback.
    let built = sc
        .config
        .plant
        .apply(&sc.config)
        .unwrap_or_else(|_| sc.config.clone());
    let c = &mut sc.config;
    let times = |v: &[f64], f: &[f64]| v.iter().zip(f).map(|(a, b)| a * b).collect::<Vec<_>>();
    c.plant.structure.masses = Some(times(&built.structure.masses, &s.mass));
    c.plant.structure.stiffness = Some(times(&built.structure.stiffness, &s.stiffness));
    c.plant.structure.damping = Some(times(&built.structure.damping, &s.damping));
    c.plant.isolator = PlantIsolator::scaled(&built.isolator, &s.isolator);
    c.plant.btu.mu = Some(built.btu.mu * s.btu_mu);
    let own = [
        c.sensors.noise_x_m,
        c.sensors.noise_v_mps,
        c.sensors.noise_ag_mps2,
    ];
    let total = effective_noise(own, noise);
    c.sensors.noise_x_m = total[0];
    c.sensors.noise_v_mps = total[1];
    c.sensors.noise_ag_mps2 = total[2];
    c.sensors.delay_periods = c.sensors.delay_periods.max(s.delay_periods);
    c.sensors.seed = s.noise_seed;
    sc
}

/// The noise standard deviations of a perturbed run: the configured ones and the study's,
/// added in quadrature (x m, v m/s, a_g m/s²).
fn effective_noise(own: [f64; 3], study: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|k| own[k].hypot(study[k]))
}

/// Runs the Monte Carlo on the base configuration (its `[robust]` ranges); `progress` is
/// called once per finished run with the number of runs in all.
pub fn run_robust(
    base: &Config,
    spec: &RobustSpec,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<RobustResult> {
    base.robust.validate()?;
    if spec.n == 0 {
        return Err(Error::config("robust.n", "needs at least one run"));
    }
    if spec.records.is_empty() || spec.controllers.is_empty() || spec.levels_g.is_empty() {
        return Err(Error::config(
            "robust",
            "needs at least one record, one controller and one level",
        ));
    }
    for c in &spec.controllers {
        if c == PASSIVE || c == FIXED_BASE || !registry::NAMES.contains(&c.as_str()) {
            return Err(Error::config(
                "robust.controllers",
                format!(
                    "`{c}` is not a controller to perturb (the best constant current is always run); known: {}",
                    registry::known_names()
                ),
            ));
        }
    }
    for &l in &spec.levels_g {
        crate::magnitudes::check_level("robust.levels", l)?;
    }
    let cases = suite::cases(base, &spec.records, &spec.levels_g)?;
    let floors = base.floors()?;
    let sweep = suite::sweep_currents(base.limits.i_max);
    let n_nominal = sweep.len() + spec.controllers.len();
    let configs: Vec<String> = std::iter::once(BEST_CONSTANT.to_string())
        .chain(spec.controllers.iter().cloned())
        .collect();
    let n_perturbed = spec
        .n
        .checked_mul(configs.len())
        .and_then(|k| k.checked_mul(cases.len()))
        .filter(|&k| k <= crate::limits::MAX_ROBUST_RUNS)
        .ok_or_else(|| {
            Error::config(
                "robust.n",
                format!(
                    "--n {} × {} configurations × {} cases is more than the {} perturbed runs a \
                     study may hold (limits::MAX_ROBUST_RUNS)",
                    spec.n,
                    configs.len(),
                    cases.len(),
                    crate::limits::MAX_ROBUST_RUNS
                ),
            )
        })?;
    let total = cases.len() * n_nominal + n_perturbed;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(total.max(k));
    };
    let passive_at = |sc: &Scenario, i: f64| {
        let mut s2 = sc.clone();
        s2.config.controllers.passive.current_a = i;
        s2
    };

    // Phase 1: the nominal plant: the sweep and each controller.
    let work: Vec<(usize, usize)> = (0..cases.len())
        .flat_map(|c| (0..n_nominal).map(move |k| (c, k)))
        .collect();
    let nominal_runs: Vec<Result<(Indices, [f64; 3])>> = work
        .par_iter()
        .map(|&(c, k)| {
            let sc = &cases[c].scenario;
            let r = if k < sweep.len() {
                passive_at(sc, sweep[k]).run(PASSIVE)
            } else {
                sc.run(&spec.controllers[k - sweep.len()])
            };
            tick();
            r.map(|(s, out)| {
                let tr = &out.trace;
                let noise = [
                    rms(tr.x.iter().copied()),
                    rms(tr.v.iter().copied()),
                    rms(tr.ag.iter().copied()),
                ];
                (Indices::of(&s, tr), noise)
            })
        })
        .collect();
    let mut nominal = Vec::with_capacity(cases.len());
    let mut signal_rms: Vec<Vec<[f64; 3]>> = Vec::with_capacity(cases.len());
    let mut best_current = Vec::with_capacity(cases.len());
    for (c, chunk) in nominal_runs.chunks(n_nominal).enumerate() {
        let mut runs = Vec::with_capacity(chunk.len());
        for r in chunk {
            runs.push(*r.as_ref().map_err(|e| case_error(&cases[c], e))?);
        }
        let swept: Vec<Indices> = runs[..sweep.len()].iter().map(|r| r.0).collect();
        let best = suite::best_constant(&swept);
        let mut named = vec![(BEST_CONSTANT.to_string(), runs[best].0)];
        let mut sig = vec![runs[best].1];
        for (k, name) in spec.controllers.iter().enumerate() {
            named.push((name.clone(), runs[sweep.len() + k].0));
            sig.push(runs[sweep.len() + k].1);
        }
        nominal.push(Nominal {
            record: cases[c].record.clone(),
            level_g: cases[c].level_g,
            best_current_a: sweep[best],
            runs: named,
        });
        signal_rms.push(sig);
        best_current.push(sweep[best]);
    }

    // Phase 2: the perturbed runs.
    let m = configs.len();
    let work: Vec<(usize, usize, usize)> = (0..cases.len())
        .flat_map(|c| (0..spec.n).flat_map(move |r| (0..m).map(move |k| (c, r, k))))
        .collect();
    let rc = &base.robust;
    let results: Vec<Result<RunResult>> = work
        .par_iter()
        .map(|&(c, r, k)| {
            let smp = sample(rc, spec.seed, r as u64, floors);
            let sig = signal_rms[c][k];
            let noise = if k == 0 {
                [0.0; 3]
            } else {
                sig.map(|x| rc.noise_fraction * x)
            };
            let sc = if k == 0 {
                passive_at(&cases[c].scenario, best_current[c])
            } else {
                cases[c].scenario.clone()
            };
            let sc = perturbed(&sc, &smp, noise);
            let name = if k == 0 { PASSIVE } else { configs[k].as_str() };
            let out = sc.run(name);
            tick();
            // The noise the run had, as robust.csv reports it.
            let cfg_noise = {
                let n = &sc.config.sensors;
                [n.noise_x_m, n.noise_v_mps, n.noise_ag_mps2]
            };
            out.map(|(s, out)| (smp, cfg_noise, s.diverged_at_s, Indices::of(&s, &out.trace)))
        })
        .collect();
    let mut rows = Vec::with_capacity(results.len());
    for (chunk, &(c, r, _)) in results
        .chunks(configs.len())
        .zip(work.iter().step_by(configs.len()))
    {
        let best = match &chunk[0] {
            Ok(x) => x.3,
            Err(e) => return Err(case_error(&cases[c], e)),
        };
        for (k, res) in chunk.iter().enumerate() {
            let (smp, noise, diverged_at_s, j) =
                res.as_ref().map_err(|e| case_error(&cases[c], e))?.clone();
            rows.push(RobustRow {
                record: cases[c].record.clone(),
                level_g: cases[c].level_g,
                run: r,
                configuration: configs[k].clone(),
                sample: smp,
                noise,
                diverged_at_s,
                j,
                vs_best: [
                    ratio(j.peak_accel, best.peak_accel),
                    ratio(j.rms_accel, best.rms_accel),
                ],
                j2_vs_nominal: ratio(j.rms_accel, nominal[c].runs[k].1.rms_accel),
            });
        }
    }
    Ok(RobustResult {
        nominal,
        rows,
        floors,
    })
}

/// A perturbed run: its sample, noise, divergence time and indices.
type RunResult = (Sample, [f64; 3], Option<f64>, Indices);

fn case_error(case: &suite::Case, e: &Error) -> Error {
    Error::Compare(format!(
        "{} at {} g: {}",
        case.record,
        case.level_g,
        crate::error::report(e)
    ))
}

/// `robust.csv` text: one row per run, the sampled parameters and the indices.
pub fn csv_text(res: &RobustResult) -> String {
    let n = res.floors;
    let mut h: Vec<String> = ["record", "level_g", "run", "configuration"]
        .map(String::from)
        .to_vec();
    for what in ["mass", "stiffness", "damping"] {
        h.extend((1..=n).map(|i| format!("f_{what}_{i}")));
    }
    h.extend(
        mre_model::isolator::PARAM_NAMES
            .iter()
            .map(|p| format!("f_{p}")),
    );
    h.extend(
        [
            "f_btu_mu",
            "delay_periods",
            "noise_x_m",
            "noise_v_mps",
            "noise_ag_mps2",
            "diverged_at_s",
        ]
        .map(String::from),
    );
    h.extend(
        suite::csv_header()
            .into_iter()
            .filter(|c| c.starts_with('J') && !c.contains("_vs_")),
    );
    h.extend(
        [
            "J1_vs_best_constant",
            "J2_vs_best_constant",
            "J2_vs_nominal",
        ]
        .map(String::from),
    );
    let mut s = h.join(",");
    s.push('\n');
    for r in &res.rows {
        let mut cells = vec![
            r.record.clone(),
            format!("{}", r.level_g),
            r.run.to_string(),
            r.configuration.clone(),
        ];
        let smp = &r.sample;
        for v in smp.mass.iter().chain(&smp.stiffness).chain(&smp.damping) {
            cells.push(csv_num(*v));
        }
        cells.extend(smp.isolator.iter().map(|v| csv_num(*v)));
        cells.push(csv_num(smp.btu_mu));
        cells.push(smp.delay_periods.to_string());
        cells.extend(r.noise.iter().map(|v| csv_num(*v)));
        cells.push(r.diverged_at_s.map_or(String::new(), csv_num));
        cells.extend(r.j.values().iter().map(|v| csv_num(*v)));
        cells.extend(
            r.vs_best
                .iter()
                .chain(std::iter::once(&r.j2_vs_nominal))
                .map(|v| csv_num(*v)),
        );
        let _ = writeln!(s, "{}", cells.join(","));
    }
    s
}

/// Percentile `p` (0–100) of the finite values, linear between order statistics; NaN if none.
pub fn percentile(v: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let pos = (p / 100.0).clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// Statistics of one configuration in one case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Runs.
    pub runs: usize,
    /// Runs that diverged.
    pub diverged: usize,
    /// J1 and J2: [nominal, median, p5, p95, worst].
    pub j1: [f64; 5],
    /// J2: [nominal, median, p5, p95, worst].
    pub j2: [f64; 5],
    /// J1 / best constant (same plant): [median, p95, worst].
    pub j1_vs_best: [f64; 3],
    /// J2 / best constant (same plant): [median, p95, worst].
    pub j2_vs_best: [f64; 3],
    /// J2 over the runs that did not diverge: [median, p95].
    pub j2_stable: [f64; 2],
    /// Fraction of the runs whose J2 beats the best constant current's on the same plant.
    pub j2_beats_best: f64,
}

/// The statistics of every configuration of a case (nominal order).
pub fn stats(res: &RobustResult, case: &Nominal) -> Vec<(String, Stats)> {
    case.runs
        .iter()
        .map(|(name, nom)| {
            let rows: Vec<&RobustRow> = res
                .rows
                .iter()
                .filter(|r| {
                    r.record == case.record && r.level_g == case.level_g && &r.configuration == name
                })
                .collect();
            let col = |f: &dyn Fn(&RobustRow) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<_>>();
            let five = |v: Vec<f64>, nominal: f64| {
                [
                    nominal,
                    percentile(&v, 50.0),
                    percentile(&v, 5.0),
                    percentile(&v, 95.0),
                    v.iter().copied().fold(f64::NAN, f64::max),
                ]
            };
            let three = |v: Vec<f64>| {
                [
                    percentile(&v, 50.0),
                    percentile(&v, 95.0),
                    v.iter().copied().fold(f64::NAN, f64::max),
                ]
            };
            let beats = rows.iter().filter(|r| r.vs_best[1] < 1.0).count();
            (
                name.clone(),
                Stats {
                    runs: rows.len(),
                    diverged: rows.iter().filter(|r| r.j.diverged).count(),
                    j1: five(col(&|r| r.j.peak_accel), nom.peak_accel),
                    j2: five(col(&|r| r.j.rms_accel), nom.rms_accel),
                    j1_vs_best: three(col(&|r| r.vs_best[0])),
                    j2_vs_best: three(col(&|r| r.vs_best[1])),
                    j2_beats_best: ratio(beats as f64, rows.len() as f64),
                    j2_stable: {
                        let v: Vec<f64> = rows
                            .iter()
                            .filter(|r| !r.j.diverged)
                            .map(|r| r.j.rms_accel)
                            .collect();
                        [percentile(&v, 50.0), percentile(&v, 95.0)]
                    },
                },
            )
        })
        .collect()
}

/// `summary.md`: per case, each configuration's distribution against its nominal run and the
/// nominal plant's best constant current.
pub fn summary_markdown(res: &RobustResult, spec: &RobustSpec, rc: &RobustConfig) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Robustness: Monte Carlo over plant–model mismatch\n");
    let _ = writeln!(
        s,
        "{} runs per configuration, seed {}; {:?} factors, half-widths: masses ±{:.0} %, storey \
         stiffness ±{:.0} %, storey damping ±{:.0} %, every isolator parameter ±{:.0} %, BTU μ \
         ±{:.0} %; sensor noise {:.1} % of each channel's RMS in the controller's nominal run; \
         delay 0–{} control periods. The controllers keep the nominal model. \
         **best-constant** is the passive current that is best (lowest J1) on the nominal plant, \
         run on the same perturbed plant (a setting chosen without knowing the perturbation). \
         J1 = peak, J2 = RMS absolute floor acceleration, max over floors (m/s²). Percentiles \
         and worst are over every run, diverged ones included (a run stops at the 50 mm stroke \
         stop or a non-finite state); the last two columns leave the diverged runs out.\n",
        spec.n,
        spec.seed,
        rc.distribution,
        rc.mass * 100.0,
        rc.stiffness * 100.0,
        rc.damping * 100.0,
        rc.isolator * 100.0,
        rc.btu_mu * 100.0,
        rc.noise_fraction * 100.0,
        rc.delay_max_periods
    );
    for case in &res.nominal {
        let _ = writeln!(
            s,
            "\n## {} at PGA {} g (nominal best constant current {:.2} A)\n",
            case.record, case.level_g, case.best_current_a
        );
        let _ = writeln!(
            s,
            "| configuration | runs | diverged | J2 nominal | J2 median | J2 p5 | J2 p95 | J2 worst | J2 median/nominal | J1 nominal | J1 median | J1 p5 | J1 p95 | J1 worst | J2/best median | J2/best p95 | J2/best worst | J1/best median | J1/best p95 | J2 beats best | J2 median, stable runs | J2 p95, stable runs |"
        );
        let _ = writeln!(
            s,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for (name, st) in stats(res, case) {
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} % | {} | {} |",
                st.runs,
                st.diverged,
                md_num(st.j2[0], 3),
                md_num(st.j2[1], 3),
                md_num(st.j2[2], 3),
                md_num(st.j2[3], 3),
                md_num(st.j2[4], 3),
                md_num(ratio(st.j2[1], st.j2[0]), 3),
                md_num(st.j1[0], 2),
                md_num(st.j1[1], 2),
                md_num(st.j1[2], 2),
                md_num(st.j1[3], 2),
                md_num(st.j1[4], 2),
                md_num(st.j2_vs_best[0], 3),
                md_num(st.j2_vs_best[1], 3),
                md_num(st.j2_vs_best[2], 3),
                md_num(st.j1_vs_best[0], 3),
                md_num(st.j1_vs_best[1], 3),
                st.j2_beats_best * 100.0,
                md_num(st.j2_stable[0], 3),
                md_num(st.j2_stable[1], 3)
            );
        }
    }
    s
}

/// Writes `robust.csv` and `summary.md` (which ends with what shaped the runs, from `cfg`)
/// into `dir`.
pub fn write_outputs(
    dir: &Path,
    res: &RobustResult,
    spec: &RobustSpec,
    cfg: &Config,
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::write(dir, e))?;
    // Whole files or none (issue 21, class 11).
    crate::atomic::write_text(&dir.join("robust.csv"), &csv_text(res))?;
    let md = summary_markdown(res, spec, &cfg.robust) + &crate::provenance::shaped_by_markdown(cfg);
    crate::atomic::write_text(&dir.join("summary.md"), &md)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_depend_on_seed_and_run_only_and_stay_in_range() {
        let rc = RobustConfig::default();
        assert_eq!(sample(&rc, 7, 3, 3), sample(&rc, 7, 3, 3));
        assert_ne!(sample(&rc, 7, 3, 3), sample(&rc, 7, 4, 3));
        assert_ne!(sample(&rc, 7, 3, 3), sample(&rc, 8, 3, 3));
        let normal = RobustConfig {
            distribution: Distribution::Normal,
            ..rc
        };
        for r in 0..200 {
            for c in [&rc, &normal] {
                let s = sample(c, 1, r, 3);
                for f in s.mass.iter().chain(&s.stiffness).chain(&s.isolator) {
                    assert!((0.8..=1.2).contains(f), "{f}");
                }
                assert!((0..=1).contains(&s.delay_periods));
            }
        }
    }

    #[test]
    fn percentiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&v, 50.0), 3.0);
        assert_eq!(percentile(&v, 25.0), 2.0);
        assert!((percentile(&v, 95.0) - 4.8).abs() < 1e-12);
        assert!(percentile(&[], 50.0).is_nan());
    }

    #[test]
    fn ranges_that_make_a_mass_or_stiffness_non_positive_are_refused() {
        for (key, toml) in [
            ("robust.mass", "[robust]\nmass = 1.2\n"),
            ("robust.stiffness", "[robust]\nstiffness = 1.0\n"),
            ("robust.isolator", "[robust]\nisolator = -0.1\n"),
            (
                "robust.delay_max_periods",
                "[robust]\ndelay_max_periods = -1\n",
            ),
            (
                "robust.noise_fraction",
                "[robust]\nnoise_fraction = -0.01\n",
            ),
        ] {
            let c = Config::from_toml(toml).unwrap();
            let e = c.robust.validate().unwrap_err();
            assert!(e.to_string().starts_with(key), "{e}");
        }
    }
}
