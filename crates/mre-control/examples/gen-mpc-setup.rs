//! Writes `src/mpc/default_setup.rs` (the MPC setup as f32 constants) to stdout:
//! `cargo run -p mre-control --example gen-mpc-setup > crates/mre-control/src/mpc/default_setup.rs`.

fn main() {
    match mre_control::mpc::codegen::default_setup_source() {
        Ok(s) => print!("{s}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
