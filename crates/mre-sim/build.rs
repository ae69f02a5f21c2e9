//! Build script: records the git commit the binary is built from (for the reports'
//! provenance) as `MRE_GIT_COMMIT`, with `-dirty` when the tree has changes. Outside a git
//! checkout (a published crate, the Python sdist) the variable is not set and the reports say
//! "unknown".

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?;
    let s = s.trim();
    (!s.is_empty()).then(|| s.to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=MRE_GIT_COMMIT");
    if let Some(commit) = git(&["rev-parse", "--short=12", "HEAD"]) {
        let dirty = git(&["status", "--porcelain", "--untracked-files=no"]).is_some();
        let suffix = if dirty { "-dirty" } else { "" };
        println!("cargo:rustc-env=MRE_GIT_COMMIT={commit}{suffix}");
        // Rebuild when HEAD moves (a commit, a checkout) in this worktree.
        for p in ["HEAD", "logs/HEAD", "index"] {
            if let Some(path) = git(&["rev-parse", "--git-path", p]) {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
}
