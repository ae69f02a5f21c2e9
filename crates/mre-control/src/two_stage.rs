//! The two-stage structure of the article (Section 4): a primary law gives the desired isolator
//! force, an inverse model turns it into a current, the safety clamp bounds it.

use mre_model::{Btu, Isolator, Real};

use crate::controller::{Command, Controller, Diagnostics, Measurement};
use crate::inverse::InverseModel;

/// A primary control law: measurement → desired whole isolator force (N, MRE + rolling).
pub trait PrimaryLaw<T: Real, const N: usize> {
    /// Desired isolator force (N) and the step's diagnostics (solver status, fallback, …).
    /// Called only with finite measurements. Allocation-free, never panics.
    fn desired_force(&mut self, m: &Measurement<T, N>) -> (T, Diagnostics);

    /// Tells the law what force the isolator actually produced in the last period (N),
    /// e.g. to shift a plan. Default: ignored.
    fn observe_applied(&mut self, _force: T) {}

    /// Forgets the past.
    fn reset(&mut self);
}

/// Primary law + inverse model + safety clamp, as one [`Controller`].
#[derive(Debug, Clone)]
pub struct TwoStage<P, I, T> {
    name: &'static str,
    /// The primary law.
    pub primary: P,
    /// The secondary stage.
    pub inverse: I,
    isolator: Isolator<T>,
    btu: Btu<T>,
}

impl<P, I, T: Real> TwoStage<P, I, T> {
    /// Joins a primary law and an inverse model; `isolator` gives the safety clamp and the
    /// produced-force estimate, `btu` the rolling resistance subtracted before inversion.
    #[inline]
    pub fn new(
        name: &'static str,
        primary: P,
        inverse: I,
        isolator: Isolator<T>,
        btu: Btu<T>,
    ) -> Self {
        Self {
            name,
            primary,
            inverse,
            isolator,
            btu,
        }
    }
}

impl<P, I, T, const N: usize> Controller<T, N> for TwoStage<P, I, T>
where
    T: Real,
    P: PrimaryLaw<T, N>,
    I: InverseModel<T>,
{
    fn name(&self) -> &'static str {
        self.name
    }

    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        if !m.is_finite() {
            return Command::safe();
        }
        let (u, mut diag) = self.primary.desired_force(m);
        let (x, v) = (m.state.x[0], m.state.v[0]);
        let wanted_mre = u - self.btu.force(v);
        let out = self.inverse.current(x, v, wanted_mre);
        let current = self.isolator.clamp_current(x, out.current);
        diag.inverse_out_of_range = out.out_of_range;
        diag.clamped = out.clamped || current < out.current;
        let produced = self.isolator.force(x, v, current) + self.btu.force(v);
        self.primary.observe_applied(produced);
        Command {
            current,
            force_desired: Some(u),
            diag,
        }
    }

    fn reset(&mut self) {
        self.primary.reset();
        self.inverse.reset();
    }
}
