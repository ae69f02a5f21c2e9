//! Bounded linear least squares: the default identification method.
//!
//! For known (x, v, I) the force law is linear in the eight parameters, `F = Φ·p` (the
//! regressors of [`Prepared::regressors`]), so `min ‖F − Φp‖²` over the box `lo ≤ p ≤ hi` is a
//! small convex quadratic programme, solved here exactly:
//!
//! 1. the columns of Φ are scaled to unit norm (`u = p / s`, `s_j = 1/‖φ_j‖`), and the
//!    unconstrained optimum is `u* = R⁻¹Qᵀf` from the QR factorisation `Φ·diag(s) = QR`;
//! 2. if `u*` lies in the (scaled) box, it is the answer; otherwise [`box_qp`] minimises
//!    `½uᵀHu − cᵀu` with `H = RᵀR`, `c = RᵀQᵀf` (the same objective up to a constant) over the
//!    box by a primal active-set method, which ends, after finitely many steps, at a point
//!    that satisfies the optimality (KKT) conditions exactly up to rounding.
//!
//! Standard errors: `cov = σ²·(Φ_FᵀΦ_F)⁻¹` over the free parameters F (all eight unless a
//! bound binds; a parameter held at a bound is not estimated and gets a zero standard error),
//! `σ² = Σr²/(n − |F|)`, residuals in N.

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};

use super::data::Prepared;

/// Where a parameter ended relative to its box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundState {
    /// Strictly inside the box (or at a bound without pushing on it).
    Free,
    /// Held at the lower end.
    Lower,
    /// Held at the upper end.
    Upper,
}

/// Why a box-constrained quadratic programme could not be solved.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BoxQpError {
    /// The Hessian restricted to the free variables is not positive definite.
    #[error("the Hessian is not positive definite on the free variables")]
    NotPositiveDefinite,
    /// A bound is not finite, or `lo > hi`.
    #[error("bound {index}: need finite lo ≤ hi, got [{lo}, {hi}]")]
    BadBound {
        /// Variable index (0-based).
        index: usize,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// The active-set iterations did not end within the limit (cycling on degenerate data).
    #[error("the active-set method did not end within {0} iterations")]
    NotConverged(usize),
}

/// The solution of [`box_qp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoxQpSolution<const N: usize> {
    /// The minimiser.
    pub u: [f64; N],
    /// Which bound each variable is held at.
    pub state: [BoundState; N],
    /// Active-set iterations (subproblem solves).
    pub iterations: usize,
}

/// Cholesky solve of `a·z = b` on the `m` leading rows/columns of `a` (in place); `None` if
/// `a` is not positive definite there.
fn cholesky_solve<const N: usize>(
    mut a: [[f64; N]; N],
    mut b: [f64; N],
    m: usize,
) -> Option<[f64; N]> {
    for j in 0..m {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..m {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
    Some(b)
}

/// The inverse of `a` restricted to the `m` leading rows/columns (Cholesky); `None` if not
/// positive definite.
fn spd_inverse<const N: usize>(a: &[[f64; N]; N], m: usize) -> Option<[[f64; N]; N]> {
    let mut inv = [[0.0; N]; N];
    for c in 0..m {
        let mut e = [0.0; N];
        e[c] = 1.0;
        let col = cholesky_solve(*a, e, m)?;
        for r in 0..m {
            inv[r][c] = col[r];
        }
    }
    Some(inv)
}

/// Minimises `½uᵀHu − cᵀu` over `lo ≤ u ≤ hi` for a symmetric positive definite `H`, from
/// the start `u0` (clamped into the box), by a primal active-set method.
///
/// Each iteration minimises over the free variables with the others held at their bounds; if
/// that point is feasible, the bound with the most negative multiplier (`g_k = (Hu − c)_k` at
/// a lower bound, `−g_k` at an upper one) is freed, or the method stops when none is negative;
/// if not, it steps to the first bound on the way and holds it. Multipliers count as negative
/// below `−tol·(‖c‖∞ + ‖Hu‖∞)`, `tol = 1e-13`.
pub fn box_qp<const N: usize>(
    h: &[[f64; N]; N],
    c: &[f64; N],
    lo: &[f64; N],
    hi: &[f64; N],
    u0: &[f64; N],
) -> Result<BoxQpSolution<N>, BoxQpError> {
    for k in 0..N {
        if !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k]) {
            return Err(BoxQpError::BadBound {
                index: k,
                lo: lo[k],
                hi: hi[k],
            });
        }
    }
    let mut u = [0.0; N];
    let mut state = [BoundState::Free; N];
    for k in 0..N {
        let x = if u0[k].is_finite() { u0[k] } else { 0.0 };
        if x <= lo[k] {
            u[k] = lo[k];
            state[k] = BoundState::Lower;
        } else if x >= hi[k] {
            u[k] = hi[k];
            state[k] = BoundState::Upper;
        } else {
            u[k] = x;
        }
    }
    let limit = 50 * N + 50;
    for it in 1..=limit {
        // Subproblem on the free set F: H_FF z = c_F − H_FW u_W.
        let free: Vec<usize> = (0..N).filter(|&k| state[k] == BoundState::Free).collect();
        let m = free.len();
        let mut z = [0.0; N];
        if m > 0 {
            let mut a = [[0.0; N]; N];
            let mut b = [0.0; N];
            for (r, &i) in free.iter().enumerate() {
                for (q, &j) in free.iter().enumerate() {
                    a[r][q] = h[i][j];
                }
                b[r] = c[i]
                    - (0..N)
                        .filter(|&j| state[j] != BoundState::Free)
                        .map(|j| h[i][j] * u[j])
                        .sum::<f64>();
            }
            z = cholesky_solve(a, b, m).ok_or(BoxQpError::NotPositiveDefinite)?;
        }
        // Longest feasible step towards z.
        let mut alpha = 1.0;
        let mut blocking = None;
        for (r, &i) in free.iter().enumerate() {
            let d = z[r] - u[i];
            let (room, bound) = if d < 0.0 {
                (lo[i] - u[i], BoundState::Lower)
            } else if d > 0.0 {
                (hi[i] - u[i], BoundState::Upper)
            } else {
                continue;
            };
            let a = room / d;
            if a < alpha {
                alpha = a.max(0.0);
                blocking = Some((i, bound));
            }
        }
        for (r, &i) in free.iter().enumerate() {
            u[i] += alpha * (z[r] - u[i]);
        }
        if let Some((i, bound)) = blocking {
            u[i] = if bound == BoundState::Lower {
                lo[i]
            } else {
                hi[i]
            };
            state[i] = bound;
            continue;
        }
        // At the subproblem's optimum: check the multipliers of the held bounds.
        let mut g = [0.0; N];
        let mut scale = 0.0_f64;
        for i in 0..N {
            let hu: f64 = (0..N).map(|j| h[i][j] * u[j]).sum();
            g[i] = hu - c[i];
            scale = scale.max(hu.abs()).max(c[i].abs());
        }
        let tol = 1e-13 * scale;
        let mut worst: Option<(usize, f64)> = None;
        for k in 0..N {
            let lambda = match state[k] {
                BoundState::Free => continue,
                BoundState::Lower => g[k],
                BoundState::Upper => -g[k],
            };
            if lambda < -tol && worst.is_none_or(|(_, w)| lambda < w) {
                worst = Some((k, lambda));
            }
        }
        match worst {
            Some((k, _)) => state[k] = BoundState::Free,
            None => {
                return Ok(BoxQpSolution {
                    u,
                    state,
                    iterations: it,
                })
            }
        }
    }
    Err(BoxQpError::NotConverged(limit))
}

/// Why the linear fit failed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinearError {
    /// A regressor column is zero or the columns are linearly dependent to rounding: the data
    /// do not determine that parameter (e.g. no test at a non-zero current).
    #[error("regressor column {column} is zero or dependent on the others")]
    RankDeficient {
        /// Parameter index (array order of `IsolatorParams::to_array`).
        column: usize,
    },
    /// The box-constrained solve failed.
    #[error("box-constrained least squares")]
    BoxQp(#[source] BoxQpError),
}

/// The outcome of [`fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct LinearFit {
    /// The box-constrained least-squares parameters (SI, array order).
    pub p: [f64; 8],
    /// The unconstrained least-squares parameters.
    pub unconstrained: [f64; 8],
    /// Which bound each parameter is held at.
    pub state: [BoundState; 8],
    /// Active-set iterations (0 when the unconstrained optimum lies in the box).
    pub iterations: usize,
    /// `(Φ_FᵀΦ_F)⁻¹` in the parameters' own units over the free parameters, zero rows and
    /// columns for those held at a bound; times σ² it is the covariance.
    pub inv_normal: DMatrix<f64>,
    /// Free parameters.
    pub free: usize,
}

/// Box-constrained linear least squares `min ‖F − Φp‖²`, `lo ≤ p ≤ hi` (see the module doc).
pub fn fit(data: &Prepared, lo: &[f64; 8], hi: &[f64; 8]) -> Result<LinearFit, LinearError> {
    let n = data.len();
    let mut phi = DMatrix::zeros(n, 8);
    for k in 0..n {
        let r = data.regressors(k);
        for j in 0..8 {
            phi[(k, j)] = r[j];
        }
    }
    let mut s = [0.0; 8];
    for j in 0..8 {
        let norm = phi.column(j).norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(LinearError::RankDeficient { column: j });
        }
        s[j] = 1.0 / norm;
        phi.column_mut(j).scale_mut(s[j]);
    }
    let qr = phi.qr();
    let r = qr.r();
    let qtf = qr.q().transpose() * DVector::from_column_slice(&data.f);
    // Unit-norm columns: |r_jj| is the distance of column j from the span of the earlier ones.
    for j in 0..8 {
        if r[(j, j)].abs() <= 1e-10 || r[(j, j)].is_nan() {
            return Err(LinearError::RankDeficient { column: j });
        }
    }
    let u_free = r
        .solve_upper_triangular(&qtf)
        .ok_or(LinearError::RankDeficient { column: 7 })?;
    let mut h = [[0.0; 8]; 8];
    let mut c = [0.0; 8];
    let rtr = r.transpose() * &r;
    let rtq = r.transpose() * &qtf;
    let (mut ulo, mut uhi, mut u0) = ([0.0; 8], [0.0; 8], [0.0; 8]);
    for i in 0..8 {
        for j in 0..8 {
            h[i][j] = rtr[(i, j)];
        }
        c[i] = rtq[i];
        ulo[i] = lo[i] / s[i];
        uhi[i] = hi[i] / s[i];
        u0[i] = u_free[i];
    }
    let inside = (0..8).all(|i| ulo[i] <= u0[i] && u0[i] <= uhi[i]);
    let (u, state, iterations) = if inside {
        (u0, [BoundState::Free; 8], 0)
    } else {
        let sol = box_qp(&h, &c, &ulo, &uhi, &u0).map_err(LinearError::BoxQp)?;
        (sol.u, sol.state, sol.iterations)
    };
    // (H_FF)⁻¹ over the free set, back in own units: (Φ_FᵀΦ_F)⁻¹ = S_F H_FF⁻¹ S_F.
    let free: Vec<usize> = (0..8).filter(|&k| state[k] == BoundState::Free).collect();
    let mut hff = [[0.0; 8]; 8];
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            hff[a][b] = h[i][j];
        }
    }
    let inv =
        spd_inverse(&hff, free.len()).ok_or(LinearError::BoxQp(BoxQpError::NotPositiveDefinite))?;
    let mut inv_normal = DMatrix::zeros(8, 8);
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            inv_normal[(i, j)] = inv[a][b] * s[i] * s[j];
        }
    }
    let mut p = [0.0; 8];
    let mut unconstrained = [0.0; 8];
    for j in 0..8 {
        // Held parameters take their bound exactly (no rounding through the scale).
        p[j] = match state[j] {
            BoundState::Free => u[j] * s[j],
            BoundState::Lower => lo[j],
            BoundState::Upper => hi[j],
        };
        unconstrained[j] = u0[j] * s[j];
    }
    Ok(LinearFit {
        p,
        unconstrained,
        state,
        iterations,
        inv_normal,
        free: free.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over all 3^N states: the KKT point that is feasible and best.
    fn brute<const N: usize>(
        h: &[[f64; N]; N],
        c: &[f64; N],
        lo: &[f64; N],
        hi: &[f64; N],
    ) -> [f64; N] {
        let obj = |u: &[f64; N]| {
            let mut v = 0.0;
            for i in 0..N {
                v -= c[i] * u[i];
                for j in 0..N {
                    v += 0.5 * u[i] * h[i][j] * u[j];
                }
            }
            v
        };
        let mut best = (f64::INFINITY, [0.0; N]);
        for code in 0..3usize.pow(N as u32) {
            let mut st = [0u8; N];
            let mut x = code;
            for s in st.iter_mut() {
                *s = (x % 3) as u8;
                x /= 3;
            }
            let mut u = [0.0; N];
            let free: Vec<usize> = (0..N).filter(|&k| st[k] == 0).collect();
            for k in 0..N {
                u[k] = match st[k] {
                    1 => lo[k],
                    2 => hi[k],
                    _ => 0.0,
                };
            }
            let mut a = [[0.0; N]; N];
            let mut b = [0.0; N];
            for (r, &i) in free.iter().enumerate() {
                for (q, &j) in free.iter().enumerate() {
                    a[r][q] = h[i][j];
                }
                b[r] = c[i]
                    - (0..N)
                        .filter(|&j| st[j] != 0)
                        .map(|j| h[i][j] * u[j])
                        .sum::<f64>();
            }
            let Some(z) = cholesky_solve(a, b, free.len()) else {
                continue;
            };
            for (r, &i) in free.iter().enumerate() {
                u[i] = z[r];
            }
            if (0..N).all(|k| lo[k] - 1e-12 <= u[k] && u[k] <= hi[k] + 1e-12) && obj(&u) < best.0 {
                best = (obj(&u), u);
            }
        }
        best.1
    }

    #[test]
    fn active_set_matches_enumeration_of_all_active_sets() {
        // Random SPD problems of size 4 with boxes that cut through the optimum.
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..200 {
            let mut m = [[0.0; 4]; 4];
            for row in m.iter_mut() {
                for x in row.iter_mut() {
                    *x = rnd();
                }
            }
            let mut h = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    h[i][j] = (0..4).map(|k| m[k][i] * m[k][j]).sum::<f64>()
                        + if i == j { 0.1 } else { 0.0 };
                }
            }
            let c = [rnd() * 3.0, rnd() * 3.0, rnd() * 3.0, rnd() * 3.0];
            let lo = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
            let hi = lo.map(|l| l + 0.2 + rnd().abs());
            let sol = box_qp(&h, &c, &lo, &hi, &[0.0; 4]).unwrap();
            let want = brute(&h, &c, &lo, &hi);
            for k in 0..4 {
                assert!((sol.u[k] - want[k]).abs() < 1e-9, "{:?} vs {want:?}", sol.u);
            }
        }
    }

    #[test]
    fn bad_bounds_are_errors() {
        let h = [[1.0, 0.0], [0.0, 1.0]];
        let e = box_qp(&h, &[0.0; 2], &[0.0, 1.0], &[1.0, 0.0], &[0.0; 2]).unwrap_err();
        assert_eq!(
            e,
            BoxQpError::BadBound {
                index: 1,
                lo: 1.0,
                hi: 0.0
            }
        );
        let e = box_qp(&h, &[0.0; 2], &[f64::NAN, 0.0], &[1.0; 2], &[0.0; 2]).unwrap_err();
        assert!(matches!(e, BoxQpError::BadBound { index: 0, .. }));
        let not_pd = [[1.0, 2.0], [2.0, 1.0]];
        assert_eq!(
            box_qp(&not_pd, &[0.0; 2], &[-1.0; 2], &[1.0; 2], &[0.0; 2]).unwrap_err(),
            BoxQpError::NotPositiveDefinite
        );
    }
}
