//! Fixed-size multilayer perceptron: `I` inputs → `H` tanh hidden units → 1 linear output.
//!
//! Inputs are mapped to [−1, 1] by a min/max scaling (as MATLAB's `mapminmax`) before the
//! first layer, and the output is mapped back from [−1, 1] to its physical range after the
//! last one. The parameters live in arrays sized by const generics: no heap, `no_std`.
//!
//! The hidden activation is [`FastTanh`] (a rational approximation, error bound in
//! [`super::tanh`]), and the first layer is stored input-major (`w1t[i][h]`), so that the
//! loops over the hidden units are straight array passes a compiler vectorises;
//! [`Mlp::predict_batch`] runs many samples through the same weights, a block of samples at a
//! time. [`Mlp::predict_exact`] keeps libm's `tanh` (for checking the approximation).

use mre_model::{c, Real};

use super::tanh::FastTanh;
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
    /// First-layer weights, input-major: `w1t[i][h]`.
    w1t: [[T; H]; I],
    b1: [T; H],
    w2: [T; H],
    b2: T,
    in_min: [T; I],
    /// `2 / (max − min)` per input.
    in_gain: [T; I],
    out_min: T,
    /// `(max − min) / 2` of the output.
    out_half_span: T,
    tanh: FastTanh<T>,
}

/// Samples per block in [`Mlp::predict_batch`] (a multiple of every SIMD width in use).
pub const BATCH_BLOCK: usize = 16;

impl<T: Real, const I: usize, const H: usize> Mlp<T, I, H> {
    /// Builds the network from validated `f64` parameters, converting them to `T`.
    #[inline]
    pub fn new(p: &MlpParams<I, H>) -> Result<Self, NnError> {
        p.validate()?;
        let mut w1t = [[T::zero(); H]; I];
        for (h, src) in p.w1.iter().enumerate() {
            for (i, w) in src.iter().enumerate() {
                w1t[i][h] = c::<T>(*w);
            }
        }
        let in_gain = core::array::from_fn(|i| c::<T>(2.0 / (p.input_max[i] - p.input_min[i])));
        let net = Self {
            w1t,
            b1: p.b1.map(c::<T>),
            w2: p.w2.map(c::<T>),
            b2: c(p.b2),
            in_min: p.input_min.map(c::<T>),
            in_gain,
            out_min: c(p.output_min),
            out_half_span: c(0.5 * (p.output_max - p.output_min)),
            tanh: FastTanh::new(),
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
        self.w1t.iter().flatten().all(|w| w.is_finite())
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

    /// The hidden layer's pre-activations `b1 + W1 xn`.
    #[inline(always)]
    fn pre_activation(&self, xn: &[T; I]) -> [T; H] {
        let mut a = self.b1;
        for (row, x) in self.w1t.iter().zip(xn) {
            for (ah, w) in a.iter_mut().zip(row) {
                *ah += *w * *x;
            }
        }
        a
    }

    /// `b2 + Σ_h w2_h t_h`, summed in four interleaved partial sums (vectorisable).
    #[inline(always)]
    fn output(&self, t: &[T; H]) -> T {
        let mut acc = [T::zero(); 4];
        let mut chunks = t.chunks_exact(4).zip(self.w2.chunks_exact(4));
        for (tc, wc) in &mut chunks {
            for k in 0..4 {
                acc[k] += wc[k] * tc[k];
            }
        }
        let rest = H - H % 4;
        let mut y = self.b2;
        for (tv, wv) in t[rest..].iter().zip(&self.w2[rest..]) {
            y += *wv * *tv;
        }
        y + ((acc[0] + acc[1]) + (acc[2] + acc[3]))
    }

    /// The network's output on normalised inputs, before de-normalisation.
    #[inline]
    pub fn forward_normalised(&self, xn: &[T; I]) -> T {
        let mut a = self.pre_activation(xn);
        for v in a.iter_mut() {
            *v = self.tanh.eval(*v);
        }
        self.output(&a)
    }

    /// As [`Mlp::forward_normalised`] with libm's `tanh` (for checking the approximation).
    pub fn forward_normalised_exact(&self, xn: &[T; I]) -> T {
        let mut a = self.pre_activation(xn);
        for v in a.iter_mut() {
            *v = v.tanh();
        }
        self.output(&a)
    }

    #[inline(always)]
    fn denormalise(&self, yn: T) -> T {
        (yn + T::one()) * self.out_half_span + self.out_min
    }

    /// The network's prediction for a physical input vector, in physical units.
    #[inline]
    pub fn predict(&self, x: &[T; I]) -> T {
        self.denormalise(self.forward_normalised(&self.normalise(x)))
    }

    /// As [`Mlp::predict`] with libm's `tanh`.
    pub fn predict_exact(&self, x: &[T; I]) -> T {
        self.denormalise(self.forward_normalised_exact(&self.normalise(x)))
    }

    /// Predictions for many inputs: `out[k] = predict(&xs[k])` for `k < min(len)`, bit for
    /// bit. Blocks of [`BATCH_BLOCK`] samples go through each hidden unit together, so the
    /// inner loops run over samples and vectorise.
    pub fn predict_batch(&self, xs: &[[T; I]], out: &mut [T]) {
        let n = xs.len().min(out.len());
        let (xs, out) = (&xs[..n], &mut out[..n]);
        let mut xb = xs.chunks_exact(BATCH_BLOCK);
        let mut ob = out.chunks_exact_mut(BATCH_BLOCK);
        for (xc, oc) in (&mut xb).zip(&mut ob) {
            self.block(xc, oc);
        }
        for (x, o) in xb.remainder().iter().zip(ob.into_remainder()) {
            *o = self.predict(x);
        }
    }

    /// One block: normalised inputs sample-minor, then per hidden unit a pass over samples.
    #[allow(clippy::needless_range_loop)] // index loops over fixed arrays: what vectorises
    #[inline(always)]
    fn block(&self, xs: &[[T; I]], out: &mut [T]) {
        const B: usize = BATCH_BLOCK;
        let mut xn = [[T::zero(); B]; I];
        for (k, x) in xs.iter().enumerate().take(B) {
            let v = self.normalise(x);
            for i in 0..I {
                xn[i][k] = v[i];
            }
        }
        let mut acc = [[T::zero(); B]; 4];
        let rest = H - H % 4;
        let mut tail = [self.b2; B];
        for h in 0..H {
            let mut a = [self.b1[h]; B];
            for i in 0..I {
                let w = self.w1t[i][h];
                for k in 0..B {
                    a[k] += w * xn[i][k];
                }
            }
            let w2 = self.w2[h];
            let dst = if h < rest { &mut acc[h % 4] } else { &mut tail };
            for k in 0..B {
                dst[k] += w2 * self.tanh.eval(a[k]);
            }
        }
        for (k, o) in out.iter_mut().enumerate().take(B) {
            let y = tail[k] + ((acc[0][k] + acc[1][k]) + (acc[2][k] + acc[3][k]));
            *o = self.denormalise(y);
        }
    }
}
