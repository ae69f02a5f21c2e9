//! # The planar cabinet: translation and yaw on two separately driven pads (DESIGN §14)
//!
//! Each floor a rigid diaphragm with `(x, y, θ)` at the geometric centre of a 0.6 m × 1.0 m
//! plan, its centre of mass offset by `(e_x, e_y)`; storeys of four corner columns carrying a
//! quarter of the §3 storey stiffness and damping each, in x and in y; floor 1 on two
//! isotropic MRE pads at (0, ±0.35 m), each half of the §2 device with its own current and its
//! own safety clamp on `|u|`; vectorial rolling resistance. Same RK4 as the unidirectional
//! plant; with `e = 0`, one ground component and equal currents it reduces to it.
//!
//! - [`geometry`]: plan, mass and column matrices ([`Plan`], [`PlanarBuilding`]);
//! - [`pad`]: one pad's force, clamp, energy ([`Pad`]);
//! - [`plant`]: state, derivative, RK4 with work ([`PlanarPlant`], [`PlanarState`]);
//! - [`energy`]: stored energy, input and dissipated power.

pub mod energy;
pub mod geometry;
pub mod pad;
pub mod plant;

pub use geometry::{Plan, PlanarBuilding, PADS};
pub use pad::Pad;
pub use plant::{PlanarPlant, PlanarState, Work};

#[cfg(test)]
mod tests;
