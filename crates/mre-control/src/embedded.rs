//! The firmware controller: `mpc-nn` in `f32` (fixed-size MPC, N = 20, on the host-generated
//! setup in flash; the shipped network; the safety clamp) for the reference cabinet, built in
//! place into storage the caller owns (a static, or C's buffer behind `mre-ffi`).
//!
//! Built in place, the construction's stack is that of its two parts (the MPC's workspace and
//! the network, about 6 KB in all on a Cortex-M4F), not of the whole controller moved
//! through `Result`s; nothing is condensed or factorised at start-up (about 22,000
//! instructions). Neither construction nor [`Controller::step`](crate::Controller::step)
//! can reach a panic: the firmware's `no-panic` build, whose panic handler is an undefined
//! symbol, links.

use core::mem::MaybeUninit;

use mre_model::{Btu, Isolator, ModelError, ShearBuilding, CABINET_FLOORS};

use crate::fail_safe::FailSafe;
use crate::mpc::{MpcError, StaticFixedMpc};
use crate::nn::{default_weights as dw, NnError, NnInverse};
use crate::two_stage::TwoStage;

/// The firmware controller's type.
pub type MpcNnF32 =
    FailSafe<TwoStage<StaticFixedMpc<f32, CABINET_FLOORS, 6, 20>, NnInverse<f32>, f32>, f32>;

/// Why the firmware controller could not be built (none of these happen with the shipped
/// constants; each is checked, not assumed).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SetupError {
    /// The rolling-resistance model.
    Model(ModelError),
    /// The MPC's setup constants.
    Mpc(MpcError),
    /// The network's constants.
    Nn(NnError),
}

impl core::fmt::Display for SetupError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SetupError::Model(e) => write!(f, "firmware controller: {e}"),
            SetupError::Mpc(e) => write!(f, "firmware controller: {e}"),
            SetupError::Nn(e) => write!(f, "firmware controller: {e}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for SetupError {}

/// Builds the firmware controller into `slot` and returns it: the default isolator, the
/// cabinet's rolling supports, the default MPC settings and the shipped network.
#[inline(always)]
pub fn mpc_nn_f32_in(slot: &mut MaybeUninit<MpcNnF32>) -> Result<&mut MpcNnF32, SetupError> {
    let iso = Isolator::<f32>::default();
    let btu = Btu::for_mass(ShearBuilding::<f32, CABINET_FLOORS>::cabinet().total_mass())
        .map_err(SetupError::Model)?;
    let mpc = StaticFixedMpc::from_default_setup(iso, btu).map_err(SetupError::Mpc)?;
    // `new`, not `default_network_with` (whose unreachable branch is a panic).
    let nn = NnInverse::<f32>::new(&dw::PARAMS, dw::TRAINING_MIN, dw::TRAINING_MAX, iso)
        .map_err(SetupError::Nn)?;
    // The host's `mpc-nn` defaults (registry): energy rule on, stroke guard as configured,
    // the current floor before hardening of the default MPC settings.
    let c = TwoStage::new("mpc-nn", mpc, nn, btu)
        .with_force_tolerance(crate::two_stage::DEFAULT_FORCE_TOLERANCE_N as f32)
        .with_stroke_guard(crate::two_stage::DEFAULT_STROKE_GUARD_M as f32)
        .with_current_floor(
            crate::mpc::MpcSettings::default().current_floor_stroke_m as f32,
            crate::mpc::MpcSettings::default().current_floor_share as f32,
        );
    // Behind the stroke fail-safe of the isolator's limits, as every host controller.
    Ok(slot.write(FailSafe::new(c, &iso)))
}
