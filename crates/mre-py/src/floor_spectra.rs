//! `SimulationResult.floor_spectra()`: the floor response spectra of a run (the 5 %-damped
//! pseudo-acceleration spectrum of each floor's absolute acceleration), computed by the Rust
//! code that writes `floor_spectra.csv` for `mre-sim run` / `compare` (default grid: 60
//! periods log-spaced from 0.02 to 5 s).

use mre_sim::floor_spectrum::{default_floor_spectra, floor_spectra, ZETA};
use mre_sim::sim::Trace;
use numpy::{IntoPyArray, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{opt, or};
use crate::batch::column;
use crate::errors::{value_error, IntoPy};

/// Most periods (each is a pass over the run).
const MAX_PERIODS: usize = 10_000;

/// The floor spectra of a run given as arrays: `time` (s) `(n,)`, `ground_accel` (m/s²)
/// `(n,)`, `acceleration` (absolute, m/s²) `(n, floors)`; `periods` (s) default the CLI's
/// grid, `zeta` default 0.05. Returns `periods_s`, `zeta`, `ground_psa_mps2` `(n_periods,)`
/// and `floor_psa_mps2` `(n_periods, floors)` (m/s²).
#[pyfunction]
#[pyo3(name = "_floor_spectra", signature = (time, ground_accel, acceleration, periods = None, zeta = None))]
pub fn floor_spectra_raw<'py>(
    py: Python<'py>,
    time: PyReadonlyArrayDyn<'py, f64>,
    ground_accel: PyReadonlyArrayDyn<'py, f64>,
    acceleration: PyReadonlyArrayDyn<'py, f64>,
    periods: Option<&Bound<'py, PyAny>>,
    zeta: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = time.as_array().len();
    let acc = acceleration.as_array();
    let floors = match acc.ndim() {
        2 => acc.shape()[1],
        _ => {
            return Err(value_error(format!(
                "acceleration has shape {:?}; expected (n_steps, n_floors)",
                acc.shape()
            )))
        }
    };
    let trace = Trace {
        floors,
        t: column("time", &time, n, 1)?,
        ag: column("ground_accel", &ground_accel, n, 1)?,
        a: column("acceleration", &acceleration, n, floors)?,
        ..Default::default()
    };
    let periods: Option<Vec<f64>> = opt("periods", periods)?;
    let zeta: Option<f64> = match zeta {
        Some(z) if !z.is_none() => Some(or("zeta", Some(z), ZETA)?),
        _ => None,
    };
    if periods
        .as_ref()
        .is_some_and(|p| p.len() > MAX_PERIODS || p.is_empty())
    {
        return Err(value_error(format!(
            "periods must hold 1 to {MAX_PERIODS} periods (s), got {}",
            periods.as_ref().map_or(0, Vec::len)
        )));
    }
    let s = py
        .detach(|| match (&periods, zeta) {
            (None, None) => default_floor_spectra(&trace),
            (p, z) => {
                let grid = p.clone().unwrap_or_else(|| {
                    mre_sim::intensity::log_periods(
                        mre_sim::floor_spectrum::T_MIN_S,
                        mre_sim::floor_spectrum::T_MAX_S,
                        mre_sim::floor_spectrum::N_PERIODS,
                    )
                });
                floor_spectra(&trace, &grid, z.unwrap_or(ZETA))
            }
        })
        .py_err(py)?;
    let k = s.periods_s.len();
    let mut flat = Vec::with_capacity(k * floors);
    for j in 0..k {
        for f in &s.floors_mps2 {
            flat.push(f[j]);
        }
    }
    let grid = numpy::ndarray::Array2::from_shape_vec((k, floors), flat)
        .map_err(|e| value_error(format!("floor spectra: {e}")))?;
    let d = PyDict::new(py);
    d.set_item("periods_s", s.periods_s.into_pyarray(py))?;
    d.set_item("zeta", s.zeta)?;
    d.set_item("ground_psa_mps2", s.ground_mps2.into_pyarray(py))?;
    d.set_item("floor_psa_mps2", grid.into_pyarray(py))?;
    Ok(d)
}
