//! The network inverse allocates nothing per step: a counting global allocator.
//!
//! Allocations are counted per thread (`alloc_support`).

mod alloc_support;

use mre_control::nn::NnInverse;
use mre_control::InverseModel;

fn run<T: mre_model::Real>(nn: &mut NnInverse<T>) -> T {
    let mut sum = T::zero();
    for k in 0..10_000 {
        let t = mre_model::c::<T>(k as f64 * 5e-3);
        let x = mre_model::c::<T>(3e-3) * (t * mre_model::c(12.0)).sin();
        let v = mre_model::c::<T>(0.036) * (t * mre_model::c(12.0)).cos();
        let f = mre_model::c::<T>(150.0) * (t * mre_model::c(7.0)).sin();
        sum += nn.current(x, v, f).current;
    }
    sum
}

#[test]
fn ten_thousand_steps_allocate_nothing() {
    let mut n64 = NnInverse::<f64>::default_network();
    let mut n32 = NnInverse::<f32>::default_network();
    alloc_support::assert_counter_works();
    let ((s64, s32), n) = alloc_support::count(|| (run(&mut n64), run(&mut n32)));
    assert_eq!(n, 0, "allocations during 2 × 10,000 steps");
    assert!(s64.is_finite() && s32.is_finite() && s64 > 0.0);
    assert_eq!(n64.stats().steps, 10_000);
}
