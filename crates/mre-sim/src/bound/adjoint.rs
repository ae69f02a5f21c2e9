//! The exact gradient of an objective of the accelerations with respect to every period's
//! current: one reverse (adjoint) sweep of the discrete RK4 loop of [`super::forward`].
//!
//! With `f(s, a_g, I)` the state derivative, one step is
//! `y1 = s, y2 = s + h/2·k1, y3 = s + h/2·k2, y4 = s + h·k3, kᵢ = f(yᵢ)`,
//! `s⁺ = s + h/6·(k1 + 2k2 + 2k3 + k4)`. Given `λ⁺ = ∂J/∂s⁺`, the sweep forms
//! `κ4 = h/6·λ⁺, κ3 = h/3·λ⁺ + h·f_yᵀ(y4)κ4, κ2 = h/3·λ⁺ + h/2·f_yᵀ(y3)κ3,
//! κ1 = h/6·λ⁺ + h/2·f_yᵀ(y2)κ2`, `λ = λ⁺ + Σ f_yᵀ(yᵢ)κᵢ` and adds `Σ f_Iᵀ(yᵢ)κᵢ` to the
//! period's current. Each row's acceleration adds `f_yᵀ(s_k)·∂J/∂a_k` and `f_Iᵀ·∂J/∂a_k`.
//! At the start of period `j`, `I_j = min(u_j, I_safe(x_r1))`: where the command passes,
//! `∂J/∂u_j = ∂J/∂I_j`; where the clamp sets it, `∂J/∂u_j = 0` and `∂J/∂I_j·dI_safe/dx`
//! joins `λ` on `x_r1`. With a coil lag ([`super::coil`]) the current of each step is the
//! coil's, and the step's `∂J/∂i_k` passes through the lag's adjoint (a backward filter)
//! to the period's command before the clamp.

use mre_model::State;

use super::forward::{Plan, Trajectory};

/// Adjoint of the state: `[∂/∂x, ∂/∂v]`, per floor.
type Adj<const N: usize> = ([f64; N], [f64; N]);

impl<const N: usize> Plan<N> {
    /// Vector-Jacobian product of the state derivative `f(s, a_g, I)` (or of the absolute
    /// accelerations, with `wx = 0`): adds `f_sᵀ·w` into `out` and returns `f_Iᵀ·w`.
    fn vjp(
        &self,
        s: &State<f64, N>,
        current: f64,
        wx: &[f64; N],
        wv: &[f64; N],
        out: &mut Adj<N>,
    ) -> f64 {
        let b = &self.plant.building;
        let (m, kap, cd) = (b.masses(), b.stiffnesses(), b.dampings());
        // ẋ = v.
        for (o, w) in out.1.iter_mut().zip(wx) {
            *o += w;
        }
        // v̇_i = −a_g + (F_{i+1} − F_i)/m_i, F_0 the isolator force.
        let q: [f64; N] = core::array::from_fn(|i| wv[i] / m[i]);
        for j in 1..N {
            let phi = q[j - 1] - q[j];
            out.0[j] += kap[j] * phi;
            out.0[j - 1] -= kap[j] * phi;
            out.1[j] += cd[j] * phi;
            out.1[j - 1] -= cd[j] * phi;
        }
        let phi0 = -q[0];
        let p = self.plant.isolator.params();
        let (x, v, i) = (s.x[0], s.v[0], current);
        let k = p.k0 + p.k1 * i;
        let c = p.sigma0 + (p.sigma1 + p.sigma2 * i) * i;
        let al = p.alpha0 + (p.alpha1 + p.alpha2 * i) * i;
        let btu = &self.plant.btu;
        // d tanh(z)/dz = sech²(z) = 4e/(1 + e)², e = exp(−2|z|): one exp, and accurate where
        // tanh saturates (1 − tanh² would cancel).
        let e = (-2.0 * (v / btu.v_eps()).abs()).exp();
        let dbtu = btu.mu() * btu.weight() * (4.0 * e / ((1.0 + e) * (1.0 + e))) / btu.v_eps();
        out.0[0] += phi0 * (k + 3.0 * al * x * x);
        out.1[0] += phi0 * (c + dbtu);
        phi0 * (p.k1 * x
            + (p.sigma1 + 2.0 * p.sigma2 * i) * v
            + (p.alpha1 + 2.0 * p.alpha2 * i) * x * x * x)
    }

    /// The gradient `∂J/∂u` (written into `grad_u`, one per period) of an objective whose
    /// gradient with respect to the accelerations of `tr` is `grad_a` (row-major, as
    /// `tr.accel`). `tr` must be the trajectory of `u` and must not have diverged.
    ///
    /// # Panics
    /// On mismatched lengths (a programming error).
    pub fn gradient(&self, tr: &Trajectory<N>, grad_a: &[f64], grad_u: &mut [f64]) {
        let n = self.steps;
        assert_eq!(
            tr.rows(),
            n + 1,
            "gradient of a diverged or foreign trajectory"
        );
        assert_eq!(grad_a.len(), tr.accel.len());
        assert_eq!(grad_u.len(), self.periods());
        assert_eq!(tr.stages.len(), n);
        let h = self.dt;
        let mut lam: Adj<N> = ([0.0; N], [0.0; N]);
        let mut g_i = 0.0;
        // With a coil lag: this step's direct `∂J/∂i_k` and the filtered `μ_{k+1}`.
        let lag = self.coil_lag;
        if lag.is_some() {
            assert_eq!(tr.coil.len(), n + 1, "a lagged plan's trajectory");
        }
        let mut g_step = 0.0;
        let mut mu = 0.0;
        let scale = |a: &Adj<N>, c: f64| -> Adj<N> { (a.0.map(|z| z * c), a.1.map(|z| z * c)) };
        let add = |a: &Adj<N>, b: &Adj<N>, c: f64| -> Adj<N> {
            let mut r = *a;
            for i in 0..N {
                r.0[i] += c * b.0[i];
                r.1[i] += c * b.1[i];
            }
            r
        };
        for k in (0..=n).rev() {
            let j = k / self.ratio;
            let cur = if lag.is_some() {
                tr.coil[k]
            } else {
                tr.applied[j]
            };
            let s = &tr.states[k];
            // Without a lag every step's `∂J/∂I` adds straight into the period's (the same
            // additions as before the lag existed); with one, into the step's own.
            let g_acc: &mut f64 = if lag.is_some() { &mut g_step } else { &mut g_i };
            // This row's accelerations: `a_k = f_v(s_k) + a_g`, the same Jacobian as the
            // step's first stage, so its weight joins that stage's.
            let mut wv = [0.0; N];
            wv.copy_from_slice(&grad_a[k * N..(k + 1) * N]);
            if k < n {
                // Back through the RK4 step k -> k+1 (stage states stored by the forward).
                let [y2, y3, y4] = &tr.stages[k];
                let kap4 = scale(&lam, h / 6.0);
                let mut mu4: Adj<N> = ([0.0; N], [0.0; N]);
                *g_acc += self.vjp(y4, cur, &kap4.0, &kap4.1, &mut mu4);
                let kap3 = add(&scale(&lam, h / 3.0), &mu4, h);
                let mut mu3: Adj<N> = ([0.0; N], [0.0; N]);
                *g_acc += self.vjp(y3, cur, &kap3.0, &kap3.1, &mut mu3);
                let kap2 = add(&scale(&lam, h / 3.0), &mu3, 0.5 * h);
                let mut mu2: Adj<N> = ([0.0; N], [0.0; N]);
                *g_acc += self.vjp(y2, cur, &kap2.0, &kap2.1, &mut mu2);
                let mut kap1 = add(&scale(&lam, h / 6.0), &mu2, 0.5 * h);
                for (a, w) in kap1.1.iter_mut().zip(&wv) {
                    *a += w;
                }
                let mut out = add(&add(&add(&lam, &mu4, 1.0), &mu3, 1.0), &mu2, 1.0);
                *g_acc += self.vjp(s, cur, &kap1.0, &kap1.1, &mut out);
                lam = out;
            } else {
                *g_acc += self.vjp(s, cur, &[0.0; N], &wv, &mut lam);
            }
            if let Some(l) = &lag {
                // Back through `i_k = (1 − g)·i_{k−1} + g·c_j`.
                mu = g_step + (1.0 - l.gain) * mu;
                g_i += l.gain * mu;
                g_step = 0.0;
            }
            if k % self.ratio == 0 {
                // Period j starts here: through the clamp.
                match tr.clamp_slope[j] {
                    None => grad_u[j] = g_i,
                    Some(slope) => {
                        grad_u[j] = 0.0;
                        lam.0[0] += g_i * slope;
                    }
                }
                g_i = 0.0;
            }
        }
    }
}
