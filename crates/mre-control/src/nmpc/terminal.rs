//! The terminal cost of the nonlinear MPC: the value function of the objective's acceleration
//! term beyond the horizon, for the plant linearised at a nominal current.
//!
//! Past the horizon's end the plant is taken as linear — the isolator `F = k(I₀)·x_r1 +
//! c(I₀)·ẋ_r1` at the nominal current `I₀` (no cubic term, no BTU), the ground at rest —
//! and the one-period map `z ← A z` is the prediction's own RK4 (same substeps). The
//! normalised absolute floor accelerations `y = C z / a_ref` at the end of every later period
//! then cost `Σ_{m≥1} |C A^m z_N|² / a_ref² = z_Nᵀ P z_N`: P is the discrete Lyapunov sum
//! (it solves `Aᵀ P A − P + AᵀCᵀCA/a_ref² = 0`). The term is `½·w·z_Nᵀ P z_N`, the same
//! scale as the acceleration term's `½·w·|a/a_ref|²` per period, so `weight_terminal = 1`
//! continues the objective to infinity at the nominal current.
//!
//! P is computed once in `new()` (in `f64`, then converted) by doubling (Smith's method,
//! R. A. Smith, "Matrix equation XA + BX = C", SIAM J. Appl. Math. 16 (1968) 198–201): with
//! `X_0 = Q₁ = AᵀCᵀCA/a_ref²` and `B_0 = A`, `X_{n+1} = X_n + B_nᵀ X_n B_n`, `B_{n+1} = B_n²`,
//! so `X_n` sums the first `2ⁿ` terms; 16 doublings cover 65,536 periods (328 s at 5 ms)
//! with a few dozen `2F × 2F` products instead of one propagation per period. The state's
//! sensitivities at the horizon's end come from [`super::model::Linearisation::d_x_end`] /
//! `d_v_end`; the Gauss–Newton model
//! `½ δᵀ(DᵀPD)δ + (DᵀPz)ᵀδ` is exact for a linear prediction.

use mre_model::{c, IsolatedPlant, Real, State};
use nalgebra::{SMatrix, SVector};

use super::model::{LinearPart, Linearisation};
use crate::mpc::MpcError;

/// Most doublings (2¹⁶ = 65,536 periods: 328 s at 5 ms).
const MAX_DOUBLINGS: usize = 16;

/// Relative size of a doubling's increment (trace) below which the sum has converged.
const SUM_TOL: f64 = 1e-13;

/// `½ zᵀ P z` with `P = [[pxx, pxv], [pxvᵀ, pvv]]` over the relative state `z = (x_r, ẋ_r)`
/// (P in 1/m² etc., normalised by `a_ref²`: the value is dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalCost<T, const F: usize> {
    /// Displacement block (s⁴/m² · 1/s⁴ → 1/m²).
    pub pxx: SMatrix<T, F, F>,
    /// Cross block.
    pub pxv: SMatrix<T, F, F>,
    /// Velocity block.
    pub pvv: SMatrix<T, F, F>,
}

/// `x` in `f64` (exact for `f32` and `f64`).
fn to_f64<T: Real>(x: T) -> f64 {
    nalgebra::try_convert::<T, f64>(x).unwrap_or(f64::NAN)
}

/// A linear state `(x, v)` in `f64`.
type Lin<const F: usize> = (SVector<f64, F>, SVector<f64, F>);

/// A `2F × 2F` matrix over `(x, v)` as its four `F × F` blocks `[[xx, xv], [vx, vv]]`.
#[derive(Debug, Clone, Copy)]
struct Blocks<const F: usize> {
    xx: SMatrix<f64, F, F>,
    xv: SMatrix<f64, F, F>,
    vx: SMatrix<f64, F, F>,
    vv: SMatrix<f64, F, F>,
}

impl<const F: usize> Blocks<F> {
    /// `self · o`.
    fn mul(&self, o: &Self) -> Self {
        Self {
            xx: self.xx * o.xx + self.xv * o.vx,
            xv: self.xx * o.xv + self.xv * o.vv,
            vx: self.vx * o.xx + self.vv * o.vx,
            vv: self.vx * o.xv + self.vv * o.vv,
        }
    }

    /// `selfᵀ · o`.
    fn tr_mul(&self, o: &Self) -> Self {
        Self {
            xx: self.xx.tr_mul(&o.xx) + self.vx.tr_mul(&o.vx),
            xv: self.xx.tr_mul(&o.xv) + self.vx.tr_mul(&o.vv),
            vx: self.xv.tr_mul(&o.xx) + self.vv.tr_mul(&o.vx),
            vv: self.xv.tr_mul(&o.xv) + self.vv.tr_mul(&o.vv),
        }
    }

    /// `selfᵀ · x · self` (a congruence: symmetric for symmetric `x`).
    fn congruence(&self, x: &Self) -> Self {
        self.tr_mul(&x.mul(self))
    }

    fn trace(&self) -> f64 {
        self.xx.trace() + self.vv.trace()
    }

    fn add(&self, o: &Self) -> Self {
        Self {
            xx: self.xx + o.xx,
            xv: self.xv + o.xv,
            vx: self.vx + o.vx,
            vv: self.vv + o.vv,
        }
    }
}

impl<T: Real, const F: usize> TerminalCost<T, F> {
    /// P for `plant` linearised at `current_a` (A), with the prediction's period `ts` (s) and
    /// `substeps`, and the acceleration scale `accel_ref` (m/s²). Errors when the linearised
    /// plant does not decay within 2¹⁶ periods (no finite value function).
    pub fn lyapunov(
        plant: &IsolatedPlant<T, F>,
        lin: &LinearPart<T, F>,
        current_a: f64,
        ts: f64,
        substeps: usize,
        accel_ref: f64,
    ) -> Result<Self, MpcError> {
        let ax = lin.ax.map(to_f64);
        let av = lin.av.map(to_f64);
        let bf = lin.bf.map(to_f64);
        let q = plant.isolator.params();
        let k = to_f64(q.stiffness(c(current_a)));
        let d = to_f64(q.damping(c(current_a)));
        let rhs = |z: &Lin<F>| (z.1, ax * z.0 + av * z.1 + bf * (k * z.0[0] + d * z.1[0]));
        let substeps = substeps.max(1);
        let dt = ts / substeps as f64;
        let step = |z: &Lin<F>| {
            let mut z = *z;
            for _ in 0..substeps {
                let k1 = rhs(&z);
                let k2 = rhs(&(z.0 + k1.0 * (0.5 * dt), z.1 + k1.1 * (0.5 * dt)));
                let k3 = rhs(&(z.0 + k2.0 * (0.5 * dt), z.1 + k2.1 * (0.5 * dt)));
                let k4 = rhs(&(z.0 + k3.0 * dt, z.1 + k3.1 * dt));
                z.0 += (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (dt / 6.0);
                z.1 += (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (dt / 6.0);
            }
            z
        };
        // The one-period map A (the prediction's RK4), column by column from the unit states.
        let zero = SMatrix::<f64, F, F>::zeros();
        let mut a = Blocks {
            xx: zero,
            xv: zero,
            vx: zero,
            vv: zero,
        };
        for i in 0..F {
            let mut e = (SVector::<f64, F>::zeros(), SVector::<f64, F>::zeros());
            e.0[i] = 1.0;
            let zx = step(&e);
            a.xx.set_column(i, &zx.0);
            a.vx.set_column(i, &zx.1);
            let mut e = (SVector::<f64, F>::zeros(), SVector::<f64, F>::zeros());
            e.1[i] = 1.0;
            let zv = step(&e);
            a.xv.set_column(i, &zv.0);
            a.vv.set_column(i, &zv.1);
        }
        // The normalised absolute floor accelerations with the ground at rest: y = Cx x + Cv v.
        let inv_ref = 1.0 / accel_ref;
        let mut cx = ax;
        let mut cv = av;
        for r in 0..F {
            cx[(r, 0)] += bf[r] * k;
            cv[(r, 0)] += bf[r] * d;
        }
        let (cx, cv) = (cx * inv_ref, cv * inv_ref);
        let q0 = Blocks {
            xx: cx.tr_mul(&cx),
            xv: cx.tr_mul(&cv),
            vx: cv.tr_mul(&cx),
            vv: cv.tr_mul(&cv),
        };
        // Σ_{m≥1} (Aᵐ)ᵀ Q Aᵐ = Σ_{m≥0} (Aᵐ)ᵀ Q₁ Aᵐ with Q₁ = AᵀQA, by doubling.
        let mut x = a.congruence(&q0);
        let mut b = a;
        let mut converged = false;
        for _ in 0..MAX_DOUBLINGS {
            let inc = b.congruence(&x);
            x = x.add(&inc);
            let trace = x.trace();
            if !trace.is_finite() {
                break;
            }
            if inc.trace().abs() <= SUM_TOL * trace {
                converged = true;
                break;
            }
            b = b.mul(&b);
        }
        if !converged {
            return Err(MpcError::OutOfRange {
                what: "nmpc terminal_current_a (the plant linearised there must decay within \
                       65,536 periods)",
                value: current_a,
            });
        }
        // Symmetric by construction up to rounding; take the symmetric part.
        let pxv = (x.xv + x.vx.transpose()) * 0.5;
        Ok(Self {
            pxx: ((x.xx + x.xx.transpose()) * 0.5).map(c),
            pxv: pxv.map(c),
            pvv: ((x.vv + x.vv.transpose()) * 0.5).map(c),
        })
    }

    /// `P z` as its displacement and velocity parts.
    fn apply(&self, x: &SVector<T, F>, v: &SVector<T, F>) -> (SVector<T, F>, SVector<T, F>) {
        (
            self.pxx * x + self.pxv * v,
            self.pxv.transpose() * x + self.pvv * v,
        )
    }

    /// The value `½ zᵀ P z` (dimensionless) of the relative state `z`.
    pub fn value(&self, z: &State<T, F>) -> T {
        let (px, pv) = self.apply(&z.x, &z.v);
        (z.x.dot(&px) + z.v.dot(&pv)) * c::<T>(0.5)
    }

    /// Adds `w ·` the Gauss–Newton model of the terminal cost at the horizon's end of `lin`
    /// (the state `states[N−1]` and its sensitivities) to the upper triangle of `h` (entries `(l, k)`, `l ≤ k`) and to `g`.
    pub fn add_to<const N: usize>(
        &self,
        w: T,
        lin: &Linearisation<T, F, N>,
        h: &mut SMatrix<T, N, N>,
        g: &mut SVector<T, N>,
    ) {
        if w <= T::zero() {
            return;
        }
        let z = &lin.states[N - 1];
        let (px, pv) = self.apply(&z.x, &z.v);
        // P·D, column by column.
        let mut pd = [(SVector::<T, F>::zeros(), SVector::<T, F>::zeros()); N];
        for k in 0..N {
            pd[k] = self.apply(&lin.d_x_end[k], &lin.d_v_end[k]);
            g[k] += w * (lin.d_x_end[k].dot(&px) + lin.d_v_end[k].dot(&pv));
        }
        // The upper triangle (l, k), l ≤ k (column k contiguous), as the other terms.
        for k in 0..N {
            let col = &mut h.as_mut_slice()[k * N..k * N + k + 1];
            for (e, p) in col.iter_mut().zip(&pd) {
                *e += w * (lin.d_x_end[k].dot(&p.0) + lin.d_v_end[k].dot(&p.1));
            }
        }
    }
}
