//! Workspace-level integration tests; see the `[[test]]` targets in Cargo.toml.
