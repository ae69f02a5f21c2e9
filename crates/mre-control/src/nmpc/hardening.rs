//! A stroke-aware term of the nonlinear MPC's objective: the isolator's cubic (hardening)
//! force along the horizon.
//!
//! The device's force hardens with the cube of the stroke, the more the lower the current:
//! `F_h = α(I)·x³` with `α(I) = α0 + α1·I + α2·I²` (DESIGN §2; positive at low currents,
//! negative — softening — at high ones). The term costs `½·w·(F_h/F_ref)²` at the end of every
//! period where the hardening is active (`α(u_j)·x_j³` of the same sign as `x_j`, i.e.
//! `α(u_j) > 0`), so that the controller weighs a lower current (less damping force now)
//! against the stiffening it brings when the stroke is large. Gauss–Newton on the active side
//! at the linearisation, like the soft stroke bound; the residual's gradient is
//! `∂F_h/∂u_k = 3·α(u_j)·x_j²·∂x_j/∂u_k + α'(u_j)·x_j³·δ_jk`.

use mre_model::{c, IsolatorParams, Real};
use nalgebra::{SMatrix, SVector};

use super::model::Linearisation;

/// The hardening force `α(u)·x³` (N) and its derivatives in `x` (N/m) and `u` (N/A).
#[inline]
pub fn hardening_force<T: Real>(q: &IsolatorParams<T>, x: T, u: T) -> (T, T, T) {
    let x2 = x * x;
    let a = q.alpha(u);
    (
        a * x2 * x,
        c::<T>(3.0) * a * x2,
        (q.alpha1 + c::<T>(2.0) * q.alpha2 * u) * x2 * x,
    )
}

/// Adds `w_ref = weight / F_ref²` times the Gauss–Newton model of `½ Σ_j b_j·(F_h,j)²` over
/// the decision ends where the hardening is active at the linearisation (`base` the plan it
/// was taken along; `b_j` the decision's length in periods, [`super::blocks`]) to the upper
/// triangle of `h` and to `g`.
pub fn add_hardening<T: Real, const F: usize, const N: usize>(
    q: &IsolatorParams<T>,
    w_ref: T,
    blocks: &[T; N],
    lin: &Linearisation<T, F, N>,
    base: &[T; N],
    h: &mut SMatrix<T, N, N>,
    g: &mut SVector<T, N>,
) {
    if w_ref <= T::zero() {
        return;
    }
    let mut row = [T::zero(); N];
    for j in 0..N {
        let x = lin.x1_end[j];
        let (fh, dx, du) = hardening_force(q, x, base[j]);
        if q.alpha(base[j]) <= T::zero() || fh == T::zero() {
            continue;
        }
        for k in 0..=j {
            row[k] = dx * lin.d_x1_end[j][k];
        }
        row[j] += du;
        let wj = w_ref * blocks[j];
        for k in 0..=j {
            g[k] += wj * row[k] * fh;
            let wk = wj * row[k];
            // The upper triangle (l, k), l ≤ k: column k is contiguous.
            let col = &mut h.as_mut_slice()[k * N..k * N + k + 1];
            for (e, r) in col.iter_mut().zip(&row[..=k]) {
                *e += wk * *r;
            }
        }
    }
}
