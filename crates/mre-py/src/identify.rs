//! Identification from Python: `mre.identify` over `mre_fit::identify` (bounded linear least
//! squares by default, or the article's hybrid GA + Levenberg–Marquardt, DESIGN §5.4), reading
//! bench tests in the `tests.csv` format.

use std::path::PathBuf;

use mre_fit::campaign::{generate, read_tests_csv, CampaignSettings};
use mre_fit::identify::{identify, Bounds, IdentifyMethod, IdentifySettings};
use mre_model::isolator::PARAM_NAMES;
use mre_model::IsolatorParams;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{arg, opt};
use crate::errors::{error_chain, value_error, Failure, FileError, IntoPy};
use crate::interrupt;

/// The GA's box: `None` (the default box), a TOML file or a dict `{"k0": [lo, hi], …}` (SI).
fn bounds(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Bounds> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Bounds::default());
    };
    if let Ok(d) = obj.cast::<PyDict>() {
        // Built from the dict itself: errors name the key, never a line of generated text.
        let mut b = Bounds::default();
        let (mut lo, mut hi) = (b.lo.to_array(), b.hi.to_array());
        for (k, v) in d.iter() {
            let key: String = arg("bounds key", &k)?;
            let Some(j) = PARAM_NAMES.iter().position(|n| *n == key) else {
                return Err(value_error(format!(
                    "bounds: unknown parameter `{key}` (expected one of {})",
                    PARAM_NAMES.join(", ")
                )));
            };
            let pair: Vec<f64> = arg(&format!("bounds[{key:?}]"), &v)?;
            let [l, h] = pair[..] else {
                return Err(value_error(format!(
                    "bounds[{key:?}] must be [lo, hi], got {} numbers",
                    pair.len()
                )));
            };
            (lo[j], hi[j]) = (l, h);
        }
        b.lo = IsolatorParams::from_array(lo);
        b.hi = IsolatorParams::from_array(hi);
        b.validate()
            .map_err(|e| value_error(format!("bounds: {}", error_chain(&e))))?;
        return Ok(b);
    }
    let (text, origin) = {
        let path: PathBuf = obj
            .extract()
            .map_err(|_| crate::args::type_error("bounds", "None, a TOML path or a dict", obj))?;
        let text = std::fs::read_to_string(&path)
            .map_err(|source| FileError {
                path: path.clone(),
                source,
            })
            .py_err(py)?;
        (text, path.display().to_string())
    };
    Bounds::from_toml(&text).map_err(|e| value_error(format!("{origin}: {}", error_chain(&e))))
}

/// Identifies the eight parameters from a `tests.csv` file; returns the `params.json` text
/// (parameters at the top level, `std_error`, `report`), as `mre-sim identify` writes it.
/// Options left `None` take Rust's defaults (`IdentifySettings::default()`: method
/// `linear`; GA seed 1), the ones `mre-sim identify` uses.
#[pyfunction]
#[pyo3(name = "_identify", signature = (data, method = None, seed = None, population = None,
    generations = None, estimate_velocity = None, velocity_window = None, bounds = None))]
#[allow(clippy::too_many_arguments)]
pub fn identify_raw(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    method: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    population: Option<&Bound<'_, PyAny>>,
    generations: Option<&Bound<'_, PyAny>>,
    estimate_velocity: Option<&Bound<'_, PyAny>>,
    velocity_window: Option<&Bound<'_, PyAny>>,
    bounds: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let data: PathBuf = arg("data", data)?;
    let method: Option<String> = opt("method", method)?;
    let seed: Option<u64> = opt("seed", seed)?;
    let population: Option<usize> = opt("population", population)?;
    let generations: Option<usize> = opt("generations", generations)?;
    let estimate_velocity: Option<bool> = opt("estimate_velocity", estimate_velocity)?;
    let velocity_window: Option<usize> = opt("velocity_window", velocity_window)?;
    let d = IdentifySettings::default();
    let method = match method {
        Some(m) => m
            .parse::<IdentifyMethod>()
            .map_err(|e| value_error(e.to_string()))?,
        None => d.method,
    };
    let mut s = IdentifySettings {
        method,
        bounds: self::bounds(py, bounds)?,
        estimate_velocity: estimate_velocity.unwrap_or(d.estimate_velocity),
        ..d
    };
    if let Some(n) = population {
        s.ga.population = n;
    }
    if let Some(n) = generations {
        s.ga.generations = n;
    }
    s.velocity.half_window = velocity_window;
    let seed = seed.unwrap_or(IDENTIFY_SEED);
    interrupt::run(py, move |_| -> Result<String, Failure> {
        let tests = read_tests_csv(&data)?;
        let id = identify(&tests, &s, seed).map_err(|e| {
            Failure::context(&format!("identification from {}", data.display()), &e)
        })?;
        Ok(serde_json::to_string(&id.result)?)
    })?
    .py_err(py)
}

/// The GA seed `mre-sim identify` uses by default.
pub const IDENTIFY_SEED: u64 = mre_fit::identify::DEFAULT_SEED;

/// The defaults of `identify`, from Rust (`IdentifySettings::default()`).
#[pyfunction]
#[pyo3(name = "_identify_defaults")]
pub fn identify_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = IdentifySettings::default();
    let out = PyDict::new(py);
    out.set_item("method", d.method.name())?;
    out.set_item("seed", IDENTIFY_SEED)?;
    out.set_item("population", d.ga.population)?;
    out.set_item("generations", d.ga.generations)?;
    out.set_item("estimate_velocity", d.estimate_velocity)?;
    out.set_item("velocity_window", d.velocity.half_window)?;
    Ok(out)
}

/// Synthesises the bench-test campaign into `out` (`tests.csv`, `inverse.csv`,
/// `campaign.json`), as `mre-sim campaign` does: `seed` (ChaCha8; same seed, same files),
/// the isolator's parameters (default the article's), force noise relative to each test's
/// amplitude (default the command line's 0.015), the preset (`"wide"`, the command line's
/// default, or `"article"`). Returns `(tests, samples, inverse rows)`.
#[pyfunction]
#[pyo3(name = "_campaign", signature = (out, seed = None, isolator = None, noise = None, preset = None))]
pub fn campaign(
    py: Python<'_>,
    out: &Bound<'_, PyAny>,
    seed: Option<&Bound<'_, PyAny>>,
    isolator: Option<&Bound<'_, PyAny>>,
    noise: Option<&Bound<'_, PyAny>>,
    preset: Option<&Bound<'_, PyAny>>,
) -> PyResult<(usize, usize, usize)> {
    let out: PathBuf = arg("out", out)?;
    let preset_name: String = crate::args::or("preset", preset, "wide".to_string())?;
    let base = CampaignSettings::preset(&preset_name).ok_or_else(|| {
        crate::errors::value_error(format!(
            "preset must be \"wide\" or \"article\", got {preset_name:?}"
        ))
    })?;
    let seed: u64 = crate::args::or("seed", seed, 1)?;
    let params = match isolator.filter(|o| !o.is_none()) {
        None => IsolatorParams::default(),
        Some(o) => *o
            .cast::<crate::model::PyIsolator>()
            .map_err(|_| crate::args::type_error("isolator", "an mre.Isolator", o))?
            .get()
            .iso
            .params(),
    };
    let settings = CampaignSettings {
        noise: crate::args::or("noise", noise, CAMPAIGN_NOISE)?,
        ..base
    };
    interrupt::run(py, move |_| -> Result<(usize, usize, usize), Failure> {
        let c = generate(&settings, &params, seed)?;
        c.write(&out)?;
        let samples = c.tests.iter().map(|t| t.len()).sum();
        Ok((c.tests.len(), samples, c.inverse.len()))
    })?
    .py_err(py)
}

/// The force noise `mre-sim campaign` uses by default (relative to each test's amplitude).
pub const CAMPAIGN_NOISE: f64 = 0.015;
