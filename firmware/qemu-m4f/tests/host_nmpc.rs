//! The host twin of the `nmpc` firmware (`src/bin/nmpc_demo.rs`): the same no_std closed loop
//! over the whole El Centro record, built for the host.
//!
//! - Without the `std` feature (the same `libm` as on the MCU) its summary, hash included,
//!   must be the one committed in `expected-summary-nmpc.txt`, which `make firmware` also
//!   requires of the QEMU run: host and MCU print the identical hash.
//! - The `f32` controller and plant against the same loop in `f64` (the host's float type):
//!   the peaks (floor accelerations, stroke, current) within a relative [`PEAK_TOLERANCE`],
//!   the RMS figures (floor accelerations, current) within [`RMS_TOLERANCE`], no QP failure
//!   in either. The RMS figures are the looser: the last bits of `f32` (libm or the
//!   platform's maths) move the currents of the calmer part of the record more than those of
//!   the strong shaking that sets the peaks.

use mre_fw_qemu::{nmpc_by_value, print_summary_as, run_with, NoProbe, Summary, ELCENTRO};

/// Relative agreement asked of the `f32` run's peaks against the `f64` run's. Measured: below
/// the 4 printed decimals (< 1e-5) with `libm` and with the platform's maths.
const PEAK_TOLERANCE: f64 = 1e-3;
/// Relative agreement asked of the `f32` run's RMS figures against the `f64` run's. Measured
/// (after issue 26's second round, the peak term off): 7.2e-3 with `libm` (the MCU's build,
/// floor-1 RMS acceleration), 1.44e-2 with the platform's maths (`--features std`: RMS current
/// 1.0165 vs 1.0021 A; the currents of the calm part of the record); after the third round
/// (cheaper linearisation and factorisation): 7.77e-3 with `libm`, 7.17e-3 with the
/// platform's maths; README "Firmware".
const RMS_TOLERANCE: f64 = 2e-2;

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
        ("peak_stroke", a.peak_stroke, b.peak_stroke, PEAK_TOLERANCE),
        (
            "peak_current",
            a.peak_current,
            b.peak_current,
            PEAK_TOLERANCE,
        ),
        ("rms_current", a.rms_current, b.rms_current, RMS_TOLERANCE),
    ];
    for i in 0..mre_fw_qemu::FLOORS {
        figures.push((
            "peak_accel",
            a.peak_accel[i],
            b.peak_accel[i],
            PEAK_TOLERANCE,
        ));
        figures.push(("rms_accel", a.rms_accel[i], b.rms_accel[i], RMS_TOLERANCE));
    }
    let mut worst = (0.0f64, "");
    for (what, x, y, tol) in figures {
        let rel = (f64::from(x) - f64::from(y)).abs() / f64::from(y).abs().max(1e-12);
        if rel > worst.0 {
            worst = (rel, what);
        }
        assert!(
            rel <= tol,
            "{what}: f32 {x} vs f64 {y} (relative {rel:.3e} > {tol})"
        );
    }
    println!(
        "nmpc f32 vs f64 over El Centro: largest relative difference {:.2e} ({})",
        worst.0, worst.1
    );
}
