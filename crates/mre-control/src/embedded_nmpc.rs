//! The firmware's second controller: `nmpc` (the current-input nonlinear MPC, DESIGN §13) for
//! the reference cabinet, at its documented defaults ([`NmpcSettings::default`], horizon
//! [`NMPC_HORIZON`]), behind the stroke fail-safe like every host controller, built in place
//! into storage the caller owns (a static on the MCU, C's buffer behind `mre-ffi`).
//!
//! Generic in the float type: [`NmpcF32`] is what the MCU and the C API run, `Nmpc64` (the
//! same construction in `f64`) is the host reference the firmware's `f32` run is judged
//! against. The prediction model is the one the registry gives `nmpc` on a default run: the
//! default isolator, the cabinet's rolling supports (`Btu::for_mass` of the cabinet), the
//! cabinet building.

use core::mem::MaybeUninit;

use mre_model::{Btu, IsolatedPlant, Isolator, Real, ShearBuilding, CABINET_FLOORS};

use crate::embedded::SetupError;
use crate::fail_safe::FailSafe;
use crate::nmpc::{Nmpc, NmpcSettings, NMPC_HORIZON};

/// The embedded `nmpc` in float type `T`: the cabinet's floors, the registered horizon.
pub type NmpcEmbedded<T> = FailSafe<Nmpc<T, CABINET_FLOORS, NMPC_HORIZON>, T>;

/// The firmware's `nmpc` (`f32`).
pub type NmpcF32 = NmpcEmbedded<f32>;

/// The prediction model both embedded builds use (the registry's on a default run): the
/// default isolator, the cabinet's rolling supports, the cabinet building; with the isolator
/// the fail-safe guards. Errors: the rolling-resistance model.
#[inline(always)]
fn cabinet_plant<T: Real>() -> Result<(IsolatedPlant<T, CABINET_FLOORS>, Isolator<T>), SetupError> {
    let iso = Isolator::<T>::default();
    let building = ShearBuilding::<T, CABINET_FLOORS>::cabinet();
    let btu = Btu::for_mass(building.total_mass()).map_err(SetupError::Model)?;
    let plant = IsolatedPlant {
        building,
        isolator: iso,
        btu,
    };
    Ok((plant, iso))
}

/// Builds the embedded `nmpc` into `slot` and returns it. Errors: the rolling-resistance
/// model or the settings (neither happens with the defaults; both are checked, not assumed).
#[inline(always)]
pub fn nmpc_in<T: Real>(
    slot: &mut MaybeUninit<NmpcEmbedded<T>>,
) -> Result<&mut NmpcEmbedded<T>, SetupError> {
    let (plant, iso) = cabinet_plant::<T>()?;
    // The documented defaults at the compiled horizon (the default one, `NMPC_HORIZON`).
    let settings = NmpcSettings {
        horizon: NMPC_HORIZON,
        ..NmpcSettings::default()
    };
    let c = Nmpc::new(&settings, plant).map_err(SetupError::Mpc)?;
    Ok(slot.write(FailSafe::new(c, &iso)))
}

/// The embedded fast variant of `nmpc` in float type `T` ([`crate::nmpc::fast`]: N = 10
/// blocked over 100 ms, two RK4 substeps per period), behind the same fail-safe.
pub type NmpcFastEmbedded<T> =
    FailSafe<Nmpc<T, CABINET_FLOORS, { crate::nmpc::fast::FAST_HORIZON }>, T>;

/// The firmware's fast `nmpc` (`f32`).
pub type NmpcFastF32 = NmpcFastEmbedded<f32>;

/// Builds the embedded fast `nmpc` ([`crate::nmpc::fast::fast_settings`]) into `slot`, on the
/// model [`nmpc_in`] uses. Errors as [`nmpc_in`]'s.
#[inline(always)]
pub fn nmpc_fast_in<T: Real>(
    slot: &mut MaybeUninit<NmpcFastEmbedded<T>>,
) -> Result<&mut NmpcFastEmbedded<T>, SetupError> {
    let (plant, iso) = cabinet_plant::<T>()?;
    let c = Nmpc::new(&crate::nmpc::fast::fast_settings(), plant).map_err(SetupError::Mpc)?;
    Ok(slot.write(FailSafe::new(c, &iso)))
}
