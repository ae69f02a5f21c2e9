//! Checks of the planar model against the unidirectional one and against closed forms.

use core::f64::consts::PI;

use nalgebra::Vector2;

use super::energy::stored;
use super::*;
use crate::{Actuation, Btu, FixedBasePlant, IsolatedPlant, Isolator, Plant, ShearBuilding, State};

/// A deterministic broadband ground acceleration (m/s²), one component.
fn ground(t: f64) -> f64 {
    let env = (1.0 - (-t / 0.5).exp()) * (-t / 4.0).exp();
    env * (2.5 * (2.0 * PI * 1.3 * t).sin()
        + 1.8 * (2.0 * PI * 3.1 * t + 0.4).sin()
        + 0.9 * (2.0 * PI * 7.7 * t + 1.1).sin())
}

fn ground_y(t: f64) -> f64 {
    0.8 * ground(0.9 * t + 0.37)
}

fn triplet(f: impl Fn(f64) -> f64, t: f64, dt: f64) -> [f64; 3] {
    [f(t), f(t + 0.5 * dt), f(t + dt)]
}

fn planar(ecc_y: f64) -> PlanarPlant<f64, 3> {
    let b = PlanarBuilding::new(
        ShearBuilding::cabinet(),
        Plan::with_eccentricity(0.0, ecc_y),
    )
    .unwrap();
    PlanarPlant::isolated_default(b, &Isolator::default()).unwrap()
}

#[test]
fn reduces_to_the_unidirectional_plant() {
    // e = 0, ground along x only, equal currents: x of every floor follows the 1-D plant.
    let p = planar(0.0);
    let one = IsolatedPlant::new(ShearBuilding::<f64, 3>::cabinet(), Isolator::default()).unwrap();
    for current in [0.0, 1.0, 2.5] {
        let (mut s, mut z) = (PlanarState::<f64, 3>::rest(), State::<f64, 3>::rest());
        let dt = 1e-3;
        let (mut peak_p, mut peak_1) = ([0.0f64; 3], [0.0f64; 3]);
        let mut worst = 0.0f64;
        for n in 0..6000 {
            let t = n as f64 * dt;
            let g = triplet(ground, t, dt);
            s = p.rk4_step(&s, dt, g.map(|a| [a, 0.0]), [current; 2]);
            z = one.rk4_step(&z, dt, g, Actuation::Current(current));
            for i in 0..3 {
                peak_p[i] = peak_p[i].max(s.q[i][0].abs());
                peak_1[i] = peak_1[i].max(z.x[i].abs());
                worst = worst.max((s.q[i][0] - z.x[i]).abs());
                assert_eq!(s.q[i][1], 0.0);
                assert_eq!(s.q[i][2], 0.0);
            }
        }
        assert!(peak_1[0] > 1e-3, "the isolator moved: {peak_1:?}");
        for i in 0..3 {
            let rel = (peak_p[i] - peak_1[i]).abs() / peak_1[i];
            assert!(
                rel < 1e-10,
                "I = {current}, floor {i}: {peak_p:?} vs {peak_1:?}"
            );
        }
        assert!(worst < 1e-12, "I = {current}: worst difference {worst} m");
    }
}

#[test]
fn fixed_base_reduces_to_the_unidirectional_plant() {
    let b =
        PlanarBuilding::new(ShearBuilding::cabinet(), Plan::with_eccentricity(0.0, 0.0)).unwrap();
    let p = PlanarPlant::fixed_base(b).unwrap();
    let one = FixedBasePlant {
        building: ShearBuilding::<f64, 3>::cabinet(),
    };
    let (mut s, mut z) = (PlanarState::<f64, 3>::rest(), State::<f64, 3>::rest());
    let dt = 1e-3;
    let mut worst = 0.0f64;
    for n in 0..4000 {
        let t = n as f64 * dt;
        let g = triplet(ground, t, dt);
        // The ground along y this time: y of the planar plant follows the 1-D plant.
        s = p.rk4_step(&s, dt, g.map(|a| [0.0, a]), [0.0; 2]);
        z = one.rk4_step(&z, dt, g, Actuation::Force(0.0));
        for i in 0..3 {
            worst = worst.max((s.q[i][1] - z.x[i]).abs());
        }
    }
    assert!(worst < 1e-13, "worst {worst}");
}

/// Fixed-base torsion with e = 0 decouples: J θ̈ + K_θ θ = 0 per floor chain with
/// `J = m(a² + b²)/12` and `K_θ = Σ κ/4·r² = κ(a² + b²)/4`, so `ω_θ² = 3κ/m · λ`, λ an
/// eigenvalue of the uniform fixed-free chain, `λ_1 = 4 sin²(π / (2(2n + 1)))`, mode shape
/// `φ_k = sin(kπ/(2n + 1))`.
#[test]
fn torsional_free_vibration_at_the_analytic_frequency() {
    let (m, kappa) = (30.0, 2.15e5);
    let n = 3usize;
    let shear = ShearBuilding::<f64, 3>::new([m; 3], [kappa; 3], [0.0; 3]).unwrap();
    let b = PlanarBuilding::new(shear, Plan::with_eccentricity(0.0, 0.0)).unwrap();
    let p = PlanarPlant::fixed_base(b).unwrap();
    let lambda = 4.0 * (PI / (2.0 * (2 * n + 1) as f64)).sin().powi(2);
    let w = (3.0 * kappa / m * lambda).sqrt();
    // 10.39 Hz = √3 × the 6.0 Hz translational mode.
    assert!(
        (w / (2.0 * PI) - 3f64.sqrt() * 6.0).abs() < 0.05,
        "{}",
        w / (2.0 * PI)
    );
    let theta0 = 1e-3;
    let phi: [f64; 3] = core::array::from_fn(|k| ((k + 1) as f64 * PI / (2 * n + 1) as f64).sin());
    let mut s = PlanarState::<f64, 3>::rest();
    for (q, f) in s.q.iter_mut().zip(phi) {
        q[2] = theta0 * f;
    }
    // RK4's phase error at 1 ms is 3e-5 θ0 over 3 s at 65 rad/s; a quarter of it cuts that 256×.
    let dt = 2.5e-4;
    let mut worst = 0.0f64;
    for step in 1..=12000 {
        s = p.rk4_step(&s, dt, [[0.0; 2]; 3], [0.0; 2]);
        let t = step as f64 * dt;
        for (q, f) in s.q.iter().zip(phi) {
            let exact = theta0 * f * (w * t).cos();
            worst = worst.max((q[2] - exact).abs());
            assert_eq!(q[0], 0.0);
            assert_eq!(q[1], 0.0);
        }
    }
    assert!(worst < 1e-6 * theta0, "worst {worst} rad");
}

#[test]
fn mirrored_eccentricity_mirrors_theta() {
    // Reflect y → −y: e_y → −e_y, a_gy → −a_gy, the pads swap places (so their currents
    // swap). Then x(t) is unchanged, y(t) and θ(t) change sign.
    let (p, m) = (planar(0.10), planar(-0.10));
    let (mut s, mut r) = (PlanarState::<f64, 3>::rest(), PlanarState::<f64, 3>::rest());
    let dt = 1e-3;
    // Pad 0 sits at +0.35 m, pad 1 at −0.35 m, on both plants.
    let (ia, ib) = (1.0, 3.0);
    let mut peak_theta = 0.0f64;
    let mut worst = [0.0f64; 3];
    for n in 0..5000 {
        let t = n as f64 * dt;
        let gx = triplet(ground, t, dt);
        let gy = triplet(ground_y, t, dt);
        let g: [[f64; 2]; 3] = core::array::from_fn(|j| [gx[j], gy[j]]);
        let gm: [[f64; 2]; 3] = core::array::from_fn(|j| [gx[j], -gy[j]]);
        s = p.rk4_step(&s, dt, g, [ia, ib]);
        r = m.rk4_step(&r, dt, gm, [ib, ia]);
        for i in 0..3 {
            peak_theta = peak_theta.max(s.q[i][2].abs());
            worst[0] = worst[0].max((s.q[i][0] - r.q[i][0]).abs());
            worst[1] = worst[1].max((s.q[i][1] + r.q[i][1]).abs());
            worst[2] = worst[2].max((s.q[i][2] + r.q[i][2]).abs());
        }
    }
    assert!(
        peak_theta > 1e-4,
        "the cabinet twisted: peak θ {peak_theta}"
    );
    assert!(worst[0] < 1e-12 && worst[1] < 1e-12, "{worst:?}");
    assert!(worst[2] < 1e-10 * peak_theta.max(1.0), "{worst:?}");
}

#[test]
fn eccentric_mass_twists_the_cabinet_under_x_ground() {
    // With e_y ≠ 0 the x ground motion twists the cabinet (and with e_y = 0 it does not).
    for (ecc, twists) in [(0.1, true), (0.0, false)] {
        let p = planar(ecc);
        let mut s = PlanarState::<f64, 3>::rest();
        let mut peak = 0.0f64;
        for n in 0..3000 {
            let t = n as f64 * 1e-3;
            let g = triplet(ground, t, 1e-3);
            s = p.rk4_step(&s, 1e-3, g.map(|a| [a, 0.0]), [1.0; 2]);
            peak = peak.max(s.q[0][2].abs());
        }
        assert_eq!(peak > 1e-5, twists, "e_y = {ecc}: peak θ {peak}");
    }
}

#[test]
fn energy_balances_over_a_two_component_run() {
    let p = planar(0.10);
    let currents = [0.5, 2.5];
    let mut s = PlanarState::<f64, 3>::rest();
    let (mut w_in, mut w_d) = (0.0, 0.0);
    let dt = 1e-3;
    for n in 0..8000 {
        let t = n as f64 * dt;
        let gx = triplet(ground, t, dt);
        let gy = triplet(ground_y, t, dt);
        let g: [[f64; 2]; 3] = core::array::from_fn(|j| [gx[j], gy[j]]);
        let (next, w) = p.rk4_step_with_work(&s, dt, g, currents);
        s = next;
        w_in += w.input;
        w_d += w.dissipated;
    }
    let e = stored(&p, &s, currents);
    let rel = (w_in - w_d - e).abs() / w_in.abs();
    assert!(w_d > 0.5, "dissipated {w_d} J");
    assert!(
        rel < 1e-6,
        "input {w_in}, dissipated {w_d}, stored {e}: {rel:e}"
    );
}

#[test]
fn each_pad_clamps_on_its_own_deflection_magnitude() {
    let p = planar(0.10);
    let mut s = PlanarState::<f64, 3>::rest();
    // Floor 1 shifted and twisted: pad 0 at (0, 0.35) deflects by (x − 0.35θ, y).
    s.q[0] = nalgebra::Vector3::new(2e-3, 3.5e-3, -0.01);
    let u0 = p.pad_deflection(&s, 0);
    let u1 = p.pad_deflection(&s, 1);
    assert!((u0 - Vector2::new(2e-3 + 3.5e-3, 3.5e-3)).norm() < 1e-15);
    assert!((u1 - Vector2::new(2e-3 - 3.5e-3, 3.5e-3)).norm() < 1e-15);
    let got = p.clamp_currents(&s, [6.0, 6.0]);
    let device = Isolator::<f64>::default();
    // Halving every parameter leaves the clamp of the §2 device unchanged, at |u|.
    assert_eq!(got[0], device.clamp_current(u0.norm(), 6.0));
    assert_eq!(got[1], device.clamp_current(u1.norm(), 6.0));
    assert!(got[0] < got[1] && got[1] <= 6.0, "{got:?}");
}

#[test]
fn pad_is_half_the_device_and_rolls_along_its_velocity() {
    let device = Isolator::<f64>::default();
    let btu = Btu::for_mass(90.0).unwrap();
    let pad = Pad::share_of([0.0, 0.35], &device, &btu, 0.5).unwrap();
    // Along x alone a pad is half the §2 force.
    let f = pad.force(&Vector2::new(3e-3, 0.0), &Vector2::new(0.05, 0.0), 2.0);
    let one = device.force(3e-3, 0.05, 2.0) + btu.force(0.05);
    assert!((2.0 * f[0] - one).abs() < 1e-9 * one.abs() && f[1] == 0.0);
    // Isotropy: rotating u and u̇ rotates the force.
    let (c, s) = (0.6f64, 0.8f64);
    let rot = |v: Vector2<f64>| Vector2::new(c * v[0] - s * v[1], s * v[0] + c * v[1]);
    let (u, du) = (Vector2::new(2e-3, -1e-3), Vector2::new(0.02, 0.07));
    let fr = pad.force(&rot(u), &rot(du), 3.0);
    assert!((fr - rot(pad.force(&u, &du, 3.0))).norm() < 1e-9);
    // Rolling resistance: zero at rest, along the velocity, μ W/2 at most.
    assert_eq!(pad.rolling(&Vector2::zeros()), Vector2::zeros());
    let r = pad.rolling(&Vector2::new(0.3, 0.4));
    assert!((r.normalize() - Vector2::new(0.6, 0.8)).norm() < 1e-12);
    assert!(r.norm() <= 0.5 * 0.01 * 90.0 * crate::G + 1e-12);
}

#[test]
fn bad_plans_are_refused() {
    let shear = ShearBuilding::<f64, 3>::cabinet();
    let bad = [
        Plan {
            width_x: 0.0,
            ..Plan::default()
        },
        Plan {
            ecc_y: f64::NAN,
            ..Plan::default()
        },
        Plan::with_eccentricity(0.0, 0.7),
        Plan {
            pads: [[0.0, 0.35], [0.0, -0.9]],
            ..Plan::default()
        },
    ];
    for plan in bad {
        assert!(PlanarBuilding::new(shear, plan).is_err(), "{plan:?}");
    }
    assert!(PlanarBuilding::new(shear, Plan::default()).is_ok());
}
