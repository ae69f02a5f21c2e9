//! # mre-sim: records, closed-loop runs, reports, the CLI
//!
//! The host side of the toolkit (`std`). Table of contents:
//! - [`record`]: ground-motion records (PEER AT2, CSV with units, the bundled El Centro);
//! - [`config`]: the TOML run configuration;
//! - [`sim`]: the closed loop (RK4 plant, sampled controller, held command);
//! - [`scenario`]: a configuration with its record, run by controller name;
//! - [`controllers`]: controllers by name;
//! - [`report`]: `summary.json`, `timeseries.csv` and the printed table;
//! - [`compare`]: every controller against the fixed base, the peak-response table;
//! - [`compare_plots`]: the figures of `compare`;
//! - [`spectrum`]: amplitude spectra and acceleration transmissibility (FFT);
//! - [`plots`]: SVG figures of panels of line series (plotters);
//! - [`export`]: the MPC QPs of a closed-loop run as JSON lines (for peer solvers);
//! - [`cli`]: the `mre-sim` command line, one module per subcommand (`campaign`, `identify`,
//!   `train` and `gen-weights` run the offline pipelines of the `mre-fit` crate).
#![forbid(unsafe_code)]

pub mod cli;
pub mod compare;
pub mod compare_plots;
pub mod config;
pub mod controllers;
pub mod export;
pub mod plots;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod spectrum;
