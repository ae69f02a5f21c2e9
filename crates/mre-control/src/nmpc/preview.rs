//! What the nonlinear MPC's prediction assumes for the ground acceleration over its horizon.
//!
//! The measured ground acceleration `a_g(t_0)` (and the ones before it) is all the controller
//! knows of the future ground motion. The assumptions, for `t ≥ 0` after the measurement:
//! - `hold` (the default): `a_g(t_0 + t) = a_g(t_0)`;
//! - `zero`: `0`;
//! - `decay`: held and decaying to zero with a time constant τ (`preview_tau_s`),
//!   `a_g(t_0)·e^{−t/τ}`, a middle ground for a ground motion whose sign changes every few
//!   tenths of a second;
//! - `slope`: the measured value continued with the measured slope `ȧ` (the backward
//!   difference of the last two measurements over the control period), the slope decaying
//!   with τ: `a_g(t_0) + ȧ·τ·(1 − e^{−t/τ})` (it levels off at `a_g(t_0) + ȧτ`);
//! - `oscillator`: the free response of an oscillator at the ground's dominant angular
//!   frequency `ω` (estimated causally from the spacing of the measured zero crossings,
//!   [`ZeroCrossing`]), decaying with τ, matching the measured value and slope:
//!   `e^{−t/τ}·(a_0 cos ωt + ((ȧ + a_0/τ)/ω) sin ωt)`.
//!
//! The two forecasts keep two numbers of history (the last measurement and the crossing
//! estimate), updated once per control step by [`PreviewModel::observe`]; no allocation.

use mre_model::{c, Real};

/// The ground-acceleration preview of [`crate::nmpc::Nmpc`] (TOML `preview = "hold"`,
/// `"zero"`, `"decay"`, `"slope"` or `"oscillator"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NmpcPreview {
    /// Future ground acceleration zero.
    Zero,
    /// The last measured ground acceleration held over the horizon.
    Hold,
    /// The last measured ground acceleration decaying with the time constant `preview_tau_s`.
    Decay,
    /// The last measured value continued with the measured slope, the slope decaying with
    /// `preview_tau_s`.
    Slope,
    /// A damped oscillation at the causally estimated dominant frequency, decaying with
    /// `preview_tau_s`, from the measured value and slope.
    Oscillator,
}

/// Angular frequency (rad/s) the zero-crossing estimate starts from: 2 Hz, within the
/// 1–3 Hz band where the strong-motion records of DESIGN §9 carry most of their energy.
const OMEGA_START: f64 = 2.0 * core::f64::consts::PI * 2.0;
/// Bounds of the estimated dominant frequency (Hz): a crossing interval outside
/// `1/(2·f_max) … 1/(2·f_min)` is clipped into it.
#[cfg_attr(not(feature = "forecasts"), allow(dead_code))]
const F_MIN_HZ: f64 = 0.2;
#[cfg_attr(not(feature = "forecasts"), allow(dead_code))]
const F_MAX_HZ: f64 = 10.0;
/// Weight of each new half-period in the running estimate (an exponential average over about
/// four crossings).
#[cfg_attr(not(feature = "forecasts"), allow(dead_code))]
const CROSSING_GAIN: f64 = 0.25;

/// Causal estimate of the dominant angular frequency of the ground acceleration from the
/// spacing of its zero crossings: each interval between two sign changes is half a period;
/// the half-period estimate `T_½ ← T_½ + g·(interval − T_½)`, `ω = π / T_½`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroCrossing<T> {
    /// Running half-period estimate (s).
    half_period: T,
    /// Time since the last sign change (s).
    since: T,
    /// Sign of the last nonzero measurement (0 before any).
    sign: i8,
}

impl<T: Real> ZeroCrossing<T> {
    fn new() -> Self {
        Self {
            half_period: c(core::f64::consts::PI / OMEGA_START),
            since: T::zero(),
            sign: 0,
        }
    }

    /// Takes the measurement `ag` (m/s²) a control period `ts` (s) after the previous one.
    #[cfg_attr(not(feature = "forecasts"), allow(dead_code))]
    fn observe(&mut self, ag: T, ts: T) {
        self.since += ts;
        let sign = if ag > T::zero() {
            1
        } else if ag < T::zero() {
            -1
        } else {
            0
        };
        if sign != 0 && sign != self.sign {
            if self.sign != 0 {
                let lo = c::<T>(0.5 / F_MAX_HZ);
                let hi = c::<T>(0.5 / F_MIN_HZ);
                let interval = self.since.max(lo).min(hi);
                self.half_period += (interval - self.half_period) * c(CROSSING_GAIN);
            }
            self.sign = sign;
            self.since = T::zero();
        }
    }

    /// The estimated dominant angular frequency (rad/s).
    pub fn omega(&self) -> T {
        T::pi() / self.half_period
    }
}

/// The preview in the controller's float type: the ground acceleration at every RK4 stage
/// of the prediction, from the measured one (and, for `slope` and `oscillator`, the history
/// [`observe`](Self::observe) keeps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewModel<T> {
    kind: NmpcPreview,
    /// `e^{−(dt/2)/τ}`: the decay over half a prediction substep (1 for hold and zero).
    half_step: T,
    /// Half a prediction substep (s).
    half_dt: T,
    /// The decay time constant τ (s).
    tau: T,
    /// Substeps per control period.
    substeps: usize,
    /// The control period between two measurements (s).
    ts_control: T,
    /// The previous measurement (m/s²), if any, and the measured slope (m/s³).
    last: Option<T>,
    slope: T,
    crossing: ZeroCrossing<T>,
}

impl<T: Real> PreviewModel<T> {
    /// The preview `kind` for a prediction of `substeps` RK4 steps per prediction period `ts`
    /// (s), with the decay time constant `tau_s` (s, > 0; used by `Decay`, `Slope` and
    /// `Oscillator`); measurements `ts` apart (see [`with_control_period`](Self::with_control_period)).
    pub fn new(kind: NmpcPreview, tau_s: f64, ts: f64, substeps: usize) -> Self {
        Self::with_control_period(kind, tau_s, ts, substeps, ts)
    }

    /// As [`new`](Self::new), with `ts_control` (s) between two measurements (the slope's
    /// difference and the zero-crossing clock) when the prediction period `ts` is longer
    /// (move blocking).
    pub fn with_control_period(
        kind: NmpcPreview,
        tau_s: f64,
        ts: f64,
        substeps: usize,
        ts_control: f64,
    ) -> Self {
        let substeps = substeps.max(1);
        let half_dt = 0.5 * ts / substeps as f64;
        let half_step = match kind {
            NmpcPreview::Hold | NmpcPreview::Zero => 1.0,
            _ => nalgebra::ComplexField::exp(-half_dt / tau_s),
        };
        Self {
            kind,
            half_step: c(half_step),
            half_dt: c(half_dt),
            tau: c(tau_s),
            substeps,
            ts_control: c(ts_control),
            last: None,
            slope: T::zero(),
            crossing: ZeroCrossing::new(),
        }
    }

    /// Takes the step's measured ground acceleration `ag` (m/s²), before its prediction:
    /// updates the slope and the zero-crossing estimate (no effect on hold, zero, decay).
    pub fn observe(&mut self, ag: T) {
        if !matches!(self.kind, NmpcPreview::Slope | NmpcPreview::Oscillator) {
            return;
        }
        self.slope = match self.last {
            Some(prev) => (ag - prev) / self.ts_control,
            None => T::zero(),
        };
        self.last = Some(ag);
        #[cfg(feature = "forecasts")]
        if self.kind == NmpcPreview::Oscillator {
            self.crossing.observe(ag, self.ts_control);
        }
    }

    /// Forgets the history (a new run).
    pub fn reset(&mut self) {
        self.last = None;
        self.slope = T::zero();
        self.crossing = ZeroCrossing::new();
    }

    /// The measured slope (m/s³) and the estimated dominant angular frequency (rad/s).
    pub fn history(&self) -> (T, T) {
        (self.slope, self.crossing.omega())
    }

    /// The RK4 triple `[a(t), a(t + dt/2), a(t + dt)]` (m/s²) of substep `s` of period `j`
    /// for the measured ground acceleration `ag` (m/s²) at the horizon's start.
    #[inline]
    pub fn triple(&self, ag: T, j: usize, s: usize) -> [T; 3] {
        // Half-substeps elapsed since the horizon's start.
        let n = 2 * (j * self.substeps + s);
        match self.kind {
            NmpcPreview::Hold => [ag; 3],
            NmpcPreview::Zero => [T::zero(); 3],
            NmpcPreview::Decay => {
                let a0 = ag * self.half_step.powi(n as i32);
                let a1 = a0 * self.half_step;
                [a0, a1, a1 * self.half_step]
            }
            NmpcPreview::Slope => {
                let p0 = self.half_step.powi(n as i32);
                let p1 = p0 * self.half_step;
                let k = self.slope * self.tau;
                let one = T::one();
                [
                    ag + k * (one - p0),
                    ag + k * (one - p1),
                    ag + k * (one - p1 * self.half_step),
                ]
            }
            #[cfg(not(feature = "forecasts"))]
            NmpcPreview::Oscillator => [ag; 3], // refused by the settings check without the feature
            #[cfg(feature = "forecasts")]
            NmpcPreview::Oscillator => {
                let w = self.crossing.omega();
                let b = (self.slope + ag / self.tau) / w;
                core::array::from_fn(|i| {
                    let t = self.half_dt * c::<T>((n + i) as f64);
                    let (sin, cos) = (w * t).sin_cos();
                    self.half_step.powi((n + i) as i32) * (ag * cos + b * sin)
                })
            }
        }
    }
}

/// The RK4 triple of substep `s` of period `j` from a buffer of the preview oracle (`oracle::GroundOracle`,
/// half-substep spacing) with
/// `substeps` per period (`None` past its end).
#[inline]
pub fn known_triple<T: Real>(values: &[T], substeps: usize, j: usize, s: usize) -> Option<[T; 3]> {
    let i = 2 * (j * substeps + s);
    match values.get(i..i + 3) {
        Some(&[a, b, d]) => Some([a, b, d]),
        _ => None,
    }
}
