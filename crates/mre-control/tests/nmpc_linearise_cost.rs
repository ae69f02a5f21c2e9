//! The cheaper linearisation of `nmpc` (issue 26, MCU cost): the forward pass that shares the
//! BTU's tanh and carries the earlier sensitivity columns of late periods through the period's
//! transition matrix gives the same prediction as the plain column-by-column forward
//! sensitivities (`forward` in `Sensitivities::Columnwise` mode): the values bit for bit (the forward pass is the
//! same arithmetic), the derivatives to rounding, at a state of the strong motion. The
//! option of one RK4 step of the variational equation per period keeps the values and
//! approximates the derivatives (measured bound below).

#![allow(clippy::needless_range_loop)]

mod mpc_support;

use mpc_support::*;
use mre_control::nmpc::{forward, LinearPart, Linearisation, Sensitivities};
use mre_model::State;

const N: usize = 20;

/// A state of the isolated cabinet in strong motion (stroke 8 mm, 0.25 m/s, floors swaying).
fn moving_state() -> State<f64, 3> {
    let mut s = State::<f64, 3>::rest();
    s.x[0] = 8e-3;
    s.x[1] = 8.6e-3;
    s.x[2] = 9.1e-3;
    s.v[0] = -0.25;
    s.v[1] = -0.21;
    s.v[2] = -0.18;
    s
}

type Lin = Linearisation<f64, 3, N>;

/// The fast path, the column-wise reference and the one-step sensitivities at `substeps`.
fn three(substeps: usize) -> (Lin, Lin, Lin) {
    (
        in_mode(substeps, Sensitivities::Transition),
        in_mode(substeps, Sensitivities::Columnwise),
        in_mode(substeps, Sensitivities::OneStep),
    )
}

/// Largest difference of the derivatives of `a` and `b`, relative to the largest derivative of
/// `b` of the same kind (accelerations, strokes).
fn derivative_gap(a: &Lin, b: &Lin) -> f64 {
    let big_a = b
        .d_accel
        .iter()
        .flatten()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let big_x = b
        .d_x1_end
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(big_a > 0.0 && big_x > 0.0);
    let mut worst = 0.0_f64;
    for j in 0..N {
        for k in 0..N {
            worst = worst.max((a.d_x1_end[j][k] - b.d_x1_end[j][k]).abs() / big_x);
            for f in 0..3 {
                worst = worst.max((a.d_accel[j][f][k] - b.d_accel[j][f][k]).abs() / big_a);
            }
        }
    }
    worst
}

#[test]
fn transition_path_equals_columnwise_sensitivities_to_rounding() {
    for substeps in [1, 5, 10] {
        let (fast, plain, _) = three(substeps);
        assert_eq!(fast.states, plain.states, "substeps {substeps}");
        assert_eq!(fast.accel, plain.accel, "substeps {substeps}");
        assert_eq!(fast.x1_end, plain.x1_end, "substeps {substeps}");
        let worst = derivative_gap(&fast, &plain);
        assert!(
            worst <= 1e-12,
            "substeps {substeps}: derivatives differ by {worst:e} of the largest"
        );
        // The fast path is taken at all (late periods), so the test checks something: the
        // derivatives are not bit-identical there.
        if substeps == 5 {
            assert!(fast.d_accel != plain.d_accel, "transition path not taken");
        }
    }
}

#[test]
fn one_step_sensitivities_keep_the_values_and_approximate_the_derivatives() {
    for substeps in [1, 5, 10] {
        let (_, plain, one) = three(substeps);
        assert_eq!(one.states, plain.states, "substeps {substeps}");
        assert_eq!(one.accel, plain.accel, "substeps {substeps}");
        let gap = derivative_gap(&one, &plain);
        if substeps == 1 {
            // One substep: the same RK4 tangent.
            assert!(gap <= 1e-12, "substeps 1: {gap:e}");
        } else {
            // An approximation: close, but not the exact derivative of the fine prediction.
            eprintln!("one-step sensitivities, substeps {substeps}: gap {gap:e}");
            assert!(gap > 1e-9 && gap <= 0.5, "substeps {substeps}: {gap:e}");
        }
    }
}

/// The prediction of the isolated cabinet in strong motion ([`moving_state`]) along a varied
/// plan under a varied ground, at `substeps`, with the sensitivities in `mode`.
fn in_mode(substeps: usize, mode: Sensitivities) -> Lin {
    let p = plant();
    let lin_part = LinearPart::of(&p);
    let z = moving_state();
    let u: [f64; N] = core::array::from_fn(|j| (0.8 + j as f64 * 0.61) % 6.0);
    let ag = |j: usize, s: usize| {
        let a = 2.0 * ((j * substeps + s) as f64 * 0.05).sin();
        [a, a + 0.1, a + 0.2]
    };
    let mut out = Linearisation::default();
    forward(
        &p, &lin_part, &z, &u, 5e-3, substeps, ag, true, None, None, mode, &mut out,
    );
    out
}

#[test]
fn one_step_transition_path_equals_its_columnwise_form_to_rounding() {
    for substeps in [5, 10] {
        let fast = in_mode(substeps, Sensitivities::OneStep);
        let plain = in_mode(substeps, Sensitivities::OneStepColumnwise);
        assert_eq!(fast.states, plain.states, "substeps {substeps}");
        assert_eq!(fast.accel, plain.accel, "substeps {substeps}");
        let worst = derivative_gap(&fast, &plain);
        assert!(
            worst <= 1e-12,
            "substeps {substeps}: derivatives differ by {worst:e} of the largest"
        );
        // Periods 9–19 take the transition path: not bit-identical there.
        assert!(fast.d_accel != plain.d_accel, "transition path not taken");
    }
}
