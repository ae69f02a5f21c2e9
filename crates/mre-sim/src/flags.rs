//! Results that are legal but not to be trusted (issue 21, class 10), said in the run's
//! `warnings` (stderr and `summary.json`) after the run, never silently:
//!
//! - **negative tangent stiffness**: the identified cubic α(I) = α0 + α1·I + α2·I² is negative
//!   at high currents (nominal: α(6 A) = −3.06·10⁹ N/m³, Table 1 of the article), so the
//!   isolator's tangent stiffness k(I) + 3·α(I)·x² turns negative beyond a few mm at 6 A. A
//!   controller that holds a high current while the stroke grows (clipped-optimal on El
//!   Centro: 34 mm at 6 A) runs the model on a snap-through branch it was never identified
//!   on; the accelerations that follow (2,371 m/s²) are the polynomial's, not the isolator's.
//!   The state stays finite and under the 50 mm stop, so no divergence is declared.
//! - **implausible accelerations**: a floor's peak absolute acceleration beyond
//!   [`MAX_PLAUSIBLE_FLOOR_ACCEL_MPS2`].
//! - **a constant current the clamp lowered**: `passive` (or a label such as `passive-6.00A`)
//!   run at a lower current than asked, because the safety clamp lowered it.

use mre_model::IsolatorParams;

use crate::report::Summary;
use crate::sim::RunOutput;

/// A floor acceleration (m/s²) beyond which a run's peak is flagged: 10 g, far beyond what a
/// base-isolated cabinet under recorded ground motion (PGA ≤ 1.8 g) can see physically.
pub const MAX_PLAUSIBLE_FLOOR_ACCEL_MPS2: f64 = 10.0 * mre_model::G;

/// The isolator's tangent stiffness k(I) + 3·α(I)·x² (N/m) at current `i` (A) and stroke
/// `x` (m), the derivative of the model's elastic force.
pub fn tangent_stiffness(p: &IsolatorParams<f64>, i: f64, x: f64) -> f64 {
    let alpha = p.alpha0 + p.alpha1 * i + p.alpha2 * i * i;
    p.k0 + p.k1 * i + 3.0 * alpha * x * x
}

/// Appends to `summary.warnings` what makes the run's results untrustworthy. `plant` is the
/// isolator the plant ran with (`None` on a fixed base); `asked_current_a` the constant
/// current a `passive` run was asked for.
pub fn flag_run(
    summary: &mut Summary,
    out: &RunOutput,
    plant: Option<&IsolatorParams<f64>>,
    asked_current_a: Option<f64>,
) {
    let tr = &out.trace;
    let dt = summary.dt_s;
    if let Some(p) = plant {
        let mut time = 0.0;
        let mut worst: Option<(f64, f64, f64)> = None; // (x, I, t)
        for ((x, i), t) in tr.x_floor(0).zip(&tr.current).zip(&tr.t) {
            let Some(i) = *i else { continue };
            if tangent_stiffness(p, i, x) < 0.0 {
                time += dt;
                if worst.is_none_or(|w| x.abs() > w.0.abs()) {
                    worst = Some((x, i, *t));
                }
            }
        }
        if let Some((x, i, t)) = worst {
            summary.warnings.push(format!(
                "the isolator ran {time:.3} s where its model's tangent stiffness \
                 k(I) + 3·α(I)·x² is negative (worst: x = {:.1} mm at I = {i:.2} A, t = {t:.2} s): \
                 α(I) < 0 at high currents softens the identified spring beyond a few mm, so the \
                 response there (peak |a| {:.0} m/s²) is outside the model's validity",
                x * 1e3,
                summary
                    .peak_abs_accel_mps2
                    .iter()
                    .copied()
                    .fold(0.0, f64::max)
            ));
        }
    }
    for (k, &a) in summary.peak_abs_accel_mps2.iter().enumerate() {
        if a > MAX_PLAUSIBLE_FLOOR_ACCEL_MPS2 {
            summary.warnings.push(format!(
                "floor {}: peak |a| = {a:.0} m/s² ({:.0} g) is beyond anything physical for \
                 this structure; treat the run's figures as a failure of the model or the \
                 controller, not as a result",
                k + 1,
                a / mre_model::G
            ));
        }
    }
    if let Some(asked) = asked_current_a {
        let c = &out.counters;
        if c.clamped_steps > 0 {
            summary.warnings.push(format!(
                "the constant current of {asked} A was lowered by the safety clamp at {} of {} \
                 control steps (RMS current {:.2} A): the run is not at {asked} A throughout",
                c.clamped_steps,
                c.control_steps,
                summary.rms_current_a.unwrap_or(0.0)
            ));
        }
    }
}
