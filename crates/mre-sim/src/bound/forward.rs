//! The plant of a run as a function of the current schedule (DESIGN §12).
//!
//! One current `u_j ∈ [0, i_max]` (A) per control period `j`; at the start of the period
//! (plant step `k = j·r`, `r = ts/dt`) it is passed through the safety clamp of every
//! controller, `I_j = min(u_j, I_safe(x_r1(t_k)))`, and held over the period. The plant is
//! integrated by the same RK4 step (the same code) as [`crate::sim::run_isolated`], with the
//! ground acceleration at `t`, `t + dt/2`, `t + dt` from the same interpolation, so the
//! trajectory here and the trajectory of `run` with a replay controller are the same numbers.
//! With `[coil] tau_s` ([`Plan::coil_lag`]) the clamped schedule is the command and the coil
//! current of every plant step follows it through the closed loop's own first-order lag
//! ([`super::coil`]).

use mre_model::{Actuation, IsolatedPlant, Isolator, Plant, State};

use super::coil::CoilLag;

use crate::config::SimSettings;
use crate::error::SimError;
use crate::record::GroundMotion;

/// The discrete problem: plant, clamp, steps and the ground acceleration at every instant
/// the integrator needs it.
#[derive(Debug, Clone)]
pub struct Plan<const N: usize> {
    /// The plant integrated (may differ from the controllers' model under `[plant]`).
    pub plant: IsolatedPlant<f64, N>,
    /// The isolator model whose safety clamp `I_safe(x)` applies the current (the one every
    /// controller clamps with).
    pub clamp: Isolator<f64>,
    /// Plant step (s).
    pub dt: f64,
    /// Plant steps per control period (`ts / dt`).
    pub ratio: usize,
    /// Plant steps of the run (`n`; the trace has `n + 1` rows).
    pub steps: usize,
    /// Stroke (m) beyond which the run is declared diverged.
    pub stop_stroke_m: f64,
    /// The coil's first-order lag (`[coil] tau_s`), `None` for the instantaneous coil: then
    /// the schedule (after the clamp) is the coil current; with it, the command the coil
    /// follows ([`super::coil`]).
    pub coil_lag: Option<CoilLag>,
    /// Ground acceleration at each row `t_k = k·dt` (m/s²), `n + 1` values.
    pub(crate) ag_row: Vec<f64>,
    /// Ground acceleration at `t_k + dt/2` (m/s²), `n` values.
    pub(crate) ag_mid: Vec<f64>,
    /// Ground acceleration at `t_k + dt` (m/s²), `n` values.
    pub(crate) ag_end: Vec<f64>,
}

/// One simulated schedule: states, accelerations, the applied currents and where the clamp
/// bound.
#[derive(Debug, Clone, Default)]
pub struct Trajectory<const N: usize> {
    /// State at every row (`n + 1`, fewer if the run diverged).
    pub states: Vec<State<f64, N>>,
    /// The inner RK4 stage states `[y2, y3, y4]` of every step (`n`), kept for the adjoint
    /// sweep so that it does not evaluate the dynamics again.
    pub stages: Vec<[State<f64, N>; 3]>,
    /// Absolute floor accelerations (m/s²), row-major, `N` per row.
    pub accel: Vec<f64>,
    /// Applied current of every period (A), after the clamp: with a coil lag, the command
    /// the coil follows over the period.
    pub applied: Vec<f64>,
    /// With a coil lag: the coil current over every plant step (A, `n + 1`); empty without.
    pub coil: Vec<f64>,
    /// Per period: `Some(dI_safe/dx_r1)` (A/m) where the clamp set the current, `None` where
    /// the commanded current passed.
    pub clamp_slope: Vec<Option<f64>>,
    /// Time (s) at which the run diverged (non-finite state or stroke beyond the stop).
    pub diverged_at_s: Option<f64>,
}

impl<const N: usize> Trajectory<N> {
    /// Rows simulated.
    pub fn rows(&self) -> usize {
        self.states.len()
    }
}

impl<const N: usize> Plan<N> {
    /// The plan of a run of `duration` (s) on `ground` with the step sizes of `settings`.
    pub fn new(
        plant: IsolatedPlant<f64, N>,
        clamp: Isolator<f64>,
        ground: &GroundMotion,
        duration: f64,
        settings: &SimSettings,
    ) -> Result<Self, SimError> {
        let ratio = settings.validate()?;
        if ground.accel.is_empty() || ground.accel.iter().any(|a| !a.is_finite()) {
            return Err(SimError::Ground(format!(
                "record {} is empty or has a non-finite sample",
                ground.name
            )));
        }
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SimError::NotPositive {
                what: "duration (s)",
                value: duration,
            });
        }
        let n = crate::sim::plant_steps(duration, settings)?;
        let dt = settings.dt;
        // The same calls as the loop's `ground_triplet` and row value.
        let ag_row = (0..=n).map(|k| ground.accel_at(k as f64 * dt)).collect();
        let ag_mid = (0..n)
            .map(|k| ground.accel_at(k as f64 * dt + 0.5 * dt))
            .collect();
        let ag_end = (0..n)
            .map(|k| ground.accel_at(k as f64 * dt + dt))
            .collect();
        Ok(Self {
            plant,
            clamp,
            dt,
            ratio,
            steps: n,
            stop_stroke_m: settings.stop_stroke_m,
            coil_lag: None,
            ag_row,
            ag_mid,
            ag_end,
        })
    }

    /// The same plan with the coil's first-order lag of time constant `tau_s` (s; 0: the
    /// instantaneous coil).
    pub fn with_coil_lag(mut self, tau_s: f64) -> Self {
        self.coil_lag = CoilLag::new(tau_s, self.dt);
        self
    }

    /// Number of control periods `K = ⌊n / r⌋ + 1` (one current each).
    pub fn periods(&self) -> usize {
        self.steps / self.ratio + 1
    }

    /// Largest current (A).
    pub fn i_max(&self) -> f64 {
        self.clamp.limits().i_max
    }

    /// Slope `dI_safe/dx` (A/m) of the safe current where it lies strictly inside
    /// `(0, i_max)`: the implicit derivative of its defining root `g(I, x) = 0`,
    /// `g = k0(1 − r) + k1·I + 3x²(α0 + α1·I + α2·I²)`; 0 elsewhere.
    pub fn safe_slope(&self, x: f64, i_safe: f64) -> f64 {
        if !(i_safe > 0.0 && i_safe < self.i_max()) {
            return 0.0;
        }
        let p = self.clamp.clamp_params();
        let alpha = p.alpha0 + (p.alpha1 + p.alpha2 * i_safe) * i_safe;
        let dg_dx = 6.0 * x * alpha;
        let dg_di = p.k1 + 3.0 * x * x * (p.alpha1 + 2.0 * p.alpha2 * i_safe);
        if dg_di == 0.0 {
            0.0
        } else {
            -dg_dx / dg_di
        }
    }

    /// Simulates schedule `u` (A, one per period, in `[0, i_max]`) into `tr`.
    ///
    /// # Panics
    /// If `u` does not have [`periods`](Self::periods) entries (a programming error).
    pub fn simulate(&self, u: &[f64], tr: &mut Trajectory<N>) {
        assert_eq!(u.len(), self.periods(), "one current per control period");
        let n = self.steps;
        tr.states.clear();
        tr.stages.clear();
        tr.accel.clear();
        tr.applied.clear();
        tr.clamp_slope.clear();
        tr.coil.clear();
        tr.diverged_at_s = None;
        tr.states.reserve(n + 1);
        tr.stages.reserve(n);
        tr.accel.reserve((n + 1) * N);
        let (h, half, sixth) = (self.dt, self.dt * 0.5, self.dt / 6.0);
        let pl = &self.plant;
        let mut s = State::<f64, N>::rest();
        let mut current = 0.0;
        let mut coil = 0.0;
        let i_max = self.i_max();
        for k in 0..=n {
            if !s.is_finite() || s.x[0].abs() > self.stop_stroke_m {
                tr.diverged_at_s = Some(k as f64 * self.dt);
                break;
            }
            if k % self.ratio == 0 {
                let uj = u[k / self.ratio];
                let is = self.clamp.safe_current(s.x[0]);
                // As the replay controller: `Isolator::clamp_current`.
                current = self.clamp.clamp_current_to(uj, is);
                tr.applied.push(current);
                // The clamp sets the current where the command exceeds I_safe (the current
                // then follows x_r1), or where a command below 0 is raised to 0.
                tr.clamp_slope.push(if uj > is {
                    Some(self.safe_slope(s.x[0], is))
                } else if uj < 0.0 {
                    Some(0.0)
                } else {
                    None
                });
            }
            let act = match &self.coil_lag {
                // The closed loop's coil: one lag step per plant step, row `n` included.
                Some(lag) => {
                    coil = lag.step(coil, current, i_max);
                    tr.coil.push(coil);
                    Actuation::Current(coil)
                }
                None => Actuation::Current(current),
            };
            let ag = self.ag_row[k];
            tr.states.push(s);
            // `Plant::absolute_accel` is `derivative(s, a_g(t_k)).v + a_g` and the step's
            // first stage is the same derivative: computed once, the same numbers.
            let k1 = pl.derivative(&s, ag, act);
            tr.accel.extend(k1.v.add_scalar(ag).iter());
            if k < n {
                // `Plant::rk4_step`, operation for operation (so the trajectory is the one
                // of `run`, bit for bit), keeping the stage states.
                let y2 = State {
                    x: s.x + k1.x * half,
                    v: s.v + k1.v * half,
                };
                let k2 = pl.derivative(&y2, self.ag_mid[k], act);
                let y3 = State {
                    x: s.x + k2.x * half,
                    v: s.v + k2.v * half,
                };
                let k3 = pl.derivative(&y3, self.ag_mid[k], act);
                let y4 = State {
                    x: s.x + k3.x * h,
                    v: s.v + k3.v * h,
                };
                let k4 = pl.derivative(&y4, self.ag_end[k], act);
                tr.stages.push([y2, y3, y4]);
                s = State {
                    x: s.x + (k1.x + k2.x * 2.0 + k3.x * 2.0 + k4.x) * sixth,
                    v: s.v + (k1.v + k2.v * 2.0 + k3.v * 2.0 + k4.v) * sixth,
                };
            }
        }
    }
}
