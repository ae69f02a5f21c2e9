//! Amplitude spectra and acceleration transmissibility |FFT(a)| / |FFT(a_g)| (DESIGN §6).
//!
//! Both signals are zero-padded to the next power of two, N ≥ n, before the FFT (rustfft), so
//! the bins are f_k = k / (N·dt), k = 1 … N/2 (the DC bin is left out: it has no place on a log
//! frequency axis). Zero padding interpolates the spectrum; it adds no information.

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// Bins where |FFT(a_g)| is below this fraction of its largest value are dropped from the raw
/// transmissibility: the ratio there would be numerical noise divided by almost nothing.
pub const GROUND_FLOOR_REL: f64 = 1e-6;

/// A transmissibility (or other dimensionless ratio) over frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Frequencies (Hz), increasing.
    pub freq_hz: Vec<f64>,
    /// Ratio at each frequency (dimensionless).
    pub ratio: Vec<f64>,
}

impl Spectrum {
    /// The part with `f_lo_hz ≤ f ≤ f_hi_hz`, e.g. to leave out bins where a band-limited
    /// record (the PEER El Centro has about 1e-5 of its energy above 20 Hz) has too little
    /// ground energy for the ratio to mean anything.
    pub fn band(&self, f_lo_hz: f64, f_hi_hz: f64) -> Spectrum {
        let (freq_hz, ratio) = self
            .freq_hz
            .iter()
            .zip(&self.ratio)
            .filter(|(f, _)| (f_lo_hz..=f_hi_hz).contains(*f))
            .map(|(f, r)| (*f, *r))
            .unzip();
        Spectrum { freq_hz, ratio }
    }

    /// The largest ratio and its frequency, (f in Hz, ratio); `None` when empty.
    pub fn peak(&self) -> Option<(f64, f64)> {
        self.freq_hz
            .iter()
            .zip(&self.ratio)
            .fold(None, |best: Option<(f64, f64)>, (&f, &r)| match best {
                Some((_, rb)) if rb >= r => best,
                _ => Some((f, r)),
            })
    }
}

/// One-sided amplitude spectrum |X(f)| ≈ dt·|DFT(x)| (units of x times s, e.g. m/s² · s),
/// the continuous Fourier transform magnitude of the sampled signal.
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeSpectrum {
    /// Frequencies (Hz), k / (N·dt) for k = 1 … N/2.
    pub freq_hz: Vec<f64>,
    /// |X(f)| (unit of x · s).
    pub amplitude: Vec<f64>,
}

/// What is wrong with the signals given to a spectrum.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SpectrumError {
    /// Fewer than two samples.
    #[error("{which}: {n} sample(s); a spectrum needs at least two")]
    TooShort {
        /// Which signal.
        which: &'static str,
        /// Its length.
        n: usize,
    },
    /// Ground and response of different lengths.
    #[error("ground has {ground} samples but the response has {response}; they must match")]
    LengthMismatch {
        /// Ground samples.
        ground: usize,
        /// Response samples.
        response: usize,
    },
    /// A time step that is not finite and positive.
    #[error("time step {dt} s must be finite and positive")]
    BadDt {
        /// The step given (s).
        dt: f64,
    },
    /// A NaN or infinite sample.
    #[error("{which}: sample {index} is not finite")]
    NonFinite {
        /// Which signal.
        which: &'static str,
        /// Index of the first bad sample.
        index: usize,
    },
    /// The ground signal is zero everywhere: no ratio can be formed.
    #[error("the ground signal is zero: transmissibility is undefined")]
    ZeroGround,
    /// Zero bands per decade asked for.
    #[error("bands per decade must be at least 1")]
    BadBands,
}

/// FFT length used for `n` samples: the next power of two ≥ n.
pub fn fft_len(n: usize) -> usize {
    n.max(2).next_power_of_two()
}

fn check(which: &'static str, x: &[f64]) -> Result<(), SpectrumError> {
    if x.len() < 2 {
        return Err(SpectrumError::TooShort { which, n: x.len() });
    }
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(SpectrumError::NonFinite { which, index });
    }
    Ok(())
}

fn check_dt(dt: f64) -> Result<(), SpectrumError> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(SpectrumError::BadDt { dt })
    }
}

/// |DFT(x)| · dt at bins k = 0 … nfft/2, x zero-padded to `nfft`.
fn magnitudes(planner: &mut FftPlanner<f64>, x: &[f64], nfft: usize, dt: f64) -> Vec<f64> {
    let mut buf: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
    buf.resize(nfft, Complex::new(0.0, 0.0));
    planner.plan_fft_forward(nfft).process(&mut buf);
    buf[..=nfft / 2].iter().map(|c| c.norm() * dt).collect()
}

fn bin_freq(k: usize, nfft: usize, dt: f64) -> f64 {
    k as f64 / (nfft as f64 * dt)
}

/// One-sided amplitude spectrum of `x` sampled every `dt` seconds (see [`AmplitudeSpectrum`]).
pub fn amplitude_spectrum(x: &[f64], dt: f64) -> Result<AmplitudeSpectrum, SpectrumError> {
    check("signal", x)?;
    check_dt(dt)?;
    let nfft = fft_len(x.len());
    let mag = magnitudes(&mut FftPlanner::new(), x, nfft, dt);
    Ok(AmplitudeSpectrum {
        freq_hz: (1..=nfft / 2).map(|k| bin_freq(k, nfft, dt)).collect(),
        amplitude: mag[1..].to_vec(),
    })
}

fn both(ag: &[f64], a: &[f64], dt: f64) -> Result<(usize, Vec<f64>, Vec<f64>), SpectrumError> {
    check("ground", ag)?;
    check("response", a)?;
    check_dt(dt)?;
    if ag.len() != a.len() {
        return Err(SpectrumError::LengthMismatch {
            ground: ag.len(),
            response: a.len(),
        });
    }
    let nfft = fft_len(ag.len());
    let mut planner = FftPlanner::new();
    let g = magnitudes(&mut planner, ag, nfft, dt);
    let r = magnitudes(&mut planner, a, nfft, dt);
    if !g[1..].iter().any(|&m| m > 0.0) {
        return Err(SpectrumError::ZeroGround);
    }
    Ok((nfft, g, r))
}

/// Raw transmissibility |FFT(a)| / |FFT(a_g)| at every bin k = 1 … N/2 where |FFT(a_g)| is
/// above [`GROUND_FLOOR_REL`] of its maximum (other bins are left out). `ag` and `a` are the
/// ground and the floor's absolute acceleration (any one unit), same length, step `dt` (s).
pub fn transmissibility(ag: &[f64], a: &[f64], dt: f64) -> Result<Spectrum, SpectrumError> {
    let (nfft, g, r) = both(ag, a, dt)?;
    let floor = GROUND_FLOOR_REL * g[1..].iter().fold(0.0_f64, |m, &v| m.max(v));
    let mut out = Spectrum {
        freq_hz: Vec::with_capacity(nfft / 2),
        ratio: Vec::with_capacity(nfft / 2),
    };
    for k in 1..=nfft / 2 {
        if g[k] > floor {
            out.freq_hz.push(bin_freq(k, nfft, dt));
            out.ratio.push(r[k] / g[k]);
        }
    }
    Ok(out)
}

/// Band-smoothed transmissibility for readable plots: the bins are grouped into bands of equal
/// width in log frequency (`bands_per_decade` per decade, from the first bin to Nyquist), and
/// each band gives sqrt(Σ|A_k|² / Σ|G_k|²), the ratio of the band's response energy to its
/// ground energy. Each point sits at the band's geometric centre frequency; bands without bins
/// or without ground energy are left out. A pure gain c gives exactly c; a resonance is
/// flattened in proportion to the band width (use the raw [`transmissibility`] for peak height).
pub fn smoothed_transmissibility(
    ag: &[f64],
    a: &[f64],
    dt: f64,
    bands_per_decade: usize,
) -> Result<Spectrum, SpectrumError> {
    if bands_per_decade == 0 {
        return Err(SpectrumError::BadBands);
    }
    let (nfft, g, r) = both(ag, a, dt)?;
    let f1 = bin_freq(1, nfft, dt);
    let width = 1.0 / bands_per_decade as f64; // decades per band
    let band_of = |k: usize| ((bin_freq(k, nfft, dt) / f1).log10() / width).floor() as usize;
    let n_bands = band_of(nfft / 2) + 1;
    let mut num = vec![0.0; n_bands];
    let mut den = vec![0.0; n_bands];
    for k in 1..=nfft / 2 {
        let b = band_of(k);
        num[b] += r[k] * r[k];
        den[b] += g[k] * g[k];
    }
    let floor = GROUND_FLOOR_REL * GROUND_FLOOR_REL * den.iter().fold(0.0_f64, |m, &v| m.max(v));
    let mut out = Spectrum {
        freq_hz: Vec::new(),
        ratio: Vec::new(),
    };
    for b in 0..n_bands {
        if den[b] > floor {
            out.freq_hz.push(f1 * 10f64.powf((b as f64 + 0.5) * width));
            out.ratio.push((num[b] / den[b]).sqrt());
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Absolute-acceleration response of a linear SDOF x'' + 2ζω x' + ω² x = −a_g (x relative),
    /// a = −2ζω x' − ω² x, by RK4 with a_g linearly interpolated between samples.
    fn sdof_response(ag: &[f64], dt: f64, f_n: f64, zeta: f64) -> Vec<f64> {
        let w = 2.0 * std::f64::consts::PI * f_n;
        let rhs = |x: f64, v: f64, g: f64| (v, -2.0 * zeta * w * v - w * w * x - g);
        let (mut x, mut v) = (0.0, 0.0);
        let mut out = Vec::with_capacity(ag.len());
        for i in 0..ag.len() {
            out.push(-2.0 * zeta * w * v - w * w * x);
            let g0 = ag[i];
            let g1 = *ag.get(i + 1).unwrap_or(&0.0);
            let gm = 0.5 * (g0 + g1);
            let (k1x, k1v) = rhs(x, v, g0);
            let (k2x, k2v) = rhs(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v, gm);
            let (k3x, k3v) = rhs(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v, gm);
            let (k4x, k4v) = rhs(x + dt * k3x, v + dt * k3v, g1);
            x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        out
    }

    /// Closed-form absolute-acceleration transmissibility of the SDOF at r = f / f_n.
    fn closed_form(r: f64, zeta: f64) -> f64 {
        let two_zr = 2.0 * zeta * r;
        ((1.0 + two_zr * two_zr) / ((1.0 - r * r).powi(2) + two_zr * two_zr)).sqrt()
    }

    /// Seeded white noise for `active` samples, then zeros so the response rings down. The
    /// first sample is 0: the simulation starts from rest, so the interpolated input has no
    /// jump at t = 0 (a nonzero first sample would be felt as half a triangle pulse only, and
    /// A = H·G would no longer hold bin by bin).
    fn noise(n: usize, active: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|i| {
                if i > 0 && i < active {
                    rng.random_range(-1.0..1.0)
                } else {
                    0.0
                }
            })
            .collect()
    }

    const DT: f64 = 0.005;
    const F_N: f64 = 4.0;
    const ZETA: f64 = 0.05;

    #[test]
    fn sdof_transmissibility_peak_matches_closed_form() {
        let ag = noise(8192, 3000, 7);
        let a = sdof_response(&ag, DT, F_N, ZETA);
        let s = transmissibility(&ag, &a, DT).unwrap();
        // Closed-form peak: r_p² = (√(1 + 8ζ²) − 1) / (4ζ²).
        let r_p = (((1.0 + 8.0 * ZETA * ZETA).sqrt() - 1.0) / (4.0 * ZETA * ZETA)).sqrt();
        let (f_peak, t_peak) = s.peak().unwrap();
        let df = 1.0 / (8192.0 * DT);
        assert!(
            (f_peak - r_p * F_N).abs() <= 1.5 * df,
            "peak at {f_peak} Hz"
        );
        let expected = closed_form(r_p, ZETA);
        assert!(
            (t_peak / expected - 1.0).abs() < 0.01,
            "peak {t_peak}, closed form {expected}"
        );
        // And the whole curve from 0.5 to 25 Hz. The simulated input is the linear
        // interpolation of the samples, whose spectrum is the samples' times sinc²(π f dt)
        // (the triangle kernel), so the sampled ratio is H(f)·sinc²(π f dt) (2.5 % at 25 Hz).
        for (f, r) in s.freq_hz.iter().zip(&s.ratio) {
            if (0.5..=25.0).contains(f) {
                let u = std::f64::consts::PI * f * DT;
                let c = closed_form(f / F_N, ZETA) * (u.sin() / u).powi(2);
                assert!((r / c - 1.0).abs() < 0.005, "f = {f}: {r} vs {c}");
            }
        }
    }

    #[test]
    fn a_pure_gain_gives_that_ratio_everywhere() {
        let ag = noise(1000, 1000, 3); // padded to 1024
        let a: Vec<f64> = ag.iter().map(|v| 2.0 * v).collect();
        let s = transmissibility(&ag, &a, 0.01).unwrap();
        assert_eq!(s.freq_hz.len(), 512);
        assert!((s.freq_hz[0] - 1.0 / (1024.0 * 0.01)).abs() < 1e-12);
        assert!((s.freq_hz[511] - 50.0).abs() < 1e-9);
        assert!(s.ratio.iter().all(|r| (r - 2.0).abs() < 1e-9));
        let b = s.band(1.0, 2.0);
        assert!(b.freq_hz.iter().all(|f| (1.0..=2.0).contains(f)));
        assert_eq!(b.freq_hz.len(), 10); // bins k = 11 … 20 of 0.09765625 Hz
        let sm = smoothed_transmissibility(&ag, &a, 0.01, 10).unwrap();
        assert!(sm.freq_hz.len() > 20);
        assert!(sm.ratio.iter().all(|r| (r - 2.0).abs() < 1e-9));
        assert!(sm.freq_hz.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn smoothed_sdof_peaks_in_the_band_of_the_natural_frequency() {
        let ag = noise(8192, 3000, 11);
        let a = sdof_response(&ag, DT, F_N, ZETA);
        let bands = 12;
        let sm = smoothed_transmissibility(&ag, &a, DT, bands).unwrap();
        let (f, r) = sm.peak().unwrap();
        let half_band = 10f64.powf(0.5 / bands as f64);
        assert!(
            f / F_N < half_band * 1.01 && F_N / f < half_band * 1.01,
            "peak at {f}"
        );
        // Smoothing flattens the peak, but it stays a strong amplification.
        assert!(r > 3.0 && r < closed_form(1.0, ZETA), "smoothed peak {r}");
        // Well above resonance the SDOF isolates.
        let (i20, _) = sm
            .freq_hz
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - 20.0).abs().total_cmp(&(b.1 - 20.0).abs()))
            .unwrap();
        let c = closed_form(sm.freq_hz[i20] / F_N, ZETA);
        assert!((sm.ratio[i20] / c - 1.0).abs() < 0.1);
    }

    #[test]
    fn amplitude_spectrum_of_a_sine() {
        // A sine of amplitude 3 on an exact bin: |X| = dt · 3 · N / 2 at that bin.
        let n = 1024;
        let dt = 0.01;
        let k0 = 50;
        let x: Vec<f64> = (0..n)
            .map(|i| 3.0 * (2.0 * std::f64::consts::PI * k0 as f64 * i as f64 / n as f64).sin())
            .collect();
        let s = amplitude_spectrum(&x, dt).unwrap();
        let (imax, amax) =
            s.amplitude
                .iter()
                .enumerate()
                .fold((0, 0.0), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
        assert!((s.freq_hz[imax] - k0 as f64 / (n as f64 * dt)).abs() < 1e-12);
        assert!((amax - dt * 3.0 * n as f64 / 2.0).abs() < 1e-9);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let g = vec![1.0, 0.0, -1.0, 0.5];
        assert!(matches!(
            transmissibility(&g, &g[..3], 0.01),
            Err(SpectrumError::LengthMismatch { .. })
        ));
        assert!(matches!(
            transmissibility(&g, &g, 0.0),
            Err(SpectrumError::BadDt { .. })
        ));
        let mut bad = g.clone();
        bad[2] = f64::NAN;
        assert_eq!(
            transmissibility(&g, &bad, 0.01),
            Err(SpectrumError::NonFinite {
                which: "response",
                index: 2
            })
        );
        assert!(matches!(
            transmissibility(&[0.0; 8], &g.repeat(2), 0.01),
            Err(SpectrumError::ZeroGround)
        ));
        assert!(matches!(
            amplitude_spectrum(&[1.0], 0.01),
            Err(SpectrumError::TooShort { n: 1, .. })
        ));
        assert!(matches!(
            smoothed_transmissibility(&g, &g, 0.01, 0),
            Err(SpectrumError::BadBands)
        ));
    }
}
