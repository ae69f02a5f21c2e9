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

/// Counts of how the guarded steps went since construction or [`NnInverse::reset_stats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GuardStats {
    /// Calls of [`InverseModel::current`].
    pub steps: u64,
    /// Steps with an input outside the training range (clamped into it) or not finite.
    pub out_of_range: u64,
    /// Steps where the safety clamp lowered the network's current.
    pub clamped: u64,
}

/// The network inverse model: a `4-H-1` [`Mlp`] (H = 50 in the article), its training range
/// and the isolator whose safety clamp bounds the current.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NnInverse<T, const H: usize = 50> {
    net: Mlp<T, NN_INPUTS, H>,
    range_min: [T; NN_INPUTS],
    range_max: [T; NN_INPUTS],
    isolator: Isolator<T>,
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
            x_prev: None,
            stats: GuardStats::default(),
        })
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
    /// Inputs outside the training range are clamped into it (`out_of_range`); the current is
    /// clamped into `[0, I_safe(x)]` (`clamped` when the safety bound lowered it). Non-finite
    /// inputs give 0 A with `out_of_range` set.
    pub fn evaluate(&self, x: T, x_prev: T, v: T, force: T) -> InverseOutput<T> {
        let raw = [x, x_prev, v, force];
        if !raw.iter().all(|r| r.is_finite()) {
            return InverseOutput {
                current: T::zero(),
                out_of_range: true,
                clamped: false,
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
        let wanted = self.net.predict(&input);
        let i_safe = self.isolator.safe_current(x);
        let (current, clamped) = if !wanted.is_finite() {
            (T::zero(), false)
        } else if wanted > i_safe {
            (i_safe, true)
        } else {
            (wanted.max(T::zero()), false)
        };
        InverseOutput {
            current,
            out_of_range,
            clamped,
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
    fn current(&mut self, x: T, v: T, force: T) -> InverseOutput<T> {
        self.stats.steps += 1;
        let x_prev = self.x_prev.unwrap_or(x);
        // A non-finite deflection must not poison the next step's x(t − Ts).
        self.x_prev = if x.is_finite() { Some(x) } else { None };
        let out = self.evaluate(x, x_prev, v, force);
        self.stats.out_of_range += u64::from(out.out_of_range);
        self.stats.clamped += u64::from(out.clamped);
        out
    }

    fn reset(&mut self) {
        self.x_prev = None;
    }
}
