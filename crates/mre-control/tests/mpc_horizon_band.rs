//! The `horizon` band mode: every move of the horizon is bounded by the semi-active band at the
//! state the previous plan, shifted to the present period, predicts from the measured state.
//! Checked on El Centro in closed loop (issue 12): the constraints of each step's QP are the
//! bands recomputed here independently, the solved plan satisfies them, and the force applied
//! lies in the band of the measured state.

mod mpc_support;

use mpc_support::*;
use mre_control::mpc::{BandMode, FixedMpc, MpcSettings};
use mre_model::{Isolator, IsolatorLimits, IsolatorParams, ShearBuilding};
use nalgebra::SVector;

const N: usize = 20;

/// The isolator with the nominal clamp (no parameter box). With the robust clamp of issue 25
/// (the default, ±20 %) the horizon band's QP is infeasible on 497 of these 1200 steps: the
/// band at large predicted strokes narrows below the widened rate rows (README, departures);
/// this test checks the QP rows the band mode builds, so it pins the nominal clamp.
fn nominal() -> Isolator<f64> {
    let l = IsolatorLimits {
        clamp_uncertainty: 0.0,
        ..Default::default()
    };
    Isolator::new(IsolatorParams::default(), l).unwrap()
}

/// Whole-isolator band (N) at deflection `x`, velocity `v`: MRE band plus rolling resistance.
fn band(x: f64, v: f64) -> (f64, f64) {
    let (lo, hi) = nominal().band(x, v);
    let f = btu().force(v);
    (lo + f, hi + f)
}

#[test]
fn horizon_band_constraints_hold_along_the_time_series() {
    let settings = MpcSettings {
        band: BandMode::Horizon,
        ..Default::default()
    };
    let mut mpc =
        FixedMpc::<f64, 3, 6, N>::fixed(&settings, &ShearBuilding::cabinet(), nominal(), btu())
            .unwrap();
    let rec = elcentro();
    // The previous good plan and the age it had when this step started, kept from outside.
    let mut prev: Option<([f64; N], usize)> = None;
    let (mut checked_rows, mut solved, mut steps, mut first_in_band) =
        (0usize, 0usize, 0usize, 0usize);
    let mut worst_plan_violation = 0.0f64;
    let mut retries_seen = 0u64;
    run_ideal(&mut mpc, &rec, 6.0, |law, st| {
        steps += 1;
        let qp = law.last_step();
        let (x, v) = (st.m.state.x[0], st.m.state.v[0]);
        let tol = 1e-6 * (1.0 + settings.u_max);
        let ok = st.diag.status.is_ok();
        // The first move: inside the band of the measured state (unless the band was pinned
        // because it moved away faster than du_max; then u_0 is a band point itself).
        let (blo, bhi) = band(x, v);
        if ok && st.u >= blo - tol && st.u <= bhi + tol {
            first_in_band += 1;
        }
        if ok {
            solved += 1;
        }
        // Later moves: the QP rows equal the band at the state predicted by the shifted
        // previous plan from the present state (recomputed here by plain simulation).
        let retried = law.horizon_retries() > retries_seen;
        retries_seen = law.horizon_retries();
        if let (true, Some((plan, age))) = (ok && !retried, prev) {
            let mut z = SVector::<f64, 6>::zeros();
            for i in 0..3 {
                z[i] = st.m.state.x[i];
                z[3 + i] = st.m.state.v[i];
            }
            let model = &law.prediction().model;
            for j in 1..N {
                z = model.ad * z + model.bd * plan[(j - 1 + age + 1).min(N - 1)] + model.ed * 0.0; // preview zero
                let (blo, bhi) = band(z[0], z[3]);
                // Row j is the band intersected with the design bounds (or the band alone).
                assert!(
                    qp.lo[j] >= blo - tol && qp.hi[j] <= bhi + tol,
                    "step {}: row {j} [{}, {}] not inside band [{blo}, {bhi}]",
                    st.k,
                    qp.lo[j],
                    qp.hi[j]
                );
                checked_rows += 1;
            }
            // The solved plan satisfies every row.
            let sol = law.last_solution();
            for j in 0..N {
                worst_plan_violation = worst_plan_violation
                    .max(qp.lo[j] - sol.u[j])
                    .max(sol.u[j] - qp.hi[j]);
            }
        }
        prev = law.predicted_plan().map(|(p, age)| (*p, age));
    });
    println!(
        "horizon band: {steps} steps, {solved} solved, {first_in_band} first moves in band, \
         {checked_rows} later rows checked, worst plan violation {worst_plan_violation:.2e} N"
    );
    assert!(solved > steps * 9 / 10, "{solved} of {steps}");
    assert!(checked_rows > (N - 1) * steps / 2, "{checked_rows}");
    assert_eq!(first_in_band, solved);
    assert!(
        worst_plan_violation <= 1e-6 * (1.0 + settings.u_max),
        "{worst_plan_violation}"
    );
}
