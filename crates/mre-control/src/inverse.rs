//! Inverse models of the isolator: the current that makes the MRE mounts give a wanted force.
//!
//! Input convention: the wanted force is the MRE part only (N). A two-stage controller whose
//! primary law asks for a whole isolator force `u` passes `u − F_BTU(ẋ_r1)` here, since the
//! rolling resistance of the ball transfer units cannot be controlled.

use mre_model::{Isolator, Real};

/// What an inverse model returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InverseOutput<T> {
    /// Current (A), clamped into `[0, I_safe(x)]`.
    pub current: T,
    /// The model was asked outside the range it knows (e.g. a network's training range).
    pub out_of_range: bool,
    /// The safety clamp lowered the current.
    pub clamped: bool,
    /// The model's own output was not finite (the current is then 0 A).
    pub non_finite: bool,
    /// The step was handed to a fallback inverse (e.g. a network's guard gave it to the
    /// analytic inverse because an input left the training range).
    pub handed_off: bool,
}

impl<T: Real> InverseOutput<T> {
    /// A current with every flag clear.
    #[inline]
    pub fn plain(current: T) -> Self {
        Self {
            current,
            out_of_range: false,
            clamped: false,
            non_finite: false,
            handed_off: false,
        }
    }
}

/// A secondary stage: wanted MRE force → coil current, one call per control period.
///
/// Implementations keep what they need of the past (e.g. the deflection one period ago).
pub trait InverseModel<T: Real> {
    /// Current for the wanted MRE force `force` (N) at deflection `x` (m), velocity `v` (m/s),
    /// within `[0, i_safe]`, where `i_safe` (A) is the safe current at `x` that the caller has
    /// already computed for this step (a two-stage controller computes it once per step for
    /// the clamp, the stroke guard, the band and this call; DESIGN §2.5).
    fn current_within(&mut self, x: T, v: T, force: T, i_safe: T) -> InverseOutput<T>;

    /// The isolator model whose safety clamp this inverse holds to.
    fn isolator(&self) -> &Isolator<T>;

    /// As [`current_within`](Self::current_within) with the safe current computed here from
    /// [`isolator`](Self::isolator) (for a caller that has not computed it).
    #[inline]
    fn current(&mut self, x: T, v: T, force: T) -> InverseOutput<T> {
        let i_safe = self.isolator().safe_current(x);
        self.current_within(x, v, force, i_safe)
    }

    /// Forgets the past.
    fn reset(&mut self);
}

/// The closed-form inverse of the isolator model (DESIGN §2): the current in
/// `[0, I_safe(x)]` whose force is nearest the wanted one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalyticInverse<T> {
    /// The isolator model it inverts.
    pub isolator: Isolator<T>,
}

impl<T: Real> AnalyticInverse<T> {
    /// The analytic inverse of an isolator.
    pub fn new(isolator: Isolator<T>) -> Self {
        Self { isolator }
    }
}

impl<T: Real> InverseModel<T> for AnalyticInverse<T> {
    #[inline]
    fn current_within(&mut self, x: T, v: T, force: T, i_safe: T) -> InverseOutput<T> {
        // `Isolator::inverse` is exactly this with `i_safe = safe_current(x)`.
        InverseOutput::plain(self.isolator.inverse_over(x, v, force, T::zero(), i_safe))
    }

    fn isolator(&self) -> &Isolator<T> {
        &self.isolator
    }

    fn reset(&mut self) {}
}
