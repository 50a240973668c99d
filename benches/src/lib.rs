//! Benchmarks live in `benches/benches/`; run `cargo bench -p benches`.
