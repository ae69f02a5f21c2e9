//! The condensed QP of one control step and its solution, shared by both backends.
//!
//! ```text
//! minimise ½ uᵀ H u + gᵀ u   subject to   lb ≤ A u ≤ ub,   A = [I_N; D']
//! ```
//!
//! Rows `0..N` are the box rows `u_j`: each is the intersection of `|u_j| ≤ u_max`, the
//! semi-active band of that step (if any) and, for `j = 0`, the rate row
//! `|u_0 − u_{−1}| ≤ Δu_max` (so `A` has no repeated row). Rows `N..2N−1` are the rate rows
//! `u_j − u_{j−1}`, `j = 1..N−1`. `A` is constant; only `g`, `lb`, `ub` change per step.
//!
//! So the data split by lifetime: the Hessian `H` is given to a backend once, at setup
//! ([`QpSolver`] implementations keep what they need of it); a step hands over only
//! [`QpStep`] (`g` and the bounds). [`CondensedQp`] joins the two as plain data (export,
//! tests, peers).
//!
//! Sign of the multipliers `y`: `H u + g + Aᵀ y = 0`, `y_i ≥ 0` where the upper bound is
//! active, `y_i ≤ 0` where the lower one is, 0 where neither.

use mre_model::Real;
use nalgebra::{SMatrix, SVector};

use crate::controller::SolveStatus;

/// The data of one step's QP that change from step to step: the linear term and the bounds
/// (the Hessian belongs to the setup). Box bounds per move, rate bounds per pair of moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpStep<T, const N: usize> {
    /// Linear term.
    pub g: SVector<T, N>,
    /// Lower bound of each move `u_j` (N).
    pub lo: [T; N],
    /// Upper bound of each move `u_j` (N).
    pub hi: [T; N],
    /// Lower bound of `u_j − u_{j−1}` (N); entry 0 is unused (folded into `lo[0]`).
    pub rate_lo: [T; N],
    /// Upper bound of `u_j − u_{j−1}` (N); entry 0 is unused (folded into `hi[0]`).
    pub rate_hi: [T; N],
}

impl<T: Real, const N: usize> QpStep<T, N> {
    /// Number of constraint rows, `2N − 1`.
    pub const ROWS: usize = 2 * N - 1;

    /// Zero `g` and the symmetric bounds `±u_max`, `±du_max`.
    pub fn new(u_max: T, du_max: T) -> Self {
        Self {
            g: SVector::zeros(),
            lo: [-u_max; N],
            hi: [u_max; N],
            rate_lo: [-du_max; N],
            rate_hi: [du_max; N],
        }
    }

    /// Lower and upper bound of row `i` (`0 ≤ i < 2N − 1`; a larger `i` reads the last row).
    #[inline]
    pub fn row_bounds(&self, i: usize) -> (T, T) {
        if i < N {
            (self.lo[i], self.hi[i])
        } else {
            // Clamped so that no index check (and no panic) is left.
            let j = (i + 1 - N).min(N - 1);
            (self.rate_lo[j], self.rate_hi[j])
        }
    }

    /// `(A u)_i`.
    #[inline]
    pub fn row_value(&self, i: usize, u: &[T; N]) -> T {
        row_value(i, u)
    }

    /// The first row whose bounds cross (`lo > hi`, or a NaN), if any: the QP is then
    /// infeasible.
    pub fn empty_row(&self) -> Option<usize> {
        (0..Self::ROWS).find(|&i| {
            let (lo, hi) = self.row_bounds(i);
            lo.partial_cmp(&hi)
                .is_none_or(|o| o == core::cmp::Ordering::Greater)
        })
    }

    /// Whether every number of the step data is finite.
    pub fn is_finite(&self) -> bool {
        self.g.iter().all(|v| v.is_finite())
            && self.lo.iter().chain(self.hi.iter()).all(|v| v.is_finite())
            && self.rate_lo.iter().skip(1).all(|v| v.is_finite())
            && self.rate_hi.iter().skip(1).all(|v| v.is_finite())
    }
}

/// `(A u)_i`: `u_i` for a box row, `u_j − u_{j−1}` for rate row `i = N − 1 + j` (a larger
/// `i` reads the last row).
#[inline]
fn row_value<T: Real, const N: usize>(i: usize, u: &[T; N]) -> T {
    if i < N {
        u[i]
    } else if N < 2 {
        T::zero()
    } else {
        let j = (i + 1 - N).clamp(1, N - 1);
        u[j] - u[j - 1]
    }
}

/// One step's QP with its Hessian, as plain data: the [`QpStep`] fields beside `h`.
#[derive(Debug, Clone, PartialEq)]
pub struct CondensedQp<T, const N: usize> {
    /// Hessian (constant after setup; a backend is set up with it once).
    pub h: SMatrix<T, N, N>,
    /// Linear term.
    pub g: SVector<T, N>,
    /// Lower bound of each move `u_j` (N).
    pub lo: [T; N],
    /// Upper bound of each move `u_j` (N).
    pub hi: [T; N],
    /// Lower bound of `u_j − u_{j−1}` (N); entry 0 is unused (folded into `lo[0]`).
    pub rate_lo: [T; N],
    /// Upper bound of `u_j − u_{j−1}` (N); entry 0 is unused (folded into `hi[0]`).
    pub rate_hi: [T; N],
}

impl<T: Real, const N: usize> CondensedQp<T, N> {
    /// Number of constraint rows, `2N − 1`.
    pub const ROWS: usize = 2 * N - 1;

    /// A QP with Hessian `h`, zero `g` and the symmetric bounds `±u_max`, `±du_max`.
    pub fn new(h: SMatrix<T, N, N>, u_max: T, du_max: T) -> Self {
        Self {
            h,
            g: SVector::zeros(),
            lo: [-u_max; N],
            hi: [u_max; N],
            rate_lo: [-du_max; N],
            rate_hi: [du_max; N],
        }
    }

    /// A QP of Hessian `h` and step data `step`.
    pub fn from_step(h: SMatrix<T, N, N>, step: &QpStep<T, N>) -> Self {
        Self {
            h,
            g: step.g,
            lo: step.lo,
            hi: step.hi,
            rate_lo: step.rate_lo,
            rate_hi: step.rate_hi,
        }
    }

    /// The step data (a copy, without the Hessian).
    pub fn step(&self) -> QpStep<T, N> {
        QpStep {
            g: self.g,
            lo: self.lo,
            hi: self.hi,
            rate_lo: self.rate_lo,
            rate_hi: self.rate_hi,
        }
    }

    /// Lower and upper bound of row `i` (`0 ≤ i < 2N − 1`).
    pub fn row_bounds(&self, i: usize) -> (T, T) {
        if i < N {
            (self.lo[i], self.hi[i])
        } else {
            let j = i - N + 1;
            (self.rate_lo[j], self.rate_hi[j])
        }
    }

    /// `(A u)_i`.
    pub fn row_value(&self, i: usize, u: &[T; N]) -> T {
        row_value(i, u)
    }

    /// The first row whose bounds cross (`lo > hi`), if any: the QP is then infeasible.
    pub fn empty_row(&self) -> Option<usize> {
        self.step().empty_row()
    }

    /// Whether every number of the step data is finite.
    pub fn is_finite(&self) -> bool {
        self.step().is_finite()
    }

    /// The objective `½ uᵀ H u + gᵀ u`.
    pub fn objective(&self, u: &[T; N]) -> T {
        let mut s = T::zero();
        for i in 0..N {
            let mut hu = T::zero();
            for j in 0..N {
                hu += self.h[(i, j)] * u[j];
            }
            s += u[i] * (hu * mre_model::c::<T>(0.5) + self.g[i]);
        }
        s
    }
}

/// A backend's answer for one QP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpSolution<T, const N: usize> {
    /// The moves `u_0 … u_{N−1}` (N).
    pub u: [T; N],
    /// Multipliers of the box rows (sign convention in the module doc).
    pub y_box: [T; N],
    /// Multipliers of the rate rows; entry 0 unused (zero).
    pub y_rate: [T; N],
    /// How the solve ended.
    pub status: SolveStatus,
    /// Iterations (interior-point iterations, or active-set changes).
    pub iterations: u32,
}

impl<T: Real, const N: usize> Default for QpSolution<T, N> {
    fn default() -> Self {
        Self {
            u: [T::zero(); N],
            y_box: [T::zero(); N],
            y_rate: [T::zero(); N],
            status: SolveStatus::NotApplicable,
            iterations: 0,
        }
    }
}

impl<T: Real, const N: usize> QpSolution<T, N> {
    /// Multiplier of row `i` in the order of [`CondensedQp::row_bounds`].
    pub fn row_multiplier(&self, i: usize) -> T {
        if i < N {
            self.y_box[i]
        } else {
            self.y_rate[i - N + 1]
        }
    }
}

/// A QP solver for the condensed QP, set up once with the Hessian.
pub trait QpSolver<T: Real, const N: usize> {
    /// Short name (`"fixed"`, `"clarabel"`).
    fn name(&self) -> &'static str;

    /// Solves one step's QP (the step data; the Hessian is the one the solver was set up
    /// with), warm-started (where the solver can) from its previous solution shifted by one
    /// step.
    fn solve_step_data(&mut self, step: &QpStep<T, N>, out: &mut QpSolution<T, N>);

    /// [`QpSolver::solve_step_data`] on a [`CondensedQp`]: `qp.h` must be the Hessian the
    /// solver was set up with (it is not read).
    fn solve_step(&mut self, qp: &CondensedQp<T, N>, out: &mut QpSolution<T, N>) {
        self.solve_step_data(&qp.step(), out);
    }

    /// Forgets the warm start.
    fn reset(&mut self);
}

/// The QP of a step and both backends' solutions, as plain data (for export as JSON lines).
#[cfg(feature = "std")]
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct QpRecord {
    /// Horizon N (number of variables).
    pub n: usize,
    /// Hessian, row-major `N × N`.
    pub h: Vec<f64>,
    /// Linear term.
    pub g: Vec<f64>,
    /// Constraint matrix, row-major `(2N − 1) × N`.
    pub a: Vec<f64>,
    /// Lower bounds of `A u`.
    pub lb: Vec<f64>,
    /// Upper bounds of `A u`.
    pub ub: Vec<f64>,
    /// The solutions, by backend name, with their status.
    pub solutions: Vec<QpRecordSolution>,
}

/// One backend's solution in a [`QpRecord`].
#[cfg(feature = "std")]
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct QpRecordSolution {
    /// Backend name.
    pub backend: &'static str,
    /// Status.
    pub status: SolveStatus,
    /// Iterations.
    pub iterations: u32,
    /// Moves.
    pub u: Vec<f64>,
    /// Multipliers of the rows of `A` (sign convention in the module doc).
    pub y: Vec<f64>,
}

#[cfg(feature = "std")]
impl QpRecord {
    /// The dense data of a QP (no solutions yet).
    pub fn from_qp<T: Real, const N: usize>(qp: &CondensedQp<T, N>) -> Self {
        use mre_model::real::to_f64;
        let rows = CondensedQp::<T, N>::ROWS;
        let mut h = Vec::with_capacity(N * N);
        for i in 0..N {
            for j in 0..N {
                h.push(to_f64(qp.h[(i, j)]));
            }
        }
        let mut a = vec![0.0; rows * N];
        let (mut lb, mut ub) = (Vec::with_capacity(rows), Vec::with_capacity(rows));
        for i in 0..rows {
            if i < N {
                a[i * N + i] = 1.0;
            } else {
                let j = i - N + 1;
                a[i * N + j] = 1.0;
                a[i * N + j - 1] = -1.0;
            }
            let (l, u) = qp.row_bounds(i);
            lb.push(to_f64(l));
            ub.push(to_f64(u));
        }
        Self {
            n: N,
            h,
            g: qp.g.iter().map(|v| to_f64(*v)).collect(),
            a,
            lb,
            ub,
            solutions: Vec::new(),
        }
    }

    /// Adds a backend's solution.
    pub fn push_solution<T: Real, const N: usize>(
        &mut self,
        backend: &'static str,
        s: &QpSolution<T, N>,
    ) {
        use mre_model::real::to_f64;
        let y = (0..CondensedQp::<T, N>::ROWS)
            .map(|i| to_f64(s.row_multiplier(i)))
            .collect();
        self.solutions.push(QpRecordSolution {
            backend,
            status: s.status,
            iterations: s.iterations,
            u: s.u.iter().map(|v| to_f64(*v)).collect(),
            y,
        });
    }
}
