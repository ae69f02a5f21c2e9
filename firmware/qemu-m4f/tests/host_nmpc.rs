//! The host twin of the `nmpc` firmware (`src/bin/nmpc_demo.rs`): the same no_std closed loop
//! over the whole El Centro record, built for the host.
//!
//! - Without the `std` feature (the same `libm` as on the MCU) its summary, hash included,
//!   must be the one committed in `expected-summary-nmpc.txt`, which `make firmware` also
//!   requires of the QEMU run: host and MCU print the identical hash.
//! - The `f32` controller and plant against the same loop in `f64` (the host's float type):
//!   every printed figure (floor peaks and RMS, peak stroke, peak and RMS current) within a
//!   relative [`F32_VS_F64_TOLERANCE`], no QP failure in either.

use mre_fw_qemu::{nmpc_by_value, print_summary_as, run_with, NoProbe, Summary, ELCENTRO};

/// Relative agreement asked of the `f32` run against the `f64` run on every printed figure.
/// Measured 2.4e-4 (floor RMS accelerations; README "Firmware").
const F32_VS_F64_TOLERANCE: f64 = 1e-3;

fn run_in<T: mre_model::Real>() -> Summary {
    let mut ctrl = nmpc_by_value::<T>().expect("nmpc builds with its defaults");
    run_with::<T, _>(&mut ctrl, &ELCENTRO, &mut NoProbe)
}

fn text(label: &str, s: &Summary) -> String {
    let mut t = String::new();
    print_summary_as(&mut t, label, s).unwrap();
    t
}

#[cfg(not(feature = "std"))]
#[test]
fn no_std_host_build_prints_the_committed_nmpc_summary_and_hash() {
    let got = text("nmpc-f32", &run_in::<f32>());
    print!("{got}");
    let expected = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/expected-summary-nmpc.txt"
    ))
    .expect("expected-summary-nmpc.txt");
    assert_eq!(
        got, expected,
        "host nmpc summary differs from expected-summary-nmpc.txt"
    );
}

#[test]
fn f32_nmpc_agrees_with_the_f64_host_over_el_centro() {
    let (a, b) = (run_in::<f32>(), run_in::<f64>());
    print!("{}{}", text("nmpc-f32", &a), text("nmpc-f64", &b));
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.failures, 0, "f32 QP failures");
    assert_eq!(b.failures, 0, "f64 QP failures");
    let mut figures = vec![
        ("peak_stroke", a.peak_stroke, b.peak_stroke),
        ("peak_current", a.peak_current, b.peak_current),
        ("rms_current", a.rms_current, b.rms_current),
    ];
    for i in 0..mre_fw_qemu::FLOORS {
        figures.push(("peak_accel", a.peak_accel[i], b.peak_accel[i]));
        figures.push(("rms_accel", a.rms_accel[i], b.rms_accel[i]));
    }
    let mut worst = (0.0f64, "");
    for (what, x, y) in figures {
        let rel = (f64::from(x) - f64::from(y)).abs() / f64::from(y).abs().max(1e-12);
        if rel > worst.0 {
            worst = (rel, what);
        }
        assert!(
            rel <= F32_VS_F64_TOLERANCE,
            "{what}: f32 {x} vs f64 {y} (relative {rel:.3e} > {F32_VS_F64_TOLERANCE})"
        );
    }
    println!(
        "nmpc f32 vs f64 over El Centro: largest relative difference {:.2e} ({})",
        worst.0, worst.1
    );
}
