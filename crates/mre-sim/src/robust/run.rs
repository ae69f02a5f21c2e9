//! The Monte Carlo's runs: the nominal plant (the constant-current sweep and each
//! controller), then every perturbed run, on the worker pool.

use mre_control::baselines::PASSIVE;
use mre_control::registry::{self, FIXED_BASE};
use rayon::prelude::*;

use super::sample::{perturbed, sample, Sample};
use super::{Nominal, RobustResult, RobustRow, RobustSpec, BEST_CONSTANT_J1, BEST_CONSTANT_J2};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::indices::{best_per_index, ratio, rms, Indices};
use crate::suite;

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
    // The references first: the constant currents best for J1 and for J2 on the nominal plant.
    let configs: Vec<String> = [BEST_CONSTANT_J1, BEST_CONSTANT_J2]
        .into_iter()
        .map(String::from)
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

    // Phase 1: the nominal plant: the sweep and each controller.
    let work: Vec<(usize, usize)> = (0..cases.len())
        .flat_map(|c| (0..n_nominal).map(move |k| (c, k)))
        .collect();
    let nominal_runs: Vec<Result<(Indices, [f64; 3])>> = work
        .par_iter()
        .map(|&(c, k)| {
            let sc = &cases[c].scenario;
            let r = if k < sweep.len() {
                sc.with_passive_current(sweep[k]).run(PASSIVE)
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
        let per_index = best_per_index(&swept);
        let best = [per_index[0], per_index[1]];
        let mut named = Vec::with_capacity(configs.len());
        let mut sig = Vec::with_capacity(configs.len());
        for (k, &b) in best.iter().enumerate() {
            named.push((configs[k].clone(), runs[b].0));
            sig.push(runs[b].1);
        }
        for (k, name) in spec.controllers.iter().enumerate() {
            named.push((name.clone(), runs[sweep.len() + k].0));
            sig.push(runs[sweep.len() + k].1);
        }
        nominal.push(Nominal {
            record: cases[c].record.clone(),
            level_g: cases[c].level_g,
            best_current_a: best.map(|b| sweep[b]),
            runs: named,
        });
        signal_rms.push(sig);
        best_current.push(best.map(|b| sweep[b]));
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
            // The two references (k < N_REFERENCES) are passive: no sensors, no noise.
            let reference = k < N_REFERENCES;
            let noise = if reference {
                [0.0; 3]
            } else {
                sig.map(|x| rc.noise_fraction * x)
            };
            let sc = if reference {
                cases[c].scenario.with_passive_current(best_current[c][k])
            } else {
                cases[c].scenario.clone()
            };
            let sc = perturbed(&sc, &smp, noise);
            let name = if reference {
                PASSIVE
            } else {
                configs[k].as_str()
            };
            let out = sc.run(name);
            tick();
            // The noise the run had, as robust.csv reports it.
            let cfg_noise = {
                let n = &sc.config().sensors;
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
        // The J1-best and the J2-best constant currents on this perturbed plant.
        let mut refs = [Indices::default(); N_REFERENCES];
        for (k, res) in chunk[..N_REFERENCES].iter().enumerate() {
            refs[k] = res.as_ref().map_err(|e| case_error(&cases[c], e))?.3;
        }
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
                    ratio(j.peak_accel, refs[0].peak_accel),
                    ratio(j.rms_accel, refs[1].rms_accel),
                ],
                j2_vs_j1_best: ratio(j.rms_accel, refs[0].rms_accel),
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

/// How many reference configurations lead `configs`: the J1-best and the J2-best constant
/// currents.
const N_REFERENCES: usize = 2;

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
