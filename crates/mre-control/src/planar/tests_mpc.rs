//! Tests of the planar MPC: its reduction to the 1-D MPC, its prediction against the planar
//! plant's RK4 (the closed-loop clamp test is `tests/planar_mpc.rs`).

// Per-pad and per-floor arrays read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use mre_model::planar::geometry::generalised;
use mre_model::planar::{Plan, PlanarBuilding, PlanarPlant, PlanarState, PADS};
use mre_model::{Btu, Isolator, IsolatorParams, ShearBuilding};
use nalgebra::{SVector, Vector2, Vector3};

use super::mpc::{PadLine, PlanarMpc, PlanarMpcSettings};
use super::mpc_model::PlanarLinear;
use crate::controller::Measurement;
use crate::mpc::{BandMode, FixedMpc, MpcSettings};
use crate::two_stage::PrimaryLaw;
use mre_model::State;

type Pmpc = PlanarMpc<f64, 3, 18, 20, 40>;

fn btu() -> Btu<f64> {
    Btu::for_mass(ShearBuilding::<f64, 3>::cabinet().total_mass()).unwrap()
}

fn pads_of(plant: &PlanarPlant<f64, 3>) -> [(Isolator<f64>, Btu<f64>, [f64; 2]); PADS] {
    core::array::from_fn(|k| {
        let p = &plant.pads[k];
        (p.isolator, p.btu, p.position)
    })
}

/// A deterministic wandering 1-D motion (a fixed linear congruential sequence).
fn motions(count: usize) -> Vec<(State<f64, 3>, f64)> {
    let mut seed = 0x1234_5678_u64;
    let mut next = |scale: f64| {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * scale
    };
    (0..count)
        .map(|_| {
            let mut s = State::<f64, 3>::rest();
            for i in 0..3 {
                s.x[i] = next(0.02);
                s.v[i] = next(0.3);
            }
            (s, next(3.0))
        })
        .collect()
}

/// With e = 0 and motion along x only, each pad's force is half the 1-D MPC's, step after
/// step (the plan carried through the rate bound), in both band modes and both senses of
/// the pad's line.
#[test]
fn with_no_eccentricity_and_one_component_each_pad_is_half_the_1d_mpc() {
    for band in [BandMode::None, BandMode::First] {
        for sense in [1.0, -1.0] {
            let settings = MpcSettings {
                band,
                ..Default::default()
            };
            let iso = Isolator::default();
            let mut one =
                FixedMpc::<f64, 3, 6, 20>::fixed(&settings, &ShearBuilding::cabinet(), iso, btu())
                    .unwrap();
            let building =
                PlanarBuilding::new(ShearBuilding::cabinet(), Plan::with_eccentricity(0.0, 0.0))
                    .unwrap();
            let plant = PlanarPlant::isolated(building, &iso, &btu()).unwrap();
            let mut two = Pmpc::new(
                &settings,
                &PlanarMpcSettings::default(),
                building,
                pads_of(&plant),
            )
            .unwrap();
            let mut worst = 0.0f64;
            for (s, ag) in motions(300) {
                let m = Measurement {
                    t: 0.0,
                    state: s,
                    ag,
                };
                let (u, _) = PrimaryLaw::<f64, 3>::desired_force(&mut one, &m);
                let mut ps = PlanarState::<f64, 3>::rest();
                for i in 0..3 {
                    ps.q[i] = Vector3::new(s.x[i], 0.0, 0.0);
                    ps.v[i] = Vector3::new(s.v[i], 0.0, 0.0);
                }
                let z = PlanarLinear::<f64, 3, 18>::pack(&ps);
                let line = PadLine {
                    x: sense * s.x[0],
                    v: sense * s.v[0],
                    n: Vector2::new(sense, 0.0),
                };
                let i_safe = plant.pads[0].isolator.safe_current(s.x[0]);
                let f = two.forces(&z, [ag, 0.0], &[line; PADS], [i_safe; PADS]);
                for fk in f {
                    worst = worst.max((sense * fk - 0.5 * u).abs());
                }
            }
            // The QPs are solved to the solver's tolerance (1e-9 of u_max per row).
            assert!(worst < 1e-6, "band {band:?} sense {sense}: worst {worst} N");
            assert_eq!(two.failures(), 0);
        }
    }
}

/// The prediction is the planar plant's own trajectory: on pads made linear (no cubic term,
/// no rolling resistance) at the nominal current, with each pad's force beyond the nominal
/// spring added along its line, the discrete model's states after 20 periods equal a fine
/// RK4 of the plant's equations (eccentric plan, both ground components held).
#[test]
fn the_prediction_is_the_linear_planar_plants_rk4_trajectory() {
    let params = IsolatorParams {
        alpha0: 0.0,
        alpha1: 0.0,
        alpha2: 0.0,
        ..Default::default()
    };
    let device = Isolator::new(params, *Isolator::<f64>::default().limits()).unwrap();
    let plant =
        PlanarPlant::isolated(PlanarBuilding::cabinet(), &device, &Btu::frictionless()).unwrap();
    let i0 = 1.5;
    let settings = MpcSettings::default();
    let planar = PlanarMpcSettings {
        nominal_current: i0,
        ..Default::default()
    };
    let mpc = Pmpc::new(&settings, &planar, plant.building, pads_of(&plant)).unwrap();
    let model = &mpc.prediction().model;
    let mut s = PlanarState::<f64, 3>::rest();
    for i in 0..3 {
        s.q[i] = Vector3::new(4e-3 * (i as f64 + 1.0), -2e-3, 1e-3);
        s.v[i] = Vector3::new(0.05, 0.02 * i as f64, -0.01);
    }
    let ag = [1.2, -0.7];
    let n = [
        Vector2::new(0.6, 0.8),
        Vector2::new(-1.0 / 2f64.sqrt(), 1.0 / 2f64.sqrt()),
    ];
    let plan = |j: usize, k: usize| 40.0 * ((j as f64) * 0.3 + k as f64).sin();
    let mut z = PlanarLinear::<f64, 3, 18>::pack(&s);
    for j in 0..20 {
        let mut u = SVector::<f64, 4>::zeros();
        for k in 0..PADS {
            u[2 * k] = n[k][0] * plan(j, k);
            u[2 * k + 1] = n[k][1] * plan(j, k);
        }
        z = model.ad * z + model.bd * u + model.ed * SVector::<f64, 2>::new(ag[0], ag[1]);
    }
    // Reference: RK4 of the plant's derivative plus the pads' extra forces, 100 substeps.
    let m1 = *plant.building.mass_matrix_inv(0);
    let deriv = |st: &PlanarState<f64, 3>, j: usize| {
        let mut d = plant.derivative(st, ag, [i0; PADS]);
        for k in 0..PADS {
            let f = n[k] * plan(j, k);
            d.v[0] -= m1 * generalised(plant.pads[k].position, &f);
        }
        d
    };
    let axpy = |a: &PlanarState<f64, 3>, h: f64, d: &PlanarState<f64, 3>| {
        let mut o = *a;
        for i in 0..3 {
            o.q[i] += d.q[i] * h;
            o.v[i] += d.v[i] * h;
        }
        o
    };
    let dt = settings.ts / 100.0;
    for j in 0..20 {
        for _ in 0..100 {
            let k1 = deriv(&s, j);
            let k2 = deriv(&axpy(&s, dt / 2.0, &k1), j);
            let k3 = deriv(&axpy(&s, dt / 2.0, &k2), j);
            let k4 = deriv(&axpy(&s, dt, &k3), j);
            for i in 0..3 {
                s.q[i] += (k1.q[i] + k2.q[i] * 2.0 + k3.q[i] * 2.0 + k4.q[i]) * (dt / 6.0);
                s.v[i] += (k1.v[i] + k2.v[i] * 2.0 + k3.v[i] * 2.0 + k4.v[i]) * (dt / 6.0);
            }
        }
    }
    let reference = PlanarLinear::<f64, 3, 18>::pack(&s);
    let err = (z - reference).amax() / reference.amax();
    assert!(err < 1e-9, "relative error {err}");
    // And the motion is planar indeed (θ and y moved).
    assert!(reference[2].abs() > 1e-5 && reference[1].abs() > 1e-4);
}

/// The Hessian formed from each basis block's 2 × 2 pad sub-block equals, bit for bit on the
/// lower triangle (all the solver reads) and to rounding above it (mirrored), the one of the
/// full basis maps `t_p = (n_p, 0)`, `(0, n_p)`: `t_pᵀ h[j][m] t_q` plus the per-pad force
/// and rate terms (`2·w/u_max²`, `2·w/Δu_max²` on the half bounds), for turned lines.
#[test]
fn the_hessian_from_the_pad_sub_blocks_equals_the_full_basis_maps_bit_for_bit() {
    let settings = MpcSettings::default();
    let plant =
        PlanarPlant::isolated(PlanarBuilding::cabinet(), &Isolator::default(), &btu()).unwrap();
    let planar = PlanarMpcSettings {
        line_tolerance_deg: 0.0,
        ..Default::default()
    };
    let mut mpc = Pmpc::new(&settings, &planar, plant.building, pads_of(&plant)).unwrap();
    let n = [
        Vector2::new(0.6, 0.8),
        Vector2::new(-1.0 / 2f64.sqrt(), 1.0 / 2f64.sqrt()),
    ];
    let lines: [PadLine<f64>; PADS] = core::array::from_fn(|k| PadLine {
        x: 2e-3,
        v: 0.01,
        n: n[k],
    });
    let z = SVector::<f64, 18>::zeros();
    mpc.forces(&z, [0.5, -0.3], &lines, [6.0; PADS]);
    assert!(mpc.hessian_updates() >= 1);
    let got = mpc.hessian();
    let r = 2.0 * settings.force_weight / (settings.u_max * settings.u_max);
    let s = 2.0 * settings.rate_weight / (settings.du_max * settings.du_max);
    let t: [SVector<f64, 4>; PADS] = core::array::from_fn(|k| {
        let mut t = SVector::<f64, 4>::zeros();
        t[2 * k] = n[k][0];
        t[2 * k + 1] = n[k][1];
        t
    });
    let pred = mpc.prediction();
    let mut nonzero_off_pad = 0;
    for p in 0..PADS {
        for q in 0..PADS {
            for j in 0..20 {
                for m in 0..20 {
                    let mut want = (t[p].transpose() * pred.h[j][m] * t[q])[0];
                    if p == q && j == m {
                        want += 2.0 * (r + s * if j + 1 < 20 { 2.0 } else { 1.0 });
                    }
                    if p == q && (j + 1 == m || m + 1 == j) {
                        want -= 2.0 * s;
                    }
                    let (row, col) = (p * 20 + j, q * 20 + m);
                    let g = got[(row, col)];
                    if row >= col {
                        assert_eq!(g.to_bits(), want.to_bits(), "({p},{j}) ({q},{m})");
                    } else {
                        assert!((g - want).abs() <= 1e-12 * want.abs().max(1.0), "upper");
                        assert_eq!(g.to_bits(), got[(col, row)].to_bits());
                    }
                    if p != q && g != 0.0 {
                        nonzero_off_pad += 1;
                    }
                }
            }
        }
    }
    // The two pads are coupled through the cabinet (the check is not on a block diagonal).
    assert!(nonzero_off_pad > 100);
}
