//! `[sim]`: the step sizes of a run and its limits (pure data, checked by
//! [`SimSettings::validate`]).

use crate::error::SimError;

/// Step sizes and limits of a run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Plant integration step (s); DESIGN §3: 1 ms.
    pub dt: f64,
    /// Control period (s), a multiple of `dt`; DESIGN §3: 5 ms.
    pub ts: f64,
    /// Isolator stroke (m) at which the run is declared diverged (the mechanical stop): 50 mm.
    pub stop_stroke_m: f64,
    /// Most plant steps of one run (memory bound), [`crate::limits::DEFAULT_MAX_STEPS`].
    pub max_steps: u64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            ts: 5e-3,
            stop_stroke_m: 0.05,
            max_steps: crate::limits::DEFAULT_MAX_STEPS,
        }
    }
}

impl SimSettings {
    /// Checks the step sizes; returns the number of plant steps per control period.
    pub fn validate(&self) -> Result<usize, SimError> {
        for (what, value) in [
            ("dt (s)", self.dt),
            ("ts (s)", self.ts),
            ("stop_stroke_m (m)", self.stop_stroke_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::NotPositive { what, value });
            }
        }
        if self.max_steps == 0 || self.max_steps > crate::limits::MAX_STEPS_CEILING {
            return Err(SimError::NotPositive {
                what: "max_steps (at most 1e9)",
                value: self.max_steps as f64,
            });
        }
        let ratio = (self.ts / self.dt).round();
        if ratio < 1.0 || ((ratio * self.dt - self.ts) / self.ts).abs() > 1e-9 {
            return Err(SimError::PeriodNotMultiple {
                ts: self.ts,
                dt: self.dt,
            });
        }
        Ok(ratio as usize)
    }
}
