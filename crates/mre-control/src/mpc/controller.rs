//! The MPC primary law: each period, the condensed QP gives the desired isolator force.
//!
//! Failure handling (DESIGN §5.1): a step whose QP is not solved (iteration cap, numerical
//! trouble, an empty band row) never leaves the loop without a command. In `horizon` band mode
//! an infeasible QP is first solved again with the first move's band only. Then the law falls
//! back to
//! the last good plan's next move (clamped to `±u_max`), and once that plan is used up, to the
//! passive force (what the isolator gives at 0 A plus the rolling resistance). Each such step
//! counts in [`Mpc::failures`] and [`Mpc::fallbacks`] and is flagged in the diagnostics.

use core::borrow::Borrow;

use mre_model::{c, Btu, Isolator, Real, ShearBuilding};
use nalgebra::{SMatrix, SVector};

use super::fixed::{FixedOptions, FixedQp};
use super::prediction::{OutputWeights, Prediction};
use super::qp::{CondensedQp, QpSolution, QpSolver, QpStep};
use super::settings::{BandMode, MpcError, MpcSettings, Preview};
use crate::controller::{Diagnostics, Fallback, Measurement, SolveStatus};
use crate::two_stage::PrimaryLaw;

/// The constrained MPC over `N` future forces for an `F`-floor building (`S = 2F` states),
/// solved by backend `B`, with the condensed prediction held as `P`: by value (the default,
/// built from the settings), or borrowed (`&'static Prediction`, constants precomputed on the
/// host and kept in flash, see [`Mpc::from_parts`]).
///
/// Storage by lifetime: the prediction (setup, read-only), the step's QP data ([`QpStep`],
/// no Hessian), the solver's workspace, the last good plan.
#[derive(Debug, Clone)]
pub struct Mpc<T, const F: usize, const S: usize, const N: usize, B, P = Prediction<T, F, S, N>> {
    pred: P,
    qp: QpStep<T, N>,
    sol: QpSolution<T, N>,
    solver: B,
    isolator: Isolator<T>,
    btu: Btu<T>,
    u_max: T,
    du_max: T,
    band: BandMode,
    preview: Preview,
    relax_rate: bool,
    rate_relaxed: u64,
    horizon_retries: u64,
    /// Whether the last step moved box rows `1..N` or rate rows off their setup values
    /// (`±u_max`, `±du_max`, written once at setup): only then are they written again.
    boxes_moved: bool,
    rates_moved: bool,
    /// Wall time of the last solve, by our own clock (Clarabel's `solve_time` includes setup).
    /// Feature `solve-timing` only (off by default and on the MCU: two clock reads a step).
    #[cfg(feature = "solve-timing")]
    solve_time: std::time::Duration,
    /// Last good plan, the state and preview it was made from, and how many periods ago.
    plan: [T; N],
    plan_z0: SVector<T, S>,
    plan_w: T,
    plan_age: usize,
    have_plan: bool,
    /// Force applied over the last period (N), if known.
    last_applied: Option<T>,
    failures: u64,
    fallbacks: u64,
}

/// The MPC on the fixed-size solver (`no_std`, heap-free).
pub type FixedMpc<T, const F: usize, const S: usize, const N: usize> =
    Mpc<T, F, S, N, FixedQp<T, N>>;

impl<T: Real, const F: usize, const S: usize, const N: usize> FixedMpc<T, F, S, N> {
    /// The MPC with the fixed-size solver. The settings' horizon must equal `N`.
    pub fn fixed(
        settings: &MpcSettings,
        building: &ShearBuilding<T, F>,
        isolator: Isolator<T>,
        btu: Btu<T>,
    ) -> Result<Self, MpcError> {
        let opts = FixedOptions::<T>::from_settings(settings);
        Self::with_solver(settings, building, isolator, btu, |h| FixedQp::new(h, opts))
    }
}

impl<T: Real> FixedOptions<T> {
    /// The options the settings describe: `max_iter`, and the tolerance
    /// `max(feas_tol, 100 ε_T) · u_max`.
    pub fn from_settings(settings: &MpcSettings) -> Self {
        let tol_frac = settings
            .feas_tol
            .max(100.0 * mre_model::real::to_f64(T::default_epsilon()));
        Self {
            max_iter: settings.max_iter,
            tol: c::<T>(tol_frac * settings.u_max),
        }
    }
}

/// The MPC on the fixed-size solver with its setup borrowed (constants in flash): nothing of
/// the setup is computed or copied at construction.
pub type StaticFixedMpc<T, const F: usize, const S: usize, const N: usize> =
    Mpc<T, F, S, N, FixedQp<T, N, &'static SMatrix<T, N, N>>, &'static Prediction<T, F, S, N>>;

impl<T: Real, const F: usize, const S: usize, const N: usize, B: QpSolver<T, N>>
    Mpc<T, F, S, N, B>
{
    /// Builds the prediction and QP, then the solver from the Hessian by `make`.
    /// Checks the settings (and that their horizon is `N`, and `S = 2F`).
    pub fn with_solver(
        settings: &MpcSettings,
        building: &ShearBuilding<T, F>,
        isolator: Isolator<T>,
        btu: Btu<T>,
        make: impl FnOnce(&SMatrix<T, N, N>) -> Result<B, MpcError>,
    ) -> Result<Self, MpcError> {
        let mut s = *settings;
        // The backend is chosen by the type here, not by the setting.
        s.backend = super::settings::MpcBackend::Fixed;
        s.validate()?;
        if settings.horizon != N {
            return Err(MpcError::Horizon {
                got: settings.horizon,
                expected: "the const-generic horizon N of the Mpc type",
            });
        }
        let ss = building.state_space::<S>(mre_model::BaseCondition::Isolated)?;
        let model = mre_model::zoh(&ss, c::<T>(settings.ts))?;
        let pred = Prediction::new(model, OutputWeights::from_settings(settings));
        let solver = make(&pred.h)?;
        Ok(Self::assemble(settings, pred, solver, isolator, btu))
    }
}

impl<T, const F: usize, const S: usize, const N: usize, B, P> Mpc<T, F, S, N, B, P>
where
    T: Real,
    B: QpSolver<T, N>,
    P: Borrow<Prediction<T, F, S, N>>,
{
    /// The MPC from a prediction condensed elsewhere (on the host: constants generated like
    /// the network weights, e.g. [`super::default_setup`]) and a solver set up with its
    /// Hessian. Checks the settings, and that the prediction was made for them: its period
    /// and weights must be those of the settings (else [`MpcError::SetupMismatch`]). Nothing
    /// is condensed or factorised here: the construction is a few copies.
    #[inline]
    pub fn from_parts(
        settings: &MpcSettings,
        prediction: P,
        solver: B,
        isolator: Isolator<T>,
        btu: Btu<T>,
    ) -> Result<Self, MpcError> {
        let mut s = *settings;
        s.backend = super::settings::MpcBackend::Fixed;
        s.validate()?;
        if settings.horizon != N {
            return Err(MpcError::Horizon {
                got: settings.horizon,
                expected: "the const-generic horizon N of the Mpc type",
            });
        }
        let p = prediction.borrow();
        if p.model.ts != c::<T>(settings.ts) {
            return Err(MpcError::SetupMismatch("control period ts"));
        }
        if p.weights != OutputWeights::from_settings(settings) {
            return Err(MpcError::SetupMismatch("output weights"));
        }
        Ok(Self::assemble(settings, prediction, solver, isolator, btu))
    }

    #[inline]
    fn assemble(
        settings: &MpcSettings,
        pred: P,
        solver: B,
        isolator: Isolator<T>,
        btu: Btu<T>,
    ) -> Self {
        let (u_max, du_max) = (c::<T>(settings.u_max), c::<T>(settings.du_max));
        Self {
            qp: QpStep::new(u_max, du_max),
            pred,
            sol: QpSolution::default(),
            solver,
            isolator,
            btu,
            u_max,
            du_max,
            band: settings.band,
            preview: settings.preview,
            relax_rate: settings.relax_rate_to_band,
            rate_relaxed: 0,
            horizon_retries: 0,
            boxes_moved: false,
            rates_moved: false,
            #[cfg(feature = "solve-timing")]
            solve_time: std::time::Duration::ZERO,
            plan: [T::zero(); N],
            plan_z0: SVector::zeros(),
            plan_w: T::zero(),
            plan_age: 0,
            have_plan: false,
            last_applied: None,
            failures: 0,
            fallbacks: 0,
        }
    }

    /// The condensed prediction (Hessian, maps to `g`, the discrete model).
    pub fn prediction(&self) -> &Prediction<T, F, S, N> {
        self.pred.borrow()
    }

    /// The QP of the last step with the setup's Hessian, as plain data (a copy; its data even
    /// if the solve failed).
    pub fn last_qp(&self) -> CondensedQp<T, N> {
        CondensedQp::from_step(self.prediction().h, &self.qp)
    }

    /// The step data of the last step's QP (no Hessian).
    pub fn last_step(&self) -> &QpStep<T, N> {
        &self.qp
    }

    /// The solver's answer at the last step.
    pub fn last_solution(&self) -> &QpSolution<T, N> {
        &self.sol
    }

    /// The last good plan `u_0 … u_{N−1}` (N) and how many periods ago it was made
    /// (0: this step's), or `None` before the first good solve.
    pub fn predicted_plan(&self) -> Option<(&[T; N], usize)> {
        self.have_plan.then_some((&self.plan, self.plan_age))
    }

    /// The states `z_1 … z_N` the last good plan predicts from the state it was made at
    /// (relative displacements then velocities, m and m/s; zeros before the first good plan).
    /// Simulated on demand.
    pub fn predicted_states(&self) -> [SVector<T, S>; N] {
        let mut traj = [SVector::zeros(); N];
        if self.have_plan {
            self.prediction()
                .simulate(&self.plan_z0, self.plan_w, &self.plan, &mut traj);
        }
        traj
    }

    /// The solver.
    pub fn solver(&self) -> &B {
        &self.solver
    }

    /// Steps whose QP was not solved.
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// Steps that used a fallback command.
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks
    }

    /// Steps in `horizon` band mode whose QP was infeasible and was solved again with the
    /// first move's band only.
    pub fn horizon_retries(&self) -> u64 {
        self.horizon_retries
    }

    /// Wall time of the last step's solve(s) (feature `solve-timing`; measured with
    /// `Instant`).
    #[cfg(feature = "solve-timing")]
    pub fn last_solve_time(&self) -> std::time::Duration {
        self.solve_time
    }

    /// Steps whose first move was pinned to the band edge because the band had moved more
    /// than `du_max` away from the last force (see `MpcSettings::relax_rate_to_band`).
    pub fn rate_relaxed(&self) -> u64 {
        self.rate_relaxed
    }

    /// Passive force (N): the isolator at 0 A plus the rolling resistance.
    fn passive(&self, x: T, v: T) -> T {
        self.isolator.force(x, v, T::zero()) + self.btu.force(v)
    }

    /// Whole-isolator force band `[F_min, F_max]` (N) at deflection `x`, velocity `v`.
    fn band_at(&self, x: T, v: T) -> (T, T) {
        self.band_within(x, v, self.isolator.safe_current(x))
    }

    /// As [`band_at`](Self::band_at) with the safe current `i_safe` (A) at `x` known.
    fn band_within(&self, x: T, v: T, i_safe: T) -> (T, T) {
        let (lo, hi) = self.isolator.band_over(x, v, T::zero(), i_safe);
        let f = self.btu.force(v);
        (lo + f, hi + f)
    }

    /// Fills the QP data of this step; `i_safe` (A) is the safe current at `z0[0]`.
    ///
    /// The bounds `±u_max`, `±du_max` are written at setup ([`QpStep::new`]); a step rewrites
    /// only the rows the previous step moved (row 0 always).
    fn build_qp(&mut self, z0: &SVector<T, S>, w: T, u_prev: T, band: BandMode, i_safe: T) {
        self.pred
            .borrow()
            .linear_term(z0, w, u_prev, &mut self.qp.g);
        if self.boxes_moved {
            for j in 1..N {
                self.qp.lo[j] = -self.u_max;
                self.qp.hi[j] = self.u_max;
            }
            self.boxes_moved = false;
        }
        if self.rates_moved {
            for j in 1..N {
                self.qp.rate_lo[j] = -self.du_max;
                self.qp.rate_hi[j] = self.du_max;
            }
            self.rates_moved = false;
        }
        self.qp.lo[0] = (-self.u_max).max(u_prev - self.du_max);
        self.qp.hi[0] = self.u_max.min(u_prev + self.du_max);
        if band == BandMode::None {
            if self.qp.lo[0] > self.qp.hi[0] && self.relax_rate {
                // The force applied last period lies beyond u_max by more than Δu_max (the
                // device's cubic stiffening at a large stroke): no move within the rate bound
                // is inside the box. Pin u_0 to the box point nearest it.
                let pin = u_prev.max(-self.u_max).min(self.u_max);
                self.qp.lo[0] = pin;
                self.qp.hi[0] = pin;
                self.rate_relaxed += 1;
            }
            return;
        }
        let (blo, bhi) = self.band_within(z0[0], z0[F], i_safe);
        let (lo, hi) = (self.qp.lo[0].max(blo), self.qp.hi[0].min(bhi));
        if lo <= hi || !self.relax_rate {
            self.qp.lo[0] = lo;
            self.qp.hi[0] = hi;
        } else {
            // The band has moved more than Δu_max away from u_{−1} (its passive part k·x + c·v
            // follows the motion), or lies beyond ±u_max (the passive force at a large
            // stroke): the band is physics and wins. Pin u_0 to the band point nearest
            // u_{−1}, the smallest change the device can make.
            let pin = u_prev.max(blo).min(bhi);
            self.qp.lo[0] = pin;
            self.qp.hi[0] = pin;
            self.rate_relaxed += 1;
        }
        if self.relax_rate {
            // Keep a constant plan from u_0 feasible: later boxes reach the first row.
            let (lo0, hi0) = (self.qp.lo[0], self.qp.hi[0]);
            self.boxes_moved = true;
            for j in 1..N {
                self.qp.lo[j] = self.qp.lo[j].min(lo0);
                self.qp.hi[j] = self.qp.hi[j].max(hi0);
            }
        }
        if band == BandMode::Horizon && self.have_plan {
            // Move j applies from t_{k+j}. Its band is taken at the state that the old plan,
            // shifted to now (its move age + 1 + j, the last one held), predicts from the
            // present measured state: the constraints move with the plan every step.
            let mut shifted = [T::zero(); N];
            for (j, u) in shifted.iter_mut().enumerate() {
                *u = self.plan[(j + self.plan_age + 1).min(N - 1)];
            }
            let mut traj = [SVector::<T, S>::zeros(); N];
            self.prediction().simulate(z0, w, &shifted, &mut traj);
            self.boxes_moved = true;
            for j in 1..N {
                // traj[j − 1] = z_{k+j}, the state when move j starts.
                let z = &traj[j - 1];
                let (blo, bhi) = self.band_at(z[0], z[F]);
                let (lo, hi) = (self.qp.lo[j].max(blo), self.qp.hi[j].min(bhi));
                if lo <= hi || !self.relax_rate {
                    self.qp.lo[j] = lo;
                    self.qp.hi[j] = hi;
                } else {
                    self.qp.lo[j] = blo;
                    self.qp.hi[j] = bhi;
                }
            }
            if self.relax_rate {
                // The band's passive part follows the motion and may move faster than du_max:
                // widen each rate row just enough that the plan "u_j = u_{j−1} projected on
                // row j" is feasible, so the QP always has a solution (the band wins, as for
                // the first move).
                let mut widened = false;
                for j in 1..N {
                    let up = self.qp.lo[j] - self.qp.lo[j - 1];
                    let down = self.qp.hi[j] - self.qp.hi[j - 1];
                    if up > self.qp.rate_hi[j] {
                        self.qp.rate_hi[j] = up;
                        widened = true;
                    }
                    if down < self.qp.rate_lo[j] {
                        self.qp.rate_lo[j] = down;
                        widened = true;
                    }
                }
                self.rate_relaxed += u64::from(widened);
                self.rates_moved |= widened;
            }
        }
    }

    /// Solves the QP in `self.qp` (an empty row is infeasible without calling the solver).
    fn solve(&mut self) {
        #[cfg(feature = "solve-timing")]
        let t0 = std::time::Instant::now();
        if self.qp.empty_row().is_some() {
            self.sol.status = SolveStatus::Infeasible;
            self.sol.iterations = 0;
        } else {
            self.solver.solve_step_data(&self.qp, &mut self.sol);
        }
        #[cfg(feature = "solve-timing")]
        {
            self.solve_time = t0.elapsed();
        }
    }

    /// One step; `i_safe` (A) is the safe current at the measured deflection (computed by
    /// the caller when it is given, here otherwise).
    fn step(&mut self, m: &Measurement<T, F>, i_safe: Option<T>) -> (T, Diagnostics) {
        let mut diag = Diagnostics::default();
        let relaxed_before = self.rate_relaxed;
        if !m.is_finite() {
            // Nothing sensible can be predicted: ask for no force and flag it.
            self.failures += 1;
            self.fallbacks += 1;
            self.last_applied = None;
            diag.status = SolveStatus::NumericalError;
            diag.fallback = Fallback::Passive;
            diag.input_not_finite = true;
            return (T::zero(), diag);
        }
        let mut z0 = SVector::<T, S>::zeros();
        for i in 0..F {
            z0[i] = m.state.x[i];
            z0[F + i] = m.state.v[i];
        }
        let (x, v) = (m.state.x[0], m.state.v[0]);
        let w = match self.preview {
            Preview::Zero => T::zero(),
            Preview::Hold => m.ag,
        };
        let u_prev = match self.last_applied {
            Some(u) => u,
            None => self.passive(x, v).max(-self.u_max).min(self.u_max),
        };
        let i_safe = match i_safe {
            Some(i) => i,
            None => self.isolator.safe_current(x),
        };
        self.build_qp(&z0, w, u_prev, self.band, i_safe);
        self.solve();
        let mut iterations = self.sol.iterations;
        if self.band == BandMode::Horizon && self.sol.status == SolveStatus::Infeasible {
            // The bands along the old prediction need not be reachable from one another
            // within Δu_max: keep the first move's band only before falling back.
            self.horizon_retries += 1;
            self.build_qp(&z0, w, u_prev, BandMode::First, i_safe);
            self.solve();
            iterations += self.sol.iterations;
        }
        diag.status = self.sol.status;
        diag.iterations = iterations;
        diag.bounds_relaxed = self.rate_relaxed > relaxed_before;
        let u = if self.sol.status.is_ok() {
            self.plan = self.sol.u;
            self.plan_z0 = z0;
            self.plan_w = w;
            self.plan_age = 0;
            self.have_plan = true;
            self.plan[0]
        } else {
            self.failures += 1;
            self.fallbacks += 1;
            if self.have_plan && self.plan_age + 1 < N {
                self.plan_age += 1;
                diag.fallback = Fallback::PreviousPlan;
                self.plan[self.plan_age].max(-self.u_max).min(self.u_max)
            } else {
                self.have_plan = false;
                diag.fallback = Fallback::Passive;
                // As a command, the 0-A force is bounded like any other (far outside the
                // envelope the cubic model's force is not physical).
                self.passive(x, v).max(-self.u_max).min(self.u_max)
            }
        };
        self.last_applied = Some(u);
        (u, diag)
    }
}

impl<T, const F: usize, const S: usize, const N: usize, B, P> PrimaryLaw<T, F>
    for Mpc<T, F, S, N, B, P>
where
    T: Real,
    B: QpSolver<T, N>,
    P: Borrow<Prediction<T, F, S, N>>,
{
    fn desired_force(&mut self, m: &Measurement<T, F>) -> (T, Diagnostics) {
        self.step(m, None)
    }

    #[inline]
    fn desired_force_within(&mut self, m: &Measurement<T, F>, i_safe: T) -> (T, Diagnostics) {
        self.step(m, Some(i_safe))
    }

    fn observe_applied(&mut self, force: T) {
        if force.is_finite() {
            self.last_applied = Some(force);
        }
    }

    fn reset(&mut self) {
        self.solver.reset();
        self.have_plan = false;
        self.plan_age = 0;
        self.last_applied = None;
        self.failures = 0;
        self.fallbacks = 0;
        self.rate_relaxed = 0;
        self.horizon_retries = 0;
        self.sol = QpSolution::default();
    }
}

impl StaticFixedMpc<f32, 3, 6, 20> {
    /// The default MPC in `f32` (default settings, N = 20, the reference cabinet) on the
    /// constants of [`super::default_setup`]: the construction copies a few hundred bytes and
    /// computes nothing, so it needs neither a large stack nor a long start-up.
    #[inline]
    pub fn from_default_setup(isolator: Isolator<f32>, btu: Btu<f32>) -> Result<Self, MpcError> {
        use super::default_setup::{HESSIAN_INV_F32, PREDICTION_F32};
        let settings = MpcSettings::default();
        let solver =
            FixedQp::from_inverse(&HESSIAN_INV_F32, FixedOptions::from_settings(&settings))?;
        Self::from_parts(&settings, &PREDICTION_F32, solver, isolator, btu)
    }
}
