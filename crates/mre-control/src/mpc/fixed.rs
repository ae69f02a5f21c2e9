//! The fixed-size, heap-free QP solver: a dual active-set method (Goldfarb–Idnani), `no_std`.
//!
//! Why this method: the QP is small and dense (N variables), strictly convex, and its
//! constraint normals are sparse (`e_j` or `e_j − e_{j−1}`). With `M = H⁻¹` computed once at
//! setup, the unconstrained minimiser is `−M g`, and each change of the active set `W` costs a
//! few `N`-vectors plus a Cholesky factor of the small Schur complement `N_Wᵀ M N_W`.
//! The method keeps dual feasibility (multipliers ≥ 0) and removes primal infeasibility one
//! constraint at a time, so it ends in a finite number of steps; warm-started from the
//! previous step's active set shifted by one step, it usually needs 0–2 changes.
//!
//! Storage is `[T; N]` and `N × N` arrays only: no heap, any float (`f32`, `f64`).
//!
//! Measured (f64, release, El Centro QPs with the default `first` band, shared 2-core
//! machine, 2026-12-13): N = 20, per solve median 0.58 µs, 90th percentile 3.1 µs, 2.0
//! active-set changes on average; criterion over consecutive steps 2.3 µs (N = 10: 0.73 µs,
//! N = 50: 12.4 µs). Warm start: rows pinned by the band (lo = hi) first, then the previous
//! active set shifted.

use core::borrow::Borrow;

use mre_model::{c, Real};
use nalgebra::SMatrix;

use super::qp::{CondensedQp, QpSolution, QpSolver, QpStep};
use super::settings::MpcError;
use crate::controller::SolveStatus;

/// A constraint with a side: row `row` (`< N` box, `≥ N` rate row `row − N + 1`), `upper`
/// or lower bound. Its normal is `n = ±a_row`, and it reads `nᵀu ≤ b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
struct Cons {
    row: usize,
    upper: bool,
}

/// Where a solve starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WarmStart {
    /// From the unconstrained minimiser.
    Cold,
    /// From the active set of the previous solve, as it was (a repeated or perturbed QP).
    Same,
    /// From the previous active set shifted one step earlier (receding horizon).
    Shifted,
}

/// Options of the fixed-size solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedOptions<T> {
    /// Cap on active-set changes per solve; 0 means [`iteration_cap`]`(N)` = 3·(2N − 1).
    pub max_iter: u32,
    /// Primal feasibility tolerance (N, the unit of `u`).
    pub tol: T,
}

/// The iteration cap that grows with the horizon: `3·(2N − 1)`, three changes per
/// constraint row (117 for N = 20). A dual active-set method adds each violated row once per
/// pass and may drop it again; on the El Centro QPs the most any solve needed is far below
/// (tests `mpc_fixed_vs_clarabel`), so the cap only ends a solve that cycles.
pub const fn iteration_cap(n: usize) -> u32 {
    let rows = if n == 0 { 0 } else { 2 * n - 1 };
    (3 * rows) as u32
}

/// The solver and its workspace. Build once per Hessian with [`FixedQp::new`], or from a
/// precomputed inverse Hessian (e.g. constants in flash, `M = &'static SMatrix`) with
/// [`FixedQp::from_inverse`].
#[derive(Debug, Clone)]
pub struct FixedQp<T, const N: usize, M = SMatrix<T, N, N>> {
    minv: M,
    opts: FixedOptions<T>,
    /// Active constraints, their multipliers and `M n_k`.
    act: [Cons; N],
    lam: [T; N],
    mn: [[T; N]; N],
    q: usize,
    /// Lower Cholesky factor of `N_Wᵀ M N_W`, row-major.
    l: [[T; N]; N],
    /// Side of each box / rate row in the active set: 0 none, 1 upper, −1 lower.
    in_box: [i8; N],
    in_rate: [i8; N],
    /// The previous solution's active set.
    prev: [Cons; N],
    prev_q: usize,
    /// Relative threshold below which a new normal counts as dependent on the active ones.
    eps_dep: T,
}

impl<T: Real, const N: usize> FixedQp<T, N> {
    /// Sets the solver up for Hessian `h` (symmetric positive definite, else
    /// [`MpcError::NotPositiveDefinite`]).
    pub fn new(h: &SMatrix<T, N, N>, opts: FixedOptions<T>) -> Result<Self, MpcError> {
        if N == 0 || !h.iter().all(|v| v.is_finite()) {
            return Err(MpcError::NotPositiveDefinite);
        }
        let chol = nalgebra::Cholesky::new(*h).ok_or(MpcError::NotPositiveDefinite)?;
        Self::from_inverse(chol.inverse(), opts)
    }
}

impl<T: Real, const N: usize> FixedQp<T, N> {
    /// Replaces the Hessian (a QP whose Hessian changes every step, such as the nonlinear
    /// MPC's Gauss–Newton one), keeping the previous active set for the warm start. Costs one
    /// in-place Cholesky factorisation and inverse (`super::spd`, about `N³/2` multiply-adds,
    /// one `N × N` array on the stack; only the lower triangle of `h` is read). On a Hessian
    /// that is not symmetric positive definite the solver is left as it was and
    /// [`MpcError::NotPositiveDefinite`] returned.
    pub fn set_hessian(&mut self, h: &SMatrix<T, N, N>) -> Result<(), MpcError> {
        let mut w = [[T::zero(); N]; N];
        if !super::spd::spd_inverse_lower(h, &mut w) {
            return Err(MpcError::NotPositiveDefinite);
        }
        for i in 0..N {
            for j in 0..=i {
                self.minv[(i, j)] = w[i][j];
                self.minv[(j, i)] = w[i][j];
            }
        }
        Ok(())
    }
}

impl<T: Real, const N: usize, M: Borrow<SMatrix<T, N, N>>> FixedQp<T, N, M> {
    /// Sets the solver up from the inverse Hessian `M = H⁻¹`, computed elsewhere (on the
    /// host, for constants in flash). Checks that it is finite with a positive diagonal
    /// (else [`MpcError::NotPositiveDefinite`]); it must be the inverse of the QP's Hessian.
    #[inline]
    pub fn from_inverse(minv: M, opts: FixedOptions<T>) -> Result<Self, MpcError> {
        let m = minv.borrow();
        if N == 0 || !m.iter().all(|v| v.is_finite()) || !(0..N).all(|i| m[(i, i)] > T::zero()) {
            return Err(MpcError::NotPositiveDefinite);
        }
        Ok(Self {
            minv,
            opts,
            act: [Cons::default(); N],
            lam: [T::zero(); N],
            mn: [[T::zero(); N]; N],
            q: 0,
            l: [[T::zero(); N]; N],
            in_box: [0; N],
            in_rate: [0; N],
            prev: [Cons::default(); N],
            prev_q: 0,
            eps_dep: T::default_epsilon() * c::<T>(1e4),
        })
    }

    /// The options.
    pub fn options(&self) -> &FixedOptions<T> {
        &self.opts
    }

    /// Changes the options (iteration cap, tolerance).
    pub fn set_options(&mut self, opts: FixedOptions<T>) {
        self.opts = opts;
    }

    /// Forgets the previous active set.
    pub fn forget(&mut self) {
        self.prev_q = 0;
    }

    /// The inverse Hessian the solver works with.
    pub fn inverse_hessian(&self) -> &SMatrix<T, N, N> {
        self.minv.borrow()
    }

    /// Size of the active set the next warm start begins from: that of the last *successful*
    /// solve (a failed solve keeps it, so the warm start after a failure is the last good one).
    pub fn warm_start_size(&self) -> usize {
        self.prev_q
    }

    /// `nᵀ v` for a constraint.
    #[inline]
    fn ndot(cn: Cons, v: &[T; N]) -> T {
        let d = if cn.row < N {
            v[cn.row]
        } else {
            // Rate row j ∈ 1..N (clamped so that no index check is left: rows are < 2N − 1).
            let j = (cn.row + 1 - N).clamp(1, N - 1);
            v[j] - v[j - 1]
        };
        if cn.upper {
            d
        } else {
            -d
        }
    }

    /// The right-hand side `b` of `nᵀu ≤ b`.
    #[inline]
    fn bound(qp: &QpStep<T, N>, cn: Cons) -> T {
        let (lo, hi) = qp.row_bounds(cn.row);
        if cn.upper {
            hi
        } else {
            -lo
        }
    }

    /// `M n` for a constraint.
    #[inline]
    fn m_n(&self, cn: Cons, out: &mut [T; N]) {
        let sgn = if cn.upper { T::one() } else { -T::one() };
        if cn.row < N {
            let col = self.minv.borrow().column(cn.row);
            for i in 0..N {
                out[i] = sgn * col[i];
            }
        } else {
            let j = (cn.row + 1 - N).clamp(1, N - 1);
            let a = self.minv.borrow().column(j);
            let b = self.minv.borrow().column(j - 1);
            for i in 0..N {
                out[i] = sgn * (a[i] - b[i]);
            }
        }
    }

    fn mark(&mut self, cn: Cons, side: i8) {
        if cn.row < N {
            self.in_box[cn.row] = side;
        } else if let Some(r) = self.in_rate.get_mut(cn.row + 1 - N) {
            *r = side;
        }
    }

    /// The number of active constraints, as a bound the compiler sees (`≤ N`).
    #[inline(always)]
    fn nq(&self) -> usize {
        self.q.min(N)
    }

    /// Solves `L w = d` in place (first `q` entries).
    fn forward(&self, d: &mut [T; N]) {
        for i in 0..self.nq() {
            let mut s = d[i];
            for k in 0..i {
                s -= self.l[i][k] * d[k];
            }
            d[i] = s / self.l[i][i];
        }
    }

    /// Solves `Lᵀ r = w` in place (first `q` entries).
    fn backward(&self, w: &mut [T; N]) {
        let q = self.nq();
        for i in (0..q).rev() {
            let mut s = w[i];
            for k in (i + 1)..q {
                s -= self.l[k][i] * w[k];
            }
            w[i] = s / self.l[i][i];
        }
    }

    /// Removes active constraint `k` (keeping the order of the others) and updates the
    /// Cholesky factor by Givens rotations (`O(q²)`); false on a breakdown.
    fn remove(&mut self, k: usize) -> bool {
        let q = self.nq();
        if k >= q {
            return false;
        }
        self.mark(self.act[k], 0);
        for i in k..q - 1 {
            self.act[i] = self.act[i + 1];
            self.lam[i] = self.lam[i + 1];
            self.mn[i] = self.mn[i + 1];
            self.l[i] = self.l[i + 1];
        }
        self.q = q - 1;
        // Rows k.. now carry one entry right of the diagonal: rotate columns (i, i+1) away.
        for i in k..q - 1 {
            let a = self.l[i][i];
            let b = self.l[i][i + 1];
            let rho = (a * a + b * b).sqrt();
            if rho.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
                return false;
            }
            let (cs, sn) = (a / rho, b / rho);
            for r in i..q - 1 {
                let x = self.l[r][i];
                let y = self.l[r][i + 1];
                self.l[r][i] = cs * x + sn * y;
                self.l[r][i + 1] = cs * y - sn * x;
            }
        }
        true
    }

    /// Appends constraint `cn` with `M n` = `mn`, `d = N_Wᵀ M n` already forward-solved into
    /// `w`, and squared pivot `piv2 > 0`.
    fn append(&mut self, cn: Cons, mn: &[T; N], w: &[T; N], piv2: T, lam: T) {
        let q = self.q;
        if q >= N {
            return;
        }
        self.l[q][..q].copy_from_slice(&w[..q]);
        self.l[q][q] = piv2.sqrt();
        self.act[q] = cn;
        self.lam[q] = lam;
        self.mn[q] = *mn;
        self.q += 1;
        self.mark(cn, if cn.upper { 1 } else { -1 });
    }

    /// Adds a warm-start candidate with a zero multiplier, unless its row is already active,
    /// the set is full, or its normal depends on the active ones.
    fn warm_add(&mut self, cn: Cons) {
        let side = if cn.row < N {
            self.in_box[cn.row]
        } else {
            self.in_rate.get(cn.row + 1 - N).copied().unwrap_or(1)
        };
        if side != 0 || self.q >= N {
            return;
        }
        let q = self.nq();
        let mut mn = [T::zero(); N];
        self.m_n(cn, &mut mn);
        let mut w = [T::zero(); N];
        for i in 0..q {
            w[i] = Self::ndot(self.act[i], &mn);
        }
        self.forward(&mut w);
        let scale = Self::ndot(cn, &mn);
        let mut piv2 = scale;
        for i in 0..q {
            piv2 -= w[i] * w[i];
        }
        if piv2 > self.eps_dep * scale {
            self.append(cn, &mn, &w, piv2, T::zero());
        }
    }

    /// The most violated inactive constraint at `u`, and its violation: the box rows, then
    /// the rate rows, each a straight pass over its arrays.
    fn most_violated(&self, qp: &QpStep<T, N>, u: &[T; N]) -> (Cons, T) {
        let mut best = (Cons::default(), T::zero());
        for i in 0..N {
            if self.in_box[i] != 0 {
                continue;
            }
            let v = u[i];
            if v - qp.hi[i] > best.1 {
                best = (
                    Cons {
                        row: i,
                        upper: true,
                    },
                    v - qp.hi[i],
                );
            }
            if qp.lo[i] - v > best.1 {
                best = (
                    Cons {
                        row: i,
                        upper: false,
                    },
                    qp.lo[i] - v,
                );
            }
        }
        for j in 1..N {
            if self.in_rate[j] != 0 {
                continue;
            }
            let v = u[j] - u[j - 1];
            let row = N - 1 + j;
            if v - qp.rate_hi[j] > best.1 {
                best = (Cons { row, upper: true }, v - qp.rate_hi[j]);
            }
            if qp.rate_lo[j] - v > best.1 {
                best = (Cons { row, upper: false }, qp.rate_lo[j] - v);
            }
        }
        best
    }

    /// Solves one QP (its `h` must be the Hessian given to [`FixedQp::new`]; it is not read).
    pub fn solve(&mut self, qp: &CondensedQp<T, N>, warm: WarmStart, out: &mut QpSolution<T, N>) {
        self.solve_data(&qp.step(), warm, out);
    }

    /// Solves one step's QP (the Hessian is the one of the setup). A solve that does not end
    /// `Solved` leaves the warm start of the next one at the last good active set.
    pub fn solve_data(&mut self, qp: &QpStep<T, N>, warm: WarmStart, out: &mut QpSolution<T, N>) {
        out.iterations = 0;
        out.y_box = [T::zero(); N];
        out.y_rate = [T::zero(); N];
        let status = self.run(qp, warm, out);
        out.status = status;
        if status == SolveStatus::Solved {
            for k in 0..self.nq() {
                let cn = self.act[k];
                let y = if cn.upper { self.lam[k] } else { -self.lam[k] };
                if cn.row < N {
                    out.y_box[cn.row] = y;
                } else if let Some(r) = out.y_rate.get_mut(cn.row + 1 - N) {
                    *r = y;
                }
            }
            self.prev = self.act;
            self.prev_q = self.q;
        }
    }

    fn run(
        &mut self,
        qp: &QpStep<T, N>,
        warm: WarmStart,
        out: &mut QpSolution<T, N>,
    ) -> SolveStatus {
        if !qp.is_finite() {
            return SolveStatus::NumericalError;
        }
        if qp.empty_row().is_some() {
            return SolveStatus::Infeasible;
        }
        // Unconstrained minimiser u* = −M g.
        // M is symmetric: row i is column i, which is contiguous (column-major storage).
        let mut u0 = [T::zero(); N];
        for i in 0..N {
            u0[i] = -self.minv.borrow().column(i).dot(&qp.g);
        }
        self.q = 0;
        self.in_box = [0; N];
        self.in_rate = [0; N];
        let mut iters = 0u32;
        let mut w = [T::zero(); N];
        // Warm start: the equality-constrained minimiser on the previous active set, with
        // constraints of negative multiplier dropped until all are ≥ 0 (a dual-feasible start).
        // Pinned rows (lo = hi) are active at any solution: start with them, on the side
        // the unconstrained minimiser lies beyond.
        for i in 0..N {
            if qp.lo[i] == qp.hi[i] {
                let cn = Cons {
                    row: i,
                    upper: u0[i] > qp.hi[i],
                };
                self.warm_add(cn);
            }
        }
        let n_prev = if warm == WarmStart::Cold {
            0
        } else {
            self.prev_q.min(N)
        };
        for k in 0..n_prev {
            let mut cn = self.prev[k];
            if warm == WarmStart::Shifted {
                if cn.row == 0 || cn.row == N {
                    continue; // moved out of the horizon (or onto box row 0)
                }
                cn.row -= 1;
            }
            self.warm_add(cn);
        }
        loop {
            if self.q == 0 {
                break;
            }
            // λ = S⁻¹ (N_Wᵀ u* − b_W)
            for i in 0..self.nq() {
                w[i] = Self::ndot(self.act[i], &u0) - Self::bound(qp, self.act[i]);
            }
            self.forward(&mut w);
            self.backward(&mut w);
            let mut worst = (usize::MAX, T::zero());
            for i in 0..self.nq() {
                self.lam[i] = w[i];
                if w[i] < worst.1 {
                    worst = (i, w[i]);
                }
            }
            if worst.0 == usize::MAX {
                break;
            }
            iters += 1;
            if !self.remove(worst.0) {
                out.iterations = iters;
                return SolveStatus::NumericalError;
            }
        }
        let mut u = u0;
        for k in 0..self.nq() {
            for i in 0..N {
                u[i] -= self.lam[k] * self.mn[k][i];
            }
        }
        let tol = self.opts.tol;
        let max_iter = match self.opts.max_iter {
            0 => iteration_cap(N),
            m => m,
        };
        let status = 'outer: loop {
            let (p, mut viol) = self.most_violated(qp, &u);
            if viol <= tol {
                break SolveStatus::Solved;
            }
            let mut lam_p = T::zero();
            let mut mp = [T::zero(); N];
            self.m_n(p, &mut mp);
            let npmnp = Self::ndot(p, &mp);
            loop {
                if iters >= max_iter {
                    break 'outer SolveStatus::MaxIterations;
                }
                iters += 1;
                // r = S⁻¹ N_Wᵀ M n_p; z = M n_p − Σ r_k M n_k
                for i in 0..self.nq() {
                    w[i] = Self::ndot(self.act[i], &mp);
                }
                self.forward(&mut w);
                let fw = w;
                self.backward(&mut w);
                let mut z = mp;
                for k in 0..self.nq() {
                    for i in 0..N {
                        z[i] -= w[k] * self.mn[k][i];
                    }
                }
                let nz = Self::ndot(p, &z);
                let full = if nz > self.eps_dep * npmnp {
                    Some(viol / nz)
                } else {
                    None
                };
                let mut partial: Option<(usize, T)> = None;
                for k in 0..self.nq() {
                    if w[k] > T::zero() {
                        let t = self.lam[k] / w[k];
                        if partial.is_none_or(|(_, tb)| t < tb) {
                            partial = Some((k, t));
                        }
                    }
                }
                let (t, drop) = match (full, partial) {
                    (None, None) => break 'outer SolveStatus::Infeasible,
                    (Some(tf), Some((k, td))) if td < tf => (td, Some(k)),
                    (Some(tf), _) => (tf, None),
                    (None, Some((k, td))) => (td, Some(k)),
                };
                if full.is_some() {
                    for i in 0..N {
                        u[i] -= t * z[i];
                    }
                }
                for k in 0..self.nq() {
                    self.lam[k] -= t * w[k];
                }
                lam_p += t;
                match drop {
                    None => {
                        if self.q >= N {
                            break 'outer SolveStatus::NumericalError;
                        }
                        self.append(p, &mp, &fw, nz, lam_p);
                        continue 'outer;
                    }
                    Some(k) => {
                        if let Some(l) = self.lam.get_mut(k) {
                            *l = T::zero();
                        }
                        if !self.remove(k) {
                            break 'outer SolveStatus::NumericalError;
                        }
                        viol = Self::ndot(p, &u) - Self::bound(qp, p);
                        if viol <= tol {
                            // The partial step already made p feasible; it joins with its
                            // multiplier only if that is positive, else it stays out.
                            if lam_p > T::zero() {
                                let mut wn = [T::zero(); N];
                                for i in 0..self.nq() {
                                    wn[i] = Self::ndot(self.act[i], &mp);
                                }
                                self.forward(&mut wn);
                                let mut piv2 = npmnp;
                                for i in 0..self.nq() {
                                    piv2 -= wn[i] * wn[i];
                                }
                                if piv2 > self.eps_dep * npmnp && self.q < N {
                                    self.append(p, &mp, &wn, piv2, lam_p);
                                } else {
                                    break 'outer SolveStatus::NumericalError;
                                }
                            }
                            continue 'outer;
                        }
                    }
                }
            }
        };
        out.iterations = iters;
        out.u = u;
        if !u.iter().all(|v| v.is_finite()) {
            return SolveStatus::NumericalError;
        }
        status
    }
}

impl<T: Real, const N: usize, M: Borrow<SMatrix<T, N, N>>> QpSolver<T, N> for FixedQp<T, N, M> {
    fn name(&self) -> &'static str {
        "fixed"
    }

    fn solve_step_data(&mut self, qp: &QpStep<T, N>, out: &mut QpSolution<T, N>) {
        self.solve_data(qp, WarmStart::Shifted, out);
    }

    fn reset(&mut self) {
        self.forget();
    }
}
