//! The closed loop: a plant integrated by fixed-step RK4 at `dt`, a controller sampled every
//! `ts` with its command held in between (DESIGN §3), ground acceleration linearly interpolated.

use std::time::Instant;

use mre_control::{Command, Controller, Fallback, Measurement};
use mre_model::{Actuation, FixedBasePlant, IsolatedPlant, Plant, State};

use crate::config::SimSettings;
use crate::error::SimError;
use crate::imperfect::Imperfect;
use crate::record::GroundMotion;

/// Counters of what happened in the controller over a run: the one schema of the counters.
/// serde carries these names, unchanged, into `summary.json` (flattened into
/// [`Summary`](crate::report::Summary)), `suite.csv`, Python's `SimulationResult.counters`
/// and `load_result`; the C API's per-step flags (`MreDiag`) have the same names without
/// `_steps`. Each counter but `control_steps` and `solver_iterations` counts control steps.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Counters {
    /// Steps whose optimisation did not end solved.
    pub solver_failures: u64,
    /// Steps that used a fallback command.
    pub fallbacks: u64,
    /// Steps where the inverse model was asked outside its training range (`nn_out_of_range_steps`
    /// in summaries before issue 20).
    #[serde(alias = "nn_out_of_range_steps")]
    pub inverse_out_of_range_steps: u64,
    /// Steps where the semi-active band overrode the MPC's |u| or |Δu| bound.
    pub bounds_relaxed_steps: u64,
    /// Solver iterations, summed over the run.
    pub solver_iterations: u64,
    /// Steps where the safety clamp lowered the current.
    pub clamped_steps: u64,
    /// Steps the inverse handed to its fallback (the network's guard to the analytic inverse).
    pub inverse_handed_off_steps: u64,
    /// Steps whose inverse output was not finite (0 A given).
    pub inverse_not_finite_steps: u64,
    /// Steps where the energy rule lowered the current.
    pub current_lowered_steps: u64,
    /// Steps whose wanted force lay below the achievable band (two-stage controllers).
    pub saturated_low_steps: u64,
    /// Steps whose wanted force lay above the achievable band (two-stage controllers).
    pub saturated_high_steps: u64,
    /// Steps where the stroke guard lowered the current.
    pub stroke_guard_steps: u64,
    /// Control steps.
    pub control_steps: u64,
    /// Steps with a non-finite measurement.
    pub input_not_finite_steps: u64,
    /// Steps where the stroke fail-safe held the current at 0 A (issue 25).
    pub fail_safe_steps: u64,
    /// Steps whose command was 0 A (any controller).
    pub zero_current_steps: u64,
    /// Steps whose command was at the safe ceiling `I_safe(x) > 0` (any controller).
    pub ceiling_current_steps: u64,
}

impl Counters {
    /// The counters' names (the serde names), in alphabetical order.
    pub fn names() -> Vec<String> {
        match serde_json::to_value(Self::default()) {
            Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
            _ => Vec::new(),
        }
    }

    /// The counters as (name, value) pairs, in alphabetical order of the names.
    pub fn pairs(&self) -> Vec<(String, u64)> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m
                .into_iter()
                .map(|(k, v)| (k, v.as_u64().unwrap_or(0)))
                .collect(),
            _ => Vec::new(),
        }
    }
}

impl Counters {
    fn add(&mut self, c: &Command<f64>, ceiling: f64) {
        self.control_steps += 1;
        self.zero_current_steps += u64::from(c.current <= 0.0);
        self.ceiling_current_steps += u64::from(ceiling > 0.0 && c.current >= ceiling - 1e-12);
        let d = &c.diag;
        self.inverse_handed_off_steps += u64::from(d.inverse_handed_off);
        self.inverse_not_finite_steps += u64::from(d.inverse_not_finite);
        self.current_lowered_steps += u64::from(d.current_lowered);
        self.saturated_low_steps += u64::from(d.saturated_low);
        self.saturated_high_steps += u64::from(d.saturated_high);
        self.stroke_guard_steps += u64::from(d.stroke_guard);
        self.fail_safe_steps += u64::from(d.fail_safe);
        self.solver_failures += u64::from(!d.status.is_ok());
        self.fallbacks += u64::from(d.fallback != Fallback::None);
        self.inverse_out_of_range_steps += u64::from(d.inverse_out_of_range);
        self.clamped_steps += u64::from(d.clamped);
        self.input_not_finite_steps += u64::from(d.input_not_finite);
        self.bounds_relaxed_steps += u64::from(d.bounds_relaxed);
        self.solver_iterations += u64::from(d.iterations);
    }
}

/// The time histories of a run, one entry per plant step (columns of `timeseries.csv`).
///
/// The per-floor signals are stored row-major, `floors` values per step: row `k` of the
/// displacements is [`x_row(k)`](Self::x_row), floor `i` over time [`x_floor(i)`](Self::x_floor).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Number of floors (values per row of `x`, `v`, `a`).
    pub floors: usize,
    /// Time (s).
    pub t: Vec<f64>,
    /// Ground acceleration (m/s²).
    pub ag: Vec<f64>,
    /// Floor displacements relative to the ground (m), row-major.
    pub x: Vec<f64>,
    /// Floor velocities relative to the ground (m/s), row-major.
    pub v: Vec<f64>,
    /// Absolute floor accelerations (m/s²), row-major.
    pub a: Vec<f64>,
    /// Coil current (A); `None` on a fixed base.
    pub current: Vec<Option<f64>>,
    /// Desired isolator force (N), where a controller asks for one.
    pub f_desired: Vec<Option<f64>>,
    /// Isolator force produced (N); `None` on a fixed base.
    pub f_isolator: Vec<Option<f64>>,
}

impl Trace {
    fn with_capacity(floors: usize, n: usize) -> Self {
        Self {
            floors,
            t: Vec::with_capacity(n),
            ag: Vec::with_capacity(n),
            x: Vec::with_capacity(n * floors),
            v: Vec::with_capacity(n * floors),
            a: Vec::with_capacity(n * floors),
            current: Vec::with_capacity(n),
            f_desired: Vec::with_capacity(n),
            f_isolator: Vec::with_capacity(n),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether the trace has no rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    fn row<'a>(&self, data: &'a [f64], k: usize) -> &'a [f64] {
        &data[k * self.floors..(k + 1) * self.floors]
    }

    fn floor<'a>(&self, data: &'a [f64], i: usize) -> impl Iterator<Item = f64> + 'a {
        data.iter().skip(i).step_by(self.floors.max(1)).copied()
    }

    /// Displacements of every floor at row `k` (m).
    pub fn x_row(&self, k: usize) -> &[f64] {
        self.row(&self.x, k)
    }

    /// Velocities of every floor at row `k` (m/s).
    pub fn v_row(&self, k: usize) -> &[f64] {
        self.row(&self.v, k)
    }

    /// Absolute accelerations of every floor at row `k` (m/s²).
    pub fn a_row(&self, k: usize) -> &[f64] {
        self.row(&self.a, k)
    }

    /// Displacement of floor `i` (0-based) over time (m).
    pub fn x_floor(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        self.floor(&self.x, i)
    }

    /// Velocity of floor `i` (0-based) over time (m/s).
    pub fn v_floor(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        self.floor(&self.v, i)
    }

    /// Absolute acceleration of floor `i` (0-based) over time (m/s²).
    pub fn a_floor(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        self.floor(&self.a, i)
    }

    /// Drift of storey `i` (0-based; storey 0 is floor 1 − ground) over time (m).
    pub fn drift(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        (0..self.len()).map(move |k| {
            let x = self.x_row(k);
            if i == 0 {
                x[0]
            } else {
                x[i] - x[i - 1]
            }
        })
    }
}

/// What a run gives: its time histories, counters, divergence time and wall time.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Time histories.
    pub trace: Trace,
    /// Controller counters (all zero on a fixed base).
    pub counters: Counters,
    /// Time (s) at which the run diverged (non-finite state or stroke beyond the stop).
    pub diverged_at_s: Option<f64>,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
}

fn ground_triplet(g: &GroundMotion, t: f64, dt: f64) -> [f64; 3] {
    [g.accel_at(t), g.accel_at(t + 0.5 * dt), g.accel_at(t + dt)]
}

fn check_ground(g: &GroundMotion) -> Result<(), SimError> {
    if g.accel.is_empty() {
        return Err(SimError::Ground(format!("record {} is empty", g.name)));
    }
    if !(g.dt.is_finite() && g.dt > 0.0) {
        return Err(SimError::Ground(format!(
            "record {} has a bad time step {}",
            g.name, g.dt
        )));
    }
    if let Some(i) = g.accel.iter().position(|a| !a.is_finite()) {
        return Err(SimError::Ground(format!(
            "record {}: sample {i} is not finite",
            g.name
        )));
    }
    Ok(())
}

/// The number of plant steps of a run, bounded by `settings.max_steps` (checked before the
/// time series are allocated).
pub fn plant_steps(duration: f64, settings: &SimSettings) -> Result<usize, SimError> {
    let n = crate::limits::steps(duration, settings.dt, settings.max_steps).ok_or(
        SimError::TooManySteps {
            steps: (duration / settings.dt).round(),
            duration_s: duration,
            dt_s: settings.dt,
            max: settings.max_steps,
        },
    )?;
    // Bounded for the largest structure, so that the check needs no floor count.
    let bytes = (n as f64 + 1.0) * crate::limits::trace_bytes_per_step(mre_model::MAX_FLOORS);
    if bytes > crate::limits::MAX_TRACE_BYTES {
        return Err(SimError::TooMuchMemory {
            steps: n,
            duration_s: duration,
            dt_s: settings.dt,
            bytes,
        });
    }
    Ok(n)
}

/// Runs the fixed-base structure through the ground motion for `duration` (s).
pub fn run_fixed_base<const N: usize>(
    plant: &FixedBasePlant<f64, N>,
    ground: &GroundMotion,
    duration: f64,
    settings: &SimSettings,
) -> Result<RunOutput, SimError> {
    settings.validate()?;
    check_ground(ground)?;
    check_duration(duration)?;
    let start = Instant::now();
    let n = plant_steps(duration, settings)?;
    let mut trace = Trace::with_capacity(N, n + 1);
    let mut s = State::<f64, N>::rest();
    let act = Actuation::Force(0.0);
    let mut diverged = None;
    for k in 0..=n {
        let t = k as f64 * settings.dt;
        let ag = ground.accel_at(t);
        if !s.is_finite() {
            diverged = Some(t);
            break;
        }
        let a = plant.absolute_accel(&s, ag, act);
        push_row(&mut trace, t, ag, &s, &a, None, None, None);
        if k < n {
            s = plant.rk4_step(&s, settings.dt, ground_triplet(ground, t, settings.dt), act);
        }
    }
    Ok(RunOutput {
        trace,
        counters: Counters::default(),
        diverged_at_s: diverged,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Runs the isolated structure in closed loop with a controller for `duration` (s).
///
/// The controller sees the state and the ground acceleration at each control instant; its
/// current is held until the next one.
pub fn run_isolated<const N: usize>(
    plant: &IsolatedPlant<f64, N>,
    controller: &mut dyn Controller<f64, N>,
    ground: &GroundMotion,
    duration: f64,
    settings: &SimSettings,
) -> Result<RunOutput, SimError> {
    run_isolated_with(plant, controller, ground, duration, settings, None)
}

/// As [`run_isolated`], through the loop's imperfections when `imperfect` is given: the
/// controller sees [`Imperfect::measure`] of the state, the plant gets
/// [`Imperfect::current`] of the command (coil lag, slew limit, faults). With `None` the loop
/// is the ideal one, bit for bit.
/// A controller that reports [`halted`](Controller::halted) after a step (an external
/// controller that failed) ends the run there: the trace stops before that step's row.
pub fn run_isolated_with<const N: usize>(
    plant: &IsolatedPlant<f64, N>,
    controller: &mut dyn Controller<f64, N>,
    ground: &GroundMotion,
    duration: f64,
    settings: &SimSettings,
    mut imperfect: Option<&mut Imperfect<N>>,
) -> Result<RunOutput, SimError> {
    let ratio = settings.validate()?;
    check_ground(ground)?;
    check_duration(duration)?;
    let start = Instant::now();
    let n = plant_steps(duration, settings)?;
    let mut trace = Trace::with_capacity(N, n + 1);
    let mut counters = Counters::default();
    let mut s = State::<f64, N>::rest();
    let mut cmd = Command {
        current: 0.0,
        force_desired: None,
        diag: Default::default(),
    };
    let mut diverged = None;
    controller.reset();
    for k in 0..=n {
        let t = k as f64 * settings.dt;
        let ag = ground.accel_at(t);
        if !s.is_finite() || s.x[0].abs() > settings.stop_stroke_m {
            diverged = Some(t);
            break;
        }
        if k % ratio == 0 {
            let m = Measurement { t, state: s, ag };
            cmd = match imperfect.as_deref_mut() {
                Some(imp) => controller.step(&imp.measure(&m)),
                None => controller.step(&m),
            };
            counters.add(&cmd, plant.isolator.safe_current(s.x[0]));
            if controller.halted() {
                break;
            }
        }
        let current = match imperfect.as_deref_mut() {
            Some(imp) => imp.current(t, cmd.current, settings.dt),
            None => cmd.current,
        };
        let act = Actuation::Current(current);
        let a = plant.absolute_accel(&s, ag, act);
        let f_iso = plant.isolator_force(&s, act);
        let current = Some(current);
        push_row(
            &mut trace,
            t,
            ag,
            &s,
            &a,
            current,
            cmd.force_desired,
            Some(f_iso),
        );
        if k < n {
            s = plant.rk4_step(&s, settings.dt, ground_triplet(ground, t, settings.dt), act);
        }
    }
    Ok(RunOutput {
        trace,
        counters,
        diverged_at_s: diverged,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

fn check_duration(duration: f64) -> Result<(), SimError> {
    if duration.is_finite() && duration > 0.0 {
        Ok(())
    } else {
        Err(SimError::NotPositive {
            what: "duration (s)",
            value: duration,
        })
    }
}

#[allow(clippy::too_many_arguments)]
fn push_row<const N: usize>(
    tr: &mut Trace,
    t: f64,
    ag: f64,
    s: &State<f64, N>,
    a: &nalgebra::SVector<f64, N>,
    current: Option<f64>,
    f_desired: Option<f64>,
    f_isolator: Option<f64>,
) {
    tr.t.push(t);
    tr.ag.push(ag);
    tr.x.extend(s.x.iter());
    tr.v.extend(s.v.iter());
    tr.a.extend(a.iter());
    tr.current.push(current);
    tr.f_desired.push(f_desired);
    tr.f_isolator.push(f_isolator);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_checked() {
        assert_eq!(SimSettings::default().validate(), Ok(5));
        let bad = SimSettings {
            ts: 4.5e-3,
            ..Default::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(SimError::PeriodNotMultiple { .. })
        ));
        let bad = SimSettings {
            dt: -1.0,
            ..Default::default()
        };
        assert!(matches!(bad.validate(), Err(SimError::NotPositive { .. })));
    }
}
