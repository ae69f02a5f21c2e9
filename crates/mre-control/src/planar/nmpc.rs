//! # The nonlinear MPC on the planar model: two pad currents (issue 24 item 3, DESIGN §13–14)
//!
//! The 1-D `nmpc` (`crate::nmpc`) carried to the planar cabinet. Decisions: both pads'
//! currents over the horizon, `2·N` of them. Prediction: the planar plant's own RK4
//! ([`super::nmpc_model`]), each pad's current held per period, the ground (both components)
//! continued as the preview says (held at the last measured value by default). One real-time
//! iteration per period: shift the previous plan, predict along it with the exact
//! sensitivities of the discrete prediction, form the Gauss–Newton QP in the plan's
//! correction and solve it once on the fixed-size backend ([`FixedQp`]), warm-started.
//!
//! Objective (each a weighted residual over a reference scale, as in the 1-D nmpc): every
//! floor's absolute centre accelerations in x and y and the corner yaw part `r_c·θ̈` at every
//! period end (least squares, optionally the smooth peak surrogate of [`AccelCost`]); per pad
//! the current changes, the current level, and the stroke `|u_k|` beyond the soft bound.
//! Bounds: `0 ≤ u_{j,k} ≤ min(i_max, I_safe(|û_k|))` along the horizon at each pad's predicted
//! stroke (the pad's own clamp law, the robust clamp where the pad's isolator has one), the
//! rate rows `|u_{j,k} − u_{j−1,k}| ≤ du_max`, and the first moves through each pad's clamp at
//! the measured deflection.
//!
//! Not carried over from the 1-D nmpc (not built here): the terminal cost, the hardening term,
//! the coil lag as a state, move blocking and further SQP iterations.
//!
//! The QP stacks the moves pad by pad, `[u_{·,1}; u_{·,2}]`, so the solver's rate rows join
//! consecutive moves of one pad; the row joining pad 1's last move to pad 2's first is open.
//!
//! Fallback (counted, [`PlanarNmpc::fallbacks`]): when the prediction is not finite, the
//! Hessian not positive definite or the QP not solved, the previous plan's next moves
//! (clamped); after `N` failures in a row, or without a plan, 0 A on both pads.

// Per-pad and per-floor arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use mre_model::planar::{PlanarPlant, PlanarState, PADS};
use mre_model::{c, Real};
use nalgebra::{SMatrix, SVector};

use super::nmpc_model::{column, predict, PlanarLinearisation, ACCEL_PARTS};
use super::nmpc_settings::PlanarNmpcSettings;
use super::{PlanarController, PlanarMeasurement};
use crate::controller::SolveStatus;
use crate::mpc::{iteration_cap, FixedOptions, FixedQp, MpcError, QpSolution, QpStep, WarmStart};
use crate::nmpc::cost::AccelCost;
use crate::nmpc::objective::ScaledWeights;
use crate::nmpc::preview::PreviewModel;

/// Registry name of the planar nonlinear MPC.
pub const PLANAR_NMPC: &str = "planar-nmpc";

/// The objective's weights in the controller's float type: the terms shared with the 1-D
/// nmpc ([`ScaledWeights`], read through `Deref`: `w.rate`, `w.du_max`, …) and the planar
/// law's own.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Weights<T> {
    /// `weight_rate / rate_ref²`, `weight_current / current_ref²`, `weight_stroke /
    /// stroke_ref²`, the soft stroke bound, `du_max`, `weight_peak`.
    shared: ScaledWeights<T>,
    /// `√weight_accel`: the scale of the x and y acceleration residuals.
    accel: T,
    /// `√weight_yaw`: the scale of the corner yaw residuals.
    yaw: T,
}

impl<T> core::ops::Deref for Weights<T> {
    type Target = ScaledWeights<T>;
    fn deref(&self) -> &ScaledWeights<T> {
        &self.shared
    }
}

/// The nonlinear MPC on the planar model for `F` floors over `N` periods, `M = 2N` decision
/// currents. `step` is allocation-free; everything lives in the struct.
#[derive(Debug, Clone)]
pub struct PlanarNmpc<T, const F: usize, const N: usize, const M: usize> {
    plant: PlanarPlant<T, F>,
    w: Weights<T>,
    ts: T,
    substeps: usize,
    preview: PreviewModel<T>,
    /// Centre-to-corner distance of the plan (m).
    r_c: T,
    i_max: T,
    accel_ref: T,
    peak_power: i32,
    qp: FixedQp<T, M>,
    plan: [[T; PADS]; N],
    have_plan: bool,
    u_prev: [T; PADS],
    failures_in_a_row: usize,
    fallbacks: u64,
    clamped: [bool; PADS],
    lin: PlanarLinearisation<T, F, N, M>,
    cols: [PlanarState<T, F>; M],
    sol: QpSolution<T, M>,
    /// Both pads at one current ([`PlanarNmpc::tied`]).
    tied: bool,
}

/// Index of interleaved column `i` (pad `i % 2`, period `i / 2`) in the QP's stacking.
#[inline]
const fn stacked<const N: usize>(i: usize) -> usize {
    (i % 2) * N + i / 2
}

impl<T: Real, const F: usize, const N: usize, const M: usize> PlanarNmpc<T, F, N, M> {
    /// Builds the controller for the planar plant model `plant` (isolated: the pads' force
    /// laws, clamps and rolling supports and the building). Errors name the bad setting.
    pub fn new(s: &PlanarNmpcSettings, plant: PlanarPlant<T, F>) -> Result<Self, MpcError> {
        s.validate()?;
        if N < 2 || M != 2 * N {
            return Err(MpcError::Horizon {
                got: N,
                expected: "at least 2 periods, with M = 2N decision currents",
            });
        }
        if plant.base != mre_model::BaseCondition::Isolated {
            return Err(MpcError::OutOfRange {
                what: "planar_nmpc plant (the cabinet must stand on its pads, not a fixed base)",
                value: 0.0,
            });
        }
        let w = Weights {
            shared: s.objective().scaled(),
            accel: c::<T>(s.weight_accel).sqrt(),
            yaw: c::<T>(s.weight_yaw).sqrt(),
        };
        let corner = plant.building.plan().corners()[0];
        let r_c = (corner[0] * corner[0] + corner[1] * corner[1]).sqrt();
        let opts = FixedOptions {
            max_iter: if s.max_iter == 0 {
                iteration_cap(M)
            } else {
                s.max_iter
            },
            tol: c(1e-9),
        };
        let qp = FixedQp::new(&SMatrix::<T, M, M>::identity(), opts)?;
        let i_max = plant.pads[0].isolator.limits().i_max;
        Ok(Self {
            plant,
            w,
            ts: c(s.ts),
            substeps: s.substeps,
            preview: PreviewModel::new(s.preview, s.preview_tau_s, s.ts, s.substeps),
            r_c,
            i_max,
            accel_ref: c(s.accel_ref),
            peak_power: s.peak_power as i32,
            qp,
            plan: [[T::zero(); PADS]; N],
            have_plan: false,
            u_prev: [T::zero(); PADS],
            failures_in_a_row: 0,
            fallbacks: 0,
            clamped: [false; PADS],
            lin: PlanarLinearisation::default(),
            cols: [PlanarState::rest(); M],
            sol: QpSolution::default(),
            tied: false,
        })
    }

    /// The same law with both pads tied to one current (what the two pads buy over one
    /// current, issue 24): `N` decisions, the objective's Hessian and gradient reduced
    /// exactly to them (`Tᵀ H T`, `Tᵀ g` with `T` the map of one current to both pads), the
    /// ceiling of each move the lower of the pads' ceilings, each pad's first move through its
    /// own clamp. The QP keeps its `2N` slots: the second half pinned at 0 (identity
    /// Hessian, box `[0, 0]`).
    pub fn tied(s: &PlanarNmpcSettings, plant: PlanarPlant<T, F>) -> Result<Self, MpcError> {
        let mut me = Self::new(s, plant)?;
        me.tied = true;
        Ok(me)
    }

    /// Whether both pads are tied to one current.
    pub fn is_tied(&self) -> bool {
        self.tied
    }

    /// The plant model the prediction integrates.
    pub fn plant(&self) -> &PlanarPlant<T, F> {
        &self.plant
    }

    /// The plan of the last step (A): per period both pads' currents, period 0 first.
    pub fn plan(&self) -> &[[T; PADS]; N] {
        &self.plan
    }

    /// The prediction of the last step (along the shifted plan it linearised about).
    pub fn linearisation(&self) -> &PlanarLinearisation<T, F, N, M> {
        &self.lin
    }

    /// Steps that fell back (previous plan or 0 A) since construction or the last reset.
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks
    }

    /// Centre-to-corner distance `r_c` (m) of the yaw residual.
    pub fn corner_distance(&self) -> T {
        self.r_c
    }

    /// The plan the next step linearises about: the previous one shifted by a period.
    pub fn shifted_plan(&self) -> [[T; PADS]; N] {
        if !self.have_plan {
            let u = if self.tied {
                let m = self.u_prev[0].max(self.u_prev[1]);
                [m; PADS]
            } else {
                self.u_prev
            };
            return [u; N];
        }
        core::array::from_fn(|j| self.plan[(j + 1).min(N - 1)])
    }

    /// The Gauss–Newton QP in the correction of `base` (stacked pad by pad) from the
    /// linearisation `lin` along it, with `u_prev` the currents applied last period: the
    /// Hessian (full), the step data and each move's ceiling `min(i_max, I_safe)` (A).
    pub fn build_qp(
        &self,
        lin: &PlanarLinearisation<T, F, N, M>,
        base: &[[T; PADS]; N],
        u_prev: [T; PADS],
        h: &mut SMatrix<T, M, M>,
        step: &mut QpStep<T, M>,
        cap: &mut [T; M],
    ) {
        let w = &self.w;
        // Interleaved columns first (the triangular structure of AccelCost), stacked below.
        let mut cost = AccelCost::<T, M>::new(self.accel_ref, self.peak_power, w.peak > T::zero());
        let mut hi = SMatrix::<T, M, M>::zeros();
        let mut gi = SVector::<T, M>::zeros();
        for j in 0..N {
            for f in 0..F {
                let a = &lin.accel[j][f];
                let d = &lin.d_accel[j][f];
                let scale = [w.accel, w.accel, w.yaw];
                let mut va = [T::zero(); ACCEL_PARTS];
                let mut da = [[T::zero(); M]; ACCEL_PARTS];
                for p in 0..ACCEL_PARTS {
                    va[p] = a[p] * scale[p];
                    for k in 0..M {
                        da[p][k] = d[p][k] * scale[p];
                    }
                }
                // Columns of periods 0..=j: the accumulator's `j` is the last live column.
                cost.add(column(j, 1), &va, &da);
            }
        }
        cost.add_to(T::one(), w.peak, &mut hi, &mut gi);
        // Each pad's stroke beyond the soft bound (Gauss–Newton on the active side).
        for j in 0..N {
            for k in 0..PADS {
                let u = lin.u_end[j][k];
                let r = u.norm();
                let excess = r - w.stroke_soft;
                if excess <= T::zero() || w.stroke <= T::zero() || r <= T::zero() {
                    continue;
                }
                let (nx, ny) = (u[0] / r, u[1] / r);
                let live = column(j, 1) + 1;
                let mut row = [T::zero(); M];
                for l in 0..live {
                    row[l] = nx * lin.d_u_end[j][k][0][l] + ny * lin.d_u_end[j][k][1][l];
                }
                for a in 0..live {
                    gi[a] += w.stroke * row[a] * excess;
                    let wa = w.stroke * row[a];
                    for b in 0..=a {
                        hi[(a, b)] += wa * row[b];
                    }
                }
            }
        }
        // Current level and changes per pad (linear residuals).
        for k in 0..PADS {
            for j in 0..N {
                let a = column(j, k);
                hi[(a, a)] += w.cur;
                gi[a] += w.cur * base[j][k];
                let before = if j == 0 { u_prev[k] } else { base[j - 1][k] };
                let d = base[j][k] - before;
                hi[(a, a)] += w.rate;
                gi[a] += w.rate * d;
                if j > 0 {
                    let b = column(j - 1, k);
                    hi[(b, b)] += w.rate;
                    hi[(a, b)] -= w.rate;
                    gi[b] -= w.rate * d;
                }
            }
        }
        if self.tied {
            self.tied_qp(lin, base, u_prev, &hi, &gi, h, step, cap);
            return;
        }
        // To the stacking, full symmetric.
        for a in 0..M {
            step.g[stacked::<N>(a)] = gi[a];
            for b in 0..=a {
                let (sa, sb) = (stacked::<N>(a), stacked::<N>(b));
                h[(sa, sb)] = hi[(a, b)];
                h[(sb, sa)] = hi[(a, b)];
            }
        }
        // Box along the horizon at each pad's predicted stroke; rate rows per pad.
        for k in 0..PADS {
            for j in 0..N {
                let r = k * N + j;
                let ceiling = self.plant.pads[k]
                    .isolator
                    .safe_current(lin.stroke_start[j][k])
                    .min(self.i_max);
                cap[r] = ceiling;
                step.lo[r] = -base[j][k];
                step.hi[r] = ceiling - base[j][k];
                if j > 0 {
                    let d = base[j][k] - base[j - 1][k];
                    step.rate_lo[r] = -w.du_max - d;
                    step.rate_hi[r] = w.du_max - d;
                }
            }
            // The first move's rate bound folds into its box; the physical box wins if
            // they part.
            let r = k * N;
            let lo0 = step.lo[r].max(u_prev[k] - w.du_max - base[0][k]);
            let hi0 = step.hi[r].min(u_prev[k] + w.du_max - base[0][k]);
            if lo0 <= hi0 {
                step.lo[r] = lo0;
                step.hi[r] = hi0;
            }
        }
        // The row joining pad 1's last move to pad 2's first: open.
        let open = self.i_max * c::<T>(1e6);
        step.rate_lo[N] = -open;
        step.rate_hi[N] = open;
        // Widen rate rows that the box makes unreachable (a shifted plan beyond a new cap).
        for r in 1..M {
            if r == N {
                continue;
            }
            let dmin = step.lo[r] - step.hi[r - 1];
            let dmax = step.hi[r] - step.lo[r - 1];
            step.rate_lo[r] = step.rate_lo[r].min(dmax);
            step.rate_hi[r] = step.rate_hi[r].max(dmin);
        }
    }

    /// The tied QP from the interleaved objective `hi` (lower triangle), `gi`: the shared
    /// moves in slots `0..N`, the rest pinned at 0.
    #[allow(clippy::too_many_arguments)]
    fn tied_qp(
        &self,
        lin: &PlanarLinearisation<T, F, N, M>,
        base: &[[T; PADS]; N],
        u_prev: [T; PADS],
        hi: &SMatrix<T, M, M>,
        gi: &SVector<T, M>,
        h: &mut SMatrix<T, M, M>,
        step: &mut QpStep<T, M>,
        cap: &mut [T; M],
    ) {
        let sym = |a: usize, b: usize| if a >= b { hi[(a, b)] } else { hi[(b, a)] };
        *h = SMatrix::identity();
        for a in 0..N {
            step.g[a] = gi[column(a, 0)] + gi[column(a, 1)];
            for b in 0..N {
                let mut v = T::zero();
                for p in 0..PADS {
                    for q in 0..PADS {
                        v += sym(column(a, p), column(b, q));
                    }
                }
                h[(a, b)] = v;
            }
        }
        let w = &self.w;
        for j in 0..N {
            let ceiling = (0..PADS).fold(self.i_max, |m, k| {
                m.min(
                    self.plant.pads[k]
                        .isolator
                        .safe_current(lin.stroke_start[j][k]),
                )
            });
            cap[j] = ceiling;
            step.lo[j] = -base[j][0];
            step.hi[j] = ceiling - base[j][0];
            if j > 0 {
                let d = base[j][0] - base[j - 1][0];
                step.rate_lo[j] = -w.du_max - d;
                step.rate_hi[j] = w.du_max - d;
            }
            let r = N + j;
            step.g[r] = T::zero();
            step.lo[r] = T::zero();
            step.hi[r] = T::zero();
            cap[r] = T::zero();
            if j > 0 {
                step.rate_lo[r] = T::zero();
                step.rate_hi[r] = T::zero();
            }
        }
        let prev = u_prev[0].max(u_prev[1]);
        let lo0 = step.lo[0].max(prev - w.du_max - base[0][0]);
        let hi0 = step.hi[0].min(prev + w.du_max - base[0][0]);
        if lo0 <= hi0 {
            step.lo[0] = lo0;
            step.hi[0] = hi0;
        }
        let open = self.i_max * c::<T>(1e6);
        step.rate_lo[N] = -open;
        step.rate_hi[N] = open;
        for r in 1..N {
            let dmin = step.lo[r] - step.hi[r - 1];
            let dmax = step.hi[r] - step.lo[r - 1];
            step.rate_lo[r] = step.rate_lo[r].min(dmax);
            step.rate_hi[r] = step.rate_hi[r].max(dmin);
        }
    }

    /// One RTI from the measurement `m` about `base`; the corrected plan in `out`.
    fn iterate(
        &mut self,
        m: &PlanarMeasurement<T, F>,
        base: &[[T; PADS]; N],
        out: &mut [[T; PADS]; N],
    ) -> SolveStatus {
        let preview = self.preview;
        let ag = m.ag;
        predict(
            &self.plant,
            &m.state,
            base,
            self.ts,
            self.substeps,
            self.r_c,
            |j, s| {
                let x = preview.triple(ag[0], j, s);
                let y = preview.triple(ag[1], j, s);
                [[x[0], y[0]], [x[1], y[1]], [x[2], y[2]]]
            },
            true,
            &mut self.cols,
            &mut self.lin,
        );
        if !self.lin.is_finite() {
            return SolveStatus::NumericalError;
        }
        let mut h = SMatrix::<T, M, M>::zeros();
        let mut step = QpStep::new(self.i_max, self.w.du_max);
        let mut cap = [T::zero(); M];
        self.build_qp(&self.lin, base, self.u_prev, &mut h, &mut step, &mut cap);
        if self.qp.set_hessian(&h).is_err() {
            return SolveStatus::NumericalError;
        }
        self.qp.solve_data(&step, WarmStart::Shifted, &mut self.sol);
        if self.sol.status != SolveStatus::Solved {
            return self.sol.status;
        }
        for k in 0..PADS {
            for j in 0..N {
                out[j][k] = if self.tied {
                    (base[j][0] + self.sol.u[j]).max(T::zero()).min(cap[j])
                } else {
                    let r = k * N + j;
                    (base[j][k] + self.sol.u[r]).max(T::zero()).min(cap[r])
                };
            }
        }
        SolveStatus::Solved
    }
}

impl<T: Real, const F: usize, const N: usize, const M: usize> PlanarController<T, F>
    for PlanarNmpc<T, F, N, M>
{
    fn name(&self) -> &str {
        PLANAR_NMPC
    }

    fn reset(&mut self) {
        self.plan = [[T::zero(); PADS]; N];
        self.have_plan = false;
        self.u_prev = [T::zero(); PADS];
        self.failures_in_a_row = 0;
        self.fallbacks = 0;
        self.clamped = [false; PADS];
        self.qp.forget();
    }

    fn step(&mut self, m: &PlanarMeasurement<T, F>) -> [T; PADS] {
        self.clamped = [false; PADS];
        if !m.is_finite() {
            return [T::zero(); PADS];
        }
        let base = self.shifted_plan();
        let mut plan = base;
        let status = self.iterate(m, &base, &mut plan);
        let wanted = if status == SolveStatus::Solved {
            self.failures_in_a_row = 0;
            self.plan = plan;
            self.have_plan = true;
            plan[0]
        } else {
            self.failures_in_a_row += 1;
            self.fallbacks += 1;
            if self.have_plan && self.failures_in_a_row <= N {
                self.plan = base;
                base[0]
            } else {
                self.have_plan = false;
                [T::zero(); PADS]
            }
        };
        let current = self.plant.clamp_currents(&m.state, wanted);
        for k in 0..PADS {
            self.clamped[k] = current[k] < wanted[k] - c::<T>(1e-9);
        }
        self.u_prev = current;
        current
    }

    fn clamped(&self) -> [bool; PADS] {
        self.clamped
    }
}
