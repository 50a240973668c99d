//! `isolator condition` end to end: a measured acceleration in, its conditioned version out as
//! a CSV that `isolator simulate --input` takes; bad input refused, naming the problem.

mod common;

use common::{isolator, tmp};

/// A 1 mm, 5 ms Gaussian shock at rest before and after, sampled at 10 kHz over 1 s, with a
/// 0.5 m/s² sensor offset.
fn measurement() -> String {
    let mut csv = String::from("time,a\n");
    for k in 0..=10_000 {
        let t = k as f64 * 1e-4;
        let x = (t - 0.5) / 5e-3;
        let a = 1e-3 * (-x * x).exp() * (4.0 * x * x - 2.0) / 25e-6 + 0.5;
        csv.push_str(&format!("{t},{a}\n"));
    }
    csv
}

#[test]
fn the_conditioned_record_drives_a_simulation() {
    let (input, output, run) = (tmp("meas.csv"), tmp("cond.csv"), tmp("run.csv"));
    std::fs::write(&input, measurement()).unwrap();
    let (code, stdout, stderr) = isolator(&[
        "condition",
        "--input",
        input.to_str().unwrap(),
        "--highpass",
        "0.5",
        "--csv",
        output.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("10001 samples at 10000 Hz"), "{stdout}");
    let text = std::fs::read_to_string(&output).unwrap();
    assert!(text.starts_with("time,a_in,v,u\n"), "{}", &text[..40]);
    // The displacement's peak, 1 mm less what the 0.5 Hz filter takes (about 1 %).
    let peak = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap())
        .fold(0.0f64, f64::max);
    assert!((peak - 1e-3).abs() <= 1.1e-5, "peak {peak} m");
    let (code, _, stderr) = isolator(&[
        "simulate",
        "--set",
        "excitation=0",
        "--input",
        output.to_str().unwrap(),
        "--stop-time",
        "1",
        "--output-interval",
        "0.001",
        "--csv",
        run.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
}

#[test]
fn bad_input_is_refused_naming_the_problem() {
    let uneven = tmp("uneven.csv");
    std::fs::write(&uneven, "time,a\n0,0\n0.001,1\n0.003,0\n").unwrap();
    let no_column = tmp("nocolumn.csv");
    std::fs::write(&no_column, "time,x\n0,0\n0.001,1\n").unwrap();
    let good = tmp("good.csv");
    std::fs::write(&good, measurement()).unwrap();
    for (file, cutoff, needle) in [
        (&uneven, "1", "uneven.csv"),
        (&no_column, "1", "no column `a`"),
        (&good, "6000", "below half the sampling rate (5000 Hz)"),
        (&good, "0", "must be positive"),
    ] {
        let (code, _, stderr) = isolator(&["condition", "--input", file.to_str().unwrap(), "--highpass", cutoff]);
        assert_eq!(code, Some(2), "{file:?} {cutoff}");
        assert!(stderr.contains(needle), "`{needle}` not in {stderr}");
    }
}
