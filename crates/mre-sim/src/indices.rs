//! The evaluation indices J1–J12 of a run (shared by `suite`, `robust`, `tune` and the
//! Python sweep), and the few statistics and number formats their tables use.

use crate::report::Summary;
use crate::sim::Trace;

/// Step of the constant-current sweep that finds the best passive setting (A).
pub const SWEEP_STEP_A: f64 = 0.25;

/// The constant currents of the sweep, 0 to `i_max` in [`SWEEP_STEP_A`] steps (A).
pub fn sweep_currents(i_max: f64) -> Vec<f64> {
    (0..=((i_max / SWEEP_STEP_A + 1e-9).floor() as usize))
        .map(|k| k as f64 * SWEEP_STEP_A)
        .collect()
}

/// The evaluation indices of one run (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Indices {
    /// J1: peak absolute floor acceleration, max over floors (m/s²).
    pub peak_accel: f64,
    /// J2: RMS absolute floor acceleration, max over floors (m/s²).
    pub rms_accel: f64,
    /// J3: peak inter-storey drift of the storeys above floor 1, max over them (m).
    pub peak_drift: f64,
    /// J4: peak isolator stroke (m); 0 on the fixed base.
    pub peak_stroke: f64,
    /// J5: RMS isolator stroke (m).
    pub rms_stroke: f64,
    /// J6: peak base shear |Σ m_i a_i| (N).
    pub peak_base_shear: f64,
    /// J7: peak current (A).
    pub peak_current: f64,
    /// J8: RMS current (A).
    pub rms_current: f64,
    /// J9: current total variation per second (A/s).
    pub current_tv: f64,
    /// J10: coil energy ∫R·I² dt (J).
    pub coil_energy: f64,
    /// J11: time beyond the identification envelope (s).
    pub time_outside: f64,
    /// J12: whether the run diverged.
    pub diverged: bool,
}

/// Names and definitions of the indices, J1 … J12, for tables.
pub const INDEX_NAMES: [(&str, &str, &str); 12] = [
    (
        "J1",
        "peak absolute floor acceleration, max over floors",
        "m/s²",
    ),
    (
        "J2",
        "RMS absolute floor acceleration, max over floors",
        "m/s²",
    ),
    (
        "J3",
        "peak inter-storey drift above floor 1, max over storeys",
        "mm",
    ),
    ("J4", "peak isolator stroke", "mm"),
    ("J5", "RMS isolator stroke", "mm"),
    ("J6", "peak base shear |Σ m_i a_i|", "N"),
    ("J7", "peak coil current", "A"),
    ("J8", "RMS coil current", "A"),
    (
        "J9",
        "current total variation per second (chattering)",
        "A/s",
    ),
    ("J10", "coil energy ∫R·I² dt", "J"),
    ("J11", "time beyond the identification envelope", "s"),
    ("J12", "diverged (1) or not (0)", "–"),
];

impl Indices {
    /// The indices of a run from its summary and time histories.
    pub fn of(s: &Summary, trace: &Trace) -> Self {
        let max = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(*x));
        let rms_stroke = if s.peak_isolator_stroke_m.is_some() && !trace.is_empty() {
            (trace.x_floor(0).map(|x| x * x).sum::<f64>() / trace.len() as f64).sqrt()
        } else {
            0.0
        };
        Self {
            peak_accel: max(&s.peak_abs_accel_mps2),
            rms_accel: max(&s.rms_abs_accel_mps2),
            peak_drift: max(s.peak_drift_m.get(1..).unwrap_or(&[])),
            peak_stroke: s.peak_isolator_stroke_m.unwrap_or(0.0),
            rms_stroke,
            peak_base_shear: s.peak_base_shear_n,
            peak_current: s.peak_current_a.unwrap_or(0.0),
            rms_current: s.rms_current_a.unwrap_or(0.0),
            current_tv: s.current_tv_a_per_s.unwrap_or(0.0),
            coil_energy: s.coil_energy_j.unwrap_or(0.0),
            time_outside: s.time_outside_envelope_s.unwrap_or(0.0),
            diverged: s.diverged_at_s.is_some(),
        }
    }

    /// The twelve values in table order (J3–J5 in mm, J12 as 0 or 1).
    pub fn values(&self) -> [f64; 12] {
        [
            self.peak_accel,
            self.rms_accel,
            self.peak_drift * 1e3,
            self.peak_stroke * 1e3,
            self.rms_stroke * 1e3,
            self.peak_base_shear,
            self.peak_current,
            self.rms_current,
            self.current_tv,
            self.coil_energy,
            self.time_outside,
            f64::from(u8::from(self.diverged)),
        ]
    }
}

/// Median (of the finite values; NaN if none).
pub fn median(v: &[f64]) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// `a / b`, or NaN when `b` is not positive (a ratio against a reference run).
pub fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 {
        a / b
    } else {
        f64::NAN
    }
}

pub use crate::report::rms;

/// A CSV cell: shortest round-trip exponent form, empty when not finite.
pub fn csv_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

/// A Markdown table cell with `p` decimals, `–` when not finite.
pub fn md_num(v: f64, p: usize) -> String {
    if v.is_finite() {
        format!("{v:.p$}")
    } else {
        "–".into()
    }
}

/// The indices that are judged against a best constant current (J1–J6), in table order.
pub const REFERENCED: [&str; 6] = ["J1", "J2", "J3", "J4", "J5", "J6"];

/// J1–J6 of a run in [`REFERENCED`] order (SI units).
pub fn referenced_values(j: &Indices) -> [f64; 6] {
    [
        j.peak_accel,
        j.rms_accel,
        j.peak_drift,
        j.peak_stroke,
        j.rms_stroke,
        j.peak_base_shear,
    ]
}

/// For each of J1–J6, the position in `sweep` (the constant-current sweep, in increasing
/// current) of the run best for THAT index: the lowest value among the runs that did not
/// diverge, ties to the lower current; 0 when every run diverged. Entry 0 is the J1-chosen
/// best constant current of DESIGN §9, entry 1 the J2-chosen one.
pub fn best_per_index(sweep: &[Indices]) -> [usize; 6] {
    std::array::from_fn(|n| {
        (0..sweep.len())
            .filter(|&k| !sweep[k].diverged)
            .min_by(|&a, &b| {
                referenced_values(&sweep[a])[n].total_cmp(&referenced_values(&sweep[b])[n])
            })
            .unwrap_or(0)
    })
}

/// J1–J6 of `j`, each divided by the same index of the sweep run best for that index
/// (`best` from [`best_per_index`]): the fair reference (DESIGN §9).
pub fn vs_best_per_index(j: &Indices, sweep: &[Indices], best: &[usize; 6]) -> [f64; 6] {
    let v = referenced_values(j);
    std::array::from_fn(|n| ratio(v[n], referenced_values(&sweep[best[n]])[n]))
}
