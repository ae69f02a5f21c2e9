//! `mre.load_result`'s reader of `timeseries.csv`: the Rust reader
//! ([`mre_sim::timeseries::read_timeseries`]), so that Python accepts and refuses a file as
//! Rust does, with the same messages.

use std::path::{Path, PathBuf};

use mre_sim::timeseries::{read_timeseries, TimeseriesError};
use pyo3::prelude::*;

use crate::args::arg;
use crate::arrays::rows_to_array;
use crate::errors::{Failure, FileCause};

impl FileCause for TimeseriesError {
    fn file_cause(&self) -> Option<(&Path, &std::io::Error)> {
        match self {
            TimeseriesError::Io { path, source } => Some((path, source)),
            _ => None,
        }
    }
}

/// `_read_timeseries(path, floors) -> ndarray (steps, 3·floors + 5)`: the columns of
/// `timeseries.csv` in file order, NaN where an optional cell is empty. Raises `MreError`
/// naming the file and line for a malformed file, `MreFileError` for one that cannot be read.
#[pyfunction]
#[pyo3(name = "_read_timeseries")]
pub fn read_timeseries_raw<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    floors: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let path: PathBuf = arg("path", path)?;
    let tr = read_timeseries(&path, floors).map_err(|e| Failure::of(&e).to_py(py))?;
    let n = tr.floors;
    let cols = 3 * n + 5;
    let mut flat = Vec::with_capacity(tr.t.len() * cols);
    for k in 0..tr.t.len() {
        flat.extend([tr.t[k], tr.ag[k]]);
        flat.extend_from_slice(tr.x_row(k));
        flat.extend_from_slice(tr.v_row(k));
        flat.extend_from_slice(tr.a_row(k));
        for o in [tr.current[k], tr.f_desired[k], tr.f_isolator[k]] {
            flat.push(o.unwrap_or(f64::NAN));
        }
    }
    Ok(rows_to_array(py, &flat, cols))
}
