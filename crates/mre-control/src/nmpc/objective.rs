//! The objective keys both nonlinear MPCs read (`[controllers.nmpc]` and
//! `[controllers.planar_nmpc]`, DESIGN §13): declared once, checked once, scaled once.
//!
//! Every residual of the objective is a physical quantity divided by a reference scale and
//! multiplied by the square root of its weight, so a unit weight means "this quantity at its
//! reference scale costs 1 per horizon point". The 1-D `nmpc` and `planar-nmpc` share the
//! control period, the prediction's substeps, the acceleration, current-rate, current-level
//! and soft-stroke terms, the rate limit, the ground preview, the QP's iteration cap and the
//! smooth peak surrogate; each section adds its own keys beside them
//! ([`crate::nmpc::NmpcSettings`], [`crate::planar::PlanarNmpcSettings`]).
//!
//! - `objective_settings!` declares a section's settings struct: the shared keys first (with
//!   their documentation and defaults), then the section's own, and a view
//!   [`ObjectiveSettings`] of the shared part (`objective()`).
//! - [`ObjectiveSettings::check`] checks the shared keys; its errors name the section's keys
//!   through an [`ObjectiveSection`] (`nmpc weight_rate`, `planar_nmpc weight_rate`).
//! - [`ObjectiveSettings::scaled`] gives the weights over their references squared, in the
//!   controller's float type ([`ScaledWeights`]).
//!
//! Why a macro and not one struct under `#[serde(flatten)]` (checked with serde 1.0.230 and
//! toml 0.9.12): a flattened struct makes serde buffer the whole table before the keys are
//! read, so (1) an unknown key and a value of the wrong type are reported at the table's
//! header line instead of the key's line (the catalogue's "c.toml, line 2" cases), (2) the
//! unknown-key message loses its list of the expected keys, and (3) the outer struct's
//! `Default` no longer applies to the flattened keys once the table is present (the planar
//! section's `weight_peak` default 2 would read as 0 as soon as any key is set). The macro
//! keeps the struct flat for serde, so keys, defaults, `deny_unknown_fields` and toml's
//! error positions stay exactly what they were.

use mre_model::{c, Real};

use crate::mpc::MpcError;

/// Declares a settings struct whose fields are the shared objective keys (documented here,
/// with their defaults) followed by the given ones (each `pub name: Type = default,`), its
/// `Default` (the shared defaults, then the optional `defaults { key: value, .. }` over them)
/// and, unless it is invoked with `@view`, `objective()`: the shared keys as an
/// [`ObjectiveSettings`].
macro_rules! objective_settings {
    (@view_fn view $name:ident) => {};
    (@view_fn $name:ident) => {
        impl $name {
            /// The keys shared with the other nonlinear MPC's section, for their check and
            /// their scaled weights.
            pub fn objective(&self) -> $crate::nmpc::objective::ObjectiveSettings {
                $crate::nmpc::objective::ObjectiveSettings {
                    ts: self.ts,
                    substeps: self.substeps,
                    accel_ref: self.accel_ref,
                    weight_accel: self.weight_accel,
                    rate_ref_a: self.rate_ref_a,
                    weight_rate: self.weight_rate,
                    current_ref_a: self.current_ref_a,
                    weight_current: self.weight_current,
                    stroke_soft_m: self.stroke_soft_m,
                    stroke_ref_m: self.stroke_ref_m,
                    weight_stroke: self.weight_stroke,
                    du_max_a: self.du_max_a,
                    preview: self.preview,
                    preview_tau_s: self.preview_tau_s,
                    max_iter: self.max_iter,
                    weight_peak: self.weight_peak,
                    peak_power: self.peak_power,
                }
            }
        }
    };
    (
        $(@$view:ident)?
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[$fmeta:meta])* pub $field:ident: $ty:ty = $default:expr, )*
        }
        $( defaults { $( $dfield:ident: $dval:expr ),* $(,)? } )?
    ) => {
        $(#[$meta])*
        pub struct $name {
            /// Control period Ts (s); the run's period (the registry sets it). Default 5 ms
            /// (DESIGN §3).
            pub ts: f64,
            /// RK4 substeps per control period in the prediction: the plant's
            /// `dt = ts / substeps`. Default 5 (dt = 1 ms, DESIGN §3), so that the prediction
            /// is the plant's own integrator.
            pub substeps: usize,
            /// Reference absolute floor acceleration (m/s²). Default 1 m/s².
            pub accel_ref: f64,
            /// Weight of the absolute floor accelerations (every floor, every horizon point;
            /// on the planar model each floor's centre accelerations in x and in y).
            /// Default 1.
            pub weight_accel: f64,
            /// Reference current change per control period (A). Default 1 A.
            pub rate_ref_a: f64,
            /// Weight of the current changes (continuity; on the planar model each pad's).
            /// Default 2 (chosen by `mre-sim tune nmpc --objective j1j2` on the tuning
            /// records, README "nmpc"; the planar section keeps the 1-D value).
            pub weight_rate: f64,
            /// Reference current level (A). Default 6 A (the coil's maximum, DESIGN §2).
            pub current_ref_a: f64,
            /// Weight of the current level (coil energy; drives the idle current to 0; > 0:
            /// it keeps the Hessian positive definite). Default 0.1: with the 1-D terminal
            /// cost on, 1e-3 and 0.01 (j1j2 score 0.9210 on the tuning records) left 1.6–5.7 A
            /// and 0.05–2.7 A in the quiet tail of Corralitos 000 / Sylmar 360 at 0.3 g; 0.1
            /// scores 0.9333 and leaves 0.002 / 0.40 A (README "nmpc").
            pub weight_current: f64,
            /// Isolator stroke (m; on the planar model each pad's `|u_k|`) beyond which the
            /// soft stroke bound costs. Default 5 mm (the edge of the identification
            /// envelope, DESIGN §2; chosen over 8 mm by `mre-sim tune nmpc`).
            pub stroke_soft_m: f64,
            /// Reference stroke excess (m). Default 1 mm.
            pub stroke_ref_m: f64,
            /// Weight of the stroke excess over `stroke_soft_m`. Default 10 (chosen by
            /// `mre-sim tune`).
            pub weight_stroke: f64,
            /// Largest current change per control period (A; of each pad). Default 6 A (no
            /// limit: the coil's range).
            pub du_max_a: f64,
            /// Ground acceleration over the horizon (on the planar model both components
            /// alike): `hold` the last measured value (default), `zero`, `decay` (the last
            /// value decaying with `preview_tau_s`), `slope` (the last value continued with
            /// the measured slope, the slope decaying with `preview_tau_s`) or `oscillator`
            /// (a damped oscillation at the causally estimated dominant frequency, decaying
            /// with `preview_tau_s`; refused by a build of mre-control without the
            /// `forecasts` feature), see [`crate::nmpc::preview`]. The planar nmpc refuses
            /// `slope` and `oscillator`.
            pub preview: $crate::nmpc::NmpcPreview,
            /// Time constant (s) of the `decay`, `slope` and `oscillator` previews (unused
            /// by `hold` and `zero`). Default 0.1 s.
            pub preview_tau_s: f64,
            /// Cap on the QP's active-set changes; 0: the solver's default `3·(2n − 1)` for
            /// its `n` decision currents.
            pub max_iter: u32,
            /// Weight of the smooth peak (L∞) surrogate: `weight_peak · ‖a/accel_ref‖_p²` over
            /// every costed floor acceleration of the horizon (see [`crate::nmpc::cost`]).
            /// 0: off. Default 0 in `[controllers.nmpc]`: `tune nmpc --objective j1j2` on the
            /// tuning records scored 2 best by 0.0076, but it raised J1 there (1.092 → 1.123),
            /// the index it is for, and it makes the f32 closed loop leave the f64 one by up
            /// to 10 % on peaks (README "nmpc"). Default 2 in `[controllers.planar_nmpc]`:
            /// chosen on the tuning pairs (Corralitos, Sylmar; 0.1–0.3 g) by the lowest mean
            /// of the J1 corner and peak θ ratios among 13 settings of `weight_yaw` (0, 1, 5,
            /// 20), `weight_stroke` (0, 1, 10, 100), `weight_rate` (0.5, 2), `weight_current`
            /// (0.01, 0.1), `preview` (hold, zero) and `weight_peak` (0, 2, 4) (README "The
            /// nonlinear MPC on the planar model").
            pub weight_peak: f64,
            /// The exponent `p` of the peak surrogate (even, 2 to 64): the larger, the closer
            /// to the peak. Default 8.
            pub peak_power: u32,
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                #[allow(unused_mut)]
                let mut s = Self {
                    ts: 5e-3,
                    substeps: 5,
                    accel_ref: 1.0,
                    weight_accel: 1.0,
                    rate_ref_a: 1.0,
                    weight_rate: 2.0,
                    current_ref_a: 6.0,
                    weight_current: 0.1,
                    stroke_soft_m: 5e-3,
                    stroke_ref_m: 1e-3,
                    weight_stroke: 10.0,
                    du_max_a: 6.0,
                    preview: $crate::nmpc::NmpcPreview::Hold,
                    preview_tau_s: 0.1,
                    max_iter: 0,
                    weight_peak: 0.0,
                    peak_power: 8,
                    $( $field: $default, )*
                };
                $( $( s.$dfield = $dval; )* )?
                s
            }
        }

        objective_settings!(@view_fn $($view)? $name);
    };
}
pub(crate) use objective_settings;

objective_settings! {
    @view
    /// The objective keys the two nonlinear MPCs share, as one value (plain data, not a TOML
    /// table: each section declares them flat with `objective_settings!`). Its `Default`
    /// is the 1-D `nmpc`'s.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct ObjectiveSettings {}
}

/// The names a section's errors give the shared keys: the section before the key, with the
/// unit or the range (`nmpc weight_rate`, `planar_nmpc substeps (1 to 20)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectiveSection {
    /// Keys that must be finite and > 0, in the order of [`ObjectiveSettings::check`].
    positive: [&'static str; 8],
    /// Keys that must be finite and ≥ 0, in the order of [`ObjectiveSettings::check`].
    non_negative: [&'static str; 5],
    /// `substeps` with its range.
    substeps: &'static str,
    /// The most substeps the section's prediction takes.
    max_substeps: usize,
    /// `peak_power` with its range.
    peak_power: &'static str,
}

/// An [`ObjectiveSection`] for the section `$s` (a string literal) whose prediction takes at
/// most `$max` (an integer literal) substeps.
macro_rules! section {
    ($s:literal, $max:literal) => {
        ObjectiveSection {
            positive: [
                concat!($s, " ts (s)"),
                concat!($s, " accel_ref (m/s²)"),
                concat!($s, " rate_ref_a (A)"),
                concat!($s, " current_ref_a (A)"),
                concat!($s, " stroke_ref_m (m)"),
                concat!($s, " du_max_a (A)"),
                concat!($s, " weight_current"),
                concat!($s, " preview_tau_s (s)"),
            ],
            non_negative: [
                concat!($s, " weight_accel"),
                concat!($s, " weight_rate"),
                concat!($s, " weight_stroke"),
                concat!($s, " stroke_soft_m (m)"),
                concat!($s, " weight_peak"),
            ],
            substeps: concat!($s, " substeps (1 to ", $max, ")"),
            max_substeps: $max,
            peak_power: concat!($s, " peak_power (even, 2 to 64)"),
        }
    };
}

impl ObjectiveSection {
    /// `[controllers.nmpc]` (at most `nmpc::MAX_SUBSTEPS` substeps).
    pub const NMPC: Self = section!("nmpc", 50);
    /// `[controllers.planar_nmpc]` (at most `planar::nmpc_settings::PLANAR_NMPC_MAX_SUBSTEPS`).
    pub const PLANAR_NMPC: Self = section!("planar_nmpc", 20);

    /// The most substeps the section's prediction takes (the range its message names).
    pub const fn max_substeps(&self) -> usize {
        self.max_substeps
    }
}

impl ObjectiveSettings {
    /// Checks the shared keys: `ts`, the references, `du_max_a`, `weight_current` and
    /// `preview_tau_s` finite and > 0; the other weights and `stroke_soft_m` finite and ≥ 0;
    /// `1 ≤ substeps ≤` the section's most; `peak_power` even in 2–64. Errors name the
    /// section's key.
    pub fn check(&self, section: &ObjectiveSection) -> Result<(), MpcError> {
        let positive = [
            self.ts,
            self.accel_ref,
            self.rate_ref_a,
            self.current_ref_a,
            self.stroke_ref_m,
            self.du_max_a,
            self.weight_current,
            self.preview_tau_s,
        ];
        for (what, value) in section.positive.into_iter().zip(positive) {
            if !(value.is_finite() && value > 0.0) {
                return Err(MpcError::NotPositive { what, value });
            }
        }
        let non_negative = [
            self.weight_accel,
            self.weight_rate,
            self.weight_stroke,
            self.stroke_soft_m,
            self.weight_peak,
        ];
        for (what, value) in section.non_negative.into_iter().zip(non_negative) {
            if !(value.is_finite() && value >= 0.0) {
                return Err(MpcError::Negative { what, value });
            }
        }
        if self.substeps == 0 || self.substeps > section.max_substeps {
            return Err(MpcError::OutOfRange {
                what: section.substeps,
                value: self.substeps as f64,
            });
        }
        if self.peak_power < 2 || self.peak_power > 64 || !self.peak_power.is_multiple_of(2) {
            return Err(MpcError::OutOfRange {
                what: section.peak_power,
                value: self.peak_power as f64,
            });
        }
        if cfg!(not(feature = "forecasts")) && self.preview == crate::nmpc::NmpcPreview::Oscillator
        {
            return Err(MpcError::Unsupported(
                "preview `oscillator` (this build of mre-control has no `forecasts` feature; \
                 the firmware leaves it out for flash)",
            ));
        }
        Ok(())
    }

    /// The shared terms' weights over their references squared, in the controller's float
    /// type (computed in f64, then converted).
    pub fn scaled<T: Real>(&self) -> ScaledWeights<T> {
        let sq = |x: f64| x * x;
        ScaledWeights {
            rate: c(self.weight_rate / sq(self.rate_ref_a)),
            cur: c(self.weight_current / sq(self.current_ref_a)),
            stroke: c(self.weight_stroke / sq(self.stroke_ref_m)),
            stroke_soft: c(self.stroke_soft_m),
            du_max: c(self.du_max_a),
            peak: c(self.weight_peak),
        }
    }
}

/// The shared terms' weights in the controller's float type ([`ObjectiveSettings::scaled`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledWeights<T> {
    /// `weight_rate / rate_ref_a²` (1/A²).
    pub rate: T,
    /// `weight_current / current_ref_a²` (1/A²).
    pub cur: T,
    /// `weight_stroke / stroke_ref_m²` (1/m²).
    pub stroke: T,
    /// `stroke_soft_m` (m).
    pub stroke_soft: T,
    /// `du_max_a` (A per control period).
    pub du_max: T,
    /// `weight_peak` (the surrogate is already normalised by `accel_ref`).
    pub peak: T,
}
