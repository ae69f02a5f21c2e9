//! The network's rational `tanh` against libm's over the whole range of both float types, and
//! the batched inference against the single call.

use mre_control::nn::{FastTanh, NnInverse, TANH_MAX_ERROR_F32, TANH_MAX_ERROR_F64};

/// Every 2¹⁶-th f32 bit pattern (65,536 values spanning every exponent and sign), plus a
/// dense grid on [−10, 10] and the special values.
fn f32_inputs() -> impl Iterator<Item = f32> {
    let strided =
        (0..=u32::MAX / 65_536).map(|k| f32::from_bits(k.wrapping_mul(65_536) | (k & 0xffff)));
    let grid = (0..=2_000_000).map(|i| -10.0 + 1e-5 * i as f32);
    let special = [
        0.0,
        -0.0,
        f32::MIN_POSITIVE,
        -f32::MIN_POSITIVE,
        1e-30,
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        7.905_311,
        7.905_312,
        -7.905_311,
        9.0,
        -9.0,
    ];
    strided.chain(grid).chain(special)
}

#[test]
fn f32_error_is_within_the_stated_bound_over_the_whole_range() {
    let t = FastTanh::<f32>::new();
    let (mut worst, mut at, mut n) = (0.0f64, 0.0f32, 0u64);
    for x in f32_inputs().filter(|x| !x.is_nan()) {
        let exact = libm::tanh(f64::from(x));
        let e = (f64::from(t.eval(x)) - exact).abs();
        if e > worst {
            worst = e;
            at = x;
        }
        n += 1;
    }
    println!("f32: max |fast − tanh| = {worst:.3e} at x = {at} over {n} inputs");
    assert!(worst <= TANH_MAX_ERROR_F32, "f32 error {worst:e} at {at}");
    // The bound is tight (within 2×): the approximation is not secretly libm.
    assert!(
        worst > 0.5 * TANH_MAX_ERROR_F32,
        "bound {TANH_MAX_ERROR_F32:e} is loose: {worst:e}"
    );
}

#[test]
fn f64_error_is_within_the_stated_bound_over_the_whole_range() {
    let t = FastTanh::<f64>::new();
    let strided = (0..=u64::MAX / (1 << 44)).map(|k| f64::from_bits(k << 44 | (k & 0xfff)));
    let grid = (0..=2_000_000).map(|i| -10.0 + 1e-5 * i as f64);
    let special = [
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        f64::MAX,
        f64::MIN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let (mut worst, mut at) = (0.0f64, 0.0f64);
    for x in strided.chain(grid).chain(special).filter(|x| !x.is_nan()) {
        let e = (t.eval(x) - libm::tanh(x)).abs();
        if e > worst {
            worst = e;
            at = x;
        }
    }
    println!("f64: max |fast − tanh| = {worst:.3e} at x = {at}");
    assert!(worst <= TANH_MAX_ERROR_F64, "f64 error {worst:e} at {at}");
    assert!(
        worst > 0.5 * TANH_MAX_ERROR_F64,
        "bound {TANH_MAX_ERROR_F64:e} is loose: {worst:e}"
    );
}

#[test]
fn odd_saturating_and_nan_preserving() {
    let t = FastTanh::<f64>::new();
    for x in [0.1, 0.5, 1.0, 3.0, 7.0, 20.0] {
        assert_eq!(t.eval(-x), -t.eval(x));
    }
    assert_eq!(t.eval(0.0), 0.0);
    assert!((t.eval(f64::INFINITY) - 1.0).abs() < TANH_MAX_ERROR_F64);
    assert!(t.eval(f64::NAN).is_nan());
    assert!(FastTanh::<f32>::new().eval(f32::NAN).is_nan());
}

/// Inputs spread over the shipped network's training range (deterministic).
fn inputs(n: usize) -> Vec<[f64; 4]> {
    let nn = NnInverse::<f64>::default_network();
    let (lo, hi) = nn.training_range();
    (0..n)
        .map(|k| {
            core::array::from_fn(|i| {
                let f = ((k * (7 + 3 * i) + i * 13) % 97) as f64 / 96.0;
                lo[i] + f * (hi[i] - lo[i])
            })
        })
        .collect()
}

#[test]
fn network_with_the_fast_tanh_stays_close_to_libm() {
    // Output error ≤ Σ|w2|·ε_tanh·(output half span), from the shipped weights themselves.
    use mre_control::nn::default_weights::PARAMS;
    let half_span = 0.5 * (PARAMS.output_max - PARAMS.output_min);
    let bound = PARAMS.w2.iter().map(|w| w.abs()).sum::<f64>() * TANH_MAX_ERROR_F64 * half_span;
    let nn = NnInverse::<f64>::default_network();
    let net = nn.network();
    let worst = inputs(5_000)
        .iter()
        .map(|x| (net.predict(x) - net.predict_exact(x)).abs())
        .fold(0.0, f64::max);
    println!("network: max |fast − libm| = {worst:.3e} A (bound {bound:.3e} A)");
    assert!(worst <= bound, "{worst} A > {bound} A");
    assert!(worst < 1e-4, "{worst} A");
    assert!(worst > 0.0);
}

#[test]
fn batch_equals_single_calls_bit_for_bit() {
    let xs = inputs(1_003); // not a multiple of the block
    let n64 = NnInverse::<f64>::default_network();
    let mut out = vec![0.0; xs.len()];
    n64.network().predict_batch(&xs, &mut out);
    for (x, y) in xs.iter().zip(&out) {
        assert_eq!(y.to_bits(), n64.network().predict(x).to_bits());
    }
    let n32 = NnInverse::<f32>::default_network();
    let xs32: Vec<[f32; 4]> = xs.iter().map(|x| x.map(|v| v as f32)).collect();
    let mut out32 = vec![0.0f32; xs32.len()];
    n32.network().predict_batch(&xs32, &mut out32);
    for (x, y) in xs32.iter().zip(&out32) {
        assert_eq!(y.to_bits(), n32.network().predict(x).to_bits());
    }
    // A shorter output slice bounds the work.
    let mut short = vec![0.0; 5];
    n64.network().predict_batch(&xs, &mut short);
    assert_eq!(short[4], out[4]);
}
