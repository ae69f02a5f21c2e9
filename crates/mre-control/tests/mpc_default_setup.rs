//! The generated default setup (f32 constants for firmware): current with its generator, and
//! an MPC on it that steers like one condensed at run time.

mod mpc_support;

use mre_control::mpc::{FixedMpc, MpcError, MpcSettings, StaticFixedMpc};
use mre_control::PrimaryLaw;
use mre_model::{Btu, Isolator, ShearBuilding};

#[test]
fn committed_file_is_what_the_generator_writes() {
    let want = mre_control::mpc::codegen::default_setup_source().unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/src/mpc/default_setup.rs");
    let have = std::fs::read_to_string(path).unwrap();
    assert!(
        have == want,
        "src/mpc/default_setup.rs is stale: run `cargo run -p mre-control --example gen-mpc-setup > crates/mre-control/src/mpc/default_setup.rs`"
    );
}

fn parts32() -> (Isolator<f32>, Btu<f32>, ShearBuilding<f32, 3>) {
    let b = ShearBuilding::<f32, 3>::cabinet();
    (
        Isolator::default(),
        Btu::for_mass(b.total_mass()).unwrap(),
        b,
    )
}

#[test]
fn constants_steer_like_a_setup_condensed_at_run_time() {
    let (iso, btu, b) = parts32();
    let mut from_consts = StaticFixedMpc::<f32, 3, 6, 20>::from_default_setup(iso, btu).unwrap();
    let mut run_time =
        FixedMpc::<f32, 3, 6, 20>::fixed(&MpcSettings::default(), &b, iso, btu).unwrap();
    // The f64 constants of the prediction, rounded once, are close to those condensed in f32.
    let (pc, pr) = (from_consts.prediction(), run_time.prediction());
    let rel = (pc.h - pr.h).abs().max() / pr.h.abs().max();
    assert!(rel < 1e-4, "Hessian differs by {rel:e} (relative)");
    // Replay the states of an f64 run through both, with the same applied forces.
    let rec = mpc_support::elcentro();
    let s64 = MpcSettings::default();
    let p64 = mpc_support::plant();
    let mut law64 =
        FixedMpc::<f64, 3, 6, 20>::fixed(&s64, &p64.building, p64.isolator, p64.btu).unwrap();
    let mut ms = Vec::new();
    mpc_support::run_ideal(&mut law64, &rec, 6.0, |_, st| ms.push((st.m, st.u)));
    let (mut worst, mut n) = (0.0f32, 0);
    let (mut err_c, mut err_r, mut sum_c, mut sum_r) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (m, u) in &ms {
        if m.state.x[0].abs() > 5e-3 {
            // Beyond the envelope the ideal-actuator run is not a test of the solver (the
            // pinned band edge is the cubic model's passive force); the replay stops there.
            break;
        }
        let mut s = mre_model::State::<f32, 3>::rest();
        for i in 0..3 {
            s.x[i] = m.state.x[i] as f32;
            s.v[i] = m.state.v[i] as f32;
        }
        let m32 = mre_control::Measurement {
            t: m.t as f32,
            state: s,
            ag: m.ag as f32,
        };
        let (a, da) = from_consts.desired_force(&m32);
        let (b, db) = run_time.desired_force(&m32);
        assert!(da.status.is_ok() && db.status.is_ok());
        worst = worst.max((a - b).abs());
        let (ec, er) = ((f64::from(a) - u).abs(), (f64::from(b) - u).abs());
        err_c = err_c.max(ec);
        err_r = err_r.max(er);
        sum_c += ec;
        sum_r += er;
        n += 1;
        from_consts.observe_applied(*u as f32);
        run_time.observe_applied(*u as f32);
    }
    println!("{n} steps: largest first-move difference {worst} N; against f64: constants max {err_c:.3} mean {:.4} N, run-time f32 max {err_r:.3} mean {:.4} N", sum_c / n as f64, sum_r / n as f64);
    assert!(n > 300, "only {n} steps inside the envelope");
    // 1e-4·u_max (the backends must agree to 1e-3·u_max); the constants, condensed in f64,
    // are the closer of the two to the f64 law.
    assert!(worst <= 0.05, "first moves differ by {worst} N");
    assert!(err_c <= 0.05, "constants vs f64: {err_c} N");
    assert!(
        err_c <= err_r,
        "constants {err_c} N vs run-time f32 {err_r} N from f64"
    );
}

#[test]
fn a_setup_made_for_other_settings_is_refused() {
    use mre_control::mpc::default_setup::{HESSIAN_INV_F32, PREDICTION_F32};
    use mre_control::mpc::{FixedOptions, FixedQp, Mpc};
    let (iso, btu, _) = parts32();
    let other = MpcSettings {
        deflection_weight: 10.0,
        ..Default::default()
    };
    let solver =
        FixedQp::from_inverse(&HESSIAN_INV_F32, FixedOptions::from_settings(&other)).unwrap();
    let e = Mpc::from_parts(&other, &PREDICTION_F32, solver, iso, btu).unwrap_err();
    assert_eq!(e, MpcError::SetupMismatch("output weights"));
    let other = MpcSettings {
        ts: 0.01,
        ..Default::default()
    };
    let solver =
        FixedQp::from_inverse(&HESSIAN_INV_F32, FixedOptions::from_settings(&other)).unwrap();
    let e = Mpc::from_parts(&other, &PREDICTION_F32, solver, iso, btu).unwrap_err();
    assert_eq!(e, MpcError::SetupMismatch("control period ts"));
    assert!(e.to_string().contains("gen-mpc-setup") || e.to_string().contains("default_setup"));
    let mut bad = HESSIAN_INV_F32;
    bad[(3, 3)] = -1.0;
    assert_eq!(
        FixedQp::<f32, 20>::from_inverse(bad, FixedOptions::from_settings(&MpcSettings::default()))
            .unwrap_err(),
        MpcError::NotPositiveDefinite
    );
}
