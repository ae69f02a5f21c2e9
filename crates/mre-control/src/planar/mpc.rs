//! # The MPC on the planar model: two pad forces, θ in the model (DESIGN §14, issue 24)
//!
//! Every control period the law solves one condensed QP over the next `H` forces of each pad,
//! `f_{k,0} … f_{k,H−1}` (N), each along pad `k`'s deflection line `n_k` (the line
//! [`super::pad_view`] gives, held over the horizon), and applies the first of each. The
//! prediction ([`super::mpc_model`]) is the planar cabinet, linear: corner columns, mass
//! eccentricity, and per pad an isotropic nominal spring and dashpot (the pads' linear part
//! at `nominal_current`, or none: then, as in the 1-D MPC, each pad's whole force along its
//! line is the input). Its cost: the 1-D MPC's outputs per direction (deflection, drifts,
//! velocities, centre accelerations, with the 1-D settings' weights), plus each floor's
//! rotation θ and corner yaw acceleration `r_c θ̈`, plus per pad the force and rate weights.
//!
//! ## Per pad: half the 1-D MPC
//! Each pad is half the §2 device, so its bounds are half the 1-D MPC's: `|f| ≤ u_max/2`,
//! `|Δf| ≤ Δu_max/2`, and in `first` band mode the first move inside the pad's own band
//! (its half of the device and of the rolling supports at the pad's view). The force and rate
//! weights per pad are twice the 1-D ones over `u_max²` and `Δu_max²` (each pad carries half
//! the force), so that with `e = 0`, one ground component and no nominal spring the QP's
//! optimum is the 1-D MPC's plan halved on each pad (the QP is symmetric under swapping the
//! pads with the mirror `y → −y`, strictly convex, and on `f_1 = f_2` it is the 1-D QP):
//! tested in `planar::tests_mpc`.
//!
//! ## The QP
//! The moves are stacked `[f_1; f_2]` (`M = 2H` variables) on the fixed-size solver of the
//! 1-D MPC ([`crate::mpc::FixedQp`]): box rows per move, rate rows between consecutive moves;
//! the rate row that would join pad 1's last move to pad 2's first is left open. The Hessian
//! depends on the two directions through the input map only: the basis blocks are condensed
//! once ([`PlanarPrediction`]) and combined each step, and the solver's Hessian is replaced
//! (one `M × M` Cholesky factorisation) only when a direction changed.
//! `horizon` band mode is not offered (refused at construction).

// Per-pad and per-floor arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use mre_model::planar::{PlanarBuilding, PADS};
use mre_model::{c, Isolator, Real};
use nalgebra::{SMatrix, SVector, Vector2};

use super::mpc_model::{PlanarLinear, PlanarPrediction, PlanarWeights, BASIS};
use crate::controller::SolveStatus;
use crate::mpc::fixed::{FixedOptions, FixedQp, WarmStart};
use crate::mpc::prediction::OutputWeights;
use crate::mpc::qp::{QpSolution, QpStep};
use crate::mpc::{BandMode, MpcError, MpcSettings, Preview};

/// The planar MPC's own settings (the rest are the 1-D MPC's, `[controllers.mpc]`). All
/// fields have defaults; unknown keys are errors.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanarMpcSettings {
    /// Weight of each floor's rotation θ (–, on `theta_ref²`). Default 10: chosen on the
    /// tuning pairs (Corralitos, Sylmar; 0.1–0.3 g) among 0, 1, 10, 100 (README "The MPC on
    /// the planar model": the lowest mean J1 corner ratio, peak θ within 1 % of the lowest).
    pub theta_weight: f64,
    /// Reference rotation (rad). Default 1e-3 rad: 0.5 mm at a corner of the 1.0 m × 0.6 m
    /// plan, a tenth of the 5 mm deflection reference.
    pub theta_ref: f64,
    /// Weight of each floor's corner yaw acceleration `r_c θ̈` (–, on the 1-D `accel_ref²`).
    /// Default 1: a corner's acceleration weighed like the centre's.
    pub yaw_accel_weight: f64,
    /// Current (A) at which the pads' linear stiffness `k(I)` and damping `c(I)` form the
    /// prediction's nominal spring (the input is then the force beyond it); negative: no
    /// nominal spring (each pad's whole force along its line is the input, as in the 1-D
    /// MPC). Default −1 (none).
    pub nominal_current: f64,
    /// How far a pad's line may turn (degrees) before the QP's Hessian is formed and
    /// factorised again for the new lines; until then the plan's forces act along the lines
    /// of the last factorisation (within this angle of the pads' present lines; the
    /// secondary stage always works on the present view). 0: every change. Default 2°
    /// (cos 2° = 0.9994): under both components the lines turn a little every step, and a
    /// factorisation every step made the planar run 4.3 times the 1-D run's CPU time.
    pub line_tolerance_deg: f64,
}

impl Default for PlanarMpcSettings {
    fn default() -> Self {
        Self {
            theta_weight: 10.0,
            theta_ref: 1e-3,
            yaw_accel_weight: 1.0,
            nominal_current: -1.0,
            line_tolerance_deg: 2.0,
        }
    }
}

impl PlanarMpcSettings {
    /// Checks: finite non-negative weights, a positive finite reference, a finite current.
    pub fn validate(&self) -> Result<(), MpcError> {
        for (what, v) in [
            ("planar theta_weight (-, >= 0)", self.theta_weight),
            ("planar yaw_accel_weight (-, >= 0)", self.yaw_accel_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(MpcError::OutOfRange { what, value: v });
            }
        }
        if !(self.theta_ref.is_finite() && self.theta_ref > 0.0) {
            return Err(MpcError::NotPositive {
                what: "planar theta_ref (rad)",
                value: self.theta_ref,
            });
        }
        if !self.nominal_current.is_finite() {
            return Err(MpcError::OutOfRange {
                what: "planar nominal_current (A)",
                value: self.nominal_current,
            });
        }
        let t = self.line_tolerance_deg;
        if !(t.is_finite() && (0.0..90.0).contains(&t)) {
            return Err(MpcError::OutOfRange {
                what: "planar line_tolerance_deg (0 <= t < 90)",
                value: t,
            });
        }
        Ok(())
    }
}

/// The planar MPC for an `F`-floor cabinet (`S = 6F` states) over `H` moves per pad
/// (`M = 2H` QP variables). Allocation-free after construction.
#[derive(Debug, Clone)]
pub struct PlanarMpc<T, const F: usize, const S: usize, const H: usize, const M: usize> {
    pred: PlanarPrediction<T, F, S, H>,
    solver: FixedQp<T, M>,
    qp: QpStep<T, M>,
    sol: QpSolution<T, M>,
    pads: [Isolator<T>; PADS],
    btu: [mre_model::Btu<T>; PADS],
    k_n: T,
    c_n: T,
    /// Per pad: bounds, force and rate weights (1/N²).
    u_max: T,
    du_max: T,
    r: T,
    s: T,
    band: BandMode,
    preview: Preview,
    relax_rate: bool,
    directions: [Vector2<T>; PADS],
    /// `cos(line_tolerance_deg)`.
    cos_tol: T,
    have_hessian: bool,
    last_applied: [Option<T>; PADS],
    plan: [T; M],
    plan_age: usize,
    have_plan: bool,
    failures: u64,
    hessian_updates: u64,
}

/// One pad's view at a control instant: deflection along its line `x = u·n` (m), rate
/// `v = u̇·n` (m/s) and the line `n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadLine<T> {
    /// `u_k·n_k` (m).
    pub x: T,
    /// `u̇_k·n_k` (m/s).
    pub v: T,
    /// The unit direction `n_k`.
    pub n: Vector2<T>,
}

impl<T: Real, const F: usize, const S: usize, const H: usize, const M: usize>
    PlanarMpc<T, F, S, H, M>
{
    /// The MPC for `building` on two pads (`pads`: each pad's MRE law, the rolling share
    /// `btu` and position) with the 1-D settings `settings` (their `horizon` must be `H`,
    /// `M = 2H`, `S = 6F`) and the planar ones.
    pub fn new(
        settings: &MpcSettings,
        planar: &PlanarMpcSettings,
        building: PlanarBuilding<T, F>,
        pads: [(Isolator<T>, mre_model::Btu<T>, [T; 2]); PADS],
    ) -> Result<Self, MpcError> {
        settings.validate()?;
        planar.validate()?;
        if settings.horizon != H || M != 2 * H {
            return Err(MpcError::Horizon {
                got: settings.horizon,
                expected: "the planar MPC's const-generic horizon H (M = 2H)",
            });
        }
        if S != 6 * F {
            return Err(mre_model::ModelError::Dimension {
                what: "planar state size (6 × floors)",
                expected: 6 * F,
                got: S,
            }
            .into());
        }
        if settings.band == BandMode::Horizon {
            return Err(MpcError::OutOfRange {
                what: "planar mpc band (`horizon` is not offered; use `none` or `first`)",
                value: 2.0,
            });
        }
        let (k_n, c_n) = if planar.nominal_current >= 0.0 {
            let p = pads[0].0.params();
            let i0 = c::<T>(planar.nominal_current);
            (p.stiffness(i0), p.damping(i0))
        } else {
            (T::zero(), T::zero())
        };
        let positions = [pads[0].2, pads[1].2];
        let ts = c::<T>(settings.ts);
        let model = PlanarLinear::new(building, positions, k_n, c_n, ts);
        let weights = PlanarWeights {
            base: OutputWeights::from_settings(settings),
            theta: c(planar.theta_weight / (planar.theta_ref * planar.theta_ref)),
            yaw_accel: c(planar.yaw_accel_weight / (settings.accel_ref * settings.accel_ref)),
        };
        let pred = PlanarPrediction::new(model, weights);
        let u_max = c::<T>(settings.u_max * 0.5);
        let du_max = c::<T>(settings.du_max * 0.5);
        let r = c::<T>(2.0 * settings.force_weight / (settings.u_max * settings.u_max));
        let s = c::<T>(2.0 * settings.rate_weight / (settings.du_max * settings.du_max));
        let mut opts = FixedOptions::<T>::from_settings(settings);
        opts.tol *= c(0.5);
        if opts.max_iter == 0 {
            opts.max_iter = crate::mpc::iteration_cap(M);
        }
        let mut me = Self {
            solver: FixedQp::new(&SMatrix::<T, M, M>::identity(), opts)?,
            qp: QpStep::new(u_max, du_max),
            sol: QpSolution::default(),
            pred,
            pads: [pads[0].0, pads[1].0],
            btu: [pads[0].1, pads[1].1],
            k_n,
            c_n,
            u_max,
            du_max,
            r,
            s,
            band: settings.band,
            preview: settings.preview,
            relax_rate: settings.relax_rate_to_band,
            directions: [Vector2::new(T::one(), T::zero()); PADS],
            cos_tol: c::<T>(planar.line_tolerance_deg * core::f64::consts::PI / 180.0).cos(),
            have_hessian: false,
            last_applied: [None; PADS],
            plan: [T::zero(); M],
            plan_age: 0,
            have_plan: false,
            failures: 0,
            hessian_updates: 0,
        };
        // The rate row between pad 1's last move and pad 2's first is no constraint.
        let open = u_max * c(1e6);
        me.qp.rate_lo[H] = -open;
        me.qp.rate_hi[H] = open;
        // Check the cost at the reference directions once (refuses an all-zero cost).
        let h = me.hessian();
        me.solver.set_hessian(&h)?;
        me.have_hessian = true;
        Ok(me)
    }

    /// The condensed basis prediction.
    pub fn prediction(&self) -> &PlanarPrediction<T, F, S, H> {
        &self.pred
    }

    /// Steps whose QP was not solved.
    pub fn failures(&self) -> u64 {
        self.failures
    }

    /// Steps at which a pad's line changed and the Hessian was factorised again.
    pub fn hessian_updates(&self) -> u64 {
        self.hessian_updates
    }

    /// The last good plan, pad 1's `H` moves then pad 2's (N, along each line).
    pub fn plan(&self) -> Option<&[T; M]> {
        self.have_plan.then_some(&self.plan)
    }

    /// The nominal spring's part of pad force along the line (N) at the view.
    fn nominal(&self, l: &PadLine<T>) -> T {
        self.k_n * l.x + self.c_n * l.v
    }

    /// The QP's Hessian for the present directions: block `(p, q)` of moves `(j, m)` is
    /// `n_pᵀ h[j][m]_{pq} n_q`, the 2 × 2 sub-block of the basis block between pad `p`'s and
    /// pad `q`'s basis forces (the other basis entries of `t_p`, `t_q` are zero). Formed from
    /// those four entries only and on the lower triangle only (the solver reads no more),
    /// then mirrored: the earlier full `t_pᵀ h t_q` of 4-vectors on both triangles added exact
    /// zeros, so the lower triangle is the same bit for bit, at a twelfth of the multiply-adds.
    pub(super) fn hessian(&self) -> SMatrix<T, M, M> {
        let two = c::<T>(2.0);
        let mut h = SMatrix::<T, M, M>::zeros();
        for q in 0..PADS {
            let nq = self.directions[q];
            for m in 0..H {
                let col = q * H + m;
                for p in q..PADS {
                    let np = self.directions[p];
                    let j0 = if p == q { m } else { 0 };
                    for j in j0..H {
                        let b = &self.pred.h[j][m];
                        let v0 = np[0] * b[(2 * p, 2 * q)] + np[1] * b[(2 * p + 1, 2 * q)];
                        let v1 = np[0] * b[(2 * p, 2 * q + 1)] + np[1] * b[(2 * p + 1, 2 * q + 1)];
                        h[(p * H + j, col)] = v0 * nq[0] + v1 * nq[1];
                    }
                }
            }
        }
        for p in 0..PADS {
            for j in 0..H {
                let d = p * H + j;
                let dtd = if j + 1 < H { two } else { T::one() };
                h[(d, d)] += two * (self.r + self.s * dtd);
                if j + 1 < H {
                    h[(d + 1, d)] -= two * self.s;
                }
            }
        }
        for col in 0..M {
            for row in (col + 1)..M {
                h[(col, row)] = h[(row, col)];
            }
        }
        h
    }

    /// Records the force pad `k` produced over the last period (N, along its line, total).
    pub fn observe_applied(&mut self, k: usize, force: T) {
        if let Some(l) = self.last_applied.get_mut(k) {
            if force.is_finite() {
                *l = Some(force);
            }
        }
    }

    /// Forgets the past.
    pub fn reset(&mut self) {
        self.solver.forget();
        self.last_applied = [None; PADS];
        self.have_plan = false;
        self.plan_age = 0;
        self.failures = 0;
    }

    /// The passive force along a pad's line (N): the pad at 0 A plus its rolling share.
    fn passive(&self, k: usize, l: &PadLine<T>) -> T {
        self.pads[k].force(l.x, l.v, T::zero()) + self.btu[k].force(l.v)
    }

    /// The total force along each pad's line (N) for the state `z` (packed), ground
    /// acceleration `ag` and the pads' views `lines`; a failed solve gives the last plan's
    /// next move, then the passive force. `i_safe` is each pad's safe current (A).
    pub fn forces(
        &mut self,
        z0: &SVector<T, S>,
        ag: [T; 2],
        lines: &[PadLine<T>; PADS],
        i_safe: [T; PADS],
    ) -> [T; PADS] {
        let turned = lines
            .iter()
            .zip(self.directions.iter())
            .any(|(l, d)| l.n != *d && l.n.dot(d) < self.cos_tol);
        if turned || !self.have_hessian {
            for k in 0..PADS {
                self.directions[k] = lines[k].n;
            }
            let h = self.hessian();
            self.have_hessian = self.solver.set_hessian(&h).is_ok();
            self.hessian_updates += 1;
        }
        let w = match self.preview {
            Preview::Zero => [T::zero(); 2],
            Preview::Hold => ag,
        };
        let wv = SVector::<T, 2>::new(w[0], w[1]);
        // The linear term of the four basis inputs per move (the same for both pads).
        let lin: [SVector<T, BASIS>; H] =
            core::array::from_fn(|j| self.pred.fz[j] * z0 + self.pred.fw[j] * wv);
        let two = c::<T>(2.0);
        let mut prev = [T::zero(); PADS];
        for k in 0..PADS {
            let nom = self.nominal(&lines[k]);
            // As the 1-D MPC: the last applied force as it was, or at first the passive one
            // within the box.
            prev[k] = match self.last_applied[k] {
                Some(u) => u - nom,
                None => (self.passive(k, &lines[k]) - nom)
                    .max(-self.u_max)
                    .min(self.u_max),
            };
            let n = self.directions[k];
            for j in 0..H {
                self.qp.g[k * H + j] = n[0] * lin[j][2 * k] + n[1] * lin[j][2 * k + 1];
                if j > 0 {
                    self.qp.lo[k * H + j] = -self.u_max;
                    self.qp.hi[k * H + j] = self.u_max;
                    self.qp.rate_lo[k * H + j] = -self.du_max;
                    self.qp.rate_hi[k * H + j] = self.du_max;
                }
            }
            self.qp.g[k * H] -= two * self.s * prev[k];
            let d = k * H;
            let (mut lo, mut hi) = (
                (-self.u_max).max(prev[k] - self.du_max),
                self.u_max.min(prev[k] + self.du_max),
            );
            let (mut blo, mut bhi) = (-self.u_max, self.u_max);
            if self.band == BandMode::First {
                let (a, b) = self.pads[k].band_over(lines[k].x, lines[k].v, T::zero(), i_safe[k]);
                let f = self.btu[k].force(lines[k].v);
                blo = a + f - nom;
                bhi = b + f - nom;
                lo = lo.max(blo);
                hi = hi.min(bhi);
            }
            if lo > hi && self.relax_rate {
                // As the 1-D MPC: the band (or the box) is physics and wins; pin the first
                // move to its point nearest the last force.
                let (plo, phi) = if self.band == BandMode::First {
                    (blo, bhi)
                } else {
                    (-self.u_max, self.u_max)
                };
                let pin = prev[k].max(plo).min(phi);
                lo = pin;
                hi = pin;
            }
            self.qp.lo[d] = lo;
            self.qp.hi[d] = hi;
            if self.relax_rate {
                // Keep a constant plan from f_0 feasible.
                for j in 1..H {
                    self.qp.lo[d + j] = self.qp.lo[d + j].min(lo);
                    self.qp.hi[d + j] = self.qp.hi[d + j].max(hi);
                }
            }
        }
        let ok = self.have_hessian && self.qp.empty_row().is_none() && {
            self.solver
                .solve_data(&self.qp, WarmStart::Same, &mut self.sol);
            self.sol.status == SolveStatus::Solved
        };
        let dev: [T; PADS] = if ok {
            self.plan = self.sol.u;
            self.plan_age = 0;
            self.have_plan = true;
            core::array::from_fn(|k| self.plan[k * H])
        } else {
            self.failures += 1;
            if self.have_plan && self.plan_age + 1 < H {
                self.plan_age += 1;
                let a = self.plan_age;
                core::array::from_fn(|k| self.plan[k * H + a])
            } else {
                self.have_plan = false;
                core::array::from_fn(|k| self.passive(k, &lines[k]) - self.nominal(&lines[k]))
            }
        };
        core::array::from_fn(|k| {
            let total = dev[k] + self.nominal(&lines[k]);
            self.last_applied[k] = Some(total);
            total
        })
    }
}
