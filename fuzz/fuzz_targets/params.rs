//! Isolator parameter files: `params.json` as `mre-sim run --params` reads it, and the
//! JSON / TOML params of `mre-sim campaign --params` (first byte selects the reader).
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use mre_sim::config::Config;

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    match sel % 3 {
        0 => {
            let mut cfg = Config::default();
            if cfg.set_params_json(text, Path::new("fuzz.json")).is_ok() {
                // Whatever was read goes through the isolator's own validation.
                let _ = cfg.isolator();
            }
        }
        1 => {
            let _ = mre_fit::campaign::parse_params_str(text, Path::new("fuzz.json"));
        }
        _ => {
            let _ = mre_fit::campaign::parse_params_str(text, Path::new("fuzz.toml"));
        }
    }
});
