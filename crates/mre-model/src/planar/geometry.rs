//! Plan geometry of the planar cabinet (DESIGN §14): floor plan, mass eccentricity, corner
//! columns and pad positions, and the per-floor mass and per-storey stiffness matrices in the
//! diaphragm coordinates `(x, y, θ)` at the geometric centre (m, m, rad).
//!
//! Small rotations: a point at plan position `(p_x, p_y)` of a floor moves by
//! `B(p)·q = (x − p_y θ, y + p_x θ)`, with `B(p) = [[1, 0, −p_y], [0, 1, p_x]]`. A force `F`
//! acting at that point gives the generalised force `B(p)ᵀ F`.

use nalgebra::{Matrix2x3, Matrix3, Vector2};

use crate::building::{BaseCondition, ShearBuilding};
use crate::error::{finite, positive, ModelError};
use crate::real::{c, Real};

/// Number of MRE pads under floor 1 (DESIGN §14: two pads driven separately).
pub const PADS: usize = 2;

/// The floor plan and where things sit on it (m).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct Plan<T> {
    /// Plan dimension along x (m); DESIGN §14: 0.6 m (a 19-inch rack's width).
    pub width_x: T,
    /// Plan dimension along y (m); DESIGN §14: 1.0 m (its depth).
    pub depth_y: T,
    /// Offset of every floor's centre of mass from the geometric centre along x (m); default 0.
    pub ecc_x: T,
    /// Offset of every floor's centre of mass along y (m); DESIGN §14: 0.10 m (payload
    /// towards the back).
    pub ecc_y: T,
    /// Pad positions `(p_x, p_y)` (m); DESIGN §14: (0, ±0.35 m).
    pub pads: [[T; 2]; PADS],
}

impl<T: Real> Default for Plan<T> {
    /// The reference rack of DESIGN §14.
    fn default() -> Self {
        Self {
            width_x: c(0.6),
            depth_y: c(1.0),
            ecc_x: T::zero(),
            ecc_y: c(0.10),
            pads: [[T::zero(), c(0.35)], [T::zero(), c(-0.35)]],
        }
    }
}

impl<T: Real> Plan<T> {
    /// The reference plan with another eccentricity `(e_x, e_y)` (m).
    pub fn with_eccentricity(ecc_x: T, ecc_y: T) -> Self {
        Self {
            ecc_x,
            ecc_y,
            ..Self::default()
        }
    }

    /// Checks: positive finite plan dimensions, finite eccentricity and pad positions, both
    /// inside the plan.
    pub fn validate(&self) -> Result<(), ModelError> {
        positive("plan width_x (m)", 0, self.width_x)?;
        positive("plan depth_y (m)", 0, self.depth_y)?;
        finite("plan ecc_x (m)", 0, self.ecc_x)?;
        finite("plan ecc_y (m)", 0, self.ecc_y)?;
        let (hx, hy) = (self.width_x * c(0.5), self.depth_y * c(0.5));
        if self.ecc_x.abs() > hx || self.ecc_y.abs() > hy {
            return Err(ModelError::EmptyRange {
                what: "plan eccentricity must lie inside the plan (|e_x| <= width/2, |e_y| <= depth/2)",
                lo: crate::real::to_f64(self.ecc_x),
                hi: crate::real::to_f64(self.ecc_y),
            });
        }
        for (k, p) in self.pads.iter().enumerate() {
            finite("pad position x (m)", k + 1, p[0])?;
            finite("pad position y (m)", k + 1, p[1])?;
            if p[0].abs() > hx || p[1].abs() > hy {
                return Err(ModelError::EmptyRange {
                    what: "pad position must lie inside the plan",
                    lo: crate::real::to_f64(p[0]),
                    hi: crate::real::to_f64(p[1]),
                });
            }
        }
        Ok(())
    }

    /// The four plan corners `(±a/2, ±b/2)` (m), where the columns stand.
    pub fn corners(&self) -> [[T; 2]; 4] {
        let (hx, hy) = (self.width_x * c(0.5), self.depth_y * c(0.5));
        [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]
    }

    /// Rotary inertia of a floor of mass `m` (kg) about its centre of mass, `m(a² + b²)/12`
    /// (kg·m², a uniform rectangular slab; DESIGN §14).
    pub fn rotary_inertia(&self, m: T) -> T {
        m * (self.width_x * self.width_x + self.depth_y * self.depth_y) / c(12.0)
    }

    /// Mass matrix (kg, kg·m, kg·m²) of a floor of mass `m` in the centre coordinates: the
    /// centre of mass moves by `B(e)·q`, so `M = m·B(e)ᵀB(e) + J_c·e_θe_θᵀ`.
    pub fn floor_mass_matrix(&self, m: T) -> Matrix3<T> {
        let (ex, ey) = (self.ecc_x, self.ecc_y);
        let j = self.rotary_inertia(m) + m * (ex * ex + ey * ey);
        Matrix3::new(
            m,
            T::zero(),
            -m * ey,
            T::zero(),
            m,
            m * ex,
            -m * ey,
            m * ex,
            j,
        )
    }

    /// Storey matrix (N/m, N, N·m per rad) of a coefficient `k` (stiffness or damping) shared
    /// by the four corner columns, `k/4` each in x and in y: `Σ k/4·B(p)ᵀB(p)`.
    pub fn storey_matrix(&self, k: T) -> Matrix3<T> {
        let quarter = k * c(0.25);
        self.corners().iter().fold(Matrix3::zeros(), |acc, p| {
            let b = point_map(*p);
            acc + b.transpose() * b * quarter
        })
    }
}

/// The map `B(p)` from the diaphragm coordinates `(x, y, θ)` to the plan displacement of the
/// point `p = (p_x, p_y)` (m).
#[inline]
pub fn point_map<T: Real>(p: [T; 2]) -> Matrix2x3<T> {
    Matrix2x3::new(T::one(), T::zero(), -p[1], T::zero(), T::one(), p[0])
}

/// Displacement (or velocity, acceleration) of the plan point `p` for the diaphragm vector
/// `q = (x, y, θ)`: `(x − p_y θ, y + p_x θ)`.
#[inline]
pub fn at_point<T: Real>(p: [T; 2], q: &nalgebra::Vector3<T>) -> Vector2<T> {
    Vector2::new(q[0] - p[1] * q[2], q[1] + p[0] * q[2])
}

/// Generalised force `B(p)ᵀ F` of a plan force `F` (N) acting at point `p`:
/// `(F_x, F_y, p_x F_y − p_y F_x)`.
#[inline]
pub fn generalised<T: Real>(p: [T; 2], f: &Vector2<T>) -> nalgebra::Vector3<T> {
    nalgebra::Vector3::new(f[0], f[1], p[0] * f[1] - p[1] * f[0])
}

/// The planar cabinet: per floor the mass matrix and its inverse, per storey the stiffness and
/// damping matrices of the corner columns (DESIGN §3 values split over four columns).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarBuilding<T, const N: usize> {
    shear: ShearBuilding<T, N>,
    plan: Plan<T>,
    mass: [Matrix3<T>; N],
    mass_inv: [Matrix3<T>; N],
    stiffness: [Matrix3<T>; N],
    damping: [Matrix3<T>; N],
}

impl<T: Real, const N: usize> PlanarBuilding<T, N> {
    /// Builds the planar model of a shear building (its masses, storey stiffnesses and
    /// dampings, DESIGN §3) on a plan. The damping is proportional: each column carries a
    /// quarter of the storey damping, as of the stiffness.
    pub fn new(shear: ShearBuilding<T, N>, plan: Plan<T>) -> Result<Self, ModelError> {
        plan.validate()?;
        let mut mass = [Matrix3::zeros(); N];
        let mut mass_inv = [Matrix3::zeros(); N];
        let mut stiffness = [Matrix3::zeros(); N];
        let mut damping = [Matrix3::zeros(); N];
        for i in 0..N {
            mass[i] = plan.floor_mass_matrix(shear.masses()[i]);
            // Positive definite (J_c > 0), so the inverse exists; refuse anything else.
            mass_inv[i] = mass[i].try_inverse().ok_or(ModelError::NotPositive {
                what: "floor mass matrix determinant",
                index: i + 1,
                value: 0.0,
            })?;
            stiffness[i] = plan.storey_matrix(shear.stiffnesses()[i]);
            damping[i] = plan.storey_matrix(shear.dampings()[i]);
        }
        Ok(Self {
            shear,
            plan,
            mass,
            mass_inv,
            stiffness,
            damping,
        })
    }

    /// The shear building the planar model was made from.
    pub fn shear(&self) -> &ShearBuilding<T, N> {
        &self.shear
    }

    /// The plan.
    pub fn plan(&self) -> &Plan<T> {
        &self.plan
    }

    /// Mass matrix of floor `i` (0-based).
    pub fn mass_matrix(&self, i: usize) -> &Matrix3<T> {
        &self.mass[i]
    }

    /// Inverse mass matrix of floor `i` (0-based).
    pub fn mass_matrix_inv(&self, i: usize) -> &Matrix3<T> {
        &self.mass_inv[i]
    }

    /// Stiffness matrix of storey `i` (0-based; storey 0 ties floor 1 to the ground).
    pub fn storey_stiffness(&self, i: usize) -> &Matrix3<T> {
        &self.stiffness[i]
    }

    /// Damping matrix of storey `i` (0-based).
    pub fn storey_damping(&self, i: usize) -> &Matrix3<T> {
        &self.damping[i]
    }

    /// Whether storey `i` exists under a base condition (storey 0 only on a fixed base).
    #[inline]
    pub fn has_storey(i: usize, base: BaseCondition) -> bool {
        i > 0 || base == BaseCondition::Fixed
    }
}

impl<T: Real> PlanarBuilding<T, 3> {
    /// The reference cabinet (DESIGN §3) on the reference plan (DESIGN §14).
    pub fn cabinet() -> Self {
        Self::new(ShearBuilding::cabinet(), Plan::default())
            .unwrap_or_else(|_| unreachable!("the reference cabinet is valid"))
    }
}
