//! The MAC of eq. 5.1 against known values (a set with itself, orthogonal shapes, a set
//! rotated by known angles, scaled shapes, complex shapes), and `isolator mac` end to end
//! with bad input. Run with `--nocapture` to see the measured errors.

mod common;

use common::{isolator, tmp};
use isolator_cli::mac::{mac_matrix, mac_pair, Shapes};
use std::path::PathBuf;

fn real(columns: &[Vec<f64>]) -> Vec<Vec<(f64, f64)>> {
    columns.iter().map(|c| c.iter().map(|&v| (v, 0.0)).collect()).collect()
}

fn set(names: &[&str], columns: &[Vec<f64>]) -> Shapes {
    Shapes {
        names: names.iter().map(|s| s.to_string()).collect(),
        shapes: real(columns),
    }
}

/// An 11-point, 3-mode set like the paper's T-beam test (points along a beam, bending-like shapes).
fn beam_modes() -> Vec<Vec<f64>> {
    (1..=3)
        .map(|m| {
            (0..11)
                .map(|p| {
                    let x = p as f64 / 10.0;
                    (m as f64 * 1.7 * x + 0.3).sin() + 0.2 * m as f64 * x * x
                })
                .collect()
        })
        .collect()
}

/// The largest |m − want| over the matrix, divided by |want| when `relative`.
fn largest_difference(m: &[Vec<f64>], want: &[Vec<f64>], relative: bool) -> f64 {
    assert_eq!(m.len(), want.len());
    m.iter()
        .flatten()
        .zip(want.iter().flatten())
        .map(|(v, w)| (v - w).abs() / if relative { w.abs() } else { 1.0 })
        .fold(0.0, f64::max)
}

#[test]
fn a_set_with_itself_has_a_unit_diagonal() {
    let s = set(&["m1", "m2", "m3"], &beam_modes());
    let m = mac_matrix(&s, &s, "a", "a").unwrap();
    for (i, row) in m.iter().enumerate() {
        assert_eq!(row[i], 1.0, "MAC({i},{i}) = {}", row[i]);
        for (j, &v) in row.iter().enumerate() {
            assert!((0.0..=1.0).contains(&v), "MAC({i},{j}) = {v}");
            assert_eq!(v, m[j][i], "symmetric");
        }
    }
}

#[test]
fn orthogonal_shapes_give_zero() {
    // Sines of different orders sampled at the interior points of a uniform grid are
    // exactly orthogonal (discrete sine transform); and two sign-pattern vectors.
    let n = 11;
    let sine = |m: usize| -> Vec<f64> {
        (1..=n)
            .map(|p| (std::f64::consts::PI * (m * p) as f64 / (n + 1) as f64).sin())
            .collect()
    };
    let s = set(&["s1", "s2", "s3"], &[sine(1), sine(2), sine(3)]);
    let m = mac_matrix(&s, &s, "a", "a").unwrap();
    let identity: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| f64::from(i == j)).collect()).collect();
    let worst = largest_difference(&m, &identity, false);
    println!("orthogonal sines: largest |MAC − identity| {worst:e}");
    assert!(worst < 1e-26, "{worst:e}");
    let a = real(&[vec![1.0, 1.0, 1.0, 1.0], vec![1.0, -1.0, 1.0, -1.0]]);
    assert_eq!(mac_pair(&a[0], &a[1]), 0.0);
}

#[test]
fn a_rotated_set_gives_cos2_and_sin2() {
    // Two orthonormal shapes e1, e2 and the set rotated by θ in their plane:
    // r1 = cos θ e1 + sin θ e2, r2 = −sin θ e1 + cos θ e2. Then MAC(e1, r1) = cos²θ,
    // MAC(e1, r2) = sin²θ, MAC(e2, r1) = sin²θ, MAC(e2, r2) = cos²θ.
    let n = 11;
    let e1: Vec<f64> = (1..=n)
        .map(|p| (std::f64::consts::PI * p as f64 / 12.0).sin() / 6f64.sqrt())
        .collect();
    let e2: Vec<f64> = (1..=n)
        .map(|p| (std::f64::consts::PI * 2.0 * p as f64 / 12.0).sin() / 6f64.sqrt())
        .collect();
    let base = set(&["e1", "e2"], &[e1.clone(), e2.clone()]);
    let mut worst: f64 = 0.0;
    for deg in [0.0, 10.0, 30.0, 45.0, 60.0, 90.0, 135.0, 200.0] {
        let t = f64::to_radians(deg);
        let (c, s) = (t.cos(), t.sin());
        let r1: Vec<f64> = e1.iter().zip(&e2).map(|(a, b)| c * a + s * b).collect();
        let r2: Vec<f64> = e1.iter().zip(&e2).map(|(a, b)| -s * a + c * b).collect();
        let rot = set(&["r1", "r2"], &[r1, r2]);
        let m = mac_matrix(&base, &rot, "e", "r").unwrap();
        let want = [vec![c * c, s * s], vec![s * s, c * c]];
        let err = largest_difference(&m, &want, false);
        assert!(err < 1e-14, "θ = {deg}°: MAC {m:?} vs {want:?}");
        worst = worst.max(err);
    }
    println!("rotated set: largest |MAC − cos²θ or sin²θ| {worst:e}");
}

#[test]
fn scaling_a_shape_leaves_the_mac_unchanged() {
    let modes = beam_modes();
    let s = set(&["m1", "m2", "m3"], &modes);
    let m0 = mac_matrix(&s, &s, "a", "a").unwrap();
    let mut worst: f64 = 0.0;
    for k in [-1.0, -3.7e-4, 2.5, 1e6, -8e3] {
        let scaled: Vec<Vec<f64>> = modes.iter().map(|c| c.iter().map(|v| k * v).collect()).collect();
        let b = set(&["m1", "m2", "m3"], &scaled);
        let m = mac_matrix(&s, &b, "a", "b").unwrap();
        let rel = largest_difference(&m, &m0, true);
        assert!(rel < 1e-13, "k = {k}: MAC {m:?} vs {m0:?}");
        worst = worst.max(rel);
    }
    println!("scaled shapes: largest relative change of the MAC {worst:e}");
}

#[test]
fn a_complex_factor_leaves_the_mac_unchanged() {
    // φ·(a + jb) is the same complex mode: MAC 1; against its real part alone the MAC is 1 too.
    let modes = beam_modes();
    let (a, b) = (0.6, -1.3);
    let z: Vec<(f64, f64)> = modes[0].iter().map(|&v| (a * v, b * v)).collect();
    let r: Vec<(f64, f64)> = modes[0].iter().map(|&v| (v, 0.0)).collect();
    assert!((mac_pair(&z, &r) - 1.0).abs() < 1e-15);
    assert!((mac_pair(&r, &z) - 1.0).abs() < 1e-15);
    // j·φ1 against φ2: the same as φ1 against φ2.
    let j1: Vec<(f64, f64)> = modes[0].iter().map(|&v| (0.0, v)).collect();
    let r2: Vec<(f64, f64)> = modes[1].iter().map(|&v| (v, 0.0)).collect();
    assert!((mac_pair(&j1, &r2) - mac_pair(&r, &r2)).abs() < 1e-15);
}

fn write_csv(name: &str, names: &[&str], columns: &[Vec<f64>]) -> PathBuf {
    let mut s = format!("{}\n", names.join(","));
    for p in 0..columns[0].len() {
        let row: Vec<String> = columns.iter().map(|c| format!("{:?}", c[p])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    let path = tmp(name);
    std::fs::write(&path, s).unwrap();
    path
}

#[test]
fn cli_prints_and_writes_the_matrix() {
    let modes = beam_modes();
    let a = write_csv("a.csv", &["ods1", "ods2", "ods3"], &modes);
    let flipped: Vec<Vec<f64>> = modes
        .iter()
        .rev()
        .map(|c| c.iter().map(|v| -2.0 * v).collect())
        .collect();
    let b = write_csv("b.csv", &["fe3", "fe2", "fe1"], &flipped);
    let out = tmp("mac.csv");
    let (code, stdout, stderr) = isolator(&[
        "mac",
        "--a",
        a.to_str().unwrap(),
        "--b",
        b.to_str().unwrap(),
        "--csv",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    println!("{stdout}");
    assert!(stdout.contains("3 modes of"), "{stdout}");
    assert!(stdout.contains("11 points"), "{stdout}");
    let header = stdout.lines().nth(1).unwrap();
    assert!(
        header.starts_with("MAC") && header.contains("fe3") && header.ends_with("fe1"),
        "{header}"
    );
    let ods1 = stdout.lines().find(|l| l.starts_with("ods1")).unwrap();
    assert!(ods1.trim_end().ends_with("1.0000"), "{ods1}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "mode,fe3,fe2,fe1");
    assert_eq!(lines.len(), 4);
    // The CSV's numbers read back as the library's matrix, exactly.
    let sa = Shapes::read_csv(&a).unwrap();
    let sb = Shapes::read_csv(&b).unwrap();
    let m = mac_matrix(&sa, &sb, "a", "b").unwrap();
    for (i, line) in lines[1..].iter().enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[0], sa.names[i]);
        for j in 0..3 {
            assert_eq!(f[j + 1].parse::<f64>().unwrap(), m[i][j], "{line}");
        }
    }
    // ods1 matches fe1 (the last column), exactly 1 up to rounding.
    assert!((m[0][2] - 1.0).abs() < 1e-15 && (m[2][0] - 1.0).abs() < 1e-15);
}

#[test]
fn cli_reads_complex_shapes() {
    let a = tmp("complex.csv");
    std::fs::write(&a, "re_m1,im_m1,m2\n1,1,1\n2,2,-1\n").unwrap();
    let b = tmp("real.csv");
    std::fs::write(&b, "p1,p2\n1,1\n2,-0.5\n").unwrap();
    let (code, stdout, stderr) = isolator(&["mac", "--a", a.to_str().unwrap(), "--b", b.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{stderr}");
    let m1 = stdout.lines().find(|l| l.starts_with("m1")).unwrap();
    assert!(m1.split_whitespace().nth(1) == Some("1.0000"), "{stdout}");
}

#[test]
fn cli_bad_input_exits_2_with_the_problem() {
    let good = tmp("good.csv");
    std::fs::write(&good, "m1,m2\n1,0\n0,1\n1,1\n").unwrap();
    let g = good.to_str().unwrap();
    let case = |name: &str, text: Option<&str>, want: &[&str]| {
        let path = tmp(name);
        if let Some(text) = text {
            std::fs::write(&path, text).unwrap();
        }
        let (code, _, stderr) = isolator(&["mac", "--a", g, "--b", path.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {stderr}");
        for w in want {
            assert!(stderr.contains(w), "{name}: {stderr:?} should contain {w:?}");
        }
    };
    case("missing.csv", None, &["cannot read", "missing.csv"]);
    case("empty.csv", Some(""), &["empty.csv: empty file, expected a header"]);
    case(
        "noheader.csv",
        Some("1,0\n0,1\n1,1\n"),
        &["noheader.csv:1:", "is not a header"],
    );
    case(
        "fewer.csv",
        Some("m1,m2\n1,0\n0,1\n"),
        &["good.csv has 3 points (rows) and", "fewer.csv has 2"],
    );
    case(
        "word.csv",
        Some("m1,m2\n1,0\n0,one\n1,1\n"),
        &["word.csv:3: m2 `one` is not a number"],
    );
    case(
        "nan.csv",
        Some("m1,m2\n1,0\nNaN,1\n1,1\n"),
        &["nan.csv:3: m1 `NaN` is not a finite number"],
    );
    case(
        "zero.csv",
        Some("m1,flat\n1,0\n0,0\n1,0\n"),
        &["zero.csv: mode `flat` is zero at every point", "undefined"],
    );
    case("norows.csv", Some("m1,m2\n"), &["norows.csv: no rows"]);
    case(
        "short.csv",
        Some("m1,m2\n1,0\n0\n1,1\n"),
        &["short.csv:3: 1 field(s), the header has 2"],
    );
    let (code, _, stderr) = isolator(&["mac", "--a", g]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--b"), "{stderr}");
}
