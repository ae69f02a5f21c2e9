//! Failure handling: an unsolved step never leaves the loop without a command.

mod mpc_support;

use mpc_support::*;
use mre_control::mpc::{BandMode, FixedMpc, MpcSettings};
use mre_control::{
    AnalyticInverse, Controller, Fallback, Measurement, PrimaryLaw, SolveStatus, TwoStage,
};
use mre_model::{Isolator, ShearBuilding, State};

fn mpc(settings: MpcSettings) -> FixedMpc<f64, 3, 6, 20> {
    FixedMpc::fixed(
        &settings,
        &ShearBuilding::cabinet(),
        Isolator::default(),
        btu(),
    )
    .unwrap()
}

fn at(x1: f64, v1: f64) -> Measurement<f64, 3> {
    let mut state = State::<f64, 3>::rest();
    state.x[0] = x1;
    state.v[0] = v1;
    state.x[1] = x1;
    state.x[2] = x1;
    Measurement {
        t: 0.0,
        state,
        ag: 0.0,
    }
}

#[test]
fn infeasible_band_falls_back_to_plan_then_passive() {
    let strict = MpcSettings {
        band: BandMode::First,
        relax_rate_to_band: false,
        ..Default::default()
    };
    let mut law = mpc(strict);
    let iso = Isolator::<f64>::default();
    // A good step first, at 2 mm and rest.
    let m = at(2e-3, 0.0);
    let (u0, d) = law.desired_force(&m);
    assert_eq!(d.fallback, Fallback::None);
    assert!(d.status.is_ok());
    let plan = *law.predicted_plan().unwrap().0;
    // Claim the isolator gave −400 N: the band at 2 mm (about +94…+171 N) is more than
    // du_max = 50 N away, so the first row is empty.
    law.observe_applied(-400.0);
    let (u1, d) = law.desired_force(&m);
    assert_eq!(d.status, SolveStatus::Infeasible);
    assert_eq!(d.fallback, Fallback::PreviousPlan);
    assert_eq!(u1, plan[1]);
    assert_eq!((law.failures(), law.fallbacks()), (1, 1));
    // Keep it infeasible until the plan is used up: then the passive (0 A) force.
    let mut last = (0.0, d);
    for _ in 0..19 {
        law.observe_applied(-400.0);
        last = law.desired_force(&m);
    }
    assert_eq!(last.1.fallback, Fallback::Passive);
    let passive = iso.force(2e-3, 0.0, 0.0) + btu().force(0.0);
    assert!((last.0 - passive).abs() < 1e-9, "{} vs {passive}", last.0);
    assert_eq!((law.failures(), law.fallbacks()), (20, 20));
    // And the loop continues: a consistent last force gives a solved step again.
    law.observe_applied(u0);
    let (_, d) = law.desired_force(&m);
    assert_eq!(d.fallback, Fallback::None);
    assert_eq!(law.failures(), 20);
}

#[test]
fn relaxed_band_pins_the_first_move_instead() {
    let mut law = mpc(MpcSettings {
        band: BandMode::First,
        ..Default::default()
    });
    let m = at(2e-3, 0.0);
    law.observe_applied(-400.0);
    let (u, d) = law.desired_force(&m);
    assert!(d.status.is_ok());
    let (lo, _) = Isolator::<f64>::default().band(2e-3, 0.0);
    assert!((u - lo).abs() < 1e-6, "{u} vs band edge {lo}");
    assert_eq!(law.rate_relaxed(), 1);
    assert_eq!(law.failures(), 0);
}

#[test]
fn iteration_cap_falls_back() {
    let mut law = mpc(MpcSettings {
        band: BandMode::None,
        du_max: 1.0,
        max_iter: 1,
        ..Default::default()
    });
    // A large state makes many rate rows bind; one active-set change cannot solve it.
    let m = at(4e-3, 0.2);
    let (u, d) = law.desired_force(&m);
    assert_eq!(d.status, SolveStatus::MaxIterations);
    assert_eq!(d.fallback, Fallback::Passive);
    assert!(u.is_finite() && u.abs() <= 500.0);
    assert_eq!(law.failures(), 1);
}

#[test]
fn non_finite_measurement_is_handled() {
    let mut law = mpc(MpcSettings::default());
    let mut m = at(1e-3, 0.0);
    m.state.v[2] = f64::NAN;
    let (u, d) = law.desired_force(&m);
    assert_eq!(u, 0.0);
    assert!(d.input_not_finite);
    assert_eq!(d.fallback, Fallback::Passive);
    let (u, d) = law.desired_force(&at(1e-3, 0.0));
    assert!(u.is_finite() && d.status.is_ok());
    // Through TwoStage: the safe command, no panic.
    let iso = Isolator::default();
    let mut ctl = TwoStage::new(
        "mpc-analytic",
        mpc(MpcSettings::default()),
        AnalyticInverse::new(iso),
        btu(),
    );
    m.ag = f64::INFINITY;
    let cmd = Controller::<f64, 3>::step(&mut ctl, &m);
    assert!(cmd.diag.input_not_finite);
    assert_eq!(cmd.current, 0.0);
    let cmd = Controller::<f64, 3>::step(&mut ctl, &at(1e-3, 0.05));
    assert!(cmd.current >= 0.0 && cmd.current <= 6.0 && cmd.force_desired.is_some());
}

#[test]
fn settings_from_toml_like_json_reject_unknown_keys() {
    let s: MpcSettings = serde_json::from_str(r#"{"horizon": 10, "band": "horizon"}"#).unwrap();
    assert_eq!((s.horizon, s.band), (10, BandMode::Horizon));
    assert!(serde_json::from_str::<MpcSettings>(r#"{"horizn": 10}"#).is_err());
    let bad = MpcSettings {
        horizon: 10,
        ..Default::default()
    };
    // The const-generic horizon must match.
    assert!(FixedMpc::<f64, 3, 6, 20>::fixed(
        &bad,
        &ShearBuilding::cabinet(),
        Isolator::default(),
        btu()
    )
    .is_err());
}

#[test]
fn runtime_built_mpc_matches_the_const_generic_one() {
    use mre_control::mpc::{AnyMpc, MpcBackend};
    for backend in [MpcBackend::Fixed, MpcBackend::Clarabel] {
        let s = MpcSettings {
            horizon: 10,
            backend,
            ..Default::default()
        };
        let mut any =
            AnyMpc::<3, 6>::new(&s, &ShearBuilding::cabinet(), Isolator::default(), btu()).unwrap();
        assert_eq!(any.horizon(), 10);
        let mut direct = FixedMpc::<f64, 3, 6, 10>::fixed(
            &s,
            &ShearBuilding::cabinet(),
            Isolator::default(),
            btu(),
        )
        .unwrap();
        let m = at(3e-3, -0.1);
        let (a, _) = any.desired_force(&m);
        let (b, _) = direct.desired_force(&m);
        assert!((a - b).abs() < 1e-3 * s.u_max, "{backend:?}: {a} vs {b}");
        let rec = any.last_qp_record();
        assert_eq!((rec.n, rec.a.len(), rec.lb.len()), (10, 19 * 10, 19));
        // The export with both solutions serialises and the solutions agree.
        let both = mre_control::mpc::clarabel_backend::record_both(&direct.last_qp(), &s).unwrap();
        let line = serde_json::to_string(&both).unwrap();
        assert!(line.contains("\"clarabel\"") && line.contains("\"fixed\""));
        let (uf, uc) = (both.solutions[0].u[0], both.solutions[1].u[0]);
        assert!((uf - uc).abs() < 1e-3 * s.u_max, "{uf} vs {uc}");
    }
    let s = MpcSettings {
        horizon: 7,
        ..Default::default()
    };
    assert!(
        AnyMpc::<3, 6>::new(&s, &ShearBuilding::cabinet(), Isolator::default(), btu()).is_err()
    );
}

#[test]
fn huge_finite_states_give_a_finite_command() {
    for band in [BandMode::None, BandMode::First, BandMode::Horizon] {
        let mut law = mpc(MpcSettings {
            band,
            ..Default::default()
        });
        for (x, v) in [
            (1e200, -1e307),
            (-1e30, 1e30),
            (1.0, 50.0),
            (f64::MAX, f64::MAX),
        ] {
            let (u, d) = law.desired_force(&at(x, v));
            assert!(u.is_finite(), "{band:?} x={x} v={v}: {u} {d:?}");
            if band == BandMode::None {
                // With a band, u may follow the band beyond u_max (relax_rate_to_band).
                assert!(u.abs() <= 500.0, "{band:?} x={x} v={v}: {u}");
            }
        }
        let (u, _) = law.desired_force(&at(1e-3, 0.0));
        assert!(u.is_finite());
    }
}
