//! Identification from Python: `mre.identify` over `mre_fit::identify` (bounded linear least
//! squares by default, or the article's hybrid GA + Levenberg–Marquardt, DESIGN §5.4), reading
//! bench tests in the `tests.csv` format.

use std::path::PathBuf;

use mre_fit::campaign::read_tests_csv;
use mre_fit::identify::{identify, Bounds, IdentifyMethod, IdentifySettings};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config::dict_to_table;
use crate::errors::{error_chain, value_error, Failure, FileError, IntoPy};

/// The GA's box: `None` (the default box), a TOML file or a dict `{"k0": [lo, hi], …}` (SI).
fn bounds(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Bounds> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Bounds::default());
    };
    let (text, origin) = if let Ok(d) = obj.cast::<PyDict>() {
        let t = dict_to_table("bounds", d)?;
        let text = toml::to_string(&t).map_err(|e| value_error(format!("bounds: {e}")))?;
        (text, "bounds dict".to_string())
    } else {
        let path: PathBuf = obj
            .extract()
            .map_err(|_| value_error("bounds must be None, a TOML path or a dict"))?;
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
    data: PathBuf,
    method: Option<&str>,
    seed: Option<u64>,
    population: Option<usize>,
    generations: Option<usize>,
    estimate_velocity: Option<bool>,
    velocity_window: Option<usize>,
    bounds: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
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
    py.detach(move || -> Result<String, Failure> {
        let tests = read_tests_csv(&data)?;
        let id = identify(&tests, &s, seed).map_err(|e| {
            Failure::context(&format!("identification from {}", data.display()), &e)
        })?;
        Ok(serde_json::to_string(&id.result)?)
    })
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
