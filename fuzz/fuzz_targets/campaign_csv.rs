//! Campaign CSVs: `tests.csv` (identify) and `inverse.csv` (train); the first byte selects
//! the reader. No panic, bounded allocation, and accepted data are finite.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use mre_fit::campaign::{parse_inverse_csv, parse_tests_csv};

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else {
        return;
    };
    if sel % 2 == 0 {
        if let Ok(tests) = parse_tests_csv(rest, Path::new("tests.csv")) {
            for t in &tests {
                assert_eq!(t.time_s.len(), t.force_n.len());
                assert!(t.force_n.iter().all(|f| f.is_finite()));
            }
            let _ = mre_fit::identify::check_plausible(&tests);
        }
    } else if let Ok(rows) = parse_inverse_csv(rest, Path::new("inverse.csv")) {
        let _ = rows.len();
    }
});
