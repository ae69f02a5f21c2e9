//! The linear prediction model of the planar MPC (DESIGN §14) and its condensation over the
//! horizon, for four basis inputs: a unit force along x and along y at each pad.
//!
//! State `z = [q_1, …, q_F, q̇_1, …, q̇_F]`, `q_i = (x, y, θ)` of floor `i` relative to the
//! ground (`S = 6F`). The pads enter in two parts: an isotropic linear spring and dashpot
//! `k_n, c_n` (the pads' linear stiffness and damping at the nominal current, or none), and
//! the input, a force vector `w_k` per pad that the MPC directs along the pad's deflection
//! line (so only `B` depends on the direction, and the condensed maps of the four basis
//! inputs are combined each step, see [`super::mpc`]). The pad force on floor 1 is
//! `k_n u_k + c_n u̇_k + w_k`, acting against the motion as in `mre_model::planar::plant`.
//!
//! Outputs of one step (ZOH, taken as the limit from the left, as the 1-D MPC's
//! `mpc::prediction`): per floor the deflection (floor 1) or drift in x and y, the velocity
//! (difference) in x and y, the absolute acceleration of the geometric centre in x and y, the
//! rotation `θ_i` and the yaw part of a corner's acceleration `r_c θ̈_i` (`r_c` the half
//! diagonal of the plan). With `e = 0` and motion along x only the y and θ outputs vanish and
//! the rest are the 1-D outputs.

// Per-pad and per-floor arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use mre_model::planar::geometry::{generalised, point_map};
use mre_model::planar::{PlanarBuilding, PADS};
use mre_model::{c, Real};
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

use crate::mpc::prediction::OutputWeights;

/// Number of basis inputs: x and y force at each pad.
pub const BASIS: usize = 2 * PADS;

/// Output weights of the planar cost (1/unit²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarWeights<T> {
    /// The 1-D weights, applied per direction (x and y) to deflection, drifts, velocities and
    /// centre accelerations (the force and rate weights are per pad, see [`super::mpc`]).
    pub base: OutputWeights<T>,
    /// Each floor's rotation θ (1/rad²).
    pub theta: T,
    /// Each floor's corner yaw acceleration `r_c θ̈` (s⁴/m²).
    pub yaw_accel: T,
}

/// The outputs of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarOutputs<T, const F: usize> {
    /// Floor-1 deflection then drifts, (x, y) (m).
    pub disp: [Vector2<T>; F],
    /// Floor-1 velocity then velocity differences, (x, y) (m/s).
    pub vel: [Vector2<T>; F],
    /// Absolute acceleration of each floor's geometric centre (m/s²).
    pub acc: [Vector2<T>; F],
    /// Rotation of each floor (rad).
    pub theta: [T; F],
    /// Yaw part of the corner acceleration `r_c θ̈` of each floor (m/s²).
    pub yaw: [T; F],
}

impl<T: Real, const F: usize> PlanarOutputs<T, F> {
    /// `Σ_p Q_p · self_p · other_p`.
    pub fn weighted_dot(&self, o: &Self, w: &PlanarWeights<T>) -> T {
        let mut s = T::zero();
        for i in 0..F {
            let wd = if i == 0 {
                w.base.deflection
            } else {
                w.base.drift
            };
            s += wd * self.disp[i].dot(&o.disp[i]);
            s += w.base.velocity * self.vel[i].dot(&o.vel[i]);
            s += w.base.accel * self.acc[i].dot(&o.acc[i]);
            s += w.theta * self.theta[i] * o.theta[i];
            s += w.yaw_accel * self.yaw[i] * o.yaw[i];
        }
        s
    }
}

/// The continuous and discrete linear model of the planar cabinet with the pads' nominal
/// spring and the four basis inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarLinear<T, const F: usize, const S: usize> {
    building: PlanarBuilding<T, F>,
    pads: [[T; 2]; PADS],
    k_n: T,
    c_n: T,
    corner_radius: T,
    /// Discrete transition `e^{A ts}`.
    pub ad: SMatrix<T, S, S>,
    /// Discrete basis input matrix `Ψ(ts) B` (per N of each basis force).
    pub bd: SMatrix<T, S, BASIS>,
    /// Discrete ground input matrix `Ψ(ts) E` (per m/s² of `a_gx`, `a_gy`).
    pub ed: SMatrix<T, S, 2>,
}

impl<T: Real, const F: usize, const S: usize> PlanarLinear<T, F, S> {
    /// The model of `building` on pads at `pads` (m) with nominal linear stiffness `k_n`
    /// (N/m) and damping `c_n` (N·s/m) per pad, discretised with a zero-order hold at `ts`
    /// (s). `S` must be `6F` (checked by the caller).
    pub fn new(
        building: PlanarBuilding<T, F>,
        pads: [[T; 2]; PADS],
        k_n: T,
        c_n: T,
        ts: T,
    ) -> Self {
        let plan = building.plan();
        let (hx, hy) = (plan.width_x * c(0.5), plan.depth_y * c(0.5));
        let mut m = Self {
            building,
            pads,
            k_n,
            c_n,
            corner_radius: (hx * hx + hy * hy).sqrt(),
            ad: SMatrix::zeros(),
            bd: SMatrix::zeros(),
            ed: SMatrix::zeros(),
        };
        let mut a = SMatrix::<T, S, S>::zeros();
        let mut b = SMatrix::<T, S, BASIS>::zeros();
        let mut e = SMatrix::<T, S, 2>::zeros();
        // The model is linear: its matrices are its response to unit vectors, column by column.
        for s in 0..S {
            let mut z = SVector::<T, S>::zeros();
            z[s] = T::one();
            a.set_column(s, &m.rate(&z, &SVector::zeros(), [T::zero(); 2]));
        }
        for k in 0..BASIS {
            let mut u = SVector::<T, BASIS>::zeros();
            u[k] = T::one();
            b.set_column(k, &m.rate(&SVector::zeros(), &u, [T::zero(); 2]));
        }
        for g in 0..2 {
            let mut r = [T::zero(); 2];
            r[g] = T::one();
            e.set_column(g, &m.rate(&SVector::zeros(), &SVector::zeros(), r));
        }
        let (phi, psi) = zoh(&a, ts);
        m.ad = phi;
        m.bd = psi * b;
        m.ed = psi * e;
        m
    }

    /// Absolute diaphragm accelerations `(ẍ, ẏ, θ̈)` of every floor (the ground term cancels)
    /// for state `z` and basis inputs `u` (N), with relative ones from `r` (m/s²) subtracted.
    fn accel(&self, z: &SVector<T, S>, u: &SVector<T, BASIS>, r: [T; 2]) -> [Vector3<T>; F] {
        let q = |i: usize| Vector3::new(z[3 * i], z[3 * i + 1], z[3 * i + 2]);
        let v =
            |i: usize| Vector3::new(z[3 * F + 3 * i], z[3 * F + 3 * i + 1], z[3 * F + 3 * i + 2]);
        let storey = |i: usize| {
            self.building.storey_stiffness(i) * (q(i) - q(i - 1))
                + self.building.storey_damping(i) * (v(i) - v(i - 1))
        };
        let rg = Vector3::new(r[0], r[1], T::zero());
        core::array::from_fn(|i| {
            let mut gen = Vector3::zeros();
            if i + 1 < F {
                gen += storey(i + 1);
            }
            if i > 0 {
                gen -= storey(i);
            } else {
                for (k, p) in self.pads.iter().enumerate() {
                    let bp = point_map(*p);
                    let f = (bp * q(0)) * self.k_n
                        + (bp * v(0)) * self.c_n
                        + Vector2::new(u[2 * k], u[2 * k + 1]);
                    gen -= generalised(*p, &f);
                }
            }
            self.building.mass_matrix_inv(i) * gen - rg
        })
    }

    /// `ż` for state `z`, basis inputs `u` (N) and ground acceleration `r` (m/s²).
    fn rate(&self, z: &SVector<T, S>, u: &SVector<T, BASIS>, r: [T; 2]) -> SVector<T, S> {
        let mut d = SVector::<T, S>::zeros();
        for j in 0..3 * F {
            d[j] = z[3 * F + j];
        }
        for (i, a) in self.accel(z, u, r).iter().enumerate() {
            for j in 0..3 {
                d[3 * F + 3 * i + j] = a[j];
            }
        }
        d
    }

    /// The outputs of state `z` with basis inputs `u` held over the period that ends there.
    pub fn outputs(&self, z: &SVector<T, S>, u: &SVector<T, BASIS>) -> PlanarOutputs<T, F> {
        let acc = self.accel(z, u, [T::zero(); 2]);
        let pick = |off: usize, i: usize| {
            let now = Vector2::new(z[off + 3 * i], z[off + 3 * i + 1]);
            if i == 0 {
                now
            } else {
                now - Vector2::new(z[off + 3 * i - 3], z[off + 3 * i - 2])
            }
        };
        PlanarOutputs {
            disp: core::array::from_fn(|i| pick(0, i)),
            vel: core::array::from_fn(|i| pick(3 * F, i)),
            acc: core::array::from_fn(|i| Vector2::new(acc[i][0], acc[i][1])),
            theta: core::array::from_fn(|i| z[3 * i + 2]),
            yaw: core::array::from_fn(|i| acc[i][2] * self.corner_radius),
        }
    }

    /// The state vector of a planar state.
    pub fn pack(s: &mre_model::planar::PlanarState<T, F>) -> SVector<T, S> {
        let mut z = SVector::<T, S>::zeros();
        for i in 0..F {
            for j in 0..3 {
                z[3 * i + j] = s.q[i][j];
                z[3 * F + 3 * i + j] = s.v[i][j];
            }
        }
        z
    }
}

/// `(Φ, Ψ) = (e^{A t}, ∫₀ᵗ e^{Aτ} dτ)`: Taylor series after scaling `‖A h‖₁ ≤ 1/2`, then
/// doubled back up with `Φ(2h) = Φ(h)²`, `Ψ(2h) = (I + Φ(h)) Ψ(h)` (no inverse of `A`: the
/// isolated cabinet with no nominal spring floats freely, its `A` is singular).
fn zoh<T: Real, const S: usize>(
    a: &SMatrix<T, S, S>,
    t: T,
) -> (SMatrix<T, S, S>, SMatrix<T, S, S>) {
    let norm = mre_model::discretize::norm1(a) * t.abs();
    let mut h = t;
    let mut squarings = 0u32;
    let mut scaled = norm;
    while scaled > c(0.5) && squarings < 200 {
        scaled *= c(0.5);
        h *= c(0.5);
        squarings += 1;
    }
    let ah = a * h;
    let id = SMatrix::<T, S, S>::identity();
    let mut term = id; // (A h)^k / k!
    let mut phi = id;
    let mut psi = id * h; // h Σ (A h)^k / (k+1)!
    for k in 1..=16u32 {
        term = term * ah / c::<T>(f64::from(k));
        phi += term;
        psi += term * (h / c::<T>(f64::from(k + 1)));
    }
    for _ in 0..squarings {
        psi = (id + phi) * psi;
        phi = phi * phi;
    }
    (phi, psi)
}

/// The condensed prediction of the four basis inputs over `H` moves: the Hessian blocks and
/// the maps that give the linear term, as the 1-D `Prediction` (without the force and rate
/// terms, which the MPC adds per pad).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarPrediction<T, const F: usize, const S: usize, const H: usize> {
    /// The model.
    pub model: PlanarLinear<T, F, S>,
    /// The weights.
    pub weights: PlanarWeights<T>,
    /// Hessian blocks `2 Σ_j G_{j−1−k}ᵀ Q G_{j−1−m}` between basis moves `k` and `m`.
    pub h: [[SMatrix<T, BASIS, BASIS>; H]; H],
    /// Linear term from the initial state, per move.
    pub fz: [SMatrix<T, BASIS, S>; H],
    /// Linear term from the previewed ground acceleration, per move.
    pub fw: [SMatrix<T, BASIS, 2>; H],
}

impl<T: Real, const F: usize, const S: usize, const H: usize> PlanarPrediction<T, F, S, H> {
    /// Condenses the model over `H` moves.
    pub fn new(model: PlanarLinear<T, F, S>, weights: PlanarWeights<T>) -> Self {
        let two = c::<T>(2.0);
        let zero_u = SVector::<T, BASIS>::zeros();
        // Markov responses: output at t_{k+l+1} per unit basis input u_k (column b).
        let mut markov = [[model.outputs(&SVector::zeros(), &zero_u); BASIS]; H];
        let mut col = model.bd;
        for (l, g) in markov.iter_mut().enumerate() {
            for b in 0..BASIS {
                let mut u = zero_u;
                if l == 0 {
                    u[b] = T::one();
                }
                g[b] = model.outputs(&col.column(b).into_owned(), &u);
            }
            col = model.ad * col;
        }
        let mut h = [[SMatrix::<T, BASIS, BASIS>::zeros(); H]; H];
        for k in 0..H {
            for m in k..H {
                let mut blk = SMatrix::<T, BASIS, BASIS>::zeros();
                for j in (m + 1)..=H {
                    for a in 0..BASIS {
                        for b in 0..BASIS {
                            blk[(a, b)] +=
                                markov[j - 1 - k][a].weighted_dot(&markov[j - 1 - m][b], &weights);
                        }
                    }
                }
                h[k][m] = blk * two;
                h[m][k] = blk.transpose() * two;
            }
        }
        let mut fz = [SMatrix::<T, BASIS, S>::zeros(); H];
        let mut fw = [SMatrix::<T, BASIS, 2>::zeros(); H];
        let mut apow = model.ad;
        let mut epow = model.ed;
        let mut esum = SMatrix::<T, S, 2>::zeros();
        for j in 1..=H {
            esum += epow;
            let lam: [PlanarOutputs<T, F>; 2] =
                core::array::from_fn(|g| model.outputs(&esum.column(g).into_owned(), &zero_u));
            for s in 0..S {
                let o = model.outputs(&apow.column(s).into_owned(), &zero_u);
                for k in 0..j {
                    for a in 0..BASIS {
                        fz[k][(a, s)] += two * markov[j - 1 - k][a].weighted_dot(&o, &weights);
                    }
                }
            }
            for k in 0..j {
                for a in 0..BASIS {
                    for g in 0..2 {
                        fw[k][(a, g)] += two * markov[j - 1 - k][a].weighted_dot(&lam[g], &weights);
                    }
                }
            }
            apow = model.ad * apow;
            epow = model.ad * epow;
        }
        Self {
            model,
            weights,
            h,
            fz,
            fw,
        }
    }
}
