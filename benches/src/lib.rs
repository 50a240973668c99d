//! The benchmarks' shared parts: the paper's numerical method (a Dormand–Prince 5(4) on the
//! erf-smoothed model), the Table 1 reference cases, the SciPy results and timing helpers.
//! The criterion benchmarks live in `benches/benches/` (`cargo bench -p benches`); the
//! comparison report of the exact core against the paper's method is the example
//! `cargo run --release -p benches --example paper_method_report`.

pub mod dopri5;
pub mod erf_model;
pub mod reference;
pub mod scipy;
pub mod timing;

use isolator_cli::grid::Grid;
use isolator_cli::paper::published::{K_RATIOS, TABLE1_MASS_RATIO};

/// The Table 1 sweep: k̂ ∈ {0.4, 2.5, 10, 250} (slowest) × F̂ from 0 to 10 in steps of 0.1,
/// μ = 0.1, one pulse each.
pub fn table1_grid() -> Grid {
    let k2: Vec<String> = K_RATIOS.iter().map(f64::to_string).collect();
    Grid::new(
        &[format!("m2={TABLE1_MASS_RATIO}")],
        &[format!("k2={}", k2.join(",")), "F=0:10:0.1".to_string()],
    )
    .expect("the Table 1 grid is valid")
}
