//! Whole files or none (issue 21, class 11): an output is written under a temporary name in
//! its folder and renamed to its own name once complete, so that a full disk or a failed
//! write leaves no truncated file under the real name.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The temporary name of `path`: `.<name>.tmp` beside it.
pub fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// Calls `write` on the temporary name of `path`, then renames it to `path`; on failure the
/// temporary file is removed and the error names `path`.
pub fn write_with(path: &Path, write: impl FnOnce(&Path) -> std::io::Result<()>) -> Result<()> {
    let tmp = temp_name(path);
    let done = write(&tmp).and_then(|()| std::fs::rename(&tmp, path));
    done.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::write(path, e)
    })
}

/// Writes `text` to `path` through its temporary name (see [`write_with`]).
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_with(path, |tmp| std::fs::write(tmp, text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_nothing_and_a_good_one_the_file() {
        let dir = std::env::temp_dir().join(format!("mre-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.csv");
        let e = write_with(&p, |tmp| {
            std::fs::write(tmp, "half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("x.csv"), "{e}");
        assert!(!p.exists() && !temp_name(&p).exists());
        write_with(&p, |tmp| std::fs::write(tmp, "whole")).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "whole");
        assert!(!temp_name(&p).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
