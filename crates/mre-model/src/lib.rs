//! # mre-model: the physics of a BTU-MRE base-isolated rack cabinet
//!
//! Everything here follows DESIGN §1–§3: SI units (m, s, kg, N, A), coordinates relative to
//! the ground, floor 1 resting on the isolator. "DESIGN §n", here and throughout the crate,
//! means section n of the project's design document, `docs/design.md` in the repository.
//! The crate is `no_std` (enable the default `std` feature on a host) and generic over the
//! float type ([`Real`]: `f32` on a microcontroller, `f64` on a host).
//!
//! Table of contents:
//! - [`real`]: the float trait and constant helper;
//! - [`error`]: construction errors ([`ModelError`]);
//! - [`isolator`]: the magnetorheological-elastomer force, its current band, inverse and safety clamp;
//! - [`btu`]: rolling resistance of the ball transfer units;
//! - [`building`]: the n-storey shear building, fixed base or isolated, modal frequencies;
//! - [`state_space`]: the linear model with the isolator force as input;
//! - [`discretize`]: matrix exponential and zero-order-hold discretisation;
//! - [`plant`]: the nonlinear plants and their fixed-step RK4 integrator;
//! - [`energy`]: stored energy and dissipated power, for energy-balance checks;
//! - [`planar`]: the cabinet in plan, `(x, y, θ)` per floor on two separately driven pads.
//! - [`params_file`] (feature `params-file`): the one reader of isolator-parameter files
//!   (`params.json`, TOML).
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod btu;
pub mod building;
pub mod discretize;
pub mod energy;
pub mod error;
pub mod isolator;
#[cfg(feature = "params-file")]
pub mod params_file;
pub mod planar;
pub mod plant;
pub mod real;
pub mod robust_clamp;
pub mod state_space;

pub use btu::Btu;
pub use building::{BaseCondition, ShearBuilding};
pub use discretize::{expm, zoh, Discrete};
pub use error::ModelError;
pub use isolator::{Isolator, IsolatorLimits, IsolatorParams};
pub use plant::{Actuation, FixedBasePlant, IsolatedPlant, Plant, State};
pub use real::{c, Real};
pub use robust_clamp::StrokeFailSafe;
pub use state_space::StateSpace;

/// Standard gravity (m/s²), used to turn records in g into m/s² (DESIGN §1).
pub const G: f64 = 9.80665;

/// Number of floors of the reference rack cabinet (DESIGN §3).
pub const CABINET_FLOORS: usize = 3;
/// State dimension of the reference cabinet (displacements and velocities).
pub const CABINET_STATES: usize = 2 * CABINET_FLOORS;
/// Most floors a structure may have where the size is chosen at run time (configuration
/// files, Python): each size from 1 to this is a const-generic instance of the core.
pub const MAX_FLOORS: usize = 6;
