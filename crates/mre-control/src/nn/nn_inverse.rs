//! The network as the secondary stage: wanted MRE force → coil current (DESIGN §5.2).
//!
//! It assembles the network's inputs from what the controller measures, keeping the deflection
//! of the previous call itself (one call per control period Ts), guards them against the range
//! seen in training, and clamps the current into `[0, I_safe(x)]` with the isolator model.

use mre_model::{c, Isolator, Real};

use super::mlp::{Mlp, MlpParams};
use super::NnError;
use crate::inverse::{InverseModel, InverseOutput};

/// Number of network inputs: x(t) (m), x(t − Ts) (m), v(t) (m/s), wanted MRE force F(t) (N).
pub const NN_INPUTS: usize = 4;

/// What the network inverse does with a step whose inputs left the training range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(rename_all = "kebab-case"))]
pub enum NnGuard {
    /// Clamp each input into its training range and ask the network anyway.
    Clamp,
    /// Hand the step to the analytic inverse of the isolator model (DESIGN §2). Default:
    /// chosen on the tuning records (issue 12; README "Network guard").
    #[default]
    Analytic,
}

/// Counts of how the guarded steps went since construction or [`NnInverse::reset_stats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GuardStats {
    /// Calls of [`InverseModel::current`].
    pub steps: u64,
    /// Steps with an input outside the training range (clamped into it) or not finite.
    pub out_of_range: u64,
    /// Steps where the safety clamp lowered the network's current.
    pub clamped: u64,
    /// Steps handed to the analytic inverse by the guard ([`NnGuard::Analytic`]).
    pub handed_off: u64,
    /// Steps whose network output was not finite (0 A given).
    pub non_finite: u64,
}

/// The network inverse model: a `4-H-1` [`Mlp`] (H = 50 in the article), its training range
/// and the isolator whose safety clamp bounds the current.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NnInverse<T, const H: usize = 50> {
    net: Mlp<T, NN_INPUTS, H>,
    range_min: [T; NN_INPUTS],
    range_max: [T; NN_INPUTS],
    isolator: Isolator<T>,
    guard: NnGuard,
    x_prev: Option<T>,
    stats: GuardStats,
}

impl<T: Real, const H: usize> NnInverse<T, H> {
    /// Builds the inverse from `f64` parameters, the per-input range seen in training
    /// (`range_min[i] ≤ range_max[i]`, in the input order of [`NN_INPUTS`]) and an isolator.
    #[inline]
    pub fn new(
        params: &MlpParams<NN_INPUTS, H>,
        range_min: [f64; NN_INPUTS],
        range_max: [f64; NN_INPUTS],
        isolator: Isolator<T>,
    ) -> Result<Self, NnError> {
        for i in 0..NN_INPUTS {
            for (what, v) in [
                ("training range min", range_min[i]),
                ("training range max", range_max[i]),
            ] {
                if !v.is_finite() {
                    return Err(NnError::NotFinite {
                        what,
                        index: i,
                        sub: None,
                    });
                }
            }
            if range_max[i] < range_min[i] {
                return Err(NnError::EmptyRange {
                    what: "training range",
                    index: i,
                    lo: range_min[i],
                    hi: range_max[i],
                });
            }
        }
        Ok(Self {
            net: Mlp::new(params)?,
            range_min: range_min.map(c::<T>),
            range_max: range_max.map(c::<T>),
            isolator,
            guard: NnGuard::default(),
            x_prev: None,
            stats: GuardStats::default(),
        })
    }

    /// The same network with another guard.
    #[inline]
    pub fn with_guard(mut self, guard: NnGuard) -> Self {
        self.guard = guard;
        self
    }

    /// What the guard does with inputs outside the training range.
    pub fn guard(&self) -> NnGuard {
        self.guard
    }

    /// The network.
    pub fn network(&self) -> &Mlp<T, NN_INPUTS, H> {
        &self.net
    }

    /// The isolator model behind the safety clamp.
    pub fn isolator(&self) -> &Isolator<T> {
        &self.isolator
    }

    /// The training range `(min, max)` of each input.
    pub fn training_range(&self) -> ([T; NN_INPUTS], [T; NN_INPUTS]) {
        (self.range_min, self.range_max)
    }

    /// How the guarded steps went so far.
    pub fn stats(&self) -> GuardStats {
        self.stats
    }

    /// Zeroes the step counters.
    pub fn reset_stats(&mut self) {
        self.stats = GuardStats::default();
    }

    /// The current for explicit inputs, without touching the kept state: deflection `x` (m),
    /// deflection one period earlier `x_prev` (m), velocity `v` (m/s), wanted MRE force (N).
    ///
    /// An input outside the training range sets `out_of_range`; the guard then either clamps
    /// the inputs into the range ([`NnGuard::Clamp`]) or hands the step to the analytic
    /// inverse ([`NnGuard::Analytic`], `handed_off`). The current is clamped into
    /// `[0, I_safe(x)]` (`clamped` when the safety bound lowered it). Non-finite inputs give
    /// 0 A with `out_of_range` set; a non-finite network output gives 0 A with `non_finite`.
    pub fn evaluate(&self, x: T, x_prev: T, v: T, force: T) -> InverseOutput<T> {
        self.evaluate_within(x, x_prev, v, force, self.isolator.safe_current(x))
    }

    /// As [`evaluate`](Self::evaluate) with the safe current `i_safe` (A) at `x` already
    /// known (computed once per step by the caller).
    pub fn evaluate_within(&self, x: T, x_prev: T, v: T, force: T, i_safe: T) -> InverseOutput<T> {
        let raw = [x, x_prev, v, force];
        if !raw.iter().all(|r| r.is_finite()) {
            return InverseOutput {
                out_of_range: true,
                ..InverseOutput::plain(T::zero())
            };
        }
        let mut out_of_range = false;
        let mut input = raw;
        for (i, u) in input.iter_mut().enumerate() {
            if *u < self.range_min[i] {
                *u = self.range_min[i];
                out_of_range = true;
            } else if *u > self.range_max[i] {
                *u = self.range_max[i];
                out_of_range = true;
            }
        }
        if out_of_range && self.guard == NnGuard::Analytic {
            return InverseOutput {
                out_of_range,
                handed_off: true,
                ..InverseOutput::plain(self.isolator.inverse_over(x, v, force, T::zero(), i_safe))
            };
        }
        let wanted = self.net.predict(&input);
        let (current, clamped, non_finite) = if !wanted.is_finite() {
            (T::zero(), false, true)
        } else if wanted > i_safe {
            (i_safe, true, false)
        } else {
            (wanted.max(T::zero()), false, false)
        };
        InverseOutput {
            current,
            out_of_range,
            clamped,
            non_finite,
            handed_off: false,
        }
    }
}

impl<T: Real> NnInverse<T, 50> {
    /// The shipped network (`data/nn_inverse.json`, compiled in as [`super::default_weights`])
    /// with the default isolator (DESIGN §2).
    pub fn default_network() -> Self {
        Self::default_network_with(Isolator::default())
    }

    /// The shipped network with another isolator model for the safety clamp.
    pub fn default_network_with(isolator: Isolator<T>) -> Self {
        use super::default_weights as dw;
        match Self::new(&dw::PARAMS, dw::TRAINING_MIN, dw::TRAINING_MAX, isolator) {
            Ok(n) => n,
            // The constants are generated from a validated file and checked by a test.
            Err(_) => unreachable!("the generated default weights are valid"),
        }
    }
}

impl<T: Real, const H: usize> InverseModel<T> for NnInverse<T, H> {
    fn isolator(&self) -> &Isolator<T> {
        &self.isolator
    }

    fn current_within(&mut self, x: T, v: T, force: T, i_safe: T) -> InverseOutput<T> {
        self.stats.steps += 1;
        let x_prev = self.x_prev.unwrap_or(x);
        // A non-finite deflection must not poison the next step's x(t − Ts).
        self.x_prev = if x.is_finite() { Some(x) } else { None };
        let out = self.evaluate_within(x, x_prev, v, force, i_safe);
        self.stats.out_of_range += u64::from(out.out_of_range);
        self.stats.clamped += u64::from(out.clamped);
        self.stats.handed_off += u64::from(out.handed_off);
        self.stats.non_finite += u64::from(out.non_finite);
        out
    }

    fn reset(&mut self) {
        self.x_prev = None;
    }
}
