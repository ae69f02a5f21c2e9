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

use mre_model::Real;

use super::cost::AccelCost;
use super::model::Linearisation;

/// Adds the acceleration-change residuals of `lin`, scaled by `scale` relative to the
/// acceleration term's own least squares (see [`AccelCost::add_residual`]), to `cost`;
/// `a_start` are the absolute floor accelerations (m/s²) at the measured state.
pub fn add_accel_rate<T: Real, const F: usize, const N: usize>(
    scale: T,
    a_start: &[T; F],
    lin: &Linearisation<T, F, N>,
    cost: &mut AccelCost<T, N>,
) {
    if scale <= T::zero() {
        return;
    }
    let mut r = [T::zero(); F];
    let mut d = [[T::zero(); N]; F];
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
                    T::zero()
                } else {
                    lin.d_accel[j - 1][f][k]
                };
                d[f][k] = lin.d_accel[j][f][k] - prev;
            }
        }
        cost.add_residual(j, scale, &r, &d);
    }
}
