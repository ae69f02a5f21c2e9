//! Fixed-size multilayer perceptron: `I` inputs → `H` tanh hidden units → 1 linear output.
//!
//! Inputs are mapped to [−1, 1] by a min/max scaling (as MATLAB's `mapminmax`) before the
//! first layer, and the output is mapped back from [−1, 1] to its physical range after the
//! last one. The parameters live in arrays sized by const generics: no heap, `no_std`.

use mre_model::{c, Real};

use super::NnError;

/// The parameters of a network in `f64`, fixed size: what the generated constants hold and
/// what a weights file is checked into.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MlpParams<const I: usize, const H: usize> {
    /// Hidden-layer weights, `w1[h][i]` from normalised input `i` to hidden unit `h`.
    pub w1: [[f64; I]; H],
    /// Hidden-layer biases.
    pub b1: [f64; H],
    /// Output weights, from hidden unit `h`.
    pub w2: [f64; H],
    /// Output bias.
    pub b2: f64,
    /// Input normalisation: the physical value mapped to −1, per input.
    pub input_min: [f64; I],
    /// Input normalisation: the physical value mapped to +1, per input.
    pub input_max: [f64; I],
    /// Output normalisation: the physical value of a network output of −1.
    pub output_min: f64,
    /// Output normalisation: the physical value of a network output of +1.
    pub output_max: f64,
}

impl<const I: usize, const H: usize> MlpParams<I, H> {
    /// Checks every number is finite and every normalisation range is non-empty.
    pub fn validate(&self) -> Result<(), NnError> {
        for (h, row) in self.w1.iter().enumerate() {
            for (i, w) in row.iter().enumerate() {
                if !w.is_finite() {
                    return Err(NnError::NotFinite {
                        what: "w1",
                        index: h,
                        sub: Some(i),
                    });
                }
            }
        }
        check_finite("b1", &self.b1)?;
        check_finite("w2", &self.w2)?;
        check_finite("b2", &[self.b2])?;
        check_finite("input_min", &self.input_min)?;
        check_finite("input_max", &self.input_max)?;
        check_finite("output_min", &[self.output_min])?;
        check_finite("output_max", &[self.output_max])?;
        check_minmax(
            ["input normalisation", "output normalisation"],
            &self.input_min,
            &self.input_max,
            self.output_min,
            self.output_max,
        )
    }
}

/// Checks a min/max normalisation: each input's max must exceed its min (error named
/// `what[0]`, indexed by input), then the output's (named `what[1]`, index 0).
pub(super) fn check_minmax(
    what: [&'static str; 2],
    input_min: &[f64],
    input_max: &[f64],
    output_min: f64,
    output_max: f64,
) -> Result<(), NnError> {
    for (i, (&lo, &hi)) in input_min.iter().zip(input_max).enumerate() {
        if hi <= lo {
            return Err(NnError::EmptyRange {
                what: what[0],
                index: i,
                lo,
                hi,
            });
        }
    }
    if output_max <= output_min {
        return Err(NnError::EmptyRange {
            what: what[1],
            index: 0,
            lo: output_min,
            hi: output_max,
        });
    }
    Ok(())
}

/// Checks that every value of `v` is finite (the error names `what` and the index).
pub(super) fn check_finite(what: &'static str, v: &[f64]) -> Result<(), NnError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(NnError::NotFinite {
            what,
            index: i,
            sub: None,
        }),
        None => Ok(()),
    }
}

/// A ready-to-run network in the float type `T` (`f32` from `f64` weights by conversion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mlp<T, const I: usize, const H: usize> {
    w1: [[T; I]; H],
    b1: [T; H],
    w2: [T; H],
    b2: T,
    in_min: [T; I],
    /// `2 / (max − min)` per input.
    in_gain: [T; I],
    out_min: T,
    /// `(max − min) / 2` of the output.
    out_half_span: T,
}

impl<T: Real, const I: usize, const H: usize> Mlp<T, I, H> {
    /// Builds the network from validated `f64` parameters, converting them to `T`.
    pub fn new(p: &MlpParams<I, H>) -> Result<Self, NnError> {
        p.validate()?;
        let mut w1 = [[T::zero(); I]; H];
        for (dst, src) in w1.iter_mut().zip(p.w1.iter()) {
            *dst = src.map(c::<T>);
        }
        let in_gain = core::array::from_fn(|i| c::<T>(2.0 / (p.input_max[i] - p.input_min[i])));
        let net = Self {
            w1,
            b1: p.b1.map(c::<T>),
            w2: p.w2.map(c::<T>),
            b2: c(p.b2),
            in_min: p.input_min.map(c::<T>),
            in_gain,
            out_min: c(p.output_min),
            out_half_span: c(0.5 * (p.output_max - p.output_min)),
        };
        // The f64 → f32 conversion can overflow a huge weight to infinity.
        if !net.all_finite() {
            return Err(NnError::NotFinite {
                what: "parameters converted to the float type",
                index: 0,
                sub: None,
            });
        }
        Ok(net)
    }

    fn all_finite(&self) -> bool {
        self.w1.iter().flatten().all(|w| w.is_finite())
            && self.b1.iter().chain(self.w2.iter()).all(|w| w.is_finite())
            && self
                .in_min
                .iter()
                .chain(self.in_gain.iter())
                .all(|w| w.is_finite())
            && self.b2.is_finite()
            && self.out_min.is_finite()
            && self.out_half_span.is_finite()
    }

    /// Maps a physical input vector to the network's [−1, 1] scale.
    #[inline]
    pub fn normalise(&self, x: &[T; I]) -> [T; I] {
        core::array::from_fn(|i| (x[i] - self.in_min[i]) * self.in_gain[i] - T::one())
    }

    /// The network's output on normalised inputs, before de-normalisation.
    #[inline]
    pub fn forward_normalised(&self, xn: &[T; I]) -> T {
        let mut y = self.b2;
        for ((row, b), w2) in self.w1.iter().zip(&self.b1).zip(&self.w2) {
            let mut a = *b;
            for (w, x) in row.iter().zip(xn) {
                a += *w * *x;
            }
            y += *w2 * a.tanh();
        }
        y
    }

    /// The network's prediction for a physical input vector, in physical units.
    #[inline]
    pub fn predict(&self, x: &[T; I]) -> T {
        let yn = self.forward_normalised(&self.normalise(x));
        (yn + T::one()) * self.out_half_span + self.out_min
    }
}
