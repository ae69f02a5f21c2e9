//! The held-out guard by content (DESIGN §9, issue 21 class 9): a record given to `tune` is
//! held out if it *is* one of the held-out bundled records, whatever it is called: by its
//! short name, by a path to the file in `data/`, or as a byte copy elsewhere (same sha256 as
//! the bundled text), or as a re-saved copy (other line ends or number formatting, but the
//! same time step and samples once parsed).

use crate::catalogue::{Bundled, RecordSet, BUNDLED};
use crate::record::GroundMotion;

pub use crate::provenance::sha256_hex;

fn held_out() -> impl Iterator<Item = &'static Bundled> {
    BUNDLED.iter().filter(|b| b.set == RecordSet::HeldOut)
}

/// The held-out bundled record that `spec` (a short name or a file path) is, if any, and
/// how it was recognised (`"name"`, `"sha256"` or `"samples"`).
pub fn find(spec: &str) -> Option<(&'static Bundled, &'static str)> {
    if let Some(b) = crate::catalogue::find(spec) {
        return (b.set == RecordSet::HeldOut).then_some((b, "name"));
    }
    let bytes = std::fs::read(spec).ok()?;
    let sum = sha256_hex(&bytes);
    if let Some(b) = held_out().find(|b| sha256_hex(b.text.as_bytes()) == sum) {
        return Some((b, "sha256"));
    }
    // A copy re-saved in another form: the same samples once parsed.
    let theirs = GroundMotion::read(std::path::Path::new(spec)).ok()?;
    held_out().find_map(|b| {
        let ours = crate::record::load_bundled(b).ok()?;
        let same = ours.accel.len() == theirs.accel.len()
            && (ours.dt - theirs.dt).abs() <= 1e-9 * ours.dt
            && ours
                .accel
                .iter()
                .zip(&theirs.accel)
                .all(|(a, b)| (a - b).abs() <= 1e-9 * a.abs().max(1e-12));
        same.then_some((b, "samples"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_copy_of_a_held_out_file_is_recognised_by_content() {
        let dir = std::env::temp_dir().join(format!("mre-held-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let b = crate::catalogue::find("elcentro").unwrap();
        let copy = dir.join("innocent.AT2");
        std::fs::write(&copy, b.text).unwrap();
        assert_eq!(find(copy.to_str().unwrap()).unwrap().1, "sha256");
        let crlf = dir.join("innocent-crlf.AT2");
        std::fs::write(&crlf, b.text.replace('\n', "\r\n")).unwrap();
        assert_eq!(find(crlf.to_str().unwrap()).unwrap().1, "samples");
        let tuning = crate::catalogue::find("sylmar-090").unwrap();
        let other = dir.join("tuning.AT2");
        std::fs::write(&other, tuning.text).unwrap();
        assert!(find(other.to_str().unwrap()).is_none());
        assert!(find("sylmar-090").is_none());
        assert_eq!(find("elcentro").unwrap().1, "name");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
