//! The condensed QP against closed forms: with bounds that never bind, the solution equals
//! `−H⁻¹g` and the finite-horizon LQ law from a backward Riccati recursion on the same cost;
//! the condensed cost equals the cost of a simulated plan.

mod mpc_support;

use mpc_support::*;
use mre_control::mpc::prediction::{OutputWeights, Prediction};
use mre_control::mpc::{
    ClarabelQp, CondensedQp, FixedOptions, FixedQp, MpcSettings, QpSolution, WarmStart,
};
use mre_control::SolveStatus;
use mre_model::{zoh, BaseCondition, ShearBuilding};
use nalgebra::{SMatrix, SVector};
use rand::Rng;

const N: usize = 20;

fn prediction() -> Prediction<f64, 3, 6, N> {
    let ss = ShearBuilding::<f64, 3>::cabinet()
        .state_space::<6>(BaseCondition::Isolated)
        .unwrap();
    let d = zoh(&ss, 5e-3).unwrap();
    Prediction::new(d, OutputWeights::from_settings(&MpcSettings::default()))
}

fn random_state(r: &mut rand_chacha::ChaCha8Rng) -> SVector<f64, 6> {
    SVector::from_fn(|i, _| {
        if i < 3 {
            r.random_range(-5e-3..5e-3)
        } else {
            r.random_range(-0.2..0.2)
        }
    })
}

#[test]
fn condensed_cost_equals_simulated_cost() {
    let p = prediction();
    let mut r = rng(3);
    for _ in 0..10 {
        let z0 = random_state(&mut r);
        let w = r.random_range(-3.0..3.0);
        let u_prev = r.random_range(-100.0..100.0);
        let mut g = SVector::<f64, N>::zeros();
        p.linear_term(&z0, w, u_prev, &mut g);
        let qp = CondensedQp {
            g,
            ..CondensedQp::new(p.h, 1.0, 1.0)
        };
        // J_sim(U) − (½UᵀHU + gᵀU) must be the same constant for every plan U.
        let zero = [0.0; N];
        let c0 = p.cost(&z0, w, u_prev, &zero) - qp.objective(&zero);
        for _ in 0..5 {
            let plan: [f64; N] = core::array::from_fn(|_| r.random_range(-300.0..300.0));
            let c = p.cost(&z0, w, u_prev, &plan) - qp.objective(&plan);
            let scale = p.cost(&z0, w, u_prev, &plan).abs().max(1.0);
            assert!((c - c0).abs() < 1e-9 * scale, "{c} vs {c0}");
        }
    }
}

/// The first move of the finite-horizon LQ problem by Riccati recursion on the augmented
/// state ξ = [z; u_{−1}], with output y_j = [C_y D_y] ξ_j and the same weights (zero preview).
fn riccati_first_move(p: &Prediction<f64, 3, 6, N>, z0: &SVector<f64, 6>, u_prev: f64) -> f64 {
    let m = &p.model;
    let w = &p.weights;
    // Augmented A, B.
    let mut a = SMatrix::<f64, 7, 7>::zeros();
    a.fixed_view_mut::<6, 6>(0, 0).copy_from(&m.ad);
    let mut b = SVector::<f64, 7>::zeros();
    b.fixed_rows_mut::<6>(0).copy_from(&m.bd);
    b[6] = 1.0;
    // Output map C̃ (9 × 7) and its weights.
    let mut cy = SMatrix::<f64, 9, 7>::zeros();
    let mut qd = [0.0; 9];
    for i in 0..3 {
        cy[(i, i)] = 1.0;
        if i > 0 {
            cy[(i, i - 1)] = -1.0;
        }
        cy[(3 + i, 3 + i)] = 1.0;
        if i > 0 {
            cy[(3 + i, 2 + i)] = -1.0;
        }
        for s in 0..6 {
            cy[(6 + i, s)] = m.ca[(i, s)];
        }
        cy[(6 + i, 6)] = m.da[i];
        qd[i] = if i == 0 { w.deflection } else { w.drift };
        qd[3 + i] = w.velocity;
        qd[6 + i] = w.accel;
    }
    let q = SMatrix::<f64, 9, 9>::from_diagonal(&SVector::from(qd));
    let qy = cy.transpose() * q * cy;
    let mut e6 = SVector::<f64, 7>::zeros();
    e6[6] = 1.0;
    // Stage cost at j: [j ≥ 1]·ξᵀQyξ + R u² + S (u − e6ᵀξ)².
    let mut pm = qy; // P_N
    let mut k0 = SMatrix::<f64, 1, 7>::zeros();
    for j in (0..N).rev() {
        let qj = if j >= 1 { qy } else { SMatrix::zeros() } + e6 * e6.transpose() * w.rate;
        let nc = -e6 * w.rate;
        let rr = w.force + w.rate;
        let bpb = (b.transpose() * pm * b)[0] + rr;
        let k = (b.transpose() * pm * a + nc.transpose()) / bpb;
        pm = qj + a.transpose() * pm * a - (a.transpose() * pm * b + nc) * k;
        pm = (pm + pm.transpose()) * 0.5;
        k0 = k;
    }
    let mut xi = SVector::<f64, 7>::zeros();
    xi.fixed_rows_mut::<6>(0).copy_from(z0);
    xi[6] = u_prev;
    -(k0 * xi)[0]
}

#[test]
fn unconstrained_solution_is_the_lq_solution() {
    let p = prediction();
    let mut r = rng(5);
    let hinv = p.h.try_inverse().unwrap();
    let mut fixed = FixedQp::new(
        &p.h,
        FixedOptions {
            max_iter: 100,
            tol: 1e-6,
        },
    )
    .unwrap();
    let mut clar = ClarabelQp::<N>::new(
        &p.h,
        500.0,
        mre_control::mpc::clarabel_backend::tuned_settings(1e-9, 100),
    )
    .unwrap();
    for case in 0..10 {
        let z0 = random_state(&mut r);
        let u_prev = r.random_range(-100.0..100.0);
        let mut g = SVector::<f64, N>::zeros();
        p.linear_term(&z0, 0.0, u_prev, &mut g);
        let qp = CondensedQp {
            g,
            ..CondensedQp::new(p.h, 1e9, 1e9)
        };
        let closed = -hinv * g;
        let riccati = riccati_first_move(&p, &z0, u_prev);
        let mut s = QpSolution::default();
        fixed.solve(&qp, WarmStart::Cold, &mut s);
        assert_eq!(s.status, SolveStatus::Solved);
        let scale = closed.abs().max().max(1.0);
        for i in 0..N {
            assert!(
                (s.u[i] - closed[i]).abs() < 1e-9 * scale,
                "case {case} u[{i}]"
            );
        }
        assert!(
            (closed[0] - riccati).abs() < 1e-6 * scale,
            "case {case}: condensed {} vs Riccati {riccati}",
            closed[0]
        );
        let mut sc = QpSolution::default();
        clar.solve(&qp, &mut sc);
        assert!(sc.status.is_ok());
        assert!(
            (sc.u[0] - closed[0]).abs() < 1e-4 * scale,
            "case {case} clarabel"
        );
    }
}
