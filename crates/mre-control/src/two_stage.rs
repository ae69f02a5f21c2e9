//! The two-stage structure of the article (Section 4): a primary law gives the desired isolator
//! force, an inverse model turns it into a current, the safety clamp bounds it.
//!
//! After the clamp the energy rule ([`mre_model::Isolator::lowest_current_within`]) lowers the current to
//! the lowest one that makes the wanted force as well, within a tolerance; and every step is
//! classified the same way whatever the inverse (saturated low or high, handed off, not
//! finite), so the counters of `mpc-nn` and `mpc-analytic` compare.

use mre_model::{c, Btu, Real};

use crate::controller::{Command, Controller, Diagnostics, Measurement};
use crate::inverse::InverseModel;

/// A primary control law: measurement → desired whole isolator force (N, MRE + rolling).
pub trait PrimaryLaw<T: Real, const N: usize> {
    /// Desired isolator force (N) and the step's diagnostics (solver status, fallback, …).
    /// Called only with finite measurements. Allocation-free, never panics.
    fn desired_force(&mut self, m: &Measurement<T, N>) -> (T, Diagnostics);

    /// As [`desired_force`](Self::desired_force) with the safe current `i_safe` (A) at the
    /// measured deflection `m.state.x[0]` already known: a two-stage controller computes it
    /// once per step and hands it here (the MPC's first-move band needs it). Default: ignored.
    #[inline]
    fn desired_force_within(&mut self, m: &Measurement<T, N>, i_safe: T) -> (T, Diagnostics) {
        let _ = i_safe;
        self.desired_force(m)
    }

    /// Tells the law what force the isolator actually produced in the last period (N),
    /// e.g. to shift a plan. Default: ignored.
    fn observe_applied(&mut self, _force: T) {}

    /// Forgets the past.
    fn reset(&mut self);
}

/// Default force tolerance of `mpc-nn` and `mpc-analytic` for the energy rule and the
/// saturation test (N): a lower current
/// is used when it misses the wanted force by no more than this (or than the chosen current
/// does). 1 N is under a quarter of the analytic inverse's in-loop force error (4.5 N RMS on
/// El Centro ×1.0, issue 12) and 0.2 % of the isolator's ±500 N range.
pub const DEFAULT_FORCE_TOLERANCE_N: f64 = 1.0;

/// Default stroke guard of `mpc-nn` and `mpc-analytic` (m; 0: off): the cap starts at 8 mm and
/// reaches 0 A at 16 mm. Chosen by `mre-sim tune mpc-nn` on the tuning records (README
/// "Tuning": same median J2 ratio as 0 and 10 mm at the chosen MPC weights, lowest worst case);
/// with band `first` and no guard `mpc-nn` diverged on corralitos-000 at 0.3 g.
pub const DEFAULT_STROKE_GUARD_M: f64 = 0.008;

/// Primary law + inverse model + safety clamp, as one [`Controller`].
#[derive(Debug, Clone)]
pub struct TwoStage<P, I, T> {
    name: &'static str,
    /// The primary law.
    pub primary: P,
    /// The secondary stage.
    pub inverse: I,
    btu: Btu<T>,
    tol: T,
    stroke_guard: T,
    floor_stroke: T,
    floor_share: T,
}

impl<P, I, T: Real> TwoStage<P, I, T> {
    /// Joins a primary law and an inverse model; the inverse's isolator model
    /// ([`InverseModel::isolator`], the one copy the two stages share) gives the safety clamp
    /// and the produced-force estimate, `btu` the rolling resistance subtracted before
    /// inversion.
    /// The energy rule and the stroke guard are off (the literature's two-stage structure);
    /// `mpc-nn` and `mpc-analytic` turn them on ([`Self::with_force_tolerance`]).
    #[inline]
    pub fn new(name: &'static str, primary: P, inverse: I, btu: Btu<T>) -> Self {
        Self {
            name,
            primary,
            inverse,
            btu,
            tol: T::zero(),
            stroke_guard: c::<T>(f64::INFINITY),
            floor_stroke: c::<T>(f64::INFINITY),
            floor_share: T::zero(),
        }
    }

    /// The same controller with a current floor before hardening: once |x| exceeds `stroke`
    /// (m), the current is never below `share·I_safe(x)` (`share` in 0..=1). The device's
    /// cubic term α(I) is largest at 0 A and vanishes near 3.5 A (DESIGN §2), so a low current
    /// at a large stroke makes a force far beyond what the primary law's linear model
    /// planned (DESIGN §13, El Centro ×1.0 at 2.58 s); the floor keeps the device near the
    /// current where its force is close to linear. It acts after the stroke guard and the
    /// energy rule (it wins over both) and below the safety clamp (never above `I_safe`).
    /// Infinite, negative or NaN `stroke`, or `share` ≤ 0 or NaN: off (the default).
    #[inline]
    pub fn with_current_floor(mut self, stroke: T, share: T) -> Self {
        if stroke.is_finite() && stroke >= T::zero() && share > T::zero() {
            self.floor_stroke = stroke;
            self.floor_share = share.min(T::one());
        } else {
            self.floor_stroke = c::<T>(f64::INFINITY);
            self.floor_share = T::zero();
        }
        self
    }

    /// The same controller with a stroke guard starting at `stroke` (m): while the stroke grows
    /// (x·v > 0) beyond it, the current is capped at `s·I_safe(x)` with `s` falling linearly
    /// from 1 at `stroke` to 0 at twice `stroke`, so the mounts keep more of their 0-A cubic
    /// stiffening the further out they go (DESIGN §2: α(I) vanishes near 3.5 A). The primary
    /// laws' linear models know nothing of that stiffening and may otherwise hold a softening
    /// current there; a graded cap avoids the force jump of switching to 0 A at once.
    /// Infinite, zero, negative or NaN: off (the default).
    #[inline]
    pub fn with_stroke_guard(mut self, stroke: T) -> Self {
        self.stroke_guard = if stroke.is_finite() && stroke > T::zero() {
            stroke
        } else {
            c::<T>(f64::INFINITY)
        };
        self
    }

    /// The same controller with another force tolerance (N) for the energy rule and the
    /// saturation test; 0 turns the energy rule off (the inverse's current is used as is).
    /// A negative or non-finite value is taken as 0.
    #[inline]
    pub fn with_force_tolerance(mut self, tol: T) -> Self {
        self.tol = if tol.is_finite() && tol > T::zero() {
            tol
        } else {
            T::zero()
        };
        self
    }

    /// The force tolerance (N) of the energy rule and the saturation test.
    pub fn force_tolerance(&self) -> T {
        self.tol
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
        let (x, v) = (m.state.x[0], m.state.v[0]);
        // The safe current, once per step: the primary law's band, the inverse, the clamp, the
        // stroke guard and the saturation test all need it at the measured deflection.
        let i_safe = self.inverse.isolator().safe_current(x);
        let (u, mut diag) = self.primary.desired_force_within(m, i_safe);
        let wanted_mre = u - self.btu.force(v);
        let out = self.inverse.current_within(x, v, wanted_mre, i_safe);
        let iso = self.inverse.isolator();
        let safe = iso.clamp_current_to(out.current, i_safe);
        let mut clamped = safe;
        let g = self.stroke_guard;
        if x.abs() > g && x * v > T::zero() {
            let s = ((g + g - x.abs()) / g).max(T::zero()).min(T::one());
            let cap = s * i_safe;
            if clamped > cap {
                clamped = cap;
                diag.stroke_guard = true;
            }
        }
        let mut current = if self.tol > T::zero() {
            iso.lowest_current_within(x, v, wanted_mre, self.tol, clamped)
        } else {
            clamped
        };
        if x.abs() > self.floor_stroke {
            let floor = self.floor_share * i_safe;
            // Not a diagnostics flag of its own (the counters schema is shared); the current
            // time series shows it.
            current = current.max(floor);
        }
        diag.inverse_out_of_range = out.out_of_range;
        diag.inverse_handed_off = out.handed_off;
        diag.inverse_not_finite = out.non_finite;
        // The safety clamp only; a stroke-guard cap is counted as `stroke_guard`.
        diag.clamped = out.clamped || safe < out.current;
        diag.current_lowered = current < clamped;
        // Saturation, judged on the wanted force alone (so every inverse is judged alike): it
        // lies beyond the band the device can make at (x, v) by more than the tolerance.
        let (f_lo, f_hi) = iso.band_over(x, v, T::zero(), i_safe);
        let tol = self.tol.max(c(1e-9));
        diag.saturated_low = wanted_mre < f_lo - tol;
        diag.saturated_high = wanted_mre > f_hi + tol;
        let produced = iso.force(x, v, current) + self.btu.force(v);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::inverse::{AnalyticInverse, InverseOutput};
    use mre_model::{Isolator, State};

    /// A primary law asking for a fixed whole-isolator force.
    struct Constant(f64);
    impl PrimaryLaw<f64, 1> for Constant {
        fn desired_force(&mut self, _: &Measurement<f64, 1>) -> (f64, Diagnostics) {
            (self.0, Diagnostics::default())
        }
        fn reset(&mut self) {}
    }

    /// An inverse that always answers the same current, like a network at zero force.
    struct Fixed(f64, Isolator<f64>);
    impl InverseModel<f64> for Fixed {
        fn current_within(&mut self, _: f64, _: f64, _: f64, _: f64) -> InverseOutput<f64> {
            InverseOutput::plain(self.0)
        }
        fn isolator(&self) -> &Isolator<f64> {
            &self.1
        }
        fn reset(&mut self) {}
    }

    fn at(x: f64, v: f64) -> Measurement<f64, 1> {
        let mut state = State::<f64, 1>::rest();
        state.x[0] = x;
        state.v[0] = v;
        Measurement {
            t: 0.0,
            state,
            ag: 0.0,
        }
    }

    fn parts() -> (Isolator<f64>, Btu<f64>) {
        (Isolator::default(), Btu::for_mass(90.0).unwrap())
    }

    #[test]
    fn the_energy_rule_drops_an_idle_current_to_zero() {
        let (iso, btu) = parts();
        // At rest an inverse answering 2.9 A makes no force anyone asked for: 0 A does as well.
        let mut c = TwoStage::new("t", Constant(0.0), Fixed(2.9, iso), btu)
            .with_force_tolerance(DEFAULT_FORCE_TOLERANCE_N);
        let cmd = Controller::<f64, 1>::step(&mut c, &at(0.0, 0.0));
        assert_eq!(cmd.current, 0.0);
        assert!(cmd.diag.current_lowered && !cmd.diag.saturated_low);
        // With the rule off the inverse's current is used.
        let mut c = c.with_force_tolerance(0.0);
        assert_eq!(
            Controller::<f64, 1>::step(&mut c, &at(0.0, 0.0)).current,
            2.9
        );
    }

    #[test]
    fn the_energy_rule_keeps_a_current_that_is_needed() {
        let (iso, btu) = parts();
        let (x, v) = (3e-3, 0.05);
        let want = iso.force(x, v, 4.0) + btu.force(v);
        let mut c = TwoStage::new("t", Constant(want), AnalyticInverse::new(iso), btu)
            .with_force_tolerance(DEFAULT_FORCE_TOLERANCE_N);
        let cmd = Controller::<f64, 1>::step(&mut c, &at(x, v));
        let produced = iso.force(x, v, cmd.current) + btu.force(v);
        assert!((produced - want).abs() <= DEFAULT_FORCE_TOLERANCE_N + 1e-9);
        // 0 A would miss by far more than the tolerance, so a current is kept.
        assert!((iso.force(x, v, 0.0) + btu.force(v) - want).abs() > 10.0);
        assert!(cmd.current > 0.5, "{}", cmd.current);
        assert!(!cmd.diag.saturated_low && !cmd.diag.saturated_high);
    }

    #[test]
    fn both_inverses_flag_saturation_the_same_way() {
        let (iso, btu) = parts();
        let (x, v) = (2e-3, 0.1);
        let (lo, hi) = iso.band(x, v);
        for (want, low, high) in [(hi + 200.0, false, true), (lo - 200.0, true, false)] {
            let f = want + btu.force(v);
            let mut a = TwoStage::new("a", Constant(f), AnalyticInverse::new(iso), btu);
            let ca = Controller::<f64, 1>::step(&mut a, &at(x, v));
            // A "network" answering the current the analytic inverse gives is flagged alike.
            let mut n = TwoStage::new("n", Constant(f), Fixed(ca.current, iso), btu);
            let cn = Controller::<f64, 1>::step(&mut n, &at(x, v));
            for d in [ca.diag, cn.diag] {
                assert_eq!(
                    (d.saturated_low, d.saturated_high),
                    (low, high),
                    "want {want}"
                );
            }
        }
    }

    #[test]
    fn the_stroke_guard_caps_the_current_of_a_growing_stroke_only() {
        let (iso, btu) = parts();
        let g = DEFAULT_STROKE_GUARD_M;
        // A law wanting the softest force: the analytic inverse then asks for a high current.
        let soft = |x: f64| Constant(-1e4 * x.signum());
        let mk = |x: f64| {
            TwoStage::new("t", soft(x), AnalyticInverse::new(iso), btu).with_stroke_guard(g)
        };
        let free = |x: f64, v: f64| {
            let mut c = TwoStage::new("t", soft(x), AnalyticInverse::new(iso), btu);
            Controller::<f64, 1>::step(&mut c, &at(x, v)).current
        };
        // Moving outward at 1.5 g: at most half the safe current; at 2 g and beyond: 0 A.
        for (x, v, share) in [
            (1.5 * g, 0.2, 0.5),
            (-1.5 * g, -0.2, 0.5),
            (2.2 * g, 0.1, 0.0),
        ] {
            assert!(free(x, v) > share * iso.safe_current(x) + 1e-9, "x={x}");
            let cmd = Controller::<f64, 1>::step(&mut mk(x), &at(x, v));
            assert!(cmd.diag.stroke_guard, "x={x}");
            // The guard's cap is not the safety clamp's: counted apart.
            assert!(!cmd.diag.clamped, "x={x}");
            assert!(
                (cmd.current - share * iso.safe_current(x)).abs() < 1e-9,
                "x={x}"
            );
        }
        // Moving back, or inside the guard: the inverse's current stands.
        for (x, v) in [(1.5 * g, -0.2), (0.8 * g, 0.2)] {
            let cmd = Controller::<f64, 1>::step(&mut mk(x), &at(x, v));
            assert!(!cmd.diag.stroke_guard);
            assert_eq!(cmd.current, free(x, v));
        }
    }

    #[test]
    fn the_current_floor_holds_the_safe_current_beyond_its_stroke_only() {
        let (iso, btu) = parts();
        let x0 = 5e-3;
        // An idle law: without the floor the energy rule drops the current to 0 A.
        let mk = |share: f64| {
            TwoStage::new("t", Constant(0.0), Fixed(0.0, iso), btu)
                .with_force_tolerance(DEFAULT_FORCE_TOLERANCE_N)
                .with_stroke_guard(DEFAULT_STROKE_GUARD_M)
                .with_current_floor(x0, share)
        };
        for (x, v) in [
            (6e-3, -0.1),
            (-7e-3, 0.1),
            (1.5 * DEFAULT_STROKE_GUARD_M, 0.2),
        ] {
            for share in [0.5, 1.0] {
                let cmd = Controller::<f64, 1>::step(&mut mk(share), &at(x, v));
                // At least share·I_safe(x), never above I_safe(x); over the stroke guard's cap.
                let want = share * iso.safe_current(x);
                assert!((cmd.current - want).abs() < 1e-12, "x={x} share={share}");
            }
        }
        // Inside the stroke, or with the floor off (share 0, NaN stroke): the 0 A stands.
        for c in [mk(1.0), mk(0.0), mk(1.0).with_current_floor(f64::NAN, 1.0)] {
            let mut c = c;
            let at_x = if c.floor_share > 0.0 { 4e-3 } else { 6e-3 };
            assert_eq!(
                Controller::<f64, 1>::step(&mut c, &at(at_x, 0.1)).current,
                0.0
            );
        }
        // A share above 1 is taken as 1 (the floor never passes the safety clamp).
        let cmd = Controller::<f64, 1>::step(&mut mk(3.0), &at(6e-3, 0.0));
        assert!((cmd.current - iso.safe_current(6e-3)).abs() < 1e-12);
    }
}
