//! Intensity of a record: peak ground acceleration and velocity, Arias intensity, scaling to
//! a target PGA, and the 5 %-damped pseudo-acceleration response spectrum.
//!
//! The spectrum integrates each linear single-degree-of-freedom oscillator exactly for a
//! ground acceleration linear between samples (the piecewise-exact recurrence of Nigam and
//! Jennings, 1969), so it has no time-step error of its own.

use mre_model::G;

use crate::record::{GroundMotion, RecordError};

/// The intensity figures of a record.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Intensity {
    /// Peak ground acceleration (g).
    pub pga_g: f64,
    /// Peak ground velocity (m/s), from the trapezoidal integral of the acceleration.
    pub pgv_mps: f64,
    /// Arias intensity π/(2g)·∫a² dt (m/s).
    pub arias_mps: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Time step (s).
    pub dt_s: f64,
    /// Number of samples.
    pub points: usize,
}

/// The intensity figures of `g`.
pub fn intensity(g: &GroundMotion) -> Intensity {
    let mut v = 0.0_f64;
    let mut pgv = 0.0_f64;
    let mut ia = 0.0;
    for w in g.accel.windows(2) {
        v += 0.5 * (w[0] + w[1]) * g.dt;
        pgv = pgv.max(v.abs());
        // ∫ of the square of a linear segment.
        ia += g.dt * (w[0] * w[0] + w[0] * w[1] + w[1] * w[1]) / 3.0;
    }
    Intensity {
        pga_g: g.pga_g(),
        pgv_mps: pgv,
        arias_mps: std::f64::consts::PI / (2.0 * G) * ia,
        duration_s: g.duration(),
        dt_s: g.dt,
        points: g.len(),
    }
}

/// The factor that scales `g` to a peak ground acceleration of `target_g` (g). Errors when
/// the target is not positive and finite, or the record's PGA is zero.
pub fn factor_for_pga(g: &GroundMotion, target_g: f64) -> Result<f64, RecordError> {
    if !(target_g.is_finite() && target_g > 0.0) {
        return Err(RecordError::Invalid {
            name: g.name.clone(),
            message: format!("target PGA {target_g} g must be a positive finite number"),
        });
    }
    let pga = g.pga_g();
    if pga.is_nan() || pga <= 0.0 {
        return Err(RecordError::Invalid {
            name: g.name.clone(),
            message: "the record's PGA is zero: it cannot be scaled to a target PGA".into(),
        });
    }
    Ok(target_g / pga)
}

/// Pseudo-acceleration `ω²·max|u|` (m/s²) of a linear oscillator of period `period_s` (s) and
/// damping ratio `zeta` under the record, exact for linear interpolation between samples.
pub fn pseudo_acceleration(g: &GroundMotion, period_s: f64, zeta: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI / period_s;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let h = g.dt;
    let e = (-zeta * w * h).exp();
    let (s, c) = (wd * h).sin_cos();
    let zr = zeta / (1.0 - zeta * zeta).sqrt();
    // Nigam–Jennings coefficients for u'' + 2ζωu' + ω²u = −a(t), a linear over each step.
    let a11 = e * (zr * s + c);
    let a12 = e * s / wd;
    let a21 = -w / (1.0 - zeta * zeta).sqrt() * e * s;
    let a22 = e * (c - zr * s);
    let t1 = (2.0 * zeta * zeta - 1.0) / (w * w * h);
    let t2 = 2.0 * zeta / (w * w * w * h);
    let b11 = e * ((t1 + zeta / w) * s / wd + (t2 + 1.0 / (w * w)) * c) - t2;
    let b12 = -e * (t1 * s / wd + t2 * c) - 1.0 / (w * w) + t2;
    let b21 = e * ((t1 + zeta / w) * (c - zr * s) - (t2 + 1.0 / (w * w)) * (wd * s + zeta * w * c))
        + 1.0 / (w * w * h);
    let b22 = -e * (t1 * (c - zr * s) - t2 * (wd * s + zeta * w * c)) - 1.0 / (w * w * h);
    let (mut u, mut v) = (0.0_f64, 0.0_f64);
    let mut peak = 0.0_f64;
    for p in g.accel.windows(2) {
        let (a0, a1) = (p[0], p[1]);
        let un = a11 * u + a12 * v + b11 * a0 + b12 * a1;
        let vn = a21 * u + a22 * v + b21 * a0 + b22 * a1;
        u = un;
        v = vn;
        peak = peak.max(u.abs());
    }
    w * w * peak
}

/// The pseudo-acceleration spectrum (m/s²) at `periods` (s), damping ratio `zeta`.
pub fn spectrum(g: &GroundMotion, periods: &[f64], zeta: f64) -> Vec<f64> {
    periods
        .iter()
        .map(|&t| pseudo_acceleration(g, t, zeta))
        .collect()
}

/// Periods log-spaced from `t_min` to `t_max` (s), `n` of them (n ≥ 2).
pub fn log_periods(t_min: f64, t_max: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    let (a, b) = (t_min.ln(), t_max.ln());
    (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fine RK4 integration of the same oscillator, linear interpolation of the ground,
    /// as an independent reference.
    fn rk4_peak(g: &GroundMotion, period: f64, zeta: f64, sub: usize) -> f64 {
        let w = 2.0 * std::f64::consts::PI / period;
        let h = g.dt / sub as f64;
        let f = |u: f64, v: f64, a: f64| (v, -a - 2.0 * zeta * w * v - w * w * u);
        let (mut u, mut v, mut peak) = (0.0_f64, 0.0_f64, 0.0_f64);
        for k in 0..(g.len() - 1) * sub {
            let t = k as f64 * h;
            let (a0, am, a1) = (g.accel_at(t), g.accel_at(t + 0.5 * h), g.accel_at(t + h));
            let (k1u, k1v) = f(u, v, a0);
            let (k2u, k2v) = f(u + 0.5 * h * k1u, v + 0.5 * h * k1v, am);
            let (k3u, k3v) = f(u + 0.5 * h * k2u, v + 0.5 * h * k2v, am);
            let (k4u, k4v) = f(u + h * k3u, v + h * k3v, a1);
            u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            if (k + 1) % sub == 0 {
                peak = peak.max(u.abs());
            }
        }
        w * w * peak
    }

    #[test]
    fn exact_recurrence_matches_fine_rk4_and_the_rigid_limit() {
        let g = crate::record::resolve("elcentro")
            .unwrap()
            .truncated(12.0)
            .unwrap();
        for t in [0.1, 0.3, 1.0] {
            let exact = pseudo_acceleration(&g, t, 0.05);
            let reference = rk4_peak(&g, t, 0.05, 20);
            assert!(
                (exact - reference).abs() < 1e-6 * reference,
                "T = {t}: {exact} vs {reference}"
            );
        }
        // A very stiff oscillator follows the ground: PSA → PGA.
        let rigid = pseudo_acceleration(&g, 0.005, 0.05);
        assert!(
            (rigid / g.pga() - 1.0).abs() < 0.02,
            "{rigid} vs {}",
            g.pga()
        );
    }

    #[test]
    fn intensity_of_a_constant_pulse_is_analytic() {
        // 1 m/s² for 1 s (ramps of one step at the ends): v = 1 m/s, Ia = π/(2g)·∫a².
        let mut a = vec![1.0; 101];
        a[0] = 0.0;
        a[100] = 0.0;
        let g = GroundMotion::new("pulse", 0.01, a, "test").unwrap();
        let i = intensity(&g);
        assert!((i.pgv_mps - 0.99).abs() < 1e-12, "{}", i.pgv_mps);
        let ia = std::f64::consts::PI / (2.0 * G) * (0.98 + 2.0 * 0.01 / 3.0);
        assert!((i.arias_mps - ia).abs() < 1e-12, "{} vs {ia}", i.arias_mps);
    }

    #[test]
    fn pga_scaling_refuses_bad_targets_and_zero_records() {
        let g = crate::record::resolve("elcentro").unwrap();
        let f = factor_for_pga(&g, 0.3).unwrap();
        assert!(((g.pga_g() * f) - 0.3).abs() < 1e-12);
        for bad in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(factor_for_pga(&g, bad).is_err(), "{bad}");
        }
        let z = GroundMotion::new("zero", 0.01, vec![0.0; 10], "test").unwrap();
        let e = factor_for_pga(&z, 0.2).unwrap_err();
        assert!(e.to_string().contains("PGA is zero"), "{e}");
    }
}
