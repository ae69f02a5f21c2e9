//! Switching logic of each baseline law on hand-built states, safe commands on bad input,
//! settings validation and parsing.

use mre_control::baselines::{
    build, clipped_optimal, lqr_design, lyapunov, on_off, passive, BaselineConfig, BaselineError,
    ClippedOptimalSettings, ClippedVariant, LyapunovSettings, OnOffSettings, PassiveSettings,
    NAMES,
};
use mre_control::{Controller, Measurement};
use mre_model::{BaseCondition, Btu, Isolator, ShearBuilding, State};
use nalgebra::{SVector, Vector6};

type Parts = (Isolator<f64>, Btu<f64>, ShearBuilding<f64, 3>);

fn parts() -> Parts {
    let bld = ShearBuilding::<f64, 3>::cabinet();
    (
        Isolator::default(),
        Btu::for_mass(bld.total_mass()).unwrap(),
        bld,
    )
}

fn meas(x: [f64; 3], v: [f64; 3], ag: f64) -> Measurement<f64, 3> {
    Measurement {
        t: 0.0,
        state: State {
            x: SVector::from(x),
            v: SVector::from(v),
        },
        ag,
    }
}

/// A deterministic xorshift generator for sampling test states.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn state(&mut self, stroke: f64) -> Measurement<f64, 3> {
        let x1 = self.uniform(-stroke, stroke);
        let x = [
            x1,
            x1 + self.uniform(-3e-4, 3e-4),
            x1 + self.uniform(-6e-4, 6e-4),
        ];
        let v1 = self.uniform(-0.15, 0.15);
        let v = [
            v1,
            v1 + self.uniform(-0.02, 0.02),
            v1 + self.uniform(-0.04, 0.04),
        ];
        meas(x, v, self.uniform(-3.0, 3.0))
    }
}

#[test]
fn passive_is_constant_then_clamped() {
    let (iso, btu, bld) = parts();
    let mut c = passive(iso, btu, bld, 5e-3, &PassiveSettings { current_a: 5.0 }).unwrap();
    let cmd = c.step(&meas([1e-3; 3], [0.1; 3], 0.0));
    assert_eq!(cmd.current, 5.0);
    assert!(!cmd.diag.clamped);
    // At 4.5 mm the safe current is about 4.33 A.
    let x = 4.5e-3;
    assert!(iso.safe_current(x) < 5.0);
    let cmd = c.step(&meas([x; 3], [0.1; 3], 0.0));
    assert_eq!(cmd.current, iso.safe_current(x));
    assert!(cmd.diag.clamped);
    assert!(passive(iso, btu, bld, 5e-3, &PassiveSettings { current_a: 6.5 }).is_err());
    assert!(passive(iso, btu, bld, 5e-3, &PassiveSettings { current_a: -0.1 }).is_err());
}

#[test]
fn on_off_is_high_exactly_when_moving_away() {
    let (iso, btu, bld) = parts();
    let mut c = on_off(iso, btu, bld, 5e-3, &OnOffSettings::default()).unwrap();
    for &x in &[-2e-3, -1e-4, 0.0, 1e-4, 2e-3] {
        for &v in &[-0.1, -1e-6, 0.0, 1e-6, 0.1] {
            let cmd = c.step(&meas([x; 3], [v; 3], 0.0));
            // On when moving away, at the ceiling the (robust) safety clamp admits there.
            let expect = if x * v > 0.0 {
                iso.safe_current(x).min(6.0)
            } else {
                0.0
            };
            assert_eq!(cmd.current, expect, "x={x} v={v}");
        }
    }
    // Large stroke, moving away: the clamp binds.
    for &x in &[3.5e-3_f64, -4e-3, 6e-3] {
        let v = 0.1 * x.signum();
        let cmd = c.step(&meas([x; 3], [v; 3], 0.0));
        let is = iso.safe_current(x);
        assert!(is < 6.0);
        assert_eq!(cmd.current, is, "x={x}");
        assert!(cmd.diag.clamped);
    }
    let bad = OnOffSettings {
        i_high_a: 1.0,
        i_low_a: 2.0,
    };
    assert!(on_off(iso, btu, bld, 5e-3, &bad).is_err());
}

#[test]
fn lyapunov_choice_makes_vdot_most_negative() {
    let (iso, btu, bld) = parts();
    let c = lyapunov::<f64, 3, 6>(iso, btu, bld, 5e-3, &LyapunovSettings::default()).unwrap();
    let p = *c.p();
    assert!(c.residual() < 1e-10, "{}", c.residual());
    assert!(p.cholesky().is_some(), "P not positive definite");
    // V̇ = zᵀP ż with the true (nonlinear) dynamics ż = A z + b F(I) + e a_g.
    let ss = bld.state_space::<6>(BaseCondition::Isolated).unwrap();
    let vdot = |m: &Measurement<f64, 3>, i: f64| {
        let s = &m.state;
        let z = Vector6::from_iterator(s.x.iter().chain(s.v.iter()).copied());
        let f = iso.force(s.x[0], s.v[0], i) + btu.force(s.v[0]);
        let zd = ss.a * z + ss.b * f + ss.e * m.ag;
        z.dot(&(p * zd))
    };
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut c = c;
    let (mut on, mut off) = (0, 0);
    for _ in 0..2000 {
        let m = rng.state(6e-3);
        let cmd = c.step(&m);
        let x = m.state.x[0];
        let other = if cmd.current > 0.0 {
            on += 1;
            0.0
        } else {
            off += 1;
            iso.clamp_current(x, 6.0)
        };
        let (vc, vo) = (vdot(&m, cmd.current), vdot(&m, other));
        assert!(
            vc <= vo + 1e-12 * (vc.abs() + vo.abs()),
            "x={x}: chosen {} gives {vc}, other {other} gives {vo}",
            cmd.current
        );
        assert!(cmd.current == 0.0 || cmd.current == iso.clamp_current(x, 6.0));
    }
    assert!(
        on > 100 && off > 100,
        "on {on}, off {off}: the law never switches"
    );
}

#[test]
fn clipped_optimal_follows_the_rule() {
    let (iso, btu, bld) = parts();
    let set = ClippedOptimalSettings::default();
    let k = lqr_design::<f64, 3, 6>(&bld, 5e-3, &set.lqr, "test")
        .unwrap()
        .solution
        .k;
    let mut c = clipped_optimal::<f64, 3, 6>(iso, btu, bld, 5e-3, &set).unwrap();
    let mut rng = Rng(12345);
    let mut i_prev = 0.0;
    let (mut on, mut off) = (0, 0);
    for _ in 0..2000 {
        let m = rng.state(5e-3);
        let s = &m.state;
        let z = Vector6::from_iterator(s.x.iter().chain(s.v.iter()).copied());
        let ud = (-k.dot(&z)).clamp(-1000.0, 1000.0);
        let (x, v) = (s.x[0], s.v[0]);
        let f_meas = iso.force(x, v, i_prev) + btu.force(v);
        let expect = if (ud - f_meas) * f_meas > 0.0 {
            on += 1;
            iso.clamp_current(x, 6.0)
        } else {
            off += 1;
            0.0
        };
        let cmd = c.step(&m);
        assert!((cmd.force_desired.unwrap() - ud).abs() <= 1e-9 * (1.0 + ud.abs()));
        assert_eq!(cmd.current, expect, "x={x} v={v} ud={ud} f={f_meas}");
        assert_eq!(c.previous_current(), cmd.current);
        i_prev = cmd.current;
    }
    assert!(on > 50 && off > 50, "on {on} off {off}");
    c.reset();
    assert_eq!(c.previous_current(), 0.0);

    // The band variant picks the end nearer u_d.
    let set = ClippedOptimalSettings {
        variant: ClippedVariant::NearestExtreme,
        ..Default::default()
    };
    let mut c = clipped_optimal::<f64, 3, 6>(iso, btu, bld, 5e-3, &set).unwrap();
    for _ in 0..500 {
        let m = rng.state(5e-3);
        let (x, v) = (m.state.x[0], m.state.v[0]);
        let cmd = c.step(&m);
        let ud = cmd.force_desired.unwrap();
        let ih = iso.clamp_current(x, 6.0);
        let e = |i: f64| (iso.force(x, v, i) + btu.force(v) - ud).abs();
        assert!(e(cmd.current) <= e(if cmd.current > 0.0 { 0.0 } else { ih }));
    }
}

#[test]
fn non_finite_measurement_gives_the_safe_command() {
    let (iso, btu, bld) = parts();
    let cfg = BaselineConfig::<f64>::default();
    for name in NAMES {
        let mut c = build::<f64, 3, 6>(name, iso, btu, bld, 5e-3, &cfg).unwrap();
        assert_eq!(c.name(), name);
        for m in [
            meas([f64::NAN, 0.0, 0.0], [0.0; 3], 0.0),
            meas([0.0; 3], [0.0, f64::INFINITY, 0.0], 0.0),
            meas([1e-3; 3], [0.1; 3], f64::NAN),
        ] {
            let cmd = c.step(&m);
            assert_eq!(cmd.current, 0.0, "{name}");
            assert!(cmd.diag.input_not_finite, "{name}");
        }
        // And it keeps working afterwards.
        let cmd = c.step(&meas([1e-3; 3], [0.1; 3], 0.0));
        assert!(cmd.current.is_finite() && !cmd.diag.input_not_finite);
    }
    assert!(matches!(
        build::<f64, 3, 6>("nope", iso, btu, bld, 5e-3, &cfg),
        Err(BaselineError::UnknownController)
    ));
}

#[test]
fn config_parses_from_toml_and_rejects_unknown_fields() {
    let cfg: BaselineConfig<f64> = toml::from_str(
        r#"
        [passive]
        current_a = 2.5
        [clipped_optimal]
        variant = "nearest-extreme"
        [clipped_optimal.lqr.weights]
        w_accel = 3.0
        [sliding_mode]
        lambda_1_s = 12.0
        "#,
    )
    .unwrap();
    assert_eq!(cfg.passive.current_a, 2.5);
    assert_eq!(cfg.clipped_optimal.variant, ClippedVariant::NearestExtreme);
    assert_eq!(cfg.clipped_optimal.lqr.weights.w_accel, 3.0);
    assert_eq!(cfg.clipped_optimal.lqr.weights.w_drift, 1.0);
    assert_eq!(cfg.sliding_mode.lambda_1_s, 12.0);
    assert_eq!(cfg.lyapunov, LyapunovSettings::default());
    for bad in [
        "[passive]\ncurrent = 1.0",
        "[on_of]\ni_high_a = 1.0",
        "[clipped_optimal]\nvariant = \"soft\"",
    ] {
        assert!(toml::from_str::<BaselineConfig<f64>>(bad).is_err(), "{bad}");
    }
    // A parsed but out-of-range value is refused at construction, naming the field.
    let cfg: BaselineConfig<f64> = toml::from_str("[sliding_mode]\nboundary_m_s = -1.0").unwrap();
    let (iso, btu, bld) = parts();
    let e = build::<f64, 3, 6>("sliding-mode", iso, btu, bld, 5e-3, &cfg).unwrap_err();
    assert!(format!("{e}").contains("boundary_m_s"), "{e}");
}

#[test]
fn every_baseline_builds_and_steps_in_f32() {
    let bld = ShearBuilding::<f32, 3>::cabinet();
    let iso = Isolator::<f32>::default();
    let btu = Btu::for_mass(bld.total_mass()).unwrap();
    let cfg = BaselineConfig::<f32>::default();
    for name in NAMES {
        let mut c = build::<f32, 3, 6>(name, iso, btu, bld, 5e-3, &cfg)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let m = Measurement {
            t: 0.0,
            state: State {
                x: SVector::from([1e-3_f32, 1.1e-3, 1.2e-3]),
                v: SVector::from([0.05_f32, 0.05, 0.06]),
            },
            ag: 0.3,
        };
        let cmd = c.step(&m);
        assert!(
            cmd.current >= 0.0 && cmd.current <= iso.safe_current(1e-3),
            "{name}"
        );
    }
}
