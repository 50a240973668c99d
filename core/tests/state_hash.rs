//! Bit-for-bit regression: a hash of the whole state after every step, over parameter sets
//! that take every path of the stepper (quiet steps, Taylor segments, every transition, the
//! pulse end, external ramps, early returns, a change of F mid-run, the smoothed laws), in
//! f64 and f32, and of a sweep's a1 after every internal step.
//!
//! A change that moves any result by one bit changes a hash. If that change is intended (a
//! more accurate method, not a refactoring), say so in its commit and update the hashes.

use isolator_core::{Params, Real, Simulator, State};

/// FNV-1a over 64-bit words.
struct Hash(u64);

impl Hash {
    fn new() -> Self {
        Hash(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn real<T: Real>(&mut self, v: T) {
        self.word(v.as_f64().to_bits());
    }
    fn state<T: Real>(&mut self, s: &State<T>) {
        for &v in s.x.iter().chain(&s.peak) {
            self.real(v);
        }
        for v in [s.t, s.t_lost, s.ub, s.vb, s.stuck_time, s.dissipated, s.window_left] {
            self.real(v);
        }
        for w in [
            s.mode as u64,
            s.pulse_active as u64,
            s.events as u64,
            s.overflows as u64,
        ] {
            self.word(w);
        }
        self.word(s.window_events as u64);
        self.word(s.just_switched as u64);
    }
}

fn params(sets: &[(&str, f64)]) -> Params {
    let mut p = Params::default();
    for &(name, value) in sets {
        p.set(name, value).unwrap();
    }
    p
}

/// The cases: (name, settings).
const CASES: &[(&str, &[(&str, f64)])] = &[
    ("headline", &[]),
    ("sliding", &[("F", 0.5)]),
    ("stiff k2, sticks", &[("k2", 250.0), ("F", 8.0)]),
    ("soft k2", &[("k2", 0.4), ("F", 1.0)]),
    ("free", &[("F", 0.0)]),
    ("single-DOF", &[("configuration", 1.0), ("F", 4.0)]),
    (
        "single-DOF, static above kinetic",
        &[("configuration", 1.0), ("F", 2.0), ("static_friction_ratio", 1.5)],
    ),
    ("damped", &[("c1", 0.2), ("c2", 0.05), ("F", 1.0)]),
    ("erf", &[("friction_law", 1.0), ("smoothing", 100.0)]),
    ("tanh", &[("friction_law", 2.0), ("smoothing", 50.0)]),
    ("external", &[("excitation", 0.0), ("F", 0.5)]),
];

/// Steps a case with the pulse by `step`, or with an external input by ramps, early returns
/// and odd step lengths; changes F a third of the way; hashes the state after every call.
fn case_hash<T: Real>(p: &Params) -> u64 {
    let tp = p.effective_pulse_duration().max(1.0);
    let mut sim = Simulator::<T>::new(p, tp / 250.0).unwrap();
    let mut hash = Hash::new();
    let external = p.excitation == isolator_core::Excitation::External;
    for k in 0..750 {
        if k == 250 {
            sim.set_friction(p.F * 1.5 + 0.25).unwrap();
        }
        if external {
            let t = sim.time().as_f64();
            let a = |t: f64| T::of(if t < 1.0 { 20.0 * libm::sin(3.0 * t) } else { 0.0 });
            let dt = tp / 250.0 * if k % 3 == 0 { 1.37 } else { 1.0 };
            if k % 5 == 0 {
                let adv = sim.advance_until_event(T::of(dt), a(t), a(t + dt)).unwrap();
                hash.real(adv.advanced);
                hash.word(adv.event.is_some() as u64);
            } else {
                sim.advance(T::of(dt), a(t), a(t + dt)).unwrap();
            }
        } else {
            sim.step().unwrap();
        }
        hash.state(&sim.state());
        let o = sim.outputs().to_array();
        for v in o {
            hash.real(v);
        }
    }
    hash.0
}

#[test]
fn every_path_of_the_stepper_gives_the_same_bits_as_before() {
    // Without `peak-rows` a quiet step's peaks come from the series: the same to rounding,
    // not to the bit (see `peak_rows_agree_with_the_series`).
    let expected: &[(u64, u64)] = if cfg!(feature = "peak-rows") {
        &[
            (0xbbca84040eb3c2f0, 0x2c1d806291ee3a91), // headline
            (0x8260adcc27606621, 0x91550d2fa62e2b51), // sliding
            (0xbdfc6e97511e17f9, 0x09ffc2196caf8ba0), // stiff k2, sticks
            (0x9262abbf73c7b919, 0xd557a6d7284841e6), // soft k2
            (0x87abcfc299914f1c, 0xe300968363390420), // free
            (0x2ae021ab46bf7962, 0xdd91fb87c1d2bcb9), // single-DOF
            (0x4689bc4c6852f88f, 0xb93419ae29233643), // single-DOF, static above kinetic
            (0x701eb460dc1f73b0, 0x5a6c975d7a05bb89), // damped
            (0xc1be51c1a2d5acb3, 0x160f4b85380172f1), // erf
            (0x96b22ca97baabaed, 0xe9821feb718978bf), // tanh
            (0xfe34aba327cd7c15, 0x07d606b6913eaf43), // external
        ]
    } else {
        &[
            (0xbbca84040eb3c2f0, 0x2c1d806291ee3a91), // headline
            (0x8260adcc27606621, 0x91550d2fa62e2b51), // sliding
            (0xbdfc6e97511e17f9, 0x09ffc2196caf8ba0), // stiff k2, sticks
            (0x9262abbf73c7b919, 0xd557a6d7284841e6), // soft k2
            (0x9a23443d0bcd0a78, 0xe300968363390420), // free
            (0x2ae021ab46bf7962, 0xdd91fb87c1d2bcb9), // single-DOF
            (0x4689bc4c6852f88f, 0xb93419ae29233643), // single-DOF, static above kinetic
            (0x701eb460dc1f73b0, 0x5a6c975d7a05bb89), // damped
            (0xc1be51c1a2d5acb3, 0x160f4b85380172f1), // erf
            (0x96b22ca97baabaed, 0xe9821feb718978bf), // tanh
            (0xfe34aba327cd7c15, 0x2e0fbabf4abbfb83), // external
        ]
    };
    let got: Vec<(u64, u64)> = CASES
        .iter()
        .map(|(_, sets)| (case_hash::<f64>(&params(sets)), case_hash::<f32>(&params(sets))))
        .collect();
    for (i, (name, _)) in CASES.iter().enumerate() {
        println!("({:#018x}, {:#018x}), // {name}", got[i].0, got[i].1);
    }
    assert_eq!(got, expected);
}

/// A sweep's a1 after every internal step, through runs of quiet steps.
#[cfg(feature = "sweep")]
#[test]
fn a_sweeps_runs_give_the_same_bits_as_before() {
    use isolator_core::SweepStepper;
    let expected: &[u64] = &[
        0x9fca5c6b632efe1b, // headline
        0x9214202316bdc17d, // sliding
        0xddd32c8f1cda830b, // stiff k2, sticks
        0x20f86cb3f6b4a83b, // soft k2
        0x50cb100bae5b49f8, // free
        0xa33e8f865c6ab731, // single-DOF
        0x9bc522490d4927a3, // single-DOF, static above kinetic
        0xd2e9045afc34af29, // damped
        0x4c6b056e866db611, // erf
        0x04e4e4ee2c3fe4f8, // tanh
        0x6ef5f370234f71da, // external
    ];
    let mut got = Vec::new();
    for (_, sets) in CASES {
        let p = params(sets);
        let tp = p.effective_pulse_duration().max(1.0);
        let mut sweep = SweepStepper::<f64>::new(&p, 3.0 * tp).unwrap();
        let steps = (3.0 * tp / sweep.simulator().internal_step()).round() as usize;
        let mut hash = Hash::new();
        let mut taken = 0;
        while taken < steps {
            if taken >= steps / 3 && taken < steps / 3 + 8 {
                sweep.set_friction(p.F + 0.75).unwrap();
            }
            taken += sweep.step_internals(steps - taken, |a| hash.real(a)).unwrap();
        }
        hash.state(&sweep.simulator().state());
        got.push(hash.0);
    }
    for (i, (name, _)) in CASES.iter().enumerate() {
        println!("{:#018x}, // {name}", got[i]);
    }
    assert_eq!(got, expected);
}
