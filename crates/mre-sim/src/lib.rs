//! # mre-sim: records, closed-loop runs, campaigns, identification, training, reports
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
//! - [`campaign`]: the synthetic bench-test campaign (tests.csv, inverse.csv);
//! - [`identify`]: hybrid-GA identification of the isolator's eight parameters;
//! - [`export`]: the MPC QPs of a closed-loop run as JSON lines (for peer solvers);
//! - [`train`]: Levenberg–Marquardt training of the neural-network inverse model;
//! - [`cli`]: the `mre-sim` command line, one module per subcommand.
#![forbid(unsafe_code)]

pub mod campaign;
pub mod cli;
pub mod compare;
pub mod compare_plots;
pub mod config;
pub mod controllers;
pub mod export;
pub mod identify;
pub mod plots;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sim;
pub mod spectrum;
pub mod train;
