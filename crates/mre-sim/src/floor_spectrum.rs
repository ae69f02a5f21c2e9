//! Floor response spectra: the 5 %-damped pseudo-acceleration spectrum of each floor's
//! absolute acceleration, i.e. what a light piece of equipment of period T bolted to that
//! floor feels (the spectrum code of the records, [`crate::intensity::spectrum`], with the
//! floor motion as its input). What equipment engineers read off a run.

use std::path::Path;

use crate::error::{Error, Result};
use crate::record::GroundMotion;
use crate::sim::Trace;

/// Damping ratio of the equipment oscillator (5 %, the usual design value).
pub const ZETA: f64 = 0.05;
/// Shortest period (s) of the default grid.
pub const T_MIN_S: f64 = 0.02;
/// Longest period (s) of the default grid.
pub const T_MAX_S: f64 = 5.0;
/// Periods of the default grid (log-spaced).
pub const N_PERIODS: usize = 60;

/// The floor response spectra of one run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FloorSpectra {
    /// Periods (s).
    pub periods_s: Vec<f64>,
    /// Damping ratio.
    pub zeta: f64,
    /// Pseudo-acceleration (m/s²) of the ground (the record as run), per period.
    pub ground_mps2: Vec<f64>,
    /// Pseudo-acceleration (m/s²) per floor (bottom first), per period.
    pub floors_mps2: Vec<Vec<f64>>,
}

/// The time step of a trace (s), checked uniform enough to feed the exact recurrence.
fn trace_dt(trace: &Trace) -> Result<f64> {
    if trace.t.len() < 2 {
        return Err(Error::Input(format!(
            "floor spectra: the run has {} samples; at least 2 are needed",
            trace.t.len()
        )));
    }
    let dt = trace.t[1] - trace.t[0];
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::Input(format!(
            "floor spectra: time step {dt} s of the run is not positive"
        )));
    }
    Ok(dt)
}

/// The spectra of the floors' absolute accelerations and of the ground, at `periods` (s),
/// damping ratio `zeta`. A run that diverged is cut at its first non-finite sample.
pub fn floor_spectra(trace: &Trace, periods: &[f64], zeta: f64) -> Result<FloorSpectra> {
    let dt = trace_dt(trace)?;
    if let Some(t) = periods.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
        return Err(Error::Input(format!(
            "floor spectra: period {t} s must be finite and positive"
        )));
    }
    if !(zeta.is_finite() && (0.0..1.0).contains(&zeta)) {
        return Err(Error::Input(format!(
            "floor spectra: damping ratio {zeta} must lie in [0, 1)"
        )));
    }
    let finite_len = (0..trace.floors)
        .map(|i| trace.a_floor(i).take_while(|a| a.is_finite()).count())
        .chain(std::iter::once(
            trace.ag.iter().take_while(|a| a.is_finite()).count(),
        ))
        .min()
        .unwrap_or(0)
        .max(1);
    let spec = |name: String, a: Vec<f64>| -> Result<Vec<f64>> {
        let g = GroundMotion::new(name, dt, a, "closed-loop run")?;
        Ok(crate::intensity::spectrum(&g, periods, zeta))
    };
    let ground = spec("ground".into(), trace.ag[..finite_len].to_vec())?;
    let floors = (0..trace.floors)
        .map(|i| {
            spec(
                format!("floor {}", i + 1),
                trace.a_floor(i).take(finite_len).collect(),
            )
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(FloorSpectra {
        periods_s: periods.to_vec(),
        zeta,
        ground_mps2: ground,
        floors_mps2: floors,
    })
}

/// [`floor_spectra`] on the default grid ([`T_MIN_S`]…[`T_MAX_S`], [`N_PERIODS`], [`ZETA`]).
pub fn default_floor_spectra(trace: &Trace) -> Result<FloorSpectra> {
    let periods = crate::intensity::log_periods(T_MIN_S, T_MAX_S, N_PERIODS);
    floor_spectra(trace, &periods, ZETA)
}

/// Writes `floor_spectra.csv`: `period_s, ground_psa_mps2, floor1_psa_mps2, …`.
pub fn write_csv(path: &Path, s: &FloorSpectra) -> Result<()> {
    let mut text = String::from("period_s,ground_psa_mps2");
    for i in 0..s.floors_mps2.len() {
        text.push_str(&format!(",floor{}_psa_mps2", i + 1));
    }
    text.push('\n');
    for (k, t) in s.periods_s.iter().enumerate() {
        text.push_str(&format!("{t},{}", s.ground_mps2[k]));
        for f in &s.floors_mps2 {
            text.push_str(&format!(",{}", f[k]));
        }
        text.push('\n');
    }
    crate::atomic::write_text(path, &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace_of(dt: f64, ag: Vec<f64>, floors: Vec<Vec<f64>>) -> Trace {
        let n = ag.len();
        let nf = floors.len();
        let mut a = vec![0.0; n * nf];
        for (i, f) in floors.iter().enumerate() {
            for k in 0..n {
                a[k * nf + i] = f[k];
            }
        }
        Trace {
            floors: nf,
            t: (0..n).map(|k| k as f64 * dt).collect(),
            ag,
            x: vec![0.0; n * nf],
            v: vec![0.0; n * nf],
            a,
            current: vec![None; n],
            f_desired: vec![None; n],
            f_isolator: vec![None; n],
        }
    }

    #[test]
    fn a_rigid_floor_has_the_ground_spectrum_and_a_quiet_floor_none() {
        // Floor 1 moves with the ground (rigid), floor 2 does not move at all.
        let dt = 0.01;
        let ag: Vec<f64> = (0..1000)
            .map(|k| (2.0 * std::f64::consts::PI * 1.3 * k as f64 * dt).sin())
            .collect();
        let tr = trace_of(dt, ag.clone(), vec![ag.clone(), vec![0.0; 1000]]);
        let s = floor_spectra(&tr, &[0.1, 0.77, 2.0], 0.05).unwrap();
        assert_eq!(s.floors_mps2[0], s.ground_mps2);
        assert!(s.floors_mps2[1].iter().all(|v| *v == 0.0));
        // Resonance (T = 1/1.3 s): the 5 %-damped oscillator amplifies a sine well above
        // its amplitude (steady state 1/(2ζ) = 10; 10 s of build-up reach most of it).
        assert!(s.ground_mps2[1] > 5.0, "{:?}", s.ground_mps2);
        // A stiff oscillator follows its base: PSA → peak acceleration (1 m/s²).
        let stiff = floor_spectra(&tr, &[0.01], 0.05).unwrap();
        assert!(
            (stiff.ground_mps2[0] - 1.0).abs() < 0.05,
            "{:?}",
            stiff.ground_mps2
        );
    }

    #[test]
    fn bad_periods_and_damping_are_refused() {
        let tr = trace_of(0.01, vec![0.0; 10], vec![vec![0.0; 10]]);
        for bad in [0.0, -1.0, f64::NAN] {
            let e = floor_spectra(&tr, &[bad], 0.05).unwrap_err();
            assert!(e.to_string().contains("period"), "{e}");
        }
        let e = floor_spectra(&tr, &[1.0], 1.5).unwrap_err();
        assert!(e.to_string().contains("damping"), "{e}");
        let short = trace_of(0.01, vec![0.0], vec![vec![0.0]]);
        assert!(floor_spectra(&short, &[1.0], 0.05).is_err());
    }
}
