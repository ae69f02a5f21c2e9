//! Identification from Python: `mre.identify` over `mre_fit::identify` (hybrid GA +
//! Levenberg–Marquardt, DESIGN §5.4), reading bench tests in the `tests.csv` format.

use std::path::PathBuf;

use mre_fit::campaign::read_tests_csv;
use mre_fit::identify::{identify, Bounds, IdentifySettings};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config::dict_to_table;
use crate::errors::{value_error, FileError, IntoPy};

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
            .map_err(|source| {
                anyhow::Error::new(FileError {
                    path: path.clone(),
                    source,
                })
            })
            .py_err(py)?;
        (text, path.display().to_string())
    };
    Bounds::from_toml(&text).map_err(|e| value_error(format!("{origin}: {e}")))
}

/// Identifies the eight parameters from a `tests.csv` file; returns the `params.json` text
/// (parameters at the top level, `std_error`, `report`), as `mre-sim identify` writes it.
#[pyfunction]
#[pyo3(name = "_identify", signature = (data, seed = 1, population = None, generations = None,
    estimate_velocity = false, velocity_window = None, bounds = None))]
#[allow(clippy::too_many_arguments)]
pub fn identify_raw(
    py: Python<'_>,
    data: PathBuf,
    seed: u64,
    population: Option<usize>,
    generations: Option<usize>,
    estimate_velocity: bool,
    velocity_window: Option<usize>,
    bounds: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let mut s = IdentifySettings {
        bounds: self::bounds(py, bounds)?,
        estimate_velocity,
        ..Default::default()
    };
    if let Some(n) = population {
        s.ga.population = n;
    }
    if let Some(n) = generations {
        s.ga.generations = n;
    }
    s.velocity.half_window = velocity_window;
    py.detach(move || -> anyhow::Result<String> {
        let tests = read_tests_csv(&data)?;
        let id = identify(&tests, &s, seed)?;
        Ok(serde_json::to_string(&id.result)?)
    })
    .py_err(py)
}
