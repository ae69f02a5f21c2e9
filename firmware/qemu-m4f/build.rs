//! Copies the memory map to OUT_DIR/memory.x (for cortex-m-rt's link.x) and turns the El
//! Centro AT2 record into a flash-resident `f32` array (m/s²).

use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::PathBuf;

const RECORD: &str = "../../data/elcentro/RSN6_IMPVALL.I_I-ELC180-hor1.AT2";
const G: f64 = 9.80665;

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    fs::copy("mps2-an386.ld", out.join("memory.x")).expect("copy the memory map");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=mps2-an386.ld");
    println!("cargo:rerun-if-changed={RECORD}");

    let text = fs::read_to_string(RECORD).expect("read the El Centro record");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.by_ref().take(4).collect();
    let npts_line = header.get(3).expect("AT2 header line 4");
    let npts: usize = npts_line
        .split(',')
        .next()
        .and_then(|s| s.trim().strip_prefix("NPTS="))
        .map(|s| s.trim().parse().expect("NPTS"))
        .expect("NPTS= on line 4");
    let dt: f64 = npts_line
        .split("DT=")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .map(|s| s.parse().expect("DT"))
        .expect("DT= on line 4");
    assert!(
        (dt - 0.01).abs() < 1e-12,
        "the demo assumes dt = 0.01 s, got {dt}"
    );
    let values: Vec<f64> = lines
        .flat_map(|l| l.split_whitespace())
        .map(|v| v.parse::<f64>().expect("AT2 value"))
        .collect();
    assert_eq!(values.len(), npts, "AT2: NPTS disagrees with the data");
    let mut src = String::new();
    writeln!(
        src,
        "/// El Centro 1940 ELC180 (PEER RSN 6), ground acceleration (m/s²), dt = 0.01 s."
    )
    .unwrap();
    writeln!(src, "pub static ELCENTRO: [f32; {npts}] = [").unwrap();
    for v in &values {
        let a = (v * G) as f32;
        writeln!(src, "    {a:?},").unwrap();
    }
    writeln!(src, "];").unwrap();
    fs::write(out.join("record.rs"), src).expect("write record.rs");
}
