//! A force-rate term of the nonlinear MPC's objective: the change of the absolute floor
//! accelerations between consecutive period ends ("jerk", per period).
//!
//! The El Centro ×1.0 peak window (README "nmpc") shows the floor-acceleration peaks come with
//! fast changes of the isolator force at current switch-offs, not with the size of the force.
//! On floor 1 the acceleration change over a period is, to first order, the isolator force
//! change divided by the floor's mass, so costing it costs the force rate the device imposes.
//! The residuals are `r_{j,f} = (a_{j,f} − a_{j−1,f}) / a_rate_ref` for every floor `f` and every
//! period `j` of the horizon, with `a_{−1}` the absolute accelerations at the measured state
//! under the current in effect (independent of the plan). They are linear in the predicted
//! accelerations, so the Gauss–Newton model is the exact Hessian of a linear prediction:
//! rows `∂a_j/∂u − ∂a_{j−1}/∂u`.
//!
//! # One pass with the acceleration term
//!
//! Per floor, with `a ∈ ℝᴺ` the period-end accelerations (in units of `a_ref`), `s` the term's
//! weight relative to the acceleration term's and `L` the difference matrix (1 on the diagonal,
//! −1 below it), the two least-squares terms together are
//! `½‖a‖² + ½·s·‖L·a − a₋₁·e₀‖² = ½·aᵀ·M·a − s·a₋₁·a₀ + const`, `M = I + s·LᵀL` (tridiagonal).
//! With the bidiagonal factor `M = GᵀG` (`G` lower: `g_j` on the diagonal, `h_j` below it,
//! [`RateFactor`]) they are the single least-squares term `½‖G·a − c‖²` with `c = (s·a₋₁/g₀)·e₀`
//! (`Gᵀc = s·a₋₁·e₀`), up to a constant: one residual `ρ_j = g_j·a_j + h_j·a_{j−1} − c_j` per
//! period and floor, whose row `g_j·∂a_j/∂u + h_j·∂a_{j−1}/∂u` keeps the triangular structure
//! (zero beyond `u_j`). So the force-rate term costs `N` combinations of two rows instead of
//! a second set of `N·F` rank-one updates of the Hessian: the same gradient and Gauss–Newton
//! Hessian, to rounding.

use mre_model::Real;

use super::cost::AccelCost;
use super::model::Linearisation;

/// The lower-bidiagonal factor `G` of `M = I + s·LᵀL` (`GᵀG = M`), computed from the last
/// period backwards (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateFactor<T, const N: usize> {
    /// `g_j`, the diagonal (> 0).
    pub diag: [T; N],
    /// `h_j = G[j][j−1]` (`h_0 = 0`).
    pub sub: [T; N],
    /// The relative weight `s` (≥ 0).
    pub s: T,
    /// `s·q_0`: the weight of the first difference (from the measured state), `q_0` its
    /// decision's `1/B` ([`Self::blocked`]; `s` itself from [`Self::new`]).
    pub s_first: T,
}

impl<T: Real, const N: usize> RateFactor<T, N> {
    /// The factor for the relative weight `s ≥ 0`: `M`'s diagonal is `1 + 2s` (the last
    /// period `1 + s`: its acceleration enters one difference only), its off-diagonal `−s`;
    /// `(GᵀG)_{jj} = g_j² + h_{j+1}²`, `(GᵀG)_{j,j+1} = h_{j+1}·g_{j+1}`. Every pivot is ≥ 1
    /// (`M − I` is positive semi-definite), so the square roots and divisions are safe.
    pub fn new(s: T) -> Self {
        // Every decision one period long: `s·1 = s` and `s·1 + s·1 = 2s` exactly, so this is
        // bit for bit the uniform factor (test `nmpc_blocks`).
        Self::blocked(s, &[T::one(); N], &[T::one(); N])
    }

    /// The factor for move blocking ([`super::blocks`]): the period-end point `j` weighs `p_j`
    /// in the least-squares term (its decision's length `B_j`, or 1 when every substep is
    /// costed) and the difference ending at `j` weighs `q_j = 1/B_j` (the per-period rate
    /// `Δa/B_j` over `B_j` periods costs `Δa²/B_j`): `M = diag(p) + s·LᵀQL`, tridiagonal with
    /// `M_jj = p_j + s·q_j + s·q_{j+1}` (the last `p + s·q`) and `M_{j,j+1} = −s·q_{j+1}`,
    /// factored as [`Self::new`] does (every pivot ≥ `min p_j > 0`). With `p = q = 1` this is
    /// [`Self::new`] bit for bit.
    pub fn blocked(s: T, p: &[T; N], q: &[T; N]) -> Self {
        let mut diag = [T::one(); N];
        let mut sub = [T::zero(); N];
        if N == 0 {
            return Self {
                diag,
                sub,
                s,
                s_first: s,
            };
        }
        diag[N - 1] = (p[N - 1] + s * q[N - 1]).sqrt();
        for j in (1..N).rev() {
            sub[j] = -(s * q[j]) / diag[j];
            diag[j - 1] = (p[j - 1] + (s * q[j - 1] + s * q[j]) - sub[j] * sub[j]).sqrt();
        }
        Self {
            diag,
            sub,
            s,
            s_first: s * q[0],
        }
    }
}

/// Adds the period-end points of `lin` to `cost`: the least-squares acceleration term and the
/// force-rate term with the relative weight `factor.s` together, as the one residual of the
/// module's note per period and floor (see [`AccelCost::add_residual`]), and, when `cost`
/// accumulates a peak part, the points' peak part ([`AccelCost::add_peak`]). `a_start` are the
/// absolute floor accelerations (m/s²) at the measured state under the current in effect.
/// With `s = 0` this is [`AccelCost::add`] of every period end, to rounding.
pub fn add_period_ends<T: Real, const F: usize, const N: usize>(
    factor: &RateFactor<T, N>,
    a_start: &[T; F],
    lin: &Linearisation<T, F, N>,
    cost: &mut AccelCost<T, N>,
) {
    let mut r = [T::zero(); F];
    // Only entries 0..=j of each row are read for period j (`add_residual`'s triangle), so
    // the rows are filled up to j and never cleared.
    let mut d = [[T::zero(); N]; F];
    for j in 0..N {
        let (g, h) = (factor.diag[j], factor.sub[j]);
        let now = &lin.d_accel[j];
        if j == 0 {
            for f in 0..F {
                r[f] = g * lin.accel[0][f] - factor.s_first * a_start[f] / g;
                d[f][0] = g * now[f][0];
            }
        } else {
            let before = &lin.d_accel[j - 1];
            for f in 0..F {
                r[f] = g * lin.accel[j][f] + h * lin.accel[j - 1][f];
                // ∂a_{j−1}/∂u_j = 0: the last entry is the own row's alone.
                for ((x, n), b) in d[f][..j].iter_mut().zip(&now[f][..j]).zip(&before[f][..j]) {
                    *x = g * *n + h * *b;
                }
                d[f][j] = g * now[f][j];
            }
        }
        cost.add_peak(j, &lin.accel[j], now);
        cost.add_residual(j, T::one(), &r, &d);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, SVector};

    const F: usize = 3;
    const N: usize = 20;

    /// A deterministic synthetic prediction with triangular rows (a small LCG).
    fn synthetic() -> (Linearisation<f64, F, N>, [f64; F]) {
        let mut state = 12345_u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut lin = Linearisation::<f64, F, N>::default();
        for j in 0..N {
            for f in 0..F {
                lin.accel[j][f] = 5.0 * next();
                for k in 0..=j {
                    lin.d_accel[j][f][k] = next();
                }
            }
        }
        let a_start = [next(), next(), next()];
        (lin, a_start)
    }

    /// The two terms as separate passes (the form before the one-pass factor): every period
    /// end by `add`, then every difference row by `add_residual` with the weight `s`.
    fn two_pass(
        s: f64,
        a_start: &[f64; F],
        lin: &Linearisation<f64, F, N>,
        cost: &mut AccelCost<f64, N>,
    ) {
        for j in 0..N {
            cost.add(j, &lin.accel[j], &lin.d_accel[j]);
        }
        let mut r = [0.0; F];
        let mut d = [[0.0; N]; F];
        for j in 0..N {
            for f in 0..F {
                let before = if j == 0 {
                    a_start[f]
                } else {
                    lin.accel[j - 1][f]
                };
                r[f] = lin.accel[j][f] - before;
                for k in 0..=j {
                    let prev = if j == 0 {
                        0.0
                    } else {
                        lin.d_accel[j - 1][f][k]
                    };
                    d[f][k] = lin.d_accel[j][f][k] - prev;
                }
            }
            cost.add_residual(j, s, &r, &d);
        }
    }

    fn assembled(cost: &AccelCost<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let mut h = SMatrix::zeros();
        let mut g = SVector::zeros();
        cost.add_to_upper(1.7, 0.4, &mut h, &mut g);
        (h, g)
    }

    #[test]
    fn factor_reproduces_the_tridiagonal_matrix() {
        for s in [0.0, 0.3, 3.0, 30.0] {
            let f = RateFactor::<f64, N>::new(s);
            for j in 0..N {
                let below = if j + 1 < N { f.sub[j + 1] } else { 0.0 };
                let m_jj = 1.0 + if j + 1 < N { 2.0 * s } else { s };
                assert!((f.diag[j] * f.diag[j] + below * below - m_jj).abs() < 1e-12 * m_jj);
                if j + 1 < N {
                    assert!((below * f.diag[j + 1] + s).abs() < 1e-12 * (1.0 + s));
                }
            }
        }
    }

    #[test]
    fn one_pass_equals_the_two_passes() {
        let (lin, a_start) = synthetic();
        for (s, peak) in [(3.0, false), (0.25, true), (0.0, false), (40.0, true)] {
            let mut reference = AccelCost::<f64, N>::new(0.8, 8, peak);
            two_pass(s, &a_start, &lin, &mut reference);
            let mut one = AccelCost::<f64, N>::new(0.8, 8, peak);
            add_period_ends(&RateFactor::new(s), &a_start, &lin, &mut one);
            assert_eq!(one.points(), reference.points());
            let (h1, g1) = assembled(&one);
            let (h0, g0) = assembled(&reference);
            let (hs, gs) = (h0.amax(), g0.amax());
            for k in 0..N {
                assert!((g1[k] - g0[k]).abs() <= 1e-12 * gs, "s {s}: g[{k}]");
                for l in 0..=k {
                    let e = (h1[(l, k)] - h0[(l, k)]).abs();
                    assert!(e <= 1e-12 * hs, "s {s}: h[{l},{k}] off by {e:e}");
                }
            }
        }
    }
}
