//! # mre-sim: records, closed-loop runs, comparisons and reports
//!
//! The host side of the toolkit (`std`). Table of contents:
//! - [`error`]: the library's [`Error`] (path, line, key and cause kept) and [`error::report`];
//! - [`record`]: ground-motion records (PEER AT2, CSV with units), resolved by name or path;
//! - [`catalogue`]: the bundled records, their provenance and the tuning / held-out split;
//! - [`config`]: the TOML run configuration (pure data);
//! - [`limits`]: bounds on every input-derived size (samples, steps), checked before allocating;
//! - [`plausibility`]: refusals of impossible and warnings on implausible settings, and the
//!   RK4 stability check of the plant step against the highest natural frequency;
//! - [`intensity`]: PGA, PGV, Arias intensity, scaling to a PGA, response spectra;
//! - [`sim`]: the closed loop (RK4 plant, sampled controller, held command);
//! - [`scenario`]: a configuration with its record, run by controller name, 1–6 floors;
//! - [`report`]: `summary.json`, `timeseries.csv` and the printed table;
//! - [`compare`]: every controller against the fixed base, the peak-response table;
//! - [`suite`]: every controller × record × intensity, the indices J1–J12, `suite.csv`;
//! - [`imperfect`]: plant ≠ model, sensors, coil lag and slew, faults (all off by default);
//! - [`robust`]: the Monte Carlo over mismatch, noise and delay, `robust.csv`, `summary.md`;
//! - [`bound`]: the physical limit, the clairvoyant current schedule (forward, adjoint, PANOC);
//! - [`tune`]: a grid over a controller's settings on the tuning records, the choice as TOML;
//! - [`spectrum`]: amplitude spectra and acceleration transmissibility (FFT);
//! - [`export`]: the MPC QPs of a closed-loop run as JSON lines (for peer solvers);
//! - [`plots`], [`heatmap`], [`compare_plots`], [`suite_plots`], [`robust_plots`] (feature `plots`): SVG
//!   figures (plotters);
//! - `cli` (feature `cli`): the `mre-sim` command line; not public API.
//!
//! Controllers are built by name by [`mre_control::registry`]; the bench-test campaign,
//! identification and training live in `mre-fit`.
//!
//! Features: `plots` (plotters) and `cli` (clap, indicatif, anyhow; implies `plots`), both on
//! by default. A library user such as the Python module turns both off.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod bound;
pub mod catalogue;
#[cfg(feature = "cli")]
#[doc(hidden)]
pub mod cli;
pub mod compare;
#[cfg(feature = "plots")]
pub mod compare_plots;
pub mod config;
pub mod error;
pub mod export;
#[cfg(feature = "plots")]
pub mod heatmap;
pub mod imperfect;
pub mod intensity;
pub mod limits;
pub mod plausibility;
#[cfg(feature = "plots")]
pub mod plots;
pub mod record;
pub mod report;
pub mod robust;
#[cfg(feature = "plots")]
pub mod robust_plots;
pub mod scenario;
pub mod sim;
pub mod spectrum;
pub mod suite;
#[cfg(feature = "plots")]
pub mod suite_plots;
pub mod tune;

pub use error::{Error, Result};
