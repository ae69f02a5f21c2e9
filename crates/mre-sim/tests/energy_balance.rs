//! Energy balance of an El Centro run: the work the ground puts in equals the energy stored at
//! the end plus what the dampers, the MRE mounts and the rolling supports dissipated.

use mre_model::energy::{
    input_power, isolator_dissipation, isolator_energy, storey_dissipation, structure_energy,
};
use mre_model::{FixedBasePlant, IsolatedPlant, Plant, State};
use mre_sim::config::Config;
use mre_sim::scenario::Scenario;
use mre_sim::sim::RunOutput;
use nalgebra::SVector;

fn state(out: &RunOutput, k: usize) -> State<f64, 3> {
    State {
        x: SVector::from_column_slice(out.trace.x_row(k)),
        v: SVector::from_column_slice(out.trace.v_row(k)),
    }
}

/// Trapezoidal integrals of input and dissipated power, and the stored energy at the end.
fn balance<P: Plant<f64, 3>>(
    plant: &P,
    out: &RunOutput,
    dissipation: impl Fn(&State<f64, 3>) -> f64,
    stored: impl Fn(&State<f64, 3>) -> f64,
) -> (f64, f64, f64) {
    let tr = &out.trace;
    let (mut w_in, mut w_d) = (0.0, 0.0);
    for k in 1..tr.len() {
        let h = tr.t[k] - tr.t[k - 1];
        let (s0, s1) = (state(out, k - 1), state(out, k));
        w_in +=
            0.5 * h * (input_power(plant, &s0, tr.ag[k - 1]) + input_power(plant, &s1, tr.ag[k]));
        w_d += 0.5 * h * (dissipation(&s0) + dissipation(&s1));
    }
    (w_in, w_d, stored(&state(out, tr.len() - 1)))
}

#[test]
fn isolated_passive_run_balances_energy() {
    let sc = Scenario::new(Config::default()).unwrap();
    let (_, out) = sc.run("passive").unwrap();
    let cfg = sc.config();
    let building = cfg.building::<3>().unwrap();
    let plant = IsolatedPlant {
        building,
        isolator: cfg.isolator().unwrap(),
        btu: cfg.btu(90.0).unwrap(),
    };
    let (w_in, w_d, e_end) = balance(
        &plant,
        &out,
        |s| storey_dissipation(&plant, s) + isolator_dissipation(&plant, s, 0.0),
        |s| structure_energy(&plant, s) + isolator_energy(&plant, s, 0.0),
    );
    let rel = (w_in - w_d - e_end).abs() / w_d;
    eprintln!(
        "input {w_in:.4} J, dissipated {w_d:.4} J, stored {e_end:.3e} J, imbalance {rel:.2e}"
    );
    assert!(w_d > 0.1, "dissipated {w_d} J");
    assert!(
        rel < 5e-3,
        "input {w_in} J, dissipated {w_d} J, stored {e_end} J, imbalance {rel}"
    );
}

#[test]
fn fixed_base_run_balances_energy() {
    let sc = Scenario::new(Config::default()).unwrap();
    let (_, out) = sc.run("fixed-base").unwrap();
    let plant = FixedBasePlant {
        building: sc.config().building::<3>().unwrap(),
    };
    let (w_in, w_d, e_end) = balance(
        &plant,
        &out,
        |s| storey_dissipation(&plant, s),
        |s| structure_energy(&plant, s),
    );
    let rel = (w_in - w_d - e_end).abs() / w_d;
    eprintln!(
        "input {w_in:.4} J, dissipated {w_d:.4} J, stored {e_end:.3e} J, imbalance {rel:.2e}"
    );
    assert!(
        rel < 5e-3,
        "input {w_in} J, dissipated {w_d} J, stored {e_end} J, imbalance {rel}"
    );
}
