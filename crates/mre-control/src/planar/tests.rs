use mre_model::planar::{PlanarBuilding, PlanarPlant, PlanarState, PADS};
use mre_model::{Btu, Isolator, ShearBuilding};
use nalgebra::{Vector2, Vector3};

use super::*;
use crate::baselines::{lyapunov, sliding_mode, LyapunovSettings, SlidingModeSettings};

const PADS_AT: [[f64; 2]; PADS] = [[0.0, 0.35], [0.0, -0.35]];

fn measurement(q: [[f64; 3]; 3], v: [[f64; 3]; 3], ag: [f64; 2]) -> PlanarMeasurement<f64, 3> {
    let mut state = PlanarState::<f64, 3>::rest();
    for i in 0..3 {
        state.q[i] = Vector3::from(q[i]);
        state.v[i] = Vector3::from(v[i]);
    }
    PlanarMeasurement { t: 0.0, state, ag }
}

/// A deterministic spread of states (a fixed linear congruential sequence in ±scale).
fn states(count: usize) -> Vec<PlanarMeasurement<f64, 3>> {
    let mut seed = 0x2545_f491_u64;
    let mut next = |scale: f64| {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * scale
    };
    (0..count)
        .map(|_| {
            let q = core::array::from_fn(|_| [next(0.03), next(0.03), next(0.05)]);
            let v = core::array::from_fn(|_| [next(0.4), next(0.4), next(0.8)]);
            measurement(q, v, [next(3.0), next(3.0)])
        })
        .collect()
}

#[test]
fn the_view_of_a_pad_is_its_stroke_and_stroke_rate() {
    let h = 1e-7;
    for m in states(50) {
        for (p, reference) in PADS_AT
            .iter()
            .zip([Vector2::new(1.0, 0.0), Vector2::new(0.6, -0.8)])
        {
            let (view, n) = pad_view(*p, &m, &reference);
            let p = *p;
            let u = mre_model::planar::geometry::at_point(p, &m.state.q[0]);
            assert!(
                (view.state.x[0].abs() - u.norm()).abs() <= 1e-15,
                "x = ±|u|"
            );
            assert!(n.dot(&reference) >= 0.0 && (n.norm() - 1.0).abs() < 1e-15);
            // d|u|/dt by a central difference along the state's own velocity.
            let mut ahead = m.state;
            let mut back = m.state;
            ahead.q[0] += m.state.v[0] * h;
            back.q[0] -= m.state.v[0] * h;
            let rate = (mre_model::planar::geometry::at_point(p, &ahead.q[0]).norm()
                - mre_model::planar::geometry::at_point(p, &back.q[0]).norm())
                / (2.0 * h)
                * view.state.x[0].signum();
            assert!(
                (view.state.v[0] - rate).abs() <= 1e-6,
                "v = d|u|/dt: {} vs {rate}",
                view.state.v[0]
            );
            // A projection never exceeds the magnitude.
            let g = (m.ag[0].powi(2) + m.ag[1].powi(2)).sqrt();
            assert!(view.ag.abs() <= g + 1e-12);
        }
    }
}

#[test]
fn on_translation_along_x_each_pad_sees_the_unidirectional_state_and_keeps_its_sense() {
    let m = measurement(
        [[0.01, 0.0, 0.0], [0.012, 0.0, 0.0], [0.013, 0.0, 0.0]],
        [[-0.2, 0.0, 0.0], [-0.1, 0.0, 0.0], [0.3, 0.0, 0.0]],
        [1.5, 0.0],
    );
    let x = Vector2::new(1.0, 0.0);
    for p in PADS_AT {
        let (v, n) = pad_view(p, &m, &x);
        assert_eq!(n, x);
        assert_eq!(v.state.x.as_slice(), &[0.01, 0.012, 0.013]);
        assert_eq!(v.state.v.as_slice(), &[-0.2, -0.1, 0.3]);
        assert_eq!(v.ag, 1.5);
    }
    // The deflection through zero: the sense stays +x, the view is the signed 1-D state.
    let neg = measurement(
        [[-0.01, 0.0, 0.0], [-0.012, 0.0, 0.0], [-0.013, 0.0, 0.0]],
        [[0.2, 0.0, 0.0], [0.1, 0.0, 0.0], [-0.3, 0.0, 0.0]],
        [-1.5, 0.0],
    );
    let (v, n) = pad_view(PADS_AT[0], &neg, &x);
    assert_eq!(n, x);
    assert_eq!(v.state.x.as_slice(), &[-0.01, -0.012, -0.013]);
    assert_eq!(v.ag, -1.5);
    // At rest the reference is kept.
    let rest = measurement([[0.0; 3]; 3], [[0.0; 3]; 3], [0.0, 2.0]);
    assert_eq!(
        pad_view(PADS_AT[1], &rest, &Vector2::new(0.0, -1.0)).1,
        Vector2::new(0.0, -1.0)
    );
}

fn plant() -> PlanarPlant<f64, 3> {
    PlanarPlant::isolated_default(PlanarBuilding::cabinet(), &Isolator::default()).unwrap()
}

#[test]
fn every_pad_current_of_the_per_pad_and_tied_laws_is_within_that_pads_clamp() {
    let iso = Isolator::default();
    let b = ShearBuilding::<f64, 3>::cabinet();
    let btu = Btu::for_mass(b.total_mass()).unwrap();
    let ly = || lyapunov::<f64, 3, 6>(iso, btu, b, 0.02, &LyapunovSettings::default()).unwrap();
    let sm = || sliding_mode::<f64, 3>(iso, btu, b, 0.02, &SlidingModeSettings::default()).unwrap();
    let plant = plant();
    let mut laws: Vec<Box<dyn PlanarController<f64, 3>>> = vec![
        Box::new(PerPad::new([ly(), ly()], PADS_AT)),
        Box::new(PerPad::new([sm(), sm()], PADS_AT)),
        Box::new(Tied::new(ly(), PADS_AT, plant.pads[0].isolator)),
        Box::new(Tied::new(sm(), PADS_AT, plant.pads[0].isolator)),
    ];
    let mut on = [0usize; 4];
    for m in states(400) {
        let safe = plant.safe_currents(&m.state);
        for (j, law) in laws.iter_mut().enumerate() {
            let i = law.step(&m);
            for k in 0..PADS {
                assert!(
                    i[k] >= 0.0 && i[k] <= safe[k] + 1e-12,
                    "{}: pad {k} {} > {}",
                    law.name(),
                    i[k],
                    safe[k]
                );
                on[j] += usize::from(i[k] > 0.0);
            }
        }
    }
    // Not vacuous: every law switches the pads on somewhere.
    assert!(on.iter().all(|&n| n > 0), "{on:?}");
}

#[test]
fn per_pad_laws_differ_under_torsion_and_tied_laws_give_both_pads_one_current() {
    let iso = Isolator::default();
    let b = ShearBuilding::<f64, 3>::cabinet();
    let btu = Btu::for_mass(b.total_mass()).unwrap();
    let sm = || sliding_mode::<f64, 3>(iso, btu, b, 0.02, &SlidingModeSettings::default()).unwrap();
    let mut per = PerPad::new([sm(), sm()], PADS_AT);
    let mut tied = Tied::new(sm(), PADS_AT, plant().pads[0].isolator);
    let mut differ = 0;
    for m in states(100) {
        let i = PlanarController::<f64, 3>::step(&mut per, &m);
        differ += usize::from(i[0] != i[1]);
        // Equal requests; the pads' clamps may lower one of them.
        let t = PlanarController::<f64, 3>::step(&mut tied, &m);
        let safe = plant().safe_currents(&m.state);
        let top = t[0].max(t[1]);
        for k in 0..PADS {
            assert!(t[k] == top || t[k] == safe[k], "{t:?} {safe:?}");
        }
    }
    assert!(differ > 50, "{differ}");
}

#[test]
fn a_non_finite_measurement_gives_zero_current_on_both_pads() {
    let iso = Isolator::default();
    let b = ShearBuilding::<f64, 3>::cabinet();
    let btu = Btu::for_mass(b.total_mass()).unwrap();
    let sm = sliding_mode::<f64, 3>(iso, btu, b, 0.02, &SlidingModeSettings::default()).unwrap();
    let mut per = PerPad::new([sm.clone(), sm.clone()], PADS_AT);
    let mut tied = Tied::new(sm, PADS_AT, plant().pads[0].isolator);
    let mut m = states(1)[0];
    m.ag[1] = f64::NAN;
    assert_eq!(PlanarController::<f64, 3>::step(&mut per, &m), [0.0; PADS]);
    assert_eq!(PlanarController::<f64, 3>::step(&mut tied, &m), [0.0; PADS]);
}
