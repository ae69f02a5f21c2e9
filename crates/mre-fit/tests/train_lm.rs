//! The Levenberg–Marquardt trainer: Jacobian, normal equations, convergence, early stopping,
//! determinism.

use mre_fit::train::lm::{self, normal_equations, LmSettings, Samples, StopFlag, StopReason};
use mre_fit::train::net::{n_params, Network};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_net(inputs: usize, hidden: usize, seed: u64) -> Network {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Network::nguyen_widrow(inputs, hidden, &mut rng)
}

/// Samples of `f` at uniform random points of [−1, 1]^inputs, plus Gaussian-ish noise.
fn samples(inputs: usize, n: usize, seed: u64, noise: f64, f: impl Fn(&[f64]) -> f64) -> Samples {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut x = Vec::with_capacity(n * inputs);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let row: Vec<f64> = (0..inputs).map(|_| rng.random_range(-1.0..1.0)).collect();
        // Sum of 3 uniforms: zero mean, variance 1 (times noise²).
        let e: f64 = (0..3).map(|_| rng.random_range(-1.0..1.0)).sum();
        y.push(f(&row) + noise * e);
        x.extend(row);
    }
    Samples::new(inputs, x, y).unwrap()
}

#[test]
fn backprop_jacobian_matches_finite_differences() {
    let net = random_net(4, 7, 11);
    let p = net.len();
    assert_eq!(p, n_params(4, 7));
    let xn = [0.3, -0.7, 0.9, -0.1];
    let mut jac = vec![0.0; p];
    let y = net.output_and_jacobian(&xn, &mut jac);
    assert_eq!(y, net.output(&xn));
    for k in 0..p {
        let h = 1e-6;
        let mut plus = net.params.clone();
        plus[k] += h;
        let mut minus = net.params.clone();
        minus[k] -= h;
        let fd = (net.output_with(&plus, &xn) - net.output_with(&minus, &xn)) / (2.0 * h);
        assert!(
            (fd - jac[k]).abs() < 1e-8 * (1.0 + fd.abs()),
            "parameter {k}: backprop {} vs finite difference {fd}",
            jac[k]
        );
    }
}

#[test]
fn blocked_normal_equations_equal_the_dense_ones() {
    let net = random_net(3, 9, 5);
    // 1001 samples: blocks of 64 leave a ragged last block in every chunk.
    let data = samples(3, 1001, 2, 0.1, |x| (2.0 * x[0]).sin() * x[1] + x[2]);
    let p = net.len();
    let mut j = DMatrix::zeros(data.len(), p);
    let mut e = DVector::zeros(data.len());
    let mut row = vec![0.0; p];
    for s in 0..data.len() {
        let y = net.output_and_jacobian(data.row(s), &mut row);
        for k in 0..p {
            j[(s, k)] = row[k];
        }
        e[s] = data.y[s] - y;
    }
    let jtj_dense = j.transpose() * &j;
    let jte_dense = j.transpose() * &e;
    for threads in [1, 2, 3] {
        let (jtj, jte, sse) = normal_equations(&net, &data, threads, 64);
        let scale = jtj_dense.amax();
        assert!(
            (&jtj - &jtj_dense).amax() < 1e-12 * scale,
            "JᵀJ, {threads} threads"
        );
        assert!((&jte - &jte_dense).amax() < 1e-12 * jte_dense.amax());
        assert!((sse - e.norm_squared()).abs() < 1e-12 * sse);
        // Exactly symmetric.
        assert_eq!(jtj, jtj.transpose());
    }
}

#[test]
fn fits_a_smooth_function_to_low_error() {
    let f = |x: &[f64]| (std::f64::consts::PI * x[0]).sin() * 0.8;
    let train = samples(1, 400, 1, 0.0, f);
    let val = samples(1, 100, 2, 0.0, f);
    let s = LmSettings {
        hidden: 8,
        seed: 3,
        max_epochs: 300,
        ..LmSettings::default()
    };
    let r = lm::train(&train, Some(&val), &s, |_| {}).unwrap();
    // The function's variance is 0.32: an MSE of 1e-6 is a relative error of ~0.2 %.
    assert!(
        r.train_mse < 1e-6,
        "train MSE {} after {} epochs ({:?})",
        r.train_mse,
        r.epochs,
        r.stop
    );
    assert!(r.val_mse.unwrap() < 1e-6, "val MSE {:?}", r.val_mse);
}

#[test]
fn learns_a_teacher_network_of_the_same_architecture() {
    let teacher = random_net(4, 6, 99);
    let train = samples(4, 3000, 7, 0.0, |x| teacher.output(x));
    let val = samples(4, 500, 8, 0.0, |x| teacher.output(x));
    let var: f64 = {
        let m = val.y.iter().sum::<f64>() / val.len() as f64;
        val.y.iter().map(|y| (y - m) * (y - m)).sum::<f64>() / val.len() as f64
    };
    // Network training has local minima: every start must get close, and the best of four
    // must recover the teacher's function.
    let rel: Vec<f64> = (1..=4)
        .map(|seed| {
            let s = LmSettings {
                hidden: 6,
                seed,
                max_epochs: 400,
                // A convergence test: no early stopping on the noise-free validation set.
                max_fail: 1000,
                ..LmSettings::default()
            };
            let r = lm::train(&train, Some(&val), &s, |_| {}).unwrap();
            r.val_mse.unwrap() / var
        })
        .collect();
    assert!(
        rel.iter().all(|r| *r < 1e-3),
        "validation MSE / variance: {rel:?}"
    );
    let best = rel.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(best < 1e-8, "validation MSE / variance: {rel:?}");
}

#[test]
fn early_stopping_triggers_on_a_noisy_overfit_and_keeps_the_best_network() {
    // 25 noisy samples, 60 hidden units (241 parameters): the network can interpolate the noise.
    let f = |x: &[f64]| x[0] * x[0];
    let train = samples(1, 25, 3, 0.2, f);
    let val = samples(1, 400, 4, 0.2, f);
    let s = LmSettings {
        hidden: 60,
        seed: 2,
        max_epochs: 500,
        ..LmSettings::default()
    };
    let r = lm::train(&train, Some(&val), &s, |_| {}).unwrap();
    assert_eq!(r.stop, StopReason::ValidationStop, "epochs {}", r.epochs);
    assert_eq!(r.epochs, r.best_epoch + s.max_fail);
    let best_hist = r
        .history
        .iter()
        .map(|e| e.val_mse.unwrap())
        .fold(f64::INFINITY, f64::min);
    // The returned network is the best-validation one, not the last.
    assert_eq!(lm::mse(&r.network, &val), r.val_mse.unwrap());
    assert!(r.val_mse.unwrap() <= best_hist);
    let last = r.history.last().unwrap();
    assert!(last.val_mse.unwrap() > r.val_mse.unwrap());
    // The training error kept falling after the validation error stopped doing so.
    assert!(last.mse < r.history[r.best_epoch as usize - 1].mse);
}

#[test]
fn same_seed_gives_identical_weights_on_any_thread_count() {
    let f = |x: &[f64]| (x[0] * 3.0).tanh() + 0.5 * x[1] * x[2];
    let train = samples(3, 2000, 1, 0.05, f);
    let val = samples(3, 300, 2, 0.05, f);
    let run = |seed, threads| {
        let s = LmSettings {
            hidden: 10,
            seed,
            threads,
            max_epochs: 25,
            block: 100,
            ..LmSettings::default()
        };
        lm::train(&train, Some(&val), &s, |_| {}).unwrap()
    };
    let a = run(5, 2);
    let b = run(5, 2);
    let c = run(5, 1);
    let d = run(6, 2);
    let bits = |n: &Network| n.params.iter().map(|w| w.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.network), bits(&b.network));
    assert_eq!(bits(&a.network), bits(&c.network), "1 vs 2 threads");
    assert_eq!(a.history.len(), c.history.len());
    assert_ne!(bits(&a.network), bits(&d.network));
}

#[test]
fn rejects_bad_settings_and_data() {
    let data = samples(1, 10, 1, 0.0, |x| x[0]);
    let s = LmSettings {
        mu_dec: 2.0,
        ..LmSettings::default()
    };
    let e = lm::train(&data, None, &s, |_| {}).unwrap_err();
    assert!(e.to_string().contains("mu_dec"), "{e}");
    let e = Samples::new(2, vec![0.0, 1.0, f64::NAN, 2.0], vec![0.0, 1.0]).unwrap_err();
    assert!(e.to_string().contains("input 0 of sample 1"), "{e}");
    assert!(Samples::new(2, vec![0.0; 3], vec![0.0, 1.0]).is_err());
}

#[test]
fn a_raised_stop_flag_ends_the_training_after_the_epoch_in_progress() {
    let f = |x: &[f64]| x[0] * x[0];
    let train = samples(1, 200, 5, 0.0, f);
    let val = samples(1, 100, 6, 0.0, f);
    let stop = StopFlag::default();
    let s = LmSettings {
        hidden: 8,
        max_epochs: 500,
        min_grad: 0.0,
        stop: Some(stop.clone()),
        ..LmSettings::default()
    };
    // Raised from the epoch callback, as another thread would: the loop ends right after.
    let mut seen = 0;
    let r = lm::train(&train, Some(&val), &s, |_| {
        seen += 1;
        if seen == 3 {
            stop.raise();
        }
    })
    .unwrap();
    assert_eq!(r.stop, StopReason::Stopped);
    assert_eq!(r.epochs, 3);
    // Without the flag the same training goes on.
    let s2 = LmSettings { stop: None, ..s };
    let r2 = lm::train(&train, Some(&val), &s2, |_| {}).unwrap();
    assert!(r2.epochs > 3, "{}", r2.epochs);
}
