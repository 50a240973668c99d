//! `isolator pulse` end to end: the WAV read back with hound against the closed form of the
//! versed sine (eq. 3.2) at every sample, for each sample format, and bad input. Run with
//! `--nocapture` to see the measured errors.

mod common;

use common::{isolator, tmp};
use std::f64::consts::PI;
use std::path::PathBuf;

/// The file's header and its samples as fractions of full scale, with that full scale's step
/// (one quantisation step; 0 for float).
fn read(path: &PathBuf) -> (hound::WavSpec, Vec<f64>, f64) {
    let mut r = hound::WavReader::open(path).unwrap();
    let spec = r.spec();
    let (samples, step) = match (spec.sample_format, spec.bits_per_sample) {
        (hound::SampleFormat::Float, 32) => (r.samples::<f32>().map(|s| f64::from(s.unwrap())).collect(), 0.0),
        (hound::SampleFormat::Int, bits) => {
            let fs = f64::from((1i32 << (bits - 1)) - 1);
            (
                r.samples::<i32>().map(|s| f64::from(s.unwrap()) / fs).collect(),
                1.0 / fs,
            )
        }
        other => panic!("unexpected format {other:?}"),
    };
    (spec, samples, step)
}

/// Writes a pulse and checks it against the closed form: `intervals` = duration × rate.
fn check(bits: &str, rate: u32, duration: &str, intervals: usize, amplitude: f64, lead: &str, lead_samples: usize) {
    let path = tmp(&format!("p-{bits}-{rate}-{intervals}.wav"));
    let (code, stdout, stderr) = isolator(&[
        "pulse",
        "--wav",
        path.to_str().unwrap(),
        "--duration",
        duration,
        "--rate",
        &rate.to_string(),
        "--amplitude",
        &amplitude.to_string(),
        "--bits",
        bits,
        "--lead",
        lead,
    ]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stdout.contains("wrote"), "{stdout}");
    let (spec, s, step) = read(&path);
    assert_eq!(spec.channels, 1);
    assert_eq!(spec.sample_rate, rate);
    let (want_bits, want_format) = match bits {
        "16" => (16, hound::SampleFormat::Int),
        "24" => (24, hound::SampleFormat::Int),
        _ => (32, hound::SampleFormat::Float),
    };
    assert_eq!((spec.bits_per_sample, spec.sample_format), (want_bits, want_format));
    assert_eq!(s.len(), 2 * lead_samples + intervals + 1, "lead + pulse + lead");
    // Silence, then the pulse from 0 back to 0, then silence.
    assert!(s[..lead_samples].iter().all(|&v| v == 0.0));
    assert!(s[lead_samples + intervals + 1..].iter().all(|&v| v == 0.0));
    assert_eq!(s[lead_samples], 0.0, "starts at 0");
    assert_eq!(s[lead_samples + intervals], 0.0, "ends at 0");
    // Every sample against (A/2)(1 − cos 2πk/N); within one quantisation step (float: f32 rounding).
    let tolerance = if step > 0.0 { step } else { 1e-7 };
    let mut worst: f64 = 0.0;
    for k in 0..=intervals {
        let want = amplitude / 2.0 * (1.0 - (2.0 * PI * k as f64 / intervals as f64).cos());
        let err = (s[lead_samples + k] - want).abs();
        worst = worst.max(err);
        assert!(err <= tolerance, "sample {k}: {} vs {want}", s[lead_samples + k]);
    }
    // The peak: the middle sample, the amplitude itself (for even N; neighbours may round to
    // the same step); for odd N the two around the middle, equal. Nothing above it.
    let peak = s.iter().cloned().fold(f64::MIN, f64::max);
    let at = intervals / 2;
    assert_eq!(s[lead_samples + at], peak, "the peak is at sample {at} of the pulse");
    if intervals.is_multiple_of(2) {
        assert!(
            (peak - amplitude).abs() <= tolerance / 2.0,
            "peak {peak} vs {amplitude}"
        );
    } else {
        assert_eq!(s[lead_samples + at + 1], peak);
    }
    println!(
        "{bits:>3} bit, {rate} Hz, N = {intervals}: largest error {worst:.3e} of full scale ({:.3} steps), peak {peak} at sample {at}",
        if step > 0.0 { worst / step } else { 0.0 }
    );
}

#[test]
fn the_wav_is_the_versed_sine_for_each_format() {
    // 20 ms at 48 kHz: N = 960, half a second of lead = 24000 samples.
    check("16", 48000, "20ms", 960, 0.9, "0.5", 24000);
    check("24", 48000, "0.02", 960, 0.9, "10ms", 480);
    check("32f", 48000, "0.02s", 960, 0.9, "0", 0);
    // Full scale, another rate, an odd number of intervals (no sample at the peak).
    check("16", 44100, "0.01", 441, 1.0, "1ms", 44);
    check("24", 8000, "1ms", 8, 0.25, "0", 0);
}

#[test]
fn a_duration_between_samples_is_rounded_and_said() {
    let path = tmp("rounded.wav");
    let (code, _, stderr) = isolator(&["pulse", "--wav", path.to_str().unwrap(), "--duration", "0.0200104"]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains("960 intervals"), "{stderr}");
    let (spec, s, _) = read(&path);
    assert_eq!((spec.sample_rate, spec.bits_per_sample), (48000, 16));
    assert_eq!(s.len(), 961);
}

#[test]
fn bad_input_exits_2_with_the_problem() {
    let wav = tmp("bad.wav");
    let w = wav.to_str().unwrap();
    let case = |args: &[&str], want: &[&str]| {
        let mut all = vec!["pulse"];
        all.extend_from_slice(args);
        let (code, _, stderr) = isolator(&all);
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        for x in want {
            assert!(stderr.contains(x), "{args:?}: {stderr:?} should contain {x:?}");
        }
    };
    case(&["--wav", w, "--duration", "0"], &["--duration 0 s", "positive"]);
    case(&["--wav", w, "--duration=-1ms"], &["positive"]);
    case(&["--wav", w, "--duration", "inf"], &["positive"]);
    case(&["--wav", w, "--duration", "NaN"], &["positive"]);
    case(&["--wav", w, "--duration", "2kg"], &["not a number"]);
    case(
        &["--wav", w, "--duration", "0.02", "--rate", "999"],
        &["--rate 999 Hz", "1000 to 384000"],
    );
    case(
        &["--wav", w, "--duration", "0.02", "--rate", "400000"],
        &["--rate 400000 Hz"],
    );
    case(
        &["--wav", w, "--duration", "0.02", "--amplitude", "0"],
        &["--amplitude 0", "(0, 1]"],
    );
    case(&["--wav", w, "--duration", "0.02", "--amplitude", "1.01"], &["(0, 1]"]);
    case(&["--wav", w, "--duration", "0.02", "--amplitude", "NaN"], &["(0, 1]"]);
    case(
        &["--wav", w, "--duration", "0.02", "--bits", "8"],
        &["expected 16, 24 or 32f"],
    );
    case(&["--wav", w, "--duration", "0.02", "--lead=-1"], &["--lead -1 s"]);
    case(
        &["--wav", w, "--duration", "0.1ms"],
        &["would have 6 sample(s), fewer than 8"],
    );
    let dir = tmp("no-such-dir").join("x.wav");
    case(
        &["--wav", dir.to_str().unwrap(), "--duration", "0.02"],
        &["cannot write", "x.wav"],
    );
    assert!(!wav.exists(), "no file is written on bad input");
}
