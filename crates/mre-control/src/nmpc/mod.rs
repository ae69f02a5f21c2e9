//! Current-input nonlinear MPC (DESIGN §13): the controller that sees the device.
//!
//! The decision variables are the coil currents over the horizon; the prediction is the
//! plant's own RK4 of the device's force law and the BTU on the building; the safety clamp
//! `I_j ≤ I_safe(x̂_j)` bounds every current of the horizon. Real-time iteration: one
//! Gauss–Newton QP per period on the fixed-size `no_std` backend.
//!
//! Table of contents:
//! - [`settings`]: [`NmpcSettings`] (serde, documented defaults), validation;
//! - [`objective`]: the objective keys shared with the planar nonlinear MPC (declared, checked
//!   and scaled once);
//! - [`model`]: the prediction and its forward sensitivities through the RK4 stages (with the
//!   coil lag as a state where it is modelled);
//! - [`cost`]: the floor-acceleration terms of the objective (least squares and the smooth
//!   peak surrogate), accumulated over the costed points;
//! - [`preview`]: the ground acceleration the prediction assumes (hold, zero, decay, slope,
//!   oscillator); `oracle` (host): the true one, for the preview-oracle study;
//! - [`terminal`]: the terminal cost (the acceleration term's value function past the
//!   horizon for the plant linearised at a nominal current);
//! - [`hardening`]: the stroke-aware term (the cubic hardening force along the horizon);
//! - [`exceed`]: the peak-memory term (accelerations beyond a decaying memory of the peak);
//! - [`blocks`]: move blocking (each decision's length in control periods, the plan's shift);
//! - [`fast`]: the documented fast variant (N = 10 blocked, two substeps per period);
//! - [`horizons`]: one instance per compiled horizon ([`NmpcAtHorizon`], the registry's);
//! - [`jerk`]: the force-rate term (floor-acceleration changes between period ends);
//! - [`lag`]: the lag-aware weights (settings that apply only where a coil lag is modelled),
//!   [`lag_apply`]: the settings in effect with them, [`ranges`]: the range of each key they
//!   may override (shared by the two checks);
//! - [`intensity`]: the current-rate weight scheduled by a running estimate of the ground intensity;
//! - [`controller`]: the [`Nmpc`] law (RTI, fallbacks) and the host reference that iterates the
//!   same NLP to convergence ([`controller::converged_plan`], `std`).

// Dense linear algebra on fixed arrays reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

pub mod blocks;
pub mod controller;
pub mod cost;
pub mod exceed;
pub mod fast;
pub mod hardening;
pub mod horizons;
pub mod intensity;
pub mod jerk;
pub mod lag;
pub mod lag_apply;
pub mod model;
pub mod objective;
#[cfg(feature = "std")]
pub mod oracle;
pub mod preview;
pub mod ranges;
pub mod settings;
pub mod terminal;

pub use controller::{Nmpc, RtiQp, NMPC};
pub use cost::AccelCost;
pub use horizons::NmpcAtHorizon;
pub use lag::LagOverrides;
pub use model::{forward, linearise, CoilLag, LinearPart, Linearisation, Sensitivities};
pub use objective::{ObjectiveSection, ObjectiveSettings, ScaledWeights};
pub use preview::NmpcPreview;
pub use settings::{NmpcSettings, MAX_SUBSTEPS, NMPC_HORIZON, NMPC_HORIZONS};
pub use terminal::TerminalCost;
