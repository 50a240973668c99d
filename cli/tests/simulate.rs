//! `isolator simulate` end to end: the CSV, the summary and every kind of bad input.

use isolator_cli::trajectory::{header, Trajectory};
use isolator_core::{Params, Simulator};
use std::path::PathBuf;
use std::process::Command;

fn isolator(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_isolator"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("isolator-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn csv_has_every_output_from_zero_to_the_stop_time_and_matches_the_core() {
    let csv = tmp("sim.csv");
    let svg = tmp("sim.svg");
    let (ok, stdout, stderr) = isolator(&[
        "simulate",
        "--backend",
        "native",
        "--set",
        "configuration=1",
        "--set",
        "F=4",
        "--stop-time",
        "7",
        "--output-interval",
        "0.25",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().next().unwrap(), header().join(","));
    assert!(text
        .lines()
        .next()
        .unwrap()
        .starts_with("time,x_base,v_base,a_base,x1,v1,a1,x2,v2,a2,friction_force,stuck,"));
    let t = Trajectory::read_csv(&csv).unwrap();
    let times = t.series("time").unwrap();
    assert_eq!(times.len(), 29);
    assert_eq!((times[0], times[28]), (0.0, 7.0));
    // The same numbers as the library, to the last bit (17 significant digits in the CSV).
    let mut p = Params::default();
    p.set("configuration", 1.0).unwrap();
    p.set("F", 4.0).unwrap();
    let mut sim = Simulator::<f64>::new(&p, 0.25).unwrap();
    for row in &t.rows[1..] {
        sim.step().unwrap();
        assert_eq!(&row[1..], &sim.outputs().to_array()[..], "t = {}", row[0]);
    }
    assert!(
        stdout.contains("peak_x1 = 9.935910") && stdout.contains("events = 6"),
        "{stdout}"
    );
    assert!(stdout.contains("dissipated_energy ="));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn default_run_ends_with_the_pulse() {
    let csv = tmp("default.csv");
    let (ok, stdout, stderr) = isolator(&["simulate", "--csv", csv.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    // Two-DOF defaults: F = 3.1, k2 = 2.5 (Table 1's optimum), peak 1.3109 of the amplitude.
    assert!(stdout.contains("(1.310937 x pulse_amplitude)"), "{stdout}");
    let t = Trajectory::read_csv(&csv).unwrap();
    let tp = Params::default().effective_pulse_duration();
    assert_eq!(t.rows.len(), 1001);
    assert!((t.last("time").unwrap() - tp).abs() < 1e-12);
}

#[test]
fn external_input_of_the_sampled_pulse_reproduces_the_internal_pulse() {
    let mut p = Params::default();
    p.set("configuration", 1.0).unwrap();
    p.set("F", 2.0).unwrap();
    let tp = p.effective_pulse_duration();
    let n = 4000;
    let input = tmp("a_in.csv");
    let mut text = String::from("time,a_in\n");
    for k in 0..=n {
        let t = tp * k as f64 / n as f64;
        let a = 5.0 * (2.0 * std::f64::consts::PI * t / tp).cos();
        text.push_str(&format!("{t:?},{a:?}\n"));
    }
    text.push_str(&format!("{:?},0\n{:?},0\n", tp * (1.0 + 1e-12), 2.0 * tp));
    std::fs::write(&input, text).unwrap();
    let (ext, int) = (tmp("ext.csv"), tmp("int.csv"));
    let stop = format!("{tp:?}");
    let common = [
        "--set",
        "configuration=1",
        "--set",
        "F=2",
        "--stop-time",
        &stop,
        "--output-interval",
    ];
    let dt = format!("{:?}", tp / 100.0);
    let (ok, _, e) = isolator(
        &[
            &["simulate"][..],
            &common,
            &[
                &dt,
                "--set",
                "excitation=0",
                "--input",
                input.to_str().unwrap(),
                "--csv",
                ext.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert!(ok, "{e}");
    let (ok, _, e) = isolator(&[&["simulate"][..], &common, &[&dt, "--csv", int.to_str().unwrap()]].concat());
    assert!(ok, "{e}");
    let (a, b) = (Trajectory::read_csv(&ext).unwrap(), Trajectory::read_csv(&int).unwrap());
    let (x_a, x_b) = (a.series("x1").unwrap(), b.series("x1").unwrap());
    let worst = x_a.iter().zip(&x_b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    // Linear interpolation of a cosine at 4000 samples a period: O((Ωh)²/8) of the amplitude.
    assert!(worst < 1e-5 * 10.0, "{worst:e}");
    assert_eq!(a.last("events"), b.last("events"));
}

/// A displacement record (`time,u`) as the input: the internal pulse's own base displacement,
/// sampled at 400 points a pulse and offset by 0.3 m, drives the base back through every
/// sample (the spline's acceleration integrated exactly by the core: to 1e-9 of the stroke,
/// measured 1.1e-14), and the masses as the internal pulse does within the spline's O(h⁴)
/// error for a smooth pulse (measured 3.4e-9 and 4.0e-9 of the stroke; bound 1e-7).
#[test]
fn a_displacement_input_moves_the_base_through_every_sample() {
    let p = Params::default();
    let tp = p.effective_pulse_duration();
    let stop = format!("{:?}", 2.0 * tp);
    let dt = format!("{:?}", tp / 400.0);
    let (int, ext, input) = (tmp("u-int.csv"), tmp("u-ext.csv"), tmp("u.csv"));
    let run = |extra: &[&str], csv: &PathBuf| {
        let args = [
            &["simulate", "--stop-time", &stop, "--output-interval", &dt][..],
            extra,
            &["--csv", csv.to_str().unwrap()],
        ];
        let (ok, _, e) = isolator(&args.concat());
        assert!(ok, "{e}");
        Trajectory::read_csv(csv).unwrap()
    };
    let internal = run(&[], &int);
    let (time, x_base) = (internal.series("time").unwrap(), internal.series("x_base").unwrap());
    let mut text = String::from("# the internal pulse's base displacement, offset by 0.3 m\ntime,u\n");
    for (t, x) in time.iter().zip(&x_base) {
        text.push_str(&format!("{t:?},{:?}\n", x + 0.3));
    }
    std::fs::write(&input, text).unwrap();
    let external = run(&["--set", "excitation=0", "--input", input.to_str().unwrap()], &ext);
    let stroke = x_base.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = |name: &str| {
        let (a, b) = (external.series(name).unwrap(), internal.series(name).unwrap());
        a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max) / stroke
    };
    let (base, x1, x2) = (worst("x_base"), worst("x1"), worst("x2"));
    eprintln!("time,u input: x_base within {base:.1e}, x1 {x1:.1e}, x2 {x2:.1e} of the stroke");
    assert!(base < 1e-9, "{base:e}");
    assert!(x1 < 1e-7 && x2 < 1e-7, "{x1:e} {x2:e}");
    assert_eq!(external.last("events"), internal.last("events"));
}

#[test]
fn bad_input_exits_non_zero_and_names_the_problem() {
    let csv = tmp("bad.csv");
    let c = csv.to_str().unwrap();
    let missing = tmp("no-such-file.csv");
    let bad_input = tmp("bad-input.csv");
    std::fs::write(&bad_input, "time,a_in\n0,1\n0.5,oops\n").unwrap();
    let (late_u, one_u, no_signal) = (tmp("late-u.csv"), tmp("one-u.csv"), tmp("no-signal.csv"));
    std::fs::write(&late_u, "time,u\n0.1,0\n0.2,0.001\n").unwrap();
    std::fs::write(&one_u, "time,u\n0,0\n").unwrap();
    std::fs::write(&no_signal, "time,v\n0,0\n1,0\n").unwrap();
    let (late_u, one_u, no_signal) = (
        late_u.to_str().unwrap(),
        one_u.to_str().unwrap(),
        no_signal.to_str().unwrap(),
    );
    let external = |path| vec!["--set", "excitation=0", "--stop-time", "1", "--input", path];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (external(late_u), "starts at time 0.1 s; it must start at 0"),
        (external(one_u), "needs at least 2 samples"),
        (external(no_signal), "expected `time,a_in` or `time,u`"),
        (vec!["--set", "foo=1"], "unknown parameter `foo`"),
        (vec!["--set", "m1=abc"], "`abc` is not a number"),
        (vec!["--set", "m1=-1"], "`m1` must be > 0"),
        (vec!["--set", "F"], "expected NAME=VALUE"),
        (vec!["--set", "static_friction_ratio=0.5"], "static_friction_ratio"),
        (vec!["--set", "configuration=3"], "`configuration` has no option 3"),
        (vec!["--set", "F=nan"], "`F` must be a finite number"),
        (vec!["--set", "excitation=0", "--stop-time", "1"], "needs --input"),
        (vec!["--input", missing.to_str().unwrap()], "--set excitation=0"),
        (
            vec![
                "--set",
                "excitation=0",
                "--stop-time",
                "1",
                "--input",
                missing.to_str().unwrap(),
            ],
            "cannot read input file",
        ),
        (
            vec![
                "--set",
                "excitation=0",
                "--stop-time",
                "1",
                "--input",
                bad_input.to_str().unwrap(),
            ],
            "a_in `oops` is not a number",
        ),
        (vec!["--output-interval", "0"], "--output-interval must be"),
        (vec!["--stop-time=-1"], "--stop-time must be"),
        (vec!["--backend", "nope"], "unknown backend `nope`"),
        (vec!["--set", "k1=0", "--set", "configuration=1"], "pulse_duration"),
    ];
    for (args, message) in cases {
        let all = [&["simulate", "--csv", c][..], &args].concat();
        let (ok, _, stderr) = isolator(&all);
        assert!(!ok, "{args:?} should fail");
        assert!(stderr.contains(message), "{args:?}: expected `{message}` in: {stderr}");
    }
}

#[test]
fn help_explains_every_option_and_parameter_with_units() {
    let (ok, stdout, _) = isolator(&["simulate", "--help"]);
    assert!(ok);
    // Each option, with the unit of what it takes.
    for (option, unit) in [
        ("--stop-time", ", s "),
        ("--output-interval", ", s "),
        ("--csv", "time,x_base"),
        ("--input", "time (s), a_in (m/s²)"),
        ("--plot", "(m) against time (s)"),
        ("--set", "SI units"),
    ] {
        let text = option_help(&stdout, option);
        assert!(text.contains(unit), "--help of {option} does not say `{unit}`: {text}");
    }
    // Every backend `--backend` accepts, with what it runs.
    let backend = option_help(&stdout, "--backend");
    for (name, description) in isolator_cli::backend::BACKENDS {
        assert!(
            backend.contains(name) && backend.contains(&description[..20]),
            "--backend help lacks {name}: {backend}"
        );
    }
    for p in isolator_core::PARAMETERS.iter() {
        assert!(stdout.contains(p.name), "{} missing from --help", p.name);
        if !p.unit.is_empty() {
            assert!(stdout.contains(&format!("[{}]", p.unit)), "unit of {}", p.name);
        }
    }
}

/// The `--help` paragraph of `option`: its line and the lines below it up to the blank line
/// that ends it, joined by spaces (clap wraps long descriptions).
fn option_help(help: &str, option: &str) -> String {
    let mut lines = help.lines().skip_while(|l| !l.trim_start().starts_with(option));
    let first = lines.next().unwrap_or_else(|| panic!("{option} missing from --help"));
    let rest = lines.take_while(|l| !l.trim().is_empty());
    std::iter::once(first)
        .chain(rest)
        .map(str::trim)
        .collect::<Vec<_>>()
        .join(" ")
}

/// Issue 21's command: a stiff set is refused by every backend before any starts, naming the
/// flag, the parameters and the numbers (it used to blame the output interval: "the step must
/// be finite and > 0 (got 0.1)"); a run too long in all names --stop-time.
#[test]
fn costly_runs_are_refused_before_any_backend_starts() {
    let csv = tmp("costly.csv");
    let stiff = [
        "--set",
        "configuration=1",
        "--set",
        "m1=1e-9",
        "--set",
        "k1=1e12",
        "--set",
        "pulse_duration=1",
    ];
    for backend in ["native", "fmu", "fmu3", "qemu-m4f", "qemu-m7"] {
        let mut args = vec![
            "simulate",
            "--backend",
            backend,
            "--stop-time",
            "1",
            "--output-interval",
            "0.1",
        ];
        args.extend(stiff);
        args.extend(["--csv", csv.to_str().unwrap()]);
        let (ok, _, err) = isolator(&args);
        assert!(!ok, "{backend}");
        for part in [
            "--output-interval 0.1 s",
            "too much work",
            "3.162e10 1/s",
            "k1 and m1",
            "6.325e9 internal steps",
        ] {
            assert!(err.contains(part), "{backend}: `{part}` not in: {err}");
        }
    }
    let mut args = vec!["simulate", "--stop-time", "1e4", "--output-interval", "1e-3"];
    args.extend(stiff);
    args.extend(["--set", "m1=1e-3", "--csv", csv.to_str().unwrap()]);
    let (ok, _, err) = isolator(&args);
    assert!(
        !ok && err.contains("--stop-time 10000 s") && err.contains("per run"),
        "{err}"
    );
}

#[test]
fn values_with_units_are_the_same_run_as_si_numbers_and_the_si_value_is_shown() {
    let run = |sets: &[&str], name: &str| {
        let csv = tmp(name);
        let mut args = vec!["simulate", "--csv", csv.to_str().unwrap()];
        for s in sets {
            args.extend(["--set", s]);
        }
        let (ok, _, stderr) = isolator(&args);
        assert!(ok, "{stderr}");
        (std::fs::read_to_string(&csv).unwrap(), stderr)
    };
    let (si, quiet) = run(&["m2=0.05", "pulse_duration=0.011", "F=2"], "si.csv");
    let (units, shown) = run(&["m2=50g", "pulse_duration=11 ms", "F=2N"], "units.csv");
    assert_eq!(units, si, "the same CSV, bit for bit");
    assert_eq!(quiet, "", "SI numbers are not repeated");
    for line in [
        "--set m2=50g: m2 = 0.05 kg",
        "--set pulse_duration=11 ms: pulse_duration = 0.011 s",
        "--set F=2N: F = 2 N",
    ] {
        assert!(shown.lines().any(|l| l == line), "no line `{line}` in:\n{shown}");
    }
    let (ok, _, stderr) = isolator(&["simulate", "--csv", tmp("bad.csv").to_str().unwrap(), "--set", "F=3kg"]);
    assert!(!ok);
    assert!(
        stderr.contains("--set F=3kg: `3kg` is not a number, nor a number in one of the units of N: N, kN, lbf"),
        "{stderr}"
    );
}
