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

use mre_model::{c, IsolatedPlant, Plant, Real, State};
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

/// `tanh(ẋ_r1 / v_ε)` of the BTU at velocity `v` (m/s): the one transcendental of the right-hand
/// side, evaluated once per point and shared by the force and its slope.
#[inline]
fn btu_tanh<T: Real, const F: usize>(p: &IsolatedPlant<T, F>, v: T) -> T {
    (v / p.btu.v_eps()).tanh()
}

/// The force slopes at state `s` and current `i`, with `t` = [`btu_tanh`] at `s.v[0]` (the
/// BTU's slope `μ·W·(1 − t²)/v_ε` as `Btu::slope` computes it).
fn slopes<T: Real, const F: usize>(
    p: &IsolatedPlant<T, F>,
    s: &State<T, F>,
    i: T,
    t: T,
) -> ForceSlopes<T> {
    let q = p.isolator.params();
    let (x, v) = (s.x[0], s.v[0]);
    let two = c::<T>(2.0);
    let b = &p.btu;
    ForceSlopes {
        fx: p.isolator.tangent_stiffness(x, i),
        fv: q.damping(i) + b.mu() * b.weight() * (T::one() - t * t) / b.v_eps(),
        fi: q.k1 * x
            + (q.sigma1 + two * q.sigma2 * i) * v
            + (q.alpha1 + two * q.alpha2 * i) * x * x * x,
    }
}

/// `Plant::derivative` of the isolated plant at state `s`, ground acceleration `ag` and current
/// `i`, with `t` = [`btu_tanh`] at `s.v[0]`: the same operations in the same order (the BTU's
/// force `μ·W·t` as `Btu::force` computes it), so the values are bit for bit the plant's.
#[inline]
fn rhs<T: Real, const F: usize>(
    p: &IsolatedPlant<T, F>,
    s: &State<T, F>,
    ag: T,
    i: T,
    t: T,
) -> State<T, F> {
    let b = &p.btu;
    let f = p.isolator.force(s.x[0], s.v[0], i) + b.mu() * b.weight() * t;
    State {
        x: s.v,
        v: p.building.relative_accel(&s.x, &s.v, ag, f, p.base()),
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

/// A substep's `dt`, `dt/2` and `dt/6` (s).
#[derive(Debug, Clone, Copy)]
struct StepSizes<T> {
    dt: T,
    half: T,
    sixth: T,
}

/// One RK4 substep of a sensitivity column: the tangent of the RK4 step at stage slopes `fs`
/// (the stages' force slopes), with `di = ∂I/∂p` held over the substep.
#[inline]
fn rk4_tangent<T: Real, const F: usize>(
    lin: &LinearPart<T, F>,
    fs: &[ForceSlopes<T>; 4],
    h: &StepSizes<T>,
    col: &mut Col<T, F>,
    di: T,
) {
    let StepSizes { dt, half, sixth } = *h;
    let two = c::<T>(2.0);
    let d1 = d_rhs(lin, &fs[0], col, di);
    let d2 = d_rhs(lin, &fs[1], &(col.0 + d1.0 * half, col.1 + d1.1 * half), di);
    let d3 = d_rhs(lin, &fs[2], &(col.0 + d2.0 * half, col.1 + d2.1 * half), di);
    let d4 = d_rhs(lin, &fs[3], &(col.0 + d3.0 * dt, col.1 + d3.1 * dt), di);
    col.0 += (d1.0 + d2.0 * two + d3.0 * two + d4.0) * sixth;
    col.1 += (d1.1 + d2.1 * two + d3.1 * two + d4.1) * sixth;
}

/// Whether period `j` propagates its `j` earlier sensitivity columns through the period's
/// transition matrix `Φ_j` (`2F` basis columns carried through the substeps, then `j`
/// products by the `2F × 2F` matrix) rather than each column through every substep. Without
/// a coil lag an earlier current does not enter period `j` (`∂I/∂u_k = 0` for `k < j`), so
/// those columns all evolve by the same linear map: the cheaper way by a count of
/// multiply-adds (a column's RK4 tangent substep ≈ `8F² + 20F`, a product by `Φ_j` `4F²`).
fn transition_pays(j: usize, floors: usize, substeps: usize) -> bool {
    let per_substep = 8 * floors * floors + 20 * floors;
    let product = 4 * floors * floors;
    let direct = j * substeps * per_substep;
    let via_phi = 2 * floors * substeps * per_substep + j * product;
    via_phi < direct
}

/// `col ← Φ·col` for every column of `cols`, with `Φ` given by its columns: `phi_x[c]` the
/// image of the unit displacement `x_c`, `phi_v[c]` that of the unit velocity `ẋ_c`.
#[inline]
fn apply_transition<T: Real, const F: usize>(
    phi_x: &[Col<T, F>; F],
    phi_v: &[Col<T, F>; F],
    cols: &mut [Col<T, F>],
) {
    for col in cols {
        let old = *col;
        let mut new = (SVector::<T, F>::zeros(), SVector::<T, F>::zeros());
        for c in 0..F {
            new.0 += phi_x[c].0 * old.0[c] + phi_v[c].0 * old.1[c];
            new.1 += phi_x[c].1 * old.0[c] + phi_v[c].1 * old.1[c];
        }
        *col = new;
    }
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
    /// Whether every value and derivative is finite. Branch-free over the ~1,500 values:
    /// `x·0` is `±0` for finite `x` and NaN for an infinity or a NaN, so the sum of the
    /// products is 0 exactly when every value is finite (it cannot overflow).
    pub fn is_finite(&self) -> bool {
        // One out-of-line copy of the loop (flash), called for each field. (Four partial sums
        // on the large fields were tried: the same host count, +1k instructions a step on the
        // MCU.)
        #[inline(never)]
        fn zeros<T: Real>(acc: T, values: &[T]) -> T {
            values.iter().fold(acc, |a, v| a + *v * T::zero())
        }
        let mut z = T::zero();
        for s in &self.states {
            z = zeros(zeros(z, s.x.as_slice()), s.v.as_slice());
        }
        z = zeros(z, self.accel.as_flattened());
        z = zeros(z, self.d_accel.as_flattened().as_flattened());
        z = zeros(z, self.d_x1_end.as_flattened());
        for v in self.d_x_end.iter().chain(&self.d_v_end) {
            z = zeros(z, v.as_slice());
        }
        z == T::zero()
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
    forward(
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
        Sensitivities::Transition,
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

/// How [`forward`] propagates the sensitivity columns (the predicted values are the same,
/// the plant's RK4, in every mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sensitivities {
    /// Every column through every substep: the plain forward sensitivities, the reference the
    /// other modes are tested against.
    Columnwise,
    /// As `Columnwise`, the earlier columns of late periods through the period's transition
    /// matrix where it pays ([`transition_pays`]); equal to rounding (the controller's
    /// default). Without a coil lag and without a `sink` only; otherwise `Columnwise`.
    Transition,
    /// One RK4 step of the variational equation per period (setting
    /// `sensitivities_one_step`): `Ṡ = J(z(t))·S + b(t)` integrated by one RK4 step of `ts`
    /// with the Jacobians at the period's start, its middle (a point of the fine prediction at
    /// `t0 + ts/2`) and its end, instead of the exact derivative of the `substeps` fine steps.
    /// The derivatives approximate the fine ones to the RK4 error of one period. The earlier
    /// columns of late periods go through the period's one-step transition matrix where it
    /// pays ([`transition_pays`] with one substep: periods 9–19 for 3 floors), equal to
    /// `OneStepColumnwise` to rounding. With a coil lag or a `sink` (or one substep) this is
    /// `Columnwise`.
    OneStep,
    /// `OneStep` with every column through the period's tangent step (the reference of its
    /// transition path).
    OneStepColumnwise,
}

/// [`linearise`] with the coil lag as a state (`coil`: the current each substep sees is the
/// lagged command, and its derivatives follow the lag), the floor accelerations inside each
/// period handed to `sink` (with their derivatives when `with_derivatives`), and the
/// sensitivities propagated as `mode` says ([`Sensitivities`]). With `coil = None`, `sink =
/// None` and `Sensitivities::Transition` this is [`linearise`]. Allocation-free.
///
/// Cost (DESIGN §13's RTI on the MCU): the BTU's `tanh` is evaluated once per RK4 point and
/// shared by the force, its slope and the next substep's first stage; without a coil lag and
/// without a `sink`, `Transition` carries the earlier sensitivity columns of a late period
/// through the period's transition matrix ([`transition_pays`]).
#[allow(clippy::too_many_arguments)]
pub fn forward<T: Real, const F: usize, const N: usize>(
    plant: &IsolatedPlant<T, F>,
    lin: &LinearPart<T, F>,
    z0: &State<T, F>,
    u: &[T; N],
    ts: T,
    substeps: usize,
    ag: impl Fn(usize, usize) -> [T; 3],
    with_derivatives: bool,
    coil: Option<CoilLag<T>>,
    sink: Option<SubstepSink<'_, T, F, N>>,
    mode: Sensitivities,
    out: &mut Linearisation<T, F, N>,
) {
    forward_blocks(
        plant,
        lin,
        z0,
        u,
        ts,
        substeps,
        &[1; N],
        ag,
        with_derivatives,
        coil,
        sink,
        mode,
        out,
    );
}

/// [`forward`] with move blocking: decision `j` holds `u_j` for `blocks[j]` periods of `ts`,
/// i.e. `blocks[j] · substeps` RK4 substeps of the unchanged `dt = ts / substeps`
/// ([`super::blocks`]). The index `j` of [`Linearisation`] and of `ag(j, s)` / `sink` is the
/// decision's (`s` counts the substeps from the decision's start, `0 … blocks[j]·substeps`);
/// `x1_start[j]` is the stroke at the decision's start. With every block 1 this is
/// [`forward`] bit for bit (the same operations). Every block must be ≥ 1.
#[allow(clippy::too_many_arguments)]
pub fn forward_blocks<T: Real, const F: usize, const N: usize>(
    plant: &IsolatedPlant<T, F>,
    lin: &LinearPart<T, F>,
    z0: &State<T, F>,
    u: &[T; N],
    ts: T,
    substeps: usize,
    blocks: &[usize; N],
    ag: impl Fn(usize, usize) -> [T; 3],
    with_derivatives: bool,
    coil: Option<CoilLag<T>>,
    mut sink: Option<SubstepSink<'_, T, F, N>>,
    mode: Sensitivities,
    out: &mut Linearisation<T, F, N>,
) {
    let plain = coil.is_none() && sink.is_none();
    let one_step = with_derivatives
        && plain
        && matches!(
            mode,
            Sensitivities::OneStep | Sensitivities::OneStepColumnwise
        )
        && substeps > 1;
    let substeps = substeps.max(1);
    let dt = ts / c::<T>(substeps as f64);
    let half = dt * c::<T>(0.5);
    let sixth = dt / c::<T>(6.0);
    let two = c::<T>(2.0);
    let sizes = StepSizes { dt, half, sixth };
    let zero = SVector::<T, F>::zeros();
    // Sensitivity columns of the current state, one per decision (k ≤ j live).
    let mut sens: [Col<T, F>; N] = [(zero, zero); N];
    // The columns of a period's transition matrix (unit in x_c, unit in ẋ_c at its start).
    let mut phi_x: [Col<T, F>; F] = [(zero, zero); F];
    let mut phi_v: [Col<T, F>; F] = [(zero, zero); F];
    // The coil current and its derivatives `∂i/∂u_k` (without a lag: `u_j` and `δ_jk`).
    let mut coil_i = coil.map_or(T::zero(), |c| c.i0);
    let mut d_coil = [T::zero(); N];
    let mut z = *z0;
    // The BTU's tanh at `z`, carried from the end of one substep to the start of the next.
    let mut t_z = btu_tanh(plant, z.v[0]);
    let mut last_ag = T::zero();
    let mut i = T::zero();
    // The force slopes at a period's start and middle (one-step sensitivities).
    let (mut f_start, mut f_mid) = (ForceSlopes::default(), ForceSlopes::default());
    let one_period = StepSizes {
        dt: ts,
        half: ts * c::<T>(0.5),
        sixth: ts / c::<T>(6.0),
    };
    for j in 0..N {
        out.x1_start[j] = z.x[0];
        // This decision's substeps and (one-step sensitivities) its one RK4 step.
        let block = blocks[j].max(1);
        let steps = block * substeps;
        let period = if block == 1 {
            one_period
        } else {
            let p = ts * c::<T>(block as f64);
            StepSizes {
                dt: p,
                half: p * c::<T>(0.5),
                sixth: p / c::<T>(6.0),
            }
        };
        let via_phi = with_derivatives
            && plain
            && mode == Sensitivities::Transition
            && transition_pays(j, F, steps);
        if via_phi {
            for c in 0..F {
                phi_x[c] = (zero, zero);
                phi_x[c].0[c] = T::one();
                phi_v[c] = (zero, zero);
                phi_v[c].1[c] = T::one();
            }
        }
        for s in 0..steps {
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
            let g = ag(j, s);
            last_ag = g[2];
            let t1 = t_z;
            let k1 = rhs(plant, &z, g[0], i, t1);
            let z2 = State {
                x: z.x + k1.x * half,
                v: z.v + k1.v * half,
            };
            let t2 = btu_tanh(plant, z2.v[0]);
            let k2 = rhs(plant, &z2, g[1], i, t2);
            let z3 = State {
                x: z.x + k2.x * half,
                v: z.v + k2.v * half,
            };
            let t3 = btu_tanh(plant, z3.v[0]);
            let k3 = rhs(plant, &z3, g[1], i, t3);
            let z4 = State {
                x: z.x + k3.x * dt,
                v: z.v + k3.v * dt,
            };
            let t4 = btu_tanh(plant, z4.v[0]);
            let k4 = rhs(plant, &z4, g[2], i, t4);
            if one_step {
                if s == 0 {
                    f_start = slopes(plant, &z, i, t1);
                }
                // The point at t0 + ts/2: a substep's start (even count) or the midpoint
                // stage of the middle substep (odd count).
                if s == steps / 2 {
                    f_mid = if steps.is_multiple_of(2) {
                        slopes(plant, &z, i, t1)
                    } else {
                        slopes(plant, &z2, i, t2)
                    };
                }
            } else if with_derivatives {
                let fs = [
                    slopes(plant, &z, i, t1),
                    slopes(plant, &z2, i, t2),
                    slopes(plant, &z3, i, t3),
                    slopes(plant, &z4, i, t4),
                ];
                if via_phi {
                    for col in phi_x.iter_mut().chain(phi_v.iter_mut()) {
                        rk4_tangent(lin, &fs, &sizes, col, T::zero());
                    }
                    rk4_tangent(lin, &fs, &sizes, &mut sens[j], d_coil[j]);
                } else {
                    for (k, col) in sens.iter_mut().enumerate().take(j + 1) {
                        rk4_tangent(lin, &fs, &sizes, col, d_coil[k]);
                    }
                }
            }
            z = State {
                x: z.x + (k1.x + k2.x * two + k3.x * two + k4.x) * sixth,
                v: z.v + (k1.v + k2.v * two + k3.v * two + k4.v) * sixth,
            };
            t_z = btu_tanh(plant, z.v[0]);
            if s + 1 < steps {
                if let Some(sink) = sink.as_mut() {
                    let a = rhs(plant, &z, last_ag, i, t_z).v.add_scalar(last_ag);
                    let mut aa = [T::zero(); F];
                    let mut da = [[T::zero(); N]; F];
                    for f in 0..F {
                        aa[f] = a[f];
                    }
                    if with_derivatives {
                        let fe = slopes(plant, &z, i, t_z);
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
        if via_phi {
            // The earlier columns through the period's transition: Φ_j·col.
            apply_transition(&phi_x, &phi_v, &mut sens[..j]);
        }
        // The force slopes at the decision's end: the one-step tangent's last stage and the
        // end accelerations' rows below (computed once for both).
        let fe = if with_derivatives {
            slopes(plant, &z, i, t_z)
        } else {
            ForceSlopes::default()
        };
        if one_step {
            let fs = [f_start, f_mid, f_mid, fe];
            if mode == Sensitivities::OneStep && transition_pays(j, F, 1) {
                // Φ_j from the 2F basis columns through the period's one tangent step, then
                // the earlier columns by Φ_j (without a lag they get no current term).
                for c in 0..F {
                    phi_x[c] = (zero, zero);
                    phi_x[c].0[c] = T::one();
                    phi_v[c] = (zero, zero);
                    phi_v[c].1[c] = T::one();
                }
                for col in phi_x.iter_mut().chain(phi_v.iter_mut()) {
                    rk4_tangent(lin, &fs, &period, col, T::zero());
                }
                rk4_tangent(lin, &fs, &period, &mut sens[j], d_coil[j]);
                apply_transition(&phi_x, &phi_v, &mut sens[..j]);
            } else {
                for (k, col) in sens.iter_mut().enumerate().take(j + 1) {
                    rk4_tangent(lin, &fs, &period, col, d_coil[k]);
                }
            }
        }
        out.states[j] = z;
        out.x1_end[j] = z.x[0];
        let a = rhs(plant, &z, last_ag, i, t_z).v.add_scalar(last_ag);
        for f in 0..F {
            out.accel[j][f] = a[f];
        }
        if with_derivatives {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_finite_finds_every_non_finite_field() {
        let mut lin = Linearisation::<f64, 3, 4>::default();
        lin.accel[1][2] = -3.0e300;
        lin.d_accel[3][1][2] = 2.0e300;
        assert!(lin.is_finite(), "large finite values are finite");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut cases: [Linearisation<f64, 3, 4>; 7] = core::array::from_fn(|_| lin.clone());
            cases[0].states[2].v[1] = bad;
            cases[1].accel[3][0] = bad;
            cases[2].d_accel[2][2][1] = bad;
            cases[3].d_x1_end[0][0] = bad;
            cases[4].d_x_end[3][2] = bad;
            cases[5].d_v_end[1][0] = bad;
            cases[6].states[0].x[0] = bad;
            for (n, c) in cases.iter().enumerate() {
                assert!(!c.is_finite(), "case {n} with {bad}");
            }
        }
    }
}
