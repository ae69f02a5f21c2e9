//! The cheaper linearisation of `nmpc` (issue 26, MCU cost): the forward pass that shares the
//! BTU's tanh and carries the earlier sensitivity columns of late periods through the period's
//! transition matrix gives the same prediction as the plain column-by-column forward
//! sensitivities ([`linearise_columnwise`]): the values bit for bit (the forward pass is the
//! same arithmetic), the derivatives to rounding, at a state of the strong motion.

#![allow(clippy::needless_range_loop)]

mod mpc_support;

use mpc_support::*;
use mre_control::nmpc::{linearise_columnwise, linearise_with, LinearPart, Linearisation};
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

fn both(substeps: usize) -> (Linearisation<f64, 3, N>, Linearisation<f64, 3, N>) {
    let p = plant();
    let lin_part = LinearPart::of(&p);
    let z = moving_state();
    let u: [f64; N] = core::array::from_fn(|j| (0.8 + j as f64 * 0.61) % 6.0);
    let ag = |j: usize, s: usize| {
        let a = 2.0 * ((j * substeps + s) as f64 * 0.05).sin();
        [a, a + 0.1, a + 0.2]
    };
    let ts = 5e-3;
    let mut fast = Linearisation::default();
    let mut plain = Linearisation::default();
    linearise_with(
        &p, &lin_part, &z, &u, ts, substeps, ag, true, None, None, &mut fast,
    );
    linearise_columnwise(
        &p, &lin_part, &z, &u, ts, substeps, ag, true, None, None, &mut plain,
    );
    (fast, plain)
}

#[test]
fn transition_path_equals_columnwise_sensitivities_to_rounding() {
    for substeps in [1, 5, 10] {
        let (fast, plain) = both(substeps);
        assert_eq!(fast.states, plain.states, "substeps {substeps}");
        assert_eq!(fast.accel, plain.accel, "substeps {substeps}");
        assert_eq!(fast.x1_end, plain.x1_end, "substeps {substeps}");
        // Largest derivative of each kind, for a relative measure.
        let big_a = plain
            .d_accel
            .iter()
            .flatten()
            .flatten()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let big_x = plain
            .d_x1_end
            .iter()
            .flatten()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(big_a > 0.0 && big_x > 0.0);
        let mut worst = 0.0_f64;
        for j in 0..N {
            for k in 0..N {
                worst = worst.max((fast.d_x1_end[j][k] - plain.d_x1_end[j][k]).abs() / big_x);
                for f in 0..3 {
                    worst =
                        worst.max((fast.d_accel[j][f][k] - plain.d_accel[j][f][k]).abs() / big_a);
                }
            }
        }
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
