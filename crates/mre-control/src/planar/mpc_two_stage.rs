//! The planar MPC's two stages: [`PlanarMpc`] gives each pad's force along its line, and
//! each pad's own secondary stage (the 1-D [`TwoStage`] inverse, energy rule, stroke guard
//! and current floor, behind the stroke [`FailSafe`]) turns it into that pad's current.
//!
//! Scaling (as the per-pad laws, [module documentation](super)): the secondary stage is the
//! whole device's (its inverse, analytic or the shipped network, was made for the whole §2
//! device and the whole rolling supports). The half pad makes force `f` at the current at
//! which the whole device makes `2f` at the same deflection and rate, so each pad's stage is
//! asked for twice its pad's force, on the pad's view; the force it reports produced is
//! halved back for the MPC's rate bound.

// Per-pad and per-floor arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use mre_model::planar::PADS;
use mre_model::{c, Real};
use nalgebra::Vector2;

use super::mpc::{PadLine, PlanarMpc};
use super::mpc_model::PlanarLinear;
use super::{pad_view, PlanarController, PlanarMeasurement};
use crate::controller::{Controller, Diagnostics, Measurement};
use crate::fail_safe::FailSafe;
use crate::inverse::InverseModel;
use crate::two_stage::{PrimaryLaw, TwoStage};

/// A primary law that hands over a force computed elsewhere (N) and keeps the force the
/// secondary stage reports produced.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Handoff<T> {
    /// The force to ask for at the next step (N).
    pub force: T,
    /// What the secondary stage reported produced at the last step (N).
    pub produced: Option<T>,
}

impl<T: Real, const N: usize> PrimaryLaw<T, N> for Handoff<T> {
    fn desired_force(&mut self, _m: &Measurement<T, N>) -> (T, Diagnostics) {
        (self.force, Diagnostics::default())
    }

    fn observe_applied(&mut self, force: T) {
        self.produced = Some(force);
    }

    fn reset(&mut self) {
        self.produced = None;
    }
}

/// One pad's secondary stage.
pub type PadStage<I, T> = FailSafe<TwoStage<Handoff<T>, I, T>, T>;

/// The planar MPC with each pad's inverse: a [`PlanarController`].
#[derive(Debug, Clone)]
pub struct PlanarTwoStage<I, T, const F: usize, const S: usize, const H: usize, const M: usize> {
    name: &'static str,
    mpc: PlanarMpc<T, F, S, H, M>,
    stages: [PadStage<I, T>; PADS],
    positions: [[T; 2]; PADS],
    directions: [Vector2<T>; PADS],
}

impl<I, T: Real, const F: usize, const S: usize, const H: usize, const M: usize>
    PlanarTwoStage<I, T, F, S, H, M>
{
    /// The MPC and the two pads' stages (each built for the whole device, see the module
    /// documentation) for pads at `positions` (m).
    pub fn new(
        name: &'static str,
        mpc: PlanarMpc<T, F, S, H, M>,
        stages: [PadStage<I, T>; PADS],
        positions: [[T; 2]; PADS],
    ) -> Self {
        Self {
            name,
            mpc,
            stages,
            positions,
            directions: [Vector2::new(T::one(), T::zero()); PADS],
        }
    }

    /// The MPC.
    pub fn mpc(&self) -> &PlanarMpc<T, F, S, H, M> {
        &self.mpc
    }
}

impl<I, T, const F: usize, const S: usize, const H: usize, const M: usize> PlanarController<T, F>
    for PlanarTwoStage<I, T, F, S, H, M>
where
    T: Real,
    I: InverseModel<T>,
{
    fn name(&self) -> &str {
        self.name
    }

    fn reset(&mut self) {
        self.mpc.reset();
        self.stages.iter_mut().for_each(Controller::<T, F>::reset);
        self.directions = [Vector2::new(T::one(), T::zero()); PADS];
    }

    fn step(&mut self, m: &PlanarMeasurement<T, F>) -> [T; PADS] {
        if !m.is_finite() {
            return [T::zero(); PADS];
        }
        let views: [(Measurement<T, F>, Vector2<T>); PADS] =
            core::array::from_fn(|k| pad_view(self.positions[k], m, &self.directions[k]));
        let lines: [PadLine<T>; PADS] = core::array::from_fn(|k| PadLine {
            x: views[k].0.state.x[0],
            v: views[k].0.state.v[0],
            n: views[k].1,
        });
        for k in 0..PADS {
            self.directions[k] = views[k].1;
        }
        let i_safe: [T; PADS] = core::array::from_fn(|k| {
            self.stages[k]
                .inner()
                .inverse
                .isolator()
                .safe_current(lines[k].x)
        });
        let z0 = PlanarLinear::<T, F, S>::pack(&m.state);
        let forces = self.mpc.forces(&z0, m.ag, &lines, i_safe);
        let two = c::<T>(2.0);
        let half = c::<T>(0.5);
        core::array::from_fn(|k| {
            let stage = &mut self.stages[k];
            stage.inner_mut().primary.force = forces[k] * two;
            let cmd = Controller::<T, F>::step(stage, &views[k].0);
            if let Some(p) = stage.inner().primary.produced {
                self.mpc.observe_applied(k, p * half);
            }
            cmd.current
        })
    }
}
