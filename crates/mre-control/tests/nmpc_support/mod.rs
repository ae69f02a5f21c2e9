//! Helpers shared by the nonlinear MPC's tests (`nmpc*.rs`): the closed loop of `nmpc` on the
//! cabinet (current held over each period, optionally through a first-order coil), the f32
//! twin's worst current gap along it, the bound checks of a command and of a plan, a state
//! of the strong motion, a prediction's worst error against the plant's RK4 under the true
//! ground, and the check that bad settings are refused naming their key; the QP of a
//! controller at a state ([`qp_of`]), its prediction with the ground held against the plant's
//! RK4, sensitivities and a term's gradient and curvature against central differences, and
//! the force-rate term's residuals. Each test crate declares `mod mpc_support;` beside `mod
//! nmpc_support;` (the record, plant and step sizes come from there).
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

use mre_control::nmpc::{Linearisation, Nmpc, NmpcSettings};
use mre_control::{Command, Controller, Measurement};
use mre_model::{Actuation, IsolatedPlant, Plant, State};
use nalgebra::{SMatrix, SVector};

use crate::mpc_support::{ag_at, elcentro, plant, PLANT_DT, SUBSTEPS};

/// Control period (s).
pub const TS: f64 = PLANT_DT * SUBSTEPS as f64;

/// One control step of [`run_nmpc`].
pub struct NmpcStep {
    /// The measurement given to the controller (the state at the period's start).
    pub m: Measurement<f64, 3>,
    /// What the controller commanded.
    pub cmd: Command<f64>,
    /// The coil's current at the period's end (A; the command itself without a coil).
    pub coil: f64,
    /// The plant's state at the period's end.
    pub state: State<f64, 3>,
}

/// Runs `ctl` on the cabinet for `seconds` of `rec` (m/s², sampled as
/// [`crate::mpc_support::RECORD_DT`]); the commanded current reaches the isolator held over
/// the period or, with `coil_beta = Some(β)`, through the coil `I ← I + (I_cmd − I)·β` once
/// per plant step (the simulation's first-order lag, β = 1 − e^(−dt/τ)). `each` sees the
/// controller and the step after the period's plant steps. Returns the final state.
pub fn run_nmpc<const N: usize>(
    ctl: &mut Nmpc<f64, 3, N>,
    rec: &[f64],
    seconds: f64,
    coil_beta: Option<f64>,
    mut each: impl FnMut(&Nmpc<f64, 3, N>, &NmpcStep),
) -> State<f64, 3> {
    let p = plant();
    let mut s = State::<f64, 3>::rest();
    let mut coil = 0.0;
    let steps = (seconds / TS).round() as usize;
    for k in 0..steps {
        let t = k as f64 * TS;
        let m = Measurement {
            t,
            state: s,
            ag: ag_at(rec, t),
        };
        let cmd = ctl.step(&m);
        for q in 0..SUBSTEPS {
            match coil_beta {
                Some(beta) => coil += (cmd.current - coil) * beta,
                None => coil = cmd.current,
            }
            let t0 = t + q as f64 * PLANT_DT;
            let ag = [t0, t0 + PLANT_DT / 2.0, t0 + PLANT_DT].map(|tt| ag_at(rec, tt));
            s = p.rk4_step(&s, PLANT_DT, ag, Actuation::Current(coil));
        }
        each(
            ctl,
            &NmpcStep {
                m,
                cmd,
                coil,
                state: s,
            },
        );
    }
    s
}

/// The worst |I_f64 − I_f32| (A) of one step of the f32 twin (same `settings`) from the f64
/// closed loop's states over `seconds` of El Centro × `scale`.
pub fn f32_worst_gap<const N: usize>(settings: &NmpcSettings, scale: f64, seconds: f64) -> f64 {
    let p32 = IsolatedPlant::<f32, 3>::new(
        mre_model::ShearBuilding::cabinet(),
        mre_model::Isolator::default(),
    )
    .unwrap();
    let mut c64 = Nmpc::<f64, 3, N>::new(settings, plant()).unwrap();
    let mut c32 = Nmpc::<f32, 3, N>::new(settings, p32).unwrap();
    let rec: Vec<f64> = elcentro().iter().map(|a| a * scale).collect();
    let mut worst = 0.0_f64;
    run_nmpc(&mut c64, &rec, seconds, None, |_, st| {
        let m32 = Measurement {
            t: st.m.t as f32,
            state: State {
                x: st.m.state.x.map(|v| v as f32),
                v: st.m.state.v.map(|v| v as f32),
            },
            ag: st.m.ag as f32,
        };
        let i32 = c32.step(&m32).current as f64;
        worst = worst.max((st.cmd.current - i32).abs());
    });
    worst
}

/// The f32 twin follows the f64 law with `settings` ([`f32_worst_gap`] over 2.5 s of El
/// Centro ×0.3): the worst current gap (printed, naming `what`) is below 0.05 A.
pub fn assert_f32_follows_f64<const N: usize>(settings: &NmpcSettings, what: &str) {
    let worst = f32_worst_gap::<N>(settings, 0.3, 2.5);
    println!("f32 vs f64 {what}, El Centro 0.3x, 2.5 s: worst {worst:.3e} A");
    assert!(worst < 0.05, "worst {worst}");
}

/// The commanded current of `st` lies in [0, I_safe(x1)] of the measured stroke.
pub fn assert_command_within_cap(st: &NmpcStep) {
    let cap = plant().isolator.safe_current(st.m.state.x[0]);
    assert!(
        (0.0..=cap + 1e-12).contains(&st.cmd.current),
        "t = {}: {} > {cap}",
        st.m.t,
        st.cmd.current
    );
}

/// Every current of `ctl`'s plan lies in [0, I_safe] of its period's predicted start stroke.
pub fn assert_plan_within_caps<const N: usize>(ctl: &Nmpc<f64, 3, N>) {
    let p = plant();
    let lin = ctl.linearisation();
    for (j, u) in ctl.plan().iter().enumerate() {
        let cap_j = p.isolator.safe_current(lin.x1_start[j]);
        assert!(
            (-1e-12..=cap_j + 1e-9).contains(u),
            "plan[{j}] = {u} > {cap_j}"
        );
    }
}

/// A state of the strong motion: El Centro ×1.0 run for 2.5 s under the fixed sinusoidal
/// current 3 + 2 sin(7t) A; returns the state, its time (s) and the ground acceleration there.
pub fn strong_motion_state() -> (State<f64, 3>, f64, f64) {
    let rec = elcentro();
    let p = plant();
    let mut s = State::<f64, 3>::rest();
    let mut t = 0.0_f64;
    while t < 2.5 {
        let i = 3.0 + 2.0 * (7.0 * t).sin();
        let ag = [t, t + PLANT_DT / 2.0, t + PLANT_DT].map(|tt| ag_at(&rec, tt));
        s = p.rk4_step(&s, PLANT_DT, ag, Actuation::Current(i));
        t += PLANT_DT;
    }
    (s, t, ag_at(&rec, t))
}

/// Runs `nmpc` with `settings` for `seconds` of El Centro ×1.0 (no coil lag) and checks every
/// step: no fallback, the command within the measured stroke's cap, every plan current within
/// its period's cap. Returns the peak isolator stroke (m).
pub fn assert_closed_loop_keeps_the_bounds<const N: usize>(
    settings: &NmpcSettings,
    seconds: f64,
) -> f64 {
    let mut ctl = Nmpc::<f64, 3, N>::new(settings, plant()).unwrap();
    let mut peak_stroke = 0.0_f64;
    run_nmpc(&mut ctl, &elcentro(), seconds, None, |c, st| {
        assert_eq!(
            st.cmd.diag.fallback,
            mre_control::Fallback::None,
            "t = {}: fallback",
            st.m.t
        );
        assert_command_within_cap(st);
        assert_plan_within_caps(c);
        peak_stroke = peak_stroke.max(st.state.x[0].abs());
    });
    peak_stroke
}

/// `Nmpc::new` refuses each `(settings, key)` with an error naming `key`.
pub fn assert_each_refused_naming<const N: usize>(cases: &[(NmpcSettings, &str)]) {
    for (s, key) in cases {
        let e = Nmpc::<f64, 3, N>::new(s, plant()).unwrap_err();
        assert!(e.to_string().contains(key), "{key}: {e}");
    }
}

/// The worst relative error of the prediction `lin` (states and floor accelerations, made
/// from `state` at time `t0` (s) with the current `u[j]` (A) held over period `j`) against
/// the plant's own RK4 from the same state under the ground motion `rec` itself (m/s², at
/// every RK4 stage time): states relative to their norm, accelerations to the norm of the
/// acceleration vector (each scale at least 1e-6).
pub fn worst_vs_plant_rk4<const N: usize>(
    p: &IsolatedPlant<f64, 3>,
    rec: &[f64],
    t0: f64,
    state: &State<f64, 3>,
    u: &[f64; N],
    lin: &Linearisation<f64, 3, N>,
) -> f64 {
    let mut s = *state;
    let mut worst = 0.0_f64;
    #[allow(clippy::needless_range_loop)]
    for j in 0..N {
        for i in 0..SUBSTEPS {
            let tt = t0 + j as f64 * TS + i as f64 * PLANT_DT;
            let ag = [tt, tt + PLANT_DT / 2.0, tt + PLANT_DT].map(|x| ag_at(rec, x));
            s = p.rk4_step(&s, PLANT_DT, ag, Actuation::Current(u[j]));
        }
        worst = worst
            .max((lin.states[j].x - s.x).norm() / s.x.norm().max(1e-6))
            .max((lin.states[j].v - s.v).norm() / s.v.norm().max(1e-6));
        let a = p.absolute_accel(
            &s,
            ag_at(rec, t0 + (j + 1) as f64 * TS),
            Actuation::Current(u[j]),
        );
        for f in 0..3 {
            worst = worst.max((lin.accel[j][f] - a[f]).abs() / a.norm().max(1e-6));
        }
    }
    worst
}

/// A state of the strong motion ([`strong_motion_state`]) and the ground acceleration there
/// (m/s²), without its time: what a prediction with the ground held starts from.
pub fn strong_motion_held() -> (State<f64, 3>, f64) {
    let (s, _, ag) = strong_motion_state();
    (s, ag)
}

/// The QP's Hessian (full), linear term and prediction of `ctl` at state `z` along `base`.
pub type QpParts<const N: usize> = (
    SMatrix<f64, N, N>,
    SVector<f64, N>,
    Linearisation<f64, 3, N>,
);

/// The QP of `ctl` at state `z` (ground `ag`, m/s², held) linearised along `base` (A): its
/// Hessian, linear term and prediction.
pub fn qp_of<const N: usize>(
    ctl: &Nmpc<f64, 3, N>,
    z: &State<f64, 3>,
    ag: f64,
    base: &[f64; N],
) -> QpParts<N> {
    let mut lin = Linearisation::<f64, 3, N>::default();
    let cost = ctl.predict_into(z, ag, base, &mut lin);
    let qp = ctl.build_qp(&lin, &cost, base, base[0]);
    (qp.h, qp.step.g, lin)
}

/// The worst error of `ctl`'s prediction from `z0` with the ground `ag` (m/s²) held and the
/// current `u[j]` (A) over decision `j` of `periods[j]` control periods, against the plant's
/// own RK4 over the same substeps: each decision's start stroke exactly, states relative to
/// their norm and the floor accelerations at each decision's end relative to their norm (each
/// scale at least 1e-6).
pub fn worst_held_vs_plant_rk4<const N: usize>(
    ctl: &Nmpc<f64, 3, N>,
    z0: &State<f64, 3>,
    ag: f64,
    u: &[f64; N],
    periods: &[usize; N],
) -> f64 {
    let p = plant();
    let mut lin = Linearisation::<f64, 3, N>::default();
    ctl.predict_into(z0, ag, u, &mut lin);
    let mut st = *z0;
    let mut worst = 0.0_f64;
    for j in 0..N {
        assert_eq!(lin.x1_start[j], st.x[0], "decision {j} start");
        for _ in 0..periods[j] * SUBSTEPS {
            st = p.rk4_step(&st, PLANT_DT, [ag; 3], Actuation::Current(u[j]));
        }
        worst = worst
            .max((lin.states[j].x - st.x).norm() / st.x.norm().max(1e-6))
            .max((lin.states[j].v - st.v).norm() / st.v.norm().max(1e-6));
        let a = p.absolute_accel(&st, ag, Actuation::Current(u[j]));
        for f in 0..3 {
            worst = worst.max((lin.accel[j][f] - a[f]).abs() / a.norm().max(1e-6));
        }
    }
    worst
}

/// The worst gap, over every decision end, between the sensitivities of `lin` to move `k` and
/// the central differences of the predictions `up` and `dn` (move `k` ± `h`, A): the stroke
/// on a scale of 0.1 mm/A, the floor accelerations on 1 m/s² per A.
pub fn worst_sensitivity_gap<const N: usize>(
    lin: &Linearisation<f64, 3, N>,
    up: &Linearisation<f64, 3, N>,
    dn: &Linearisation<f64, 3, N>,
    k: usize,
    h: f64,
) -> f64 {
    let mut worst = 0.0_f64;
    for j in 0..N {
        let fd = (up.x1_end[j] - dn.x1_end[j]) / (2.0 * h);
        worst = worst.max((fd - lin.d_x1_end[j][k]).abs() / 1e-4);
        for f in 0..3 {
            let fd = (up.accel[j][f] - dn.accel[j][f]) / (2.0 * h);
            worst = worst.max((fd - lin.d_accel[j][f][k]).abs());
        }
    }
    worst
}

/// The residual rows of the force-rate term of `l`: for each decision end `j` and floor `f`,
/// the weight `B_j` (its length in periods, `lengths[j]`) and the per-period rate
/// `(a_{j,f} − a_{j−1,f}) / (B_j·rate_ref)`, `a_{−1} = a_start` (m/s²). The term's value of
/// weight 1 is `½·Σ B_j·r²` ([`rate_value`]).
pub fn rate_rows<const N: usize>(
    l: &Linearisation<f64, 3, N>,
    a_start: &[f64; 3],
    rate_ref: f64,
    lengths: &[usize; N],
) -> Vec<(f64, f64)> {
    let mut rows = Vec::with_capacity(3 * N);
    for j in 0..N {
        for f in 0..3 {
            let before = if j == 0 {
                a_start[f]
            } else {
                l.accel[j - 1][f]
            };
            let b = lengths[j] as f64;
            rows.push((b, (l.accel[j][f] - before) / (b * rate_ref)));
        }
    }
    rows
}

/// `½·Σ_j Σ_f B_j·r_{j,f}²` over [`rate_rows`]: the force-rate term of weight 1.
pub fn rate_value<const N: usize>(
    l: &Linearisation<f64, 3, N>,
    a_start: &[f64; 3],
    rate_ref: f64,
    lengths: &[usize; N],
) -> f64 {
    rate_rows(l, a_start, rate_ref, lengths)
        .iter()
        .map(|(b, r)| 0.5 * b * r * r)
        .sum()
}

/// The gradient `dg` and Gauss–Newton curvature `dh` of one term of `ctl`'s QP at `z` along
/// `base` against central differences (step 1e-5 A) of its value `value(lin)` and of its
/// residual rows (`rows(lin)`: each row's weight and residual, the value being
/// `½·Σ w·r²`): the gradient within 1e-5 of its largest entry, the curvature within 1e-5 of
/// its largest, and the term active (both non-zero). `what` names the term in a failure.
#[allow(clippy::too_many_arguments)]
pub fn check_term<const N: usize>(
    ctl: &Nmpc<f64, 3, N>,
    z: &State<f64, 3>,
    ag: f64,
    base: &[f64; N],
    dh: &SMatrix<f64, N, N>,
    dg: &SVector<f64, N>,
    value: impl Fn(&Linearisation<f64, 3, N>) -> f64,
    rows: impl Fn(&Linearisation<f64, 3, N>) -> Vec<(f64, f64)>,
    what: &str,
) {
    let h = 1e-5;
    let mut d_rows: Vec<Vec<f64>> = Vec::new();
    let mut weights = Vec::new();
    for k in 0..N {
        let (mut up, mut dn) = (*base, *base);
        up[k] += h;
        dn[k] -= h;
        let (lu, ld) = (qp_of(ctl, z, ag, &up).2, qp_of(ctl, z, ag, &dn).2);
        let fd = (value(&lu) - value(&ld)) / (2.0 * h);
        assert!(
            (fd - dg[k]).abs() <= 1e-5 * dg.amax().max(1e-9),
            "{what}: gradient[{k}] {} vs {fd}",
            dg[k]
        );
        let (ru, rd) = (rows(&lu), rows(&ld));
        if d_rows.is_empty() {
            d_rows = vec![vec![0.0; N]; ru.len()];
            weights = ru.iter().map(|r| r.0).collect();
        }
        for (i, (a, b)) in ru.iter().zip(&rd).enumerate() {
            d_rows[i][k] = (a.1 - b.1) / (2.0 * h);
        }
    }
    let mut worst = 0.0_f64;
    for k in 0..N {
        for l in 0..N {
            let gn: f64 = d_rows
                .iter()
                .zip(&weights)
                .map(|(r, w)| w * r[k] * r[l])
                .sum();
            worst = worst.max((gn - dh[(k, l)]).abs());
        }
    }
    assert!(
        worst <= 1e-5 * dh.amax(),
        "{what}: curvature vs differences {worst:e} (scale {:e})",
        dh.amax()
    );
    assert!(
        dh.amax() > 0.0 && dg.amax() > 0.0,
        "{what}: the term is active"
    );
}
