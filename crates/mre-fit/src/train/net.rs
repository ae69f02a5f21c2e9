//! The trainer's view of a one-hidden-layer tanh network: a flat parameter vector, the forward
//! pass and the analytic Jacobian of the output by back-propagation, on normalised data.
//!
//! Parameter layout (`P = H·I + H + H + 1`, 301 for 4-50-1): hidden weights `w1[h][i]` at
//! `h·I + i`, hidden biases `b1[h]` at `H·I + h`, output weights `w2[h]` at `H·I + H + h`, the
//! output bias `b2` last.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// `tanh(a)` through `expm1`, accurate to a few ulps and about twice as fast as the libm
/// `tanh` it replaces in the training loops (inference uses the float type's own `tanh`).
#[inline(always)]
pub fn tanh(a: f64) -> f64 {
    // |a| ≥ 20 gives ±1 to double precision; the clamp also keeps expm1 finite.
    let em1 = (2.0 * a.clamp(-20.0, 20.0)).exp_m1();
    em1 / (em1 + 2.0)
}

/// A tanh network `inputs → hidden → 1` on normalised inputs and output.
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    /// Number of inputs `I`.
    pub inputs: usize,
    /// Number of hidden units `H`.
    pub hidden: usize,
    /// The `P` parameters, in the layout of the module documentation.
    pub params: Vec<f64>,
}

/// Number of parameters of an `inputs → hidden → 1` network.
pub fn n_params(inputs: usize, hidden: usize) -> usize {
    hidden * inputs + 2 * hidden + 1
}

impl Network {
    /// Nguyen–Widrow initialisation for inputs in [−1, 1], deterministic for the generator's
    /// state: each hidden unit's weight vector gets a random direction and the length
    /// `β = 0.7·H^(1/I)`, its bias is uniform in [−β, β]; the output weights and bias are
    /// uniform in [−0.5, 0.5].
    pub fn nguyen_widrow(inputs: usize, hidden: usize, rng: &mut ChaCha8Rng) -> Self {
        let (i_n, h_n) = (inputs, hidden);
        let mut params = vec![0.0; n_params(i_n, h_n)];
        let beta = 0.7 * (h_n as f64).powf(1.0 / i_n.max(1) as f64);
        for h in 0..h_n {
            let row = &mut params[h * i_n..(h + 1) * i_n];
            loop {
                for w in row.iter_mut() {
                    *w = rng.random_range(-1.0..1.0);
                }
                let norm = row.iter().map(|w| w * w).sum::<f64>().sqrt();
                if norm > 1e-3 {
                    row.iter_mut().for_each(|w| *w *= beta / norm);
                    break;
                }
            }
        }
        for h in 0..h_n {
            params[h_n * i_n + h] = rng.random_range(-beta..beta);
        }
        for h in 0..h_n {
            params[h_n * i_n + h_n + h] = rng.random_range(-0.5..0.5);
        }
        params[h_n * i_n + 2 * h_n] = rng.random_range(-0.5..0.5);
        Self {
            inputs,
            hidden,
            params,
        }
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.params.len()
    }

    /// Whether the network has no parameters (never, for a built network).
    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    /// Output for one normalised input row, with parameters `p` (same layout as `self.params`).
    #[inline]
    pub fn output_with(&self, p: &[f64], xn: &[f64]) -> f64 {
        let (w1, b1, w2, b2) = self.layers(p);
        let mut y = b2[0];
        // `w2` has one weight per hidden unit.
        for (h, w) in w2.iter().enumerate() {
            y += w * tanh(self.pre_activation(w1, b1, h, xn));
        }
        y
    }

    /// `p` (same layout as `self.params`) split into its `w1`, `b1`, `w2` and `b2` parts.
    #[inline]
    fn layers<'a>(&self, p: &'a [f64]) -> (&'a [f64], &'a [f64], &'a [f64], &'a [f64]) {
        let (i_n, h_n) = (self.inputs, self.hidden);
        let (w1, rest) = p.split_at(h_n * i_n);
        let (b1, rest) = rest.split_at(h_n);
        let (w2, b2) = rest.split_at(h_n);
        (w1, b1, w2, b2)
    }

    /// Pre-activation of hidden unit `h`: `b1[h] + Σ_i w1[h][i]·xn[i]`, summed in input order.
    #[inline]
    fn pre_activation(&self, w1: &[f64], b1: &[f64], h: usize, xn: &[f64]) -> f64 {
        let i_n = self.inputs;
        let row = &w1[h * i_n..(h + 1) * i_n];
        let mut a = b1[h];
        for (w, x) in row.iter().zip(xn) {
            a += w * x;
        }
        a
    }

    /// Output for one normalised input row.
    #[inline]
    pub fn output(&self, xn: &[f64]) -> f64 {
        self.output_with(&self.params, xn)
    }

    /// Output for one normalised input row and, in `jac` (length `P`), its derivative with
    /// respect to every parameter (back-propagation through the single hidden layer).
    #[inline]
    pub fn output_and_jacobian(&self, xn: &[f64], jac: &mut [f64]) -> f64 {
        let (i_n, h_n) = (self.inputs, self.hidden);
        let (w1, b1, w2, b2) = self.layers(&self.params);
        let (j_w1, j_rest) = jac.split_at_mut(h_n * i_n);
        let (j_b1, j_rest) = j_rest.split_at_mut(h_n);
        let (j_w2, j_b2) = j_rest.split_at_mut(h_n);
        let mut y = b2[0];
        for h in 0..h_n {
            let t = tanh(self.pre_activation(w1, b1, h, xn));
            y += w2[h] * t;
            // ∂y/∂a_h = w2_h · (1 − tanh²(a_h)).
            let d = w2[h] * (1.0 - t * t);
            for (j, x) in j_w1[h * i_n..(h + 1) * i_n].iter_mut().zip(xn) {
                *j = d * x;
            }
            j_b1[h] = d;
            j_w2[h] = t;
        }
        j_b2[0] = 1.0;
        y
    }
}

/// `mapminmax`-like scaling of each column to [−1, 1]: `xn = 2 (x − min)/(max − min) − 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct MinMax {
    /// Value mapped to −1.
    pub min: f64,
    /// Value mapped to +1.
    pub max: f64,
}

impl MinMax {
    /// Physical → normalised, with the same arithmetic as `mre_control::nn::Mlp`.
    #[inline]
    pub fn normalise(&self, x: f64) -> f64 {
        (x - self.min) * (2.0 / (self.max - self.min)) - 1.0
    }

    /// Normalised → physical, with the same arithmetic as `mre_control::nn::Mlp`.
    #[inline]
    pub fn denormalise(&self, xn: f64) -> f64 {
        (xn + 1.0) * (0.5 * (self.max - self.min)) + self.min
    }

    /// Factor from a normalised squared error to a physical one.
    pub fn mse_scale(&self) -> f64 {
        let h = 0.5 * (self.max - self.min);
        h * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn nguyen_widrow_rows_have_the_prescribed_length() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let net = Network::nguyen_widrow(4, 50, &mut rng);
        assert_eq!(net.len(), 301);
        let beta = 0.7 * 50f64.powf(0.25);
        for h in 0..50 {
            let n: f64 = net.params[h * 4..h * 4 + 4].iter().map(|w| w * w).sum();
            assert!((n.sqrt() - beta).abs() < 1e-12);
            assert!(net.params[200 + h].abs() <= beta);
        }
    }

    #[test]
    fn fast_tanh_matches_libm() {
        for k in -4000..=4000 {
            let a = k as f64 * 0.01 + 1e-3;
            assert!((tanh(a) - a.tanh()).abs() <= 4.0 * f64::EPSILON * a.tanh().abs().max(1e-300));
        }
        assert_eq!(tanh(1e6), 1.0);
        assert_eq!(tanh(-1e6), -1.0);
        assert_eq!(tanh(0.0), 0.0);
    }

    #[test]
    fn minmax_round_trips() {
        let s = MinMax {
            min: -3.0,
            max: 5.0,
        };
        assert_eq!(s.normalise(-3.0), -1.0);
        assert_eq!(s.normalise(5.0), 1.0);
        assert!((s.denormalise(s.normalise(1.7)) - 1.7).abs() < 1e-15);
    }
}
