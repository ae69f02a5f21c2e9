//! Velocity from sampled displacement: local-polynomial (Savitzky–Golay) derivative.
//!
//! At each sample a polynomial of degree `degree` (default 4) is fitted by least squares to
//! the `2m + 1` samples around it (shifted inward at the ends of the record, using the real
//! time stamps, so uneven sampling is allowed), and its slope there is the velocity. A wide
//! window averages out displacement noise but flattens fast motion; the default chooses the
//! half-width `m` per test: a first pass with `m = 6` gives the test's RMS frequency
//! `f_rms = rms(v)/(2π·rms(x − x̄))` (a sine gives its own frequency, a multi-sine leans to its
//! faster components), then `m` is the widest (2…30) whose slope gain at `1.5·f_rms`
//! stays within `bias_tol` (0.5 %; about 0.1 % at `f_rms` itself for degree 4) of one on a
//! uniform grid.

use serde::{Deserialize, Serialize};

/// How velocity is estimated where a test has none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VelocityOptions {
    /// Degree of the local polynomial (2…6; default 4).
    pub degree: usize,
    /// Half-width of the window in samples; `None`: chosen per test (see the module doc).
    pub half_window: Option<usize>,
    /// Largest relative slope error accepted at 1.5 × the test's RMS frequency (0.005).
    pub bias_tol: f64,
}

impl Default for VelocityOptions {
    fn default() -> Self {
        Self {
            degree: 4,
            half_window: None,
            bias_tol: 5e-3,
        }
    }
}

/// Why a velocity cannot be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum VelocityError {
    /// Too few samples for the polynomial.
    #[error("{samples} samples are too few to estimate velocity with a degree-{degree} fit")]
    TooShort {
        /// Samples in the record.
        samples: usize,
        /// Polynomial degree.
        degree: usize,
    },
    /// An option is out of range.
    #[error("velocity estimation: {0}")]
    Option(&'static str),
    /// Time does not increase, or a value is not finite.
    #[error("velocity estimation: time must increase and values be finite (sample {0})")]
    BadData(usize),
}

/// Solves the small symmetric system `a·c = e1` (Gaussian elimination, partial pivoting) and
/// returns `c`; `None` if singular.
fn solve_small(mut a: [[f64; 8]; 8], mut b: [f64; 8], n: usize) -> Option<[f64; 8]> {
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..n {
            let f = a[r][col] / a[col][col];
            for c in col..n {
                a[r][c] -= f * a[col][c];
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0.0; 8];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Slope at `t0` of the least-squares polynomial of degree `d` through `(t, x)`.
fn local_slope(t: &[f64], x: &[f64], t0: f64, d: usize) -> Option<f64> {
    let h = (t[t.len() - 1] - t[0]).abs().max(f64::MIN_POSITIVE) * 0.5;
    let n = d + 1;
    let mut a = [[0.0; 8]; 8];
    let mut b = [0.0; 8];
    for (&tj, &xj) in t.iter().zip(x) {
        let tau = (tj - t0) / h;
        let mut pw = [0.0; 16];
        pw[0] = 1.0;
        for k in 1..2 * n {
            pw[k] = pw[k - 1] * tau;
        }
        for r in 0..n {
            for c in 0..n {
                a[r][c] += pw[r + c];
            }
            b[r] += pw[r] * xj;
        }
    }
    solve_small(a, b, n).map(|c| c[1] / h)
}

/// Velocity (m/s) of displacement `x` (m) sampled at times `t` (s), by local polynomial
/// fits of degree `degree` over `2·half_window + 1` samples.
pub fn local_polynomial_derivative(
    t: &[f64],
    x: &[f64],
    degree: usize,
    half_window: usize,
) -> Result<Vec<f64>, VelocityError> {
    if !(2..=6).contains(&degree) {
        return Err(VelocityError::Option("degree must lie in 2..=6"));
    }
    if half_window == 0 || 2 * half_window < degree {
        return Err(VelocityError::Option(
            "half window too small for the degree",
        ));
    }
    let n = t.len().min(x.len());
    if n < degree + 2 {
        return Err(VelocityError::TooShort { samples: n, degree });
    }
    for k in 0..n {
        if !(t[k].is_finite() && x[k].is_finite()) || (k > 0 && t[k] <= t[k - 1]) {
            return Err(VelocityError::BadData(k));
        }
    }
    let w = (2 * half_window + 1).min(n);
    let mut v = Vec::with_capacity(n);
    for k in 0..n {
        let start = k.saturating_sub(half_window).min(n - w);
        let s = local_slope(&t[start..start + w], &x[start..start + w], t[k], degree)
            .ok_or(VelocityError::BadData(k))?;
        v.push(s);
    }
    Ok(v)
}

/// Slope gain of the centred fit (degree `d`, half-width `m`) on a sine of `f_ts` cycles per
/// sample: 1 for a perfect derivative.
fn centred_gain(d: usize, m: usize, f_ts: f64) -> f64 {
    let w = std::f64::consts::TAU * f_ts;
    let t: Vec<f64> = (0..=2 * m).map(|j| j as f64 - m as f64).collect();
    let x: Vec<f64> = t.iter().map(|&tj| (w * tj).sin()).collect();
    local_slope(&t, &x, 0.0, d).map_or(0.0, |s| s / w)
}

/// The widest half-window (2…30 samples, at least `degree/2`) whose centred slope error at `f_ts` cycles per
/// sample stays within `tol`.
pub fn choose_half_window(degree: usize, f_ts: f64, tol: f64) -> usize {
    let lo = degree.div_ceil(2).max(2);
    let mut best = lo;
    for m in lo..=30 {
        if (centred_gain(degree, m, f_ts) - 1.0).abs() <= tol {
            best = m;
        } else {
            break;
        }
    }
    best
}

/// Velocity of one test with the options; returns the velocity and the half-window used.
pub fn estimate_velocity(
    t: &[f64],
    x: &[f64],
    opts: &VelocityOptions,
) -> Result<(Vec<f64>, usize), VelocityError> {
    if !(opts.bias_tol.is_finite() && opts.bias_tol > 0.0) {
        return Err(VelocityError::Option("bias_tol must be positive"));
    }
    if let Some(m) = opts.half_window {
        return Ok((local_polynomial_derivative(t, x, opts.degree, m)?, m));
    }
    let n = t.len().min(x.len());
    let first = local_polynomial_derivative(
        t,
        x,
        opts.degree,
        6.min(n.saturating_sub(1) / 2).max(opts.degree.div_ceil(2)),
    )?;
    let mean = x[..n].iter().sum::<f64>() / n as f64;
    let rms_x = (x[..n].iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
    let rms_v = (first.iter().map(|y| y * y).sum::<f64>() / n as f64).sqrt();
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    let m = if rms_x > 0.0 && rms_v > 0.0 {
        let f_rms = rms_v / (std::f64::consts::TAU * rms_x);
        choose_half_window(opts.degree, (1.5 * f_rms * dt).min(0.5), opts.bias_tol)
    } else {
        30
    };
    let m = m.min(n.saturating_sub(1) / 2).max(opts.degree.div_ceil(2));
    Ok((local_polynomial_derivative(t, x, opts.degree, m)?, m))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_polynomials() {
        let t: Vec<f64> = (0..40)
            .map(|k| 0.005 * k as f64 + 1e-4 * (k as f64).sin())
            .collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&s| 1.0 + 2.0 * s - 3.0 * s * s + 4.0 * s.powi(4))
            .collect();
        let v = local_polynomial_derivative(&t, &x, 4, 5).unwrap();
        for (k, &s) in t.iter().enumerate() {
            let exact = 2.0 - 6.0 * s + 16.0 * s.powi(3);
            assert!((v[k] - exact).abs() < 1e-8, "{k}: {} vs {exact}", v[k]);
        }
    }

    #[test]
    fn window_narrows_with_frequency() {
        let slow = choose_half_window(4, 0.5 * 0.005, 5e-3);
        let fast = choose_half_window(4, 15.0 * 0.005, 5e-3);
        assert!(slow > fast, "{slow} {fast}");
        assert!((centred_gain(4, fast, 15.0 * 0.005) - 1.0).abs() <= 5e-3);
        assert!((centred_gain(4, fast + 1, 15.0 * 0.005) - 1.0).abs() > 5e-3);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(local_polynomial_derivative(&[0.0, 1.0], &[0.0, 1.0], 4, 3).is_err());
        let t = [0.0, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(
            local_polynomial_derivative(&t, &[0.0; 7], 2, 2),
            Err(VelocityError::BadData(2))
        );
    }
}
