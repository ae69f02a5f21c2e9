//! Matrix exponential and zero-order-hold discretisation on fixed-size matrices.
//!
//! nalgebra's `exp()` needs `std`; this scaling-and-squaring Taylor series works in `no_std`
//! (DESIGN §8). The ZOH input matrix comes from the same series for `Ψ(h) = ∫₀ʰ e^{Aτ} dτ`
//! with the doubling rule `Ψ(2h) = (I + Φ(h))·Ψ(h)`, so no inversion of `A` is needed
//! (the isolated structure floats freely: its `A` is singular).

use nalgebra::{SMatrix, SVector};

use crate::error::{finite, positive, ModelError};
use crate::real::{c, Real};
use crate::state_space::StateSpace;

/// Terms of the Taylor series after scaling to `‖A·h‖₁ ≤ 1/2`: truncation error below
/// `0.5¹⁶/16! ≈ 7e-19`.
const TAYLOR_TERMS: usize = 16;

/// A discretised model `z⁺ = A_d z + B_d u + E_d a_g` at period `ts` (s).
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete<T, const N: usize, const S: usize> {
    /// Sampling period (s).
    pub ts: T,
    /// State transition `e^{A·ts}`.
    pub ad: SMatrix<T, S, S>,
    /// Input matrix `Ψ(ts)·B`.
    pub bd: SVector<T, S>,
    /// Disturbance matrix `Ψ(ts)·E`.
    pub ed: SVector<T, S>,
    /// Absolute accelerations from the state (copied from the continuous model).
    pub ca: SMatrix<T, N, S>,
    /// Absolute accelerations from the input.
    pub da: SVector<T, N>,
}

/// Induced 1-norm of a square matrix (largest column sum of absolute values).
pub fn norm1<T: Real, const S: usize>(a: &SMatrix<T, S, S>) -> T {
    let mut best = T::zero();
    for j in 0..S {
        let mut s = T::zero();
        for i in 0..S {
            s += a[(i, j)].abs();
        }
        best = best.max(s);
    }
    best
}

/// `(Φ(h), Ψ(h))` for `h` scaled so that `‖A h‖ ≤ 1/2`, then doubled back up to `t`.
fn phi_psi<T: Real, const S: usize>(
    a: &SMatrix<T, S, S>,
    t: T,
) -> (SMatrix<T, S, S>, SMatrix<T, S, S>) {
    let n = norm1(a) * t.abs();
    let mut squarings = 0u32;
    let mut h = t;
    let half = c::<T>(0.5);
    let mut scaled = n;
    while scaled > half && squarings < 200 {
        scaled *= half;
        h *= half;
        squarings += 1;
    }
    let ah = a * h;
    let id = SMatrix::<T, S, S>::identity();
    // Φ = Σ (Ah)^k / k!,  Ψ = h Σ (Ah)^k / (k+1)!
    let mut term = id; // (Ah)^k / k!
    let mut phi = id;
    let mut psi = id; // accumulates Σ (Ah)^k/(k+1)!, times h at the end
    for k in 1..TAYLOR_TERMS {
        term = term * ah * (T::one() / c::<T>(k as f64));
        phi += term;
        psi += term * (T::one() / c::<T>((k + 1) as f64));
    }
    psi *= h;
    for _ in 0..squarings {
        psi = psi + phi * psi;
        phi = phi * phi;
    }
    (phi, psi)
}

/// Matrix exponential `e^A` by scaling and squaring with a Taylor series.
pub fn expm<T: Real, const S: usize>(a: &SMatrix<T, S, S>) -> SMatrix<T, S, S> {
    phi_psi(a, T::one()).0
}

/// Zero-order-hold discretisation of a continuous model at period `ts` (s, > 0).
pub fn zoh<T: Real, const N: usize, const S: usize>(
    ss: &StateSpace<T, N, S>,
    ts: T,
) -> Result<Discrete<T, N, S>, ModelError> {
    finite("sampling period (s)", 0, ts)?;
    positive("sampling period (s)", 0, ts)?;
    let (ad, psi) = phi_psi(&ss.a, ts);
    Ok(Discrete {
        ts,
        ad,
        bd: psi * ss.b,
        ed: psi * ss.e,
        ca: ss.ca,
        da: ss.da,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{BaseCondition, ShearBuilding};

    #[test]
    fn expm_matches_nalgebra() {
        let bld = ShearBuilding::<f64, 3>::cabinet();
        for base in [BaseCondition::Fixed, BaseCondition::Isolated] {
            let ss = bld.state_space::<6>(base).unwrap();
            for t in [1e-3, 5e-3, 0.05, 0.5] {
                let a = ss.a * t;
                let ours = expm(&a);
                let theirs = a.exp();
                let err = (ours - theirs).abs().max();
                assert!(err < 1e-9 * theirs.abs().max().max(1.0), "t={t} err={err}");
            }
        }
    }

    #[test]
    fn expm_of_rotation_generator() {
        // e^{[[0,θ],[-θ,0]]} is a rotation by θ.
        let th = 2.3_f64;
        let a = SMatrix::<f64, 2, 2>::new(0.0, th, -th, 0.0);
        let e = expm(&a);
        assert!((e[(0, 0)] - th.cos()).abs() < 1e-13);
        assert!((e[(0, 1)] - th.sin()).abs() < 1e-13);
    }

    #[test]
    fn zoh_matches_fine_rk4() {
        // Integrate ż = Az + Bu + E ag with constant u, ag over one period by fine RK4.
        let bld = ShearBuilding::<f64, 3>::cabinet();
        let ss = bld.state_space::<6>(BaseCondition::Isolated).unwrap();
        let ts = 5e-3;
        let d = zoh(&ss, ts).unwrap();
        let z0 = SVector::<f64, 6>::new(1e-3, 2e-3, -1e-3, 0.05, -0.1, 0.02);
        let (u, ag) = (40.0, -2.0);
        let f = |z: &SVector<f64, 6>| ss.a * z + ss.b * u + ss.e * ag;
        let mut z = z0;
        let n = 2000;
        let h = ts / n as f64;
        for _ in 0..n {
            let k1 = f(&z);
            let k2 = f(&(z + k1 * (h / 2.0)));
            let k3 = f(&(z + k2 * (h / 2.0)));
            let k4 = f(&(z + k3 * h));
            z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        let zd = d.ad * z0 + d.bd * u + d.ed * ag;
        let err = (zd - z).abs().max();
        assert!(err < 1e-12, "err {err}");
    }

    #[test]
    fn zoh_rejects_bad_period() {
        let ss = ShearBuilding::<f64, 3>::cabinet()
            .state_space::<6>(BaseCondition::Fixed)
            .unwrap();
        assert!(zoh(&ss, 0.0).is_err());
        assert!(zoh(&ss, f64::NAN).is_err());
    }
}
