//! The nonlinear MPC's control law: one real-time iteration (RTI) per control period.
//!
//! Each period: shift the previous plan by one step (the last move repeated); predict from the
//! measured state along it with the plant's RK4 and its sensitivities ([`super::model`]);
//! form the Gauss–Newton QP in the plan's correction `δ` (floor accelerations, current
//! changes, current level, stroke beyond the soft bound, each a weighted residual), with the
//! box `0 ≤ u_j ≤ min(i_max, I_safe(x̂_j))` along the horizon at the predicted strokes and the
//! rate rows `|u_j − u_{j−1}| ≤ du_max`; solve it once on the fixed-size backend, warm-started
//! from the previous active set shifted; apply the first move through the isolator's own safety
//! clamp at the measured stroke.
//!
//! The clamp along the horizon is the safe current at the stroke the linearisation predicts
//! (held over the correction: a zeroth-order linearisation, renewed every period); the first
//! move is clamped exactly, at the measured stroke, through `Isolator::clamp_current`.
//!
//! Fallback (DESIGN §5.1, counted in the run's `fallbacks` and `solver_failures`): when the
//! prediction is not finite, the Hessian is not positive definite or the QP does not end
//! solved, the step takes the previous plan's next move (clamped), `Fallback::PreviousPlan`;
//! after `N` failed steps in a row, or without a plan, 0 A (the passive-off isolator),
//! `Fallback::Passive`.

use mre_model::{c, Actuation, IsolatedPlant, Plant, Real, State};
use nalgebra::SMatrix;

use super::cost::AccelCost;
use super::exceed::{add_exceedance, PeakMemory};
use super::hardening::add_hardening;
use super::intensity::IntensitySchedule;
use super::jerk::{add_period_ends, RateFactor};
use super::model::{forward_blocks, CoilLag, LinearPart, Linearisation, Sensitivities};
use super::objective::ScaledWeights;
use super::preview::{known_triple, PreviewModel};
use super::settings::NmpcSettings;
use super::terminal::TerminalCost;
use crate::controller::{Command, Controller, Diagnostics, Fallback, Measurement, SolveStatus};
use crate::mpc::{iteration_cap, FixedOptions, FixedQp, MpcError, QpSolution, QpStep, WarmStart};

/// Registry name of the nonlinear MPC.
pub const NMPC: &str = "nmpc";

/// The weights and scales of the objective in the controller's float type: the terms shared
/// with the planar law ([`ScaledWeights`], read through `Deref`: `w.rate`, `w.du_max`, …) and
/// the 1-D law's own.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Weights<T> {
    /// `weight_rate / rate_ref²`, `weight_current / current_ref²`, `weight_stroke /
    /// stroke_ref²`, the soft stroke bound, `du_max`, `weight_peak` (the surrogate is already
    /// normalised by `accel_ref`).
    shared: ScaledWeights<T>,
    /// The least-squares acceleration weight per point: `weight_accel` (the residuals are
    /// normalised by `accel_ref` in [`AccelCost`]), divided by the substeps when every substep
    /// is costed.
    acc_point: T,
    /// `weight_terminal` (P is already normalised by `accel_ref`).
    terminal: T,
    /// `weight_hardening / hardening_ref²`.
    hardening: T,
    /// `weight_exceed / accel_ref²` (0: off).
    exceed: T,
    /// The force-rate term's weight relative to the least-squares acceleration term's:
    /// `(weight_accel_rate / acc_point)·(accel_ref / accel_rate_ref)²` (0: off).
    accel_rate: T,
}

impl<T> core::ops::Deref for Weights<T> {
    type Target = ScaledWeights<T>;
    fn deref(&self) -> &ScaledWeights<T> {
        &self.shared
    }
}

/// The current-input nonlinear MPC (DESIGN §13) for `F` floors over a horizon of `N` periods.
/// `step` is allocation-free; everything lives in the struct.
#[derive(Debug, Clone)]
pub struct Nmpc<T, const F: usize, const N: usize> {
    plant: IsolatedPlant<T, F>,
    lin_part: LinearPart<T, F>,
    w: Weights<T>,
    /// The control period (s).
    ts: T,
    /// RK4 substeps per control period (the prediction's `dt = ts / substeps`, the coil
    /// estimate's).
    substeps: usize,
    /// Control periods each decision current is held for in the prediction
    /// ([`super::blocks::lengths`]).
    blocks: [usize; N],
    /// The same lengths as weights: the per-point terms of a decision of `B` periods weigh `B`.
    block_w: [T; N],
    /// The least-squares weight of each period end (its length, or 1 when every substep is
    /// costed: the end is then one of the decision's substep points).
    point_w: [T; N],
    /// The first substep of each decision, counted from the horizon's start (the preview's
    /// clock).
    starts: [usize; N],
    /// Whether every decision weighs as one period (all lengths 1, or `block_weigh_periods`
    /// off): today's cost code path.
    ones: bool,
    /// Whether the grid is non-uniform (`block_span > 0`): the plan is mapped onto the new grid
    /// every period ([`super::blocks::shift_onto`]).
    sliding: bool,
    /// The uniform `move_block` (1 with a non-uniform grid): the plan shifts every `block`
    /// periods.
    block: usize,
    /// The factor of the period ends' least squares with the force-rate term (built once).
    rate: RateFactor<T, N>,
    /// Control periods since the plan was last shifted by a block.
    since_shift: usize,
    preview: PreviewModel<T>,
    /// The terminal cost (`None` when `weight_terminal` is 0).
    terminal: Option<TerminalCost<T, F>>,
    i_max: T,
    qp: FixedQp<T, N>,
    /// The current plan (A) and whether it is one.
    plan: [T; N],
    have_plan: bool,
    /// The last applied current (A).
    u_prev: T,
    failures_in_a_row: usize,
    lin: Linearisation<T, F, N>,
    sol: QpSolution<T, N>,
    /// Exponent of the peak surrogate.
    peak_power: i32,
    accel_ref: T,
    accel_every_substep: bool,
    sqp_iterations: u32,
    sqp_step: T,
    /// `1 − exp(−dt/τ)` of the modelled coil lag per prediction substep (0: no lag).
    coil_beta: T,
    /// The coil current the controller estimates (A), from its own commands through the lag.
    coil_i: T,
    /// Sensitivities from one RK4 step per period (`sensitivities_one_step`).
    sensitivities_one_step: bool,
    /// The intensity-scheduled current-rate weight (`intensity_power`; off at 0).
    intensity: IntensitySchedule<T>,
    /// The peak memory of the exceedance term (`weight_exceed`; updated only when on).
    exceed: PeakMemory<T, F>,
    /// The preview oracle's buffer (host studies only, [`super::oracle`]).
    #[cfg(feature = "std")]
    oracle: super::oracle::GroundOracle<T>,
}

/// A QP of one RTI step, for the converged reference and for tests: the Hessian, the step data
/// and the plan it corrects.
#[derive(Debug, Clone, PartialEq)]
pub struct RtiQp<T, const N: usize> {
    /// Gauss–Newton Hessian in the correction `δ`.
    pub h: SMatrix<T, N, N>,
    /// Linear term, bounds of `δ` and of its changes.
    pub step: QpStep<T, N>,
    /// The plan the correction applies to (A).
    pub base: [T; N],
    /// The current ceiling of each move, `min(i_max, I_safe(x̂_j))` at the linearisation's
    /// stroke (A): computed once here, used by the box and by the correction's clamp.
    pub cap: [T; N],
}

/// What the prediction reads of the controller, borrowed field by field (so that the
/// linearisation it fills may be the controller's own field, written in place).
struct Predictor<'a, T, const F: usize, const N: usize> {
    plant: &'a IsolatedPlant<T, F>,
    lin_part: &'a LinearPart<T, F>,
    /// The control period (s) and the substeps per period.
    ts: T,
    substeps: usize,
    /// Each decision's length (periods), its first substep, the period ends' least-squares
    /// weights, and whether every length is 1.
    blocks: &'a [usize; N],
    starts: &'a [usize; N],
    point_w: &'a [T; N],
    ones: bool,
    rate: &'a RateFactor<T, N>,
    /// The last measured ground acceleration (m/s²) and how the prediction continues it.
    ag: T,
    preview: PreviewModel<T>,
    /// The true ground acceleration at every half substep (the preview oracle), if armed.
    known: Option<&'a [T]>,
    coil: Option<CoilLag<T>>,
    accel_ref: T,
    peak_power: i32,
    peak: bool,
    accel_every_substep: bool,
    sensitivities_one_step: bool,
    /// The force-rate term's relative weight (0: off) and the current in effect at `z` (A).
    accel_rate: T,
    i_now: T,
}

/// The preview oracle's buffer of the controller `$s` when it is armed for the coming step
/// (a field read; never on the MCU, which has no oracle).
#[cfg(feature = "std")]
macro_rules! known_ground {
    ($s:expr) => {
        $s.oracle.armed()
    };
}
#[cfg(not(feature = "std"))]
macro_rules! known_ground {
    ($s:expr) => {
        None
    };
}

/// A [`Predictor`] of the controller `$s` (an `Nmpc`) for the measured ground acceleration
/// `$ag`: direct field reads, so a disjoint `&mut` field may be borrowed beside it.
macro_rules! predictor {
    ($s:expr, $ag:expr) => {
        Predictor {
            plant: &$s.plant,
            lin_part: &$s.lin_part,
            ts: $s.ts,
            substeps: $s.substeps,
            blocks: &$s.blocks,
            starts: &$s.starts,
            point_w: &$s.point_w,
            ones: $s.ones,
            rate: &$s.rate,
            ag: $ag,
            preview: $s.preview,
            known: known_ground!($s),
            coil: $s.coil_lag(),
            accel_ref: $s.accel_ref,
            peak_power: $s.peak_power,
            peak: $s.w.peak > T::zero(),
            accel_every_substep: $s.accel_every_substep,
            sensitivities_one_step: $s.sensitivities_one_step,
            accel_rate: $s.w.accel_rate,
            i_now: $s.coil_i,
        }
    };
}

impl<T: Real, const F: usize, const N: usize> Predictor<'_, T, F, N> {
    /// Predicts from state `z` along `base` into `lin`, and returns the acceleration terms of
    /// the objective over every costed point.
    fn predict(
        &self,
        z: &State<T, F>,
        base: &[T; N],
        lin: &mut Linearisation<T, F, N>,
    ) -> AccelCost<T, N> {
        let (ag, preview, known, sub) = (self.ag, self.preview, self.known, self.substeps);
        let starts = self.starts;
        // The preview's clock counts substeps from the horizon's start (decision j's substep s
        // is substep `starts[j] + s`).
        let ground = |j: usize, s: usize| {
            let at = starts[j] + s;
            known
                .and_then(|k| known_triple(k, sub, 0, at))
                .unwrap_or_else(|| preview.triple(ag, 0, at))
        };
        let mut cost = AccelCost::new(self.accel_ref, self.peak_power, self.peak);
        let mut sink = |j: usize, _s: usize, a: &[T; F], d: &[[T; N]; F]| cost.add(j, a, d);
        let mode = if self.sensitivities_one_step {
            Sensitivities::OneStep
        } else {
            Sensitivities::Transition
        };
        forward_blocks(
            self.plant,
            self.lin_part,
            z,
            base,
            self.ts,
            self.substeps,
            self.blocks,
            ground,
            true,
            self.coil,
            if self.accel_every_substep {
                Some(&mut sink)
            } else {
                None
            },
            mode,
            lin,
        );
        if self.accel_rate > T::zero() {
            // The period ends' least squares and the force-rate term in one pass (jerk.rs).
            let a0 = self
                .plant
                .absolute_accel(z, self.ag, Actuation::Current(self.i_now));
            let a_start: [T; F] = core::array::from_fn(|f| a0[f]);
            add_period_ends(self.rate, &a_start, lin, &mut cost);
        } else if self.ones {
            for j in 0..N {
                cost.add(j, &lin.accel[j], &lin.d_accel[j]);
            }
        } else {
            // A decision's end stands for its periods' ends (super::blocks): weight `point_w`.
            for j in 0..N {
                cost.add_peak(j, &lin.accel[j], &lin.d_accel[j]);
                cost.add_residual(j, self.point_w[j], &lin.accel[j], &lin.d_accel[j]);
            }
        }
        cost
    }
}

impl<T: Real, const F: usize, const N: usize> Nmpc<T, F, N> {
    /// Builds the controller for the plant model `plant` (the isolator's force law, its limits
    /// and safety clamp, the BTU and the building). Errors name the bad setting.
    pub fn new(s: &NmpcSettings, plant: IsolatedPlant<T, F>) -> Result<Self, MpcError> {
        s.validate()?;
        // The lag-aware weights where a coil lag is modelled (`nmpc/lag.rs`; `s` itself without).
        // `validate` has checked them (`LagOverrides::check`: each set value in its key's range,
        // the force-rate one with its acceleration term), so they are not checked again here
        // (a second inlined check cost the MCU build about 10 KiB of flash). Without a lag `s`
        // is used as given.
        let lagged;
        let s = if s.coil_tau_s > 0.0 {
            lagged = s.effective();
            &lagged
        } else {
            s
        };
        if N < 2 {
            return Err(MpcError::Horizon {
                got: N,
                expected: "at least 2",
            });
        }
        if s.horizon != N {
            return Err(MpcError::Horizon {
                got: s.horizon,
                expected: compiled_horizon::<N>(),
            });
        }
        let blocks = super::blocks::lengths::<N>(&s.schedule());
        // Whether the per-point terms see every decision as one period: all ones, or
        // `block_weigh_periods` off (each decision end costed once, the force-rate term per
        // decision change).
        let ones = blocks.iter().all(|&b| b == 1) || !s.block_weigh_periods;
        let block_w: [T; N] = core::array::from_fn(|j| {
            if s.block_weigh_periods {
                c(blocks[j] as f64)
            } else {
                T::one()
            }
        });
        let point_w = if s.accel_every_substep {
            [T::one(); N]
        } else {
            block_w
        };
        let mut starts = [0usize; N];
        for j in 1..N {
            starts[j] = starts[j - 1] + blocks[j - 1] * s.substeps;
        }
        let sq = |x: f64| x * x;
        // Every substep point of a period weighs 1/substeps of a period end (a decision of B
        // periods has B·substeps of them).
        let acc_point = if s.accel_every_substep {
            s.weight_accel / s.substeps as f64
        } else {
            s.weight_accel
        };
        let w = Weights {
            shared: s.objective().scaled(),
            acc_point: c(acc_point),
            terminal: c(s.weight_terminal),
            hardening: c(s.weight_hardening / sq(s.hardening_ref_n)),
            exceed: c(s.weight_exceed / sq(s.accel_ref)),
            accel_rate: c(if s.weight_accel_rate > 0.0 {
                s.weight_accel_rate / acc_point * sq(s.accel_ref / s.accel_rate_ref)
            } else {
                0.0
            }),
        };
        let i_max = plant.isolator.limits().i_max;
        if s.terminal_current_a > nalgebra::try_convert::<T, f64>(i_max).unwrap_or(f64::NAN) {
            return Err(MpcError::OutOfRange {
                what: "nmpc terminal_current_a (A, 0 to the isolator's i_max)",
                value: s.terminal_current_a,
            });
        }
        let lin_part = LinearPart::of(&plant);
        let terminal = if s.weight_terminal > 0.0 {
            Some(TerminalCost::lyapunov(
                &plant,
                &lin_part,
                s.terminal_current_a,
                // Its value function sums the per-period cost (the blocks weigh their periods).
                s.ts,
                s.substeps,
                s.accel_ref,
            )?)
        } else {
            None
        };
        let coil_beta = if s.coil_tau_s > 0.0 {
            1.0 - nalgebra::ComplexField::exp(-(s.ts / s.substeps as f64) / s.coil_tau_s)
        } else {
            0.0
        };
        let opts = FixedOptions {
            max_iter: if s.max_iter == 0 {
                iteration_cap(N)
            } else {
                s.max_iter
            },
            tol: c(1e-9),
        };
        // A placeholder until the first step sets the Gauss–Newton Hessian: the identity, its
        // own inverse (no factorisation at construction, and no factor's copies on the stack).
        let qp = FixedQp::from_inverse(SMatrix::<T, N, N>::identity(), opts)?;
        let rate = if ones {
            RateFactor::new(w.accel_rate)
        } else {
            let q: [T; N] = core::array::from_fn(|j| T::one() / block_w[j]);
            RateFactor::blocked(w.accel_rate, &point_w, &q)
        };
        Ok(Self {
            lin_part,
            i_max,
            terminal,
            plant,
            w,
            ts: c(s.ts),
            substeps: s.substeps,
            blocks,
            block_w,
            point_w,
            starts,
            ones,
            sliding: s.block_span > 0,
            block: s.move_block,
            rate,
            since_shift: 0,
            preview: PreviewModel::with_control_period(
                s.preview,
                s.preview_tau_s,
                s.ts,
                s.substeps,
                s.ts,
            ),
            #[cfg(feature = "std")]
            oracle: super::oracle::GroundOracle::new(blocks.iter().sum(), s.substeps, s.ts),
            qp,
            plan: [T::zero(); N],
            have_plan: false,
            u_prev: T::zero(),
            failures_in_a_row: 0,
            lin: Linearisation::default(),
            sol: QpSolution::default(),
            peak_power: s.peak_power as i32,
            accel_ref: c(s.accel_ref),
            accel_every_substep: s.accel_every_substep,
            sqp_iterations: s.sqp_iterations,
            sqp_step: c(s.sqp_step_a),
            coil_beta: c(coil_beta),
            coil_i: T::zero(),
            sensitivities_one_step: s.sensitivities_one_step,
            intensity: IntensitySchedule::new(
                s.ts,
                s.intensity_tau_s,
                s.intensity_ref,
                s.intensity_power,
            ),
            exceed: PeakMemory::new(
                s.ts,
                s.exceed_tau_s,
                s.exceed_per_floor,
                s.exceed_ratio,
                s.exceed_floor,
            ),
        })
    }

    /// The plant model the prediction integrates.
    pub fn plant(&self) -> &IsolatedPlant<T, F> {
        &self.plant
    }

    /// The plan of the last step (A), `u_0` first.
    pub fn plan(&self) -> &[T; N] {
        &self.plan
    }

    /// The prediction of the last step (along the shifted plan it linearised about).
    pub fn linearisation(&self) -> &Linearisation<T, F, N> {
        &self.lin
    }

    /// The running ground-intensity estimate (m/s²) and the factor it puts on the current-rate
    /// weight (1 with `intensity_power = 0`).
    pub fn intensity(&self) -> (T, T) {
        (self.intensity.estimate(), self.intensity.scale())
    }

    /// The peak memory of the exceedance term (m/s² per floor; zero while `weight_exceed` is 0).
    pub fn peak_memory(&self) -> &PeakMemory<T, F> {
        &self.exceed
    }

    /// The terminal cost's P, when `weight_terminal > 0`.
    pub fn terminal_cost(&self) -> Option<&TerminalCost<T, F>> {
        self.terminal.as_ref()
    }

    /// The plan the next step linearises about: the previous one shifted by a period (with
    /// `move_block` B > 1: shifted by one block every B periods, the previous plan itself in
    /// between, its first block then standing for the periods left of it; with a non-uniform
    /// grid: mapped onto the grid starting a period later, [`super::blocks::shift_onto`]).
    pub fn shifted_plan(&self) -> [T; N] {
        if !self.have_plan {
            return [self.u_prev; N];
        }
        if self.sliding {
            return super::blocks::shift_onto(&self.plan, &self.blocks);
        }
        if !self.shift_due() {
            return self.plan;
        }
        let mut b = [T::zero(); N];
        for j in 0..N {
            b[j] = self.plan[(j + 1).min(N - 1)];
        }
        b
    }

    /// Whether the next step shifts the plan by a block (always with `move_block` 1).
    fn shift_due(&self) -> bool {
        self.since_shift + 1 >= self.block
    }

    /// The modelled coil lag, if any, from the estimated coil current.
    fn coil_lag(&self) -> Option<CoilLag<T>> {
        (self.coil_beta > T::zero()).then_some(CoilLag {
            beta: self.coil_beta,
            i0: self.coil_i,
        })
    }

    /// The preview model (the forecast's history: measured slope, dominant frequency).
    pub fn preview(&self) -> &PreviewModel<T> {
        &self.preview
    }

    /// The coil current the controller estimates (A): its commands through the modelled lag
    /// (the command itself without a lag).
    pub fn coil_estimate(&self) -> T {
        self.coil_i
    }

    /// Predicts from state `z` along `base` (held ground acceleration `ag`) into `lin`, and
    /// returns the acceleration terms of the objective over every costed point (public so
    /// that the firmware's profile can time it apart from the QP).
    pub fn predict_into(
        &self,
        z: &State<T, F>,
        ag: T,
        base: &[T; N],
        lin: &mut Linearisation<T, F, N>,
    ) -> AccelCost<T, N> {
        predictor!(self, ag).predict(z, base, lin)
    }

    /// The Gauss–Newton QP in the correction of `base`, from a linearisation along it and the
    /// acceleration terms `cost` accumulated with it, with `u_prev` (A) the current applied in
    /// the previous period.
    pub fn build_qp(
        &self,
        lin: &Linearisation<T, F, N>,
        cost: &AccelCost<T, N>,
        base: &[T; N],
        u_prev: T,
    ) -> RtiQp<T, N> {
        let w = &self.w;
        // The Hessian's upper triangle (l, k), l ≤ k, by every term; mirrored at the end.
        let mut h = SMatrix::<T, N, N>::zeros();
        let mut step = QpStep::new(self.i_max, w.du_max);
        // Floor accelerations (least squares and the peak surrogate), rows ∂a/∂u.
        cost.add_to_upper(w.acc_point, w.peak, &mut h, &mut step.g);
        // The terminal cost at the horizon's end and the hardening term (options).
        if let Some(t) = &self.terminal {
            t.add_to(w.terminal, lin, &mut h, &mut step.g);
        }
        add_hardening(
            self.plant.isolator.params(),
            w.hardening,
            &self.block_w,
            lin,
            base,
            &mut h,
            &mut step.g,
        );
        // Floor accelerations beyond the peak memory's thresholds (exceed.rs; off at 0).
        if w.exceed > T::zero() {
            let theta = self.exceed.thresholds();
            add_exceedance(w.exceed, &self.block_w, lin, &theta, &mut h, &mut step.g);
        }
        for j in 0..N {
            // Stroke beyond the soft bound (Gauss–Newton on the active side at the base).
            let x = lin.x1_end[j];
            let excess = x.abs() - w.stroke_soft;
            if excess > T::zero() && w.stroke > T::zero() {
                let sgn = if x > T::zero() { T::one() } else { -T::one() };
                let row = &lin.d_x1_end[j];
                // A decision's end stands for its periods' ends (super::blocks).
                let ws = w.stroke * self.block_w[j];
                for k in 0..=j {
                    step.g[k] += ws * sgn * row[k] * excess;
                    let wk = ws * row[k];
                    let col = &mut h.as_mut_slice()[k * N..k * N + k + 1];
                    for (e, r) in col.iter_mut().zip(&row[..=k]) {
                        *e += wk * *r;
                    }
                }
            }
        }
        // Current level and changes (linear residuals); the rate weight scheduled by the
        // ground intensity (`intensity_power`; a factor 1 when off). The level weight is not:
        // it is what brings the idle current to 0 in the quiet tail.
        let (w_cur, w_rate) = (w.cur, w.rate * self.intensity.scale());
        for j in 0..N {
            // The level over the decision's periods; the rate once per change.
            let wc = w_cur * self.block_w[j];
            h[(j, j)] += wc;
            step.g[j] += wc * base[j];
            let before = if j == 0 { u_prev } else { base[j - 1] };
            let d = base[j] - before;
            h[(j, j)] += w_rate;
            step.g[j] += w_rate * d;
            if j > 0 {
                h[(j - 1, j - 1)] += w_rate;
                h[(j - 1, j)] -= w_rate;
                step.g[j - 1] -= w_rate * d;
            }
        }
        // Every term went into the upper triangle (contiguous columns); mirrored below.
        for k in 0..N {
            for l in 0..k {
                h[(k, l)] = h[(l, k)];
            }
        }
        // Box along the horizon: 0 ≤ u_j ≤ min(i_max, I_safe(x̂_j)).
        let mut caps = [T::zero(); N];
        for j in 0..N {
            let iso = &self.plant.isolator;
            let mut cap = iso.safe_current(lin.x1_start[j]).min(self.i_max);
            if self.blocks[j] > 1 {
                // A longer decision: the smaller of the safe currents at its start and end.
                cap = cap.min(iso.safe_current(lin.x1_end[j]));
            }
            caps[j] = cap;
            step.lo[j] = -base[j];
            step.hi[j] = cap - base[j];
            if j > 0 {
                let d = base[j] - base[j - 1];
                step.rate_lo[j] = -w.du_max - d;
                step.rate_hi[j] = w.du_max - d;
            }
        }
        // The first move's rate row folds into its box; the physical box wins if they part.
        let lo0 = step.lo[0].max(u_prev - w.du_max - base[0]);
        let hi0 = step.hi[0].min(u_prev + w.du_max - base[0]);
        if lo0 <= hi0 {
            step.lo[0] = lo0;
            step.hi[0] = hi0;
        }
        // Widen rate rows that the box makes unreachable (a shifted plan beyond a new cap).
        for j in 1..N {
            let dmin = step.lo[j] - step.hi[j - 1];
            let dmax = step.hi[j] - step.lo[j - 1];
            step.rate_lo[j] = step.rate_lo[j].min(dmax);
            step.rate_hi[j] = step.rate_hi[j].max(dmin);
        }
        RtiQp {
            h,
            step,
            base: *base,
            cap: caps,
        }
    }

    /// One RTI from state `z` with measured ground acceleration `ag`, linearising about
    /// `base`; the corrected plan in `out`. Updates the solver's warm start.
    fn iterate(
        &mut self,
        z: &State<T, F>,
        ag: T,
        base: &[T; N],
        warm: WarmStart,
        out: &mut [T; N],
    ) -> (SolveStatus, u32) {
        // The prediction fills the controller's own linearisation in place (borrowed field
        // by field): no 7 KB copy of it on the step's stack.
        let cost = predictor!(self, ag).predict(z, base, &mut self.lin);
        if !self.lin.is_finite() {
            return (SolveStatus::NumericalError, 0);
        }
        let qp = self.build_qp(&self.lin, &cost, base, self.u_prev);
        if self.qp.set_hessian(&qp.h).is_err() {
            return (SolveStatus::NumericalError, 0);
        }
        self.qp.solve_data(&qp.step, warm, &mut self.sol);
        if self.sol.status != SolveStatus::Solved {
            return (self.sol.status, self.sol.iterations);
        }
        for j in 0..N {
            out[j] = (base[j] + self.sol.u[j]).max(T::zero()).min(qp.cap[j]);
        }
        (SolveStatus::Solved, self.sol.iterations)
    }
}

impl<T: Real, const F: usize, const N: usize> Controller<T, F> for Nmpc<T, F, N> {
    fn name(&self) -> &'static str {
        NMPC
    }

    fn step(&mut self, m: &Measurement<T, F>) -> Command<T> {
        if !m.is_finite() {
            return Command::safe();
        }
        if self.intensity.is_on() {
            self.intensity.update(m.ag);
        }
        if self.w.exceed > T::zero() {
            // The measured floor accelerations under the current in effect (exceed.rs).
            let a = self
                .plant
                .absolute_accel(&m.state, m.ag, Actuation::Current(self.coil_i));
            self.exceed.update(&core::array::from_fn(|f| a[f]));
        }
        self.preview.observe(m.ag);
        let base = self.shifted_plan();
        let warm = if self.shift_due() || !self.have_plan {
            self.since_shift = 0;
            WarmStart::Shifted
        } else {
            self.since_shift += 1;
            WarmStart::Same
        };
        let mut plan = base;
        let (mut status, mut iterations) = self.iterate(&m.state, m.ag, &base, warm, &mut plan);
        // Further Gauss–Newton iterations while the correction is large (`sqp_iterations`).
        let mut last = base;
        for _ in 1..self.sqp_iterations {
            if status != SolveStatus::Solved {
                break;
            }
            let moved = (0..N).fold(T::zero(), |a, j| a.max((plan[j] - last[j]).abs()));
            if moved <= self.sqp_step {
                break;
            }
            last = plan;
            let mut next = plan;
            let (st, it) = self.iterate(&m.state, m.ag, &last, WarmStart::Same, &mut next);
            iterations += it;
            if st != SolveStatus::Solved {
                // Keep the first iteration's plan (solved); the failed refinement is dropped.
                break;
            }
            status = st;
            plan = next;
        }
        let x1 = m.state.x[0];
        let mut diag = Diagnostics {
            status,
            iterations,
            ..Diagnostics::default()
        };
        let wanted;
        if status == SolveStatus::Solved {
            self.failures_in_a_row = 0;
            self.plan = plan;
            self.have_plan = true;
            wanted = plan[0];
        } else {
            self.failures_in_a_row += 1;
            if self.have_plan && self.failures_in_a_row <= N {
                diag.fallback = Fallback::PreviousPlan;
                self.plan = base;
                wanted = base[0];
            } else {
                diag.fallback = Fallback::Passive;
                self.have_plan = false;
                wanted = T::zero();
            }
        }
        let current = self.plant.isolator.clamp_current(x1, wanted);
        diag.clamped = current < wanted - c::<T>(1e-9);
        self.u_prev = current;
        if self.coil_beta > T::zero() {
            for _ in 0..self.substeps {
                self.coil_i += (current - self.coil_i) * self.coil_beta;
            }
        } else {
            self.coil_i = current;
        }
        #[cfg(feature = "std")]
        self.oracle.disarm();
        Command {
            current,
            force_desired: None,
            diag,
        }
    }

    /// The preview oracle (host studies only, [`super::oracle`]): the coming step predicts
    /// with `ahead(τ)`, the true ground acceleration τ s after its measurement.
    #[cfg(feature = "std")]
    fn preview_ground(&mut self, ahead: &dyn Fn(T) -> T) -> bool {
        self.oracle.fill(ahead);
        true
    }

    fn reset(&mut self) {
        self.plan = [T::zero(); N];
        self.have_plan = false;
        self.u_prev = T::zero();
        self.failures_in_a_row = 0;
        self.since_shift = 0;
        self.coil_i = T::zero();
        self.intensity.reset();
        self.exceed.reset();
        self.preview.reset();
        #[cfg(feature = "std")]
        self.oracle.disarm();
        self.qp.forget();
    }
}

/// The text of [`MpcError::Horizon`] for a settings `horizon` other than the controller's
/// compiled `N`.
fn compiled_horizon<const N: usize>() -> &'static str {
    match N {
        10 => "10, the horizon this controller is compiled for (set nmpc horizon = 10)",
        15 => "15, the horizon this controller is compiled for (set nmpc horizon = 15)",
        20 => "20, the horizon this controller is compiled for (set nmpc horizon = 20)",
        _ => "the horizon N this controller is compiled for (nmpc horizon = N)",
    }
}

/// Host reference (`std`): the same NLP as one RTI step, iterated to convergence (full
/// Gauss–Newton SQP steps from `base` at the frozen state `z`, each QP solved by `solve`),
/// up to `max_iter` iterations or until the largest correction is below `tol` (A). Returns the
/// converged plan and the iterations taken, or `None` when a QP fails.
#[cfg(feature = "std")]
#[allow(clippy::too_many_arguments)]
pub fn converged_plan<const F: usize, const N: usize>(
    ctl: &Nmpc<f64, F, N>,
    z: &State<f64, F>,
    ag: f64,
    base: &[f64; N],
    u_prev: f64,
    max_iter: usize,
    tol: f64,
    mut solve: impl FnMut(&RtiQp<f64, N>) -> Option<[f64; N]>,
) -> Option<([f64; N], usize)> {
    let mut plan = *base;
    let mut lin = Linearisation::<f64, F, N>::default();
    for it in 1..=max_iter {
        let cost = ctl.predict_into(z, ag, &plan, &mut lin);
        let qp = ctl.build_qp(&lin, &cost, &plan, u_prev);
        let d = solve(&qp)?;
        let mut step = 0.0_f64;
        for j in 0..N {
            let next = (plan[j] + d[j]).clamp(0.0, qp.cap[j]);
            step = step.max((next - plan[j]).abs());
            plan[j] = next;
        }
        if step < tol {
            return Some((plan, it));
        }
    }
    Some((plan, max_iter))
}
