//! Beyond finiteness and sign: refuse what is physically impossible or numerically unstable,
//! warn where a value is legal but implausible (DESIGN §2–§4).
//!
//! [`check`] runs once when a [`Scenario`](crate::scenario::Scenario) is built, before any
//! step is taken. Its refusals are [`Error::Config`] naming the key; its warnings are kept in
//! the scenario, printed on stderr by the CLI and written to `summary.json` (`warnings`).
//!
//! The numerical check: classical RK4 is stable for an undamped mode of angular frequency ω
//! while ω·dt ≤ 2√2 ≈ 2.83 (and for a real, damping-dominated eigenvalue λ while |λ|·dt ≤
//! 2.79). A run whose plant step exceeds [`RK4_REFUSE`] on the stiffest mode would "diverge"
//! for numerical reasons alone, so it is refused as such, before running; a divergence of an
//! accepted run is then a physical one (negative stiffness, a stroke past the stop).

use mre_model::ShearBuilding;

use crate::config::Config;
use crate::error::{Error, Result};
use crate::record::GroundMotion;

/// ω·dt (or |λ|·dt) above which the plant step is refused: inside RK4's stability limit
/// (2.79 on the real axis, 2.83 on the imaginary one) with a margin.
pub const RK4_REFUSE: f64 = 2.5;
/// ω·dt above which a warning says the step resolves the highest mode poorly (under about
/// 12 steps per period).
pub const RK4_WARN: f64 = 0.5;
/// A record step (s) beyond which the record is suspect (accelerographs sample at 0.005–0.02 s).
pub const MAX_PLAUSIBLE_RECORD_DT_S: f64 = 0.05;
/// A record duration (s) beyond which the record is suspect (strong motion lasts minutes).
pub const MAX_PLAUSIBLE_RECORD_S: f64 = 600.0;
/// Floor masses outside this range (kg) are implausible for a cabinet or a building storey.
pub const PLAUSIBLE_MASS_KG: [f64; 2] = [0.1, 1e7];
/// A peak ground acceleration (g) beyond which the scaled record is implausible.
pub const MAX_PLAUSIBLE_PGA_G: f64 = 3.0;

/// Checks a scenario's settings against its (scaled, truncated) record; returns the warnings.
pub fn check(cfg: &Config, record: &GroundMotion, duration_s: f64) -> Result<Vec<String>> {
    let mut warnings = check_model(cfg, "")?;
    if record.dt > MAX_PLAUSIBLE_RECORD_DT_S {
        warnings.push(format!(
            "record {}: time step {} s is longer than any accelerograph's (0.005 to 0.02 s); \
             is its time column in ms but labelled as s?",
            record.name, record.dt
        ));
    }
    if record.duration() > MAX_PLAUSIBLE_RECORD_S {
        warnings.push(format!(
            "record {}: {:.0} s long, longer than strong motion lasts ({MAX_PLAUSIBLE_RECORD_S} s); \
             check its time step or time unit",
            record.name,
            record.duration()
        ));
    }
    let pga = record.pga_g();
    if pga == 0.0 {
        warnings.push(format!(
            "record {}: every acceleration is zero (nothing will move)",
            record.name
        ));
    } else if pga > MAX_PLAUSIBLE_PGA_G {
        warnings.push(format!(
            "record {}: PGA {pga:.2} g as run is beyond any recorded earthquake ({MAX_PLAUSIBLE_PGA_G} g); \
             check record.scale / record.pga_g and the unit of the record",
            record.name
        ));
    }
    let _ = duration_s;
    Ok(warnings)
}

/// The checks of [`check`] that concern the model alone, for the plant as built (`[plant]`):
/// `plant_cfg` is the configuration with the overrides applied
/// ([`PlantConfig::apply`](crate::imperfect::PlantConfig::apply)). Refusals and warnings name
/// the `plant.` keys, so that an override gets exactly the refusals of the nominal model
/// (negative damping, softening inside the envelope, a time step too long for its modes).
pub fn check_plant(plant_cfg: &Config) -> Result<Vec<String>> {
    check_model(plant_cfg, "plant.")
}

/// A current limit (A) beyond which `limits.i_max` is refused: c(I) and k(I) of the
/// article's quadratic/linear laws are meaningless (and overflow) far beyond the coil's
/// rating (6 A, Table 1 of the article); 100 A is more than any MR coil of this size takes.
pub const MAX_I_MAX_A: f64 = 100.0;

/// An error of building the plant's model (`[plant]` applied) renamed to its `plant.`
/// section, so that the message does not blame the nominal `[structure]`/`[isolator]`/`[btu]`.
pub fn in_plant(e: Error) -> Error {
    match e {
        Error::Model { section, source } => Error::Model {
            section: match section {
                "structure" => "plant.structure",
                "isolator" => "plant.isolator",
                "btu" => "plant.btu",
                other => other,
            },
            source,
        },
        other => other,
    }
}

/// The model checks; `prefix` is prepended to every key (`""` or `"plant."`).
fn check_model(cfg: &Config, prefix: &str) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    check_isolator(cfg, prefix)?;
    for (i, &m) in cfg.structure.masses.iter().enumerate() {
        if !(PLAUSIBLE_MASS_KG[0]..=PLAUSIBLE_MASS_KG[1]).contains(&m) {
            warnings.push(format!(
                "{prefix}structure.masses[{i}] = {m:e} kg is implausible for a floor (expected {:e} to {:e} kg)",
                PLAUSIBLE_MASS_KG[0], PLAUSIBLE_MASS_KG[1]
            ));
        }
    }
    let (rate, what) = stiffest_rate(cfg)?;
    let whose = if prefix.is_empty() {
        "the structure's"
    } else {
        "the plant's ([plant])"
    };
    let wdt = rate * cfg.sim.dt;
    if !wdt.is_finite() || wdt > RK4_REFUSE {
        return Err(Error::config(
            "sim.dt",
            format!(
                "numerical instability: dt = {} s is too long for RK4 on {whose} {what} \
                 ({rate:.4e} rad/s, ω·dt = {wdt:.3} > {RK4_REFUSE}; RK4 is unstable beyond 2.8); \
                 use dt <= {:.3e} s, or check the {prefix}structure masses, stiffnesses and dampings",
                cfg.sim.dt,
                RK4_REFUSE / rate
            ),
        ));
    }
    if wdt > RK4_WARN {
        warnings.push(format!(
            "sim.dt = {} s resolves {whose} {what} ({:.1} Hz) poorly (ω·dt = {wdt:.2}); \
             dt <= {:.2e} s is advised",
            cfg.sim.dt,
            rate / std::f64::consts::TAU,
            RK4_WARN / rate
        ));
    }
    Ok(warnings)
}

/// Sample period (s) of the network compiled in (`data/nn_inverse.json`).
pub const DEFAULT_NN_SAMPLE_PERIOD_S: f64 = 5e-3;

/// A network-inverse controller (`mpc-nn…`) run at a control period other than the one its
/// network was trained at: its delayed input x(t − Ts) would be a different signal, so the
/// run is refused. The period of a weights file is `architecture.sample_period_s`; a file that
/// cannot be read is left to the controller's own (more precise) error.
pub fn check_nn_period(cfg: &Config, controller: &str) -> Result<()> {
    if !controller.starts_with(mre_control::registry::MPC_NN) {
        return Ok(());
    }
    let (period, from) = match &cfg.controllers.nn.weights {
        None => (
            DEFAULT_NN_SAMPLE_PERIOD_S,
            "the shipped network".to_string(),
        ),
        Some(p) => match mre_control::nn::NnWeights::load(p) {
            Ok(w) => (w.architecture.sample_period_s, p.display().to_string()),
            Err(_) => return Ok(()),
        },
    };
    let ts = cfg.sim.ts;
    if ((ts - period) / period).abs() > 1e-6 {
        return Err(Error::config(
            "sim.ts",
            format!(
                "controller {controller}: the network ({from}) was trained at a sample period of \
                 {period} s but would run at ts = {ts} s; retrain it at this period \
                 (mre-sim campaign/train) or run at ts = {period}"
            ),
        ));
    }
    Ok(())
}

/// Impossible isolator parameters: a damping c(I) or a stiffness k(I) that is negative for
/// some current in [0, i_max], or a tangent stiffness at 0 A that is negative inside the
/// identification envelope.
fn check_isolator(cfg: &Config, prefix: &str) -> Result<()> {
    let p = &cfg.isolator;
    let l = &cfg.limits;
    if l.i_max > MAX_I_MAX_A {
        return Err(Error::config(
            "limits.i_max",
            format!(
                "{:e} A is beyond any coil of this kind (the article's is rated 6 A); at most \
                 {MAX_I_MAX_A} A is accepted",
                l.i_max
            ),
        ));
    }
    let grid = (0..=60).map(|k| l.i_max * k as f64 / 60.0);
    for i in grid {
        let c = p.sigma0 + p.sigma1 * i + p.sigma2 * i * i;
        if c.is_nan() || c < 0.0 {
            return Err(Error::config(
                format!("{prefix}isolator.sigma0/sigma1/sigma2"),
                format!(
                    "negative damping: c(I) = σ0 + σ1·I + σ2·I² = {c:.4e} N·s/m at I = {i:.2} A \
                     (within 0..i_max = {} A); a passive elastomer cannot generate energy",
                    l.i_max
                ),
            ));
        }
        let k = p.k0 + p.k1 * i;
        if k.is_nan() || k <= 0.0 {
            return Err(Error::config(
                format!("{prefix}isolator.k0/k1"),
                format!("stiffness k(I) = k0 + k1·I = {k:.4e} N/m at I = {i:.2} A is not positive"),
            ));
        }
    }
    let e = l.envelope_m;
    let kt = p.k0 + 3.0 * p.alpha0 * e * e;
    if kt.is_nan() || kt < 0.0 {
        return Err(Error::config(
            format!("{prefix}isolator.alpha0"),
            format!(
                "tangent stiffness k0 + 3·α0·x² = {kt:.4e} N/m is negative at x = {e} m, inside \
                 the identification envelope (limits.envelope_m), even at 0 A"
            ),
        ));
    }
    Ok(())
}

/// The largest eigenvalue rate (rad/s) the plant can have, and what it belongs to: the
/// highest undamped mode (fixed base, or on the isolator at its stiffest tangent inside the
/// envelope) or a damping rate c/m of a floor.
fn stiffest_rate(cfg: &Config) -> Result<(f64, &'static str)> {
    fn modes<const N: usize>(cfg: &Config) -> Result<f64> {
        let b: ShearBuilding<f64, N> = cfg.building::<N>()?;
        let p = &cfg.isolator;
        let e = cfg.limits.envelope_m;
        let i = cfg.limits.i_max;
        let k_iso = [0.0, i]
            .into_iter()
            .map(|i| {
                let a = p.alpha0 + p.alpha1 * i + p.alpha2 * i * i;
                p.k0 + p.k1 * i + 3.0 * a.max(0.0) * e * e
            })
            .fold(0.0f64, f64::max);
        let hi = |f: [f64; N]| f.iter().copied().fold(0.0f64, f64::max);
        Ok(std::f64::consts::TAU
            * hi(b.modal_frequencies_hz()).max(hi(b.modal_frequencies_with_base_hz(k_iso))))
    }
    let n = cfg.structure.masses.len();
    let omega = match n {
        1 => modes::<1>(cfg)?,
        2 => modes::<2>(cfg)?,
        3 => modes::<3>(cfg)?,
        4 => modes::<4>(cfg)?,
        5 => modes::<5>(cfg)?,
        6 => modes::<6>(cfg)?,
        _ => return Ok((0.0, "highest mode")),
    };
    // Damping rates: each floor's dampers (storey below and above) over its mass.
    let s = &cfg.structure;
    let c_iso = {
        let p = &cfg.isolator;
        let i = cfg.limits.i_max;
        p.sigma0.max(p.sigma0 + p.sigma1 * i + p.sigma2 * i * i)
    };
    let mut damp = 0.0f64;
    for k in 0..n {
        let below = s.damping.get(k).copied().unwrap_or(0.0).max(c_iso);
        let above = s.damping.get(k + 1).copied().unwrap_or(0.0);
        damp = damp.max((below + above) / s.masses[k]);
    }
    Ok(if damp > omega {
        (damp, "damping rate c/m")
    } else {
        (omega, "highest natural frequency")
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn elcentro() -> GroundMotion {
        crate::record::resolve("elcentro").unwrap()
    }

    #[test]
    fn defaults_pass_without_warnings() {
        let w = check(&Config::default(), &elcentro(), 53.7).unwrap();
        assert!(w.is_empty(), "{w:?}");
    }

    #[test]
    fn a_tiny_floor_mass_is_refused_as_numerical_instability() {
        let mut cfg = Config::default();
        cfg.structure.masses[2] = 1e-30;
        let e = check(&cfg, &elcentro(), 10.0).unwrap_err().to_string();
        assert!(e.starts_with("sim.dt: numerical instability"), "{e}");
    }

    #[test]
    fn a_long_step_is_refused_and_a_coarse_one_warned() {
        let mut cfg = Config::default();
        cfg.sim.dt = 0.05;
        cfg.sim.ts = 0.05;
        let e = check(&cfg, &elcentro(), 10.0).unwrap_err().to_string();
        assert!(e.contains("too long for RK4"), "{e}");
        cfg.sim.dt = 0.01;
        cfg.sim.ts = 0.01;
        let w = check(&cfg, &elcentro(), 10.0).unwrap();
        assert!(w.iter().any(|w| w.contains("poorly")), "{w:?}");
    }

    #[test]
    fn negative_damping_and_softening_inside_the_envelope_are_refused() {
        let mut cfg = Config::default();
        cfg.isolator.sigma2 = -100.0;
        let e = check(&cfg, &elcentro(), 10.0).unwrap_err().to_string();
        assert!(e.contains("negative damping"), "{e}");
        let mut cfg = Config::default();
        cfg.isolator.alpha0 = -1e12;
        let e = check(&cfg, &elcentro(), 10.0).unwrap_err().to_string();
        assert!(e.contains("inside the identification envelope"), "{e}");
    }

    #[test]
    fn a_record_in_ms_labelled_as_s_is_warned() {
        let g = GroundMotion::new("ms", 20.0, vec![0.0, 1.0, -1.0, 0.5], "test").unwrap();
        let w = check(&Config::default(), &g, 60.0).unwrap();
        assert!(w.iter().any(|w| w.contains("time column in ms")), "{w:?}");
    }
}
