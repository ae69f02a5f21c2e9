//! A fast `tanh` for the network's hidden layer: a rational minimax approximation, branch-free
//! (so a loop over hidden units or samples vectorises), no `exp`, one division.
//!
//! `tanh(x) ≈ x·P(x²)/Q(x²)` with `P` of degree 6 and `Q` of degree 3 in `x²` (odd degree 13
//! over even degree 6), on `|x| ≤ 7.9053`, and `±1` beyond (where `tanh` rounds to 1 in
//! `f32`). The coefficients are Eigen's `generic_fast_tanh_float` (MPL-2.0 project; the
//! numbers are a published minimax fit).
//!
//! Maximum absolute error against libm's `tanh`, measured over the whole `f64`/`f32` range
//! by the test `nn_tanh` (every exponent of both types, and a dense grid on [−10, 10]):
//! **[`TANH_MAX_ERROR_F64`]** = 3e-7 evaluated in `f64` (measured 2.6e-7, beyond the clamp:
//! `tanh(7.905) = 1 − 2.7e-7`), **[`TANH_MAX_ERROR_F32`]** = 4e-7 in `f32` (measured 3.9e-7
//! at x ≈ −5.77, fit plus rounding, about 6 ulp of 1). A NaN input gives NaN; ±∞ give ±1.
//! Through the shipped 4-50-1 network this moves the current by at most 5.5e-6 A.
//!
//! On the Cortex-M4F it replaces libm's `tanhf` (which calls `expm1f`): about 20
//! instructions instead of about 90 per unit.

use mre_model::{c, Real};

/// Bound on `|fast_tanh(x) − tanh(x)|` for `f64` evaluation, any `x` (the fit's own error).
pub const TANH_MAX_ERROR_F64: f64 = 3.0e-7;
/// Bound on `|fast_tanh(x) − tanh(x)|` for `f32` evaluation, any `x` (fit plus rounding).
pub const TANH_MAX_ERROR_F32: f64 = 4.0e-7;

/// Where the approximation is clamped: `tanh(±CLAMP)` rounds to ±1 in `f32`.
pub const CLAMP: f64 = 7.905_311_107_635_498;

const ALPHA: [f64; 7] = [
    4.893_524_558_917_86e-3,
    6.372_619_288_754_36e-4,
    1.485_722_357_179_79e-5,
    5.122_297_090_371_14e-8,
    -8.604_671_522_137_35e-11,
    2.000_187_904_824_77e-13,
    -2.760_768_477_423_55e-16,
];
const BETA: [f64; 4] = [
    4.893_525_185_543_85e-3,
    2.268_434_632_439_00e-3,
    1.185_347_056_866_54e-4,
    1.198_258_394_667_02e-6,
];

/// The coefficients in the float type, converted once (the hot loop only multiplies).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastTanh<T> {
    clamp: T,
    alpha: [T; 7],
    beta: [T; 4],
}

impl<T: Real> Default for FastTanh<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> FastTanh<T> {
    /// The coefficients in `T`.
    pub fn new() -> Self {
        Self {
            clamp: c(CLAMP),
            alpha: ALPHA.map(c::<T>),
            beta: BETA.map(c::<T>),
        }
    }

    /// `tanh(x)` within [`TANH_MAX_ERROR_F64`] (f64) or [`TANH_MAX_ERROR_F32`] (f32).
    #[inline(always)]
    pub fn eval(&self, x: T) -> T {
        // Selects, not min/max: a NaN stays NaN (both comparisons are false).
        let x = if x > self.clamp {
            self.clamp
        } else if x < -self.clamp {
            -self.clamp
        } else {
            x
        };
        let x2 = x * x;
        let a = &self.alpha;
        let b = &self.beta;
        let p = ((((((a[6] * x2 + a[5]) * x2 + a[4]) * x2 + a[3]) * x2 + a[2]) * x2 + a[1]) * x2
            + a[0])
            * x;
        let q = ((b[3] * x2 + b[2]) * x2 + b[1]) * x2 + b[0];
        p / q
    }
}

/// `tanh(x)` by the rational approximation (coefficients converted on each call; in a loop
/// prefer a [`FastTanh`] made once).
#[inline]
pub fn fast_tanh<T: Real>(x: T) -> T {
    FastTanh::new().eval(x)
}
