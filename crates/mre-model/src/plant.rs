//! The nonlinear plants (isolated and fixed base) and their fixed-step RK4 integrator.
//!
//! The ground acceleration is linearly interpolated between record samples (DESIGN §3), so one
//! RK4 step from `t` to `t + dt` needs it at `t`, `t + dt/2` and `t + dt`.

use nalgebra::SVector;

use crate::btu::Btu;
use crate::building::{BaseCondition, ShearBuilding};
use crate::isolator::Isolator;
use crate::real::{c, Real};

/// Floor displacements (m) and velocities (m/s), relative to the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<T, const N: usize> {
    /// Relative displacements `x_ri` (m), floor 1 first.
    pub x: SVector<T, N>,
    /// Relative velocities `ẋ_ri` (m/s).
    pub v: SVector<T, N>,
}

impl<T: Real, const N: usize> Default for State<T, N> {
    fn default() -> Self {
        Self {
            x: SVector::zeros(),
            v: SVector::zeros(),
        }
    }
}

impl<T: Real, const N: usize> State<T, N> {
    /// At rest, relative to the ground.
    pub fn rest() -> Self {
        Self::default()
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.iter().chain(self.v.iter()).all(|z| z.is_finite())
    }

    fn axpy(&self, h: T, d: &Self) -> Self {
        Self {
            x: self.x + d.x * h,
            v: self.v + d.v * h,
        }
    }
}

/// What drives the isolator during a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Actuation<T> {
    /// A coil current (A), held over the step.
    Current(T),
    /// An ideal actuator: the whole isolator force (N) is imposed, whatever the state.
    Force(T),
}

/// A plant the closed loop can integrate.
pub trait Plant<T: Real, const N: usize> {
    /// The structure.
    fn building(&self) -> &ShearBuilding<T, N>;

    /// Base condition of the structure.
    fn base(&self) -> BaseCondition;

    /// Force (N) of the isolator on floor 1 at a state (0 on a fixed base).
    fn isolator_force(&self, s: &State<T, N>, act: Actuation<T>) -> T;

    /// Time derivative of the state under ground acceleration `ag` (m/s²).
    fn derivative(&self, s: &State<T, N>, ag: T, act: Actuation<T>) -> State<T, N> {
        let f = self.isolator_force(s, act);
        let a = self
            .building()
            .relative_accel(&s.x, &s.v, ag, f, self.base());
        State { x: s.v, v: a }
    }

    /// Absolute floor accelerations `ẍ_ri + a_g` (m/s²).
    fn absolute_accel(&self, s: &State<T, N>, ag: T, act: Actuation<T>) -> SVector<T, N> {
        self.derivative(s, ag, act).v.add_scalar(ag)
    }

    /// One classical RK4 step of `dt` (s) with the ground acceleration `ag = [a(t), a(t+dt/2),
    /// a(t+dt)]` (m/s²) and the actuation held.
    fn rk4_step(&self, s: &State<T, N>, dt: T, ag: [T; 3], act: Actuation<T>) -> State<T, N> {
        let half = dt * c::<T>(0.5);
        let k1 = self.derivative(s, ag[0], act);
        let k2 = self.derivative(&s.axpy(half, &k1), ag[1], act);
        let k3 = self.derivative(&s.axpy(half, &k2), ag[1], act);
        let k4 = self.derivative(&s.axpy(dt, &k3), ag[2], act);
        let sixth = dt / c::<T>(6.0);
        let two = c::<T>(2.0);
        State {
            x: s.x + (k1.x + k2.x * two + k3.x * two + k4.x) * sixth,
            v: s.v + (k1.v + k2.v * two + k3.v * two + k4.v) * sixth,
        }
    }
}

/// The cabinet on its own storey 1, tied to the ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedBasePlant<T, const N: usize> {
    /// The structure.
    pub building: ShearBuilding<T, N>,
}

impl<T: Real, const N: usize> Plant<T, N> for FixedBasePlant<T, N> {
    fn building(&self) -> &ShearBuilding<T, N> {
        &self.building
    }

    fn base(&self) -> BaseCondition {
        BaseCondition::Fixed
    }

    fn isolator_force(&self, _s: &State<T, N>, _act: Actuation<T>) -> T {
        T::zero()
    }
}

/// The cabinet on the BTU-MRE isolator: `F = F_MRE(x_r1, ẋ_r1, I) + F_BTU(ẋ_r1)` on floor 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsolatedPlant<T, const N: usize> {
    /// The structure above the isolator (storey 1 unused).
    pub building: ShearBuilding<T, N>,
    /// The MRE mounts.
    pub isolator: Isolator<T>,
    /// The rolling supports.
    pub btu: Btu<T>,
}

impl<T: Real, const N: usize> IsolatedPlant<T, N> {
    /// The isolated plant with the BTU carrying the building's weight (DESIGN defaults for μ, v_ε).
    pub fn new(
        building: ShearBuilding<T, N>,
        isolator: Isolator<T>,
    ) -> Result<Self, crate::ModelError> {
        let btu = Btu::for_mass(building.total_mass())?;
        Ok(Self {
            building,
            isolator,
            btu,
        })
    }

    /// The MRE part of the isolator force (N) at a state and current (A).
    pub fn mre_force(&self, s: &State<T, N>, current: T) -> T {
        self.isolator.force(s.x[0], s.v[0], current)
    }
}

impl<T: Real, const N: usize> Plant<T, N> for IsolatedPlant<T, N> {
    fn building(&self) -> &ShearBuilding<T, N> {
        &self.building
    }

    fn base(&self) -> BaseCondition {
        BaseCondition::Isolated
    }

    fn isolator_force(&self, s: &State<T, N>, act: Actuation<T>) -> T {
        match act {
            Actuation::Current(i) => self.mre_force(s, i) + self.btu.force(s.v[0]),
            Actuation::Force(f) => f,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Isolator, IsolatorLimits, IsolatorParams};

    /// A single floor on a linear isolator: k(I) = k0, c = σ0, α = 0, no friction.
    fn sdof(k: f64, cd: f64, m: f64) -> IsolatedPlant<f64, 1> {
        let p = IsolatorParams {
            k1: 0.0,
            k0: k,
            sigma2: 0.0,
            sigma1: 0.0,
            sigma0: cd,
            alpha2: 0.0,
            alpha1: 0.0,
            alpha0: 0.0,
        };
        IsolatedPlant {
            building: ShearBuilding::new([m], [1.0], [0.0]).unwrap(),
            isolator: Isolator::new(p, IsolatorLimits::default()).unwrap(),
            btu: Btu::frictionless(),
        }
    }

    #[test]
    fn sdof_free_vibration_matches_closed_form() {
        let (k, m, zeta): (f64, f64, f64) = (4.0e4, 90.0, 0.05);
        let wn = (k / m).sqrt();
        let cd = 2.0 * zeta * wn * m;
        let plant = sdof(k, cd, m);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let x0 = 3e-3;
        let mut s = State::<f64, 1>::rest();
        s.x[0] = x0;
        let dt = 1e-3;
        let mut worst: f64 = 0.0;
        for n in 1..=2000 {
            s = plant.rk4_step(&s, dt, [0.0; 3], Actuation::Current(0.0));
            let t = n as f64 * dt;
            let exact =
                x0 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
            worst = worst.max((s.x[0] - exact).abs());
        }
        assert!(worst < 1e-6 * x0, "worst {worst}");
    }

    #[test]
    fn sdof_harmonic_steady_state_amplitude() {
        // Ground acceleration a_g = A sin(ωt): steady relative amplitude A / sqrt((ωn²−ω²)² + (2ζωnω)²).
        let (k, m, zeta): (f64, f64, f64) = (4.0e4, 90.0, 0.1);
        let wn = (k / m).sqrt();
        let plant = sdof(k, 2.0 * zeta * wn * m, m);
        let (amp, w) = (1.0, 0.7 * wn);
        let dt = 1e-3;
        let mut s = State::<f64, 1>::rest();
        let mut peak: f64 = 0.0;
        let steps = 20_000;
        for n in 0..steps {
            let t = n as f64 * dt;
            let ag = [t, t + dt / 2.0, t + dt].map(|tt| amp * (w * tt).sin());
            s = plant.rk4_step(&s, dt, ag, Actuation::Current(0.0));
            if n > steps / 2 {
                peak = peak.max(s.x[0].abs());
            }
        }
        let expect = amp / ((wn * wn - w * w).powi(2) + (2.0 * zeta * wn * w).powi(2)).sqrt();
        assert!((peak - expect).abs() < 2e-3 * expect, "{peak} vs {expect}");
    }

    #[test]
    fn ideal_actuator_imposes_the_force() {
        let plant =
            IsolatedPlant::new(ShearBuilding::<f64, 3>::cabinet(), Isolator::default()).unwrap();
        let mut s = State::<f64, 3>::rest();
        s.x[0] = 2e-3;
        assert_eq!(plant.isolator_force(&s, Actuation::Force(17.0)), 17.0);
        let f = plant.isolator_force(&s, Actuation::Current(1.0));
        assert!((f - plant.isolator.force(2e-3, 0.0, 1.0)).abs() < 1e-12);
    }
}
