//! The reference cases (an independent SciPy DOP853 solution) through both firmware builds
//! under QEMU: m7 (f64) within 1e-9·pulse_amplitude, m4f (f32) within 1e-4·pulse_amplitude.

use isolator_cli::backend::native::Native;
use isolator_cli::backend::qemu::{Build, Qemu, Session};
use isolator_cli::backend::Backend;
use isolator_cli::scenario::Scenario;
use isolator_cli::trajectory::Trajectory;

fn col(name: &str) -> usize {
    Trajectory::column(name).unwrap()
}

fn reference_cases(build: Build, tolerance: f64) {
    let mut session = Session::start(build).expect("QEMU with the firmware");
    let mut worst = (0.0f64, String::new());
    let cases = host_tests::cases();
    assert!(cases.len() >= 10, "reference cases missing");
    for case in &cases {
        let sc = Scenario {
            params: case.params(),
            stop_time: case.stop_time,
            output_interval: case.output_interval,
            input: None,
        };
        let u = sc.params.pulse_amplitude;
        let (traj, done) = Qemu::run_on(&mut session, &sc).unwrap_or_else(|e| panic!("{}: {e:#}", case.id));
        let r = case.reference();
        assert_eq!(traj.rows.len(), r.time.len(), "{}: rows", case.id);
        let mut err = 0.0f64;
        for (k, row) in traj.rows.iter().enumerate() {
            assert!(
                (row[0] - r.time[k]).abs() <= 1e-12 * case.stop_time,
                "{}: time",
                case.id
            );
            err = err
                .max((row[col("x_base")] - r.x_base[k]).abs())
                .max((row[col("x1")] - r.x1[k]).abs())
                .max((row[col("x2")] - r.x2[k]).abs());
        }
        let rel = err / u;
        eprintln!(
            "{} {:<20} max |x - x_ref| = {rel:.3e} U, {} events, {} instructions/step",
            build.name, case.id, done.events, done.instructions_per_step
        );
        assert!(
            rel <= tolerance,
            "{} {}: max displacement error {rel:e} U > {tolerance:e} U",
            build.name,
            case.id
        );
        // The device counts the same transitions as the core on the host.
        let native = Native.run(&sc).unwrap();
        assert_eq!(
            traj.last("events"),
            native.last("events"),
            "{} {}: events differ from the native backend",
            build.name,
            case.id
        );
        if rel > worst.0 {
            worst = (rel, case.id.clone());
        }
    }
    eprintln!(
        "{}: worst case {} at {:.3e} U over {} cases",
        build.name,
        worst.1,
        worst.0,
        cases.len()
    );
}

#[test]
fn m7_matches_reference_within_1e_9() {
    reference_cases(Build::M7, 1e-9);
}

#[test]
fn m4f_matches_reference_within_1e_4() {
    reference_cases(Build::M4F, 1e-4);
}
