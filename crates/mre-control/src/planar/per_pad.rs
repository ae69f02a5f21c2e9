//! Unidirectional laws serving the pads: one instance per pad ([`PerPad`]) or one for both
//! ([`Tied`]), each on a pad's view of the planar motion ([`pad_view`]; the projection and
//! the scaling are explained in the [module documentation](super)).

use mre_model::planar::geometry::at_point;
use mre_model::planar::PADS;
use mre_model::{Isolator, Real, State};
use nalgebra::Vector2;

use super::{PlanarController, PlanarMeasurement};
use crate::controller::{Controller, Measurement};

/// The +x axis: the reference direction before a pad has deflected.
fn x_axis<T: Real>() -> Vector2<T> {
    Vector2::new(T::one(), T::zero())
}

/// The 1-D measurement of plan point `p` (m) and the direction `n` (unit, –) it was taken
/// along: every floor's displacement and velocity at `p` and the ground acceleration,
/// projected on the line of floor 1's deflection `u` at `p`, the sense chosen in the
/// half-plane of `reference` (the previous step's `n`; the +x axis at first). Floor 1's view
/// is then `x = u·n = ±|u|` and `v = u̇·n = d(u·n)/dt` (`ṅ ⊥ n ∥ u`), and the sense does not
/// flip as `u` passes through zero, so a law with a memory (a previous plan, a previous
/// deflection) sees a continuous signal. At zero deflection `n = reference`.
pub fn pad_view<T: Real, const N: usize>(
    p: [T; 2],
    m: &PlanarMeasurement<T, N>,
    reference: &Vector2<T>,
) -> (Measurement<T, N>, Vector2<T>) {
    let s = &m.state;
    let ag = Vector2::new(m.ag[0], m.ag[1]);
    let u = at_point(p, &s.q[0]);
    let r = u.norm();
    let n = if r > T::zero() && r.is_finite() {
        let n = u / r;
        if n.dot(reference) < T::zero() {
            -n
        } else {
            n
        }
    } else {
        *reference
    };
    let mut state = State::<T, N>::default();
    for i in 0..N {
        state.x[i] = at_point(p, &s.q[i]).dot(&n);
        state.v[i] = at_point(p, &s.v[i]).dot(&n);
    }
    let view = Measurement {
        t: m.t,
        state,
        ag: ag.dot(&n),
    };
    (view, n)
}

/// One unidirectional law per pad, each on its own pad's view, each with its own state.
#[derive(Debug, Clone)]
pub struct PerPad<C, T> {
    laws: [C; PADS],
    positions: [[T; 2]; PADS],
    directions: [Vector2<T>; PADS],
    clamped: [bool; PADS],
}

impl<C, T: Real> PerPad<C, T> {
    /// Two instances of a law (built alike, e.g. twice from the registry) for the pads at
    /// `positions` (m), pad 1 first.
    pub fn new(laws: [C; PADS], positions: [[T; 2]; PADS]) -> Self {
        Self {
            laws,
            positions,
            directions: [x_axis(); PADS],
            clamped: [false; PADS],
        }
    }
}

impl<C: Controller<T, N>, T: Real, const N: usize> PlanarController<T, N> for PerPad<C, T> {
    fn name(&self) -> &str {
        self.laws[0].name()
    }

    fn reset(&mut self) {
        self.laws.iter_mut().for_each(Controller::reset);
        self.directions = [x_axis(); PADS];
        self.clamped = [false; PADS];
    }

    fn step(&mut self, m: &PlanarMeasurement<T, N>) -> [T; PADS] {
        self.clamped = [false; PADS];
        if !m.is_finite() {
            return [T::zero(); PADS];
        }
        let mut out = [T::zero(); PADS];
        for (k, law) in self.laws.iter_mut().enumerate() {
            let (view, n) = pad_view(self.positions[k], m, &self.directions[k]);
            self.directions[k] = n;
            let c = law.step(&view);
            // The view's |x| is the pad's own stroke: the law's clamp is the pad's clamp.
            self.clamped[k] = c.diag.clamped;
            out[k] = c.current;
        }
        out
    }

    fn clamped(&self) -> [bool; PADS] {
        self.clamped
    }
}

/// One unidirectional law for both pads: evaluated on the view at the pads' midpoint, its
/// current on both pads, each through its own pad's safety clamp (the midpoint's stroke is
/// not a pad's, so the law's own clamp does not hold the pads).
///
/// [`clamped`](PlanarController::clamped) reports, per pad, that the pad got less than the
/// law wanted: its own clamp lowered the law's current, or the law's clamp at the midpoint
/// did (then on both pads: the law's unclamped wish is not known, and the midpoint's ceiling
/// `I_safe(|u_mid|)` is at least the lower pad's, `|u_mid| ≤ max |u_k|`).
#[derive(Debug, Clone)]
pub struct Tied<C, T> {
    law: C,
    positions: [[T; 2]; PADS],
    point: [T; 2],
    direction: Vector2<T>,
    pad: Isolator<T>,
    clamped: [bool; PADS],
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
            direction: x_axis(),
            pad,
            clamped: [false; PADS],
        }
    }
}

impl<C: Controller<T, N>, T: Real, const N: usize> PlanarController<T, N> for Tied<C, T> {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn reset(&mut self) {
        self.law.reset();
        self.direction = x_axis();
        self.clamped = [false; PADS];
    }

    fn step(&mut self, m: &PlanarMeasurement<T, N>) -> [T; PADS] {
        self.clamped = [false; PADS];
        if !m.is_finite() {
            return [T::zero(); PADS];
        }
        let (view, n) = pad_view(self.point, m, &self.direction);
        self.direction = n;
        let c = self.law.step(&view);
        let i = c.current;
        let mut out = [T::zero(); PADS];
        for (k, o) in out.iter_mut().enumerate() {
            let u = at_point(self.positions[k], &m.state.q[0]).norm();
            *o = self.pad.clamp_current(u, i);
            self.clamped[k] = c.diag.clamped || *o < i;
        }
        out
    }

    fn clamped(&self) -> [bool; PADS] {
        self.clamped
    }
}
