//! The physical limit of the device on a record (DESIGN §12): the clairvoyant current
//! schedule, one current per control period chosen with the whole record known, on exactly
//! the plant and safety clamp of a run (Harvey, Gavin, Scruggs & Rinker 2014, "Determining
//! the physical limits on semi-active control performance: a tutorial").
//!
//! - [`forward`]: the discrete loop of `run` as a function of the schedule;
//! - [`adjoint`]: its exact gradient, one reverse sweep of the RK4 loop;
//! - [`coil`]: the coil's first-order lag (`[coil] tau_s`) between the schedule and the coil;
//! - [`objective`]: smoothed J2, J1 (sharpened in stages), their mix, a rate penalty;
//! - [`optimise`]: the box-constrained solver driver (PANOC, `optimization_engine`);
//! - [`replay`]: the schedule as a controller, run by the ordinary closed loop;
//! - [`bound`]: all of it from a [`Scenario`]: the best constant currents, several starts,
//!   the best schedule replayed into a [`Summary`].

pub mod adjoint;
pub mod coarse;
pub mod coil;
pub mod forward;
pub mod objective;
pub mod optimise;
pub mod replay;

use std::time::Instant;

use mre_model::{IsolatedPlant, Isolator};
use rayon::prelude::*;
use std::sync::atomic::AtomicBool;
use std::sync::Mutex;

use crate::error::{Error, Result};
use crate::report::{RunInfo, Summary};
use crate::scenario::Scenario;
use crate::sim::RunOutput;

pub use forward::{Plan, Trajectory};
pub use objective::{true_indices, Objective, Target};
pub use optimise::{projected_gradient_norm, IterRecord, Solution, SolverSettings, StopReason};
pub use replay::Replay;

/// The start that begins at the constant current best for the objective.
pub const BEST_CONSTANT: &str = "best-constant";

/// Settings of a bound.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundSettings {
    /// The index minimised.
    pub target: Target,
    /// Weight of the mean squared period-to-period variation of the schedule (objective
    /// units per A²; for a mix, the objective is in multiples of the best constants).
    pub rate_penalty: f64,
    /// Limits of each stage of each start.
    pub solver: SolverSettings,
    /// Starting schedules: [`BEST_CONSTANT`] or a controller name (its applied schedule).
    pub starts: Vec<String>,
    /// Scales of the smoothed peak, in stages, as fractions of the best constant's J1.
    pub j1_scales: Vec<f64>,
    /// Sharpness of the smoothed max over floors, `β·MS_ref` with `MS_ref` the best
    /// constant's largest mean square (so the smoothing adds at most `ln N / that` of it).
    pub j2_sharpness: f64,
    /// Coarse-to-fine levels of the first stage ([`coarse`]): periods per block, each
    /// dividing the one before, the last 1 (`[1]`: the fine problem only). The stage's time
    /// limit is shared equally among the levels.
    pub coarse_blocks: Vec<usize>,
}

impl Default for BoundSettings {
    fn default() -> Self {
        Self {
            target: Target::J2,
            rate_penalty: 0.0,
            solver: SolverSettings::default(),
            starts: vec![
                BEST_CONSTANT.into(),
                "sliding-mode".into(),
                "lqr-inverse".into(),
                "mpc-nn".into(),
            ],
            j1_scales: vec![0.03, 0.01, 0.004],
            j2_sharpness: 200.0,
            coarse_blocks: vec![16, 4, 1],
        }
    }
}

impl BoundSettings {
    /// Checks the settings; errors name the setting.
    pub fn validate(&self) -> Result<()> {
        if let Target::Mix { a, b } = self.target {
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && b >= 0.0 && a + b > 0.0) {
                return Err(Error::config(
                    "bound.weights",
                    format!("must be two finite weights >= 0, not both 0, got {a},{b}"),
                ));
            }
        }
        if !(self.rate_penalty.is_finite() && self.rate_penalty >= 0.0) {
            return Err(Error::config(
                "bound.rate_penalty",
                format!("must be a finite weight >= 0, got {}", self.rate_penalty),
            ));
        }
        if self.starts.is_empty() {
            return Err(Error::config("bound.starts", "needs at least one start"));
        }
        for s in &self.starts {
            if s != BEST_CONSTANT
                && (!mre_control::registry::is_known(s) || s == mre_control::registry::FIXED_BASE)
            {
                return Err(Error::config(
                    "bound.starts",
                    format!("`{s}` is neither `{BEST_CONSTANT}` nor a controller of the isolator"),
                ));
            }
        }
        if self.j1_scales.is_empty() || self.j1_scales.iter().any(|s| !(s.is_finite() && *s > 0.0))
        {
            return Err(Error::config(
                "bound.j1_scales",
                "must be one or more positive fractions of the best constant's J1",
            ));
        }
        if !(self.j2_sharpness.is_finite() && self.j2_sharpness > 0.0) {
            return Err(Error::config(
                "bound.j2_sharpness",
                "must be a positive number",
            ));
        }
        let cb = &self.coarse_blocks;
        if cb.last() != Some(&1)
            || cb.contains(&0)
            || cb.windows(2).any(|w| w[1] >= w[0] || w[0] % w[1] != 0)
        {
            return Err(Error::config(
                "bound.coarse_blocks",
                format!(
                    "must be decreasing periods per block, each dividing the one before, \
                     ending in 1 (e.g. 16,4,1), got {cb:?}"
                ),
            ));
        }
        if self.solver.max_iter == 0 || self.solver.max_time.is_zero() {
            return Err(Error::config(
                "bound.solver",
                "needs at least one iteration and a positive time limit",
            ));
        }
        Ok(())
    }
}

impl BoundSettings {
    /// Every setting as JSON (`bound.json`'s `settings`): objective (and mix weights), rate
    /// penalty, starts, the solver's limits per start and stage (`max_iter`, `max_time_s`,
    /// `pg_tol_a`), `coarse_blocks`, `lbfgs_memory`, `j1_scales`, `j2_sharpness`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::json!({
            "objective": self.target.name(),
            "rate_penalty": self.rate_penalty,
            "starts": self.starts,
            "max_iter": self.solver.max_iter,
            "max_time_s": self.solver.max_time.as_secs_f64(),
            "pg_tol_a": self.solver.pg_tol,
            "coarse_blocks": self.coarse_blocks,
            "lbfgs_memory": self.solver.lbfgs_memory,
            "j1_scales": self.j1_scales,
            "j2_sharpness": self.j2_sharpness,
        });
        if let Target::Mix { a, b } = self.target {
            v["weights"] = serde_json::json!([a, b]);
        }
        v
    }
}

/// A constant current and the index it gives.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ConstantBest {
    /// Current (A).
    pub current_a: f64,
    /// J1 (m/s²) at it.
    pub j1: f64,
    /// J2 (m/s²) at it.
    pub j2: f64,
}

/// What one start reached.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StartReport {
    /// Start name.
    pub start: String,
    /// True objective at the start (indices, not smoothed).
    pub objective_start: f64,
    /// True objective reached.
    pub objective: f64,
    /// True J1 reached (m/s²).
    pub j1: f64,
    /// True J2 reached (m/s²).
    pub j2: f64,
    /// Iterations over all stages.
    pub iterations: usize,
    /// Forward simulations.
    pub simulations: usize,
    /// Projected-gradient norm of the last stage at its answer (A).
    pub pg_norm: f64,
    /// Why the last stage stopped.
    pub stop: StopReason,
    /// Wall time (s).
    pub wall_time_s: f64,
}

/// The bound of one scenario.
#[derive(Debug, Clone)]
pub struct BoundResult {
    /// The index minimised.
    pub target: Target,
    /// The commanded schedule (A, one per period).
    pub commanded: Vec<f64>,
    /// The applied schedule (A, after the clamp).
    pub applied: Vec<f64>,
    /// Control period (s).
    pub ts: f64,
    /// The schedule replayed by the closed loop: its summary…
    pub summary: Summary,
    /// …and its run.
    pub run: RunOutput,
    /// Constant current best for J1 (sweep 0 to i_max in 0.25 A).
    pub best_j1: ConstantBest,
    /// Constant current best for J2.
    pub best_j2: ConstantBest,
    /// Every start, in order.
    pub starts: Vec<StartReport>,
    /// Index of the start kept.
    pub best_start: usize,
    /// Convergence of every start, in the order of `starts` (iterations numbered over each
    /// start's stages); the kept one is [`BoundResult::history`].
    pub histories: Vec<Vec<IterRecord>>,
    /// The settings the bound ran with.
    pub settings: BoundSettings,
    /// Wall time of the whole bound (s).
    pub wall_time_s: f64,
    /// Time constant of the coil lag the schedule went through (s; 0: none, the schedule
    /// after the clamp is the coil current).
    pub coil_tau_s: f64,
}

impl BoundResult {
    /// Convergence of the start kept.
    pub fn history(&self) -> &[IterRecord] {
        self.histories
            .get(self.best_start)
            .map_or(&[][..], Vec::as_slice)
    }

    /// True J1 of the schedule (m/s²).
    pub fn j1(&self) -> f64 {
        self.summary
            .peak_abs_accel_mps2
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }

    /// True J2 of the schedule (m/s²).
    pub fn j2(&self) -> f64 {
        self.summary
            .rms_abs_accel_mps2
            .iter()
            .copied()
            .fold(0.0, f64::max)
    }
}

/// What one start gives: its report, the schedule it reached and its solver history.
type StartOutcome = (StartReport, Vec<f64>, Vec<IterRecord>);

/// Progress of a bound: the start's name and its latest iteration.
/// The starts run in parallel, so the callback is called from several threads (one at a
/// time: it sits behind a lock).
pub type Progress<'a> = &'a mut (dyn FnMut(&str, &IterRecord) + Send);

/// Computes the bound of `sc` (1–6 floors).
pub fn bound(
    sc: &Scenario,
    settings: &BoundSettings,
    stop: Option<&AtomicBool>,
    progress: Progress<'_>,
) -> Result<BoundResult> {
    settings.validate()?;
    check_loop(sc)?;
    match sc.floors() {
        1 => bound_sized::<1>(sc, settings, stop, progress),
        2 => bound_sized::<2>(sc, settings, stop, progress),
        3 => bound_sized::<3>(sc, settings, stop, progress),
        4 => bound_sized::<4>(sc, settings, stop, progress),
        5 => bound_sized::<5>(sc, settings, stop, progress),
        6 => bound_sized::<6>(sc, settings, stop, progress),
        n => Err(Error::config(
            "structure.masses",
            format!("has {n} entries; a structure has 1 to 6 floors"),
        )),
    }
}

/// Refuses a scenario whose loop the bound cannot follow open-loop: sensor imperfections,
/// the coil's slew limit and faults. The coil's lag (`[coil] tau_s`) and a `[plant]`
/// mismatch are allowed: the first is a linear filter of the command ([`coil`]), the second
/// changes the plant, not the loop.
pub fn check_loop(sc: &Scenario) -> Result<()> {
    let cfg = sc.config();
    if cfg.sensors.is_perfect() && cfg.coil.slew_a_per_s == 0.0 && cfg.faults.is_empty() {
        return Ok(());
    }
    Err(Error::config(
        "sensors / coil.slew_a_per_s / faults",
        "the bound is an open-loop schedule on the ideal loop (the coil's lag aside): turn \
         off sensor imperfections, the coil's slew limit and faults ([coil] tau_s and a \
         [plant] mismatch are allowed)",
    ))
}

/// Replays the schedule `commanded` (A, one current per control period) through `run`'s own
/// loop on `plan`'s plant and clamp, and describes the run under the name `label`: the bound's
/// replay of its answer and `peak-figure`'s replay of a saved `schedule.csv`.
pub fn replay_in_loop<const N: usize>(
    sc: &Scenario,
    plan: &Plan<N>,
    commanded: Vec<f64>,
    label: &str,
) -> Result<(Summary, RunOutput)> {
    let cfg = sc.config();
    let mut replay = Replay::new(commanded, plan.clamp);
    let run = match plan.coil_lag {
        None => crate::sim::run_isolated(
            &plan.plant,
            &mut replay,
            sc.record(),
            sc.duration(),
            &cfg.sim,
        )?,
        // The closed loop's own coil (with `[coil] tau_s`, the only imperfection the bound
        // allows), as `closed_loop::run` builds it.
        Some(lag) => {
            let mut coil_cfg = cfg.clone();
            coil_cfg.coil.tau_s = lag.tau_s;
            let mut imp =
                crate::imperfect::Imperfect::<N>::new(&coil_cfg, plan.clamp.limits().i_max);
            crate::sim::run_isolated_with(
                &plan.plant,
                &mut replay,
                sc.record(),
                sc.duration(),
                &cfg.sim,
                Some(&mut imp),
            )?
        }
    };
    let info = RunInfo {
        controller: label.to_string(),
        record: sc.record().name.clone(),
        scale: sc.scale(),
        duration_s: sc.duration(),
        dt_s: cfg.sim.dt,
        ts_s: cfg.sim.ts,
        envelope_m: Some(plan.clamp.limits().envelope_m),
        pga_g: sc.record().pga_g(),
        masses: cfg.structure.masses.clone(),
        coil_resistance_ohm: Some(cfg.coil.resistance_ohm),
    };
    let mut summary = Summary::new(&info, &run);
    summary.warnings = sc.warnings().to_vec();
    Ok((summary, run))
}

/// The plant of a run of `sc` (the `[plant]` overrides applied) and the clamp's isolator.
pub fn plan_of<const N: usize>(sc: &Scenario) -> Result<Plan<N>> {
    let cfg = sc.config();
    let building = cfg.building::<N>()?;
    let isolator = cfg.isolator()?;
    let plant = if cfg.plant.is_nominal() {
        IsolatedPlant {
            building,
            isolator,
            btu: cfg.btu(building.total_mass())?,
        }
    } else {
        let p = cfg.plant.apply(cfg)?;
        let b = p.building::<N>()?;
        IsolatedPlant {
            building: b,
            isolator: p.isolator()?,
            btu: p.btu(b.total_mass())?,
        }
    };
    Ok(
        Plan::new(plant, isolator, sc.record(), sc.duration(), &cfg.sim)?
            .with_coil_lag(cfg.coil.tau_s),
    )
}

/// Constant-current sweep (0 to i_max in 0.25 A, as the suite's): the best for J1 and for J2
/// (ties to the lower current), and every (current, J1, J2) that did not diverge.
pub fn constant_sweep<const N: usize>(
    plan: &Plan<N>,
) -> Result<(ConstantBest, ConstantBest, Vec<ConstantBest>)> {
    let mut tr = Trajectory::default();
    let mut all = Vec::new();
    for i in crate::indices::sweep_currents(plan.i_max()) {
        plan.simulate(&vec![i; plan.periods()], &mut tr);
        if tr.diverged_at_s.is_none() {
            let (j1, j2) = true_indices(&tr.accel, N);
            all.push(ConstantBest {
                current_a: i,
                j1,
                j2,
            });
        }
    }
    let pick = |key: fn(&ConstantBest) -> f64| {
        all.iter()
            .copied()
            .fold(None::<ConstantBest>, |b, c| match b {
                Some(b) if key(&b) <= key(&c) => Some(b),
                _ => Some(c),
            })
    };
    match (pick(|c| c.j1), pick(|c| c.j2)) {
        (Some(a), Some(b)) => Ok((a, b, all)),
        _ => Err(Error::config(
            "record",
            "every constant current diverged on this record: no reference for the bound",
        )),
    }
}

/// The true objective of a schedule with true J1, J2 (m/s²).
fn true_objective(
    target: Target,
    j1: f64,
    j2: f64,
    b1: &ConstantBest,
    b2: &ConstantBest,
    penalty: f64,
) -> f64 {
    penalty
        + match target {
            Target::J2 => j2,
            Target::J1 => j1,
            Target::Mix { a, b } => a * j2 / b2.j2 + b * j1 / b1.j1,
        }
}

/// The smooth objectives of the stages of a target.
pub fn stages(settings: &BoundSettings, b1: &ConstantBest, b2: &ConstantBest) -> Vec<Objective> {
    let base = Objective {
        w_j2: 0.0,
        w_j1: 0.0,
        j2_beta: settings.j2_sharpness / (b2.j2 * b2.j2).max(1e-300),
        j1_scale: 1.0,
        rate_penalty: settings.rate_penalty,
    };
    let (w_j2, w_j1) = match settings.target {
        Target::J2 => (1.0, 0.0),
        Target::J1 => (0.0, 1.0),
        Target::Mix { a, b } => (a / b2.j2, b / b1.j1),
    };
    if !settings.target.uses_j1() {
        return vec![Objective { w_j2, ..base }];
    }
    settings
        .j1_scales
        .iter()
        .map(|f| Objective {
            w_j2,
            w_j1,
            j1_scale: f * b1.j1,
            ..base
        })
        .collect()
}

fn bound_sized<const N: usize>(
    sc: &Scenario,
    settings: &BoundSettings,
    stop: Option<&AtomicBool>,
    progress: Progress<'_>,
) -> Result<BoundResult> {
    let started = Instant::now();
    let plan = plan_of::<N>(sc)?;
    let (b1, b2, sweep) = constant_sweep(&plan)?;
    let objs = stages(settings, &b1, &b2);
    let k = plan.periods();
    let score = |u: &[f64], tr: &mut Trajectory<N>| -> Option<(f64, f64, f64)> {
        plan.simulate(u, tr);
        if tr.diverged_at_s.is_some() {
            return None;
        }
        let (j1, j2) = true_indices(&tr.accel, N);
        let pen = objs[0].rate_value(u);
        Some((
            true_objective(settings.target, j1, j2, &b1, &b2, pen),
            j1,
            j2,
        ))
    };
    let progress = Mutex::new(progress);
    // One start: its schedule, its report, its history and its true objective. The starts
    // are independent (each its own trajectory buffers), so they run in parallel and, with
    // an iteration limit, give the same numbers as one after the other.
    let one_start = |name: &String| -> Result<StartOutcome> {
        let mut tr = Trajectory::default();
        let t0 = Instant::now();
        let start: Vec<f64> = if name == BEST_CONSTANT {
            let c = sweep
                .iter()
                .min_by(|x, y| {
                    let fx = true_objective(settings.target, x.j1, x.j2, &b1, &b2, 0.0);
                    let fy = true_objective(settings.target, y.j1, y.j2, &b1, &b2, 0.0);
                    fx.total_cmp(&fy)
                })
                .map_or(0.0, |c| c.current_a);
            vec![c; k]
        } else {
            let (_, out) = sc.run(name)?;
            let r = plan.ratio;
            match &plan.coil_lag {
                None => (0..k)
                    .map(|j| {
                        out.trace
                            .current
                            .get(j * r)
                            .copied()
                            .flatten()
                            .unwrap_or(0.0)
                    })
                    .collect(),
                // The trace holds the lagged coil current: the controller's commands are
                // the lag inverted.
                Some(lag) => {
                    let coil: Vec<f64> =
                        out.trace.current.iter().map(|c| c.unwrap_or(0.0)).collect();
                    lag.commands_from_coil(&coil, r, k, plan.i_max())
                }
            }
        };
        let f_start = score(&start, &mut tr).map_or(f64::INFINITY, |s| s.0);
        let mut u = start.clone();
        let mut history = Vec::new();
        let (mut iters, mut sims, mut pg, mut why) = (0, 0, f64::INFINITY, StopReason::Iterations);
        // The first stage on its coarse-to-fine levels, the later ones on the fine problem.
        let levels = settings.coarse_blocks.len().max(1);
        let level_solver = SolverSettings {
            max_time: settings.solver.max_time / levels as u32,
            ..settings.solver
        };
        let runs = objs.iter().enumerate().flat_map(|(i, obj)| {
            let blocks: &[usize] = if i == 0 {
                &settings.coarse_blocks
            } else {
                &[1]
            };
            blocks.iter().map(move |&b| (i, obj, b))
        });
        for (stage, obj, block) in runs {
            // The history numbers gradient evaluations (more than iterations): go on from
            // the last one recorded, so a start's numbering rises over its levels and stages.
            let offset = history.len();
            let solver = if stage == 0 {
                level_solver
            } else {
                settings.solver
            };
            let sol = plan.minimise_blocked(obj, &u, block, &solver, stop, &mut |rec| {
                let rec = IterRecord {
                    iteration: rec.iteration + offset,
                    ..*rec
                };
                if let Ok(mut p) = progress.lock() {
                    p(name, &rec);
                }
            });
            history.extend(sol.history.iter().map(|r| IterRecord {
                iteration: r.iteration + offset,
                ..*r
            }));
            iters += sol.iterations;
            sims += sol.simulations;
            pg = sol.pg_norm;
            why = sol.stop;
            u = sol.u;
            if why == StopReason::Interrupted {
                break;
            }
        }
        let (mut f, mut j1, mut j2) =
            score(&u, &mut tr).unwrap_or((f64::INFINITY, f64::NAN, f64::NAN));
        if f > f_start {
            // The coarse levels hold block means of the start (a controller's schedule is
            // not blockwise constant), and a short budget may end above where it began:
            // the start itself is then the best schedule this start evaluated.
            (f, j1, j2) = score(&start, &mut tr).unwrap_or((f64::INFINITY, f64::NAN, f64::NAN));
            u = start;
        }
        // A start never reports worse than where it began (the solver keeps its best point,
        // but a smoothed objective can disagree with the true index).
        let report = StartReport {
            start: name.clone(),
            objective_start: f_start,
            objective: f,
            j1,
            j2,
            iterations: iters,
            simulations: sims,
            pg_norm: pg,
            stop: why,
            wall_time_s: t0.elapsed().as_secs_f64(),
        };
        Ok((report, u, history))
    };
    let outcomes: Vec<Result<StartOutcome>> = settings.starts.par_iter().map(one_start).collect();
    let mut reports = Vec::new();
    let mut histories = Vec::new();
    let mut best: Option<(usize, Vec<f64>, f64)> = None;
    for outcome in outcomes {
        let (report, u, history) = outcome?;
        let f = report.objective;
        reports.push(report);
        histories.push(history);
        // The first start with the lowest objective, in the order the starts were given.
        if best.as_ref().is_none_or(|b| f < b.2) {
            best = Some((reports.len() - 1, u, f));
        }
    }
    let mut tr = Trajectory::default();
    let Some((best_start, commanded, _)) = best else {
        return Err(Error::config("bound.starts", "no start was run"));
    };
    plan.simulate(&commanded, &mut tr);
    let applied = tr.applied.clone();
    let cfg = sc.config();
    let label = format!("clairvoyant-{}", settings.target.name());
    let (summary, run) = replay_in_loop(sc, &plan, commanded.clone(), &label)?;
    Ok(BoundResult {
        target: settings.target,
        commanded,
        applied,
        ts: cfg.sim.ts,
        summary,
        run,
        best_j1: b1,
        best_j2: b2,
        starts: reports,
        best_start,
        histories,
        settings: settings.clone(),
        wall_time_s: started.elapsed().as_secs_f64(),
        coil_tau_s: plan.coil_lag.map_or(0.0, |l| l.tau_s),
    })
}

/// The isolator of the safety clamp of a scenario (the controllers' model).
pub fn clamp_isolator(sc: &Scenario) -> Result<Isolator<f64>> {
    sc.config().isolator()
}
