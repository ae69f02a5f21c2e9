//! Baseline controllers from the literature the article compares itself with (its
//! Introduction; DESIGN §5.3), each behind [`Controller`](crate::Controller).
//!
//! Every law passes its current through the safety clamp
//! [`Isolator::clamp_current`](mre_model::Isolator::clamp_current) and answers a non-finite
//! measurement with [`Command::safe`](crate::Command::safe). Each has a settings struct
//! (serde, `default`, `deny_unknown_fields`) with a `validate()` and one constructor of the
//! common shape `(isolator, btu, building, ts, settings) → Result<_, BaselineError>`.
//!
//! Table of contents:
//! - [`error`]: [`BaselineError`], what went wrong while building a baseline;
//! - [`linalg`]: fixed-size solvers used at construction: discrete Riccati (doubling),
//!   continuous Lyapunov (Smith doubling), spectral-radius bound;
//! - [`weights`]: the quadratic cost on the physical outputs shared by the LQR and Lyapunov designs;
//! - [`passive`](mod@passive): constant current;
//! - [`on_off`](mod@on_off): stiffen when moving away from the centre (Liao et al. 2011; Zhu and Rui 2014);
//! - [`lyapunov`](mod@lyapunov): Lyapunov-function bang-bang (Behrooz et al. 2014a, b);
//! - [`lqr`]: discrete LQR design and the LQR primary law + inverse (Gu et al. 2017);
//! - [`clipped_optimal`](mod@clipped_optimal): LQR desired force, clipped (Dyke et al. 1996; Opie and Yim 2011);
//! - [`sliding_mode`](mod@sliding_mode): sliding-mode primary law + analytic inverse (Nguyen et al. 2018b);
//! - [`registry`]: the names, one settings table for all, and a build-by-name enum.

pub mod clipped_optimal;
pub mod error;
pub mod linalg;
pub mod lqr;
pub mod lyapunov;
pub mod on_off;
pub mod passive;
pub mod registry;
pub mod sliding_mode;
pub mod weights;

pub use clipped_optimal::{
    clipped_optimal, ClippedOptimal, ClippedOptimalSettings, ClippedVariant,
};
pub use error::BaselineError;
pub use lqr::{lqr_design, lqr_inverse, lqr_with_inverse, LqrDesign, LqrLaw, LqrSettings};
pub use lyapunov::{lyapunov, Lyapunov, LyapunovSettings};
pub use on_off::{on_off, OnOff, OnOffSettings};
pub use passive::{passive, Passive, PassiveSettings};
pub use registry::{build, Baseline, BaselineConfig, NAMES};
pub use sliding_mode::{sliding_mode, SlidingModeLaw, SlidingModeSettings};
pub use weights::OutputWeights;

/// Command-line name of the constant-current controller.
pub const PASSIVE: &str = "passive";
/// Command-line name of the on-off controller.
pub const ON_OFF: &str = "on-off";
/// Command-line name of the Lyapunov bang-bang controller.
pub const LYAPUNOV: &str = "lyapunov";
/// Command-line name of the clipped-optimal controller.
pub const CLIPPED_OPTIMAL: &str = "clipped-optimal";
/// Command-line name of LQR + inverse model.
pub const LQR_INVERSE: &str = "lqr-inverse";
/// Command-line name of sliding mode + analytic inverse.
pub const SLIDING_MODE: &str = "sliding-mode";

use mre_model::{Real, State};
use nalgebra::SVector;

/// The state vector `z = [x_r1..x_rN, ẋ_r1..ẋ_rN]` of a measured state (`S = 2N`, checked
/// by every constructor; a mismatched `S` leaves the tail zero rather than panicking).
pub(crate) fn state_vector<T: Real, const N: usize, const S: usize>(
    s: &State<T, N>,
) -> SVector<T, S> {
    let mut z = SVector::<T, S>::zeros();
    for i in 0..N {
        if let Some(zi) = z.get_mut(i) {
            *zi = s.x[i];
        }
        if let Some(zi) = z.get_mut(N + i) {
            *zi = s.v[i];
        }
    }
    z
}

/// Checks that a setting is finite and strictly positive.
pub(crate) fn positive<T: Real>(
    controller: &'static str,
    field: &'static str,
    v: T,
) -> Result<(), BaselineError> {
    if !v.is_finite() || v <= T::zero() {
        return Err(BaselineError::setting(
            controller,
            field,
            "must be finite and > 0",
            v,
        ));
    }
    Ok(())
}

/// Checks that a setting is finite and non-negative.
pub(crate) fn non_negative<T: Real>(
    controller: &'static str,
    field: &'static str,
    v: T,
) -> Result<(), BaselineError> {
    if !v.is_finite() || v < T::zero() {
        return Err(BaselineError::setting(
            controller,
            field,
            "must be finite and >= 0",
            v,
        ));
    }
    Ok(())
}

/// Checks a controller's current setting against the isolator's `i_max`.
pub(crate) fn current_in_range<T: Real>(
    controller: &'static str,
    field: &'static str,
    v: T,
    i_max: T,
) -> Result<(), BaselineError> {
    non_negative(controller, field, v)?;
    if v > i_max {
        return Err(BaselineError::setting(
            controller,
            field,
            "exceeds the isolator's i_max",
            v,
        ));
    }
    Ok(())
}
