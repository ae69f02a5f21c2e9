//! # mre-sim: records, closed-loop runs, campaigns, identification, training, reports
//!
//! The host side of the toolkit (`std`). Table of contents:
//! - [`cli`]: the `mre-sim` command line, one module per subcommand.
#![forbid(unsafe_code)]

pub mod cli;
