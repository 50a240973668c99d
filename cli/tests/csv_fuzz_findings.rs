//! What `fuzz/`'s `csv_inputs` target found in the CLI's readers, each kept here as an ordinary
//! test: the input it found, and the clear error (or valid result) it now gets.

use isolator_cli::scenario::InputSignal;
use isolator_cli::sweep::SweepFile;
use std::path::Path;

fn input_error(text: &str) -> String {
    match InputSignal::parse_csv(text, Path::new("in.csv")) {
        Ok(sig) => panic!("accepted {sig:?}"),
        Err(e) => format!("{e:#}"),
    }
}

/// Finite samples whose difference overflows made `at` NaN between them (0 * inf): refused.
#[test]
fn input_samples_whose_change_is_not_finite_are_refused() {
    let e = input_error("time,a_in\n0,-1.7e308\n5e-324,1.7e308\n");
    assert!(
        e.contains("in.csv:3: a_in 1.7e308 is too far from the previous -1.7e308"),
        "{e}"
    );
    let e = input_error("time,a_in\n-1.7e308,0\n1.7e308,1\n");
    assert!(
        e.contains("in.csv:3: time 1.7e308 is too far from the previous -1.7e308"),
        "{e}"
    );
    // Large but representable changes are still read, and interpolate to finite values.
    let sig = InputSignal::parse_csv("time,a_in\n0,-8e307\n1e-300,8e307\n", Path::new("in.csv")).unwrap();
    assert!([0.0, 5e-301, 1e-300].iter().all(|&t| sig.at(t).is_finite()));
}

/// A sweep sidecar as `isolator sweep` writes it, with `sweeps` and `points` replaced.
fn sidecar(sweeps: &str, points: &str) -> String {
    format!(
        r#"{{"format": "isolator sweep", "format_version": 1, "isolator_version": "0.1.0", "sets": [],
        "sweeps": [{sweeps}], "stop_time": 0.1, "fixed_parameters": {{}}, "points": {points},
        "shard": {{"index": 1, "count": 1}}, "columns": ["index", "k2"]}}"#
    )
}

fn sweep_error(csv: &str, json: &str) -> String {
    match SweepFile::parse(csv, json, Path::new("s.csv")) {
        Ok(f) => panic!("accepted {f:?}"),
        Err(e) => format!("{e:#}"),
    }
}

/// Three axes of 1e8 values each in a sidecar that claims 6 points: all 3e8 values were made
/// (2.4 GB, minutes) before the count was compared, and their product overflowed. Now the
/// first axis longer than the claim allows is refused before its values exist.
#[test]
fn sidecar_axes_beyond_the_claimed_points_are_refused_before_they_are_made() {
    let json = sidecar(r#""k2=1:1e8:1", "F=1:1e8:1", "c1=1:1e8:1""#, "6");
    let t0 = std::time::Instant::now();
    let e = sweep_error("index,k2\n0,1\n", &json);
    assert!(e.contains("s.csv.json: says points = 6 but its sweeps"), "{e}");
    assert!(e.contains("the range has 100000000 points, more than 6"), "{e}");
    assert!(t0.elapsed().as_secs_f64() < 1.0, "took {:?}", t0.elapsed());
    let e = sweep_error("index,k2\n0,1\n", &sidecar(r#""k2=1,2""#, "18446744073709551615"));
    assert!(
        e.contains("says points = 18446744073709551615, more than a grid may have (100000000)"),
        "{e}"
    );
    // The sidecar of a real two-point sweep still reads.
    let f = SweepFile::parse("index,k2\n0,1\n1,2\n", &sidecar(r#""k2=1,2""#, "2"), Path::new("s.csv")).unwrap();
    assert_eq!(f.rows, ["0,1", "1,2"]);
}
