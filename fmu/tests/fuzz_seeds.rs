//! The seeds of the `fmu_state` fuzzer (`fuzz/corpus/fmu_state/state-*`): real FMU states
//! serialized from a few runs of both interfaces (before initialization, running, stuck and
//! sliding, external and ramped input, smoothed friction, the friction command, early return,
//! terminated, a late start with a stop time), exactly the bytes fmi2SerializeFMUstate /
//! fmi3SerializeFMUState return.
//!
//! Mutations of real states are what get a fuzzer past the frame into the decoder and the
//! checks behind it, so the seeds must follow the state format: this test fails when the
//! committed seeds differ from what the FMU serializes now, and
//! `ISOLATOR_WRITE_FUZZ_SEEDS=1 cargo test -p isolator-fmu --test fuzz_seeds` rewrites them.

use friction_isolator::instance::{serialize, Instance, Interface, Kind, State, Version};
use friction_isolator::variables::by_name;
use std::path::PathBuf;

/// A run whose state becomes one seed: the interface, parameter values, and how far to go.
struct Run {
    name: &'static str,
    version: Version,
    set: &'static [(&'static str, f64)],
    /// Communication steps of `dt` after initialization (None: stay before initialization).
    steps: Option<(usize, f64)>,
    start: f64,
    stop: Option<f64>,
    terminate: bool,
}

const fn run(name: &'static str, version: Version, set: &'static [(&'static str, f64)], steps: usize) -> Run {
    Run {
        name,
        version,
        set,
        steps: Some((steps, 0.01)),
        start: 0.0,
        stop: None,
        terminate: false,
    }
}

fn runs() -> Vec<Run> {
    use Version::{Fmi2, Fmi3};
    let mut runs = vec![];
    for v in [Fmi2, Fmi3] {
        runs.extend([
            Run {
                steps: None,
                ..run("instantiated", v, &[("F", 2.0)], 0)
            },
            run("initialized", v, &[], 0),
            run("pulse-running", v, &[], 150),
            run("sdof-stuck-and-sliding", v, &[("configuration", 1.0), ("F", 4.0)], 400),
            run("external-input", v, &[("excitation", 0.0), ("a_in", 3.0)], 100),
            run("smoothed-erf", v, &[("friction_law", 1.0), ("smoothing", 100.0)], 120),
            run(
                "damped-tanh",
                v,
                &[("friction_law", 2.0), ("c1", 0.3), ("c2", 0.1)],
                120,
            ),
            Run {
                terminate: true,
                ..run("terminated", v, &[("k2", 0.4), ("F", 0.6)], 300)
            },
            run(
                "friction-command",
                v,
                &[("friction_source", 1.0), ("F_command", 1.5), ("configuration", 1.0)],
                150,
            ),
            Run {
                start: 5.0,
                stop: Some(7.0),
                steps: Some((40, 0.025)),
                ..run("late-start-with-stop", v, &[("static_friction_ratio", 1.5)], 0)
            },
        ]);
    }
    runs.extend([
        run(
            "ramped-input",
            Fmi3,
            &[("excitation", 0.0), ("a_in", -1.0), ("der(a_in)", 4.0)],
            80,
        ),
        run("early-return", Fmi3, &[("early_return_at_events", 1.0)], 200),
    ]);
    runs
}

/// The kind of the variable `name` as the instance layer reads it.
fn kind(name: &str) -> Kind {
    match by_name(name).expect("a variable").ty {
        friction_isolator::variables::Type::Real => Kind::Real,
        friction_isolator::variables::Type::Integer(_) => Kind::Integer,
        friction_isolator::variables::Type::Boolean => Kind::Boolean,
    }
}

/// The serialized state at the end of `r`, with its file name.
fn seed(r: &Run) -> (String, Vec<u8>) {
    let mut i = Instance::new(
        "seed".into(),
        Box::new(|_, _, _| {}),
        r.version,
        Interface::CoSimulation,
    );
    i.early_return_allowed = true;
    i.setup_experiment(r.start, r.stop).unwrap();
    for (name, value) in r.set {
        i.set_many(&[by_name(name).unwrap().vr], &[*value], kind(name)).unwrap();
    }
    if let Some((n, dt)) = r.steps {
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        for _ in 0..n {
            let t = i.time();
            i.do_step(t, dt).unwrap();
        }
        if r.terminate {
            i.state = State::Terminated;
        }
    }
    let prefix = match r.version {
        Version::Fmi2 => "fmi2",
        Version::Fmi3 => "fmi3",
    };
    let bytes = serialize(&i.save(), r.version.token()).unwrap();
    (format!("state-{prefix}-{}", r.name), bytes)
}

#[test]
fn fmu_state_seeds_are_what_the_fmu_serializes() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/fmu_state");
    let seeds: Vec<_> = runs().iter().map(seed).collect();
    if std::env::var_os("ISOLATOR_WRITE_FUZZ_SEEDS").is_some() {
        std::fs::create_dir_all(&dir).unwrap();
        for (name, bytes) in &seeds {
            std::fs::write(dir.join(name), bytes).unwrap();
        }
    }
    for (name, bytes) in &seeds {
        let path = dir.join(name);
        let committed = std::fs::read(&path).unwrap_or_default();
        assert!(
            &committed == bytes,
            "{} is missing or stale (the state format or the defaults changed): \
             run `ISOLATOR_WRITE_FUZZ_SEEDS=1 cargo test -p isolator-fmu --test fuzz_seeds` and commit the seeds",
            path.display()
        );
    }
}
