//! # mre-sim: records, closed-loop runs, campaigns, identification, training, reports
//!
//! The host side of the toolkit (`std`). Table of contents:
//! - [`cli`]: the `mre-sim` command line, one module per subcommand.
//! - [`record`]: ground-motion records (PEER AT2, CSV with units, the bundled El Centro).
//! - [`spectrum`]: amplitude spectra and acceleration transmissibility (FFT).
//! - [`plots`]: SVG figures of panels of line series (plotters).
#![forbid(unsafe_code)]

pub mod cli;
pub mod plots;
pub mod record;
pub mod spectrum;
