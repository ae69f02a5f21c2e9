//! The generator: draws every test's deflection and current from the settings and the seed,
//! applies the validity cap and the safety clamp, adds the force noise, and lays out the
//! inverse-model rows by role.

use mre_model::{Isolator, IsolatorLimits, IsolatorParams};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

/// The limits of a bench test: the device at its own parameters, so the deflection caps follow
/// the nominal clamp (`clamp_uncertainty = 0`). The parameter box of the control-side clamp
/// (issue 25) is a margin for a controller that does not know the device, not part of a test
/// bench; keeping the bench nominal also keeps the shipped campaigns and network reproducible.
pub fn bench_limits() -> IsolatorLimits<f64> {
    IsolatorLimits {
        clamp_uncertainty: 0.0,
        ..IsolatorLimits::default()
    }
}

/// Largest peak deflection (m, at most `cap`) at which `current` (A) stays within the safety
/// clamp, found by bisection on [`Isolator::safe_current`].
fn deflection_cap(iso: &Isolator<f64>, current: f64, cap: f64) -> f64 {
    if iso.safe_current(cap) >= current {
        return cap;
    }
    let (mut lo, mut hi) = (0.0, cap);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if iso.safe_current(mid) >= current {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Standard normal deviate (Box–Muller; the second deviate is discarded for simplicity).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn log_uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    (lo.ln() + (hi.ln() - lo.ln()) * rng.random::<f64>()).exp()
}

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// Sample counts per test: training, validation and test tests share `train_rows`,
/// `validation_rows` and `test_rows`, each as evenly as possible; one extra sample gives
/// `x(t − Ts)`. Roles from [`held_out_roles`].
fn roles_and_rows(s: &CampaignSettings) -> Vec<(Role, usize)> {
    let n_val = s.validation_tests();
    let n_test = s.test_tests();
    let roles = held_out_roles(s.tests, n_val, n_test);
    let n_train = s.tests - n_val - n_test;
    let share = |total: usize, n: usize, j: usize| total / n + usize::from(j < total % n);
    let (mut jt, mut jv, mut je) = (0, 0, 0);
    roles
        .into_iter()
        .map(|r| {
            let rows = match r {
                Role::Train => {
                    jt += 1;
                    share(s.train_rows, n_train, jt - 1)
                }
                Role::Validation => {
                    jv += 1;
                    share(s.validation_rows, n_val, jv - 1)
                }
                Role::Test => {
                    je += 1;
                    share(s.test_rows, n_test, je - 1)
                }
            };
            (r, rows)
        })
        .collect()
}

/// The deflection and current types of a test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Harmonic,
    Multisine,
    Broadband,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drive {
    Constant,
    Slow,
    Steps,
    Sweep,
}

/// The type of test `id`: the article's cycle of four, or the wide cycle of seven (a length
/// prime to the spacing of the held-out tests, so validation and test sets see every type).
fn test_type(mix: TestMix, id: usize) -> (Kind, Drive) {
    use Drive::*;
    use Kind::*;
    if id == 0 {
        return (Harmonic, Constant);
    }
    match mix {
        TestMix::Article => match id % 4 {
            0 => (Harmonic, Constant),
            1 => (Multisine, Constant),
            2 => (Harmonic, Slow),
            _ => (Multisine, Slow),
        },
        TestMix::Wide => match id % 7 {
            0 => (Harmonic, Constant),
            1 => (Multisine, Constant),
            2 => (Harmonic, Slow),
            3 => (Broadband, Steps),
            4 => (Broadband, Constant),
            5 => (Multisine, Steps),
            _ => (Broadband, Sweep),
        },
    }
}

/// Deflection and velocity of a sum of sines at `t`.
fn shape(sines: &[Sine], t: f64) -> (f64, f64) {
    sines.iter().fold((0.0, 0.0), |(x, v), q| {
        let w = std::f64::consts::TAU * q.frequency_hz;
        let ph = w * t + q.phase_rad;
        (
            x + q.amplitude_m * ph.sin(),
            v + q.amplitude_m * w * ph.cos(),
        )
    })
}

/// Generates the campaign for `params` and `seed` (deterministic: ChaCha8).
///
/// Test types cycle as in [`TestMix`]; constant currents cycle through the grid 0, step, …,
/// max. A constant or slow current caps the test's deflection so that its highest current is
/// safe; a stepped or swept current is clamped sample by sample to `I_safe(x(t))`.
pub fn generate(
    settings: &CampaignSettings,
    params: &IsolatorParams<f64>,
    seed: u64,
) -> Result<Campaign, CampaignError> {
    settings.validate()?;
    let iso = Isolator::new(*params, bench_limits()).map_err(CampaignError::Params)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let s = settings;
    let tau = std::f64::consts::TAU;
    let grid: Vec<f64> = {
        let n = (s.current_max_a / s.current_step_a + 1e-9).floor() as usize;
        (0..=n)
            .map(|k| (k as f64 * s.current_step_a).min(s.current_max_a))
            .collect()
    };
    let layout = roles_and_rows(s);
    let mut specs = Vec::with_capacity(s.tests);
    let mut tests = Vec::with_capacity(s.tests);
    let mut n_constant = 0usize;
    for (id, &(role, rows)) in layout.iter().enumerate() {
        let samples = rows + 1;
        let duration = rows as f64 * s.ts_s;
        let (kind, drive) = test_type(s.mix, id);
        let current = match drive {
            _ if id == 0 => CurrentProfile::Constant { current_a: 0.0 },
            Drive::Constant => {
                n_constant += 1;
                CurrentProfile::Constant {
                    current_a: grid[n_constant % grid.len()],
                }
            }
            Drive::Slow => {
                let a = uniform(&mut rng, [0.0, s.current_max_a]);
                let b = uniform(&mut rng, [0.0, s.current_max_a]);
                CurrentProfile::Slow {
                    low_a: a.min(b),
                    high_a: a.max(b),
                    frequency_hz: log_uniform(&mut rng, s.slow_current_hz),
                    phase_rad: uniform(&mut rng, [0.0, tau]),
                }
            }
            Drive::Steps => {
                let (mut start_s, mut levels_a) = (Vec::new(), Vec::new());
                let mut t = 0.0;
                while t <= duration && start_s.len() < samples {
                    start_s.push(t);
                    levels_a.push(uniform(&mut rng, [0.0, s.current_max_a]));
                    t += uniform(&mut rng, s.step_hold_s);
                }
                CurrentProfile::Steps { start_s, levels_a }
            }
            Drive::Sweep => CurrentProfile::Sweep {
                low_a: 0.0,
                high_a: s.current_max_a,
                frequency_hz: log_uniform(&mut rng, s.slow_current_hz),
                phase: uniform(&mut rng, [0.0, 1.0]),
            },
        };
        let target = if id == 0 {
            2e-3
        } else if s.amplitude_log_uniform && s.mix == TestMix::Wide {
            log_uniform(&mut rng, s.amplitude_m)
        } else {
            uniform(&mut rng, s.amplitude_m)
        };
        let peak_target = if current.clamped_per_sample() {
            target
        } else {
            deflection_cap(&iso, current.max(), target)
        };
        let mut sines: Vec<Sine> = if id == 0 {
            vec![Sine {
                frequency_hz: 4.0,
                amplitude_m: 1.0,
                phase_rad: 0.0,
            }]
        } else if kind == Kind::Broadband {
            // Log-spaced frequencies, amplitudes ∝ 1/f (flat velocity spectrum), random phases.
            let m = s.broadband_components;
            let [f0, f1] = s.frequency_hz;
            (0..m)
                .map(|k| {
                    let f = f0 * (f1 / f0).powf(k as f64 / (m - 1) as f64);
                    Sine {
                        frequency_hz: f,
                        amplitude_m: 1.0 / f,
                        phase_rad: uniform(&mut rng, [0.0, tau]),
                    }
                })
                .collect()
        } else {
            let n = if kind == Kind::Multisine {
                s.multisine_components
            } else {
                1
            };
            (0..n)
                .map(|_| Sine {
                    frequency_hz: log_uniform(&mut rng, s.frequency_hz),
                    amplitude_m: uniform(&mut rng, [0.3, 1.0]),
                    phase_rad: if n == 1 {
                        0.0
                    } else {
                        uniform(&mut rng, [0.0, tau])
                    },
                })
                .collect()
        };
        let time: Vec<f64> = (0..samples).map(|k| k as f64 * s.ts_s).collect();
        // Scale so the sampled peak |x| equals the target (for a harmonic test: the amplitude).
        let raw_peak = if sines.len() == 1 {
            sines[0].amplitude_m
        } else {
            time.iter()
                .map(|&t| shape(&sines, t).0.abs())
                .fold(0.0, f64::max)
        };
        let mut scale = peak_target / raw_peak;
        let mut peak = peak_target;
        if let Some(v_max) = s.velocity_max_mps {
            // Then scale down, if need be, so the sampled peak |v| stays within v_max.
            let v_peak = scale
                * if sines.len() == 1 {
                    sines[0].amplitude_m * tau * sines[0].frequency_hz
                } else {
                    time.iter()
                        .map(|&t| shape(&sines, t).1.abs())
                        .fold(0.0, f64::max)
                };
            if v_peak > v_max {
                scale *= v_max / v_peak;
                peak *= v_max / v_peak;
            }
        }
        for q in &mut sines {
            q.amplitude_m *= scale;
        }
        let (mut x, mut v, mut cur, mut f) = (
            Vec::with_capacity(samples),
            Vec::with_capacity(samples),
            Vec::with_capacity(samples),
            Vec::with_capacity(samples),
        );
        let clamp = current.clamped_per_sample();
        for &t in &time {
            let (xi, vi) = shape(&sines, t);
            let mut ii = current.at(t);
            if clamp {
                ii = ii.min(iso.safe_current(xi));
            }
            x.push(xi);
            v.push(vi);
            cur.push(ii);
            f.push(params.force(xi, vi, ii));
        }
        let force_amplitude_n = f.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
        let noise_std_n = s.noise * force_amplitude_n;
        if noise_std_n > 0.0 {
            for y in &mut f {
                *y += noise_std_n * gaussian(&mut rng);
            }
        }
        specs.push(TestSpec {
            id,
            kind: match kind {
                _ if sines.len() == 1 => "harmonic",
                Kind::Broadband => "broadband",
                _ => "multisine",
            }
            .to_string(),
            sines,
            peak_deflection_m: peak,
            current,
            samples,
            force_amplitude_n,
            noise_std_n,
            role,
        });
        tests.push(BenchTest {
            id: id.to_string(),
            time_s: time,
            displacement_m: x,
            velocity_mps: Some(v),
            current_a: cur,
            force_n: f,
        });
    }
    let total = s.train_rows + s.validation_rows + s.test_rows;
    let mut inverse = Vec::with_capacity(total);
    let mut inverse_test_ids = Vec::with_capacity(total);
    for want in [Role::Train, Role::Validation, Role::Test] {
        for (spec, test) in specs.iter().zip(&tests) {
            if spec.role != want {
                continue;
            }
            let v = test.velocity_mps.as_deref().unwrap_or(&[]);
            let x = &test.displacement_m;
            for ((xw, &vk), (&fk, &ik)) in x
                .windows(2)
                .zip(v.iter().skip(1))
                .zip(test.force_n.iter().zip(&test.current_a).skip(1))
            {
                inverse.push(InverseSample {
                    x_m: xw[1],
                    x_prev_m: xw[0],
                    v_mps: vk,
                    force_n: fk,
                    current_a: ik,
                });
                inverse_test_ids.push(spec.id);
            }
        }
    }
    Ok(Campaign {
        seed,
        settings: settings.clone(),
        params: *params,
        specs,
        tests,
        inverse,
        inverse_test_ids,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cap_matches_safety_clamp_at_six_amps() {
        let iso = Isolator::new(IsolatorParams::default(), bench_limits()).unwrap();
        let x = deflection_cap(&iso, 6.0, 5e-3);
        assert!(x > 2.0e-3 && x < 3.05e-3, "{x}");
        assert!((iso.safe_current(x) - 6.0).abs() < 1e-6);
        assert_eq!(deflection_cap(&iso, 0.0, 5e-3), 5e-3);
    }

    #[test]
    fn layout_rows_add_up() {
        let s = CampaignSettings::default();
        let l = roles_and_rows(&s);
        let tr: usize = l.iter().filter(|r| r.0 == Role::Train).map(|r| r.1).sum();
        let va: usize = l
            .iter()
            .filter(|r| r.0 == Role::Validation)
            .map(|r| r.1)
            .sum();
        assert_eq!((tr, va), (66_060, 7_540));
        assert_eq!(l[0].0, Role::Train);
        assert_eq!(l.iter().filter(|r| r.0 == Role::Validation).count(), 10);
    }
}
