//! # mre-sim: records, closed-loop runs, campaigns, identification, training, reports
//!
//! The host side of the toolkit (`std`). Table of contents:
//! - [`config`]: the TOML run configuration;
//! - [`compare`]: every controller against the fixed base, the peak-response table;
//! - [`sim`]: the closed loop (RK4 plant, sampled controller, held command);
//! - [`scenario`]: a configuration with its record, run by controller name;
//! - [`controllers`]: controllers by name;
//! - [`report`]: `summary.json`, `timeseries.csv` and the printed table;
//! - [`cli`]: the `mre-sim` command line, one module per subcommand.
#![forbid(unsafe_code)]

pub mod cli;
pub mod compare;
pub mod config;
pub mod controllers;
pub mod record;
pub mod report;
pub mod scenario;
pub mod sim;
