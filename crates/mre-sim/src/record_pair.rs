//! Two-component ground motions (DESIGN §14): the two horizontal components of one station
//! together, the first along x (swappable), scaled by the PGA of the larger component or by
//! a factor. The four bundled pairs are named by station: `elcentro-pair`, `corralitos-pair`,
//! `sylmar-pair`, `pacoima-pair`.

use crate::catalogue::RecordSet;
use crate::record::{load_bundled, GroundMotion, RecordError};

/// One bundled pair: its name and the bundled component records (x first).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BundledPair {
    /// Name usable as `--record` with `--planar`.
    pub name: &'static str,
    /// The bundled component records (`catalogue::BUNDLED` names), along x then y.
    pub components: [&'static str; 2],
}

/// The four bundled pairs (DESIGN §9, §14), in catalogue order.
pub const PAIRS: [BundledPair; 4] = [
    BundledPair {
        name: "elcentro-pair",
        components: ["elcentro", "elcentro-270"],
    },
    BundledPair {
        name: "corralitos-pair",
        components: ["corralitos-000", "corralitos-090"],
    },
    BundledPair {
        name: "sylmar-pair",
        components: ["sylmar-090", "sylmar-360"],
    },
    BundledPair {
        name: "pacoima-pair",
        components: ["pacoima-164", "pacoima-254"],
    },
];

/// The bundled pair called `name`.
pub fn find(name: &str) -> Option<&'static BundledPair> {
    PAIRS.iter().find(|p| p.name == name)
}

/// The names of the bundled pairs, comma-separated (for error messages).
pub fn known_names() -> String {
    PAIRS.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
}

/// Relative tolerance on the two components' time steps being the same.
const DT_MATCH_REL: f64 = 1e-9;

/// A two-component ground motion: `x` along the plan's x axis, `y` along y (m/s²). The two
/// share their time step; a shorter component is at rest after its last sample.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundPair {
    /// Name (the pair's, or `x+y` of the components).
    pub name: String,
    /// Component along x.
    pub x: GroundMotion,
    /// Component along y.
    pub y: GroundMotion,
}

impl GroundPair {
    /// Two components with the same time step.
    pub fn new(
        name: impl Into<String>,
        x: GroundMotion,
        y: GroundMotion,
    ) -> Result<Self, RecordError> {
        let name = name.into();
        if ((x.dt - y.dt) / x.dt).abs() > DT_MATCH_REL {
            return Err(RecordError::Invalid {
                name,
                message: format!(
                    "the components have different time steps: {} has {} s, {} has {} s \
                     (resample one of them first)",
                    x.name, x.dt, y.name, y.dt
                ),
            });
        }
        Ok(Self { name, x, y })
    }

    /// A bundled pair by name (see [`PAIRS`]).
    pub fn bundled(name: &str) -> Result<Self, RecordError> {
        let p = find(name).ok_or_else(|| RecordError::UnknownName {
            name: name.into(),
            known: known_names(),
        })?;
        let load = |n: &str| {
            crate::catalogue::find(n)
                .ok_or_else(|| RecordError::UnknownName {
                    name: n.into(),
                    known: crate::catalogue::known_names(),
                })
                .and_then(load_bundled)
        };
        Self::new(p.name, load(p.components[0])?, load(p.components[1])?)
    }

    /// Tuning or held-out (DESIGN §9): the set of the pair's x component (both components of a
    /// station are in the same set).
    pub fn set(&self) -> Option<RecordSet> {
        crate::catalogue::find(&self.x.name).map(|b| b.set)
    }

    /// The pair with its components exchanged (the second along x).
    pub fn swapped(&self) -> Self {
        Self {
            name: format!("{} (swapped)", self.name),
            x: self.y.clone(),
            y: self.x.clone(),
        }
    }

    /// PGA of the larger component (g).
    pub fn pga_g(&self) -> f64 {
        self.x.pga_g().max(self.y.pga_g())
    }

    /// Both components multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Result<Self, RecordError> {
        Ok(Self {
            name: self.name.clone(),
            x: self.x.scaled(factor)?,
            y: self.y.scaled(factor)?,
        })
    }

    /// The factor that brings the larger component's PGA to `target_g` (g).
    pub fn factor_for_pga(&self, target_g: f64) -> Result<f64, RecordError> {
        let larger = if self.x.pga() >= self.y.pga() {
            &self.x
        } else {
            &self.y
        };
        crate::intensity::factor_for_pga(larger, target_g)
    }

    /// Both components scaled by one factor so that the larger PGA is `target_g` (g).
    pub fn scaled_to_pga(&self, target_g: f64) -> Result<Self, RecordError> {
        self.scaled(self.factor_for_pga(target_g)?)
    }

    /// The first `duration_s` seconds of both components.
    pub fn truncated(&self, duration_s: f64) -> Result<Self, RecordError> {
        Ok(Self {
            name: self.name.clone(),
            x: self.x.truncated(duration_s)?,
            y: self.y.truncated(duration_s)?,
        })
    }

    /// Duration (s): that of the longer component.
    pub fn duration(&self) -> f64 {
        self.x.duration().max(self.y.duration())
    }

    /// Ground acceleration `(a_gx, a_gy)` at `t` (m/s²), each linearly interpolated.
    #[inline]
    pub fn accel_at(&self, t: f64) -> [f64; 2] {
        [self.x.accel_at(t), self.y.accel_at(t)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_pairs_load_with_matching_steps() {
        for p in PAIRS {
            let g = GroundPair::bundled(p.name).unwrap();
            assert_eq!(g.x.name, p.components[0]);
            assert_eq!(g.y.name, p.components[1]);
            assert!(g.pga_g() > 0.05, "{}: {}", p.name, g.pga_g());
            assert!(g.set().is_some());
        }
        let e = GroundPair::bundled("elcentro-pair").unwrap();
        assert_eq!(e.set(), Some(RecordSet::HeldOut));
        assert_eq!(
            GroundPair::bundled("sylmar-pair").unwrap().set(),
            Some(RecordSet::Tuning)
        );
        // ELC180 (0.2808 g, DESIGN §4) is the larger El Centro component.
        assert!((e.pga_g() - e.x.pga_g()).abs() < 1e-12 && e.y.pga_g() < e.x.pga_g());
    }

    #[test]
    fn scaling_goes_by_the_larger_component_and_swapping_exchanges_axes() {
        let e = GroundPair::bundled("elcentro-pair").unwrap();
        let s = e.scaled_to_pga(0.2).unwrap();
        assert!((s.pga_g() - 0.2).abs() < 1e-12);
        let ratio = s.y.pga() / s.x.pga();
        assert!(
            (ratio - e.y.pga() / e.x.pga()).abs() < 1e-12,
            "same factor on both"
        );
        let w = e.swapped();
        assert_eq!(w.x, e.y);
        assert_eq!(w.y, e.x);
        let ws = w.scaled_to_pga(0.2).unwrap();
        assert!(
            (ws.y.pga_g() - 0.2).abs() < 1e-12,
            "the larger is now along y"
        );
        let t = 3.217;
        let (a, b) = (e.accel_at(t), w.accel_at(t));
        assert_eq!((a[0], a[1]), (b[1], b[0]));
    }

    #[test]
    fn bad_names_and_steps_are_refused() {
        let err = GroundPair::bundled("elcentro").unwrap_err().to_string();
        assert!(err.contains("elcentro-pair"), "{err}");
        let x = GroundMotion::new("a", 0.01, vec![0.0, 1.0], "test").unwrap();
        let y = GroundMotion::new("b", 0.02, vec![0.0, 1.0], "test").unwrap();
        let err = GroundPair::new("ab", x, y).unwrap_err().to_string();
        assert!(err.contains("different time steps"), "{err}");
        let e = GroundPair::bundled("elcentro-pair").unwrap();
        assert!(e.scaled_to_pga(-1.0).is_err());
        assert!(e.scaled(f64::NAN).is_err());
    }
}
