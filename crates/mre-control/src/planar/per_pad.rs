//! Unidirectional laws serving the pads: one instance per pad ([`PerPad`]) or one for both
//! ([`Tied`]), each on a pad's view of the planar motion ([`pad_view`]; the projection and
//! the scaling are explained in the [module documentation](super)).

use mre_model::planar::geometry::at_point;
use mre_model::planar::PADS;
use mre_model::{Isolator, Real, State};
use nalgebra::Vector2;

use super::{PlanarController, PlanarMeasurement};
use crate::controller::{Controller, Measurement};

/// The unit direction (–) a pad's 1-D view is taken along: its deflection `u`, or (at zero
/// deflection) its deflection rate `du`, or the ground acceleration `ag`, or else x.
fn direction<T: Real>(u: &Vector2<T>, du: &Vector2<T>, ag: &Vector2<T>) -> Vector2<T> {
    for w in [u, du, ag] {
        let n = w.norm();
        if n > T::zero() && n.is_finite() {
            return w / n;
        }
    }
    Vector2::new(T::one(), T::zero())
}

/// The 1-D measurement of plan point `p` (m): every floor's displacement and velocity at
/// `p` and the ground acceleration, projected on the direction of floor 1's deflection at
/// `p` (so floor 1's view is `x = |u| ≥ 0`, `v = u̇·u/|u| = d|u|/dt`).
pub fn pad_view<T: Real, const N: usize>(
    p: [T; 2],
    m: &PlanarMeasurement<T, N>,
) -> Measurement<T, N> {
    let s = &m.state;
    let ag = Vector2::new(m.ag[0], m.ag[1]);
    let n = direction(&at_point(p, &s.q[0]), &at_point(p, &s.v[0]), &ag);
    let mut state = State::<T, N>::default();
    for i in 0..N {
        state.x[i] = at_point(p, &s.q[i]).dot(&n);
        state.v[i] = at_point(p, &s.v[i]).dot(&n);
    }
    Measurement {
        t: m.t,
        state,
        ag: ag.dot(&n),
    }
}

/// One unidirectional law per pad, each on its own pad's view, each with its own state.
#[derive(Debug, Clone)]
pub struct PerPad<C, T> {
    laws: [C; PADS],
    positions: [[T; 2]; PADS],
}

impl<C, T: Real> PerPad<C, T> {
    /// Two instances of a law (built alike, e.g. twice from the registry) for the pads at
    /// `positions` (m), pad 1 first.
    pub fn new(laws: [C; PADS], positions: [[T; 2]; PADS]) -> Self {
        Self { laws, positions }
    }
}

impl<C: Controller<T, N>, T: Real, const N: usize> PlanarController<T, N> for PerPad<C, T> {
    fn name(&self) -> &str {
        self.laws[0].name()
    }

    fn reset(&mut self) {
        self.laws.iter_mut().for_each(Controller::reset);
    }

    fn step(&mut self, m: &PlanarMeasurement<T, N>) -> [T; PADS] {
        if !m.is_finite() {
            return [T::zero(); PADS];
        }
        let mut out = [T::zero(); PADS];
        for (k, law) in self.laws.iter_mut().enumerate() {
            out[k] = law.step(&pad_view(self.positions[k], m)).current;
        }
        out
    }
}

/// One unidirectional law for both pads: evaluated on the view at the pads' midpoint, its
/// current on both pads, each through its own pad's safety clamp (the midpoint's stroke is
/// not a pad's, so the law's own clamp does not hold the pads).
#[derive(Debug, Clone)]
pub struct Tied<C, T> {
    law: C,
    positions: [[T; 2]; PADS],
    point: [T; 2],
    pad: Isolator<T>,
}

impl<C, T: Real> Tied<C, T> {
    /// The law for pads at `positions` (m) whose MRE law and clamp is `pad` (one pad's,
    /// e.g. `PlanarPlant::pads[0].isolator`): it sees the motion at their midpoint.
    pub fn new(law: C, positions: [[T; 2]; PADS], pad: Isolator<T>) -> Self {
        let half = mre_model::c::<T>(0.5);
        let [a, b] = positions;
        Self {
            law,
            positions,
            point: [(a[0] + b[0]) * half, (a[1] + b[1]) * half],
            pad,
        }
    }
}

impl<C: Controller<T, N>, T: Real, const N: usize> PlanarController<T, N> for Tied<C, T> {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn reset(&mut self) {
        self.law.reset();
    }

    fn step(&mut self, m: &PlanarMeasurement<T, N>) -> [T; PADS] {
        if !m.is_finite() {
            return [T::zero(); PADS];
        }
        let i = self.law.step(&pad_view(self.point, m)).current;
        core::array::from_fn(|k| {
            let u = at_point(self.positions[k], &m.state.q[0]).norm();
            self.pad.clamp_current(u, i)
        })
    }
}
