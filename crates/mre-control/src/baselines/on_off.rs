//! `on-off`: stiffen the isolator while it moves away from its centre, soften it on the way
//! back (Liao et al. 2011; Zhu and Rui 2014, as cited in the article's Introduction):
//! `I = I_high` when `x_r1·ẋ_r1 > 0`, else `I_low`, then the safety clamp.
//!
//! On this isolator the law pumps energy in at large strokes: α(I) falls with current
//! (DESIGN §2), so the elastic force at current I is below the 0 A force once
//! `|x| > √(k1 / (−α1 − α2·I))` (≈ 2.8 mm at 6 A, 3.4 mm at 4 A). Beyond that, "stiff on the way
//! out, soft on the way back" runs the force–deflection loop backwards: a prescribed 8 mm
//! cycle at 1–4 Hz gives negative absorbed work (test `on_off_pumps_energy_beyond_the_envelope`),
//! and under a 3 m/s² synthetic record the closed loop reaches the 50 mm stop in about 2 s.

use mre_model::{Btu, Isolator, Real, ShearBuilding};
use serde::{Deserialize, Serialize};

use super::error::BaselineError;
use super::{current_in_range, ON_OFF};
use crate::controller::{Command, Controller, Diagnostics, Measurement};

/// Settings of the on-off controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OnOffSettings<T: Real> {
    /// Current when moving away from the centre (A). Default 6 A (I_max, DESIGN §2).
    pub i_high_a: T,
    /// Current otherwise (A). Default 0 A.
    pub i_low_a: T,
}

impl<T: Real> Default for OnOffSettings<T> {
    fn default() -> Self {
        Self {
            i_high_a: mre_model::c(6.0),
            i_low_a: T::zero(),
        }
    }
}

impl<T: Real> OnOffSettings<T> {
    /// Checks `0 ≤ i_low ≤ i_high ≤ i_max` (A).
    pub fn validate(&self, i_max: T) -> Result<(), BaselineError> {
        current_in_range(ON_OFF, "i_high_a", self.i_high_a, i_max)?;
        current_in_range(ON_OFF, "i_low_a", self.i_low_a, i_max)?;
        if self.i_low_a > self.i_high_a {
            return Err(BaselineError::setting(
                ON_OFF,
                "i_low_a",
                "must not exceed i_high_a",
                self.i_low_a,
            ));
        }
        Ok(())
    }
}

/// The on-off law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnOff<T: Real> {
    isolator: Isolator<T>,
    settings: OnOffSettings<T>,
}

/// Builds `on-off` (common constructor signature).
pub fn on_off<T: Real, const N: usize>(
    isolator: Isolator<T>,
    _btu: Btu<T>,
    _building: ShearBuilding<T, N>,
    _ts: T,
    settings: &OnOffSettings<T>,
) -> Result<OnOff<T>, BaselineError> {
    settings.validate(isolator.limits().i_max)?;
    Ok(OnOff {
        isolator,
        settings: *settings,
    })
}

impl<T: Real> OnOff<T> {
    /// The requested current before the clamp (A) at deflection `x` (m), velocity `v` (m/s).
    pub fn request(&self, x: T, v: T) -> T {
        if x * v > T::zero() {
            self.settings.i_high_a
        } else {
            self.settings.i_low_a
        }
    }
}

impl<T: Real, const N: usize> Controller<T, N> for OnOff<T> {
    fn name(&self) -> &'static str {
        ON_OFF
    }

    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        if !m.is_finite() {
            return Command::safe();
        }
        let (x, v) = (m.state.x[0], m.state.v[0]);
        let want = self.request(x, v);
        let current = self.isolator.clamp_current(x, want);
        Command {
            current,
            force_desired: None,
            diag: Diagnostics {
                clamped: current < want,
                ..Diagnostics::default()
            },
        }
    }

    fn reset(&mut self) {}
}
