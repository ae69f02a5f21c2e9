//! Condensed prediction of the cost outputs over the horizon, from the ZOH model (DESIGN §5.1).
//!
//! The outputs of one step are `y = [x_1, x_2 − x_1, …, x_F − x_{F−1}, ẋ_1, ẋ_2 − ẋ_1, …,
//! a_1, …, a_F]` (floor-1 deflection, drifts, relative velocity differences, absolute
//! accelerations; `3F` numbers). With the force held over each period (ZOH), the output at
//! `t_j` is taken as the limit from the left: `y_j = C_y z_j + D_y u_{j−1}` (the acceleration
//! jumps with the force at `t_j`; the value before the jump belongs to the period that ends
//! there). So `y_1 … y_N` depend on exactly the moves `u_0 … u_{N−1}`.
//!
//! Stacked over the horizon, `Y = Φ z_0 + Γ U + Λ w` (w the previewed ground acceleration), and
//! the cost `J = Σ_j y_jᵀ Q y_j + R Σ_j u_j² + S Σ_j (u_j − u_{j−1})²` (with `u_{−1}` the force
//! applied last period) is `½ Uᵀ H U + gᵀ U + const` with
//!
//! ```text
//! H = 2 (Γᵀ Q Γ + R I + S DᵀD),   g = F_z z_0 + f_w w + f_u u_{−1}
//! ```
//!
//! `D` the first-difference matrix. Only `g` changes from step to step.

use mre_model::{c, Discrete, Real};
use nalgebra::{SMatrix, SVector};

use super::settings::MpcSettings;

/// Diagonal output weights (1/unit²): the relative weight over the reference scale squared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputWeights<T> {
    /// Floor-1 deflection (1/m²).
    pub deflection: T,
    /// Each inter-storey drift above floor 1 (1/m²).
    pub drift: T,
    /// Floor-1 velocity and each velocity difference (s²/m²).
    pub velocity: T,
    /// Each absolute floor acceleration (s⁴/m²).
    pub accel: T,
    /// Force weight R (1/N²).
    pub force: T,
    /// Force-change weight S (1/N²).
    pub rate: T,
}

impl<T: Real> OutputWeights<T> {
    /// The weights the settings describe (`weight / reference²`).
    pub fn from_settings(s: &MpcSettings) -> Self {
        Self {
            deflection: c(s.deflection_weight / (s.deflection_ref * s.deflection_ref)),
            drift: c(s.drift_weight / (s.drift_ref * s.drift_ref)),
            velocity: c(s.velocity_weight / (s.velocity_ref * s.velocity_ref)),
            accel: c(s.accel_weight / (s.accel_ref * s.accel_ref)),
            force: c(s.force_weight / (s.u_max * s.u_max)),
            rate: c(s.rate_weight / (s.du_max * s.du_max)),
        }
    }
}

/// The outputs of one step, in three groups of `F`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs<T, const F: usize> {
    /// Floor-1 deflection then drifts (m).
    pub disp: [T; F],
    /// Floor-1 velocity then velocity differences (m/s).
    pub vel: [T; F],
    /// Absolute floor accelerations (m/s²).
    pub acc: [T; F],
}

impl<T: Real, const F: usize> Outputs<T, F> {
    /// `C_y z` for a state (or a state-like column) `z = [x; ẋ]`.
    pub fn of_state<const S: usize>(d: &Discrete<T, F, S>, z: &SVector<T, S>) -> Self {
        let mut o = Self {
            disp: [T::zero(); F],
            vel: [T::zero(); F],
            acc: [T::zero(); F],
        };
        for i in 0..F {
            o.disp[i] = if i == 0 { z[0] } else { z[i] - z[i - 1] };
            o.vel[i] = if i == 0 {
                z[F]
            } else {
                z[F + i] - z[F + i - 1]
            };
            let mut a = T::zero();
            for s in 0..S {
                a += d.ca[(i, s)] * z[s];
            }
            o.acc[i] = a;
        }
        o
    }

    /// `Σ_p Q_p · self_p · other_p`.
    pub fn weighted_dot(&self, other: &Self, w: &OutputWeights<T>) -> T {
        let mut s = T::zero();
        for i in 0..F {
            let wd = if i == 0 { w.deflection } else { w.drift };
            s += wd * self.disp[i] * other.disp[i];
            s += w.velocity * self.vel[i] * other.vel[i];
            s += w.accel * self.acc[i] * other.acc[i];
        }
        s
    }
}

/// The condensed prediction: the constant Hessian and the maps that give `g` each step.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction<T, const F: usize, const S: usize, const N: usize> {
    /// The discrete model it was built from.
    pub model: Discrete<T, F, S>,
    /// The weights.
    pub weights: OutputWeights<T>,
    /// Hessian `H = 2(ΓᵀQΓ + R I + S DᵀD)` (1/N²).
    pub h: SMatrix<T, N, N>,
    /// `g` from the initial state: `F_z = 2 Γᵀ Q Φ`.
    pub fz: SMatrix<T, N, S>,
    /// `g` from the previewed ground acceleration: `f_w = 2 Γᵀ Q Λ`.
    pub fw: SVector<T, N>,
    /// `g` from the last applied force: `f_u = −2 S e_0` (only its first entry is non-zero).
    pub fu0: T,
}

impl<T: Real, const F: usize, const S: usize, const N: usize> Prediction<T, F, S, N> {
    /// Condenses the model over `N` steps with the given weights.
    pub fn new(model: Discrete<T, F, S>, weights: OutputWeights<T>) -> Self {
        let two = c::<T>(2.0);
        // Markov parameters G_l = C_y A^l B (+ D_y for l = 0): output at t_{k+l+1} per unit u_k.
        let mut markov = [Outputs::<T, F>::of_state(&model, &SVector::zeros()); N];
        let mut col = model.bd;
        for (l, g) in markov.iter_mut().enumerate() {
            *g = Outputs::of_state(&model, &col);
            if l == 0 {
                for i in 0..F {
                    g.acc[i] += model.da[i];
                }
            }
            col = model.ad * col;
        }
        let mut h = SMatrix::<T, N, N>::zeros();
        for k in 0..N {
            for m in k..N {
                let mut s = T::zero();
                for j in (m + 1)..=N {
                    s += markov[j - 1 - k].weighted_dot(&markov[j - 1 - m], &weights);
                }
                h[(k, m)] = two * s;
                h[(m, k)] = two * s;
            }
        }
        for k in 0..N {
            let dtd = if k + 1 < N { two } else { T::one() };
            h[(k, k)] += two * (weights.force + weights.rate * dtd);
            if k + 1 < N {
                h[(k, k + 1)] -= two * weights.rate;
                h[(k + 1, k)] -= two * weights.rate;
            }
        }
        // Free response and disturbance: accumulate over j = 1..N.
        let mut fz = SMatrix::<T, N, S>::zeros();
        let mut fw = SVector::<T, N>::zeros();
        let mut apow = model.ad; // A^j
        let mut epow = model.ed; // A^{j−1} E
        let mut esum = SVector::<T, S>::zeros(); // Σ_{l<j} A^l E
        for j in 1..=N {
            esum += epow;
            let lam = Outputs::of_state(&model, &esum);
            for s in 0..S {
                let o = Outputs::of_state(&model, &apow.column(s).into_owned());
                for k in 0..j {
                    fz[(k, s)] += two * markov[j - 1 - k].weighted_dot(&o, &weights);
                }
            }
            for k in 0..j {
                fw[k] += two * markov[j - 1 - k].weighted_dot(&lam, &weights);
            }
            apow = model.ad * apow;
            epow = model.ad * epow;
        }
        let fu0 = -two * weights.rate;
        Self {
            model,
            weights,
            h,
            fz,
            fw,
            fu0,
        }
    }

    /// Writes the linear cost term `g` for initial state `z0`, previewed ground acceleration
    /// `w` (m/s²) and last applied force `u_prev` (N).
    pub fn linear_term(&self, z0: &SVector<T, S>, w: T, u_prev: T, g: &mut SVector<T, N>) {
        for k in 0..N {
            let mut s = self.fw[k] * w;
            for j in 0..S {
                s += self.fz[(k, j)] * z0[j];
            }
            g[k] = s;
        }
        g[0] += self.fu0 * u_prev;
    }

    /// The predicted states `z_1 … z_N` of a plan from `z0` (the state after each move).
    pub fn simulate(&self, z0: &SVector<T, S>, w: T, plan: &[T; N], out: &mut [SVector<T, S>; N]) {
        let mut z = *z0;
        for j in 0..N {
            z = self.model.ad * z + self.model.bd * plan[j] + self.model.ed * w;
            out[j] = z;
        }
    }

    /// The cost `J` of a plan, evaluated by simulation (for tests and reports; not condensed).
    pub fn cost(&self, z0: &SVector<T, S>, w: T, u_prev: T, plan: &[T; N]) -> T {
        let mut z = *z0;
        let mut j_cost = T::zero();
        let mut before = u_prev;
        for &u in plan.iter() {
            z = self.model.ad * z + self.model.bd * u + self.model.ed * w;
            let mut y = Outputs::of_state(&self.model, &z);
            for i in 0..F {
                y.acc[i] += self.model.da[i] * u;
            }
            j_cost += y.weighted_dot(&y, &self.weights);
            j_cost += self.weights.force * u * u + self.weights.rate * (u - before) * (u - before);
            before = u;
        }
        j_cost
    }
}
