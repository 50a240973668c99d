//! The built FMUs in the importers users have: fmpy (validate_fmu, simulate_fmu of the default
//! experiment, of every reference case, and through the input `a_in`), libcosim and ecos
//! (agree with fmpy), fmi-rs (parses the model description, steps it) and fmi-sim — each
//! compared with the native core on the same communication grid. The FMI 3.0 FMU likewise in
//! fmpy (also with early return at stick-slip transitions), ecos, fmi-rs and fmi-sim, and
//! against the FMI 2.0 FMU. Model Exchange through fmpy (CVode, Euler) and fmi-sim (Euler)
//! against the references.
//! Needs `cargo xtask fmu`, the venv and fmi-sim (`cargo xtask test` provides all three).

mod fmu_common;

use fmu_common::*;
use fmu_description::paths::Fmi;
use isolator_core::{Excitation, Params};
use std::process::Command;

/// Agreement with the native core the issue asks for (relative to each column's peak).
const TOL: f64 = 1e-12;

struct Job {
    id: String,
    params: Params,
    /// Only the values that differ from the defaults are passed as start values.
    sets: Vec<(&'static str, f64)>,
    stop: f64,
    h: f64,
    /// a_in samples at the communication points, and whether fmpy passes their slopes.
    input: Option<(Vec<f64>, bool)>,
    /// FMI 3.0: ask for early return at stick-slip transitions.
    early: bool,
    /// The input F_command at the communication points (with friction_source = 1).
    command: Option<Vec<f64>>,
}

fn job_json(j: &Job) -> String {
    let sets: Vec<String> = j.sets.iter().map(|(k, v)| format!("\"{k}\": {v:?}")).collect();
    let list = |xs: &[f64]| xs.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",");
    let signals: Vec<String> = [
        ("a_in", j.input.as_ref().map(|i| &i.0)),
        ("F_command", j.command.as_ref()),
    ]
    .into_iter()
    .filter_map(|(name, xs)| xs.map(|xs| format!("\"{name}\": [{}]", list(xs))))
    .collect();
    let input = if signals.is_empty() {
        "null".to_string()
    } else {
        format!("{{\"time\": [{}], {}}}", list(&grid(j.stop, j.h)), signals.join(", "))
    };
    format!(
        "{{\"id\": \"{}\", \"start_values\": {{{}}}, \"stop_time\": {:?}, \"output_interval\": {:?}, \"input\": {input}, \"derivatives\": {}, \"early_return\": {}}}",
        j.id,
        sets.join(", "),
        j.stop,
        j.h,
        j.input.as_ref().is_some_and(|i| i.1),
        j.early
    )
}

fn sets_of(p: &Params) -> Vec<(&'static str, f64)> {
    let d = Params::default();
    isolator_core::PARAMETERS
        .iter()
        .enumerate()
        .filter(|(i, _)| p.get_index(*i) != d.get_index(*i))
        .map(|(i, info)| (info.name, p.get_index(i).unwrap()))
        .collect()
}

fn run_importer(mode: &str, jobs: &[Job], dir: &std::path::Path) {
    run_importer_on(mode, &fmu(), jobs, dir)
}

fn run_importer_on(mode: &str, fmu: &std::path::Path, jobs: &[Job], dir: &std::path::Path) {
    let list: Vec<String> = jobs.iter().map(job_json).collect();
    run_jobs_on(mode, fmu, &list, dir)
}

/// Runs the importer script's `mode` on `fmu` with the jobs `list` (JSON objects).
fn run_jobs_on(mode: &str, fmu: &std::path::Path, list: &[String], dir: &std::path::Path) {
    let path = dir.join(format!("jobs_{mode}.json"));
    std::fs::write(&path, format!("[{}]", list.join(",\n"))).unwrap();
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("python/fmu_importers.py");
    let out = Command::new(python())
        .arg(&script)
        .arg(mode)
        .arg(fmu)
        .arg(&path)
        .arg(dir)
        .output()
        .expect("cannot start the venv's python");
    assert!(
        out.status.success(),
        "{mode} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{}", String::from_utf8_lossy(&out.stdout).trim());
}

/// Versed-sine acceleration pulse sampled at the grid: a(t) = A·cos(2πt/T) for t ≤ T, 0 after.
fn versed_sine_acceleration(times: &[f64], amp: f64, tp: f64) -> Vec<f64> {
    let w = 2.0 * std::f64::consts::PI / tp;
    times
        .iter()
        .map(|&t| if t <= tp { amp * (w * t).cos() } else { 0.0 })
        .collect()
}

fn jobs() -> Vec<Job> {
    let mut jobs = vec![Job {
        id: "default_experiment".into(),
        params: Params::default(),
        sets: vec![],
        stop: 10.0,
        h: 0.01,
        input: None,
        early: false,
        command: None,
    }];
    for c in host_tests::cases() {
        let p = c.params();
        jobs.push(Job {
            id: c.id.clone(),
            sets: sets_of(&p),
            params: p,
            stop: c.stop_time,
            h: c.output_interval,
            input: None,
            early: false,
            command: None,
        });
    }
    // The same pulse's acceleration as an input signal, held and ramped.
    let mut p = Params::default();
    p.set("excitation", 0.0).unwrap();
    let tp = Params::default().effective_pulse_duration();
    let (stop, h) = (1.5 * tp, tp / 400.0);
    let a = versed_sine_acceleration(
        &grid(stop, h),
        0.5 * 10.0 * (2.0 * std::f64::consts::PI / tp).powi(2),
        tp,
    );
    for (id, ramp) in [("a_in_held", false), ("a_in_ramped", true)] {
        jobs.push(Job {
            id: id.into(),
            sets: sets_of(&p),
            params: p,
            stop,
            h,
            input: Some((a.clone(), ramp)),
            early: false,
            command: None,
        });
    }
    jobs
}

fn native_of(j: &Job) -> Vec<Vec<f64>> {
    let times = grid(j.stop, j.h);
    match &j.input {
        None => native(&j.params, &times, |_, _| (0.0, 0.0)),
        Some((a, ramp)) => {
            let at = |t: f64| a[times.iter().position(|&x| x == t).unwrap()];
            let ramp = *ramp;
            native(&j.params, &times, move |t0, t1| {
                if ramp {
                    (at(t0), at(t1))
                } else {
                    (at(t0), at(t0))
                }
            })
        }
    }
}

#[test]
fn fmpy_validates_and_matches_native() {
    let dir = tempfile::tempdir().unwrap();
    let jobs = jobs();
    run_importer("fmpy", &jobs, dir.path());
    let mut worst: f64 = 0.0;
    for j in &jobs {
        assert_eq!(j.params.excitation == Excitation::External, j.input.is_some());
        let got = read_csv(&dir.path().join(format!("fmpy_{}.csv", j.id)));
        let want = native_of(j);
        let d = max_rel_diff(&got, &want);
        eprintln!(
            "fmpy {:<22} rows {:>5}  max rel diff vs native {d:.2e}",
            j.id,
            got.len()
        );
        assert!(d <= TOL, "{}: fmpy differs from native by {d:e}", j.id);
        worst = worst.max(d);
    }
    eprintln!(
        "fmpy: {} runs, max relative difference vs native {worst:.2e}",
        jobs.len()
    );
}

/// Semi-active friction as an importer drives it: fmpy's input signal on `F_command` (with
/// `friction_source` = 1) in both FMUs, against the core's `set_friction` at the same
/// communication points. The command switches between sticking and sliding levels.
#[test]
fn fmpy_drives_the_friction_command_like_the_core() {
    let dir = tempfile::tempdir().unwrap();
    let p = Params::default();
    let (stop, h) = (8.0, 0.01);
    let times = grid(stop, h);
    let command: Vec<f64> = times
        .iter()
        .map(|t| [3.1, 0.4, 6.0, 1.5][(t / 2.0) as usize % 4])
        .collect();
    let job = Job {
        id: "semi_active".into(),
        params: p,
        sets: vec![("friction_source", 1.0)],
        stop,
        h,
        input: None,
        early: false,
        command: Some(command.clone()),
    };
    let mut sim = isolator_core::Simulator::<f64>::new(&Params { F: command[0], ..p }, h).unwrap();
    // fmpy sets the input at each communication point before the step from it, and records the
    // outputs after the step, before the next point's input.
    let row = |sim: &isolator_core::Simulator<f64>, t: f64| [&[t][..], &sim.outputs().to_array()].concat();
    let mut want = vec![row(&sim, 0.0)];
    for k in 1..times.len() {
        sim.set_friction(command[k - 1]).unwrap();
        sim.advance(times[k] - times[k - 1], 0.0, 0.0).unwrap();
        want.push(row(&sim, times[k]));
    }
    assert!(sim.outputs().events >= 4, "the command makes it stick and slide");
    for mode in ["fmpy", "fmpy3"] {
        let fmu = if mode == "fmpy" { fmu() } else { fmu3() };
        run_importer_on(mode, &fmu, std::slice::from_ref(&job), dir.path());
        let got = read_csv(&dir.path().join(format!("{mode}_semi_active.csv")));
        let d = max_rel_diff(&got, &want);
        eprintln!("{mode} semi_active: {} rows, max rel diff vs native {d:.2e}", got.len());
        assert!(d <= TOL, "{mode}: {d:e}");
    }
}

#[test]
fn libcosim_and_ecos_agree_with_fmpy_and_native() {
    let dir = tempfile::tempdir().unwrap();
    // Steps exact in nanoseconds (libcosim's time unit).
    let mut jobs = vec![];
    for (id, sets) in [
        ("tdof_k2.5_F3.1", vec![("k2", 2.5), ("F", 3.1)]),
        ("sdof_F4", vec![("configuration", 1.0), ("F", 4.0)]),
        ("tdof_k0.4_F0.6_c", vec![("k2", 0.4), ("F", 0.6), ("c1", 0.05)]),
    ] {
        let mut p = Params::default();
        for (k, v) in &sets {
            p.set(k, *v).unwrap();
        }
        jobs.push(Job {
            id: id.into(),
            params: p,
            sets,
            stop: 8.0,
            h: 0.01,
            input: None,
            early: false,
            command: None,
        });
    }
    run_importer("fmpy", &jobs, dir.path());
    run_importer("libcosim", &jobs, dir.path());
    run_importer("ecos", &jobs, dir.path());
    for j in &jobs {
        let fmpy = read_csv(&dir.path().join(format!("fmpy_{}.csv", j.id)));
        let want = native_of(j);
        for tool in ["libcosim", "ecos"] {
            let got = read_csv(&dir.path().join(format!("{tool}_{}.csv", j.id)));
            // These record after each step: the rows of t = h, 2h, ...
            assert_eq!(got.len(), fmpy.len() - 1, "{tool} {}: number of steps", j.id);
            for (g, f) in got.iter().zip(&fmpy[1..]) {
                assert!((g[0] - f[0]).abs() < 1e-9, "{tool} {}: time {} vs {}", j.id, g[0], f[0]);
            }
            let strip = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> {
                rows.iter()
                    .map(|r| std::iter::once(0.0).chain(r[1..].iter().copied()).collect())
                    .collect()
            };
            let d_fmpy = max_rel_diff(&strip(&got), &strip(&fmpy[1..]));
            let d_native = max_rel_diff(&strip(&got), &strip(&want[1..]));
            eprintln!("{tool:<8} {:<18} vs fmpy {d_fmpy:.2e}, vs native {d_native:.2e}", j.id);
            assert!(
                d_fmpy <= TOL && d_native <= TOL,
                "{tool} {}: {d_fmpy:e} / {d_native:e}",
                j.id
            );
        }
    }
}

#[test]
fn fmi_rs_parses_and_steps_the_fmu() {
    use fmi::fmi2::import::Fmi2Import;
    use fmi::fmi2::instance::{CoSimulation, Common};
    use fmi::traits::FmiImport;

    let import: Fmi2Import = fmi::import::from_path(fmu()).expect("fmi-rs cannot import the FMU");
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.guid, friction_isolator::model_description::guid());
    let names: Vec<String> = md.model_variables.variables.iter().map(|v| v.name.clone()).collect();
    for v in friction_isolator::model_description::fmi2_variables() {
        assert!(names.iter().any(|n| n == v.name), "fmi-rs does not see `{}`", v.name);
    }
    assert!(!names.iter().any(|n| n == "early_return_at_events"), "FMI 3.0 only");
    let mut inst = import.instantiate_cs("fmi-rs", false, true).expect("instantiate");
    let p = Params::default();
    let h = 0.01;
    let times = grid(10.0, h);
    inst.setup_experiment(None, 0.0, Some(10.0)).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let vrs: Vec<u32> = isolator_core::OUTPUTS
        .iter()
        .map(|o| friction_isolator::variables::by_name(o.name).unwrap().vr)
        .collect();
    let mut rows = vec![];
    let mut v = vec![0.0; vrs.len()];
    inst.get_real(&vrs, &mut v).unwrap();
    rows.push(std::iter::once(0.0).chain(v.iter().copied()).collect::<Vec<f64>>());
    for w in times.windows(2) {
        inst.do_step(w[0], w[1] - w[0], true).unwrap();
        inst.get_real(&vrs, &mut v).unwrap();
        rows.push(std::iter::once(w[1]).chain(v.iter().copied()).collect());
    }
    let d = max_rel_diff(&rows, &native(&p, &times, |_, _| (0.0, 0.0)));
    eprintln!("fmi-rs: {} steps, max rel diff vs native {d:.2e}", times.len() - 1);
    assert!(d <= TOL);
}

#[test]
fn cli_fmu_backend_writes_what_native_writes() {
    use isolator_cli::backend::create;
    use isolator_cli::scenario::Scenario;
    std::env::set_var(Fmi::V2.env_var(), fmu());
    let input = std::env::temp_dir().join(format!("fmu_cli_input_{}.csv", std::process::id()));
    std::fs::write(&input, "time,a_in\n0,0\n1,3\n2,-1\n3,0\n").unwrap();
    /// `--set`s, stop time, output interval, input CSV.
    type Case<'a> = (Vec<String>, Option<f64>, Option<f64>, Option<&'a std::path::Path>);
    let cases: Vec<Case> = vec![
        (vec!["F=3.1".into()], None, None, None),
        (vec!["configuration=1".into(), "F=4".into()], None, None, None),
        (vec!["excitation=0".into()], Some(4.0), Some(0.5), Some(input.as_path())),
    ];
    for (sets, stop, h, inp) in cases {
        let sc = Scenario::new(&sets, stop, h, inp).unwrap();
        let native = create("native").unwrap().run(&sc).unwrap();
        let fmu = create("fmu").unwrap().run(&sc).unwrap();
        assert_eq!(native.rows.len(), fmu.rows.len());
        let to_vec =
            |t: &isolator_cli::trajectory::Trajectory| -> Vec<Vec<f64>> { t.rows.iter().map(|r| r.to_vec()).collect() };
        let d = max_rel_diff(&to_vec(&fmu), &to_vec(&native));
        eprintln!(
            "cli --backend fmu {sets:?}: {} rows, max rel diff vs native {d:.2e}",
            fmu.rows.len()
        );
        assert!(d <= TOL, "{sets:?}: {d:e}");
    }
    let _ = std::fs::remove_file(&input);
}

/// Splits an early-return run into the rows at the communication points `times` and the
/// times of the extra rows (the early returns).
fn split_early(rows: &[Vec<f64>], times: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut grid_rows = vec![];
    let mut extra = vec![];
    let mut k = 0;
    for r in rows {
        if k < times.len() && (r[0] - times[k]).abs() <= 1e-12 * times[k].abs().max(1.0) {
            grid_rows.push(r.clone());
            k += 1;
        } else {
            extra.push(r[0]);
        }
    }
    assert_eq!(k, times.len(), "not every communication point recorded");
    (grid_rows, extra)
}

#[test]
fn fmpy_validates_and_runs_the_fmi3_fmu_like_fmi2_and_native_with_and_without_early_return() {
    let dir = tempfile::tempdir().unwrap();
    // FMI 3.0 has no input derivatives: the held input only.
    let plain: Vec<Job> = jobs().into_iter().filter(|j| j.id != "a_in_ramped").collect();
    run_importer("fmpy", &plain, dir.path());
    let mut all: Vec<Job> = plain;
    for c in host_tests::cases() {
        let p = c.params();
        all.push(Job {
            id: format!("{}_early", c.id),
            sets: sets_of(&p),
            params: p,
            stop: c.stop_time,
            h: c.output_interval,
            input: None,
            early: true,
            command: None,
        });
    }
    run_importer_on("fmpy3", &fmu3(), &all, dir.path());
    let (mut worst_native, mut worst_fmi2, mut worst_event) = (0.0f64, 0.0f64, 0.0f64);
    let mut n_early = 0;
    for j in &all {
        let got = read_csv(&dir.path().join(format!("fmpy3_{}.csv", j.id)));
        if !j.early {
            let want = native_of(j);
            let fmi2 = read_csv(&dir.path().join(format!("fmpy_{}.csv", j.id)));
            let (dn, d2) = (max_rel_diff(&got, &want), max_rel_diff(&got, &fmi2));
            eprintln!(
                "fmpy3 {:<22} rows {:>5}  vs native {dn:.2e}, vs FMI 2.0 {d2:.2e}",
                j.id,
                got.len()
            );
            assert!(
                dn <= TOL && d2 <= TOL,
                "{}: FMI 3.0 differs: native {dn:e}, FMI 2.0 {d2:e}",
                j.id
            );
            worst_native = worst_native.max(dn);
            worst_fmi2 = worst_fmi2.max(d2);
            continue;
        }
        let times = grid(j.stop, j.h);
        let (rows, early) = split_early(&got, &times);
        let (native_ev, native_rows) = native_events(&j.params, &times);
        // An early return within rounding of a communication point is that point's row in fmpy.
        let on_grid = |t: f64| times.iter().any(|x| (x - t).abs() <= 1e-12 * x.abs().max(1.0));
        let inside: Vec<f64> = native_ev.iter().filter(|e| e.1 && !on_grid(e.0)).map(|e| e.0).collect();
        assert_eq!(
            early.len(),
            inside.len(),
            "{}: early returns {early:?} vs native {inside:?}",
            j.id
        );
        for (a, b) in early.iter().zip(&inside) {
            assert!(
                (a - b).abs() <= EVENT_TOL,
                "{}: early return at {a} vs native event {b}",
                j.id
            );
            worst_event = worst_event.max((a - b).abs());
        }
        let dn = max_rel_diff(&rows, &native_rows).max(max_rel_diff(&rows, &native_of(j)));
        eprintln!(
            "fmpy3 {:<22} {} early returns, rows vs native {dn:.2e}",
            j.id,
            early.len()
        );
        assert!(dn <= TOL, "{}: {dn:e}", j.id);
        worst_native = worst_native.max(dn);
        n_early += early.len();
    }
    eprintln!(
        "fmpy3: {} runs, max rel diff vs native {worst_native:.2e}, vs FMI 2.0 {worst_fmi2:.2e}; \
         {n_early} early returns, max |time - native event| {worst_event:.2e} s",
        all.len()
    );
}

/// Agreement of early-return times with the native event times (s).
const EVENT_TOL: f64 = 1e-9;

#[test]
fn ecos_runs_the_fmi3_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let mut jobs = vec![];
    for (id, sets) in [
        ("tdof_k2.5_F3.1", vec![("k2", 2.5), ("F", 3.1)]),
        ("sdof_F4", vec![("configuration", 1.0), ("F", 4.0)]),
    ] {
        let mut p = Params::default();
        for (k, v) in &sets {
            p.set(k, *v).unwrap();
        }
        jobs.push(Job {
            id: id.into(),
            params: p,
            sets,
            stop: 8.0,
            h: 0.01,
            input: None,
            early: false,
            command: None,
        });
    }
    run_importer_on("ecos", &fmu3(), &jobs, dir.path());
    for j in &jobs {
        let got = read_csv(&dir.path().join(format!("ecos_{}.csv", j.id)));
        let want = native_of(j);
        assert_eq!(got.len(), want.len() - 1, "ecos {}: number of steps", j.id);
        let strip = |rows: &[Vec<f64>]| -> Vec<Vec<f64>> {
            rows.iter()
                .map(|r| std::iter::once(0.0).chain(r[1..].iter().copied()).collect())
                .collect()
        };
        let d = max_rel_diff(&strip(&got), &strip(&want[1..]));
        eprintln!("ecos FMI 3.0 {:<18} vs native {d:.2e}", j.id);
        assert!(d <= TOL, "ecos FMI 3.0 {}: {d:e}", j.id);
    }
}

#[test]
fn fmi_rs_validates_and_steps_the_fmi3_fmu_with_early_return() {
    use fmi::fmi3::import::Fmi3Import;
    use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet};
    use fmi::traits::FmiImport;

    let import: Fmi3Import = fmi::import::from_path(fmu3()).expect("fmi-rs cannot import the FMI 3.0 FMU");
    let md = import.model_description();
    assert_eq!(md.fmi_version, "3.0");
    assert_eq!(
        md.instantiation_token,
        friction_isolator::model_description::instantiation_token()
    );
    let names: Vec<&str> = md.model_variables.iter_abstract().map(|v| v.name()).collect();
    for v in friction_isolator::variables::VARIABLES.iter() {
        assert!(names.contains(&v.name), "fmi-rs does not see `{}`", v.name);
    }
    let p = Params::default();
    let h = 0.01;
    let times = grid(10.0, h);
    let vrs: Vec<u32> = isolator_core::OUTPUTS
        .iter()
        .map(|o| friction_isolator::variables::by_name(o.name).unwrap().vr)
        .collect();
    let (native_ev, native_rows) = native_events(&p, &times);
    let inside: Vec<f64> = native_ev.iter().filter(|e| e.1).map(|e| e.0).collect();
    for early in [false, true] {
        let mut inst = import
            .instantiate_cs("fmi-rs", false, true, false, early, &[])
            .expect("instantiate");
        inst.set_boolean(&[friction_isolator::variables::VR_EARLY_RETURN], &[true])
            .unwrap();
        inst.enter_initialization_mode(None, 0.0, Some(10.0)).unwrap();
        inst.exit_initialization_mode().unwrap();
        let mut v = vec![0.0; vrs.len()];
        inst.get_float64(&vrs, &mut v).unwrap();
        let mut rows = vec![std::iter::once(0.0).chain(v.iter().copied()).collect::<Vec<f64>>()];
        let mut returns = vec![];
        let mut t = 0.0;
        for &t1 in &times[1..] {
            loop {
                let (mut ev, mut term, mut er, mut last) = (false, false, false, 0.0);
                inst.do_step(t, t1 - t, true, &mut ev, &mut term, &mut er, &mut last)
                    .unwrap();
                t = last;
                if !er {
                    break;
                }
                returns.push(last);
            }
            inst.get_float64(&vrs, &mut v).unwrap();
            rows.push(std::iter::once(t1).chain(v.iter().copied()).collect());
        }
        let want = if early {
            native_rows.clone()
        } else {
            native(&p, &times, |_, _| (0.0, 0.0))
        };
        let d = max_rel_diff(&rows, &want);
        eprintln!(
            "fmi-rs FMI 3.0 (early return allowed: {early}): {} early returns, max rel diff vs native {d:.2e}",
            returns.len()
        );
        assert!(d <= TOL);
        if early {
            assert_eq!(returns.len(), inside.len());
            for (a, b) in returns.iter().zip(&inside) {
                assert!((a - b).abs() <= EVENT_TOL, "{a} vs {b}");
            }
        } else {
            assert!(returns.is_empty(), "no early return unless the importer allows it");
        }
        let _ = inst.terminate();
    }
}

#[test]
fn cli_fmu3_backend_writes_what_native_writes() {
    use isolator_cli::backend::create;
    use isolator_cli::scenario::Scenario;
    std::env::set_var(Fmi::V3.env_var(), fmu3());
    let input = std::env::temp_dir().join(format!("fmu3_cli_input_{}.csv", std::process::id()));
    std::fs::write(&input, "time,a_in\n0,0\n1,3\n2,-1\n3,0\n").unwrap();
    let to_vec =
        |t: &isolator_cli::trajectory::Trajectory| -> Vec<Vec<f64>> { t.rows.iter().map(|r| r.to_vec()).collect() };
    for sets in [vec!["F=3.1".to_string()], vec!["configuration=1".into(), "F=4".into()]] {
        let sc = Scenario::new(&sets, None, None, None).unwrap();
        let native = create("native").unwrap().run(&sc).unwrap();
        let fmu3 = create("fmu3").unwrap().run(&sc).unwrap();
        let fmu2 = create("fmu").unwrap().run(&sc).unwrap();
        let d = max_rel_diff(&to_vec(&fmu3), &to_vec(&native));
        let d2 = max_rel_diff(&to_vec(&fmu3), &to_vec(&fmu2));
        eprintln!(
            "cli --backend fmu3 {sets:?}: {} rows, vs native {d:.2e}, vs fmu {d2:.2e}",
            fmu3.rows.len()
        );
        assert!(d <= TOL && d2 <= TOL, "{sets:?}: {d:e} / {d2:e}");
    }
    // External input: held over each output interval (FMI 3.0 has no input derivatives).
    let sets = vec!["excitation=0".to_string()];
    let sc = Scenario::new(&sets, Some(4.0), Some(0.5), Some(input.as_path())).unwrap();
    let fmu3 = create("fmu3").unwrap().run(&sc).unwrap();
    let times: Vec<f64> = fmu3.rows.iter().map(|r| r[0]).collect();
    let held = native(&sc.params, &times, |t0, _| (sc.a_in(t0), sc.a_in(t0)));
    let d = max_rel_diff(&to_vec(&fmu3), &held);
    eprintln!(
        "cli --backend fmu3 {sets:?}: {} rows, vs native with held input {d:.2e}",
        fmu3.rows.len()
    );
    assert!(d <= TOL, "{d:e}");
    let _ = std::fs::remove_file(&input);
}

/// One Model Exchange run against its reference (the independent event-driven solution):
/// the largest errors of x1, x2 (m) at the reference's points and of the transition times
/// (s), and whether the transitions are the reference's (count, and stick or slip after each).
struct MeCheck {
    error: f64,
    time_error: f64,
    transitions: Result<(), String>,
}

/// Compares fmpy's Model Exchange rows (time and [`OUTPUTS`](run_importer) columns, with a
/// row before and after each event) with the reference of `case`.
fn check_model_exchange(rows: &[Vec<f64>], case: &host_tests::Case) -> MeCheck {
    const X1: usize = 4;
    const X2: usize = 7;
    const STUCK: usize = 11;
    const EVENTS: usize = 15;
    let (reference, summary) = (case.reference(), case.summary());
    let mut error: f64 = 0.0;
    let mut k = 0;
    for (i, &t) in reference.time.iter().enumerate() {
        // The last row at this point (after an event there).
        while k + 1 < rows.len() && rows[k + 1][0] <= t + 1e-9 {
            k += 1;
        }
        assert!((rows[k][0] - t).abs() <= 1e-9, "{}: no row at t = {t}", case.id);
        error = error.max((rows[k][X1] - reference.x1[i]).abs());
        error = error.max((rows[k][X2] - reference.x2[i]).abs());
    }
    // Transitions: those at t = 0 (counted at initialization), then each increment, with the
    // mode the row after it shows.
    let mut times = vec![0.0; rows[0][EVENTS] as usize];
    let mut stuck_after = vec![rows[0][STUCK] == 1.0; times.len()];
    for w in rows.windows(2) {
        for _ in 0..(w[1][EVENTS] - w[0][EVENTS]) as usize {
            times.push(w[1][0]);
            stuck_after.push(w[1][STUCK] == 1.0);
        }
    }
    // Without friction the reference counts the reversals of the motion; the model has none.
    let (event_times, sticks): (Vec<f64>, Vec<bool>) = if case.params().F > 0.0 {
        (
            summary.event_times.clone(),
            summary.event_kinds.iter().map(|k| k.ends_with("stick")).collect(),
        )
    } else {
        (vec![], vec![])
    };
    let transitions = if times.len() != event_times.len() || stuck_after != sticks {
        Err(format!(
            "transitions at {times:?} (stuck after: {stuck_after:?}), the reference's at {:?} ({:?})",
            summary.event_times, summary.event_kinds
        ))
    } else {
        Ok(())
    };
    let time_error = times
        .iter()
        .zip(&event_times)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    MeCheck {
        error,
        time_error,
        transitions,
    }
}

/// The step of an importer's forward Euler for `p` on a reference case's output grid: a whole
/// fraction of the output interval (a row at every reference point), at most a 100th of it and
/// a 4000th of the fastest natural period (explicit Euler adds energy to an undamped
/// oscillation at a rate that grows with ω·h).
fn euler_step(p: &Params, output_interval: f64) -> f64 {
    let fastest = 2.0 * std::f64::consts::PI / p.natural_frequencies_squared().1.sqrt();
    output_interval / (output_interval / (fastest / 4000.0)).ceil().max(100.0)
}

/// The reference cases as Model Exchange jobs, each with the step of fmpy's Euler
/// ([`euler_step`]).
fn model_exchange_jobs(cases: &[host_tests::Case]) -> Vec<String> {
    jobs()
        .into_iter()
        .filter_map(|j| {
            let c = cases.iter().find(|c| c.id == j.id)?;
            let step = euler_step(&j.params, c.output_interval);
            Some(format!("{{\"euler_step\": {step:?}, {}", &job_json(&j)[1..]))
        })
        .collect()
}

/// Model Exchange in both FMUs through fmpy with CVode (rtol 1e-10) on every committed
/// reference case: the path within 2e-7·U of the reference, the same transitions (count,
/// stick or slip after each) at times within 5e-6 s. Measured: at most 1e-7·U and 1.2e-6 s
/// (the stiff k2 = 250 case, whose path error over the indicator's slope shifts the crossing);
/// the other cases 3e-8·U and 1.2e-7 s.
#[test]
fn fmpy_model_exchange_with_cvode_matches_the_references() {
    let dir = tempfile::tempdir().unwrap();
    let cases = host_tests::cases();
    let jobs: Vec<Job> = jobs()
        .into_iter()
        .filter(|j| cases.iter().any(|c| c.id == j.id))
        .collect();
    for (fmu, version) in [(fmu(), "FMI 2.0"), (fmu3(), "FMI 3.0")] {
        run_importer_on("fmpy_me_cvode", &fmu, &jobs, dir.path());
        let (mut worst, mut worst_time): (f64, f64) = (0.0, 0.0);
        for c in &cases {
            let rows = read_csv(&dir.path().join(format!("me_cvode_{}.csv", c.id)));
            let check = check_model_exchange(&rows, c);
            let u = c.params().pulse_amplitude;
            eprintln!(
                "{version} ME CVode {:<22} error {:.2e} U, transition times {:.1e} s",
                c.id,
                check.error / u,
                check.time_error
            );
            check.transitions.unwrap_or_else(|e| panic!("{version} {}: {e}", c.id));
            assert!(check.error <= 2e-7 * u, "{version} {}: error {:e} m", c.id, check.error);
            assert!(check.time_error <= 5e-6, "{version} {}: {:e} s", c.id, check.time_error);
            worst = worst.max(check.error / u);
            worst_time = worst_time.max(check.time_error);
        }
        eprintln!(
            "{version} ME CVode: {} cases, error {worst:.2e} U, transition times {worst_time:.1e} s",
            cases.len()
        );
    }
}

/// Checks a forward-Euler Model Exchange run of `case` (`rows` as in
/// [`check_model_exchange`]) against the bounds of the Euler tests: the reference's
/// transitions, each within 2e-3·T1 of its time, the path within 3e-3·U. Prints and returns
/// the errors in U and in T1.
fn check_euler(run: &str, rows: &[Vec<f64>], case: &host_tests::Case) -> (f64, f64) {
    let check = check_model_exchange(rows, case);
    let p = case.params();
    let (u, t1) = (p.pulse_amplitude, p.first_natural_period().unwrap());
    eprintln!(
        "{run} {:<22} step {:.1e} s: error {:.2e} U, transition times {:.1e} T1",
        case.id,
        rows[1][0] - rows[0][0],
        check.error / u,
        check.time_error / t1
    );
    check.transitions.unwrap_or_else(|e| panic!("{run} {}: {e}", case.id));
    assert!(check.error <= 3e-3 * u, "{run} {}: error {:e} m", case.id, check.error);
    assert!(
        check.time_error <= 2e-3 * t1,
        "{run} {}: {:e} s",
        case.id,
        check.time_error
    );
    (check.error / u, check.time_error / t1)
}

/// Model Exchange through fmpy's fixed-step Euler on every reference case in the FMI 2.0 FMU,
/// and on the grazing, static-friction and breakaway-at-T_p cases in the FMI 3.0 one (the two
/// share all but the C functions, which the CVode test covers too): the same transitions as
/// the reference (count, stick or slip after each), each within 2e-3·T1 of its time (T1 the
/// first natural period; measured at most 1.2e-3·T1), and the
/// path within 3e-3·U: the first-order method's error, which also moves the crossings (fmpy
/// checks the indicator at each step's end, evaluated at the step's start time; the FMU asks
/// for an event at a step's end when a transition is due there, so none is missed).
#[test]
fn fmpy_model_exchange_with_euler_takes_the_references_transitions() {
    let dir = tempfile::tempdir().unwrap();
    let cases = host_tests::cases();
    let jobs = model_exchange_jobs(&cases);
    let fmi3_ids = ["tdof_grazing", "tdof_damped_static", "tdof_tp_breakaway"];
    for (fmu, version) in [(fmu(), "FMI 2.0"), (fmu3(), "FMI 3.0")] {
        let chosen: Vec<(&host_tests::Case, &String)> = cases
            .iter()
            .zip(&jobs)
            .filter(|(c, _)| version == "FMI 2.0" || fmi3_ids.contains(&c.id.as_str()))
            .collect();
        let list: Vec<String> = chosen.iter().map(|(_, j)| j.to_string()).collect();
        run_jobs_on("fmpy_me_euler", &fmu, &list, dir.path());
        let (mut worst, mut worst_time): (f64, f64) = (0.0, 0.0);
        for (c, _) in &chosen {
            let rows = read_csv(&dir.path().join(format!("me_euler_{}.csv", c.id)));
            let (error, time_error) = check_euler(&format!("{version} ME Euler"), &rows, c);
            worst = worst.max(error);
            worst_time = worst_time.max(time_error);
        }
        eprintln!(
            "{version} ME Euler: {} cases, error {worst:.2e} U, transition times {worst_time:.1e} T1",
            chosen.len()
        );
    }
}

/// fmi-sim (rust-fmi's command-line importer): $ISOLATOR_FMI_SIM, installed by `cargo xtask
/// test` (`xtask::setup::fmi_sim`).
fn fmi_sim() -> std::path::PathBuf {
    let p = std::env::var_os("ISOLATOR_FMI_SIM")
        .map(std::path::PathBuf::from)
        .expect("ISOLATOR_FMI_SIM is not set: run `cargo xtask test` (it installs fmi-sim)");
    assert!(p.exists(), "{} does not exist: run `cargo xtask setup`", p.display());
    p
}

/// A start value as fmi-sim's `--init-values` parses it for the variable's type: the
/// Integer and Enumeration parameters (configuration, ...) as whole numbers.
fn start_value(name: &str, v: f64) -> String {
    let var = friction_isolator::variables::by_name(name).unwrap_or_else(|| panic!("no {name}"));
    if matches!(var.ty, friction_isolator::variables::Type::Integer(_)) {
        format!("{name}={}", v as i64)
    } else {
        format!("{name}={v:?}")
    }
}

/// fmi-sim's `mode` (`co-simulation`, `model-exchange`) on `fmu` to `stop` (s), with the start
/// values `sets`, writing `csv`. `step` (s) is both its step and its output interval: under
/// Model Exchange its Euler step is the output interval.
fn fmi_sim_command<'a>(
    fmu: &std::path::Path,
    mode: &str,
    step: f64,
    stop: f64,
    sets: impl IntoIterator<Item = (&'a str, f64)>,
    csv: &std::path::Path,
) -> Command {
    let mut cmd = Command::new(fmi_sim());
    cmd.arg("--model").arg(fmu).arg("-o").arg(csv).arg(mode);
    cmd.args([
        "--step",
        &format!("{step:?}"),
        "--output-interval",
        &format!("{step:?}"),
    ]);
    cmd.args(["-f", &format!("{stop:?}")]);
    for (name, v) in sets {
        cmd.arg("--init-values").arg(start_value(name, v));
    }
    cmd
}

/// Co-simulation through fmi-sim in both FMUs: the default experiment (0.01 s steps to 10 s)
/// and the static-friction reference case, what the native core writes (to [`TOL`]) when it
/// steps as fmi-sim does (measured: identical). fmi-sim refuses nothing here because both stop
/// times are whole numbers of steps (see the README's importer table for the other case).
#[test]
fn fmi_sim_co_simulation_writes_what_native_writes() {
    let dir = tempfile::tempdir().unwrap();
    let static_case = host_tests::case("tdof_damped_static");
    let h = 0.01;
    let runs = [
        (Params::default(), vec![], 10.0),
        (
            static_case.params(),
            static_case.params.iter().map(|(k, v)| (k.as_str(), *v)).collect(),
            (static_case.stop_time / h).round() * h,
        ),
    ];
    for (fmu, version) in [(fmu(), "FMI 2.0"), (fmu3(), "FMI 3.0")] {
        for (i, (p, sets, stop)) in runs.iter().enumerate() {
            let csv = dir.path().join(format!("fmi_sim_cs_{i}.csv"));
            let out = fmi_sim_command(&fmu, "co-simulation", h, *stop, sets.iter().copied(), &csv)
                .output()
                .expect("cannot start fmi-sim");
            assert!(
                out.status.success(),
                "{version}: fmi-sim failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let rows = read_csv(&csv);
            // From each n·h fmi-sim steps by exactly h in FMI 2.0, and to (n + 1)·h in FMI 3.0.
            let mut sim = isolator_core::Simulator::<f64>::new(p, h).unwrap();
            let mut want: Vec<Vec<f64>> = vec![];
            for row in &rows {
                if let Some(last) = want.last() {
                    let step = if version == "FMI 2.0" { h } else { row[0] - last[0] };
                    sim.advance(step, 0.0, 0.0).unwrap();
                }
                want.push(std::iter::once(row[0]).chain(sim.outputs().to_array()).collect());
            }
            let d = max_rel_diff(&rows, &want);
            eprintln!(
                "{version} fmi-sim CS run {i}: {} steps, vs native {d:.2e}",
                rows.len() - 1
            );
            assert!(d <= TOL, "{version} run {i}: {d:e}");
        }
    }
}

/// Model Exchange through fmi-sim's forward Euler on every reference case in the FMI 2.0 FMU
/// and on the grazing, static-friction and breakaway-at-T_p cases in the FMI 3.0 one (as fmpy's
/// Euler above, and with its bounds): the same transitions as the reference (count, stick or
/// slip after each), each within 2e-3·T1 of its time, the path within 3e-3·U. fmi-sim too
/// checks the indicators at each step's end and takes the pulse end as a time event; its Euler
/// step is its output interval, so both are [`euler_step`]. Measured: at most 2.0e-3·U and
/// 1.2e-3·T1 (tdof_damped_static, tdof_tp_breakaway), the same as fmpy's.
#[test]
fn fmi_sim_model_exchange_takes_the_references_transitions() {
    let dir = tempfile::tempdir().unwrap();
    let cases = host_tests::cases();
    let fmi3_ids = ["tdof_grazing", "tdof_damped_static", "tdof_tp_breakaway"];
    for (fmu, version) in [(fmu(), "FMI 2.0"), (fmu3(), "FMI 3.0")] {
        let chosen: Vec<&host_tests::Case> = cases
            .iter()
            .filter(|c| version == "FMI 2.0" || fmi3_ids.contains(&c.id.as_str()))
            .collect();
        // One process per case, all at once: the runs are independent.
        let runs: Vec<_> = chosen
            .iter()
            .map(|c| {
                let step = euler_step(&c.params(), c.output_interval);
                let csv = dir.path().join(format!("fmi_sim_{}.csv", c.id));
                let sets = c.params.iter().map(|(k, v)| (k.as_str(), *v));
                let mut cmd = fmi_sim_command(&fmu, "model-exchange", step, c.stop_time, sets, &csv);
                cmd.stdout(std::process::Stdio::null());
                cmd.stderr(std::process::Stdio::piped());
                (csv, cmd.spawn().expect("cannot start fmi-sim"))
            })
            .collect();
        let (mut worst, mut worst_time): (f64, f64) = (0.0, 0.0);
        for (c, (csv, child)) in chosen.iter().zip(runs) {
            let out = child.wait_with_output().unwrap();
            assert!(
                out.status.success(),
                "{version} {}: fmi-sim failed ({}):\n{}",
                c.id,
                out.status,
                String::from_utf8_lossy(&out.stderr)
            );
            let rows = read_csv(&csv);
            let (error, time_error) = check_euler(&format!("{version} fmi-sim ME"), &rows, c);
            worst = worst.max(error);
            worst_time = worst_time.max(time_error);
        }
        eprintln!(
            "{version} fmi-sim ME: {} cases, error {worst:.2e} U, transition times {worst_time:.1e} T1",
            chosen.len()
        );
    }
}
