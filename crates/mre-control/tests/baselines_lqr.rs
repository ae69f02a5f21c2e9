//! The LQR design on the cabinet: Riccati residual, closed-loop stability, optimality of the
//! gain against a simulated cost, and the LQR + inverse two-stage step.

use mre_control::baselines::linalg::{dare_residual, norm1, spectral_radius_bound};
use mre_control::baselines::{lqr_design, lqr_inverse, BaselineError, LqrDesign, LqrSettings};
use mre_control::{Controller, Measurement};
use mre_model::{Btu, Isolator, ShearBuilding, State};
use nalgebra::{Matrix6, SMatrix, SVector, Vector6};

fn design() -> LqrDesign<f64, 3, 6> {
    lqr_design::<f64, 3, 6>(
        &ShearBuilding::cabinet(),
        5e-3,
        &LqrSettings::default(),
        "test",
    )
    .expect("LQR design of the cabinet")
}

#[test]
fn dare_solution_satisfies_the_riccati_equation() {
    let d = design();
    let m = &d.model;
    let res = dare_residual(&m.ad, &m.bd, &d.q, &d.n, d.r, &d.solution.p);
    let rel = norm1(&res) / norm1(&d.solution.p);
    assert!(rel < 1e-9, "relative residual {rel:e}");
    // P symmetric positive definite.
    let p: Matrix6<f64> = d.solution.p;
    assert!((p - p.transpose()).abs().max() <= 1e-12 * p.abs().max());
    assert!(p.cholesky().is_some(), "P not positive definite");
    eprintln!(
        "DARE: {} doublings, residual {:e}, rho(A-BK) = {:.6}, K = {:?}",
        d.solution.doublings,
        rel,
        d.solution.spectral_radius,
        d.solution.k.as_slice()
    );
}

#[test]
fn closed_loop_is_stable_by_two_methods() {
    let d = design();
    let m = &d.model;
    let acl: Matrix6<f64> = m.ad - m.bd * d.solution.k.transpose();
    let bound = spectral_radius_bound(&acl, 30);
    let eig = acl.complex_eigenvalues();
    let rho = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
    assert!(rho < 1.0 && bound < 1.0, "rho {rho}, bound {bound}");
    // The bound is an upper bound and tight.
    assert!(
        bound >= rho * (1.0 - 1e-9) && bound - rho < 1e-6,
        "{bound} vs {rho}"
    );
    // Open loop is not asymptotically stable (free-floating mode): the design did something.
    let open =
        m.ad.complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
    assert!(open >= 1.0 - 1e-9, "open-loop rho {open}");
}

/// Σ stage cost of the closed loop from z0 under gain `k` (until it has decayed).
fn closed_loop_cost(d: &LqrDesign<f64, 3, 6>, k: &Vector6<f64>, z0: &Vector6<f64>) -> f64 {
    let m = &d.model;
    let mut z = *z0;
    let mut j = 0.0;
    for _ in 0..400_000 {
        let u = -k.dot(&z);
        let stage = (z.transpose() * d.q * z)[(0, 0)] + 2.0 * z.dot(&d.n) * u + d.r * u * u;
        j += stage;
        z = m.ad * z + m.bd * u;
        if z.norm() < 1e-14 * z0.norm() {
            break;
        }
    }
    j
}

#[test]
fn gain_is_optimal_against_simulated_cost() {
    let d = design();
    let z0 = Vector6::new(2e-3, 2.2e-3, 2.3e-3, 0.02, -0.01, 0.03);
    let j_star = (z0.transpose() * d.solution.p * z0)[(0, 0)];
    let k = d.solution.k;
    let j_sim = closed_loop_cost(&d, &k, &z0);
    assert!(
        (j_sim - j_star).abs() < 1e-6 * j_star,
        "{j_sim} vs {j_star}"
    );
    // Any perturbed (still stabilising) gain costs more.
    for i in 0..6 {
        for s in [-0.02, 0.02] {
            let mut kp = k;
            kp[i] += s * k.abs().max();
            let acl = d.model.ad - d.model.bd * kp.transpose();
            if spectral_radius_bound(&acl, 30) >= 1.0 {
                continue;
            }
            let jp = closed_loop_cost(&d, &kp, &z0);
            assert!(
                jp >= j_star * (1.0 - 1e-9),
                "perturbed gain {i} {s}: {jp} < {j_star}"
            );
        }
    }
}

#[test]
fn bad_settings_are_refused_with_their_name() {
    let b = ShearBuilding::<f64, 3>::cabinet();
    let mut s = LqrSettings::<f64>::default();
    s.weights.w_deflection = 0.0;
    match lqr_design::<f64, 3, 6>(&b, 5e-3, &s, "lqr-inverse") {
        Err(BaselineError::Setting { field, .. }) => assert_eq!(field, "w_deflection"),
        other => panic!("{other:?}"),
    }
    let s = LqrSettings::<f64> {
        force_ref_n: f64::NAN,
        ..Default::default()
    };
    let e = lqr_design::<f64, 3, 6>(&b, 5e-3, &s, "lqr-inverse").unwrap_err();
    assert!(format!("{e}").contains("force_ref_n"), "{e}");
    // Wrong state size and bad period come back from the model.
    assert!(matches!(
        lqr_design::<f64, 3, 5>(&b, 5e-3, &LqrSettings::default(), "x"),
        Err(BaselineError::Model(_))
    ));
    assert!(lqr_design::<f64, 3, 6>(&b, 0.0, &LqrSettings::default(), "x").is_err());
}

#[test]
fn f32_design_converges() {
    let d = lqr_design::<f32, 3, 6>(
        &ShearBuilding::cabinet(),
        5e-3,
        &LqrSettings::default(),
        "test",
    )
    .expect("f32 design");
    assert!(d.solution.spectral_radius < 1.0);
    let d64 = design();
    for i in 0..6 {
        let (a, b) = (d.solution.k[i] as f64, d64.solution.k[i]);
        assert!(
            (a - b).abs() <= 1e-2 * d64.solution.k.abs().max(),
            "k[{i}] {a} vs {b}"
        );
    }
}

#[test]
fn lqr_inverse_step_is_gain_then_analytic_inverse() {
    let iso = Isolator::<f64>::default();
    let bld = ShearBuilding::<f64, 3>::cabinet();
    let btu = Btu::for_mass(bld.total_mass()).unwrap();
    let set = LqrSettings::default();
    let mut ctl = lqr_inverse::<f64, 3, 6>(iso, btu, bld, 5e-3, &set).unwrap();
    let k = design().solution.k;
    let states = [
        ([1e-3, 1.2e-3, 1.3e-3], [0.05, 0.04, 0.06]),
        ([-2e-3, -2.1e-3, -2.0e-3], [0.1, 0.1, 0.12]),
        ([4.5e-3, 4.7e-3, 4.9e-3], [-0.2, -0.1, 0.0]),
    ];
    for (x, v) in states {
        let st = State::<f64, 3> {
            x: SVector::from(x),
            v: SVector::from(v),
        };
        let z = SMatrix::<f64, 6, 1>::from_iterator(x.iter().chain(v.iter()).copied());
        let ud = (-k.dot(&z)).clamp(-set.force_limit_n, set.force_limit_n);
        let cmd = ctl.step(&Measurement {
            t: 0.0,
            state: st,
            ag: 0.5,
        });
        assert!((cmd.force_desired.unwrap() - ud).abs() < 1e-9 * (1.0 + ud.abs()));
        let want = iso.inverse(x[0], v[0], ud - btu.force(v[0]));
        assert!(
            (cmd.current - want).abs() < 1e-12,
            "{} vs {want}",
            cmd.current
        );
        assert!(cmd.current >= 0.0 && cmd.current <= iso.safe_current(x[0]));
    }
}
