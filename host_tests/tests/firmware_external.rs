//! External base acceleration through Step batches: the firmware matches the native backend
//! given the same samples (m7 to 1e-9, m4f to 1e-4 of the largest displacement).

use isolator_cli::backend::native::Native;
use isolator_cli::backend::qemu::{Build, Qemu};
use isolator_cli::backend::Backend;
use isolator_cli::scenario::{apply_sets, InputSignal, Scenario};
use isolator_cli::trajectory::Trajectory;
use isolator_core::Params;

/// A base acceleration sampled on the output grid: a half-sine shock, a decaying ringing and
/// a deterministic pseudo-random jitter, m/s².
fn input(stop: f64, dt: f64) -> InputSignal {
    let n = (stop / dt).round() as usize;
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut time = vec![];
    let mut a_in = vec![];
    for k in 0..=n {
        let t = k as f64 * dt;
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let jitter = ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.4;
        let shock = if t < 1.0 {
            12.0 * (std::f64::consts::PI * t).sin()
        } else {
            0.0
        };
        let ring = 3.0 * (-0.5 * t).exp() * (7.0 * t).cos();
        time.push(t);
        a_in.push(shock + ring + jitter);
    }
    InputSignal { time, a_in }
}

fn compare(sets: &[&str], build: Build, tolerance: f64) {
    let mut params = Params::default();
    let mut all: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    all.push("excitation=0".into());
    apply_sets(&mut params, &all).unwrap();
    let (stop, dt) = (6.0, 0.01);
    let sc = Scenario {
        params,
        stop_time: stop,
        output_interval: dt,
        input: Some(input(stop, dt)),
    };
    let native = Native.run(&sc).unwrap();
    let mut q = Qemu::new(build);
    let fw = q.run(&sc).unwrap();
    assert_eq!(native.rows.len(), fw.rows.len());
    let cols = ["x_base", "x1", "x2", "v1", "v2"];
    let idx: Vec<usize> = cols.iter().map(|c| Trajectory::column(c).unwrap()).collect();
    let scale = native
        .rows
        .iter()
        .flat_map(|r| idx[..3].iter().map(move |&i| r[i].abs()))
        .fold(0.0f64, f64::max);
    let mut err = 0.0f64;
    for (a, b) in native.rows.iter().zip(&fw.rows) {
        for &i in &idx[..3] {
            err = err.max((a[i] - b[i]).abs());
        }
    }
    let done = q.last_done.unwrap();
    eprintln!(
        "{} {sets:?}: {} steps in {} batches, max displacement difference {:.3e} of {scale:.3} m, events {} vs {}, stack {} B",
        build.name,
        done.steps,
        done.steps.div_ceil(isolator_link::MAX_BATCH as u32),
        err / scale,
        fw.last("events").unwrap(),
        native.last("events").unwrap(),
        done.stack_peak_run
    );
    assert_eq!(done.steps as usize, native.rows.len() - 1);
    // Stepping while Step frames are served: within the 4 KiB budget on both builds.
    let limit = 4096;
    assert!(
        done.stack_peak_run <= limit,
        "stack while stepping {} B > {limit} B",
        done.stack_peak_run
    );
    assert!(
        err <= tolerance * scale,
        "{}: difference {err:e} m > {tolerance:e} x {scale} m",
        build.name
    );
    assert_eq!(fw.last("events"), native.last("events"), "event counts differ");
}

#[test]
fn m7_step_batches_match_native() {
    compare(&["k2=2.5", "F=3.1"], Build::M7, 1e-9);
    compare(&["configuration=1", "F=4", "c1=0.05"], Build::M7, 1e-9);
}

#[test]
fn m4f_step_batches_match_native() {
    compare(&["k2=2.5", "F=3.1"], Build::M4F, 1e-4);
    compare(&["configuration=1", "F=4", "c1=0.05"], Build::M4F, 1e-4);
}
