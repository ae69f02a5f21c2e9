//! # Controllers of the two pads (DESIGN §14): one current per pad from the planar state
//!
//! The planar plant (`mre_model::planar`) has M = 2 inputs, the currents of its two
//! separately driven pads. A [`PlanarController`] maps the planar measurement to both
//! currents; the loop passes each through its own pad's safety clamp.
//!
//! - [`ConstantCurrents`]: the passive baseline, one constant current per pad;
//! - [`PerPad`]: any unidirectional [`Controller`](crate::Controller) run once per pad on that
//!   pad's view of the motion ([`pad_view`]), each pad with its own instance and state;
//! - [`PlanarMpc`] + [`PlanarTwoStage`]: the MPC on the planar model (two pad forces, θ in
//!   the model), each pad's force through its own inverse ([`mpc`], [`mpc_two_stage`]);
//! - [`PlanarNmpc`]: the nonlinear MPC on the planar model, both pads' currents over the
//!   horizon from the planar plant's own RK4 ([`nmpc`], [`nmpc_model`], [`nmpc_settings`]);
//! - [`Tied`]: the same law once, on the view at the pads' midpoint, both pads at its current
//!   (what one current for the whole device buys, to compare with [`PerPad`]).
//!
//! ## A pad's view (how a 1-D law serves one pad)
//! Pad `k` at plan point `p_k` deflects by `u_k`. Its elastic force acts along `u_k` and is
//! the §2 device law at `|u_k|` (the pad's potential is the §2 potential of `|u|`). With
//! `n_k = ±u_k/|u_k|` (the sense kept from step to step, see [`pad_view`]),
//! `d(u_k·n_k)/dt = u̇_k·n_k`. So the pad's force along `n_k` is, BTU and the damper's
//! cross-component aside, the 1-D device force at `x = u_k·n_k = ±|u_k|`, `v = u̇_k·n_k`:
//! the view gives the 1-D law every floor's motion at `p_k` projected on `n_k` and the
//! ground acceleration projected on `n_k`. The clamp the 1-D law applies at `|x|` is then
//! the pad's own clamp on `|u_k|`. Under motion along one axis the view is the 1-D motion
//! itself, so a law's memory (previous plan, previous deflection) stays consistent.
//!
//! ## Scaling (half the device per pad)
//! Each pad is half the §2 device: every MRE parameter is halved, so the half pad at
//! current `I` gives exactly half the force of the whole device at `I`. A 1-D law built for
//! the whole cabinet on the whole device asks force `F`; its inverse returns the current at
//! which the whole device makes `F`, which is the current at which the half pad makes `F/2`.
//! Each pad is thus asked for half the law's force with no rescaling, and the shipped
//! network inverse (trained on the whole device) serves each pad unchanged. With both pads
//! seeing the same motion (no torsion) the two halves add up to the 1-D law's force.

pub mod mpc;
pub mod mpc_model;
pub mod mpc_two_stage;
pub mod nmpc;
pub mod nmpc_model;
pub mod nmpc_settings;
mod per_pad;

pub use mpc::{PlanarMpc, PlanarMpcSettings};
pub use mpc_two_stage::PlanarTwoStage;
pub use nmpc::{PlanarNmpc, PLANAR_NMPC};
pub use nmpc_settings::PlanarNmpcSettings;
pub use per_pad::{pad_view, PerPad, Tied};

use mre_model::planar::{PlanarState, PADS};
use mre_model::Real;

/// What a planar controller sees at a control instant (full-state feedback).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarMeasurement<T, const N: usize> {
    /// Time (s).
    pub t: T,
    /// Diaphragm displacements and velocities `(x, y, θ)` per floor relative to the ground
    /// (m, m, rad; m/s, m/s, rad/s).
    pub state: PlanarState<T, N>,
    /// Ground acceleration `(a_gx, a_gy)` (m/s²).
    pub ag: [T; 2],
}

impl<T: Real, const N: usize> PlanarMeasurement<T, N> {
    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.t.is_finite() && self.ag.iter().all(|a| a.is_finite()) && self.state.is_finite()
    }
}

/// A controller of the two pads: one current request per pad (A). Allocation-free after
/// construction, no panic on finite input; a non-finite measurement gives 0 A on both pads.
pub trait PlanarController<T: Real, const N: usize> {
    /// Name for reports.
    fn name(&self) -> &str;
    /// Forgets any internal state before a run.
    fn reset(&mut self) {}
    /// The currents (A) to hold until the next control instant, pad 1 first.
    fn step(&mut self, m: &PlanarMeasurement<T, N>) -> [T; PADS];
    /// Per pad, whether a safety clamp inside the controller lowered the current the last
    /// [`step`](Self::step) returned (a 1-D law's own clamp, or [`Tied`]'s per-pad clamp).
    /// The loop counts a pad as clamped when this says so or when its own clamp lowers the
    /// returned current; a controller that clamps nothing itself keeps the default.
    fn clamped(&self) -> [bool; PADS] {
        [false; PADS]
    }
}

/// Constant currents, one per pad (A): the passive baseline of the planar model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantCurrents<T>(pub [T; PADS]);

impl<T: Real, const N: usize> PlanarController<T, N> for ConstantCurrents<T> {
    fn name(&self) -> &str {
        crate::baselines::PASSIVE
    }

    fn step(&mut self, _m: &PlanarMeasurement<T, N>) -> [T; PADS] {
        self.0
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_mpc;
