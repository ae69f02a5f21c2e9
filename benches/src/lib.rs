//! Benchmarks live in `benches/benches/`; this crate only hosts them. "DESIGN §n" in them
//! means section n of the project's design document, `docs/design.md`.
