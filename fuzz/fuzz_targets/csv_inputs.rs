//! The CLI's readers of files a user hands it, on any text: a typed error or a valid result,
//! never a panic.
//!
//! The first byte picks the reader, the rest is split at NUL bytes into files:
//! - 0: `--input` base acceleration (`InputSignal`), then the signal evaluated everywhere
//!   (`at`, `breakpoints`): finite wherever the samples are;
//! - 1: a simulation CSV read back (`Trajectory`);
//! - 2: a sweep CSV and its .json sidecar (`SweepFile`, `Provenance`): the rows are the shard's;
//! - 3: up to four such pairs merged (`isolator merge`'s checks): the rows are the grid's.
//!
//! Text that is not UTF-8 never reaches a parser (the CLI's `read_to_string` refuses it).
#![no_main]

use isolator_cli::scenario::InputSignal;
use isolator_cli::sweep::{merge_files, SweepFile};
use isolator_cli::trajectory::Trajectory;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fn input_signal(text: &str) {
    let Ok(sig) = InputSignal::parse_csv(text, Path::new("input.csv")) else {
        return;
    };
    assert!(!sig.time.is_empty() && sig.time.len() == sig.a_in.len());
    assert!(
        sig.time.windows(2).all(|w| w[0] < w[1]),
        "times not increasing: {:?}",
        sig.time
    );
    assert!(sig.time.iter().chain(&sig.a_in).all(|v| v.is_finite()));
    let (first, last) = (sig.time[0], sig.time[sig.time.len() - 1]);
    let mut probes = vec![first - 1.0, last + 1.0, f64::MAX, f64::MIN];
    for w in sig.time.windows(2).take(64) {
        probes.extend([w[0], w[0] + (w[1] - w[0]) * 0.5, w[1]]);
    }
    for t in probes {
        let a = sig.at(t);
        assert!(a.is_finite(), "a_in({t}) = {a} from finite samples");
    }
    let inside: Vec<f64> = sig.breakpoints(first, last).collect();
    assert!(inside.iter().all(|&t| first < t && t < last));
}

fn sweep_file(csv: &str, sidecar: &str, name: &str) -> Option<SweepFile> {
    let f = SweepFile::parse(csv, sidecar, Path::new(name)).ok()?;
    let (start, end) = f.provenance.shard.range(f.provenance.points);
    assert_eq!(f.rows.len(), end - start);
    Some(f)
}

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let files: Vec<&str> = text.split('\0').collect();
    match which % 4 {
        0 => input_signal(files[0]),
        1 => {
            if let Ok(t) = Trajectory::parse_csv(files[0], Path::new("run.csv")) {
                assert!(!t.rows.is_empty());
            }
        }
        2 => {
            sweep_file(files[0], files.get(1).copied().unwrap_or(""), "sweep.csv");
        }
        _ => {
            let shards: Option<Vec<SweepFile>> = files
                .chunks(2)
                .take(4)
                .enumerate()
                .map(|(i, pair)| sweep_file(pair[0], pair.get(1).copied().unwrap_or(""), &format!("shard{i}.csv")))
                .collect();
            if let Some(Ok((merged, provenance))) = shards.map(merge_files) {
                assert_eq!(merged.lines().count(), provenance.points + 1);
            }
        }
    }
});
