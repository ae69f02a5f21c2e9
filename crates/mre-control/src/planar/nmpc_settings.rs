//! Settings of the nonlinear MPC on the planar model (`[controllers.planar_nmpc]`, serde,
//! documented defaults) and their checks.
//!
//! The objective's terms mean what the 1-D nmpc's mean (DESIGN §13): every residual is a
//! physical quantity over a reference scale times the square root of its weight. The keys it
//! shares with `[controllers.nmpc]` are declared, documented and checked once in
//! [`crate::nmpc::objective`], with the 1-D nmpc's defaults except `weight_peak` (2 here);
//! `weight_yaw` is the planar law's own. The 1-D terminal and hardening keys are not built
//! here and are not keys of this section (they would otherwise be silently ignored).

use crate::mpc::MpcError;
use crate::nmpc::objective::{objective_settings, ObjectiveSection};
use crate::nmpc::NmpcPreview;

/// Most RK4 substeps per control period the planar prediction takes.
pub const PLANAR_NMPC_MAX_SUBSTEPS: usize = 20;

// The range the shared check names is the prediction's own.
const _: () = assert!(ObjectiveSection::PLANAR_NMPC.max_substeps() == PLANAR_NMPC_MAX_SUBSTEPS);

objective_settings! {
    /// Settings of [`super::nmpc::PlanarNmpc`]. All fields have defaults; unknown keys are
    /// errors.
    #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct PlanarNmpcSettings {
        /// Weight of each floor's corner yaw acceleration `r_c·θ̈` (`r_c` the centre-to-corner
        /// distance, 0.583 m on the reference plan), on `accel_ref`. Default 1: a corner's yaw
        /// part weighed like the centre's translation.
        pub weight_yaw: f64 = 1.0,
    }
    defaults { weight_peak: 2.0 }
}

impl PlanarNmpcSettings {
    /// Checks every field: the shared objective keys
    /// ([`crate::nmpc::ObjectiveSettings::check`]: periods, references, `du_max_a`,
    /// `weight_current` and `preview_tau_s` finite and > 0; the other weights and the stroke
    /// bound finite and ≥ 0; `1 ≤ substeps ≤ 20`; `peak_power` even in 2–64), then
    /// `weight_yaw` finite and ≥ 0. Errors name the key (`planar_nmpc weight_rate`).
    pub fn validate(&self) -> Result<(), MpcError> {
        self.objective().check(&ObjectiveSection::PLANAR_NMPC)?;
        if matches!(self.preview, NmpcPreview::Slope | NmpcPreview::Oscillator) {
            return Err(MpcError::Unsupported(
                "planar_nmpc preview (hold, zero or decay; `slope` and `oscillator` are 1-D \
                 nmpc forecasts)",
            ));
        }
        if !(self.weight_yaw.is_finite() && self.weight_yaw >= 0.0) {
            return Err(MpcError::Negative {
                what: "planar_nmpc weight_yaw",
                value: self.weight_yaw,
            });
        }
        Ok(())
    }
}
