//! Runs the nonlinear MPC's control step (defaults, N = 20) over the measurements of the
//! `nmpc` bench (El Centro ×1.0, 2 to 4 s: 400 steps), for an instruction count per step and
//! a per-function profile under callgrind (the bench's timings are wall clock):
//!
//! ```sh
//! cargo build --release -p mre-benches --example nmpc_steps
//! valgrind --tool=callgrind --dump-instr=no --toggle-collect='*Nmpc*as*Controller*step*' \
//!   target/release/examples/nmpc_steps [f32|f64] [20|15|10] [block_span block_ones [substeps]]
//! callgrind_annotate --inclusive=yes callgrind.out.<pid>
//! ```
//!
//! The second argument is the decision horizon `N` (setting `horizon`; the controller's
//! default is 20), for the cost of a shorter horizon; the optional third and fourth the
//! non-uniform move blocking (`block_span`, `block_ones`; default 0 0, uniform); the optional
//! fifth the RK4 substeps per period of the prediction (`substeps`, default 5; the fast
//! variant, README "Firmware", uses `10 20 2 2`). Prints the number of steps and
//! the sum of the currents (a checksum of the run).

#[path = "../benches/common/mod.rs"]
mod common;

use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_control::{Controller, Measurement};
use mre_model::{IsolatedPlant, Isolator, ShearBuilding};

/// Runs `Nmpc<T, 3, N>` at the defaults (horizon `N`, the blocking `blocks` = (`block_span`,
/// `block_ones`), `substeps`) over `ms`; the sum of the currents (A).
fn run<T: mre_model::Real, const N: usize>(
    ms: &[Measurement<T, 3>],
    blocks: (usize, usize),
    substeps: usize,
) -> f64 {
    let plant = IsolatedPlant::new(ShearBuilding::<T, 3>::cabinet(), Isolator::<T>::default())
        .expect("plant");
    let s = NmpcSettings {
        horizon: N,
        block_span: blocks.0,
        block_ones: blocks.1,
        substeps,
        ..NmpcSettings::default()
    };
    let mut ctl = Nmpc::<T, 3, N>::new(&s, plant).expect("nmpc");
    ms.iter()
        .map(|m| mre_model::real::to_f64(Controller::<T, 3>::step(&mut ctl, m).current))
        .sum()
}

fn main() {
    let ms = common::measurements(2.0, 4.0);
    let args: Vec<String> = std::env::args().collect();
    let f32_run = args.get(1).map(String::as_str) == Some("f32");
    let n: usize = args
        .get(2)
        .map_or(20, |a| a.parse().expect("horizon 20, 15 or 10"));
    let arg = |i: usize| {
        args.get(i).map_or(0, |a| {
            a.parse().expect("block_span block_ones: whole numbers")
        })
    };
    let b = (arg(3), arg(4));
    let substeps = args
        .get(5)
        .map_or(5, |a| a.parse().expect("substeps: a whole number, 1 to 20"));
    let ms32: Vec<Measurement<f32, 3>> = ms.iter().map(common::to_f32).collect();
    let sum = match (f32_run, n) {
        (false, 20) => run::<f64, 20>(&ms, b, substeps),
        (false, 15) => run::<f64, 15>(&ms, b, substeps),
        (false, 10) => run::<f64, 10>(&ms, b, substeps),
        (true, 20) => run::<f32, 20>(&ms32, b, substeps),
        (true, 15) => run::<f32, 15>(&ms32, b, substeps),
        (true, 10) => run::<f32, 10>(&ms32, b, substeps),
        _ => panic!("horizon {n}: 20, 15 or 10"),
    };
    println!(
        "{} steps ({}, N = {n}), sum of currents {sum:.12} A",
        ms.len(),
        if f32_run { "f32" } else { "f64" }
    );
}
