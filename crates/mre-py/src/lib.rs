//! # mre-py: the `mre` Python module (pyo3 + numpy), thin wrappers over the Rust crates
//!
//! No physics is written here: every number comes from `mre_model`, `mre_control` and
//! `mre_sim`. This crate builds the extension `mre._mre`; the Python package `mre`
//! (`python/mre/`) adds the result objects, pandas and matplotlib helpers. "DESIGN §n", here
//! and in the Python package, means section n of the project's design document,
//! `docs/design.md` in the repository.
//!
//! Table of contents:
//! - [`errors`]: Rust errors as `mre.MreError` (ValueError) and `mre.MreFileError` (OSError);
//! - [`arrays`]: broadcasting element-wise maps, finiteness checks, arrays out;
//! - [`record`]: `Record`, `load_record`, `el_centro`;
//! - [`model`]: `Isolator` (vectorised), `Structure` (1–6 floors);
//! - [`config`]: configuration from a TOML path or a dict, keyword settings;
//! - [`simulate`]: closed-loop runs (`_simulate`, `_compare`), GIL released;
//! - [`planar`]: planar runs (`_simulate_planar`, two pads under a record pair), GIL released;
//! - [`external`]: a Python object as the loop's controller (stops at its first exception);
//! - [`controller`]: `Controller` stepped from Python, `Plant` (the RK4 plant);
//! - [`identify`]: identification from a `tests.csv` file (bounded linear least squares by
//!   default, the article's hybrid GA + Levenberg–Marquardt with `method="hga"`);
//! - [`train`]: training the neural-network inverse model;
//! - [`args`]: Python arguments to Rust values (a TypeError naming the argument);
//! - [`interrupt`]: long calls that Ctrl-C stops;
//! - [`batch`]: batches of runs for `mre.sweep`, and the run-folder writer;
//! - [`bound`]: the physical limit, the clairvoyant current schedule (`_bound`), GIL released.
#![forbid(unsafe_code)]

use pyo3::prelude::*;

pub mod args;
pub mod arrays;
pub mod batch;
pub mod bound;
pub mod config;
pub mod controller;
pub mod errors;
pub mod external;
pub mod floor_spectra;
pub mod identify;
pub mod interrupt;
pub mod model;
pub mod planar;
pub mod record;
pub mod simulate;
pub mod timeseries;
pub mod train;

#[pymodule]
fn _mre(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MreError", py.get_type::<errors::MreError>())?;
    m.add("MreFileError", errors::file_error_type(py)?)?;
    m.add("FIXED_BASE", mre_control::registry::FIXED_BASE)?;
    m.add("G", mre_model::G)?;
    m.add_class::<record::PyRecord>()?;
    m.add_class::<model::PyIsolator>()?;
    m.add_class::<model::PyStructure>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<controller::PyPlant>()?;
    m.add_function(wrap_pyfunction!(record::load_record, m)?)?;
    m.add_function(wrap_pyfunction!(record::el_centro, m)?)?;
    m.add_function(wrap_pyfunction!(record::record_from_parts, m)?)?;
    m.add_function(wrap_pyfunction!(controller::controller_from_parts, m)?)?;
    m.add_function(wrap_pyfunction!(controller::plant_from_parts, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_raw, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_external, m)?)?;
    m.add_function(wrap_pyfunction!(planar::simulate_planar_raw, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::compare_raw, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::compare_main, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::controllers, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::counter_names, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify_raw, m)?)?;
    m.add_function(wrap_pyfunction!(train::train_inverse_raw, m)?)?;
    m.add_function(wrap_pyfunction!(train::train_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(batch::run_jobs, m)?)?;
    m.add_function(wrap_pyfunction!(config::config_json, m)?)?;
    m.add_function(wrap_pyfunction!(identify::campaign, m)?)?;
    m.add_function(wrap_pyfunction!(batch::index_columns, m)?)?;
    m.add_function(wrap_pyfunction!(batch::save_run, m)?)?;
    m.add_function(wrap_pyfunction!(timeseries::read_timeseries_raw, m)?)?;
    m.add_function(wrap_pyfunction!(bound::bound_raw, m)?)?;
    m.add_function(wrap_pyfunction!(floor_spectra::floor_spectra_raw, m)?)?;
    Ok(())
}
