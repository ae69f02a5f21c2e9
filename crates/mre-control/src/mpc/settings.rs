//! The MPC's settings (serde, with documented defaults) and their validation.
//!
//! Every physical field is in SI units. The output references turn each output into a
//! dimensionless number (the output divided by a scale that is "large" for this cabinet), so a
//! unit weight means "an output at its reference scale costs 1 per step", whatever its unit.

use core::fmt;

use mre_model::ModelError;

/// Which moves are held inside the force band the semi-active isolator can produce
/// (DESIGN §2: `[F_min, F_max]` over `0 ≤ I ≤ I_safe(x)`, plus the rolling resistance).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BandMode {
    /// No band: only `|u| ≤ u_max` and `|Δu| ≤ Δu_max` (an active actuator).
    None,
    /// The first move inside the band of the present deflection and velocity.
    First,
    /// The first move as in `First`, and every later move `u_j` inside the band at the
    /// deflection and velocity that the previous plan, shifted to the present period, predicts
    /// from the measured state for that step (time-varying constraints, moved every step).
    /// Where those bands cannot be joined within `du_max`, the step is solved again as `First`.
    Horizon,
}

/// What the prediction assumes for the ground acceleration over the horizon (DESIGN §5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preview {
    /// Future ground acceleration zero (DESIGN §5.1 default).
    Zero,
    /// The last measured ground acceleration held over the horizon.
    Hold,
}

/// Which QP solver a run-time built MPC uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MpcBackend {
    /// The fixed-size, heap-free dual active-set solver ([`crate::mpc::fixed`]).
    Fixed,
    /// Clarabel's interior-point solver (needs the `std` feature).
    Clarabel,
}

/// Settings of the MPC primary law (DESIGN §5.1). All fields have defaults; unknown keys in a
/// TOML or JSON file are an error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpcSettings {
    /// Control period Ts (s). Default 5 ms: the controller period of DESIGN §3.
    pub ts: f64,
    /// Prediction horizon N (steps). Default 20 (100 ms, DESIGN §5.1): more than half a period
    /// of the 6 Hz fixed-base mode and about a third of the 0-A isolated mode (3.6 Hz).
    pub horizon: usize,
    /// Reference floor-1 (isolator) deflection (m). Default 5 mm: the edge of the isolator
    /// model's identification envelope (DESIGN §2).
    pub deflection_ref: f64,
    /// Reference inter-storey drift (m). Default 1 mm: 215 N of storey force at
    /// κ = 2.15e5 N/m (DESIGN §3), about 7 m/s² on a 30 kg floor.
    pub drift_ref: f64,
    /// Reference relative velocity (floor-1 velocity and velocity differences, m/s).
    /// Default 0.1 m/s: a 5 mm stroke at about 3 Hz.
    pub velocity_ref: f64,
    /// Reference absolute floor acceleration (m/s²). Default 1 m/s² (≈ 0.1 g), a third of the
    /// El Centro peak ground acceleration (0.28 g).
    pub accel_ref: f64,
    /// Weight on the normalised floor-1 deflection (–). Default 30: chosen by `mre-sim tune
    /// mpc-nn` on the tuning records only (DESIGN §9; weights 10–1000 × band × stroke guard,
    /// median J2 over the best constant current; README "Tuning"). At weight 1 the plan trades
    /// stroke for acceleration until the stroke leaves the envelope and the device (whose α(I)
    /// falls with current) pumps energy in. (Before the tuning protocol, 100 was chosen on El
    /// Centro, a held-out record.)
    pub deflection_weight: f64,
    /// Weight on the normalised drifts `x_{i} − x_{i−1}`, i ≥ 2 (–). Default 1.
    pub drift_weight: f64,
    /// Weight on the normalised velocities `ẋ_1`, `ẋ_i − ẋ_{i−1}` (–). Default 0.1: velocity
    /// is penalised mainly to damp the plan, deflection and acceleration are the goals.
    pub velocity_weight: f64,
    /// Weight on the normalised absolute floor accelerations (–). Default 1: acceleration is
    /// what the isolator is for (the article's headline is an 80 % reduction).
    pub accel_weight: f64,
    /// Weight on the force, `R = force_weight / u_max²` (–). Default 1e-3: a semi-active
    /// device dissipates, its force costs no supplied energy, so R only regularises.
    pub force_weight: f64,
    /// Weight on the force change, `S = rate_weight / du_max²` (–). Default 1e-2: smooths the
    /// plan against chattering between band edges without dominating the outputs.
    pub rate_weight: f64,
    /// Bound on the isolator force |u_j| (N). Default 500 N: about the largest force the
    /// isolator makes inside its envelope (459 N at 5 mm and 0 A, plus damping and the
    /// 8.8 N rolling resistance of the 90 kg cabinet).
    pub u_max: f64,
    /// Bound on the force change per period |u_j − u_{j−1}| (N). Default 50 N: the 193 N
    /// controllable span at 5 mm (k1·x·6 A) swept in about 20 ms, an MRE coil's response time.
    pub du_max: f64,
    /// Semi-active band constraint. Default `none`: chosen on the tuning records with the
    /// deflection weight (README "Tuning"; `first` and `horizon` scored 0.863–0.870 against
    /// 0.844 median J2 ratio); the inverse then makes the nearest force the device can.
    pub band: BandMode,
    /// With a band: when the band of a move does not meet its `u_max` and `du_max` bounds, the
    /// band wins (it is what the device can do): the first move is pinned to the band point
    /// nearest the last force, a later move (`horizon`) takes the band alone, and later boxes
    /// are widened to reach the first row. Default true: a semi-active force has a passive
    /// part (k·x + c·v) that follows the motion by itself, so near a velocity reversal the band
    /// moves by more than the command's rate limit within one period, and at strokes beyond
    /// the envelope the 0-A force alone exceeds u_max (on El Centro both happen within the
    /// first seconds, and the strict form then fails on most steps). Pinned steps are counted
    /// (`Mpc::rate_relaxed`). False gives the strict formulation: an empty row is infeasible
    /// and the step falls back.
    pub relax_rate_to_band: bool,
    /// Ground-acceleration preview. Default `zero` (DESIGN §5.1).
    pub preview: Preview,
    /// QP solver for a run-time built MPC. Default `fixed`: it solves the same QP exactly (an
    /// active-set method ends on the optimum, not near it) about 100× faster than Clarabel,
    /// heap-free. `clarabel` (feature `clarabel`) is the interior-point reference.
    pub backend: MpcBackend,
    /// Iteration cap of the fixed-size solver (added or dropped constraints). Default 0:
    /// automatic, 3·(2N − 1) (117 at N = 20; [`crate::mpc::iteration_cap`]), growing with
    /// the horizon as the number of rows does. On the El Centro QPs the most any solve needs
    /// is about a quarter of it (test `mpc_fixed_vs_clarabel`).
    pub max_iter: u32,
    /// Primal feasibility tolerance of the fixed-size solver, as a fraction of `u_max` (–).
    /// Default 1e-9 (5e-7 N), well under the 1e-3·u_max agreement required with Clarabel.
    /// With `f32` the solver uses at least 1e-5.
    pub feas_tol: f64,
    /// Clarabel's iteration cap. Default 200, Clarabel's own.
    pub clarabel_max_iter: u32,
    /// Clarabel's duality-gap tolerance (relative and absolute, –; feasibility uses the same).
    /// Default 1e-8, Clarabel's own: the reference solves to its stock accuracy.
    pub clarabel_tol: f64,
    /// Clarabel's preset. Default false: the stock settings (equilibration and iterative
    /// refinement on), so the backend is a reference. True: the settings tuned for speed on
    /// this QP family (`clarabel_backend::tuned_settings`: about 2× faster, objective gaps
    /// near 1e-4 relative late in the El Centro record).
    pub clarabel_tuned: bool,
    /// Current floor before hardening, for the two-stage controllers `mpc-nn` and
    /// `mpc-analytic` (A/A, 0..=1): once |x| exceeds `current_floor_stroke_m`, the current is
    /// never below this share of `I_safe(x)` (`TwoStage::with_current_floor`; it wins over the
    /// stroke guard and the energy rule, never over the safety clamp). The device hardens with
    /// the cube of the stroke, the more the lower the current (DESIGN §2, §13), which this
    /// MPC's linear model cannot see. Default 1 (beyond the stroke, the safe current itself):
    /// chosen on the tuning records only (`mre-sim suite --set tuning`, shares 0.6–1 × strokes
    /// 3–8 mm, lowest sum of the J1 and J2 median ratios over 0.1–0.3 g: 6.093 against 6.126
    /// without it; README "Tuning"). 0 turns it off. Not used by the MPC's QP itself.
    pub current_floor_share: f64,
    /// Stroke (m) beyond which `current_floor_share` applies; finite and ≥ 0. Default 5 mm
    /// (chosen with the share; the edge of the identification envelope, DESIGN §2).
    pub current_floor_stroke_m: f64,
}

impl Default for MpcSettings {
    fn default() -> Self {
        Self {
            ts: 5e-3,
            horizon: 20,
            deflection_ref: 5e-3,
            drift_ref: 1e-3,
            velocity_ref: 0.1,
            accel_ref: 1.0,
            deflection_weight: 30.0,
            drift_weight: 1.0,
            velocity_weight: 0.1,
            accel_weight: 1.0,
            force_weight: 1e-3,
            rate_weight: 1e-2,
            u_max: 500.0,
            du_max: 50.0,
            band: BandMode::None,
            relax_rate_to_band: true,
            preview: Preview::Zero,
            backend: MpcBackend::Fixed,
            max_iter: 0,
            feas_tol: 1e-9,
            clarabel_max_iter: 200,
            clarabel_tol: 1e-8,
            clarabel_tuned: false,
            current_floor_share: 1.0,
            current_floor_stroke_m: 5e-3,
        }
    }
}

/// Horizons a run-time built MPC supports (each is a const-generic instance).
pub const SUPPORTED_HORIZONS: [usize; 5] = [5, 10, 20, 30, 50];

/// What is wrong with an MPC's settings or setup.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum MpcError {
    /// A setting that must be strictly positive and finite is not.
    NotPositive {
        /// The setting's name and unit.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A setting that must be non-negative and finite is not.
    Negative {
        /// The setting's name and unit.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A share that must lie in 0..=1 is above 1.
    AboveOne {
        /// The setting's name and unit.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A count outside its allowed range (the range is in `what`).
    OutOfRange {
        /// The setting's name and its range, e.g. `"nmpc substeps (1 to 50)"`.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The horizon does not match the const-generic one, or is not among the supported ones.
    Horizon {
        /// Horizon asked for (steps).
        got: usize,
        /// What was expected, e.g. `"one of 5, 10, 20, 30, 50"`.
        expected: &'static str,
    },
    /// Every weight is zero: the cost does not determine the forces.
    NotPositiveDefinite,
    /// The Clarabel backend was asked for in a build without the `clarabel` feature.
    BackendUnavailable,
    /// The model could not be built or discretised.
    Model(ModelError),
    /// Clarabel refused the problem at setup.
    Solver(&'static str),
    /// A precomputed setup (prediction, inverse Hessian) was made for other settings: names
    /// what differs.
    SetupMismatch(&'static str),
    /// A setting's value this controller does not support (what and why in the text).
    Unsupported(&'static str),
}

impl fmt::Display for MpcError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MpcError::NotPositive { what, value } => {
                write!(f, "mpc setting {what} must be finite and > 0, got {value}")
            }
            MpcError::Negative { what, value } => {
                write!(f, "mpc setting {what} must be finite and >= 0, got {value}")
            }
            MpcError::AboveOne { what, value } => {
                write!(f, "mpc setting {what} must lie in 0..=1, got {value}")
            }
            MpcError::OutOfRange { what, value } => {
                write!(f, "mpc setting {what} is out of range, got {value}")
            }
            MpcError::Horizon { got, expected } => {
                write!(f, "mpc horizon {got} not supported: expected {expected}")
            }
            MpcError::NotPositiveDefinite => write!(
                f,
                "mpc cost is not positive definite: give force_weight, rate_weight or \
                 accel_weight a positive value"
            ),
            MpcError::BackendUnavailable => write!(
                f,
                "mpc backend \"clarabel\" needs the clarabel feature of mre-control; use \"fixed\""
            ),
            MpcError::Model(e) => write!(f, "mpc model: {e}"),
            MpcError::Solver(e) => write!(f, "mpc solver setup: {e}"),
            MpcError::SetupMismatch(what) => write!(
                f,
                "mpc precomputed setup does not match the settings: {what} differs \
                 (regenerate it, see mre_control::mpc::default_setup)"
            ),
            MpcError::Unsupported(what) => write!(f, "mpc setting {what} is not supported"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for MpcError {}

impl From<ModelError> for MpcError {
    fn from(e: ModelError) -> Self {
        MpcError::Model(e)
    }
}

fn positive(what: &'static str, value: f64) -> Result<(), MpcError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MpcError::NotPositive { what, value })
    }
}

fn non_negative(what: &'static str, value: f64) -> Result<(), MpcError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(MpcError::Negative { what, value })
    }
}

impl MpcSettings {
    /// Checks every field; the first bad one is named in the error.
    pub fn validate(&self) -> Result<(), MpcError> {
        positive("ts (s)", self.ts)?;
        if self.horizon == 0 {
            return Err(MpcError::Horizon {
                got: 0,
                expected: "at least 1 step",
            });
        }
        positive("deflection_ref (m)", self.deflection_ref)?;
        positive("drift_ref (m)", self.drift_ref)?;
        positive("velocity_ref (m/s)", self.velocity_ref)?;
        positive("accel_ref (m/s^2)", self.accel_ref)?;
        non_negative("deflection_weight (-)", self.deflection_weight)?;
        non_negative("drift_weight (-)", self.drift_weight)?;
        non_negative("velocity_weight (-)", self.velocity_weight)?;
        non_negative("accel_weight (-)", self.accel_weight)?;
        non_negative("force_weight (-)", self.force_weight)?;
        non_negative("rate_weight (-)", self.rate_weight)?;
        positive("u_max (N)", self.u_max)?;
        positive("du_max (N per period)", self.du_max)?;
        positive("feas_tol (-)", self.feas_tol)?;
        if self.clarabel_max_iter == 0 {
            return Err(MpcError::NotPositive {
                what: "clarabel_max_iter",
                value: 0.0,
            });
        }
        positive("clarabel_tol (-)", self.clarabel_tol)?;
        non_negative("current_floor_share (-)", self.current_floor_share)?;
        if self.current_floor_share > 1.0 {
            return Err(MpcError::AboveOne {
                what: "current_floor_share (share of I_safe)",
                value: self.current_floor_share,
            });
        }
        non_negative("current_floor_stroke_m (m)", self.current_floor_stroke_m)?;
        // The force enters the cost through R, S and the accelerations (D_a ≠ 0); with all
        // three zero the Hessian is singular.
        if self.force_weight == 0.0 && self.rate_weight == 0.0 && self.accel_weight == 0.0 {
            return Err(MpcError::NotPositiveDefinite);
        }
        if self.backend == MpcBackend::Clarabel && !cfg!(feature = "clarabel") {
            return Err(MpcError::BackendUnavailable);
        }
        Ok(())
    }

    /// Checks that the horizon is one of [`SUPPORTED_HORIZONS`].
    pub fn validate_supported_horizon(&self) -> Result<(), MpcError> {
        if SUPPORTED_HORIZONS.contains(&self.horizon) {
            Ok(())
        } else {
            Err(MpcError::Horizon {
                got: self.horizon,
                expected: "one of 5, 10, 20, 30, 50",
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_named() {
        assert!(MpcSettings::default().validate().is_ok());
        let bad = MpcSettings {
            u_max: -1.0,
            ..Default::default()
        };
        match bad.validate() {
            Err(MpcError::NotPositive { what, .. }) => assert!(what.contains("u_max")),
            other => panic!("{other:?}"),
        }
        let bad = MpcSettings {
            ts: f64::NAN,
            ..Default::default()
        };
        assert!(bad.validate().is_err());
        let bad = MpcSettings {
            force_weight: 0.0,
            rate_weight: 0.0,
            accel_weight: 0.0,
            ..Default::default()
        };
        assert_eq!(bad.validate(), Err(MpcError::NotPositiveDefinite));
        let bad = MpcSettings {
            current_floor_share: 1.5,
            ..Default::default()
        };
        match bad.validate() {
            Err(MpcError::AboveOne { what, value }) => {
                assert!(what.contains("current_floor_share") && value == 1.5)
            }
            other => panic!("{other:?}"),
        }
        let bad = MpcSettings {
            current_floor_stroke_m: -1e-3,
            ..Default::default()
        };
        match bad.validate() {
            Err(MpcError::Negative { what, .. }) => {
                assert!(what.contains("current_floor_stroke_m"))
            }
            other => panic!("{other:?}"),
        }
        let odd = MpcSettings {
            horizon: 7,
            ..Default::default()
        };
        assert!(odd.validate().is_ok());
        assert!(odd.validate_supported_horizon().is_err());
    }
}
