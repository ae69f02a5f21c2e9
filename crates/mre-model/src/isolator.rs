//! The magnetorheological-elastomer (MRE) mounts of the isolator (DESIGN §2).
//!
//! Strain-stiffening model (spring, viscous damper and cubic stiffening in parallel):
//!
//! ```text
//! F_MRE(x, v, I) = k(I)·x + c(I)·v + α(I)·x³
//! k(I) = k0 + k1·I,  c(I) = σ0 + σ1·I + σ2·I²,  α(I) = α0 + α1·I + α2·I²
//! ```
//!
//! For fixed (x, v) the force is a quadratic in the current, `a0 + a1·I + a2·I²`, so the
//! achievable band and the inverse (current for a wanted force) are closed-form.

use crate::error::{finite, positive, ModelError};
use crate::real::{c, Real};

/// The eight identified parameters, in SI units.
///
/// The article (Section 3) prints them in N/mm, N·s/mm and N/mm³; they are converted once,
/// here: N/mm → ×1e3 N/m, N/mm³ → ×1e9 N/m³. The σ values are read as N·s/m (DESIGN §2:
/// read literally as N·s/mm they give a loss factor near 30, which no elastomer has).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct IsolatorParams<T> {
    /// Stiffness gain per ampere, N/(m·A). Article: 6.44 N/mm.
    pub k1: T,
    /// Stiffness at zero current, N/m. Article: 46.82 N/mm.
    pub k0: T,
    /// Damping, quadratic term, N·s/(m·A²). Article: −0.41.
    pub sigma2: T,
    /// Damping, linear term, N·s/(m·A). Article: 14.
    pub sigma1: T,
    /// Damping at zero current, N·s/m. Article: 100.4.
    pub sigma0: T,
    /// Cubic stiffening, quadratic term, N/(m³·A²). Article: −0.12 N/mm³.
    pub alpha2: T,
    /// Cubic stiffening, linear term, N/(m³·A). Article: −0.09 N/mm³.
    pub alpha1: T,
    /// Cubic stiffening at zero current, N/m³. Article: 1.80 N/mm³.
    pub alpha0: T,
}

impl<T: Real> Default for IsolatorParams<T> {
    /// The article's identified values (Section 3), converted to SI (DESIGN §2 table).
    fn default() -> Self {
        Self {
            k1: c(6.44e3),
            k0: c(46.82e3),
            sigma2: c(-0.41),
            sigma1: c(14.0),
            sigma0: c(100.4),
            alpha2: c(-0.12e9),
            alpha1: c(-0.09e9),
            alpha0: c(1.80e9),
        }
    }
}

/// The parameter names in the order of [`IsolatorParams::to_array`].
pub const PARAM_NAMES: [&str; 8] = [
    "k1", "k0", "sigma2", "sigma1", "sigma0", "alpha2", "alpha1", "alpha0",
];

impl<T: Real> IsolatorParams<T> {
    /// The parameters as an array in the article's order (k1, k0, σ2, σ1, σ0, α2, α1, α0).
    pub fn to_array(&self) -> [T; 8] {
        [
            self.k1,
            self.k0,
            self.sigma2,
            self.sigma1,
            self.sigma0,
            self.alpha2,
            self.alpha1,
            self.alpha0,
        ]
    }

    /// Builds parameters from an array in the order of [`to_array`](Self::to_array).
    pub fn from_array(p: [T; 8]) -> Self {
        Self {
            k1: p[0],
            k0: p[1],
            sigma2: p[2],
            sigma1: p[3],
            sigma0: p[4],
            alpha2: p[5],
            alpha1: p[6],
            alpha0: p[7],
        }
    }

    /// Checks the parameters: all finite, and a positive zero-current stiffness `k0`
    /// (the isolator must re-centre with the coil off).
    pub fn validate(&self) -> Result<(), ModelError> {
        for (i, v) in self.to_array().iter().enumerate() {
            finite(PARAM_NAMES[i], 0, *v)?;
        }
        positive("isolator k0 (N/m)", 0, self.k0)
    }

    /// Linear stiffness `k(I)`, N/m.
    #[inline]
    pub fn stiffness(&self, i: T) -> T {
        self.k0 + self.k1 * i
    }

    /// Viscous damping `c(I)`, N·s/m.
    #[inline]
    pub fn damping(&self, i: T) -> T {
        self.sigma0 + (self.sigma1 + self.sigma2 * i) * i
    }

    /// Cubic stiffening `α(I)`, N/m³.
    #[inline]
    pub fn alpha(&self, i: T) -> T {
        self.alpha0 + (self.alpha1 + self.alpha2 * i) * i
    }

    /// Shear force of the mounts `F_MRE(x, v, I)`, N, for deflection `x` (m), velocity `v` (m/s)
    /// and current `i` (A).
    #[inline]
    pub fn force(&self, x: T, v: T, i: T) -> T {
        self.stiffness(i) * x + self.damping(i) * v + self.alpha(i) * x * x * x
    }

    /// Tangent stiffness `∂F/∂x = k(I) + 3·α(I)·x²`, N/m.
    #[inline]
    pub fn tangent_stiffness(&self, x: T, i: T) -> T {
        self.stiffness(i) + c::<T>(3.0) * self.alpha(i) * x * x
    }

    /// Coefficients `[a0, a1, a2]` of the force as a quadratic in the current at (x, v):
    /// `F = a0 + a1·I + a2·I²`.
    #[inline]
    pub fn current_polynomial(&self, x: T, v: T) -> [T; 3] {
        let x3 = x * x * x;
        [
            self.k0 * x + self.sigma0 * v + self.alpha0 * x3,
            self.k1 * x + self.sigma1 * v + self.alpha1 * x3,
            self.sigma2 * v + self.alpha2 * x3,
        ]
    }

    /// The lower corner of the relative box `p_j ± h·|p_j|` around these parameters: each
    /// moved by `h·|p_j|` in the direction that lowers the tangent stiffness (down for k1, k0,
    /// α0; more negative for α1, α2; the damping terms, which do not enter the clamp, down as
    /// well). `h` is the relative half-width (0.2: ±20 %); `h = 0` gives the parameters
    /// themselves. Why this corner decides the clamp exactly: [`crate::robust_clamp`].
    pub fn lower_corner(&self, h: T) -> Self {
        Self::from_array(self.to_array().map(|v| v - h * v.abs()))
    }

    /// Potential energy stored in the elastic part at deflection `x` and constant current,
    /// `k(I)x²/2 + α(I)x⁴/4`, J.
    pub fn potential(&self, x: T, i: T) -> T {
        let x2 = x * x;
        self.stiffness(i) * x2 * c(0.5) + self.alpha(i) * x2 * x2 * c(0.25)
    }
}

/// Operating limits of the isolator: current range, safety clamp and identification envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct IsolatorLimits<T> {
    /// Largest coil current, A (DESIGN §2: 6 A).
    pub i_max: T,
    /// The safety clamp keeps the tangent stiffness at or above this fraction of `k(0)`
    /// (DESIGN §2: 0.5).
    pub min_stiffness_ratio: T,
    /// Deflection beyond which the model is extrapolated (m); DESIGN §2: 5 mm.
    pub envelope_m: T,
    /// Relative half-width `h` of the parameter box the clamp holds for (every isolator
    /// parameter within `±h·|p|` of its nominal value; 0.2: the `robust` study's ±20 %).
    /// 0 gives the nominal clamp. See [`crate::robust_clamp`].
    pub clamp_uncertainty: T,
    /// Stroke fail-safe: from this |deflection| (m) on, the current is 0 A (0: off).
    pub fail_safe_on_m: T,
    /// The fail-safe releases once |deflection| has stayed below this (m), `0 < off < on`,
    pub fail_safe_off_m: T,
    /// for this many consecutive control steps (≥ 1).
    pub fail_safe_release_steps: u32,
}

impl<T: Real> Default for IsolatorLimits<T> {
    fn default() -> Self {
        Self {
            i_max: c(6.0),
            min_stiffness_ratio: c(0.5),
            envelope_m: c(5e-3),
            clamp_uncertainty: c(DEFAULT_CLAMP_UNCERTAINTY),
            fail_safe_on_m: c(DEFAULT_FAIL_SAFE_ON_M),
            fail_safe_off_m: c(DEFAULT_FAIL_SAFE_OFF_M),
            fail_safe_release_steps: DEFAULT_FAIL_SAFE_RELEASE_STEPS,
        }
    }
}

impl<T: Real> IsolatorLimits<T> {
    /// Checks: `i_max > 0`, `0 ≤ ratio < 1`, `envelope > 0`, all finite.
    pub fn validate(&self) -> Result<(), ModelError> {
        positive("isolator i_max (A)", 0, self.i_max)?;
        positive("isolator envelope (m)", 0, self.envelope_m)?;
        finite("isolator min_stiffness_ratio", 0, self.min_stiffness_ratio)?;
        if self.min_stiffness_ratio < T::zero() || self.min_stiffness_ratio >= T::one() {
            return Err(ModelError::EmptyRange {
                what: "isolator min_stiffness_ratio must lie in [0, 1)",
                lo: 0.0,
                hi: crate::real::to_f64(self.min_stiffness_ratio),
            });
        }
        let h = self.clamp_uncertainty;
        finite("isolator clamp_uncertainty", 0, h)?;
        if h < T::zero() || h >= T::one() {
            return Err(ModelError::EmptyRange {
                what: "isolator clamp_uncertainty (relative half-width) must lie in [0, 1)",
                lo: 0.0,
                hi: crate::real::to_f64(h),
            });
        }
        let (on, off) = (self.fail_safe_on_m, self.fail_safe_off_m);
        finite("isolator fail_safe_on_m", 0, on)?;
        finite("isolator fail_safe_off_m", 0, off)?;
        if on < T::zero() || (on > T::zero() && !(off > T::zero() && off < on)) {
            return Err(ModelError::EmptyRange {
                what: "isolator fail-safe needs 0 < fail_safe_off_m < fail_safe_on_m (or fail_safe_on_m = 0: off)",
                lo: crate::real::to_f64(off),
                hi: crate::real::to_f64(on),
            });
        }
        if self.fail_safe_release_steps == 0 {
            return Err(ModelError::EmptyRange {
                what: "isolator fail_safe_release_steps must be at least 1",
                lo: 1.0,
                hi: 0.0,
            });
        }
        Ok(())
    }
}

/// Default relative half-width of the clamp's parameter box: the `robust` study's ±20 % on
/// every isolator parameter (issue 25).
pub const DEFAULT_CLAMP_UNCERTAINTY: f64 = 0.2;
/// Default fail-safe engage stroke (m); chosen on the tuning records (issue 25).
pub const DEFAULT_FAIL_SAFE_ON_M: f64 = 12e-3;
/// Default fail-safe release stroke (m).
pub const DEFAULT_FAIL_SAFE_OFF_M: f64 = 9e-3;
/// Default number of consecutive control steps below the release stroke before the fail-safe
/// releases (0.5 s at the 5 ms control period).
pub const DEFAULT_FAIL_SAFE_RELEASE_STEPS: u32 = 100;

/// The MRE mounts with their operating limits: force, band, inverse and safety clamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Isolator<T> {
    params: IsolatorParams<T>,
    limits: IsolatorLimits<T>,
    /// The stiffness-lowering corner of the parameter box, which the clamp uses.
    clamp: IsolatorParams<T>,
}

impl<T: Real> Default for Isolator<T> {
    fn default() -> Self {
        let (params, limits) = (IsolatorParams::default(), IsolatorLimits::default());
        Self {
            params,
            limits,
            clamp: params.lower_corner(limits.clamp_uncertainty),
        }
    }
}

impl<T: Real> Isolator<T> {
    /// Builds a validated isolator.
    pub fn new(params: IsolatorParams<T>, limits: IsolatorLimits<T>) -> Result<Self, ModelError> {
        params.validate()?;
        limits.validate()?;
        let clamp = params.lower_corner(limits.clamp_uncertainty);
        clamp.validate()?;
        Ok(Self {
            params,
            limits,
            clamp,
        })
    }

    /// The parameter vector the safety clamp holds for: the stiffness-lowering corner of the
    /// box `limits.clamp_uncertainty` (the nominal parameters when it is 0).
    pub fn clamp_params(&self) -> &IsolatorParams<T> {
        &self.clamp
    }

    /// The model parameters.
    pub fn params(&self) -> &IsolatorParams<T> {
        &self.params
    }

    /// The operating limits.
    pub fn limits(&self) -> &IsolatorLimits<T> {
        &self.limits
    }

    /// Shear force `F_MRE(x, v, I)`, N.
    #[inline]
    pub fn force(&self, x: T, v: T, i: T) -> T {
        self.params.force(x, v, i)
    }

    /// Tangent stiffness at (x, I), N/m.
    #[inline]
    pub fn tangent_stiffness(&self, x: T, i: T) -> T {
        self.params.tangent_stiffness(x, i)
    }

    /// Largest current in `[0, i_max]` that keeps the tangent stiffness at or above
    /// `min_stiffness_ratio · k(0)` at deflection `x` (m) for *every* parameter vector of the
    /// box `limits.clamp_uncertainty` (each side's own k(0)), A. Exact: the condition is
    /// linear in the parameters with non-negative coefficients, so the box's lower corner
    /// decides it ([`crate::robust_clamp`] has the proof); the quadratic in I at that corner
    /// is solved in closed form.
    ///
    /// Returns 0 when even zero current violates the bound, and 0 for a non-finite `x`.
    pub fn safe_current(&self, x: T) -> T {
        if !x.is_finite() {
            return T::zero();
        }
        let p = &self.clamp;
        let three_x2 = c::<T>(3.0) * x * x;
        // g(I) = k(I) + 3x²α(I) − r·k0 = g0 + g1·I + g2·I²; the safe set is {I ≥ 0 : g(I) ≥ 0}.
        let g0 = p.k0 * (T::one() - self.limits.min_stiffness_ratio) + three_x2 * p.alpha0;
        let g1 = p.k1 + three_x2 * p.alpha1;
        let g2 = three_x2 * p.alpha2;
        // Fail closed: a deflection so large that the coefficients overflow (or any NaN)
        // gives 0 A, never the full current.
        if !(g0.is_finite() && g1.is_finite() && g2.is_finite()) || g0 < T::zero() {
            return T::zero();
        }
        let i_max = self.limits.i_max;
        let g = |i: T| g0 + (g1 + g2 * i) * i;
        if g(i_max) >= T::zero() && (g2 <= T::zero() || vertex_outside(g1, g2, i_max)) {
            // g concave (or its minimum outside the range) and non-negative at both ends.
            return i_max;
        }
        // First crossing of zero in (0, i_max].
        match smallest_root_in(g0, g1, g2, T::zero(), i_max) {
            Some(r) if r.is_finite() => r,
            // No crossing: the full current only if g is (finitely) non-negative there.
            None if g(i_max) >= T::zero() => i_max,
            _ => T::zero(),
        }
    }

    /// Whether a deflection (m) lies inside the identification envelope.
    #[inline]
    pub fn in_envelope(&self, x: T) -> bool {
        x.abs() <= self.limits.envelope_m
    }

    /// Clamps a current request into `[0, safe_current(x)]`; a non-finite request gives 0.
    #[inline]
    pub fn clamp_current(&self, x: T, i: T) -> T {
        if !i.is_finite() {
            return T::zero();
        }
        clamp_to_ceiling(i, self.safe_current(x))
    }

    /// As [`clamp_current`](Self::clamp_current) with the safe current `i_safe` (A) already
    /// known, for a caller that needs it for more than the clamp.
    #[inline]
    pub fn clamp_current_to(&self, i: T, i_safe: T) -> T {
        if !i.is_finite() {
            return T::zero();
        }
        clamp_to_ceiling(i, i_safe)
    }

    /// Achievable force band `(F_min, F_max)` (N) over currents `[i_lo, i_hi]` at (x, v).
    pub fn band_over(&self, x: T, v: T, i_lo: T, i_hi: T) -> (T, T) {
        let [a0, a1, a2] = self.params.current_polynomial(x, v);
        let f = |i: T| a0 + (a1 + a2 * i) * i;
        let (mut lo, mut hi) = (f(i_lo), f(i_lo));
        let fh = f(i_hi);
        lo = lo.min(fh);
        hi = hi.max(fh);
        if a2 != T::zero() {
            let iv = -a1 / (c::<T>(2.0) * a2);
            if iv > i_lo && iv < i_hi {
                let fv = f(iv);
                lo = lo.min(fv);
                hi = hi.max(fv);
            }
        }
        (lo, hi)
    }

    /// Achievable force band (N) over the safe currents `[0, safe_current(x)]` at (x, v).
    pub fn band(&self, x: T, v: T) -> (T, T) {
        self.band_over(x, v, T::zero(), self.safe_current(x))
    }

    /// The current in `[i_lo, i_hi]` whose force at (x, v) is nearest the wanted force (A).
    ///
    /// Where several currents give the force exactly, the smallest is returned. Non-finite
    /// inputs give `i_lo`.
    pub fn inverse_over(&self, x: T, v: T, force: T, i_lo: T, i_hi: T) -> T {
        if !(x.is_finite() && v.is_finite() && force.is_finite()) || i_hi < i_lo {
            return i_lo;
        }
        let [a0, a1, a2] = self.params.current_polynomial(x, v);
        if let Some(r) = smallest_root_in(a0 - force, a1, a2, i_lo, i_hi) {
            return r;
        }
        // No exact solution in range: the extreme of the band nearest the wanted force.
        let f = |i: T| a0 + (a1 + a2 * i) * i;
        let mut best = i_lo;
        let mut err = (f(i_lo) - force).abs();
        let e_hi = (f(i_hi) - force).abs();
        if e_hi < err {
            best = i_hi;
            err = e_hi;
        }
        if a2 != T::zero() {
            let iv = -a1 / (c::<T>(2.0) * a2);
            if iv > i_lo && iv < i_hi && (f(iv) - force).abs() < err {
                best = iv;
            }
        }
        best
    }

    /// The analytic inverse over the safe range: current (A) in `[0, safe_current(x)]` whose
    /// MRE force at (x, v) is nearest `force` (N).
    pub fn inverse(&self, x: T, v: T, force: T) -> T {
        self.inverse_over(x, v, force, T::zero(), self.safe_current(x))
    }

    /// The energy rule of the inverses: the lowest current in `[0, current]` (A) whose force
    /// at (x, v) misses the wanted `force` (N) by no more than `max(tol, e)`, where `e` is the
    /// miss of `current` itself. So a lower current is taken only where it does the job as
    /// well, within `tol` (N); the model-predicted force error never grows beyond `tol`.
    ///
    /// A non-finite input or tolerance, `current ≤ 0` or `tol < 0` returns `current` unchanged.
    pub fn lowest_current_within(&self, x: T, v: T, force: T, tol: T, current: T) -> T {
        let finite = x.is_finite() && v.is_finite() && force.is_finite() && current.is_finite();
        if !finite || !tol.is_finite() || tol < T::zero() || current <= T::zero() {
            return current;
        }
        let [a0, a1, a2] = self.params.current_polynomial(x, v);
        let f = |i: T| a0 + (a1 + a2 * i) * i;
        let miss = (f(current) - force).abs();
        if !miss.is_finite() {
            return current;
        }
        let tol = tol.max(miss);
        if (f(T::zero()) - force).abs() <= tol {
            return T::zero();
        }
        // F(0) lies outside [force − tol, force + tol]: the lowest admissible current is the
        // first crossing of one of the two edges.
        let mut best = current;
        for edge in [force - tol, force + tol] {
            if let Some(r) = smallest_root_in(a0 - edge, a1, a2, T::zero(), current) {
                best = best.min(r);
            }
        }
        best
    }
}

/// `i` into `[0, ceiling]`.
#[inline]
fn clamp_to_ceiling<T: Real>(i: T, ceiling: T) -> T {
    i.max(T::zero()).min(ceiling)
}

/// Whether the vertex of `g1·I + g2·I²` lies outside `(0, i_max)`.
fn vertex_outside<T: Real>(g1: T, g2: T, i_max: T) -> bool {
    if g2 == T::zero() {
        return true;
    }
    let iv = -g1 / (c::<T>(2.0) * g2);
    !(iv > T::zero() && iv < i_max)
}

/// Smallest root of `q0 + q1·I + q2·I²` in `[lo, hi]`, computed without cancellation.
#[inline(never)]
fn smallest_root_in<T: Real>(q0: T, q1: T, q2: T, lo: T, hi: T) -> Option<T> {
    let tiny = c::<T>(1e-12);
    let scale = q0.abs().max(q1.abs() * hi.abs().max(T::one()));
    let in_range = |r: T| r.is_finite() && r >= lo && r <= hi;
    if q2.abs() * hi.abs().max(T::one()) * hi.abs().max(T::one()) <= tiny * scale.max(tiny) {
        // Linear (or nearly so).
        if q1 == T::zero() {
            return if q0 == T::zero() { Some(lo) } else { None };
        }
        let r = -q0 / q1;
        return if in_range(r) { Some(r) } else { None };
    }
    let disc = q1 * q1 - c::<T>(4.0) * q2 * q0;
    if disc < T::zero() {
        return None;
    }
    let sq = disc.sqrt();
    // Citardauq form: q = −(q1 + sign(q1)·√disc)/2, roots q/q2 and q0/q.
    let q = if q1 >= T::zero() {
        -(q1 + sq) * c(0.5)
    } else {
        (sq - q1) * c(0.5)
    };
    let r1 = q / q2;
    let r2 = if q != T::zero() { q0 / q } else { r1 };
    let (a, b) = if r1 <= r2 { (r1, r2) } else { (r2, r1) };
    if in_range(a) {
        Some(a)
    } else if in_range(b) {
        Some(b)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The nominal clamp (no parameter box): these tests pin the nominal algebra; the box is
    /// tested in `robust_clamp`.
    fn iso() -> Isolator<f64> {
        let l = IsolatorLimits {
            clamp_uncertainty: 0.0,
            ..Default::default()
        };
        Isolator::new(IsolatorParams::default(), l).unwrap()
    }

    #[test]
    fn article_values_in_si() {
        let p = IsolatorParams::<f64>::default();
        assert_eq!(p.k0, 46_820.0);
        assert_eq!(p.alpha0, 1.8e9);
        // α(I) crosses zero near 3.52 A (DESIGN §2).
        let r = smallest_root_in(p.alpha0, p.alpha1, p.alpha2, 0.0, 6.0).unwrap();
        assert!((r - 3.52).abs() < 0.01, "alpha root {r}");
    }

    #[test]
    fn tangent_stiffness_vanishes_where_design_says() {
        // At 6 A the tangent stiffness reaches zero at |x| ≈ 3.05 mm (DESIGN §2).
        let p = IsolatorParams::<f64>::default();
        let x0 = (p.stiffness(6.0) / (-3.0 * p.alpha(6.0))).sqrt();
        assert!((x0 - 3.05e-3).abs() < 0.01e-3, "{x0}");
        assert!(p.tangent_stiffness(x0, 6.0).abs() < 1e-6 * p.k0);
        // And the force itself at ≈ 5.28 mm.
        let xf = (p.stiffness(6.0) / -p.alpha(6.0)).sqrt();
        assert!((xf - 5.28e-3).abs() < 0.01e-3, "{xf}");
    }

    #[test]
    fn safe_current_full_at_rest_and_binding_at_stroke() {
        let iso = iso();
        assert_eq!(iso.safe_current(0.0), 6.0);
        let x = 4e-3;
        let is = iso.safe_current(x);
        assert!(is > 0.0 && is < 6.0, "{is}");
        let kt = iso.tangent_stiffness(x, is);
        assert!((kt - 0.5 * 46_820.0).abs() < 1e-6 * 46_820.0, "{kt}");
        assert_eq!(iso.safe_current(f64::NAN), 0.0);
    }

    #[test]
    fn safe_current_fails_closed_for_huge_finite_deflections() {
        let iso = iso();
        // Large but representable: the safe current tends to the zero of α(I) (≈ 3.52 A),
        // well below i_max = 6 A.
        for x in [1.0, 1e3, 1e30] {
            let is = iso.safe_current(x);
            assert!(is > 3.0 && is < 4.0, "x = {x}: I_safe = {is}");
        }
        // Where rounding takes over, never more than that, never the full current.
        for x in [1e100, 1e150, -1e150] {
            let is = iso.safe_current(x);
            assert!((0.0..4.0).contains(&is), "x = {x}: I_safe = {is}");
        }
        // 3·x² overflows: the clamp must close (it used to open to i_max).
        for x in [1e155, 1e200, f64::MAX, -f64::MAX] {
            let is = iso.safe_current(x);
            assert_eq!(is, 0.0, "x = {x}: I_safe = {is}");
            assert_eq!(iso.clamp_current(x, 6.0), 0.0, "x = {x}");
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let mut p = IsolatorParams::<f64> {
            k0: -1.0,
            ..Default::default()
        };
        assert!(matches!(
            Isolator::new(p, IsolatorLimits::default()),
            Err(ModelError::NotPositive { .. })
        ));
        p.k0 = f64::NAN;
        assert!(matches!(
            Isolator::new(p, IsolatorLimits::default()),
            Err(ModelError::NotFinite { .. })
        ));
        let l = IsolatorLimits {
            min_stiffness_ratio: 1.5,
            ..Default::default()
        };
        assert!(Isolator::new(IsolatorParams::default(), l).is_err());
    }

    #[test]
    fn lowest_current_at_rest_is_zero() {
        // At rest every current gives (almost) no force: the rule spends nothing.
        let iso = iso();
        assert_eq!(iso.lowest_current_within(1e-6, 0.0, 0.0, 1.0, 2.9), 0.0);
        // A negative tolerance or a non-finite input leaves the current alone.
        assert_eq!(iso.lowest_current_within(1e-3, 0.0, 0.0, -1.0, 2.9), 2.9);
        assert_eq!(iso.lowest_current_within(f64::NAN, 0.0, 0.0, 1.0, 2.9), 2.9);
    }

    proptest! {
        #[test]
        fn lowest_current_is_admissible_and_lowest(
            x in -8e-3f64..8e-3, v in -0.3f64..0.3, i in 0.0f64..6.0,
            df in -50.0f64..50.0, tol in 0.0f64..10.0,
        ) {
            let iso = iso();
            let i = i.min(iso.safe_current(x));
            let want = iso.force(x, v, i) + df;
            let miss = (iso.force(x, v, i) - want).abs();
            let r = iso.lowest_current_within(x, v, want, tol, i);
            let bound = tol.max(miss);
            prop_assert!(r >= 0.0 && r <= i, "r={r} i={i}");
            prop_assert!((iso.force(x, v, r) - want).abs() <= bound + 1e-6 * (1.0 + want.abs()));
            // No current on a fine grid below r meets the bound (with a little slack).
            for k in 0..200 {
                let j = r * k as f64 / 200.0;
                prop_assert!((iso.force(x, v, j) - want).abs() > bound - 1e-6 * (1.0 + want.abs())
                    || r - j < 1e-9, "j={j} r={r}");
            }
        }

        #[test]
        fn inverse_round_trip(x in -5e-3f64..5e-3, v in -0.3f64..0.3, i in 0.0f64..6.0) {
            let iso = iso();
            let i = i.min(iso.safe_current(x));
            let f = iso.force(x, v, i);
            let i2 = iso.inverse(x, v, f);
            let f2 = iso.force(x, v, i2);
            prop_assert!((f2 - f).abs() <= 1e-6 * (1.0 + f.abs()), "f={f} f2={f2} i={i} i2={i2}");
            prop_assert!(i2 >= 0.0 && i2 <= iso.safe_current(x) + 1e-12);
        }

        #[test]
        fn band_contains_sampled_forces(x in -6e-3f64..6e-3, v in -0.5f64..0.5) {
            let iso = iso();
            let (lo, hi) = iso.band(x, v);
            let is = iso.safe_current(x);
            for k in 0..=50 {
                let f = iso.force(x, v, is * k as f64 / 50.0);
                prop_assert!(f >= lo - 1e-9 * (1.0 + lo.abs()) && f <= hi + 1e-9 * (1.0 + hi.abs()));
            }
        }

        #[test]
        fn inverse_outside_band_returns_nearest_end(x in -5e-3f64..5e-3, v in -0.3f64..0.3, d in 1.0f64..1e3) {
            let iso = iso();
            let (lo, hi) = iso.band(x, v);
            let i_hi = iso.inverse(x, v, hi + d);
            prop_assert!((iso.force(x, v, i_hi) - hi).abs() <= 1e-6 * (1.0 + hi.abs()));
            let i_lo = iso.inverse(x, v, lo - d);
            prop_assert!((iso.force(x, v, i_lo) - lo).abs() <= 1e-6 * (1.0 + lo.abs()));
        }

        #[test]
        fn safe_current_keeps_stiffness(x in -20e-3f64..20e-3) {
            let iso = iso();
            let is = iso.safe_current(x);
            prop_assert!((0.0..=6.0).contains(&is));
            if is > 0.0 {
                // Every current up to the clamp keeps the bound.
                for k in 0..=20 {
                    let i = is * k as f64 / 20.0;
                    prop_assert!(iso.tangent_stiffness(x, i) >= 0.5 * 46_820.0 * (1.0 - 1e-9));
                }
            }
            if is < 6.0 && is > 0.0 {
                // Just above the clamp the bound is broken.
                prop_assert!(iso.tangent_stiffness(x, (is + 1e-3).min(6.0)) < 0.5 * 46_820.0);
            }
        }
    }
}
