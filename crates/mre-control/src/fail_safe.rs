//! The stroke fail-safe around any controller (issue 25, `docs/safety-clamp.md`): from the
//! measured |x1| ≥ `limits.fail_safe_on_m` on, the current is 0 A (the current that maximises
//! the worst-case hardening, α(0) > 0 and α1, α2 < 0) until |x1| falls below
//! `limits.fail_safe_off_m`. The wrapped law still steps every period (its plan and memory
//! keep up with the motion); only its current is overridden, flagged in
//! [`Diagnostics::fail_safe`](crate::Diagnostics::fail_safe).

use mre_model::{Isolator, Real, StrokeFailSafe};

use crate::controller::{Command, Controller, Measurement};

/// A controller behind the stroke fail-safe of its isolator's limits.
#[derive(Debug, Clone)]
pub struct FailSafe<C, T> {
    inner: C,
    guard: StrokeFailSafe<T>,
}

impl<C, T: Real> FailSafe<C, T> {
    /// `inner` behind the fail-safe configured by `isolator`'s limits.
    pub fn new(inner: C, isolator: &Isolator<T>) -> Self {
        Self {
            inner,
            guard: StrokeFailSafe::from_limits(isolator.limits()),
        }
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// The wrapped controller, mutably.
    pub fn inner_mut(&mut self) -> &mut C {
        &mut self.inner
    }

    /// Whether the fail-safe is engaged now.
    pub fn engaged(&self) -> bool {
        self.guard.engaged()
    }
}

impl<C: Controller<T, N>, T: Real, const N: usize> Controller<T, N> for FailSafe<C, T> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    #[inline]
    fn step(&mut self, m: &Measurement<T, N>) -> Command<T> {
        let mut cmd = self.inner.step(m);
        if m.is_finite() && self.guard.update(m.state.x[0]) {
            cmd.current = T::zero();
            cmd.diag.fail_safe = true;
        }
        cmd
    }

    fn reset(&mut self) {
        self.guard.reset();
        self.inner.reset();
    }

    fn halted(&self) -> bool {
        self.inner.halted()
    }

    #[cfg(feature = "std")]
    fn preview_ground(&mut self, ahead: &dyn Fn(T) -> T) -> bool {
        self.inner.preview_ground(ahead)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Diagnostics;
    use mre_model::{IsolatorLimits, IsolatorParams, State};

    /// A law that always asks for 6 A.
    struct Full;

    impl Controller<f64, 1> for Full {
        fn name(&self) -> &'static str {
            "full"
        }
        fn step(&mut self, _: &Measurement<f64, 1>) -> Command<f64> {
            Command {
                current: 6.0,
                force_desired: None,
                diag: Diagnostics::default(),
            }
        }
        fn reset(&mut self) {}
    }

    fn at(x: f64) -> Measurement<f64, 1> {
        let mut state = State::<f64, 1>::rest();
        state.x[0] = x;
        Measurement {
            t: 0.0,
            state,
            ag: 0.0,
        }
    }

    #[test]
    fn zero_amperes_from_on_until_released_after_the_dwell() {
        let limits = IsolatorLimits {
            fail_safe_on_m: 10e-3,
            fail_safe_off_m: 6e-3,
            fail_safe_release_steps: 2,
            ..Default::default()
        };
        let iso = Isolator::new(IsolatorParams::default(), limits).unwrap();
        let mut c = FailSafe::new(Full, &iso);
        let run = |c: &mut FailSafe<Full, f64>, x: f64| {
            let cmd = c.step(&at(x));
            (cmd.current, cmd.diag.fail_safe)
        };
        assert_eq!(run(&mut c, 9e-3), (6.0, false));
        assert_eq!(run(&mut c, 10e-3), (0.0, true));
        assert_eq!(run(&mut c, -8e-3), (0.0, true), "hysteresis: above off");
        assert_eq!(run(&mut c, 5e-3), (0.0, true), "first step below off");
        assert_eq!(
            run(&mut c, -5e-3),
            (6.0, false),
            "released after two steps below off"
        );
        assert_eq!(run(&mut c, 9.9e-3), (6.0, false), "released: below on");
        assert_eq!(run(&mut c, -12e-3), (0.0, true));
        c.reset();
        assert!(!c.engaged());
        assert_eq!(run(&mut c, 0.0), (6.0, false));
    }
}
