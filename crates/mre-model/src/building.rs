//! The n-storey shear building: a rack cabinet of `N` floors (DESIGN §3).
//!
//! Storey `i` joins floor `i−1` to floor `i` (floor 0 is the ground). On a fixed base, storey 1
//! ties floor 1 to the ground with `κ1, c1`; on the isolator, storey 1 is replaced by the
//! isolator force acting on floor 1.

use nalgebra::{SMatrix, SVector};

use crate::error::{non_negative, positive, ModelError};
use crate::real::{c, Real};

/// How floor 1 meets the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BaseCondition {
    /// Floor 1 tied to the ground by storey 1 (`κ1`, `c1`).
    Fixed,
    /// Floor 1 resting on the isolator: storey 1's spring and damper are not there.
    Isolated,
}

/// A validated shear building: floor masses (kg), storey stiffnesses (N/m), storey dampings (N·s/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearBuilding<T, const N: usize> {
    mass: [T; N],
    stiffness: [T; N],
    damping: [T; N],
}

impl<T: Real> ShearBuilding<T, 3> {
    /// The reference three-storey rack cabinet (DESIGN §3): 30 kg floors, κ = 2.15e5 N/m,
    /// c = 228 N·s/m per storey (fixed-base first mode 6.0 Hz, 2 % stiffness-proportional damping).
    pub fn cabinet() -> Self {
        Self {
            mass: [c(30.0); 3],
            stiffness: [c(2.15e5); 3],
            damping: [c(228.0); 3],
        }
    }
}

impl<T: Real, const N: usize> ShearBuilding<T, N> {
    /// Builds a building from floor masses (kg, > 0), storey stiffnesses (N/m, > 0) and storey
    /// dampings (N·s/m, ≥ 0). Index 0 is floor/storey 1.
    pub fn new(mass: [T; N], stiffness: [T; N], damping: [T; N]) -> Result<Self, ModelError> {
        if N == 0 {
            return Err(ModelError::Dimension {
                what: "number of floors",
                expected: 1,
                got: 0,
            });
        }
        for i in 0..N {
            positive("floor mass (kg)", i + 1, mass[i])?;
            positive("storey stiffness (N/m)", i + 1, stiffness[i])?;
            non_negative("storey damping (N·s/m)", i + 1, damping[i])?;
        }
        Ok(Self {
            mass,
            stiffness,
            damping,
        })
    }

    /// Floor masses (kg).
    pub fn masses(&self) -> &[T; N] {
        &self.mass
    }

    /// Storey stiffnesses (N/m).
    pub fn stiffnesses(&self) -> &[T; N] {
        &self.stiffness
    }

    /// Storey dampings (N·s/m).
    pub fn dampings(&self) -> &[T; N] {
        &self.damping
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> T {
        self.mass.iter().fold(T::zero(), |a, &m| a + m)
    }

    /// Diagonal mass matrix (kg).
    pub fn mass_matrix(&self) -> SMatrix<T, N, N> {
        SMatrix::from_diagonal(&SVector::from(self.mass))
    }

    /// Tridiagonal storey matrix of the coefficients `coef` with storey 1 to the ground
    /// weighted by `base` (its coefficient for a fixed base, 0 on the isolator).
    fn chain_matrix(coef: &[T; N], base: T) -> SMatrix<T, N, N> {
        let mut k = SMatrix::<T, N, N>::zeros();
        k[(0, 0)] += base;
        for i in 1..N {
            let ki = coef[i];
            k[(i, i)] += ki;
            k[(i - 1, i - 1)] += ki;
            k[(i, i - 1)] -= ki;
            k[(i - 1, i)] -= ki;
        }
        k
    }

    /// Stiffness matrix (N/m) for the given base condition.
    pub fn stiffness_matrix(&self, base: BaseCondition) -> SMatrix<T, N, N> {
        Self::chain_matrix(&self.stiffness, self.base_coef(&self.stiffness, base))
    }

    /// Damping matrix (N·s/m) for the given base condition.
    pub fn damping_matrix(&self, base: BaseCondition) -> SMatrix<T, N, N> {
        Self::chain_matrix(&self.damping, self.base_coef(&self.damping, base))
    }

    fn base_coef(&self, coef: &[T; N], base: BaseCondition) -> T {
        match base {
            BaseCondition::Fixed => coef[0],
            BaseCondition::Isolated => T::zero(),
        }
    }

    /// Undamped natural frequencies (Hz), ascending, with storey 1 a spring of `base_stiffness`
    /// (N/m) to the ground; 0 gives the free-floating modes of the isolated structure.
    pub fn modal_frequencies_with_base_hz(&self, base_stiffness: T) -> [T; N] {
        let k = Self::chain_matrix(&self.stiffness, base_stiffness);
        // Mass-normalised: M^{-1/2} K M^{-1/2} is symmetric.
        let mut ks = k;
        for i in 0..N {
            for j in 0..N {
                ks[(i, j)] = k[(i, j)] / (self.mass[i] * self.mass[j]).sqrt();
            }
        }
        let eig = jacobi_eigenvalues(ks);
        let mut out = [T::zero(); N];
        for (o, &lam) in out.iter_mut().zip(eig.iter()) {
            *o = lam.max(T::zero()).sqrt() / T::two_pi();
        }
        out.sort_unstable_by(|a, b| a.partial_cmp(b).unwrap_or(core::cmp::Ordering::Equal));
        out
    }

    /// Fixed-base undamped natural frequencies (Hz), ascending.
    pub fn modal_frequencies_hz(&self) -> [T; N] {
        self.modal_frequencies_with_base_hz(self.stiffness[0])
    }

    /// Storey forces `F_s,i = κ_i(x_i − x_{i−1}) + c_i(v_i − v_{i−1})` (N), storey 1 to the
    /// ground counted only on a fixed base (0 on the isolator).
    pub fn storey_forces(
        &self,
        x: &SVector<T, N>,
        v: &SVector<T, N>,
        base: BaseCondition,
    ) -> SVector<T, N> {
        let mut f = SVector::<T, N>::zeros();
        if base == BaseCondition::Fixed {
            f[0] = self.stiffness[0] * x[0] + self.damping[0] * v[0];
        }
        for i in 1..N {
            f[i] = self.stiffness[i] * (x[i] - x[i - 1]) + self.damping[i] * (v[i] - v[i - 1]);
        }
        f
    }

    /// Relative floor accelerations (m/s²) under ground acceleration `ag` (m/s²) with an extra
    /// force `f_base` (N) acting on floor 1 against its motion (the isolator force).
    ///
    /// `m_i ẍ_ri = −m_i a_g − F_s,i + F_s,i+1`, with `F_s,1` the storey or the isolator force.
    pub fn relative_accel(
        &self,
        x: &SVector<T, N>,
        v: &SVector<T, N>,
        ag: T,
        f_base: T,
        base: BaseCondition,
    ) -> SVector<T, N> {
        let mut fs = self.storey_forces(x, v, base);
        fs[0] += f_base;
        let mut a = SVector::<T, N>::zeros();
        for i in 0..N {
            let above = if i + 1 < N { fs[i + 1] } else { T::zero() };
            a[i] = -ag + (above - fs[i]) / self.mass[i];
        }
        a
    }
}

/// Eigenvalues of a symmetric matrix by cyclic Jacobi rotations (generic `N`, no heap;
/// nalgebra's `SymmetricEigen` needs a type-level dimension that const generics do not give).
fn jacobi_eigenvalues<T: Real, const N: usize>(mut a: SMatrix<T, N, N>) -> [T; N] {
    let eps = T::default_epsilon();
    for _sweep in 0..64 {
        let mut off = T::zero();
        let mut diag = T::zero();
        for i in 0..N {
            diag += a[(i, i)] * a[(i, i)];
            for j in (i + 1)..N {
                off += a[(i, j)] * a[(i, j)];
            }
        }
        if off <= eps * eps * diag {
            break;
        }
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = a[(p, q)];
                if apq == T::zero() {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (c::<T>(2.0) * apq);
                let sign = if theta >= T::zero() {
                    T::one()
                } else {
                    -T::one()
                };
                let t = sign / (theta.abs() + (theta * theta + T::one()).sqrt());
                let cs = T::one() / (t * t + T::one()).sqrt();
                let sn = t * cs;
                for k in 0..N {
                    let akp = a[(k, p)];
                    let akq = a[(k, q)];
                    a[(k, p)] = cs * akp - sn * akq;
                    a[(k, q)] = sn * akp + cs * akq;
                }
                for k in 0..N {
                    let apk = a[(p, k)];
                    let aqk = a[(q, k)];
                    a[(p, k)] = cs * apk - sn * aqk;
                    a[(q, k)] = sn * apk + cs * aqk;
                }
            }
        }
    }
    let mut out = [T::zero(); N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = a[(i, i)];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cabinet_first_mode_is_six_hertz() {
        let b = ShearBuilding::<f64, 3>::cabinet();
        let f = b.modal_frequencies_hz();
        assert!((f[0] - 6.0).abs() < 0.01, "{f:?}");
        // Uniform chain: ω² = (κ/m)·{0.1981, 1.5550, 3.2470} (eigenvalues of the 3×3 chain).
        let w2: f64 = 2.15e5 / 30.0;
        for (fi, l) in f.iter().zip([0.198062, 1.554958, 3.246980]) {
            let expect = (w2 * l).sqrt() / (2.0 * core::f64::consts::PI);
            assert!((fi - expect).abs() < 1e-4 * expect, "{fi} vs {expect}");
        }
        // 2 % damping in the first mode: ζ1 = (c/κ)·ω1/2.
        let zeta = 228.0 / 2.15e5 * 2.0 * core::f64::consts::PI * f[0] / 2.0;
        assert!((zeta - 0.02).abs() < 0.0005, "{zeta}");
    }

    #[test]
    fn isolated_structure_floats_freely() {
        let b = ShearBuilding::<f64, 3>::cabinet();
        let f = b.modal_frequencies_with_base_hz(0.0);
        assert!(f[0].abs() < 1e-6, "{f:?}");
    }

    #[test]
    fn validation_names_the_bad_value() {
        let e = ShearBuilding::<f64, 3>::new([30.0, -1.0, 30.0], [1e5; 3], [0.0; 3]).unwrap_err();
        assert!(
            matches!(e, ModelError::NotPositive { index: 2, .. }),
            "{e:?}"
        );
        #[cfg(feature = "std")]
        assert!(std::format!("{e}").contains("floor mass"));
        assert!(ShearBuilding::<f64, 3>::new([30.0; 3], [1e5, f64::NAN, 1e5], [0.0; 3]).is_err());
        assert!(ShearBuilding::<f64, 3>::new([30.0; 3], [1e5; 3], [0.0, -2.0, 0.0]).is_err());
    }

    #[test]
    fn accelerations_balance_forces() {
        // Static equilibrium check: sum of m_i (ẍ_i + a_g) equals minus the base force.
        let b = ShearBuilding::<f64, 3>::cabinet();
        let x = SVector::<f64, 3>::new(1e-3, 2.5e-3, 3e-3);
        let v = SVector::<f64, 3>::new(0.01, -0.02, 0.03);
        let ag = 1.3;
        let a = b.relative_accel(&x, &v, ag, 12.0, BaseCondition::Isolated);
        let total: f64 = (0..3).map(|i| 30.0 * (a[i] + ag)).sum();
        assert!((total + 12.0).abs() < 1e-9, "{total}");
    }
}
