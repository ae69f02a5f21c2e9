//! The planar plant (DESIGN §14): `N` rigid diaphragms `(x, y, θ)` on corner columns, floor 1
//! on two MRE pads (or tied to the ground by storey 1 on a fixed base), integrated by the same
//! fixed-step RK4 as the unidirectional plant, each pad with its own held current.
//!
//! Equations of motion of floor `i` (relative coordinates, `r = (a_gx, a_gy, 0)`):
//!
//! ```text
//! M_i q̈_i = −M_i r − S_i + S_{i+1} − [i = 1] Σ_k B(p_k)ᵀ F_k
//! S_i = K_i (q_i − q_{i−1}) + C_i (q̇_i − q̇_{i−1})      (q_0 = 0, the ground)
//! ```
//!
//! with `F_k` the force of pad `k` (see [`Pad::force`]) at its deflection `u_k = B(p_k) q_1`.

use nalgebra::{Vector2, Vector3};

use super::geometry::{at_point, generalised, PlanarBuilding, PADS};
use super::pad::Pad;
use crate::btu::Btu;
use crate::building::BaseCondition;
use crate::error::ModelError;
use crate::isolator::Isolator;
use crate::real::{c, Real};

/// Diaphragm displacements `(x, y, θ)` (m, m, rad) and velocities of every floor at the
/// geometric centre, relative to the ground; floor 1 first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarState<T, const N: usize> {
    /// Displacements `(x, y, θ)` per floor.
    pub q: [Vector3<T>; N],
    /// Velocities `(ẋ, ẏ, θ̇)` per floor.
    pub v: [Vector3<T>; N],
}

impl<T: Real, const N: usize> Default for PlanarState<T, N> {
    fn default() -> Self {
        Self {
            q: [Vector3::zeros(); N],
            v: [Vector3::zeros(); N],
        }
    }
}

impl<T: Real, const N: usize> PlanarState<T, N> {
    /// At rest, relative to the ground.
    pub fn rest() -> Self {
        Self::default()
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.q
            .iter()
            .chain(self.v.iter())
            .all(|z| z.iter().all(|w| w.is_finite()))
    }

    fn axpy(&self, h: T, d: &Self) -> Self {
        let mut out = *self;
        for i in 0..N {
            out.q[i] += d.q[i] * h;
            out.v[i] += d.v[i] * h;
        }
        out
    }
}

/// Work (J) over one step: what the ground put in and what the dampers, the mounts and the
/// rolling supports dissipated (RK4-weighted stage powers, so the balance holds to the
/// integrator's accuracy).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Work<T> {
    /// Input work of the ground (J).
    pub input: T,
    /// Dissipated work (J).
    pub dissipated: T,
}

/// The planar cabinet, fixed base or on its two pads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPlant<T, const N: usize> {
    /// The structure.
    pub building: PlanarBuilding<T, N>,
    /// How floor 1 meets the ground.
    pub base: BaseCondition,
    /// The pads (not used on a fixed base).
    pub pads: [Pad<T>; PADS],
}

impl<T: Real, const N: usize> PlanarPlant<T, N> {
    /// The cabinet on two pads at the plan's pad positions, each half of `device` (§2 device
    /// with its limits) and half of the rolling supports `btu`.
    pub fn isolated(
        building: PlanarBuilding<T, N>,
        device: &Isolator<T>,
        btu: &Btu<T>,
    ) -> Result<Self, ModelError> {
        let half = c::<T>(0.5);
        let pos = building.plan().pads;
        let pads = [
            Pad::share_of(pos[0], device, btu, half)?,
            Pad::share_of(pos[1], device, btu, half)?,
        ];
        Ok(Self {
            building,
            base: BaseCondition::Isolated,
            pads,
        })
    }

    /// As [`isolated`](Self::isolated), the rolling supports carrying the building's weight
    /// (DESIGN §2 defaults for μ and v_ε).
    pub fn isolated_default(
        building: PlanarBuilding<T, N>,
        device: &Isolator<T>,
    ) -> Result<Self, ModelError> {
        let btu = Btu::for_mass(building.shear().total_mass())?;
        Self::isolated(building, device, &btu)
    }

    /// The cabinet tied to the ground by storey 1 (the pads are kept but unused).
    pub fn fixed_base(building: PlanarBuilding<T, N>) -> Result<Self, ModelError> {
        let mut p = Self::isolated(building, &Isolator::default(), &Btu::frictionless())?;
        p.base = BaseCondition::Fixed;
        Ok(p)
    }

    /// Deflection vector `u_k` (m) of pad `k` (floor 1 relative to the ground at the pad).
    #[inline]
    pub fn pad_deflection(&self, s: &PlanarState<T, N>, k: usize) -> Vector2<T> {
        at_point(self.pads[k].position, &s.q[0])
    }

    /// Deflection rate `u̇_k` (m/s) of pad `k`.
    #[inline]
    pub fn pad_rate(&self, s: &PlanarState<T, N>, k: usize) -> Vector2<T> {
        at_point(self.pads[k].position, &s.v[0])
    }

    /// The largest pad stroke `max_k |u_k|` (m).
    pub fn stroke(&self, s: &PlanarState<T, N>) -> T {
        (0..PADS).fold(T::zero(), |m, k| m.max(self.pad_deflection(s, k).norm()))
    }

    /// Each pad's request through its own safety clamp at the present deflection (A).
    pub fn clamp_currents(&self, s: &PlanarState<T, N>, request: [T; PADS]) -> [T; PADS] {
        core::array::from_fn(|k| self.pads[k].clamp(&self.pad_deflection(s, k), request[k]))
    }

    /// Each pad's safe current `I_safe(|u_k|)` (A).
    pub fn safe_currents(&self, s: &PlanarState<T, N>) -> [T; PADS] {
        core::array::from_fn(|k| {
            self.pads[k]
                .isolator
                .safe_current(self.pad_deflection(s, k).norm())
        })
    }

    /// Force vectors (N) of the pads against floor 1's motion at the currents (A); zero on a
    /// fixed base.
    pub fn pad_forces(&self, s: &PlanarState<T, N>, currents: [T; PADS]) -> [Vector2<T>; PADS] {
        if self.base == BaseCondition::Fixed {
            return [Vector2::zeros(); PADS];
        }
        core::array::from_fn(|k| {
            self.pads[k].force(
                &self.pad_deflection(s, k),
                &self.pad_rate(s, k),
                currents[k],
            )
        })
    }

    /// Storey force `S_i` (generalised, N and N·m) of storey `i` (0-based), zero where the
    /// storey does not exist.
    fn storey_force(&self, s: &PlanarState<T, N>, i: usize) -> Vector3<T> {
        if !PlanarBuilding::<T, N>::has_storey(i, self.base) {
            return Vector3::zeros();
        }
        let (dq, dv) = if i == 0 {
            (s.q[0], s.v[0])
        } else {
            (s.q[i] - s.q[i - 1], s.v[i] - s.v[i - 1])
        };
        self.building.storey_stiffness(i) * dq + self.building.storey_damping(i) * dv
    }

    /// Time derivative of the state under ground acceleration `ag = (a_gx, a_gy)` (m/s²) with
    /// the pad currents held (A).
    pub fn derivative(
        &self,
        s: &PlanarState<T, N>,
        ag: [T; 2],
        currents: [T; PADS],
    ) -> PlanarState<T, N> {
        let r = Vector3::new(ag[0], ag[1], T::zero());
        let mut below = self.storey_force(s, 0);
        let mut base = Vector3::zeros();
        for (k, f) in self.pad_forces(s, currents).iter().enumerate() {
            base += generalised(self.pads[k].position, f);
        }
        let mut a = [Vector3::zeros(); N];
        for (i, ai) in a.iter_mut().enumerate() {
            let above = if i + 1 < N {
                self.storey_force(s, i + 1)
            } else {
                Vector3::zeros()
            };
            let mut q = above - below;
            if i == 0 {
                q -= base;
            }
            // M⁻¹(−M r + Q) = −r + M⁻¹Q.
            *ai = self.building.mass_matrix_inv(i) * q - r;
            below = above;
        }
        PlanarState { q: s.v, v: a }
    }

    /// Relative accelerations `(ẍ, ẏ, θ̈)` of every floor (m/s², rad/s²).
    pub fn relative_accel(
        &self,
        s: &PlanarState<T, N>,
        ag: [T; 2],
        currents: [T; PADS],
    ) -> [Vector3<T>; N] {
        self.derivative(s, ag, currents).v
    }

    /// Absolute plan acceleration (m/s²) of point `p` of a floor whose relative diaphragm
    /// acceleration is `rel`: `B(p)·rel + a_g`.
    #[inline]
    pub fn absolute_at(p: [T; 2], rel: &Vector3<T>, ag: [T; 2]) -> Vector2<T> {
        at_point(p, rel) + Vector2::new(ag[0], ag[1])
    }

    /// The largest absolute acceleration magnitude (m/s²) over the four plan corners of one
    /// floor whose relative diaphragm acceleration is `rel`.
    pub fn corner_accel(&self, rel: &Vector3<T>, ag: [T; 2]) -> T {
        self.building
            .plan()
            .corners()
            .iter()
            .fold(T::zero(), |m, p| {
                m.max(Self::absolute_at(*p, rel, ag).norm())
            })
    }

    /// The largest absolute acceleration magnitude (m/s²) over the four plan corners of every
    /// floor, for relative accelerations `rel`.
    pub fn worst_corner_accel(&self, rel: &[Vector3<T>; N], ag: [T; 2]) -> T {
        rel.iter()
            .fold(T::zero(), |m, a| m.max(self.corner_accel(a, ag)))
    }

    /// Power (W) fed in by the ground: `−Σ q̇ᵢᵀ Mᵢ r`, `r = (a_gx, a_gy, 0)`.
    pub fn input_power(&self, s: &PlanarState<T, N>, ag: [T; 2]) -> T {
        let r = Vector3::new(ag[0], ag[1], T::zero());
        (0..N).fold(T::zero(), |e, i| {
            e - s.v[i].dot(&(self.building.mass_matrix(i) * r))
        })
    }

    /// Power (W) dissipated by the column dampers and, on the isolator, by the pads at the
    /// currents (A).
    pub fn dissipation(&self, s: &PlanarState<T, N>, currents: [T; PADS]) -> T {
        let mut w = T::zero();
        for i in 0..N {
            if PlanarBuilding::<T, N>::has_storey(i, self.base) {
                let d = if i == 0 { s.v[0] } else { s.v[i] - s.v[i - 1] };
                w += d.dot(&(self.building.storey_damping(i) * d));
            }
        }
        if self.base == BaseCondition::Isolated {
            for (k, (pad, &i)) in self.pads.iter().zip(currents.iter()).enumerate() {
                w += pad.dissipation(&self.pad_rate(s, k), i);
            }
        }
        w
    }

    /// One classical RK4 step of `dt` (s) with the ground acceleration at `t`, `t + dt/2` and
    /// `t + dt` (m/s², two components each) and the currents held.
    pub fn rk4_step(
        &self,
        s: &PlanarState<T, N>,
        dt: T,
        ag: [[T; 2]; 3],
        currents: [T; PADS],
    ) -> PlanarState<T, N> {
        self.rk4_inner(s, dt, ag, currents, false).0
    }

    /// As [`rk4_step`](Self::rk4_step), with the work of the ground and of the dissipation
    /// over the step, integrated with the same RK4 weights (the augmented system
    /// `Ẇ_in = P_in`, `Ẇ_d = P_d`).
    pub fn rk4_step_with_work(
        &self,
        s: &PlanarState<T, N>,
        dt: T,
        ag: [[T; 2]; 3],
        currents: [T; PADS],
    ) -> (PlanarState<T, N>, Work<T>) {
        self.rk4_inner(s, dt, ag, currents, true)
    }

    fn rk4_inner(
        &self,
        s: &PlanarState<T, N>,
        dt: T,
        ag: [[T; 2]; 3],
        currents: [T; PADS],
        work: bool,
    ) -> (PlanarState<T, N>, Work<T>) {
        let half = dt * c::<T>(0.5);
        let s2 = |k: &PlanarState<T, N>, h: T| s.axpy(h, k);
        let k1 = self.derivative(s, ag[0], currents);
        let y2 = s2(&k1, half);
        let k2 = self.derivative(&y2, ag[1], currents);
        let y3 = s2(&k2, half);
        let k3 = self.derivative(&y3, ag[1], currents);
        let y4 = s2(&k3, dt);
        let k4 = self.derivative(&y4, ag[2], currents);
        let sixth = dt / c::<T>(6.0);
        let two = c::<T>(2.0);
        let mut out = *s;
        for i in 0..N {
            out.q[i] += (k1.q[i] + k2.q[i] * two + k3.q[i] * two + k4.q[i]) * sixth;
            out.v[i] += (k1.v[i] + k2.v[i] * two + k3.v[i] * two + k4.v[i]) * sixth;
        }
        let mut w = Work::default();
        if work {
            let stages = [
                (s, ag[0], T::one()),
                (&y2, ag[1], two),
                (&y3, ag[1], two),
                (&y4, ag[2], T::one()),
            ];
            for (y, g, wt) in stages {
                w.input += self.input_power(y, g) * wt * sixth;
                w.dissipated += self.dissipation(y, currents) * wt * sixth;
            }
        }
        (out, w)
    }
}
