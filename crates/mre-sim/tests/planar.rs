//! The planar model in the loop over the bundled records (DESIGN §14, issue 24's must-shows):
//! its reduction to the unidirectional run, its energy balance over El Centro, each pad's
//! clamp in the time series, and the twist an eccentric mass brings.

use mre_model::planar::energy::stored;
use mre_model::planar::{Plan, PlanarBuilding, PlanarPlant, PlanarState};
use mre_model::{Isolator, ShearBuilding};
use mre_sim::config::Config;
use mre_sim::planar_report::PlanarScenario;
use mre_sim::record_pair::GroundPair;
use mre_sim::scenario::Scenario;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn one_component_without_eccentricity_reduces_to_the_unidirectional_run() {
    // El Centro ELC180 along x, nothing along y, e = 0, 2 A on both pads, against the 1-D
    // passive run at 2 A: the same peaks per floor, to rounding.
    let mut cfg = Config::default();
    cfg.controllers.passive.current_a = 2.0;
    let (one, one_out) = Scenario::new(cfg.clone()).unwrap().run("passive").unwrap();
    let planar = PlanarScenario::new(cfg, Plan::with_eccentricity(0.0, 0.0)).unwrap();
    let (s, out) = planar.run(Some([2.0, 2.0])).unwrap();
    assert!(one.diverged_at_s.is_none() && s.diverged_at_s.is_none());
    for i in 0..3 {
        let (a, b) = (
            s.x.peak_abs_accel_per_floor_mps2[i],
            one.peak_abs_accel_mps2[i],
        );
        assert!(rel(a, b) < 1e-9, "floor {}: peak accel {a} vs {b}", i + 1);
    }
    let stroke = one.peak_isolator_stroke_m.unwrap();
    assert!(
        rel(s.x.peak_stroke_m, stroke) < 1e-9,
        "{} vs {stroke}",
        s.x.peak_stroke_m
    );
    for p in &s.pads {
        assert!(rel(p.peak_stroke_m, stroke) < 1e-9);
    }
    let drift = one.peak_drift_m[1..].iter().copied().fold(0.0, f64::max);
    assert!(rel(s.x.peak_drift_m, drift) < 1e-9);
    assert!(rel(s.x.peak_base_shear_n, one.peak_base_shear_n) < 1e-9);
    // Nothing along y, no twist.
    assert_eq!(s.y.peak_abs_accel_mps2, 0.0);
    assert_eq!(s.peak_theta_rad, 0.0);
    // The corner acceleration is then the centre's.
    assert!(rel(s.peak_corner_accel_mps2, s.x.peak_abs_accel_mps2) < 1e-12);
    assert_eq!(out.trace.len(), one_out.trace.len());
}

#[test]
fn energy_balances_over_el_centro_to_1e4_of_the_input() {
    // The eccentric cabinet (e_y = 0.10 m) under both El Centro components, pads at 1 A and
    // 3 A: ∫P_in = E(end) + ∫P_d, the work integrated with the RK4 weights of each step.
    let g = GroundPair::bundled("elcentro-pair").unwrap();
    let b = PlanarBuilding::new(ShearBuilding::<f64, 3>::cabinet(), Plan::default()).unwrap();
    let plant = PlanarPlant::isolated_default(b, &Isolator::default()).unwrap();
    let currents = [1.0, 3.0];
    let dt = 1e-3;
    let n = (g.duration() / dt).round() as usize;
    let mut s = PlanarState::<f64, 3>::rest();
    let (mut w_in, mut w_d, mut peak_theta) = (0.0, 0.0, 0.0f64);
    for k in 0..n {
        let t = k as f64 * dt;
        let ag = [g.accel_at(t), g.accel_at(t + 0.5 * dt), g.accel_at(t + dt)];
        let (next, w) = plant.rk4_step_with_work(&s, dt, ag, currents);
        s = next;
        w_in += w.input;
        w_d += w.dissipated;
        peak_theta = peak_theta.max(s.q[2][2].abs());
    }
    let e_end = stored(&plant, &s, currents);
    let imbalance = (w_in - w_d - e_end).abs() / w_in;
    eprintln!("input {w_in:.5} J, dissipated {w_d:.5} J, stored {e_end:.3e} J, imbalance {imbalance:.2e}, peak θ {peak_theta:.3e} rad");
    assert!(
        w_in > 1.0 && peak_theta > 1e-4,
        "input {w_in} J, peak θ {peak_theta}"
    );
    assert!(
        imbalance < 1e-4,
        "imbalance {imbalance:e} of the input energy"
    );
}

#[test]
fn each_pads_clamp_holds_in_the_time_series() {
    // 6 A on both pads, El Centro pair at 0.4 g: the clamp must act, each pad on its own |u|.
    let mut cfg = Config::default();
    cfg.record.name = "elcentro-pair".into();
    cfg.record.pga_g = Some(0.4);
    // The strong motion of El Centro lies in its first 20 s.
    cfg.record.duration = Some(20.0);
    let sc = PlanarScenario::new(cfg, Plan::default()).unwrap();
    let (s, out) = sc.run(Some([6.0, 6.0])).unwrap();
    assert!(s.diverged_at_s.is_none());
    let device = Isolator::<f64>::default();
    let tr = &out.trace;
    let mut held = [6.0; 2];
    for k in 0..tr.len() {
        for (p, h) in held.iter_mut().enumerate() {
            let i = tr.current[k][p];
            if tr.control[k] {
                let safe = device.safe_current(tr.stroke[k][p]);
                assert!(
                    i <= safe + 1e-12,
                    "row {k}, pad {p}: {i} A above I_safe {safe} A"
                );
                assert!(
                    (i - 6.0f64.min(safe)).abs() < 1e-12,
                    "the clamp lowers only as needed"
                );
                *h = i;
            } else {
                assert_eq!(
                    i, *h,
                    "row {k}, pad {p}: the current is held between updates"
                );
            }
        }
    }
    for (p, pad) in s.pads.iter().enumerate() {
        assert!(pad.clamped_steps > 0, "pad {p} never clamped: {pad:?}");
    }
    // The pads clamp differently: they deflect differently once the cabinet twists.
    assert_ne!(s.pads[0].clamped_steps, s.pads[1].clamped_steps);
}

#[test]
fn the_eccentric_cabinet_twists_and_its_corners_see_more() {
    let mut cfg = Config::default();
    cfg.record.name = "elcentro-pair".into();
    cfg.record.duration = Some(15.0);
    let ecc = PlanarScenario::new(cfg.clone(), Plan::default()).unwrap();
    let sym = PlanarScenario::new(cfg, Plan::with_eccentricity(0.0, 0.0)).unwrap();
    let (a, _) = ecc.run(Some([0.0, 0.0])).unwrap();
    let (b, _) = sym.run(Some([0.0, 0.0])).unwrap();
    assert!(a.peak_theta_rad > 1e-4, "{}", a.peak_theta_rad);
    // Symmetric plan, equal currents, two components: θ = 0 stays a solution (both pads then
    // deflect alike, their torques cancel), so nothing twists.
    assert!(b.peak_theta_rad < 1e-12, "{}", b.peak_theta_rad);
    assert!(a.peak_corner_accel_mps2 > a.x.peak_abs_accel_mps2.max(a.y.peak_abs_accel_mps2));
    let (f, _) = ecc.run(None).unwrap();
    assert!(f.pads.is_empty() && f.peak_theta_rad > 0.0);
}
