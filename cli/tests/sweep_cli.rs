//! `isolator sweep`, `merge` and `optimize` through the same command-line parser as the binary.

use isolator_cli::backend;
use isolator_cli::explore::run_command_line;
use isolator_cli::scenario::Scenario;
use isolator_cli::sidecar;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isolator-sweep-tests-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn cli(args: &[&str]) -> anyhow::Result<String> {
    run_command_line(std::iter::once("isolator").chain(args.iter().copied()))
}

/// A sweep CSV as (header, rows of numbers): a plain header line and rows, nothing else.
fn read(path: &PathBuf) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert!(
        text.starts_with("index,"),
        "{}: `{}`",
        path.display(),
        text.lines().next().unwrap()
    );
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

#[test]
fn sweep_rows_are_in_grid_order_and_equal_single_simulate_runs() {
    let csv = tmp("order.csv");
    let out = cli(&[
        "sweep",
        "--set",
        "m2=0.1",
        "--sweep",
        "k2=0.4,2.5,250",
        "--sweep",
        "F=0:1.5:0.25",
        "--csv",
        csv.to_str().unwrap(),
    ])
    .unwrap();
    assert!(out.contains("wrote 21 rows"), "{out}");
    let (h, rows) = read(&csv);
    assert_eq!(&h[..3], &["index", "k2", "F"]);
    for name in isolator_cli::metrics::METRICS.iter().map(|m| m.name) {
        assert!(h.iter().any(|c| c == name), "column {name} missing");
    }
    assert_eq!(rows.len(), 3 * 7);
    let fs = [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5];
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k as f64);
        assert_eq!(r[1], [0.4, 2.5, 250.0][k / 7], "row {k}: k2 varies slowest");
        assert_eq!(r[2], fs[k % 7], "row {k}: F varies fastest");
        // The same point through `isolator simulate`'s path (native backend, 1000 output steps).
        let sets = vec!["m2=0.1".to_string(), format!("k2={}", r[1]), format!("F={}", r[2])];
        let sc = Scenario::new(&sets, None, None, None).unwrap();
        let traj = backend::create("native").unwrap().run(&sc).unwrap();
        for name in ["peak_x1", "peak_x2", "dissipated_energy"] {
            let (a, b) = (r[col(&h, name)], traj.last(name).unwrap());
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "row {k} {name}: sweep {a} simulate {b}"
            );
        }
        assert_eq!(r[col(&h, "events")], traj.last("events").unwrap(), "row {k} events");
        // Stuck fraction against the simulate trajectory's `stuck` column (1000 samples).
        let stuck = traj.series("stuck").unwrap();
        let frac = stuck[1..].iter().sum::<f64>() / (stuck.len() - 1) as f64;
        assert!(
            (r[col(&h, "stick_fraction")] - frac).abs() < 0.01,
            "row {k} stick_fraction"
        );
    }
    // Rows do not depend on scheduling: one thread gives the same file byte for byte.
    let csv1 = tmp("order1.csv");
    cli(&[
        "sweep",
        "--threads",
        "1",
        "--set",
        "m2=0.1",
        "--sweep",
        "k2=0.4,2.5,250",
        "--sweep",
        "F=0:1.5:0.25",
        "--csv",
        csv1.to_str().unwrap(),
    ])
    .unwrap();
    assert_eq!(std::fs::read(&csv).unwrap(), std::fs::read(&csv1).unwrap());
}

#[test]
fn sweep_honours_stop_time_and_plots_svg_and_png() {
    let csv = tmp("stop.csv");
    let svg = tmp("stop.svg");
    let png = tmp("stop.png");
    for plot in [&svg, &png] {
        cli(&[
            "sweep",
            "--set",
            "configuration=1",
            "--sweep",
            "F=0,4",
            "--stop-time",
            "20",
            "--csv",
            csv.to_str().unwrap(),
            "--plot",
            plot.to_str().unwrap(),
        ])
        .unwrap();
    }
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let (h, rows) = read(&csv);
    // F = 4 past the pulse: the mass ends stuck after free motion, so part of the run is stuck.
    let sf = rows[1][col(&h, "stick_fraction")];
    assert!(sf > 0.0 && sf < 1.0, "stick_fraction {sf}");
    let sc = Scenario::new(&["configuration=1".into(), "F=4".into()], Some(20.0), None, None).unwrap();
    let traj = backend::create("native").unwrap().run(&sc).unwrap();
    let a = rows[1][col(&h, "peak_x1")];
    assert!((a - traj.last("peak_x1").unwrap()).abs() < 1e-9 * a);
}

#[test]
fn shards_merge_to_the_unsharded_sweep() {
    let grid = ["--set", "m2=0.32", "--sweep", "k2=0.4,10", "--sweep", "F=0:3:0.3"];
    let whole = tmp("whole.csv");
    let mut args: Vec<&str> = vec!["sweep"];
    args.extend(grid);
    args.extend(["--csv", whole.to_str().unwrap()]);
    cli(&args).unwrap();
    let shards: Vec<PathBuf> = (1..=3).map(|i| tmp(&format!("shard{i}.csv"))).collect();
    let specs = ["1/3", "2/3", "3/3"];
    for (s, p) in specs.iter().zip(&shards) {
        let mut a: Vec<&str> = vec!["sweep"];
        a.extend(grid);
        a.extend(["--shard", s, "--csv", p.to_str().unwrap()]);
        cli(&a).unwrap();
    }
    let total: usize = shards.iter().map(|p| read(p).1.len()).sum();
    assert_eq!(total, 22);
    let merged = tmp("merged.csv");
    let m = merged.to_str().unwrap();
    // Given in any order.
    let out = cli(&[
        "merge",
        shards[2].to_str().unwrap(),
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--csv",
        m,
    ])
    .unwrap();
    assert!(out.contains("merged 3 shards, 22 rows"), "{out}");
    assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&merged).unwrap());
    // And its provenance is the unsharded sweep's.
    assert_eq!(
        std::fs::read(sidecar::path_for(&whole)).unwrap(),
        std::fs::read(sidecar::path_for(&merged)).unwrap()
    );

    // Shards that do not fit together are refused, naming the problem.
    let e = merge_error(&[&shards[0], &shards[2]]);
    assert!(e.contains("missing shard(s) 2/3"), "{e}");
    let e = merge_error(&[&shards[0], &shards[0]]);
    assert!(e.contains("given twice"), "{e}");
    let other = tmp("other.csv");
    cli(&[
        "sweep",
        "--sweep",
        "F=0,1",
        "--shard",
        "2/3",
        "--csv",
        other.to_str().unwrap(),
    ])
    .unwrap();
    let e = merge_error(&[&shards[0], &shards[1], &other]);
    assert!(e.contains("not shards of the same grid"), "{e}");
    let e = merge_error(&[&whole, &shards[0]]);
    assert!(e.contains("mixed shard counts"), "{e}");
}

/// A shard of `sets` + `sweeps` written to `name`.
fn shard(name: &str, sets: &[&str], sweeps: &[&str], spec: &str) -> PathBuf {
    let p = tmp(name);
    let mut a = vec!["sweep", "--shard", spec, "--csv", p.to_str().unwrap()];
    a.extend(sets.iter().flat_map(|s| ["--set", s]));
    a.extend(sweeps.iter().flat_map(|s| ["--sweep", s]));
    cli(&a).unwrap();
    p
}

/// merge's message for `inputs`.
fn merge_error(inputs: &[&PathBuf]) -> String {
    let out = tmp("refused.csv");
    let mut a = vec!["merge"];
    a.extend(inputs.iter().map(|p| p.to_str().unwrap()));
    a.extend(["--csv", out.to_str().unwrap()]);
    format!("{:#}", cli(&a).unwrap_err())
}

#[test]
fn merge_names_what_differs_between_shards() {
    let grid = ["k2=0.4,10", "F=0:1:0.5"];
    let a = shard("p1.csv", &["m2=0.32"], &grid, "1/2");
    // Other fixed parameters: named, with both values.
    let b = shard("p2.csv", &["m2=0.1"], &grid, "2/2");
    let e = merge_error(&[&a, &b]);
    assert!(
        e.contains("not shards of the same grid") && e.contains("parameter `m2` is 0.32"),
        "{e}"
    );
    // The same values written differently are the same grid.
    let same = shard("p2same.csv", &["m2=0.320"], &["k2=0.4,10.0", "F=0:1.0:0.5"], "2/2");
    let out = tmp("p12.csv");
    cli(&[
        "merge",
        a.to_str().unwrap(),
        same.to_str().unwrap(),
        "--csv",
        out.to_str().unwrap(),
    ])
    .unwrap();
    // Another range of a swept parameter.
    let c = shard("p3.csv", &["m2=0.32"], &["k2=0.4,10", "F=0:2:0.5"], "2/2");
    let e = merge_error(&[&a, &c]);
    assert!(e.contains("the `F` axis is `F=0:1:0.5` (3 values from 0 to 1)"), "{e}");
    // Another stop time.
    let d = tmp("p4.csv");
    cli(&[
        "sweep",
        "--set",
        "m2=0.32",
        "--sweep",
        grid[0],
        "--sweep",
        grid[1],
        "--stop-time",
        "20",
        "--shard",
        "2/2",
        "--csv",
        d.to_str().unwrap(),
    ])
    .unwrap();
    let e = merge_error(&[&a, &d]);
    assert!(
        e.contains("the stop time is the end of the pulse in") && e.contains("but 20 s in"),
        "{e}"
    );
    // Another isolator version.
    let v = shard("p5.csv", &["m2=0.32"], &grid, "2/2");
    let json = sidecar::path_for(&v);
    let text = std::fs::read_to_string(&json).unwrap();
    std::fs::write(&json, text.replace(env!("CARGO_PKG_VERSION"), "0.0.9")).unwrap();
    let e = merge_error(&[&a, &v]);
    assert!(e.contains("by isolator 0.0.9") && e.contains("one version"), "{e}");
}

#[test]
fn a_missing_or_mismatching_sidecar_is_refused_naming_the_file() {
    let grid = ["k2=0.4,10", "F=0:1:0.5"];
    let a = shard("s1.csv", &[], &grid, "1/2");
    let b = shard("s2.csv", &[], &grid, "2/2");
    let (ja, jb) = (sidecar::path_for(&a), sidecar::path_for(&b));
    assert!(ja.ends_with("s1.csv.json"), "{}", ja.display());
    let ok = std::fs::read(&jb).unwrap();
    let named = |e: &str, want: &str| {
        assert!(
            e.contains(&jb.display().to_string()),
            "`{e}` does not name {}",
            jb.display()
        );
        assert!(e.contains(want), "`{e}` does not say `{want}`");
    };
    std::fs::remove_file(&jb).unwrap();
    named(&merge_error(&[&a, &b]), "cannot read");
    std::fs::write(&jb, "{ not json").unwrap();
    named(&merge_error(&[&a, &b]), "not JSON");
    std::fs::write(&jb, r#"{"format": "something else"}"#).unwrap();
    named(&merge_error(&[&a, &b]), "not an isolator sweep provenance file");
    std::fs::write(&jb, r#"{"format": "isolator sweep", "format_version": 7}"#).unwrap();
    named(&merge_error(&[&a, &b]), "format_version Some(7)");
    std::fs::write(
        &jb,
        r#"{"format": "isolator sweep", "format_version": 1, "points": -1}"#,
    )
    .unwrap();
    named(&merge_error(&[&a, &b]), "bad provenance");
    // The sidecar of shard 1 beside shard 2: its rows are not the grid points it names.
    std::fs::copy(&ja, &jb).unwrap();
    named(&merge_error(&[&a, &b]), "line 2 of the CSV is grid point `3`, not 0");
    // The sidecar of another grid (other columns).
    let c = shard("s3.csv", &[], &["F=0:1:0.5"], "2/2");
    std::fs::copy(sidecar::path_for(&c), &jb).unwrap();
    named(&merge_error(&[&a, &b]), "does not describe");
    // A truncated CSV.
    std::fs::write(&jb, &ok).unwrap();
    let text = std::fs::read_to_string(&b).unwrap();
    std::fs::write(&b, text.lines().take(2).collect::<Vec<_>>().join("\n")).unwrap();
    let e = merge_error(&[&a, &b]);
    assert!(
        e.contains("incomplete run") && e.contains(&b.display().to_string()),
        "{e}"
    );
    // A CSV of the old layout, provenance inside.
    std::fs::write(
        &b,
        format!("# isolator sweep points=6 shard=2/2 grid: --sweep F=0,1\n{text}"),
    )
    .unwrap();
    let e = merge_error(&[&a, &b]);
    assert!(e.contains("run that sweep again"), "{e}");
}

/// The optimizer's answer as (value, objective) from its last line `NAME=VALUE METRIC=VALUE`.
fn optimum(sets: &[&str]) -> (f64, f64, String) {
    let mut a = vec!["optimize", "--minimize", "peak_x1", "--over", "F=0:10"];
    for s in sets {
        a.extend(["--set", s]);
    }
    let out = cli(&a).unwrap();
    let last = out.lines().last().unwrap().to_string();
    let words: Vec<&str> = last.split(' ').collect();
    assert_eq!(words.len(), 2, "last line `{last}`");
    let f: f64 = words[0].strip_prefix("F=").unwrap().parse().unwrap();
    let y: f64 = words[1].strip_prefix("peak_x1=").unwrap().parse().unwrap();
    assert!(out.contains("normalised: peak_x1/pulse_amplitude"), "{out}");
    (f, y, out)
}

/// (k̂, published F_opt, tolerance on it, published peak/U, tolerance on it).
type Table1Case = (&'static str, Option<f64>, f64, Option<f64>, f64);

#[test]
fn optimize_finds_the_table1_optima() {
    // (k̂, published F_opt, tolerance on F_opt, published peak/U, tolerance): the paper reads its
    // optima from curves sampled at 0.1 and quotes two digits.
    let cases: [Table1Case; 4] = [
        ("0.4", Some(0.6), 0.05, Some(1.56), 0.005),
        // The k̂ = 2.5 curve is nearly flat from 3.1 to 3.3 (0.08 % of the peak): the exact optimum is
        // at 3.26, the paper's grid point 3.1.
        ("2.5", Some(3.1), 0.2, None, 0.0),
        ("10", Some(5.3), 0.05, None, 0.0),
        ("250", None, 0.0, Some(0.99), 0.01),
    ];
    for (k, fp, ftol, yp, ytol) in cases {
        let (f, y, out) = optimum(&[&format!("k2={k}"), "m2=0.1"]);
        if let Some(fp) = fp {
            assert!((f - fp).abs() <= ftol, "k̂ = {k}: F_opt {f}, paper {fp}\n{out}");
            // Ours is at least as good as the published optimum in the exact model.
            let p = isolator_cli::paper::analysis::tdof(k.parse().unwrap(), 0.1, fp).unwrap();
            let at_pub = isolator_cli::metrics::run(&p, None).unwrap().peak_x1;
            assert!(y <= at_pub + 1e-12, "k̂ = {k}: {y} > {at_pub} at the published F_opt");
        }
        if let Some(yp) = yp {
            assert!(
                (y / 10.0 - yp).abs() <= ytol,
                "k̂ = {k}: peak/U {}, paper {yp}\n{out}",
                y / 10.0
            );
        }
        // Refined to its tolerance (1e-4): no point of a fine scan around it is lower.
        let mut g = isolator_cli::grid::Grid::new(
            &[format!("k2={k}")],
            &[format!("F={}:{}:0.00002", f - 0.001, f + 0.001)],
        )
        .unwrap();
        g.base.m2 = 0.1;
        let fine = isolator_cli::sweep::run_points(&g, 0, g.len(), None, &indicatif_hidden()).unwrap();
        let best = fine.iter().map(|m| m.peak_x1).fold(f64::INFINITY, f64::min);
        assert!(y <= best + 1e-6 * best, "k̂ = {k}: optimum {y} but {best} nearby");
    }
    // The single-DOF benchmark: F_opt = 4, peak 0.99 (section 3).
    let (f, y, _) = optimum(&["configuration=1"]);
    assert!(
        (f - 4.0).abs() < 0.1 && (y / 10.0 - 0.99).abs() < 0.005,
        "SDOF F_opt {f} peak {y}"
    );
}

fn indicatif_hidden() -> isolator_cli::sweep::Progress {
    isolator_cli::sweep::Progress::hidden()
}

#[test]
fn optimize_reports_a_flat_floor_by_its_left_edge() {
    // stick_fraction is 1 (stuck for the whole pulse) for every F above the full-stick friction.
    let out = cli(&[
        "optimize",
        "--minimize",
        "events",
        "--over",
        "F=1:10",
        "--set",
        "configuration=1",
        "--tol",
        "1e-4",
    ])
    .unwrap();
    assert!(out.contains("flat floor"), "{out}");
    let last = out.lines().last().unwrap();
    let f: f64 = last
        .split(' ')
        .next()
        .unwrap()
        .strip_prefix("F=")
        .unwrap()
        .parse()
        .unwrap();
    // The SDOF sticks for the whole pulse from F = 5 exactly (the peak inertial load).
    assert!((f - 5.0).abs() < 2e-4, "{out}");
    assert!(last.ends_with("events=0.000000000"), "{last}");
}

#[test]
fn bad_input_is_refused_with_a_message_naming_the_problem() {
    let csv = tmp("bad.csv");
    let c = csv.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["sweep", "--sweep", "Fx=0:1:0.1", "--csv", c],
            "unknown parameter `Fx`",
        ),
        (
            &["sweep", "--set", "kk=1", "--sweep", "F=0:1:0.1", "--csv", c],
            "unknown parameter `kk`",
        ),
        (
            &["sweep", "--sweep", "F=1:0:0.1", "--csv", c],
            "bad range, STOP 0 is below START 1",
        ),
        (
            &["sweep", "--sweep", "F=0:1:0", "--csv", c],
            "bad range, STEP must be > 0",
        ),
        (&["sweep", "--sweep", "F=0:1", "--csv", c], "a range is START:STOP:STEP"),
        (
            &["sweep", "--sweep", "F=0:x:0.1", "--csv", c],
            "STOP `x` is not a number",
        ),
        (
            &["sweep", "--sweep", "F=-1,2", "--csv", c],
            "parameter `F` must be >= 0",
        ),
        (
            &["sweep", "--sweep", "F=0,1", "--sweep", "F=2", "--csv", c],
            "`F` is swept twice",
        ),
        (
            &["sweep", "--sweep", "F=0,1", "--shard", "0/3", "--csv", c],
            "bad shard, I must be between 1 and N = 3",
        ),
        (
            &["sweep", "--sweep", "F=0,1", "--shard", "4/3", "--csv", c],
            "bad shard, I must be between 1 and N = 3",
        ),
        (
            &["sweep", "--sweep", "F=0,1", "--shard", "1/0", "--csv", c],
            "bad shard, N must be >= 1",
        ),
        (
            &["sweep", "--sweep", "F=0,1", "--shard", "two", "--csv", c],
            "--shard `two`: expected I/N",
        ),
        (
            &["sweep", "--sweep", "F=0,1", "--stop-time=-1", "--csv", c],
            "--stop-time must be",
        ),
        (
            &["sweep", "--backend", "fmu", "--sweep", "F=0,1", "--csv", c],
            "sweep supports --backend native",
        ),
        (
            &["sweep", "--sweep", "F=0,1", "--plot-y", "peak_x9", "--csv", c],
            "--plot-y `peak_x9`: unknown metric",
        ),
        (
            &["sweep", "--sweep", "m2=0,1", "--csv", c],
            "parameter `m2` must be > 0",
        ),
        (&["sweep", "--sweep", "F=0,1"], "--csv"),
        (
            &["optimize", "--minimize", "peak", "--over", "F=0:10"],
            "--minimize `peak`: unknown metric",
        ),
        (
            &["optimize", "--minimize", "peak_x1", "--over", "G=0:10"],
            "unknown parameter `G`",
        ),
        (
            &["optimize", "--minimize", "peak_x1", "--over", "F=5:1"],
            "bad range, HI 1 must be above LO 5",
        ),
        (
            &["optimize", "--minimize", "peak_x1", "--over", "F=0-10"],
            "bad range, expected LO:HI",
        ),
        (
            &["optimize", "--minimize", "peak_x1", "--over", "F=0:10", "--scan", "2"],
            "--scan must be >= 3",
        ),
        (
            &["optimize", "--minimize", "peak_x1", "--over", "F=0:10", "--tol", "0"],
            "--tol must be",
        ),
        (
            &["merge", "/nonexistent/a.csv", "--csv", c],
            "cannot read /nonexistent/a.csv",
        ),
        (&["paper", "--out", c, "--df", "0"], "--df must be"),
    ];
    for (args, want) in cases {
        let e = cli(args).expect_err(&format!("{args:?} should fail"));
        let msg = format!("{e:#}");
        assert!(msg.contains(want), "{args:?}: message `{msg}` does not name `{want}`");
    }
    // A CSV that is not a sweep's: it has no provenance beside it.
    std::fs::write(&csv, "time,x1\n0,0\n").unwrap();
    let _ = std::fs::remove_file(sidecar::path_for(&csv));
    let e = cli(&["merge", c, "--csv", tmp("m.csv").to_str().unwrap()]).unwrap_err();
    assert!(format!("{e:#}").contains("cannot read /"), "{e:#}");
    assert!(format!("{e:#}").contains("bad.csv.json"), "{e:#}");
}
