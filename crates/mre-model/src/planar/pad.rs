//! One isotropic MRE pad of the planar isolator (DESIGN §14): half the device of §2.
//!
//! Pad deflection vector `u` (m) and its rate `u̇` (m/s); shear force on floor 1
//! `−[(k(I) + α(I)|u|²) u + c(I) u̇] − μ W_p tanh(|u̇|/v_ε) u̇/|u̇|` with the §2 laws at
//! half their values. The elastic part derives from the potential `k|u|²/2 + α|u|⁴/4`, so it
//! is the §2 potential evaluated at `|u|`; the safety clamp is the §2 clamp on `|u|`.

use nalgebra::Vector2;

use crate::btu::Btu;
use crate::error::ModelError;
use crate::isolator::{Isolator, IsolatorParams};
use crate::real::Real;

/// One pad: its MRE mount (parameters of the §2 device halved) and its share of the rolling
/// supports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pad<T> {
    /// Plan position `(p_x, p_y)` (m).
    pub position: [T; 2],
    /// The pad's MRE law and limits (the safety clamp lives here).
    pub isolator: Isolator<T>,
    /// The pad's rolling resistance (its share of the weight).
    pub btu: Btu<T>,
}

impl<T: Real> Pad<T> {
    /// A pad at `position` carrying `share` (–, e.g. 0.5) of the whole device `device` and of
    /// the rolling supports `btu`: every MRE parameter and the supported weight are scaled by
    /// `share`; the limits (current range, clamp ratio, envelope) are the device's.
    pub fn share_of(
        position: [T; 2],
        device: &Isolator<T>,
        btu: &Btu<T>,
        share: T,
    ) -> Result<Self, ModelError> {
        let p = device.params().to_array().map(|v| v * share);
        let isolator = Isolator::new(IsolatorParams::from_array(p), *device.limits())?;
        let btu = if btu.mu() == T::zero() && btu.weight() == T::zero() {
            Btu::frictionless()
        } else {
            Btu::new(btu.mu(), btu.weight() * share, btu.v_eps())?
        };
        Ok(Self {
            position,
            isolator,
            btu,
        })
    }

    /// Shear force vector (N) the pad exerts *against* deflection `u` (m) and rate `du` (m/s)
    /// at current `i` (A): `(k(I) + α(I)|u|²) u + c(I) u̇ + μ W_p tanh(|u̇|/v_ε) u̇/|u̇|`.
    #[inline]
    pub fn force(&self, u: &Vector2<T>, du: &Vector2<T>, i: T) -> Vector2<T> {
        let p = self.isolator.params();
        let r2 = u.norm_squared();
        let spring = p.stiffness(i) + p.alpha(i) * r2;
        u * spring + du * p.damping(i) + self.rolling(du)
    }

    /// The rolling resistance vector (N) at rate `du` (m/s), along `du`; zero at rest.
    #[inline]
    pub fn rolling(&self, du: &Vector2<T>) -> Vector2<T> {
        let speed = du.norm();
        if speed == T::zero() {
            return Vector2::zeros();
        }
        du * (self.btu.force(speed) / speed)
    }

    /// The current (A) the pad's safety clamp allows for a request `i` at deflection `u`
    /// (the §2 clamp evaluated at `|u|`).
    #[inline]
    pub fn clamp(&self, u: &Vector2<T>, i: T) -> T {
        self.isolator.clamp_current(u.norm(), i)
    }

    /// Elastic energy (J) at deflection `u` and a constant current `i`.
    pub fn potential(&self, u: &Vector2<T>, i: T) -> T {
        self.isolator.params().potential(u.norm(), i)
    }

    /// Power (W) dissipated at rate `du` and current `i`: `c(I)|u̇|² + F_BTU(|u̇|)|u̇|`.
    pub fn dissipation(&self, du: &Vector2<T>, i: T) -> T {
        let speed = du.norm();
        self.isolator.params().damping(i) * speed * speed + self.btu.force(speed) * speed
    }
}
