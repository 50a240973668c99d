//! The exact core against the paper's numerical method (F·erf(a·v) with a = 1000 s/m by
//! Dormand–Prince 5(4), MATLAB's ode45) on the Table 1 sweep and its four reference cases.
//! `cargo bench -p benches --bench paper_method`; the accuracy and speed report with SciPy is
//! `cargo run --release -p benches --example paper_method_report`.

use benches::dopri5::Dopri5;
use benches::erf_model::{self, ErfModel};
use benches::reference::TABLE1_CASES;
use benches::table1_grid;
use criterion::{criterion_group, criterion_main, Criterion};
use isolator_cli::metrics::{self, Runner};
use isolator_cli::paper::published::PAPER_SMOOTHING;
use isolator_cli::sweep::{run_points, Progress};
use isolator_core::Params;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let g = table1_grid();
    let n = g.len();
    let ps: Vec<Params> = (0..n).map(|k| g.params(k).unwrap()).collect();
    let mut group = c.benchmark_group("paper_method");
    group.sample_size(10);
    group.bench_function("exact_table1_sweep_404_sequential", |b| {
        b.iter(|| {
            for p in &ps {
                black_box(metrics::run(black_box(p), None).unwrap());
            }
        })
    });
    group.bench_function("exact_table1_sweep_404_sequential_reused", |b| {
        b.iter(|| {
            let mut runner = Runner::new();
            for p in &ps {
                black_box(runner.run(black_box(p), None).unwrap());
            }
        })
    });
    group.bench_function("exact_table1_sweep_404_parallel", |b| {
        b.iter(|| black_box(run_points(&g, 0, n, None, &Progress::hidden()).unwrap()))
    });
    for id in TABLE1_CASES {
        let p = host_tests::case(id).params();
        group.bench_function(format!("exact_one_sim/{id}"), |b| {
            b.iter(|| black_box(metrics::run(black_box(&p), None).unwrap()))
        });
        let m = ErfModel::new(&p, PAPER_SMOOTHING);
        let times = m.output_times(200);
        let dp = Dopri5 { rtol: 1e-6, atol: 1e-9 };
        group.bench_function(format!("dp54_erf_a1000_rtol1e-6/{id}"), |b| {
            b.iter(|| black_box(erf_model::run(black_box(&m), &times, dp)))
        });
    }
    group.finish();
}

criterion_group!(paper_method, benches);
criterion_main!(paper_method);
