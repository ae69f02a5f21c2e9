//! `passive`: a constant coil current (the "passive-off" isolator at 0 A, "passive-on" above),
//! DESIGN §5.3. The current is still clamped to `I_safe(x)` at large strokes.

use mre_model::{Btu, Isolator, Real, ShearBuilding};
use serde::{Deserialize, Serialize};

use super::error::BaselineError;
use super::{current_in_range, PASSIVE};
use crate::controller::{Command, Controller, Diagnostics, Measurement};

/// Settings of the constant-current controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PassiveSettings<T: Real> {
    /// Coil current (A), in `[0, i_max]`. Default 0 A (passive off).
    pub current_a: T,
}

impl<T: Real> Default for PassiveSettings<T> {
    fn default() -> Self {
        Self {
            current_a: T::zero(),
        }
    }
}

impl<T: Real> PassiveSettings<T> {
    /// Checks that the current is finite and within `[0, i_max]` (A).
    pub fn validate(&self, i_max: T) -> Result<(), BaselineError> {
        current_in_range(PASSIVE, "current_a", self.current_a, i_max)
    }
}

/// Constant current, clamped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Passive<T> {
    isolator: Isolator<T>,
    current: T,
}

/// Builds `passive` (the building, BTU and period are not needed; the signature is the common one).
pub fn passive<T: Real, const N: usize>(
    isolator: Isolator<T>,
    _btu: Btu<T>,
    _building: ShearBuilding<T, N>,
    _ts: T,
    settings: &PassiveSettings<T>,
) -> Result<Passive<T>, BaselineError> {
    settings.validate(isolator.limits().i_max)?;
    Ok(Passive {
        isolator,
        current: settings.current_a,
    })
}

impl<T: Real> Passive<T> {
    /// The constant current requested (A), before the clamp.
    pub fn current(&self) -> T {
        self.current
    }
}

impl<T: Real, const N: usize> Controller<T, N> for Passive<T> {
    fn name(&self) -> &'static str {
        PASSIVE
    }

    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        if !m.is_finite() {
            return Command::safe();
        }
        let current = self.isolator.clamp_current(m.state.x[0], self.current);
        Command {
            current,
            force_desired: None,
            diag: Diagnostics {
                clamped: current < self.current,
                ..Diagnostics::default()
            },
        }
    }

    fn reset(&mut self) {}
}
