//! The prediction of the nonlinear MPC: the plant's own RK4 (the device's force law and the
//! BTU on the shear building) over the horizon, the current held over each control period,
//! with forward sensitivities of every predicted state and floor acceleration to every current
//! of the horizon, differentiated through the RK4 stages (exact derivatives of the discrete
//! prediction, not of the ODE).
//!
//! The building part is linear: `ẍ_r = A_x x_r + A_v ẋ_r + b_f F + b_g a_g`, with the isolator
//! force `F = F_MRE(x_r1, ẋ_r1, I) + F_BTU(ẋ_r1)`. `A_x`, `A_v` and `b_f` are read off the
//! building's own `relative_accel` at setup, so the derivatives follow whatever structure the
//! plant has; the values come from `Plant::derivative` itself.

use mre_model::{c, Actuation, IsolatedPlant, Plant, Real, State};
use nalgebra::{SMatrix, SVector};

/// The constant (linear) part of the floor accelerations, read off the building.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearPart<T, const F: usize> {
    /// `∂ẍ_r/∂x_r` without the isolator (1/s²).
    pub ax: SMatrix<T, F, F>,
    /// `∂ẍ_r/∂ẋ_r` without the isolator (1/s).
    pub av: SMatrix<T, F, F>,
    /// `∂ẍ_r/∂F` of the isolator force on floor 1 (1/kg).
    pub bf: SVector<T, F>,
}

impl<T: Real, const F: usize> LinearPart<T, F> {
    /// Reads the linear part off the plant's building (exact: the map is linear).
    pub fn of(plant: &IsolatedPlant<T, F>) -> Self {
        let b = &plant.building;
        let base = plant.base();
        let z = SVector::<T, F>::zeros();
        let a0 = b.relative_accel(&z, &z, T::zero(), T::zero(), base);
        let mut ax = SMatrix::<T, F, F>::zeros();
        let mut av = SMatrix::<T, F, F>::zeros();
        for i in 0..F {
            let mut e = z;
            e[i] = T::one();
            ax.set_column(
                i,
                &(b.relative_accel(&e, &z, T::zero(), T::zero(), base) - a0),
            );
            av.set_column(
                i,
                &(b.relative_accel(&z, &e, T::zero(), T::zero(), base) - a0),
            );
        }
        let bf = b.relative_accel(&z, &z, T::zero(), T::one(), base) - a0;
        Self { ax, av, bf }
    }
}

/// Partial derivatives of the isolator force at one point: `∂F/∂x_r1`, `∂F/∂ẋ_r1`, `∂F/∂I`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct ForceSlopes<T> {
    fx: T,
    fv: T,
    fi: T,
}

fn slopes<T: Real, const F: usize>(
    p: &IsolatedPlant<T, F>,
    s: &State<T, F>,
    i: T,
) -> ForceSlopes<T> {
    let q = p.isolator.params();
    let (x, v) = (s.x[0], s.v[0]);
    let two = c::<T>(2.0);
    ForceSlopes {
        fx: p.isolator.tangent_stiffness(x, i),
        fv: q.damping(i) + p.btu.slope(v),
        fi: q.k1 * x
            + (q.sigma1 + two * q.sigma2 * i) * v
            + (q.alpha1 + two * q.alpha2 * i) * x * x * x,
    }
}

/// A column of state sensitivities `(∂x_r/∂p, ∂ẋ_r/∂p)`.
type Col<T, const F: usize> = (SVector<T, F>, SVector<T, F>);

/// Derivative of the state derivative along a sensitivity column, with `di = ∂I/∂p`.
#[inline]
fn d_rhs<T: Real, const F: usize>(
    lin: &LinearPart<T, F>,
    fs: &ForceSlopes<T>,
    dz: &Col<T, F>,
    di: T,
) -> Col<T, F> {
    let df = fs.fx * dz.0[0] + fs.fv * dz.1[0] + fs.fi * di;
    (dz.1, lin.ax * dz.0 + lin.av * dz.1 + lin.bf * df)
}

/// The prediction along a plan and its first derivatives (all on the stack).
///
/// Indexing: period `j` (0-based) holds current `u_j` from `t_0 + j·Ts` to `t_0 + (j+1)·Ts`;
/// `states[j]` is the state at its end, `accel[j]` the absolute floor accelerations there
/// (with `u_j` still applied), `x1_start[j]` the stroke at its start (`x1_start[0]` measured).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearisation<T, const F: usize, const N: usize> {
    /// Predicted state at the end of each period.
    pub states: [State<T, F>; N],
    /// Predicted absolute floor accelerations (m/s²) at the end of each period.
    pub accel: [[T; F]; N],
    /// `∂accel[j][i] / ∂u_k` (m/s² per A), zero for `k > j`.
    pub d_accel: [[[T; N]; F]; N],
    /// Predicted isolator stroke (m) at the start of each period.
    pub x1_start: [T; N],
    /// Predicted isolator stroke (m) at the end of each period.
    pub x1_end: [T; N],
    /// `∂x1_end[j] / ∂u_k` (m/A), zero for `k > j`.
    pub d_x1_end: [[T; N]; N],
    /// `∂x_r(t_N) / ∂u_k` (m/A): the relative displacements at the horizon's end (for the
    /// terminal cost).
    pub d_x_end: [SVector<T, F>; N],
    /// `∂ẋ_r(t_N) / ∂u_k` (m/s per A): the relative velocities at the horizon's end.
    pub d_v_end: [SVector<T, F>; N],
}

impl<T: Real, const F: usize, const N: usize> Default for Linearisation<T, F, N> {
    fn default() -> Self {
        Self {
            states: [State::rest(); N],
            accel: [[T::zero(); F]; N],
            d_accel: [[[T::zero(); N]; F]; N],
            x1_start: [T::zero(); N],
            x1_end: [T::zero(); N],
            d_x1_end: [[T::zero(); N]; N],
            d_x_end: [SVector::zeros(); N],
            d_v_end: [SVector::zeros(); N],
        }
    }
}

impl<T: Real, const F: usize, const N: usize> Linearisation<T, F, N> {
    /// Whether every value and derivative is finite.
    pub fn is_finite(&self) -> bool {
        self.states.iter().all(|s| s.is_finite())
            && self.accel.iter().flatten().all(|v| v.is_finite())
            && self
                .d_accel
                .iter()
                .flatten()
                .flatten()
                .all(|v| v.is_finite())
            && self.d_x1_end.iter().flatten().all(|v| v.is_finite())
            && self
                .d_x_end
                .iter()
                .chain(&self.d_v_end)
                .all(|v| v.iter().all(|e| e.is_finite()))
    }
}

/// Predicts from `z0` with the currents `u` (A), `substeps` RK4 steps of `ts / substeps` per
/// period, the ground acceleration of substep `s` of period `j` given by `ag(j, s)` as the RK4
/// triple `[a(t), a(t + dt/2), a(t + dt)]` (m/s²), and fills `out` with the values and, when
/// `with_derivatives`, the sensitivities. Values are bit-for-bit the plant's
/// [`Plant::rk4_step`]. Allocation-free.
#[allow(clippy::too_many_arguments)]
pub fn linearise<T: Real, const F: usize, const N: usize>(
    plant: &IsolatedPlant<T, F>,
    lin: &LinearPart<T, F>,
    z0: &State<T, F>,
    u: &[T; N],
    ts: T,
    substeps: usize,
    ag: impl Fn(usize, usize) -> [T; 3],
    with_derivatives: bool,
    out: &mut Linearisation<T, F, N>,
) {
    linearise_with(
        plant,
        lin,
        z0,
        u,
        ts,
        substeps,
        ag,
        with_derivatives,
        None,
        None,
        out,
    );
}

/// The coil's first-order lag in the prediction (`[coil] tau_s`, DESIGN §2): over each RK4
/// substep the coil current is held at `i ← i + (u_j − i)·beta` (updated at the substep's
/// start, as the simulation's coil does), with `beta = 1 − exp(−dt/τ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoilLag<T> {
    /// `1 − exp(−dt/τ)` for the prediction's substep `dt` (dimensionless, in (0, 1]).
    pub beta: T,
    /// The coil current at the start of the horizon (A).
    pub i0: T,
}

/// Where the floor accelerations inside a period go: called at the end of every substep but
/// the last of each period with (period `j`, substep `s`, the absolute floor accelerations
/// (m/s²), their derivatives `∂a_f/∂u_k` (m/s² per A, zero for `k > j`)).
pub type SubstepSink<'a, T, const F: usize, const N: usize> =
    &'a mut dyn FnMut(usize, usize, &[T; F], &[[T; N]; F]);

/// [`linearise`] with the coil lag as a state (`coil`: the current each substep sees is the
/// lagged command, and its derivatives follow the lag) and the floor accelerations inside
/// each period handed to `sink` (with their derivatives when `with_derivatives`). With
/// `coil = None` and `sink = None` this is [`linearise`]. Allocation-free.
#[allow(clippy::too_many_arguments)]
pub fn linearise_with<T: Real, const F: usize, const N: usize>(
    plant: &IsolatedPlant<T, F>,
    lin: &LinearPart<T, F>,
    z0: &State<T, F>,
    u: &[T; N],
    ts: T,
    substeps: usize,
    ag: impl Fn(usize, usize) -> [T; 3],
    with_derivatives: bool,
    coil: Option<CoilLag<T>>,
    mut sink: Option<SubstepSink<'_, T, F, N>>,
    out: &mut Linearisation<T, F, N>,
) {
    let substeps = substeps.max(1);
    let dt = ts / c::<T>(substeps as f64);
    let half = dt * c::<T>(0.5);
    let sixth = dt / c::<T>(6.0);
    let two = c::<T>(2.0);
    let zero = SVector::<T, F>::zeros();
    // Sensitivity columns of the current state, one per decision (k ≤ j live).
    let mut sens: [Col<T, F>; N] = [(zero, zero); N];
    // The coil current and its derivatives `∂i/∂u_k` (without a lag: `u_j` and `δ_jk`).
    let mut coil_i = coil.map_or(T::zero(), |c| c.i0);
    let mut d_coil = [T::zero(); N];
    let mut z = *z0;
    let mut last_ag = T::zero();
    let mut i = T::zero();
    for j in 0..N {
        out.x1_start[j] = z.x[0];
        for s in 0..substeps {
            match coil {
                Some(c) => {
                    coil_i += (u[j] - coil_i) * c.beta;
                    if with_derivatives {
                        for (k, d) in d_coil.iter_mut().enumerate().take(j + 1) {
                            let own = if k == j { c.beta } else { T::zero() };
                            *d = *d * (T::one() - c.beta) + own;
                        }
                    }
                    i = coil_i;
                }
                None => {
                    i = u[j];
                    if s == 0 && with_derivatives {
                        d_coil = [T::zero(); N];
                        d_coil[j] = T::one();
                    }
                }
            }
            let act = Actuation::Current(i);
            let g = ag(j, s);
            last_ag = g[2];
            let k1 = plant.derivative(&z, g[0], act);
            let z2 = State {
                x: z.x + k1.x * half,
                v: z.v + k1.v * half,
            };
            let k2 = plant.derivative(&z2, g[1], act);
            let z3 = State {
                x: z.x + k2.x * half,
                v: z.v + k2.v * half,
            };
            let k3 = plant.derivative(&z3, g[1], act);
            let z4 = State {
                x: z.x + k3.x * dt,
                v: z.v + k3.v * dt,
            };
            let k4 = plant.derivative(&z4, g[2], act);
            if with_derivatives {
                let f1 = slopes(plant, &z, i);
                let f2 = slopes(plant, &z2, i);
                let f3 = slopes(plant, &z3, i);
                let f4 = slopes(plant, &z4, i);
                for (k, col) in sens.iter_mut().enumerate().take(j + 1) {
                    let di = d_coil[k];
                    let d1 = d_rhs(lin, &f1, col, di);
                    let d2 = d_rhs(lin, &f2, &(col.0 + d1.0 * half, col.1 + d1.1 * half), di);
                    let d3 = d_rhs(lin, &f3, &(col.0 + d2.0 * half, col.1 + d2.1 * half), di);
                    let d4 = d_rhs(lin, &f4, &(col.0 + d3.0 * dt, col.1 + d3.1 * dt), di);
                    col.0 += (d1.0 + d2.0 * two + d3.0 * two + d4.0) * sixth;
                    col.1 += (d1.1 + d2.1 * two + d3.1 * two + d4.1) * sixth;
                }
            }
            z = State {
                x: z.x + (k1.x + k2.x * two + k3.x * two + k4.x) * sixth,
                v: z.v + (k1.v + k2.v * two + k3.v * two + k4.v) * sixth,
            };
            if s + 1 < substeps {
                if let Some(sink) = sink.as_mut() {
                    let a = plant.absolute_accel(&z, last_ag, act);
                    let mut aa = [T::zero(); F];
                    let mut da = [[T::zero(); N]; F];
                    for f in 0..F {
                        aa[f] = a[f];
                    }
                    if with_derivatives {
                        let fe = slopes(plant, &z, i);
                        for (k, col) in sens.iter().enumerate().take(j + 1) {
                            let (_, dacc) = d_rhs(lin, &fe, col, d_coil[k]);
                            for f in 0..F {
                                da[f][k] = dacc[f];
                            }
                        }
                    }
                    sink(j, s, &aa, &da);
                }
            }
        }
        let act = Actuation::Current(i);
        out.states[j] = z;
        out.x1_end[j] = z.x[0];
        let a = plant.absolute_accel(&z, last_ag, act);
        for f in 0..F {
            out.accel[j][f] = a[f];
        }
        if with_derivatives {
            let fe = slopes(plant, &z, i);
            for k in 0..N {
                if k > j {
                    out.d_x1_end[j][k] = T::zero();
                    for f in 0..F {
                        out.d_accel[j][f][k] = T::zero();
                    }
                    continue;
                }
                let col = &sens[k];
                out.d_x1_end[j][k] = col.0[0];
                let (_, dacc) = d_rhs(lin, &fe, col, d_coil[k]);
                for f in 0..F {
                    out.d_accel[j][f][k] = dacc[f];
                }
            }
        }
    }
    if with_derivatives {
        for (k, col) in sens.iter().enumerate() {
            out.d_x_end[k] = col.0;
            out.d_v_end[k] = col.1;
        }
    }
}
