//! # mre-fit: the offline pipelines (campaign, identification, training)
//!
//! What is computed once, before a closed-loop run (`std`). "DESIGN §n", here and throughout
//! the crate, means section n of the project's design document, `docs/design.md` in the
//! repository.
//!
//! Table of contents:
//! - [`campaign`]: the synthetic bench-test campaign and its files (`tests.csv`,
//!   `inverse.csv`, `campaign.json`, `params.json`);
//! - [`identify`]: identification of the isolator's eight parameters from bench tests
//!   (bounded linear least squares by default; the article's hybrid GA + Levenberg–Marquardt);
//! - [`train`]: Levenberg–Marquardt training of the neural-network inverse model, and the
//!   shipped network as Rust constants ([`train::codegen`]).
//!
//! No command line, progress bar or plotting here: training reports each epoch to a callback.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod campaign;
pub mod identify;
pub mod train;
