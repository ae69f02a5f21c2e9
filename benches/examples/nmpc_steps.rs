//! Runs the nonlinear MPC's control step (defaults, N = 20) over the measurements of the
//! `nmpc` bench (El Centro ×1.0, 2 to 4 s: 400 steps), for an instruction count per step and
//! a per-function profile under callgrind (the bench's timings are wall clock):
//!
//! ```sh
//! cargo build --release -p mre-benches --example nmpc_steps
//! valgrind --tool=callgrind --dump-instr=no --toggle-collect='*Nmpc*as*Controller*step*' \
//!   target/release/examples/nmpc_steps [f32]
//! callgrind_annotate --inclusive=yes callgrind.out.<pid>
//! ```
//!
//! Prints the number of steps and the sum of the currents (a checksum of the run).

#[path = "../benches/common/mod.rs"]
mod common;

use mre_control::nmpc::{Nmpc, NmpcSettings};
use mre_control::{Controller, Measurement};
use mre_model::{IsolatedPlant, Isolator, ShearBuilding};

fn main() {
    let ms = common::measurements(2.0, 4.0);
    let f32_run = std::env::args().nth(1).as_deref() == Some("f32");
    let mut sum = 0.0_f64;
    if f32_run {
        let ms32: Vec<Measurement<f32, 3>> = ms.iter().map(common::to_f32).collect();
        let plant = IsolatedPlant::new(
            ShearBuilding::<f32, 3>::cabinet(),
            Isolator::<f32>::default(),
        )
        .expect("plant");
        let mut ctl = Nmpc::<f32, 3, 20>::new(&NmpcSettings::default(), plant).expect("nmpc");
        for m in &ms32 {
            sum += f64::from(Controller::<f32, 3>::step(&mut ctl, m).current);
        }
    } else {
        let plant =
            IsolatedPlant::new(ShearBuilding::cabinet(), Isolator::default()).expect("plant");
        let mut ctl = Nmpc::<f64, 3, 20>::new(&NmpcSettings::default(), plant).expect("nmpc");
        for m in &ms {
            sum += Controller::<f64, 3>::step(&mut ctl, m).current;
        }
    }
    println!(
        "{} steps ({}), sum of currents {sum:.12} A",
        ms.len(),
        if f32_run { "f32" } else { "f64" }
    );
}
