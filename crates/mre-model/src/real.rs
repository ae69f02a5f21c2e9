//! The float type every model is generic over.

use nalgebra::RealField;

/// A real scalar usable in the models: `f32` (microcontrollers) or `f64` (hosts).
///
/// Everything nalgebra's `RealField` offers (sqrt, tanh, abs, max, …) is available;
/// on `no_std` targets it is backed by `libm`.
pub trait Real: RealField + Copy + Default {}

impl<T: RealField + Copy + Default> Real for T {}

/// Writes an `f64` constant in the generic float type: `c::<T>(0.5)`.
#[inline(always)]
pub fn c<T: Real>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

/// Converts a generic float back to `f64` (exact for `f32` and `f64`).
#[inline(always)]
pub fn to_f64<T: Real>(x: T) -> f64 {
    x.to_subset().unwrap_or(f64::NAN)
}
