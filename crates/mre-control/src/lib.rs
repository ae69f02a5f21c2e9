//! # mre-control: controllers for the BTU-MRE isolator (no_std core)
//!
//! The article's two-stage controller (DESIGN §5): a primary law gives the desired isolator
//! force, a secondary inverse model turns it into a coil current, and a safety clamp keeps the
//! current where the isolator model stays stiff. Every controller implements [`Controller`].
//! "DESIGN §n", here and throughout the crate, means section n of the project's design
//! document, `docs/design.md` in the repository.
//!
//! Table of contents:
//! - [`controller`]: the measurement, the command and the [`Controller`] trait;
//! - [`inverse`]: inverse models (force → current) behind [`InverseModel`], the analytic one here;
//! - [`nmpc`]: the current-input nonlinear MPC (real-time iteration on the device's own model);
//! - [`planar`]: controllers of the planar plant's two pads (one current each, DESIGN §14);
//! - [`planar_registry`]: the planar MPC by name (`planar-mpc-nn`, `planar-mpc-analytic`, `std`);
//! - [`nn`]: the neural-network inverse model: fixed-size MLP inference, weights, [`NnInverse`];
//! - [`two_stage`]: a [`PrimaryLaw`] (desired force) joined to an inverse model and the safety clamp;
//! - [`baselines`]: the literature's controllers (passive, on-off, Lyapunov, clipped-optimal, LQR + inverse, sliding mode);
//! - [`mpc`]: the constrained MPC primary law, with a fixed-size and a Clarabel backend;
//! - [`embedded`]: the firmware controller (`mpc-nn`, f32, setup in flash), built in place;
//! - [`registry`] (`std`): every controller by name, one settings table, one builder.
//!
//! Features: `std` (host conveniences, the run-time MPC, the registry), `clarabel` (the
//! Clarabel backend; implies `std`). Without both the crate is `no_std` and heap-free.
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod baselines;
pub mod controller;
pub mod embedded;
pub mod embedded_nmpc;
pub mod fail_safe;
pub mod inverse;
pub mod mpc;
pub mod nmpc;
pub mod nn;
pub mod planar;
#[cfg(feature = "std")]
pub mod planar_registry;
#[cfg(feature = "std")]
pub mod registry;
pub mod two_stage;

pub use controller::{Command, Controller, Diagnostics, Fallback, Measurement, SolveStatus};
pub use fail_safe::FailSafe;
pub use inverse::{AnalyticInverse, InverseModel, InverseOutput};
pub use nn::NnInverse;
pub use two_stage::{PrimaryLaw, TwoStage};
