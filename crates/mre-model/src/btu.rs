//! Rolling resistance of the ball transfer units (BTU) that carry the cabinet (DESIGN §2).

use crate::error::{non_negative, positive, ModelError};
use crate::real::{c, Real};

/// Load (N) above which one unit's main ball retracts into its case: Omnitrack 9520
/// (article, Section 2.1: 1880 N).
pub const BALL_RETRACT_LOAD_N: f64 = 1880.0;
/// Number of units under the isolator (article, Section 2: four BTUs).
pub const UNITS: usize = 4;

/// Rolling resistance `F_BTU(v) = μ·W·tanh(v / v_ε)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Btu<T> {
    mu: T,
    weight_n: T,
    v_eps: T,
}

impl<T: Real> Btu<T> {
    /// Builds the units for a rolling coefficient `mu` (–), a supported weight (N) and a
    /// sign-regularisation velocity `v_eps` (m/s). Refuses a weight above 4 × 1880 N.
    pub fn new(mu: T, weight_n: T, v_eps: T) -> Result<Self, ModelError> {
        non_negative("BTU rolling coefficient mu", 0, mu)?;
        non_negative("BTU supported weight (N)", 0, weight_n)?;
        positive("BTU sign regularisation v_eps (m/s)", 0, v_eps)?;
        let limit = c::<T>(BALL_RETRACT_LOAD_N * UNITS as f64);
        if weight_n > limit {
            return Err(ModelError::Overweight {
                weight_n: crate::real::to_f64(weight_n),
                limit_n: BALL_RETRACT_LOAD_N * UNITS as f64,
            });
        }
        Ok(Self {
            mu,
            weight_n,
            v_eps,
        })
    }

    /// Units with the DESIGN defaults (μ = 0.01, v_ε = 1e-3 m/s) carrying `mass_kg` (kg).
    pub fn for_mass(mass_kg: T) -> Result<Self, ModelError> {
        non_negative("BTU supported mass (kg)", 0, mass_kg)?;
        Self::new(c(0.01), mass_kg * c(crate::G), c(1e-3))
    }

    /// A frictionless support (no rolling resistance), for analytic checks.
    pub fn frictionless() -> Self {
        Self {
            mu: T::zero(),
            weight_n: T::zero(),
            v_eps: c(1e-3),
        }
    }

    /// Rolling coefficient μ (–).
    pub fn mu(&self) -> T {
        self.mu
    }

    /// Supported weight W (N).
    pub fn weight(&self) -> T {
        self.weight_n
    }

    /// Sign-regularisation velocity v_ε (m/s).
    pub fn v_eps(&self) -> T {
        self.v_eps
    }

    /// Resisting force (N) at velocity `v` (m/s), same sign as `v`.
    #[inline]
    pub fn force(&self, v: T) -> T {
        self.mu * self.weight_n * (v / self.v_eps).tanh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_overweight_and_negative() {
        assert!(Btu::<f64>::for_mass(90.0).is_ok());
        let limit_mass = 4.0 * 1880.0 / crate::G;
        assert!(matches!(
            Btu::<f64>::for_mass(limit_mass * 1.001),
            Err(ModelError::Overweight { .. })
        ));
        assert!(Btu::<f64>::for_mass(limit_mass * 0.999).is_ok());
        assert!(Btu::<f64>::new(-0.1, 100.0, 1e-3).is_err());
        assert!(Btu::<f64>::new(0.01, 100.0, 0.0).is_err());
    }

    #[test]
    fn saturates_at_mu_w_and_is_odd() {
        let b = Btu::<f64>::for_mass(90.0).unwrap();
        let fmax = 0.01 * 90.0 * crate::G;
        assert!((b.force(1.0) - fmax).abs() < 1e-9);
        assert!((b.force(-0.2) + b.force(0.2)).abs() < 1e-12);
        assert_eq!(b.force(0.0), 0.0);
    }
}
