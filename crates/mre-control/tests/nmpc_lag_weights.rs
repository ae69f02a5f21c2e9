//! The nonlinear MPC's lag-aware weights (`[controllers.nmpc.lag]`, `nmpc/lag.rs`): without a
//! modelled coil lag they change nothing, bit for bit; with one they are exactly the keys they
//! name; bad values are refused naming `lag.<key>`; the TOML section reads back. And the
//! argument that the terminal cost needs no coil block: at rest, with the ground at rest, the
//! lagged prediction does not move whatever the coil current, so the augmented state's
//! linearisation there has no coil column.

mod mpc_support;
mod nmpc_support;

use mpc_support::*;
use mre_control::nmpc::{forward, CoilLag, LagOverrides, LinearPart, Linearisation, Sensitivities};
use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_model::State;
use nmpc_support::*;

const N: usize = 20;
/// A 20 ms coil (the robustness target of issue 26).
const TAU: f64 = 0.02;

fn beta() -> f64 {
    1.0 - (-PLANT_DT / TAU).exp()
}

/// Overrides far from nmpc's defaults, every key set.
fn odd_overrides() -> LagOverrides {
    LagOverrides {
        weight_rate: Some(0.7),
        weight_accel_rate: Some(12.0),
        weight_terminal: Some(0.6),
        terminal_current_a: Some(2.5),
        weight_hardening: Some(4.0),
        weight_current: Some(0.04),
        weight_stroke: Some(20.0),
        intensity_power: Some(-2.0),
    }
}

/// The commands (as bits) of `settings` over `seconds` of El Centro × `scale`, the plant
/// driven through the coil `coil_beta` (or ideally).
fn commands(settings: &NmpcSettings, scale: f64, seconds: f64, coil_beta: Option<f64>) -> Vec<u64> {
    let mut ctl = Nmpc::<f64, 3, N>::new(settings, plant()).unwrap();
    let rec: Vec<f64> = elcentro().iter().map(|a| a * scale).collect();
    let mut out = Vec::new();
    run_nmpc(&mut ctl, &rec, seconds, coil_beta, |_, st| {
        out.push(st.cmd.current.to_bits())
    });
    out
}

#[test]
fn without_a_lag_the_overrides_change_nothing() {
    let plain = NmpcSettings {
        lag: LagOverrides::NONE,
        ..NmpcSettings::default()
    };
    let odd = NmpcSettings {
        lag: odd_overrides(),
        ..NmpcSettings::default()
    };
    // The settings in effect are the plain ones (the `lag` table aside).
    for s in [NmpcSettings::default(), odd] {
        assert_eq!(
            NmpcSettings {
                lag: LagOverrides::NONE,
                ..s.effective()
            },
            plain
        );
    }
    // And so is the closed loop, bit for bit (El Centro ×1.0, 2 s, ideal coil).
    let a = commands(&plain, 1.0, 2.0, None);
    assert_eq!(a, commands(&NmpcSettings::default(), 1.0, 2.0, None));
    assert_eq!(a, commands(&odd, 1.0, 2.0, None));
    assert!(a.iter().any(|&b| f64::from_bits(b) > 0.5), "a live run");
}

#[test]
fn with_a_lag_the_overrides_are_the_keys_they_name() {
    let o = odd_overrides();
    let via_lag = NmpcSettings {
        coil_tau_s: TAU,
        lag: o,
        ..NmpcSettings::default()
    };
    let direct = NmpcSettings {
        coil_tau_s: TAU,
        weight_rate: o.weight_rate.unwrap(),
        weight_accel_rate: o.weight_accel_rate.unwrap(),
        weight_terminal: o.weight_terminal.unwrap(),
        terminal_current_a: o.terminal_current_a.unwrap(),
        weight_hardening: o.weight_hardening.unwrap(),
        weight_current: o.weight_current.unwrap(),
        weight_stroke: o.weight_stroke.unwrap(),
        intensity_power: o.intensity_power.unwrap(),
        lag: LagOverrides::NONE,
        ..NmpcSettings::default()
    };
    assert_eq!(
        NmpcSettings {
            lag: LagOverrides::NONE,
            ..via_lag.effective()
        },
        direct
    );
    let a = commands(&via_lag, 1.0, 2.0, Some(beta()));
    assert_eq!(a, commands(&direct, 1.0, 2.0, Some(beta())));
    // The overrides do act: without them the lagged run differs.
    let own = NmpcSettings {
        coil_tau_s: TAU,
        lag: LagOverrides::NONE,
        ..NmpcSettings::default()
    };
    assert_ne!(a, commands(&own, 1.0, 2.0, Some(beta())));
}

#[test]
fn the_default_overrides_are_the_three_tuned_weights_alone() {
    use mre_control::nmpc::lag::{
        LAG_WEIGHT_ACCEL_RATE, LAG_WEIGHT_HARDENING, LAG_WEIGHT_TERMINAL,
    };
    let d = NmpcSettings {
        coil_tau_s: TAU,
        ..NmpcSettings::default()
    };
    let e = d.effective();
    assert_eq!(e.weight_accel_rate, LAG_WEIGHT_ACCEL_RATE);
    assert_eq!(e.weight_terminal, LAG_WEIGHT_TERMINAL);
    assert_eq!(e.weight_hardening, LAG_WEIGHT_HARDENING);
    // Every other key is nmpc's own.
    assert_eq!(
        NmpcSettings {
            weight_accel_rate: d.weight_accel_rate,
            weight_terminal: d.weight_terminal,
            weight_hardening: d.weight_hardening,
            ..e
        },
        d
    );
}

#[test]
fn f32_follows_f64_with_the_lag_weights() {
    // The twin's step runs without the lag here (the support's loop is ideal) but with the
    // lagged settings' prediction (coil state) and the overrides in effect.
    let s = NmpcSettings {
        coil_tau_s: TAU,
        lag: odd_overrides(),
        ..NmpcSettings::default()
    };
    assert_f32_follows_f64::<N>(&s, "with the lag weights");
}

#[test]
fn bad_lag_overrides_are_refused_naming_them() {
    let with = |lag: LagOverrides| NmpcSettings {
        lag,
        ..NmpcSettings::default()
    };
    let none = LagOverrides::NONE;
    assert_each_refused_naming::<N>(&[
        (
            with(LagOverrides {
                weight_rate: Some(-1.0),
                ..none
            }),
            "nmpc lag.weight_rate",
        ),
        (
            with(LagOverrides {
                weight_accel_rate: Some(f64::NAN),
                ..none
            }),
            "nmpc lag.weight_accel_rate",
        ),
        (
            with(LagOverrides {
                weight_terminal: Some(f64::INFINITY),
                ..none
            }),
            "nmpc lag.weight_terminal",
        ),
        (
            with(LagOverrides {
                terminal_current_a: Some(-0.5),
                ..none
            }),
            "nmpc lag.terminal_current_a",
        ),
        (
            with(LagOverrides {
                weight_hardening: Some(-2.0),
                ..none
            }),
            "nmpc lag.weight_hardening",
        ),
        (
            with(LagOverrides {
                weight_current: Some(0.0),
                ..none
            }),
            "nmpc lag.weight_current",
        ),
        (
            with(LagOverrides {
                weight_stroke: Some(-3.0),
                ..none
            }),
            "nmpc lag.weight_stroke",
        ),
        (
            with(LagOverrides {
                intensity_power: Some(5.0),
                ..none
            }),
            "nmpc lag.intensity_power (-4 to 4)",
        ),
        // A combination only the lagged settings break: the force-rate term needs the
        // acceleration term (the default override included).
        (
            NmpcSettings {
                coil_tau_s: TAU,
                weight_accel: 0.0,
                weight_accel_rate: 0.0,
                lag: LagOverrides {
                    weight_accel_rate: Some(1.0),
                    ..none
                },
                ..NmpcSettings::default()
            },
            "nmpc lag.weight_accel_rate (needs weight_accel > 0",
        ),
        // A terminal current above i_max, only under the lag.
        (
            NmpcSettings {
                coil_tau_s: TAU,
                lag: LagOverrides {
                    terminal_current_a: Some(7.0),
                    ..none
                },
                ..NmpcSettings::default()
            },
            "terminal_current_a",
        ),
    ]);
}

#[test]
fn the_lag_table_reads_from_toml_and_back() {
    let s: NmpcSettings =
        toml::from_str("coil_tau_s = 0.02\n[lag]\nweight_rate = 1.5\nweight_terminal = 0.4\n")
            .unwrap();
    assert_eq!(s.lag.weight_rate, Some(1.5));
    assert_eq!(s.lag.weight_terminal, Some(0.4));
    // Keys left out keep their defaults (the force-rate override among them).
    assert_eq!(
        s.lag.weight_accel_rate,
        LagOverrides::default().weight_accel_rate
    );
    assert_eq!(s.lag.weight_current, None);
    let back: NmpcSettings = toml::from_str(&toml::to_string(&s).unwrap()).unwrap();
    assert_eq!(back, s);
    let e = toml::from_str::<NmpcSettings>("[lag]\nweight_rat = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("weight_rat"), "{e}");
}

/// The terminal cost over the augmented state (x, ẋ, i) linearised at rest at a nominal
/// current I₀ is the present one: the coil current enters the force only through
/// `(k′(I)·x + c′(I)·ẋ)·δi`, a product with the state, so at rest (ground at rest) no coil
/// current moves the plant, and the augmented one-period map has no coil column in (x, ẋ) nor
/// the outputs a coil entry. Checked on the lagged prediction itself: from rest, with any
/// start current and any commands, every predicted state and acceleration is exactly 0, and
/// so are the sensitivities at the horizon's end.
#[test]
fn at_rest_the_coil_state_moves_nothing() {
    let p = plant();
    let lp = LinearPart::of(&p);
    let rest = State::<f64, 3>::rest();
    let b = 1.0 - (-(TS / 5.0) / TAU).exp();
    for (i0, u) in [(0.0, 6.0), (6.0, 0.0), (2.5, 3.7)] {
        let plan: [f64; N] = core::array::from_fn(|j| if j % 3 == 0 { u } else { i0 });
        let mut lin = Linearisation::<f64, 3, N>::default();
        forward(
            &p,
            &lp,
            &rest,
            &plan,
            TS,
            5,
            |_, _| [0.0; 3],
            true,
            Some(CoilLag { beta: b, i0 }),
            None,
            Sensitivities::Columnwise,
            &mut lin,
        );
        for j in 0..N {
            assert_eq!(lin.states[j], rest, "period {j}, i0 {i0}");
            assert_eq!(lin.accel[j], [0.0; 3], "period {j}, i0 {i0}");
        }
        for k in 0..N {
            assert!(lin.d_x_end[k].iter().all(|v| *v == 0.0), "d_x_end[{k}]");
            assert!(lin.d_v_end[k].iter().all(|v| *v == 0.0), "d_v_end[{k}]");
        }
    }
}
