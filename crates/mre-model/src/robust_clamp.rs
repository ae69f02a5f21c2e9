//! The safety clamp under parameter uncertainty, and the stroke fail-safe (DESIGN §2, §10;
//! `docs/safety-clamp.md`).
//!
//! # The uncertainty set
//!
//! The device's parameters `p = (k1, k0, σ2, σ1, σ0, α2, α1, α0)` are known only to lie in a
//! box `B = Π_j [lo_j, hi_j]`. The configuration states it as one relative half-width `h`
//! (`limits.clamp_uncertainty`, default 0.2: the `robust` study's ±20 % on every isolator
//! parameter, which multiplies each parameter by its own factor in `[1 − h, 1 + h]`), so
//! `[lo_j, hi_j] = [p_j − h·|p_j|, p_j + h·|p_j|]` around the nominal `p`.
//!
//! # The condition, and why one vertex decides it exactly
//!
//! The clamp admits a current `I ∈ [0, i_max]` at the measured deflection `x` only if
//!
//! ```text
//! S(p; x, I) = k(I) + 3·α(I)·x²  ≥  r·k0(p)      for every p in B,
//! ```
//!
//! with `r` = `limits.min_stiffness_ratio`. The right-hand side is the *device's own*
//! zero-current stiffness `k0(p)`, not the nominal one: the margin says "the mount keeps at
//! least the fraction r of the stiffness it has with the coil off", which is what the nominal
//! clamp meant. With the nominal `k0` instead, a box wider than `1 − r` would make even 0 A at
//! rest inadmissible (a clamp with no admissible current); with the device's `k0` the current
//! 0 A at rest is admissible for every `h < 1`, and the guarantee that matters downstream,
//! `S ≥ r·k0(p) ≥ r·(1 − h)·k0_nominal > 0`, still holds. At `p` = nominal the condition is
//! the nominal clamp's (the nominal vector lies in `B`).
//!
//! Write `G(p) = S(p; x, I) − r·k0(p)`. For fixed `(x, I)` it is *linear* in `p`:
//!
//! ```text
//! G(p) = (1 − r)·k0 + I·k1 + 3x²·α0 + 3x²·I·α1 + 3x²·I²·α2     (σ0, σ1, σ2 do not enter)
//! ```
//!
//! Every coefficient is ≥ 0 because `I ≥ 0` and `r < 1`. The minimum of a linear function
//! with non-negative coefficients over a box is attained at the box's lower corner
//! `p_lo = (lo_j)_j`: for any `p ∈ B`, `G(p) − G(p_lo) = Σ_j c_j·(p_j − lo_j) ≥ 0`. That
//! corner does not depend on `(x, I)`. Hence, exactly (no sampling, no bound):
//!
//! ```text
//! G(p) ≥ 0 for every p in B   ⇔   G(p_lo) ≥ 0,
//! ```
//!
//! necessary because `p_lo ∈ B`, sufficient because it is the minimum. With the relative box
//! the corner is `k0, k1, α0` lowered by `h` (positive) and `α1, α2` raised in magnitude by
//! `h` (negative): `lo_j = p_j − h·|p_j|` ([`IsolatorParams::lower_corner`]; this module
//! depends on [`crate::isolator`], not the other way round).
//!
//! # The safe current in closed form
//!
//! At the corner, `G(p_lo)` is a quadratic in `I`, `g0 + g1·I + g2·I²` with
//! `g0 = (1 − r)·k0_lo + 3x²·α0_lo`, `g1 = k1_lo + 3x²·α1_lo`, `g2 = 3x²·α2_lo`. The safe
//! current is the largest `I*` such that every current in `[0, I*]` keeps `g ≥ 0`: `i_max` if
//! `g` stays non-negative up to `i_max`, else its smallest root in `(0, i_max]`, computed in
//! the cancellation-free form ([`Isolator::safe_current`](crate::Isolator::safe_current)). For
//! this device `g0 > 0` and `g2 ≤ 0` (α0 > 0, α2 < 0), so `g` is concave with `g(0) > 0` and the
//! admissible set is exactly the interval `[0, I*]`: "largest admissible" and "first crossing"
//! coincide. The robust clamp costs on the MCU what the nominal one costs: the corner is
//! computed once at set-up, the per-step arithmetic is the same.
//!
//! # The stroke fail-safe
//!
//! Beyond some stroke the clamp's margin stops being the worry: the model is extrapolated
//! (the identification envelope is 5 mm) and, at the corner, current only lowers the
//! hardening (`∂S/∂I = k1_lo + 3x²·(α1_lo + 2α2_lo·I) < 0` for `|x| > 4.0 mm` at ±20 %). The
//! worst-case hardening `α_lo(I) = α0_lo + α1_lo·I + α2_lo·I²` is largest at `I = 0`
//! (α1, α2 < 0), and so is the worst-case tangent stiffness at large stroke. [`StrokeFailSafe`]
//! forces 0 A once `|x| ≥ x_on` and keeps it until `|x| < x_off < x_on` has held for
//! `release_steps` consecutive control steps (hysteresis in stroke and in time: an oscillation
//! passes through x = 0 twice a cycle, so a stroke threshold alone would release it every
//! half cycle and let a law that pumps the mount at high frequency pump it again).

use crate::isolator::{IsolatorLimits, IsolatorParams};
use crate::real::Real;

/// The lower corner of the relative box `p_j ± h·|p_j|` around `p`
/// ([`IsolatorParams::lower_corner`]).
pub fn worst_vertex<T: Real>(p: &IsolatorParams<T>, h: T) -> IsolatorParams<T> {
    p.lower_corner(h)
}

/// The stroke fail-safe: 0 A from `|x| ≥ on` (m) until `|x| < off` (m), `0 < off < on`, has
/// held for `release_steps` consecutive steps.
///
/// `on = 0` switches it off. A non-finite deflection engages it (fail closed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeFailSafe<T> {
    on: T,
    off: T,
    release_steps: u32,
    engaged: bool,
    /// Consecutive engaged steps with `|x| < off`.
    below: u32,
}

impl<T: Real> StrokeFailSafe<T> {
    /// A fail-safe engaging at `|x| ≥ on` and releasing below `off` (m); not engaged. The
    /// thresholds are taken as validated by
    /// [`IsolatorLimits::validate`](crate::IsolatorLimits::validate).
    pub fn new(on: T, off: T, release_steps: u32) -> Self {
        Self {
            on,
            off,
            release_steps,
            engaged: false,
            below: 0,
        }
    }

    /// The fail-safe the isolator limits configure (`fail_safe_on_m`, `fail_safe_off_m`,
    /// `fail_safe_release_steps`), not engaged.
    pub fn from_limits(l: &IsolatorLimits<T>) -> Self {
        Self::new(
            l.fail_safe_on_m,
            l.fail_safe_off_m,
            l.fail_safe_release_steps,
        )
    }

    /// Whether the fail-safe is configured at all (`on > 0`).
    pub fn enabled(&self) -> bool {
        self.on > T::zero()
    }

    /// Whether it is engaged now.
    pub fn engaged(&self) -> bool {
        self.engaged
    }

    /// Updates the state with the measured deflection `x` (m) and returns whether the current
    /// must be 0 A this step.
    #[inline]
    pub fn update(&mut self, x: T) -> bool {
        if !self.enabled() {
            return false;
        }
        let a = x.abs();
        if !a.is_finite() || a >= self.on {
            self.engaged = true;
            self.below = 0;
        } else if self.engaged {
            if a < self.off {
                self.below = self.below.saturating_add(1);
                if self.below >= self.release_steps.max(1) {
                    self.engaged = false;
                    self.below = 0;
                }
            } else {
                self.below = 0;
            }
        }
        self.engaged
    }

    /// Forgets the state (not engaged).
    pub fn reset(&mut self) {
        self.engaged = false;
        self.below = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Isolator, IsolatorLimits};
    use proptest::prelude::*;

    const R: f64 = 0.5;
    const H: f64 = 0.2;

    fn robust() -> Isolator<f64> {
        Isolator::new(
            IsolatorParams::default(),
            IsolatorLimits {
                clamp_uncertainty: H,
                min_stiffness_ratio: R,
                ..Default::default()
            },
        )
        .unwrap()
    }

    /// A parameter vector of the box from 8 numbers in [0, 1] (0: lower end, 1: upper end).
    fn in_box(u: [f64; 8]) -> IsolatorParams<f64> {
        let p = IsolatorParams::<f64>::default().to_array();
        IsolatorParams::from_array(core::array::from_fn(|j| {
            let (lo, hi) = (p[j] - H * p[j].abs(), p[j] + H * p[j].abs());
            lo + u[j] * (hi - lo)
        }))
    }

    #[test]
    fn the_corner_is_the_stiffness_lowering_one() {
        let p = IsolatorParams::<f64>::default();
        let w = worst_vertex(&p, 0.2);
        assert!((w.k0 - 0.8 * p.k0).abs() < 1e-9);
        assert!((w.k1 - 0.8 * p.k1).abs() < 1e-9);
        assert!((w.alpha0 - 0.8 * p.alpha0).abs() < 1.0);
        assert!((w.alpha1 - 1.2 * p.alpha1).abs() < 1.0);
        assert!((w.alpha2 - 1.2 * p.alpha2).abs() < 1.0);
        assert_eq!(worst_vertex(&p, 0.0), p);
    }

    #[test]
    fn every_corner_is_no_softer_than_the_chosen_one() {
        // Enumerate the 2^5 corners of the parameters that enter the clamp (the σ terms do
        // not): none has a smaller G than the lower corner, at any (x, I) on a grid.
        let lo = in_box([0.0; 8]);
        let g = |p: &IsolatorParams<f64>, x: f64, i: f64| p.tangent_stiffness(x, i) - R * p.k0;
        for mask in 0u32..256 {
            let u = core::array::from_fn(|j| f64::from((mask >> j) & 1));
            let p = in_box(u);
            for xi in 0..=40 {
                let x = xi as f64 * 0.5e-3;
                for ii in 0..=24 {
                    let i = ii as f64 * 0.25;
                    assert!(g(&p, x, i) >= g(&lo, x, i) - 1e-6 * p.k0, "mask {mask}");
                }
            }
        }
    }

    #[test]
    fn robust_clamp_is_exact_at_the_corner() {
        // Where it binds, the corner's G is zero (so no larger current is admissible).
        let iso = robust();
        let lo = in_box([0.0; 8]);
        for x in [3e-3, 5e-3, 10e-3, 30e-3] {
            let is = iso.safe_current(x);
            assert!(is > 0.0 && is < 6.0, "x={x} is={is}");
            let g = lo.tangent_stiffness(x, is) - R * lo.k0;
            assert!(g.abs() < 1e-6 * lo.k0, "x={x}: G={g}");
        }
        // Lower than the nominal clamp wherever the nominal one binds.
        let nominal = Isolator::<f64>::new(
            IsolatorParams::default(),
            IsolatorLimits {
                clamp_uncertainty: 0.0,
                ..Default::default()
            },
        )
        .unwrap();
        for x in [4e-3, 8e-3, 20e-3] {
            assert!(iso.safe_current(x) < nominal.safe_current(x));
        }
    }

    #[test]
    fn fail_safe_engages_and_releases_with_hysteresis() {
        let mut f = StrokeFailSafe::new(10e-3, 7e-3, 3);
        assert!(!f.update(9.9e-3));
        assert!(f.update(-10e-3), "engages at |x| = on");
        // Between off and on it stays engaged, whichever way the stroke moves.
        for x in [9e-3, 7.5e-3, -8e-3, 7e-3] {
            assert!(f.update(x), "x={x}");
        }
        // Below off it releases only after 3 steps in a row: an excursion resets the count.
        assert!(
            f.update(6.99e-3) && f.update(-1e-3),
            "2 steps below off: still engaged"
        );
        assert!(f.update(7.5e-3), "back above off");
        assert!(f.update(0.0) && f.update(1e-3));
        assert!(!f.update(-6.99e-3), "releases on the third step below off");
        // Between off and on, released, it stays released.
        for x in [8e-3, -9.9e-3, 7e-3] {
            assert!(!f.update(x), "x={x}");
        }
        assert!(
            f.update(f64::NAN),
            "fails closed on a non-finite deflection"
        );
        f.reset();
        assert!(!f.engaged());
        let mut off = StrokeFailSafe::new(0.0, 0.0, 1);
        assert!(!off.update(1.0) && !off.enabled());
    }

    proptest! {
        #[test]
        fn admitted_currents_keep_the_margin_for_every_parameter_vector(
            u in proptest::array::uniform8(0.0f64..=1.0),
            corner in 0u32..256, use_corner in proptest::bool::ANY,
            x in -40e-3f64..40e-3, frac in 0.0f64..=1.0,
        ) {
            // A random vector of the box, or one of its 256 corners.
            let u = if use_corner {
                core::array::from_fn(|j| f64::from((corner >> j) & 1))
            } else {
                u
            };
            let p = in_box(u);
            let iso = robust();
            let i = frac * iso.safe_current(x);
            prop_assert!((0.0..=6.0).contains(&i));
            prop_assert!(
                p.tangent_stiffness(x, i) >= R * p.k0 * (1.0 - 1e-9),
                "x={x} I={i}: S={} < r·k0={}", p.tangent_stiffness(x, i), R * p.k0
            );
        }
    }

    #[test]
    fn every_corner_keeps_the_margin_on_a_grid() {
        // The 256 corners of the box, explicitly, at admitted (x, I) on a grid.
        let iso = robust();
        for mask in 0u32..256 {
            let p = in_box(core::array::from_fn(|j| f64::from((mask >> j) & 1)));
            for xi in -60..=60 {
                let x = xi as f64 * 0.5e-3;
                let is = iso.safe_current(x);
                for k in 0..=10 {
                    let i = is * k as f64 / 10.0;
                    assert!(p.tangent_stiffness(x, i) >= R * p.k0 * (1.0 - 1e-9));
                }
            }
        }
    }
}
