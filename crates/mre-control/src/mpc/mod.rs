//! Model-predictive control, the primary stage of the article's controller (DESIGN §5.1).
//!
//! Every control period the law solves a condensed QP over the next `N` isolator forces and
//! applies the first. Two backends solve the same QP: Clarabel on a host (feature `clarabel`) and a
//! fixed-size dual active-set solver that links into firmware (`no_std`, no heap).
//!
//! Table of contents:
//! - [`settings`]: [`MpcSettings`] (serde, documented defaults), validation, [`MpcError`];
//! - [`prediction`]: the outputs, weights and condensed prediction (`H`, maps to `g`);
//! - [`qp`]: the QP of one step, a backend's solution, the [`QpSolver`] trait, plain-data export;
//! - [`fixed`]: the fixed-size, heap-free solver;
//! - [`clarabel_backend`]: the Clarabel solver (feature `clarabel`);
//! - [`kkt`]: an independent optimality (KKT) check of any solution;
//! - [`controller`]: the [`Mpc`] primary law with its fallbacks;
//! - [`default_setup`]: the default setup (prediction, inverse Hessian) as `f32` constants for
//!   firmware, generated on the host by [`codegen`] (`std`);
//! - [`runtime`]: an MPC whose horizon and backend are chosen at run time (`std`).

// Dense linear algebra on fixed arrays reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod controller;
pub mod fixed;
pub mod kkt;
pub mod prediction;
pub mod qp;
pub mod settings;
mod spd;

pub mod default_setup;

#[cfg(feature = "clarabel")]
pub mod clarabel_backend;
#[cfg(feature = "std")]
pub mod codegen;
#[cfg(feature = "std")]
pub mod runtime;

pub use controller::{FixedMpc, Mpc, StaticFixedMpc};
pub use fixed::{iteration_cap, FixedOptions, FixedQp, WarmStart};
pub use qp::{CondensedQp, QpSolution, QpSolver, QpStep};
pub use settings::{BandMode, MpcBackend, MpcError, MpcSettings, Preview, SUPPORTED_HORIZONS};

#[cfg(feature = "clarabel")]
pub use clarabel_backend::{ClarabelMpc, ClarabelQp};
#[cfg(feature = "std")]
pub use qp::QpRecord;
#[cfg(feature = "std")]
pub use runtime::{AnyMpc, AnySolver};
