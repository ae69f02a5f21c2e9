//! Huge but finite settings (issue 21, class 6): a value that passes "finite and positive"
//! can still be absurd by many orders of magnitude (a noise of 10³⁰⁰ m, a coil time constant
//! of 10³⁰⁰ s, a slew of 10⁻³⁰⁰ A/s) and run to nonsense with exit 0. Each bound here is far
//! outside what any cabinet-scale test of the article could use and is refused with the key
//! and the value; values merely unusual are warned (stderr and `summary.json` `warnings`).

use crate::config::Config;
use crate::error::{Error, Result};

/// Largest target PGA accepted (g): recorded peaks stay below about 4 g
/// (Tarzana, Northridge 1994: 1.8 g; the 2008 Iwate-Miyagi record: 4.4 g); 10 g leaves room for
/// deliberate overload studies.
pub const MAX_TARGET_PGA_G: f64 = 10.0;

/// Largest BTU rolling coefficient accepted (–). Ball transfer units roll at μ ≈ 0.001–0.01
/// (the nominal 0.01, DESIGN §2); μ ≥ 1 is not rolling but gripping.
pub const MAX_BTU_MU: f64 = 1.0;
/// A rolling coefficient above this (–) is warned as implausible.
pub const WARN_BTU_MU: f64 = 0.1;

/// Largest mechanical stop accepted (m): the cabinet isolator's stroke is tens of mm
/// (DESIGN §3: 50 mm); a stop of 1 m or more no longer stops anything the model describes.
pub const MAX_STOP_STROKE_M: f64 = 1.0;

/// Largest coil time constant L/R accepted (s). MR coils of this size have L/R of 10–100 ms
/// (DESIGN §10); 10 s is slower than the whole strong motion of most records.
pub const MAX_COIL_TAU_S: f64 = 10.0;
/// A coil time constant above this (s) is warned: the coil cannot follow the control period.
pub const WARN_COIL_TAU_S: f64 = 1.0;

/// Smallest non-zero slew rate accepted (A/s): at 10⁻³ A/s the coil takes 100 min to reach
/// the nominal 6 A.
pub const MIN_COIL_SLEW_A_PER_S: f64 = 1e-3;

/// Noise and bias larger than this many times the channel's full scale are refused (the
/// measurement is then noise alone); larger than the full scale, warned.
pub const MAX_NOISE_OVER_RANGE: f64 = 1000.0;

/// Refuses a target PGA (`key` names the setting) that is not a positive finite number of g
/// or exceeds [`MAX_TARGET_PGA_G`].
pub fn check_level(key: &str, level_g: f64) -> Result<()> {
    if !(level_g.is_finite() && level_g > 0.0) {
        return Err(Error::config(
            key,
            format!("a target PGA must be a positive finite number of g, got {level_g}"),
        ));
    }
    if level_g > MAX_TARGET_PGA_G {
        return Err(Error::config(
            key,
            format!(
                "a target PGA of {level_g:e} g is beyond any recorded earthquake; at most \
                 {MAX_TARGET_PGA_G} g is accepted"
            ),
        ));
    }
    Ok(())
}

/// The magnitude checks of a scenario's settings; refusals name the key and the value,
/// the returned strings are warnings.
pub fn check(cfg: &Config) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    if let Some(l) = cfg.record.pga_g {
        check_level("record.pga_g", l)?;
    }
    for (key, mu) in [
        ("btu.mu", Some(cfg.btu.mu)),
        ("plant.btu.mu", cfg.plant.btu.mu),
    ] {
        let Some(mu) = mu else { continue };
        if mu >= MAX_BTU_MU {
            return Err(Error::config(
                key,
                format!(
                    "a rolling coefficient of {mu:e} is not rolling (ball transfer units roll at \
                     0.001 to 0.01); below {MAX_BTU_MU} is accepted"
                ),
            ));
        }
        if mu > WARN_BTU_MU {
            warnings.push(format!(
                "{key} = {mu} is implausible for ball transfer units (0.001 to 0.01)"
            ));
        }
    }
    let stop = cfg.sim.stop_stroke_m;
    if stop > MAX_STOP_STROKE_M {
        return Err(Error::config(
            "sim.stop_stroke_m",
            format!(
                "a mechanical stop at {stop:e} m stops nothing (the isolator's stroke is tens of \
                 mm); at most {MAX_STOP_STROKE_M} m is accepted"
            ),
        ));
    }
    let tau = cfg.coil.tau_s;
    if tau > MAX_COIL_TAU_S {
        return Err(Error::config(
            "coil.tau_s",
            format!(
                "a coil time constant of {tau:e} s is beyond any MR coil (10 to 100 ms); at most \
                 {MAX_COIL_TAU_S} s is accepted"
            ),
        ));
    }
    if tau > WARN_COIL_TAU_S {
        warnings.push(format!(
            "coil.tau_s = {tau} s: the coil cannot follow a control period of {} s",
            cfg.sim.ts
        ));
    }
    let slew = cfg.coil.slew_a_per_s;
    if slew != 0.0 && slew < MIN_COIL_SLEW_A_PER_S {
        return Err(Error::config(
            "coil.slew_a_per_s",
            format!(
                "a slew rate of {slew:e} A/s never moves the current ({} A would take {:.1e} s); \
                 at least {MIN_COIL_SLEW_A_PER_S} A/s is accepted (0: no limit)",
                cfg.limits.i_max,
                cfg.limits.i_max / slew
            ),
        ));
    }
    let s = &cfg.sensors;
    for (key, v, range, range_key) in [
        ("sensors.noise_x_m", s.noise_x_m, s.range_x_m, "range_x_m"),
        (
            "sensors.noise_v_mps",
            s.noise_v_mps,
            s.range_v_mps,
            "range_v_mps",
        ),
        (
            "sensors.noise_ag_mps2",
            s.noise_ag_mps2,
            s.range_ag_mps2,
            "range_ag_mps2",
        ),
        ("sensors.bias_x_m", s.bias_x_m, s.range_x_m, "range_x_m"),
        (
            "sensors.bias_v_mps",
            s.bias_v_mps,
            s.range_v_mps,
            "range_v_mps",
        ),
        (
            "sensors.bias_ag_mps2",
            s.bias_ag_mps2,
            s.range_ag_mps2,
            "range_ag_mps2",
        ),
    ] {
        let ratio = v.abs() / range;
        if ratio > MAX_NOISE_OVER_RANGE {
            return Err(Error::config(
                key,
                format!(
                    "{v:e} is {ratio:.1e} times the channel's full scale (sensors.{range_key} = \
                     {range}): the measurement would be noise alone; at most \
                     {MAX_NOISE_OVER_RANGE} times is accepted"
                ),
            ));
        }
        if ratio > 1.0 {
            warnings.push(format!(
                "{key} = {v} exceeds the channel's full scale (sensors.{range_key} = {range})"
            ));
        }
    }
    Ok(warnings)
}
