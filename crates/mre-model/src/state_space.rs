//! The linear model of the structure with the isolator force as input (DESIGN §3, §5.1).
//!
//! `ż = A z + B u + E a_g` with `z = [x_r1..x_rN, ẋ_r1..ẋ_rN]`, `u` the isolator force on floor 1
//! (N) and `a_g` the ground acceleration (m/s²). Absolute floor accelerations are
//! `a = C_a z + D_a u` (the ground term cancels).

use nalgebra::{SMatrix, SVector};

use crate::building::{BaseCondition, ShearBuilding};
use crate::error::ModelError;
use crate::real::Real;

/// Continuous-time state-space model of an `N`-floor building, state size `S = 2N`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace<T, const N: usize, const S: usize> {
    /// State matrix (1/s, 1/s²).
    pub a: SMatrix<T, S, S>,
    /// Input column for the isolator force (1/kg).
    pub b: SVector<T, S>,
    /// Disturbance column for the ground acceleration (–).
    pub e: SVector<T, S>,
    /// Absolute floor accelerations from the state.
    pub ca: SMatrix<T, N, S>,
    /// Absolute floor accelerations from the input (1/kg).
    pub da: SVector<T, N>,
}

impl<T: Real, const N: usize> ShearBuilding<T, N> {
    /// The linear model for a base condition. On a fixed base the input `u` is an extra force
    /// on floor 1 (zero in normal use); on the isolator it is the whole isolator force.
    ///
    /// `S` must equal `2N`, else [`ModelError::Dimension`].
    pub fn state_space<const S: usize>(
        &self,
        base: BaseCondition,
    ) -> Result<StateSpace<T, N, S>, ModelError> {
        if S != 2 * N {
            return Err(ModelError::Dimension {
                what: "state size (2 × floors)",
                expected: 2 * N,
                got: S,
            });
        }
        let k = self.stiffness_matrix(base);
        let cm = self.damping_matrix(base);
        let m = self.masses();
        let mut a = SMatrix::<T, S, S>::zeros();
        let mut ca = SMatrix::<T, N, S>::zeros();
        for i in 0..N {
            a[(i, N + i)] = T::one();
            for j in 0..N {
                let kij = -k[(i, j)] / m[i];
                let cij = -cm[(i, j)] / m[i];
                a[(N + i, j)] = kij;
                a[(N + i, N + j)] = cij;
                ca[(i, j)] = kij;
                ca[(i, N + j)] = cij;
            }
        }
        let mut b = SVector::<T, S>::zeros();
        b[N] = -T::one() / m[0];
        let mut e = SVector::<T, S>::zeros();
        for i in 0..N {
            e[N + i] = -T::one();
        }
        let mut da = SVector::<T, N>::zeros();
        da[0] = -T::one() / m[0];
        Ok(StateSpace { a, b, e, ca, da })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_equations_of_motion() {
        let bld = ShearBuilding::<f64, 3>::cabinet();
        let ss = bld.state_space::<6>(BaseCondition::Isolated).unwrap();
        let x = SVector::<f64, 3>::new(1e-3, -2e-3, 4e-3);
        let v = SVector::<f64, 3>::new(0.1, 0.2, -0.3);
        let (ag, u) = (0.7, 25.0);
        let z = SVector::<f64, 6>::from_iterator(x.iter().chain(v.iter()).copied());
        let dz = ss.a * z + ss.b * u + ss.e * ag;
        let acc = bld.relative_accel(&x, &v, ag, u, BaseCondition::Isolated);
        let abs = ss.ca * z + ss.da * u;
        for i in 0..3 {
            assert!((dz[i] - v[i]).abs() < 1e-12);
            assert!((dz[3 + i] - acc[i]).abs() < 1e-9);
            assert!((abs[i] - (acc[i] + ag)).abs() < 1e-9);
        }
        assert!(bld.state_space::<5>(BaseCondition::Fixed).is_err());
    }
}
