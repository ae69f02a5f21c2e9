//! The Clarabel backend (host, `std`): the condensed QP set up once, `q` and `b` updated in
//! place each step (presolve and structural-zero dropping off, so the pattern stays).
//!
//! Clarabel's form is `min ½xᵀPx + qᵀx s.t. Ax + s = b, s ≥ 0`; the two-sided rows become
//! `[A; −A] x + s = [ub; −lb]`. The problem is solved in scaled units, `u = u_s·x` with
//! `u_s = u_max` and the objective divided by `u_s²·max_i H_ii`, so that every number Clarabel
//! sees is of order one (this lets equilibration be switched off, see [`tuned_settings`]).
//!
//! Speed (f64, release, shared 2-core machine, 2026-12-13): N = 20 criterion 96 µs against
//! 220 µs stock in the same run (N = 10: 44 µs, N = 50: 525 µs); per solve by `Instant`,
//! 75 µs median against 146 µs stock. Most of the time is qdldl's factorisation and solves
//! and the dense `P` products; the 60 µs target was not reached on this (loaded) machine.
//!
//! Allocations: this wrapper allocates nothing per step (it writes into vectors made at
//! setup). Clarabel 0.11.1's `solve()` itself allocates for its timers: measured with a
//! counting allocator (`tests/alloc_mpc.rs`), one step makes 1 allocation.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::SMatrix;

use super::qp::{CondensedQp, QpSolution, QpSolver, QpStep};
use super::settings::{MpcError, MpcSettings};
use crate::controller::SolveStatus;

/// Clarabel settings tuned for this QP family. Measured on 400 El Centro QPs at N = 20
/// (`tests/mpc_tune.rs`, release, same run): stock 146 µs median (7.9 iterations), these
/// 75 µs (6.7 iterations), first moves within 0.23 N (5e-4·u_max) of the fixed-size solver.
/// - duality-gap tolerance `tol` (default 1e-6, absolute and relative) instead of 1e-8, and
///   feasibility tolerance `tol/10`: one iteration fewer;
/// - no iterative refinement of the KKT solves (35 % of the time; the pre-scaled KKT system
///   is well conditioned, static regularisation stays on);
/// - no equilibration (the problem is pre-scaled to order one), step fraction 0.995;
/// - `qdldl`, no printing, presolve and zero-dropping off (needed for in-place updates).
pub fn tuned_settings(tol: f64, max_iter: u32) -> DefaultSettings<f64> {
    let mut s = DefaultSettingsBuilder::<f64>::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .build()
        .unwrap_or_default();
    s.max_iter = max_iter;
    s.tol_gap_abs = tol;
    s.tol_gap_rel = tol;
    s.tol_feas = tol * 0.1;
    s.tol_ktratio = tol.max(1e-6);
    s.max_step_fraction = 0.995;
    s.equilibrate_enable = false;
    s.iterative_refinement_enable = false;
    s.direct_solve_method = "qdldl".to_string();
    s
}

/// Stock Clarabel settings, only with updates allowed (presolve and zero-dropping off).
pub fn stock_settings() -> DefaultSettings<f64> {
    DefaultSettings::<f64> {
        verbose: false,
        presolve_enable: false,
        input_sparse_dropzeros: false,
        ..Default::default()
    }
}

/// Half-width (scaled units) given to rows whose bounds coincide.
const PIN_WIDTH: f64 = 1e-7;

/// The condensed QP on Clarabel. `N` is the horizon.
pub struct ClarabelQp<const N: usize> {
    solver: DefaultSolver<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    /// Variable scale `u_s` (N) and objective scale.
    u_scale: f64,
    obj_scale: f64,
}

impl<const N: usize> core::fmt::Debug for ClarabelQp<N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ClarabelQp")
            .field("n", &N)
            .field("u_scale", &self.u_scale)
            .finish()
    }
}

impl<const N: usize> ClarabelQp<N> {
    /// Sets Clarabel up for Hessian `h`, with variables scaled by `u_scale` (N, > 0; use u_max).
    pub fn new(
        h: &SMatrix<f64, N, N>,
        u_scale: f64,
        settings: DefaultSettings<f64>,
    ) -> Result<Self, MpcError> {
        if !(u_scale.is_finite() && u_scale > 0.0) {
            return Err(MpcError::NotPositive {
                what: "clarabel variable scale (N)",
                value: u_scale,
            });
        }
        let hmax = (0..N).map(|i| h[(i, i)]).fold(0.0_f64, f64::max);
        if !(hmax.is_finite() && hmax > 0.0) {
            return Err(MpcError::NotPositiveDefinite);
        }
        let obj_scale = u_scale * u_scale * hmax;
        let k = u_scale * u_scale / obj_scale;
        // P: upper triangle, dense, column by column.
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..N {
            for i in 0..=j {
                rowval.push(i);
                nzval.push(h[(i, j)] * k);
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(N, N, colptr, rowval, nzval);
        // A = [A0; −A0] with A0 = [I; D'] (2N−1 rows), column by column.
        let m0 = 2 * N - 1;
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for j in 0..N {
            // Rows of A0 touching column j: box row j (+1), rate row j (+1, if j ≥ 1) as
            // row N+j−1, rate row j+1 (−1, if j+1 < N) as row N+j.
            let mut entries: Vec<(usize, f64)> = vec![(j, 1.0)];
            if j >= 1 {
                entries.push((N + j - 1, 1.0));
            }
            if j + 1 < N {
                entries.push((N + j, -1.0));
            }
            for &(r, v) in &entries {
                rowval.push(r);
                nzval.push(v);
            }
            for &(r, v) in &entries {
                rowval.push(m0 + r);
                nzval.push(-v);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(2 * m0, N, colptr, rowval, nzval);
        let q = vec![0.0; N];
        let b = vec![1.0; 2 * m0];
        let cones = [SupportedConeT::NonnegativeConeT(2 * m0)];
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
            .map_err(|_| MpcError::Solver("clarabel refused the condensed QP"))?;
        Ok(Self {
            solver,
            q,
            b,
            u_scale,
            obj_scale,
        })
    }

    /// Sets Clarabel up from the MPC settings (`u_scale = u_max`): the stock settings at
    /// `clarabel_tol` and `clarabel_max_iter`, or the tuned ones with `clarabel_tuned`.
    pub fn from_settings(h: &SMatrix<f64, N, N>, s: &MpcSettings) -> Result<Self, MpcError> {
        let settings = if s.clarabel_tuned {
            tuned_settings(s.clarabel_tol, s.clarabel_max_iter)
        } else {
            let mut st = stock_settings();
            st.max_iter = s.clarabel_max_iter;
            st.tol_gap_abs = s.clarabel_tol;
            st.tol_gap_rel = s.clarabel_tol;
            st.tol_feas = s.clarabel_tol;
            st
        };
        Self::new(h, s.u_max, settings)
    }

    /// The Clarabel solver inside (e.g. to compare its own allocations with this wrapper's).
    pub fn inner_mut(&mut self) -> &mut DefaultSolver<f64> {
        &mut self.solver
    }

    /// Solves one QP; `qp.h` must be the Hessian given at setup (it is not read).
    pub fn solve(&mut self, qp: &CondensedQp<f64, N>, out: &mut QpSolution<f64, N>) {
        self.solve_data(&qp.step(), out);
    }

    /// Solves one step's QP (the Hessian is the one of the setup).
    pub fn solve_data(&mut self, qp: &QpStep<f64, N>, out: &mut QpSolution<f64, N>) {
        out.iterations = 0;
        if !qp.is_finite() {
            out.status = SolveStatus::NumericalError;
            return;
        }
        let m0 = 2 * N - 1;
        let gs = self.u_scale / self.obj_scale;
        for i in 0..N {
            self.q[i] = qp.g[i] * gs;
        }
        for i in 0..m0 {
            let (lo, hi) = qp.row_bounds(i);
            let (mut lo, mut hi) = (lo / self.u_scale, hi / self.u_scale);
            if hi - lo < 2.0 * PIN_WIDTH && lo <= hi {
                // A pinned row (lo = hi) leaves an interior-point method no interior: give it
                // a width of 2e-7·u_s (1e-4 N at u_s = 500 N), far below the agreement needed.
                let mid = 0.5 * (lo + hi);
                lo = mid - PIN_WIDTH;
                hi = mid + PIN_WIDTH;
            }
            self.b[i] = hi;
            self.b[m0 + i] = -lo;
        }
        if self.solver.update_q(&self.q).is_err() || self.solver.update_b(&self.b).is_err() {
            out.status = SolveStatus::NumericalError;
            return;
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        out.iterations = sol.iterations;
        out.status = match sol.status {
            SolverStatus::Solved => SolveStatus::Solved,
            SolverStatus::AlmostSolved => SolveStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                SolveStatus::Infeasible
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => SolveStatus::MaxIterations,
            _ => SolveStatus::NumericalError,
        };
        // y = (z_upper − z_lower)·obj_scale/u_scale (see the module doc).
        let ys = self.obj_scale / self.u_scale;
        for i in 0..N {
            out.u[i] = sol.x[i] * self.u_scale;
        }
        out.y_rate[0] = 0.0;
        for i in 0..m0 {
            let y = (sol.z[i] - sol.z[m0 + i]) * ys;
            if i < N {
                out.y_box[i] = y;
            } else {
                out.y_rate[i - N + 1] = y;
            }
        }
        if !out.u.iter().all(|v| v.is_finite()) {
            out.status = SolveStatus::NumericalError;
        }
    }
}

impl<const N: usize> QpSolver<f64, N> for ClarabelQp<N> {
    fn name(&self) -> &'static str {
        "clarabel"
    }

    fn solve_step_data(&mut self, qp: &QpStep<f64, N>, out: &mut QpSolution<f64, N>) {
        self.solve_data(qp, out);
    }

    fn reset(&mut self) {}
}

/// The MPC on Clarabel.
pub type ClarabelMpc<const F: usize, const S: usize, const N: usize> =
    super::controller::Mpc<f64, F, S, N, ClarabelQp<N>>;

impl<const F: usize, const S: usize, const N: usize> ClarabelMpc<F, S, N> {
    /// The MPC with the Clarabel backend (tuned settings). The settings' horizon must be `N`.
    pub fn clarabel(
        settings: &MpcSettings,
        building: &mre_model::ShearBuilding<f64, F>,
        isolator: mre_model::Isolator<f64>,
        btu: mre_model::Btu<f64>,
    ) -> Result<Self, MpcError> {
        Self::with_solver(settings, building, isolator, btu, |h| {
            ClarabelQp::from_settings(h, settings)
        })
    }
}

/// The QP of a step with both backends' solutions, as plain data (for JSON-lines export).
/// Sets both solvers up afresh (cold fixed-size solve, tuned Clarabel): for export, not for
/// the loop.
pub fn record_both<const N: usize>(
    qp: &CondensedQp<f64, N>,
    s: &MpcSettings,
) -> Result<super::qp::QpRecord, MpcError> {
    let mut rec = super::qp::QpRecord::from_qp(qp);
    let mut sol = QpSolution::default();
    let opts = super::fixed::FixedOptions {
        max_iter: s.max_iter,
        tol: s.feas_tol.max(100.0 * f64::EPSILON) * s.u_max,
    };
    super::fixed::FixedQp::new(&qp.h, opts)?.solve(qp, super::fixed::WarmStart::Cold, &mut sol);
    rec.push_solution("fixed", &sol);
    ClarabelQp::from_settings(&qp.h, s)?.solve(qp, &mut sol);
    rec.push_solution("clarabel", &sol);
    Ok(rec)
}
