//! Fixed-size MLP inference: against a hand computation, f32 against f64, bad parameters.

use mre_control::nn::{Mlp, MlpParams, NnError, NnInverse};

fn tiny() -> MlpParams<2, 2> {
    MlpParams {
        w1: [[0.5, -1.0], [2.0, 0.25]],
        b1: [0.1, -0.3],
        w2: [1.5, -0.7],
        b2: 0.2,
        input_min: [0.0, -2.0],
        input_max: [4.0, 2.0],
        output_min: 1.0,
        output_max: 3.0,
    }
}

#[test]
fn predicts_what_a_hand_computation_gives() {
    let net = Mlp::<f64, 2, 2>::new(&tiny()).unwrap();
    let x = [3.0, 1.0];
    // Normalised inputs: 2·3/4 − 1 = 0.5 and 2·3/4 − 1 = 0.5.
    let xn = [0.5, 0.5];
    assert_eq!(net.normalise(&x), xn);
    let h0 = (0.1 + 0.5 * 0.5 - 1.0 * 0.5f64).tanh();
    let h1 = (-0.3 + 2.0 * 0.5 + 0.25 * 0.5f64).tanh();
    let yn = 0.2 + 1.5 * h0 - 0.7 * h1;
    let y = (yn + 1.0) * 1.0 + 1.0;
    assert!(
        (net.predict_exact(&x) - y).abs() < 1e-15,
        "{} vs {y}",
        net.predict_exact(&x)
    );
    assert!((net.forward_normalised_exact(&xn) - yn).abs() < 1e-15);
    // The fast tanh: within Σ|w2| · ε_tanh · (output half span) = 2.2 · 3e-7 · 1.
    let bound = 2.2 * mre_control::nn::TANH_MAX_ERROR_F64;
    assert!(
        (net.predict(&x) - y).abs() <= bound,
        "{}",
        net.predict(&x) - y
    );
    assert!((net.forward_normalised(&xn) - yn).abs() <= bound);
}

#[test]
fn f32_and_f64_agree_on_the_shipped_network() {
    let n64 = NnInverse::<f64>::default_network();
    let n32 = NnInverse::<f32>::default_network();
    let (lo, hi) = n64.training_range();
    let mut worst = 0.0f64;
    let steps = 12;
    for a in 0..=steps {
        for b in 0..=steps {
            for c in 0..=steps {
                for d in 0..=steps {
                    let t = |k: usize, i: usize| lo[i] + (hi[i] - lo[i]) * k as f64 / steps as f64;
                    let x = [t(a, 0), t(b, 1), t(c, 2), t(d, 3)];
                    let y64 = n64.network().predict(&x);
                    let y32 = n32.network().predict(&x.map(|v| v as f32));
                    worst = worst.max((y64 - y32 as f64).abs());
                }
            }
        }
    }
    // f32 carries ~7 significant digits through 50 tanh units, amplified by the output
    // weights: allow 1e-6 of Σ|w2|·(output half span) (2.8e-4 A for the shipped network).
    use mre_control::nn::default_weights::PARAMS;
    let half_span = 0.5 * (PARAMS.output_max - PARAMS.output_min);
    let bound = 1e-6 * PARAMS.w2.iter().map(|w| w.abs()).sum::<f64>() * half_span;
    assert!(
        worst < bound,
        "largest f32/f64 difference {worst} A (bound {bound} A)"
    );
    assert!(worst > 0.0, "f32 must not secretly be f64");
}

#[test]
fn rejects_non_finite_and_empty_ranges() {
    let mut p = tiny();
    p.w1[1][0] = f64::NAN;
    assert_eq!(
        Mlp::<f64, 2, 2>::new(&p).unwrap_err(),
        NnError::NotFinite {
            what: "w1",
            index: 1,
            sub: Some(0)
        }
    );
    let mut p = tiny();
    p.input_max[1] = p.input_min[1];
    let e = Mlp::<f64, 2, 2>::new(&p).unwrap_err();
    assert!(e.to_string().contains("input 1"), "{e}");
    let mut p = tiny();
    p.b2 = f64::INFINITY;
    assert!(Mlp::<f32, 2, 2>::new(&p).is_err());
    // Finite in f64 but not in f32.
    let mut p = tiny();
    p.w2[0] = 1e300;
    assert!(Mlp::<f64, 2, 2>::new(&p).is_ok());
    assert!(Mlp::<f32, 2, 2>::new(&p).is_err());
}
