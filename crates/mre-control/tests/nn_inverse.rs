//! The network inverse: input guard, safety clamp, x(t − Ts) bookkeeping, bad input.

use mre_control::nn::{MlpParams, NnGuard, NnInverse};
use mre_control::InverseModel;
use mre_model::Isolator;

/// A network whose output is a known function: current = 3 + 3·tanh(2·xn_force)·…, built by
/// hand so the tests do not depend on the shipped weights.
fn hand_net() -> NnInverse<f64, 1> {
    let p = MlpParams::<4, 1> {
        // Only the force input matters: I = 3 + 3·tanh(xn_force) on an output span of 0–6 A.
        w1: [[0.0, 0.0, 0.0, 1.0]],
        b1: [0.0],
        w2: [1.0],
        b2: 0.0,
        input_min: [-5e-3, -5e-3, -0.3, -500.0],
        input_max: [5e-3, 5e-3, 0.3, 500.0],
        output_min: 0.0,
        output_max: 6.0,
    };
    NnInverse::new(
        &p,
        [-4e-3, -4e-3, -0.2, -400.0],
        [4e-3, 4e-3, 0.2, 400.0],
        Isolator::default(),
    )
    .unwrap()
}

#[test]
fn inputs_outside_the_training_range_are_clamped_counted_and_flagged() {
    let mut nn = hand_net().with_guard(NnGuard::Clamp);
    let inside = nn.current(1e-3, 0.05, 100.0);
    assert!(!inside.out_of_range);
    // A force beyond the training maximum gives the current of the maximum.
    let far = nn.current(1e-3, 0.05, 10_000.0);
    assert!(far.out_of_range);
    let at_max = nn.evaluate(1e-3, 1e-3, 0.05, 400.0);
    assert!(!at_max.out_of_range);
    assert_eq!(far.current, at_max.current);
    // Velocity and deflection are guarded too.
    assert!(nn.current(1e-3, -0.25, 0.0).out_of_range);
    assert!(nn.current(-4.5e-3, 0.0, 0.0).out_of_range);
    // The next step's x_prev (−4.5 mm) is out of range as well, though x is not.
    assert!(nn.current(0.0, 0.0, 0.0).out_of_range);
    assert!(!nn.current(0.0, 0.0, 0.0).out_of_range);
    let s = nn.stats();
    assert_eq!(s.steps, 6);
    assert_eq!(s.out_of_range, 4);
    assert_eq!(s.handed_off, 0);
    nn.reset_stats();
    assert_eq!(nn.stats().steps, 0);
}

#[test]
fn the_analytic_guard_hands_off_out_of_range_steps_and_counts_them() {
    let mut nn = hand_net();
    assert_eq!(nn.guard(), NnGuard::Analytic);
    let iso = Isolator::<f64>::default();
    // Inside the range the network answers.
    let inside = nn.current(1e-3, 0.05, 100.0);
    assert!(!inside.out_of_range && !inside.handed_off);
    assert_eq!(inside, nn.evaluate(1e-3, 1e-3, 0.05, 100.0));
    // Outside it the analytic inverse does, exactly (a stroke of 7 mm, beyond the 4 mm range).
    let (x, v, f) = (7e-3, 0.1, -50.0);
    let out = nn.current(x, v, f);
    assert!(out.out_of_range && out.handed_off);
    assert_eq!(out.current, iso.inverse(x, v, f));
    // And differs from what the clamped network would have given.
    let clamped = hand_net()
        .with_guard(NnGuard::Clamp)
        .evaluate(x, 1e-3, v, f);
    assert_ne!(clamped.current, out.current);
    // A velocity out of range hands off too; the next in-range step is the network's again
    // only once x(t − Ts) is back in range.
    assert!(nn.current(1e-3, 0.3, 10.0).handed_off);
    assert!(!nn.current(1e-3, 0.0, 10.0).handed_off);
    let s = nn.stats();
    assert_eq!((s.steps, s.out_of_range, s.handed_off), (4, 2, 2));
}

#[test]
fn keeps_the_previous_deflection_itself() {
    let mut nn = hand_net();
    let first = nn.current(2e-3, 0.1, 50.0);
    // First call: x(t − Ts) taken equal to x(t).
    assert_eq!(first, nn.evaluate(2e-3, 2e-3, 0.1, 50.0));
    let second = nn.current(2.5e-3, 0.1, 50.0);
    assert_eq!(second, nn.evaluate(2.5e-3, 2e-3, 0.1, 50.0));
    nn.reset();
    let after_reset = nn.current(1e-3, 0.1, 50.0);
    assert_eq!(after_reset, nn.evaluate(1e-3, 1e-3, 0.1, 50.0));
}

#[test]
fn the_current_stays_within_zero_and_the_safe_current() {
    let mut nn = hand_net();
    let iso = Isolator::<f64>::default();
    // At 3.5 mm the safe current is below 6 A; a large force asks for ~5.5 A.
    let x = 3.5e-3;
    let i_safe = iso.safe_current(x);
    assert!(i_safe < 5.0, "{i_safe}");
    let out = nn.current(x, 0.0, 390.0);
    assert!(out.clamped);
    assert_eq!(out.current, i_safe);
    // A small force asks for ~3 A, under the clamp.
    let out = nn.current(0.0, 0.0, 0.0);
    assert!(!out.clamped);
    assert!((out.current - 3.0).abs() < 1e-12);
    assert_eq!(nn.stats().clamped, 1);
    for k in 0..200 {
        let x = -4e-3 + 8e-3 * k as f64 / 199.0;
        let out = nn.current(x, 0.1, 400.0 * ((k as f64) * 0.37).sin());
        assert!(out.current >= 0.0 && out.current <= iso.safe_current(x));
    }
}

#[test]
fn non_finite_input_gives_zero_current_and_does_not_poison_the_next_step() {
    let mut nn = hand_net();
    nn.current(1e-3, 0.0, 0.0);
    let bad = nn.current(f64::NAN, 0.0, 0.0);
    assert_eq!(bad.current, 0.0);
    assert!(bad.out_of_range);
    assert!(nn.current(1e-3, f64::INFINITY, 0.0).out_of_range);
    // After a NaN deflection the next step starts afresh (x_prev = x).
    nn.current(f64::NAN, 0.0, 0.0);
    let next = nn.current(2e-3, 0.0, 10.0);
    assert_eq!(next, nn.evaluate(2e-3, 2e-3, 0.0, 10.0));
}

#[test]
fn the_shipped_network_inverts_the_isolator_roughly() {
    // The shipped network against the isolator model at points where the force depends
    // strongly on the current (large stroke, moderate current).
    let nn = NnInverse::<f64>::default_network();
    let iso = Isolator::<f64>::default();
    let mut worst_rel = 0.0f64;
    for &(x, v, i) in &[
        (3e-3, 0.05, 1.0),
        (-3e-3, -0.05, 2.0),
        (4e-3, 0.0, 0.5),
        (2.5e-3, 0.1, 3.0),
    ] {
        let f = iso.force(x, v, i);
        let xp = x - v * 5e-3;
        let out = nn.evaluate(x, xp, v, f);
        let f_nn = iso.force(x, v, out.current);
        worst_rel = worst_rel.max((f_nn - f).abs() / f.abs());
    }
    assert!(worst_rel < 0.1, "relative force error {worst_rel}");
}
