//! Closed-loop runs: the sliding-mode law with an ideal actuator, and every baseline on the
//! real isolator plant (current actuation) under a synthetic ground motion.

use mre_control::baselines::{
    build, BaselineConfig, PassiveSettings, SlidingModeLaw, SlidingModeSettings, NAMES,
};
use mre_control::{Controller, Measurement};
use mre_model::{Actuation, IsolatedPlant, Isolator, Plant, ShearBuilding, State};

const DT: f64 = 1e-3;
const TS_STEPS: usize = 5;

/// A decaying multi-sine ground acceleration (m/s²) scaled to a 3 m/s² peak: five tones
/// between 1.1 and 7.9 Hz under a `t·e^{1−t/τ}/τ` envelope (τ = 2 s).
struct Ground {
    scale: f64,
}

impl Ground {
    const TONES: [(f64, f64, f64); 5] = [
        (1.1, 1.0, 0.0),
        (2.3, 0.8, 1.0),
        (3.7, 0.7, 2.0),
        (5.3, 0.5, 0.5),
        (7.9, 0.3, 1.5),
    ];
    fn raw(t: f64) -> f64 {
        let tau = 2.0;
        let env = t / tau * (1.0 - t / tau).exp();
        env * Self::TONES
            .iter()
            .map(|&(f, a, ph)| a * (2.0 * std::f64::consts::PI * f * t + ph).sin())
            .sum::<f64>()
    }
    fn new(peak: f64, duration: f64) -> Self {
        let n = (duration / 1e-4) as usize;
        let m = (0..=n)
            .map(|k| Self::raw(k as f64 * 1e-4).abs())
            .fold(0.0, f64::max);
        Self { scale: peak / m }
    }
    fn at(&self, t: f64) -> f64 {
        self.scale * Self::raw(t)
    }
}

fn plant() -> IsolatedPlant<f64, 3> {
    IsolatedPlant::new(ShearBuilding::cabinet(), Isolator::default()).unwrap()
}

#[test]
fn sliding_mode_reaches_the_boundary_layer_with_an_ideal_actuator() {
    let p = plant();
    let set = SlidingModeSettings {
        force_limit_n: 1e6,
        ..Default::default()
    };
    let law = SlidingModeLaw::new(p.building, &set).unwrap();
    let ground = |t: f64| 2.0 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
    let mut s = State::<f64, 3>::rest();
    s.x = [3e-3, 3.1e-3, 3.2e-3].into();
    s.v = [0.3, 0.28, 0.31].into();
    let s0 = law.sliding_variable(&s);
    let reach = (s0.abs() - set.boundary_m_s) / set.eta_m_s2;
    let (mut t, mut u) = (0.0, 0.0);
    let mut worst_after = 0.0_f64;
    let mut hit = None;
    for n in 0..(2.0 / DT) as usize {
        if n % TS_STEPS == 0 {
            u = law.force(&s, ground(t));
            let sv = law.sliding_variable(&s).abs();
            if hit.is_none() && sv <= set.boundary_m_s {
                hit = Some(t);
            }
            if t > reach + 0.2 {
                worst_after = worst_after.max(sv);
            }
        }
        let ag = [t, t + DT / 2.0, t + DT].map(ground);
        s = p.rk4_step(&s, DT, ag, Actuation::Force(u));
        t += DT;
    }
    // |s| falls at about η outside the layer (the force is held over Ts, so allow 20 %).
    let hit = hit.expect("never reached the boundary layer");
    eprintln!(
        "s0 {s0}, predicted reach {reach:.3} s, reached at {hit:.3} s, |s| after {worst_after:.4}"
    );
    assert!(
        hit <= 1.2 * reach + 0.01 && hit >= 0.8 * reach - 0.01,
        "reached at {hit} s, predicted {reach} s"
    );
    assert!(
        worst_after <= set.boundary_m_s,
        "|s| {worst_after} left the boundary layer {}",
        set.boundary_m_s
    );
    // On the surface the deflection decays at rate λ: after 2 s it is small.
    assert!(s.x[0].abs() < 1e-4, "x1 = {}", s.x[0]);
}

/// What one closed-loop run gave.
struct Run {
    name: String,
    peak_stroke: f64,
    peak_accel: f64,
    rms_accel: f64,
    rms_current: f64,
    diverged_at: Option<f64>,
}

fn run(ctl: &mut dyn Controller<f64, 3>, name: &str, seconds: f64, peak_ag: f64) -> Run {
    let p = plant();
    let g = Ground::new(peak_ag, seconds);
    let mut s = State::<f64, 3>::rest();
    let (mut t, mut i) = (0.0, 0.0);
    let (mut peak_stroke, mut peak_accel, mut sum_i2, mut ticks) = (0.0_f64, 0.0_f64, 0.0, 0);
    let mut diverged_at = None;
    let (mut sum_a2, mut steps) = (0.0, 0);
    for n in 0..(seconds / DT).round() as usize {
        if n % TS_STEPS == 0 {
            let cmd = ctl.step(&Measurement {
                t,
                state: s,
                ag: g.at(t),
            });
            let is = p.isolator.safe_current(s.x[0]);
            assert!(
                cmd.current.is_finite() && cmd.current >= 0.0 && cmd.current <= is + 1e-12,
                "{name} t={t}: current {} outside [0, {is}]",
                cmd.current
            );
            assert!(!cmd.diag.input_not_finite, "{name}: finite input flagged");
            i = cmd.current;
            sum_i2 += i * i;
            ticks += 1;
        }
        let ag = [t, t + DT / 2.0, t + DT].map(|tt| g.at(tt));
        s = p.rk4_step(&s, DT, ag, Actuation::Current(i));
        t += DT;
        if !s.is_finite() || s.x[0].abs() > 0.05 {
            diverged_at = Some(t);
            break;
        }
        peak_stroke = peak_stroke.max(s.x[0].abs());
        let a = p.absolute_accel(&s, ag[2], Actuation::Current(i));
        peak_accel = a.iter().fold(peak_accel, |m, v| m.max(v.abs()));
        sum_a2 += a[2] * a[2];
        steps += 1;
    }
    Run {
        name: name.to_string(),
        peak_stroke,
        peak_accel,
        rms_accel: (sum_a2 / steps.max(1) as f64).sqrt(),
        rms_current: (sum_i2 / ticks.max(1) as f64).sqrt(),
        diverged_at,
    }
}

fn run_all(peak_ag: f64) -> Vec<Run> {
    let p = plant();
    let mut cfg = BaselineConfig::<f64>::default();
    let mut runs = Vec::new();
    for name in NAMES {
        let mut c = build::<f64, 3, 6>(name, p.isolator, p.btu, p.building, 5e-3, &cfg).unwrap();
        runs.push(run(&mut c, name, 10.0, peak_ag));
    }
    cfg.passive = PassiveSettings { current_a: 3.0 };
    let mut c = build::<f64, 3, 6>("passive", p.isolator, p.btu, p.building, 5e-3, &cfg).unwrap();
    runs.push(run(&mut c, "passive 3 A", 10.0, peak_ag));
    eprintln!("ground peak {peak_ag} m/s²");
    eprintln!(
        "controller         peak stroke (mm)  peak |a| (m/s²)  rms a3 (m/s²)  rms I (A)  diverged at (s)"
    );
    for r in &runs {
        eprintln!(
            "{:<18} {:>16.3} {:>16.3} {:>14.3} {:>10.3}  {}",
            r.name,
            r.peak_stroke * 1e3,
            r.peak_accel,
            r.rms_accel,
            r.rms_current,
            r.diverged_at.map_or("-".to_string(), |t| format!("{t:.3}"))
        );
    }
    for r in &runs {
        assert!(r.peak_stroke > 1e-5, "{}: nothing moved", r.name);
    }
    runs
}

#[test]
fn every_baseline_runs_closed_loop_on_the_isolator() {
    // At 3 m/s² the passive isolator is stable whatever the excitation, and with the default
    // settings so are all laws but on-off, which is allowed to diverge (it pumps energy in
    // beyond the envelope, see `on_off_pumps_energy_beyond_the_envelope`).
    for r in run_all(3.0) {
        if r.name != "on-off" {
            assert!(r.diverged_at.is_none(), "{} diverged", r.name);
        }
    }
    // At 1 m/s² the strokes stay near the envelope and nothing diverges.
    for r in run_all(1.0) {
        assert!(r.diverged_at.is_none(), "{} diverged at 1 m/s²", r.name);
    }
}

/// Work (J) the MRE mounts absorb over one cycle of a prescribed deflection
/// `x = A sin(2πft)` (every floor moving with floor 1) under a controller's current.
fn cycle_work(ctl: &mut dyn Controller<f64, 3>, amp: f64, freq: f64) -> f64 {
    let iso = Isolator::<f64>::default();
    let w = 2.0 * std::f64::consts::PI * freq;
    let n = 20_000;
    let h = 1.0 / (freq * n as f64);
    let mut work = 0.0;
    for k in 0..n {
        let t = (k as f64 + 0.5) * h;
        let (x, v) = (amp * (w * t).sin(), amp * w * (w * t).cos());
        let cmd = ctl.step(&Measurement {
            t,
            state: State {
                x: [x; 3].into(),
                v: [v; 3].into(),
            },
            ag: 0.0,
        });
        work += iso.force(x, v, cmd.current) * v * h;
    }
    work
}

#[test]
fn on_off_pumps_energy_beyond_the_envelope() {
    let p = plant();
    let cfg = BaselineConfig::<f64>::default();
    let mut on_off =
        build::<f64, 3, 6>("on-off", p.isolator, p.btu, p.building, 5e-3, &cfg).unwrap();
    let mut off = build::<f64, 3, 6>("passive", p.isolator, p.btu, p.building, 5e-3, &cfg).unwrap();
    for f in [1.0, 4.0] {
        // Small stroke: switching on the way out dissipates far more than the soft isolator.
        let (w_on, w_off) = (
            cycle_work(&mut on_off, 1e-3, f),
            cycle_work(&mut off, 1e-3, f),
        );
        assert!(
            w_off > 0.0 && w_on > 2.0 * w_off,
            "{f} Hz, 1 mm: {w_on} vs {w_off}"
        );
        // Beyond the envelope α(I) < α(0) outweighs k1·I (|x| > √(k1/(−α1 − α2·I)) ≈ 2.8 mm
        // at 6 A): "stiff" on the way out is softer, and the cycle feeds energy in.
        let w_on = cycle_work(&mut on_off, 8e-3, f);
        assert!(w_on < 0.0, "{f} Hz, 8 mm: on-off absorbs {w_on} J");
        assert!(cycle_work(&mut off, 8e-3, f) > 0.0);
    }
}
