//! The nonlinear MPC on the planar model (`planar-nmpc`): its prediction is the planar
//! plant's RK4, its sensitivities are the prediction's derivatives, each pad's clamp and
//! bounds hold in a closed loop, and the symmetric cabinet under one ground component gets
//! equal currents on both pads.

// Per-pad and per-floor arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

mod planar_support;

use mre_control::planar::nmpc_model::{column, predict, PlanarLinearisation};
use mre_control::planar::{PlanarNmpc, PlanarNmpcSettings};
use mre_control::planar_registry::{self as registry, PLANAR_NMPC};
use mre_control::registry::{ControllersConfig, RegistryError};
use mre_model::planar::{Plan, PlanarBuilding, PlanarPlant, PlanarState, PADS};
use mre_model::{Btu, Isolator};
use planar_support::{btu, closed_loop, plant_with, two_component};

const H: usize = 10;
type Pn = PlanarNmpc<f64, 3, H, { 2 * H }>;

/// A two-component ground motion (m/s²) with changing frequency content (0.4 g in x).
fn ground(t: f64) -> [f64; 2] {
    two_component(0.4, 0.1, t)
}

/// A moving state of the eccentric cabinet: rest, then 1.5 s of the ground at 2 A / 4 A.
fn moving_state(plant: &PlanarPlant<f64, 3>) -> (PlanarState<f64, 3>, f64) {
    let mut s = PlanarState::rest();
    let dt = 1e-3;
    let mut t = 0.0;
    for _ in 0..1500 {
        s = plant.rk4_step(
            &s,
            dt,
            [ground(t), ground(t + 0.5 * dt), ground(t + dt)],
            [2.0, 4.0],
        );
        t += dt;
    }
    (s, t)
}

fn some_plan() -> [[f64; PADS]; H] {
    core::array::from_fn(|j| [1.0 + 0.3 * j as f64, 4.5 - 0.25 * j as f64])
}

/// With no model mismatch and the ground known over the horizon, the prediction's states,
/// accelerations and pad deflections are the planar plant's own RK4 trajectory (and its
/// `relative_accel`) to 1e-9 relative.
#[test]
fn the_prediction_is_the_planar_plants_rk4_trajectory() {
    let plant = plant_with(Plan::default());
    let (z0, t0) = moving_state(&plant);
    let plan = some_plan();
    let (ts, sub) = (5e-3, 5usize);
    let dt = ts / sub as f64;
    let at = |j: usize, s: usize| {
        let t = t0 + j as f64 * ts + s as f64 * dt;
        [ground(t), ground(t + 0.5 * dt), ground(t + dt)]
    };
    let mut cols = [PlanarState::rest(); 2 * H];
    let mut lin = PlanarLinearisation::<f64, 3, H, { 2 * H }>::default();
    let r_c = (0.3f64 * 0.3 + 0.5 * 0.5).sqrt();
    predict(
        &plant, &z0, &plan, ts, sub, r_c, at, true, &mut cols, &mut lin,
    );
    let mut s = z0;
    let mut worst = 0.0f64;
    for j in 0..H {
        for k in 0..PADS {
            let u = plant.pad_deflection(&s, k).norm();
            assert!((lin.stroke_start[j][k] - u).abs() <= 1e-9 * u.max(1e-6));
        }
        for sub_i in 0..sub {
            let t = t0 + j as f64 * ts + sub_i as f64 * dt;
            s = plant.rk4_step(
                &s,
                dt,
                [ground(t), ground(t + 0.5 * dt), ground(t + dt)],
                plan[j],
            );
        }
        let scale =
            s.q.iter()
                .chain(s.v.iter())
                .fold(0.0f64, |m, z| m.max(z.abs().max()));
        for f in 0..3 {
            let dq = (lin.states[j].q[f] - s.q[f]).abs().max();
            let dv = (lin.states[j].v[f] - s.v[f]).abs().max();
            worst = worst.max(dq.max(dv) / scale);
        }
        let g = ground(t0 + (j + 1) as f64 * ts);
        let rel = plant.relative_accel(&s, g, plan[j]);
        for f in 0..3 {
            let want = [rel[f][0] + g[0], rel[f][1] + g[1], r_c * rel[f][2]];
            for a in 0..3 {
                let e = (lin.accel[j][f][a] - want[a]).abs() / want[a].abs().max(1e-3);
                assert!(e <= 1e-9, "period {j} floor {f} part {a}: {e:e}");
            }
        }
        for k in 0..PADS {
            let u = plant.pad_deflection(&s, k);
            assert!((lin.u_end[j][k] - u).norm() <= 1e-9 * u.norm().max(1e-6));
        }
    }
    assert!(worst <= 1e-9, "largest relative state difference {worst:e}");
    assert!(s.q[0].norm() > 1e-3, "the cabinet moves: {:?}", s.q[0]);
}

/// The sensitivities of the accelerations and the pad deflections to every current of the
/// horizon equal central differences of the prediction itself (exact derivatives of the
/// discrete prediction), and are zero for currents of later periods.
#[test]
fn the_sensitivities_are_the_predictions_derivatives() {
    let plant = plant_with(Plan::default());
    let (z0, t0) = moving_state(&plant);
    let plan = some_plan();
    let (ts, sub) = (5e-3, 5usize);
    let at = |_j: usize, _s: usize| {
        let g = ground(t0);
        [g; 3]
    };
    let r_c = 0.583;
    let run = |p: &[[f64; PADS]; H], lin: &mut PlanarLinearisation<f64, 3, H, { 2 * H }>| {
        let mut cols = [PlanarState::rest(); 2 * H];
        predict(&plant, &z0, p, ts, sub, r_c, at, true, &mut cols, lin);
    };
    let mut lin = PlanarLinearisation::default();
    run(&plan, &mut lin);
    let h = 1e-5;
    let (mut worst_a, mut worst_u, mut scale_a, mut scale_u) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for jj in 0..H {
        for k in 0..PADS {
            let col = column(jj, k);
            let (mut lo, mut hi) = (plan, plan);
            lo[jj][k] -= h;
            hi[jj][k] += h;
            let (mut a, mut b) = (
                PlanarLinearisation::default(),
                PlanarLinearisation::default(),
            );
            run(&lo, &mut a);
            run(&hi, &mut b);
            for j in 0..H {
                for f in 0..3 {
                    for p in 0..3 {
                        let fd = (b.accel[j][f][p] - a.accel[j][f][p]) / (2.0 * h);
                        let an = lin.d_accel[j][f][p][col];
                        if j < jj {
                            assert_eq!(an, 0.0, "a later current moves an earlier period");
                        }
                        worst_a = worst_a.max((fd - an).abs());
                        scale_a = scale_a.max(an.abs());
                    }
                }
                for q in 0..PADS {
                    for x in 0..2 {
                        let fd = (b.u_end[j][q][x] - a.u_end[j][q][x]) / (2.0 * h);
                        let an = lin.d_u_end[j][q][x][col];
                        worst_u = worst_u.max((fd - an).abs());
                        scale_u = scale_u.max(an.abs());
                    }
                }
            }
        }
    }
    println!("accel: {worst_a:e} of {scale_a:e}; deflection {worst_u:e} of {scale_u:e}");
    assert!(scale_a > 0.01 && scale_u > 1e-6, "{scale_a} {scale_u}");
    assert!(
        worst_a <= 1e-6 * scale_a,
        "accel: {worst_a:e} of {scale_a:e}"
    );
    assert!(
        worst_u <= 1e-6 * scale_u,
        "deflection: {worst_u:e} of {scale_u:e}"
    );
}

/// Each pad's current stays in [0, min(i_max, I_safe(|u_k|))] at every control instant of a
/// 0.8 g two-component closed loop (strokes deep in the clamp's region) on the eccentric cabinet; the law works (the currents
/// vary and differ between the pads) and every QP is solved.
#[test]
fn each_pads_clamp_and_bounds_hold_in_a_closed_loop() {
    let plant = plant_with(Plan::default());
    let cfg = ControllersConfig::default();
    let mut ctl =
        registry::build::<3, 18>(PLANAR_NMPC, &cfg, Isolator::default(), btu(), &plant, 5e-3)
            .unwrap();
    assert_eq!(ctl.name(), PLANAR_NMPC);
    let (mut lo, mut hi, mut apart) = (f64::INFINITY, 0.0f64, 0.0f64);
    let mut below_max = 0;
    let ground = |t: f64| two_component(0.8, 0.1, t);
    let mut clamped = 0;
    closed_loop(&mut *ctl, &plant, ground, 1200, 5, |ctl, t, s, i| {
        for k in 0..PADS {
            let u = plant.pad_deflection(s, k).norm();
            let iso = &plant.pads[k].isolator;
            let safe = iso.safe_current(u).min(iso.limits().i_max);
            assert!(
                i[k] >= 0.0 && i[k] <= safe + 1e-12,
                "pad {k} at {t} s: {} A, ceiling {safe} A",
                i[k]
            );
            below_max += usize::from(safe < iso.limits().i_max);
            lo = lo.min(i[k]);
            hi = hi.max(i[k]);
            clamped += usize::from(ctl.clamped()[k]);
        }
        apart = apart.max((i[0] - i[1]).abs());
    });
    assert!(hi - lo > 1.0, "the currents vary: {lo}..{hi} A");
    assert!(
        below_max > 50,
        "the clamp's region is visited: {below_max} pad-steps"
    );
    assert!(
        apart > 0.1,
        "the pads are driven separately: {apart} A at most apart"
    );
    println!(
        "planar-nmpc closed loop: {lo}..{hi} A, pads up to {apart} A apart, {clamped} clamped, \
         {below_max} pad-steps below i_max"
    );
}

/// No fallback in the closed loop above: every QP solved (counted by the law).
#[test]
fn the_qps_of_a_closed_loop_are_solved() {
    let plant = plant_with(Plan::default());
    let mut ctl = Pn::new(&PlanarNmpcSettings::default(), plant).unwrap();
    closed_loop(&mut ctl, &plant, ground, 600, 1, |_, _, _, _| {});
    assert_eq!(ctl.fallbacks(), 0);
}

/// With e = 0 and one ground component (x), the cabinet is symmetric under y → −y, which
/// swaps the pads: both pads get the same current at every step (to rounding), and the
/// currents are not trivially equal (they vary).
#[test]
fn with_no_eccentricity_and_one_component_both_pads_get_the_same_current() {
    let plant = plant_with(Plan::with_eccentricity(0.0, 0.0));
    let mut ctl = Pn::new(&PlanarNmpcSettings::default(), plant).unwrap();
    let gx = |t: f64| [ground(t)[0], 0.0];
    let (mut worst, mut hi) = (0.0f64, 0.0f64);
    closed_loop(&mut ctl, &plant, gx, 1000, 5, |_, _, _, i| {
        worst = worst.max((i[0] - i[1]).abs());
        hi = hi.max(i[0]);
    });
    println!("symmetric: pads apart by {worst:e} A, peak {hi} A");
    assert!(hi > 0.5, "the currents move: peak {hi} A");
    assert!(worst <= 1e-9, "pads apart by {worst:e} A");
}

/// Bad settings are refused with the key named; a period unlike the run's is refused by the
/// registry naming the table.
#[test]
fn bad_settings_are_refused_naming_the_key() {
    let plant = plant_with(Plan::default());
    let bad = [
        (
            PlanarNmpcSettings {
                substeps: 0,
                ..Default::default()
            },
            "planar_nmpc substeps",
        ),
        (
            PlanarNmpcSettings {
                weight_yaw: -1.0,
                ..Default::default()
            },
            "planar_nmpc weight_yaw",
        ),
        (
            PlanarNmpcSettings {
                weight_current: 0.0,
                ..Default::default()
            },
            "planar_nmpc weight_current",
        ),
    ];
    for (s, key) in bad {
        let e = Pn::new(&s, plant).unwrap_err().to_string();
        assert!(e.contains(key), "{e}");
    }
    let fixed = PlanarPlant::fixed_base(PlanarBuilding::cabinet()).unwrap();
    assert!(Pn::new(&PlanarNmpcSettings::default(), fixed).is_err());
    let mut cfg = ControllersConfig::default();
    cfg.planar_nmpc.ts = 0.01;
    let r = registry::build::<3, 18>(PLANAR_NMPC, &cfg, Isolator::default(), btu(), &plant, 5e-3);
    match r {
        Err(e @ RegistryError::PeriodMismatch { .. }) => {
            assert!(e.to_string().contains("controllers.planar_nmpc"), "{e}")
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted a mismatched period"),
    }
}

/// Tied: one current for both pads. In the eccentric two-component loop the pads get the
/// same current except where a pad's own clamp lowered it (then that pad sits at its
/// `I_safe`), every current within [0, min(i_max, I_safe)], and the law works.
#[test]
fn tied_both_pads_get_one_current_each_through_its_clamp() {
    let plant = plant_with(Plan::default());
    let mut ctl = Pn::tied(&PlanarNmpcSettings::default(), plant).unwrap();
    assert!(ctl.is_tied());
    let (mut hi, mut unequal) = (0.0f64, 0usize);
    closed_loop(&mut ctl, &plant, ground, 1200, 5, |_, t, s, i| {
        let safe: [f64; PADS] = core::array::from_fn(|k| {
            let iso = &plant.pads[k].isolator;
            iso.safe_current(plant.pad_deflection(s, k).norm())
                .min(iso.limits().i_max)
        });
        for k in 0..PADS {
            assert!(i[k] >= 0.0 && i[k] <= safe[k] + 1e-12, "pad {k} at {t} s");
        }
        if (i[0] - i[1]).abs() > 1e-12 {
            unequal += 1;
            let low = if i[0] < i[1] { 0 } else { 1 };
            assert!(
                (i[low] - safe[low]).abs() <= 1e-12,
                "pads apart without a clamp at {t} s"
            );
        }
        hi = hi.max(i[0]);
    });
    assert!(hi > 0.5, "the current moves: peak {hi} A");
    assert_eq!(ctl.fallbacks(), 0);
    println!("tied: {unequal} steps with the pads apart (a clamp)");
}

/// Generic in the float: the f32 law runs the same loop, finite and within its bounds.
#[test]
fn the_f32_law_runs() {
    let b = PlanarBuilding::<f32, 3>::cabinet();
    let btu = Btu::<f32>::for_mass(b.shear().total_mass()).unwrap();
    let plant = PlanarPlant::isolated(b, &Isolator::default(), &btu).unwrap();
    let mut ctl =
        PlanarNmpc::<f32, 3, H, { 2 * H }>::new(&PlanarNmpcSettings::default(), plant).unwrap();
    let g = |t: f64| ground(t).map(|a| a as f32);
    let mut hi = 0.0f32;
    let s = closed_loop(&mut ctl, &plant, g, 400, 1, |_, _, _, i| {
        assert!(i.iter().all(|c| c.is_finite() && *c >= 0.0 && *c <= 6.0));
        hi = hi.max(i[0]);
    });
    assert!(hi > 0.1 && s.is_finite(), "{hi}");
}
