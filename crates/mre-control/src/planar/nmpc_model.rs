//! The prediction of the planar nonlinear MPC: the planar plant's own RK4
//! ([`PlanarPlant::rk4_step`]) over the horizon, each pad's current held over each control
//! period, with forward sensitivities of the predicted states, floor accelerations and pad
//! deflections to every current of the horizon, differentiated through the RK4 stages (exact
//! derivatives of the discrete prediction, as `crate::nmpc::model` does for the 1-D plant).
//!
//! The right-hand side's Jacobian is analytic: the building part is linear (the storey
//! matrices and the inverse floor mass matrices of [`PlanarBuilding`], applied to a tangent in
//! the same order as [`PlanarPlant::derivative`] applies them to the state), and each pad's
//! force `F = (k(I) + α(I)|u|²) u + c(I) u̇ + F_r(|u̇|) u̇/|u̇|` has
//!
//! ```text
//! ∂F/∂u = (k + α|u|²) 1 + 2α u uᵀ
//! ∂F/∂u̇ = c 1 + (F_r/s) 1 + (F_r'(s) − F_r/s) u̇ u̇ᵀ/s²      (s = |u̇|; F_r'(0) 1 at rest)
//! ∂F/∂I = (k'(I) + α'(I)|u|²) u + c'(I) u̇
//! ```
//!
//! Decision columns are interleaved, `2·j + k` for pad `k`'s current of period `j`, so that
//! the columns a period-`j` quantity depends on are the first `2(j + 1)`.

// Per-pad and per-floor arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use mre_model::planar::geometry::{at_point, generalised};
use mre_model::planar::{Pad, PlanarBuilding, PlanarPlant, PlanarState, PADS};
use mre_model::{c, BaseCondition, Real};
use nalgebra::{Matrix2, Vector2, Vector3};

/// Decision column of pad `k`'s current in period `j` (interleaved).
#[inline]
pub const fn column(j: usize, k: usize) -> usize {
    2 * j + k
}

/// The acceleration residual quantities per floor: absolute centre acceleration in x and in
/// y (m/s²) and the corner yaw part `r_c·θ̈` (m/s²).
pub const ACCEL_PARTS: usize = 3;

/// The pad force's partial derivatives at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadSlopes<T> {
    /// `∂F/∂u` (N/m).
    pub du: Matrix2<T>,
    /// `∂F/∂u̇` (N·s/m).
    pub dv: Matrix2<T>,
    /// `∂F/∂I` (N/A).
    pub di: Vector2<T>,
}

/// The slopes of `pad`'s force at deflection `u` (m), rate `v` (m/s) and current `i` (A).
pub fn pad_slopes<T: Real>(pad: &Pad<T>, u: &Vector2<T>, v: &Vector2<T>, i: T) -> PadSlopes<T> {
    let p = pad.isolator.params();
    let two = c::<T>(2.0);
    let r2 = u.norm_squared();
    let alpha = p.alpha(i);
    let du =
        Matrix2::identity() * (p.stiffness(i) + alpha * r2) + u * u.transpose() * (two * alpha);
    let s = v.norm();
    let g0 = pad.btu.slope(T::zero());
    let rolling = if s > pad.btu.v_eps() * c::<T>(1e-6) {
        let h = pad.btu.force(s) / s;
        Matrix2::identity() * h + v * v.transpose() * ((pad.btu.slope(s) - h) / (s * s))
    } else {
        Matrix2::identity() * g0
    };
    let dv = Matrix2::identity() * p.damping(i) + rolling;
    let dk = p.k1;
    let dc = p.sigma1 + two * p.sigma2 * i;
    let da = p.alpha1 + two * p.alpha2 * i;
    let di = u * (dk + da * r2) + v * dc;
    PadSlopes { du, dv, di }
}

/// The pads' slopes at state `s` with currents `i` (zero on a fixed base).
fn slopes_at<T: Real, const F: usize>(
    plant: &PlanarPlant<T, F>,
    s: &PlanarState<T, F>,
    i: [T; PADS],
) -> [PadSlopes<T>; PADS] {
    core::array::from_fn(|k| {
        if plant.base == BaseCondition::Fixed {
            return PadSlopes {
                du: Matrix2::zeros(),
                dv: Matrix2::zeros(),
                di: Vector2::zeros(),
            };
        }
        pad_slopes(
            &plant.pads[k],
            &plant.pad_deflection(s, k),
            &plant.pad_rate(s, k),
            i[k],
        )
    })
}

/// The tangent of [`PlanarPlant::derivative`] along `dz` (a state tangent) with the pads'
/// slopes `ps` and current tangents `di` (A per unit of the column's parameter).
pub fn d_derivative<T: Real, const F: usize>(
    plant: &PlanarPlant<T, F>,
    ps: &[PadSlopes<T>; PADS],
    dz: &PlanarState<T, F>,
    di: [T; PADS],
) -> PlanarState<T, F> {
    let b = &plant.building;
    let storey = |i: usize| -> Vector3<T> {
        if !PlanarBuilding::<T, F>::has_storey(i, plant.base) {
            return Vector3::zeros();
        }
        let (dq, dv) = if i == 0 {
            (dz.q[0], dz.v[0])
        } else {
            (dz.q[i] - dz.q[i - 1], dz.v[i] - dz.v[i - 1])
        };
        b.storey_stiffness(i) * dq + b.storey_damping(i) * dv
    };
    let mut base = Vector3::zeros();
    if plant.base == BaseCondition::Isolated {
        for k in 0..PADS {
            let p = plant.pads[k].position;
            let df = ps[k].du * at_point(p, &dz.q[0])
                + ps[k].dv * at_point(p, &dz.v[0])
                + ps[k].di * di[k];
            base += generalised(p, &df);
        }
    }
    let mut below = storey(0);
    let mut a = [Vector3::zeros(); F];
    for i in 0..F {
        let above = if i + 1 < F {
            storey(i + 1)
        } else {
            Vector3::zeros()
        };
        let mut q = above - below;
        if i == 0 {
            q -= base;
        }
        a[i] = b.mass_matrix_inv(i) * q;
        below = above;
    }
    PlanarState { q: dz.v, v: a }
}

/// `s + d·h` for state tangents (the same operation order as the plant's own RK4 stages).
#[inline]
fn axpy<T: Real, const F: usize>(
    s: &PlanarState<T, F>,
    h: T,
    d: &PlanarState<T, F>,
) -> PlanarState<T, F> {
    let mut out = *s;
    for i in 0..F {
        out.q[i] += d.q[i] * h;
        out.v[i] += d.v[i] * h;
    }
    out
}

/// The prediction along a plan of both pads' currents and its first derivatives, for `F`
/// floors, `N` periods and `M = 2N` decision columns (interleaved, see [`column`]).
///
/// Indexing: period `j` holds `(u_{j,1}, u_{j,2})` from `t_0 + j·Ts` to `t_0 + (j+1)·Ts`;
/// `states[j]` is the state at its end, `accel[j]` the acceleration residual quantities there
/// (with period `j`'s currents still applied), `stroke_start[j]` each pad's `|u_k|` at its
/// start (`stroke_start[0]` measured).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarLinearisation<T, const F: usize, const N: usize, const M: usize> {
    /// Predicted state at the end of each period.
    pub states: [PlanarState<T, F>; N],
    /// Per floor: absolute centre acceleration x, y (m/s²) and corner yaw part `r_c·θ̈`
    /// (m/s²) at the end of each period.
    pub accel: [[[T; ACCEL_PARTS]; F]; N],
    /// `∂accel[j][f][a] / ∂column` (m/s² per A), zero for columns past period `j`.
    pub d_accel: [[[[T; M]; ACCEL_PARTS]; F]; N],
    /// Each pad's stroke `|u_k|` (m) at the start of each period.
    pub stroke_start: [[T; PADS]; N],
    /// Each pad's deflection `u_k` (m) at the end of each period.
    pub u_end: [[Vector2<T>; PADS]; N],
    /// `∂u_end[j][k][axis] / ∂column` (m/A).
    pub d_u_end: [[[[T; M]; 2]; PADS]; N],
}

impl<T: Real, const F: usize, const N: usize, const M: usize> Default
    for PlanarLinearisation<T, F, N, M>
{
    fn default() -> Self {
        Self {
            states: [PlanarState::rest(); N],
            accel: [[[T::zero(); ACCEL_PARTS]; F]; N],
            d_accel: [[[[T::zero(); M]; ACCEL_PARTS]; F]; N],
            stroke_start: [[T::zero(); PADS]; N],
            u_end: [[Vector2::zeros(); PADS]; N],
            d_u_end: [[[[T::zero(); M]; 2]; PADS]; N],
        }
    }
}

impl<T: Real, const F: usize, const N: usize, const M: usize> PlanarLinearisation<T, F, N, M> {
    /// Whether every value and derivative is finite.
    pub fn is_finite(&self) -> bool {
        self.states.iter().all(|s| s.is_finite())
            && self.accel.iter().flatten().flatten().all(|v| v.is_finite())
            && self
                .d_accel
                .iter()
                .flatten()
                .flatten()
                .flatten()
                .all(|v| v.is_finite())
            && self
                .u_end
                .iter()
                .flatten()
                .all(|u| u.iter().all(|v| v.is_finite()))
            && self
                .d_u_end
                .iter()
                .flatten()
                .flatten()
                .flatten()
                .all(|v| v.is_finite())
    }
}

/// Predicts from `z0` with the currents `plan[j] = [u_{j,1}, u_{j,2}]` (A), `substeps` RK4
/// steps of `ts / substeps` per period, the ground acceleration of substep `s` of period `j`
/// given by `ag(j, s)` as the RK4 triple `[a(t), a(t + dt/2), a(t + dt)]` (m/s², both
/// components), `r_c` (m) the corner distance of the yaw part; fills `out` with the values
/// (bit for bit the plant's [`PlanarPlant::rk4_step`]) and, when `with_derivatives`, the
/// sensitivities (`cols`: the state tangents' workspace). Allocation-free.
#[allow(clippy::too_many_arguments)]
pub fn predict<T: Real, const F: usize, const N: usize, const M: usize>(
    plant: &PlanarPlant<T, F>,
    z0: &PlanarState<T, F>,
    plan: &[[T; PADS]; N],
    ts: T,
    substeps: usize,
    r_c: T,
    ag: impl Fn(usize, usize) -> [[T; 2]; 3],
    with_derivatives: bool,
    cols: &mut [PlanarState<T, F>; M],
    out: &mut PlanarLinearisation<T, F, N, M>,
) {
    let substeps = substeps.max(1);
    let dt = ts / c::<T>(substeps as f64);
    let half = dt * c::<T>(0.5);
    let sixth = dt / c::<T>(6.0);
    let two = c::<T>(2.0);
    for col in cols.iter_mut() {
        *col = PlanarState::rest();
    }
    let mut s = *z0;
    for j in 0..N {
        let i = plan[j];
        for k in 0..PADS {
            out.stroke_start[j][k] = plant.pad_deflection(&s, k).norm();
        }
        // Columns this period's quantities depend on: those of periods 0..=j.
        let live = (2 * (j + 1)).min(M);
        let mut last_ag = [T::zero(); 2];
        for sub in 0..substeps {
            let g = ag(j, sub);
            last_ag = g[2];
            if with_derivatives {
                // The RK4 stage points, as the plant's rk4_step forms them.
                let k1 = plant.derivative(&s, g[0], i);
                let y2 = axpy(&s, half, &k1);
                let k2 = plant.derivative(&y2, g[1], i);
                let y3 = axpy(&s, half, &k2);
                let k3 = plant.derivative(&y3, g[1], i);
                let y4 = axpy(&s, dt, &k3);
                let ps = [
                    slopes_at(plant, &s, i),
                    slopes_at(plant, &y2, i),
                    slopes_at(plant, &y3, i),
                    slopes_at(plant, &y4, i),
                ];
                for (cidx, col) in cols.iter_mut().enumerate().take(live) {
                    let mut di = [T::zero(); PADS];
                    if cidx / 2 == j {
                        di[cidx % 2] = T::one();
                    }
                    let d1 = d_derivative(plant, &ps[0], col, di);
                    let d2 = d_derivative(plant, &ps[1], &axpy(col, half, &d1), di);
                    let d3 = d_derivative(plant, &ps[2], &axpy(col, half, &d2), di);
                    let d4 = d_derivative(plant, &ps[3], &axpy(col, dt, &d3), di);
                    for f in 0..F {
                        col.q[f] += (d1.q[f] + d2.q[f] * two + d3.q[f] * two + d4.q[f]) * sixth;
                        col.v[f] += (d1.v[f] + d2.v[f] * two + d3.v[f] * two + d4.v[f]) * sixth;
                    }
                }
            }
            s = plant.rk4_step(&s, dt, g, i);
        }
        out.states[j] = s;
        let rel = plant.relative_accel(&s, last_ag, i);
        for f in 0..F {
            out.accel[j][f] = [
                rel[f][0] + last_ag[0],
                rel[f][1] + last_ag[1],
                r_c * rel[f][2],
            ];
        }
        for k in 0..PADS {
            out.u_end[j][k] = plant.pad_deflection(&s, k);
        }
        if !with_derivatives {
            continue;
        }
        let ps = slopes_at(plant, &s, i);
        for f in 0..F {
            for a in 0..ACCEL_PARTS {
                out.d_accel[j][f][a] = [T::zero(); M];
            }
        }
        for k in 0..PADS {
            out.d_u_end[j][k] = [[T::zero(); M]; 2];
        }
        for (cidx, col) in cols.iter().enumerate().take(live) {
            let mut di = [T::zero(); PADS];
            if cidx / 2 == j {
                di[cidx % 2] = T::one();
            }
            let da = d_derivative(plant, &ps, col, di).v;
            for f in 0..F {
                out.d_accel[j][f][0][cidx] = da[f][0];
                out.d_accel[j][f][1][cidx] = da[f][1];
                out.d_accel[j][f][2][cidx] = r_c * da[f][2];
            }
            for k in 0..PADS {
                let du = at_point(plant.pads[k].position, &col.q[0]);
                out.d_u_end[j][k][0][cidx] = du[0];
                out.d_u_end[j][k][1][cidx] = du[1];
            }
        }
    }
}
