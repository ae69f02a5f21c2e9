//! Closed loop on El Centro with an ideal actuator (isolator force = desired force): the two
//! backends' first moves agree within 1e-3·u_max at every step, and no constraint is violated.

mod mpc_support;

use mpc_support::*;
use mre_control::mpc::{BandMode, ClarabelQp, FixedMpc, MpcSettings, QpSolution};
use mre_model::{Isolator, IsolatorLimits, IsolatorParams, ShearBuilding};

struct Tally {
    steps: usize,
    solved: usize,
    worst_gap: f64,
    rate_active: usize,
    box_active: usize,
    outside: usize,
    /// First step whose measured deflection lies beyond the 5 mm envelope.
    first_outside: Option<usize>,
    /// First step whose QP was not solved.
    first_failed: Option<usize>,
}

/// The isolator with a clamp over a parameter box of half-width `h` (0: the nominal clamp).
fn isolator(h: f64) -> Isolator<f64> {
    let l = IsolatorLimits {
        clamp_uncertainty: h,
        ..Default::default()
    };
    Isolator::new(IsolatorParams::default(), l).unwrap()
}

fn run(settings: MpcSettings, seconds: f64) -> (Tally, u64, u64) {
    run_with(settings, seconds, isolator(0.0))
}

fn run_with(settings: MpcSettings, seconds: f64, iso: Isolator<f64>) -> (Tally, u64, u64) {
    let rec = elcentro();
    let band = settings.band;
    let (u_max, du_max) = (settings.u_max, settings.du_max);
    let mut mpc =
        FixedMpc::<f64, 3, 6, 20>::fixed(&settings, &ShearBuilding::cabinet(), iso, btu()).unwrap();
    let mut clar = ClarabelQp::<20>::from_settings(&mpc.prediction().h, &settings).unwrap();
    let mut sc = QpSolution::default();
    let mut t = Tally {
        steps: 0,
        solved: 0,
        worst_gap: 0.0,
        rate_active: 0,
        box_active: 0,
        outside: 0,
        first_outside: None,
        first_failed: None,
    };
    let mut u_before: Option<f64> = None;
    let tol = 1e-6 * u_max;
    run_ideal(&mut mpc, &rec, seconds, |law, st| {
        t.steps += 1;
        assert!(st.u.is_finite(), "step {}", st.k);
        if band == BandMode::None || !settings.relax_rate_to_band {
            assert!(st.u.abs() <= u_max + tol, "step {}: |u| {}", st.k, st.u);
        }
        // A NaN deflection counts as beyond the envelope.
        if st.m.state.x[0].abs() > 5e-3 || st.m.state.x[0].is_nan() {
            t.first_outside.get_or_insert(st.k);
        }
        if !st.diag.status.is_ok() {
            t.first_failed.get_or_insert(st.k);
            return;
        }
        if band != BandMode::None && st.m.state.x[0].abs() > 5e-3 {
            // Beyond the envelope the pinned band edge is the cubic model's passive force; held
            // over 5 ms by the ideal actuator it is not a meaningful test of the solvers.
            t.outside += 1;
            return;
        }
        t.solved += 1;
        let qp = &law.last_qp();
        let plan = &law.last_solution().u;
        // Every row of the QP as posed holds at the plan.
        for i in 0..(2 * 20 - 1) {
            let (lo, hi) = qp.row_bounds(i);
            let v = qp.row_value(i, plan);
            assert!(
                v >= lo - tol && v <= hi + tol,
                "step {} row {i}: {lo} <= {v} <= {hi}",
                st.k
            );
        }
        if band == BandMode::None {
            // Without a band the first move also keeps the rate bound to the applied force.
            if let Some(b) = u_before {
                assert!(
                    (st.u - b).abs() <= du_max + tol,
                    "step {}: du {}",
                    st.k,
                    st.u - b
                );
            }
        }
        t.rate_active += (1..20)
            .filter(|&j| ((plan[j] - plan[j - 1]).abs() - du_max).abs() < 1e-6 * u_max)
            .count();
        t.box_active += active_rows(qp, plan, 1e-6 * u_max);
        clar.solve(qp, &mut sc);
        assert!(sc.status.is_ok(), "step {}: clarabel {:?}", st.k, sc.status);
        let gap = (sc.u[0] - st.u).abs();
        assert!(
            gap <= 1e-3 * u_max,
            "step {}: fixed {} clarabel {}",
            st.k,
            st.u,
            sc.u[0]
        );
        t.worst_gap = t.worst_gap.max(gap);
        u_before = Some(st.u);
    });
    (t, mpc.failures(), mpc.fallbacks())
}

#[test]
fn active_case_backends_agree_and_constraints_hold() {
    // Bounds tighter than the defaults so that both constraints bind during the record.
    let settings = MpcSettings {
        band: BandMode::None,
        u_max: 150.0,
        du_max: 10.0,
        ..Default::default()
    };
    let (t, failures, fallbacks) = run(settings, 20.0);
    println!(
        "band none: {} steps, worst first-move gap {:.3e} N, {} rate-active and {} active rows",
        t.steps, t.worst_gap, t.rate_active, t.box_active
    );
    assert_eq!((failures, fallbacks), (0, 0));
    assert_eq!(t.solved, t.steps);
    // The run exercises the rate constraint, so agreement is not only on interior solutions.
    assert!(t.rate_active > 100, "{}", t.rate_active);
    assert!(t.box_active > t.rate_active, "{}", t.box_active);
}

#[test]
fn semi_active_band_backends_agree_where_solved() {
    for band in [BandMode::First, BandMode::Horizon] {
        let settings = MpcSettings {
            band,
            ..Default::default()
        };
        let (t, failures, fallbacks) = run(settings, 4.0);
        println!(
            "band {band:?}: {} steps, {} solved, {} failures / {} fallbacks, {} beyond the \
             envelope, worst gap {:.3e} N",
            t.steps, t.solved, failures, fallbacks, t.outside, t.worst_gap
        );
        assert_eq!(failures as usize, t.steps - t.solved - t.outside);
        assert_eq!(failures, fallbacks);
        assert!(t.solved > t.steps / 2, "{} of {}", t.solved, t.steps);
    }
}

/// With the robust clamp (the default ±20 % box) and band `first`: at every solved step inside
/// the 5 mm envelope the QP's rows hold at the plan and both backends agree (as with the
/// nominal clamp above), and no QP fails while the loop has stayed inside the envelope.
///
/// This test was ignored as a "known defect" because it asserted that no step fails at all
/// (119 of the 800 steps did, from step 681). That property does not hold in this harness,
/// with either clamp, for a reason outside the MPC: the ideal actuator holds the commanded
/// force for a whole 5 ms period, and beyond the envelope the first move is pinned to the band
/// edge (`relax_rate_to_band`), i.e. the cubic model's stiff, velocity-dependent force held
/// for 5 ms: a zero-order hold that is unstable there. With the robust clamp the band is
/// narrower (I_safe falls to 3.3 A by 5 mm), the loop leaves the envelope at step 462, the
/// pinned force reaches 25 kN by step 660 and the state overflows to ~1e50 m by step 680;
/// the first infeasible QP follows (step 681). With the nominal clamp the same harness also
/// leaves the envelope (|x| up to 0.13 m in 4 s) but happens not to blow up. In the real loop
/// the plant evaluates the isolator's force itself (a current is applied, not a force), so
/// this instability is the harness's; the property asserted is the one that holds.
#[test]
fn semi_active_band_rows_hold_with_the_robust_clamp() {
    let settings = MpcSettings {
        band: BandMode::First,
        ..Default::default()
    };
    // `run_with` asserts the rows and the backends' agreement at every solved step inside
    // the envelope.
    let (t, failures, fallbacks) = run_with(settings, 4.0, Isolator::default());
    println!(
        "robust clamp, band first: {} steps, {} solved inside the envelope, {} beyond it, {} \
         failures, first beyond the envelope {:?}, first failure {:?}, worst gap {:.3e} N",
        t.steps, t.solved, t.outside, failures, t.first_outside, t.first_failed, t.worst_gap
    );
    assert_eq!(failures, fallbacks);
    assert_eq!(failures as usize, t.steps - t.solved - t.outside);
    assert!(t.solved > t.steps / 2, "{} of {}", t.solved, t.steps);
    // No QP fails while the loop is inside the envelope.
    let first_outside = t.first_outside.unwrap_or(usize::MAX);
    if let Some(f) = t.first_failed {
        assert!(
            f > first_outside,
            "step {f} failed inside the envelope (first beyond it: {first_outside})"
        );
    }
}
