//! Bad input gets a typed error, and no input makes the core panic.

use isolator_core::{ParamError, Params, Simulator, State, StepError, MAX_TIME, PARAMETERS};

#[test]
fn invalid_parameters_are_typed_errors_that_name_the_parameter() {
    let bad: &[(&str, f64, &str)] = &[
        ("m1", 0.0, "m1"),
        ("m1", -1.0, "m1"),
        ("m2", f64::NAN, "m2"),
        ("k1", -0.1, "k1"),
        ("c2", f64::INFINITY, "c2"),
        ("F", -3.0, "F"),
        ("static_friction_ratio", 0.99, "static_friction_ratio"),
        ("configuration", 3.0, "configuration"),
        ("friction_law", 1.5, "friction_law"),
        ("excitation", -1.0, "excitation"),
        ("smoothing", 0.0, "smoothing"),
        ("pulse_duration", -1.0, "pulse_duration"),
    ];
    for &(name, value, named) in bad {
        let mut p = Params::default();
        let before = p;
        let e = p.set(name, value).unwrap_err();
        assert_eq!(e.name(), Some(named), "{name} = {value}: {e}");
        assert_eq!(p, before, "a rejected value changes nothing");
        assert!(format!("{e}").contains(named));
    }
    assert_eq!(Params::default().set("nope", 1.0), Err(ParamError::UnknownName));

    // Fields set directly are checked by validate() and by Simulator::new.
    let p = Params {
        m2: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        Simulator::<f64>::new(&p, 0.01),
        Err(ParamError::MustBePositive { name: "m2", .. })
    ));
    let p = Params {
        configuration: isolator_core::Configuration::SingleDof,
        k1: 0.0,
        ..Default::default()
    };
    assert_eq!(Simulator::<f64>::new(&p, 0.01).unwrap_err(), ParamError::NoTimeScale);
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            Simulator::<f64>::new(&Params::default(), h),
            Err(ParamError::BadStep { .. })
        ));
    }
}

#[test]
fn a_smoothed_law_too_stiff_for_its_sub_steps_is_refused_as_such() {
    let mut p = Params::default();
    p.set("friction_law", 1.0).unwrap();
    p.set("smoothing", 1e12).unwrap();
    let e = Simulator::<f64>::new(&p, 0.01).unwrap_err();
    let ParamError::TooStiff { stiffness, step, limit } = e else {
        panic!("expected TooStiff, got {e:?}")
    };
    assert!(stiffness * step > limit, "{e}");
    let text = e.to_string();
    assert!(text.contains("too stiff") && text.contains("`smoothing`"), "{text}");
    assert!(!text.contains("got -"), "no negated value: {text}");
    assert_eq!(e.name(), Some("smoothing"));
    // The same law a thousand times softer is accepted.
    p.set("smoothing", 1e3).unwrap();
    assert!(Simulator::<f64>::new(&p, 0.01).is_ok());
}

#[test]
fn a_system_too_fast_for_f32_is_refused_in_f32_and_stepped_in_f64() {
    // ω ≈ 3e4 rad/s: the f32 Taylor terms (ρ^10/10! times the state) would overflow.
    let mut p = Params::default();
    p.set("k1", 1e9).unwrap();
    let h = p.effective_pulse_duration() / 1000.0;
    let e = Simulator::<f32>::new(&p, h).unwrap_err();
    let ParamError::TooFastForScalar { rate, limit, scalar } = e else {
        panic!("expected TooFastForScalar, got {e:?}")
    };
    assert!(
        rate > limit && scalar == "f32" && (900.0..1100.0).contains(&limit),
        "{e}"
    );
    assert!(e.to_string().contains("f32"), "{e}");
    let mut sim = Simulator::<f64>::new(&p, h).unwrap();
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    assert!(sim.outputs().to_array().iter().all(|v| v.is_finite()));
    // The headline sets stay well inside f32's range.
    assert!(Simulator::<f32>::new(&Params::default(), 1e-3).is_ok());
}

#[test]
fn bad_steps_and_inputs_are_refused_and_change_nothing() {
    let mut p = Params::default();
    p.set("excitation", 0.0).unwrap();
    let mut sim = Simulator::<f64>::new(&p, 0.01).unwrap();
    sim.advance(0.01, 1.0, 2.0).unwrap();
    let before = sim.state();
    for (dt, a0, a1, err) in [
        (0.0, 0.0, 0.0, StepError::BadStep),
        (-0.1, 0.0, 0.0, StepError::BadStep),
        (f64::NAN, 0.0, 0.0, StepError::BadStep),
        (0.01, f64::NAN, 0.0, StepError::BadInput),
        (0.01, 0.0, f64::INFINITY, StepError::BadInput),
        (1e-300, 0.0, 1e10, StepError::BadInput),
        (1e9, 0.0, 0.0, StepError::TooLong),
    ] {
        assert_eq!(sim.advance(dt, a0, a1), Err(err), "dt {dt} a {a0} {a1}");
        assert_eq!(sim.state(), before);
    }
    assert_eq!(sim.set_base_acceleration(f64::NAN), Err(StepError::BadInput));
    let mut s = sim.state();
    s.x[2] = f64::NAN;
    assert_eq!(sim.set_state(&s), Err(StepError::BadState));
}

/// Regression (core_params fuzzer, the long run): a held input beyond the inputs' bound, set
/// at t = 0, then held by a step (which checks nothing), took the base to 1e300 m in one
/// internal step and the outputs to NaN. It is refused like the same value given to advance.
#[test]
fn a_held_input_beyond_range_is_refused_when_set() {
    for a in [-1.1978112849941673e307, 2e12, f64::INFINITY] {
        let p = Params {
            excitation: isolator_core::Excitation::External,
            pulse_duration: 1.0,
            ..Default::default()
        };
        let mut sim = Simulator::<f64>::new(&p, 0.01).unwrap();
        let before = sim.state();
        assert_eq!(sim.set_base_acceleration(a), Err(StepError::BadInput), "{a}");
        assert_eq!(sim.state(), before);
        sim.step_internal().unwrap();
        assert!(sim.outputs().to_array().iter().all(|v| v.is_finite()));
    }
    let mut sim = Simulator::<f32>::new(&Params::default(), 0.01).unwrap();
    assert_eq!(
        sim.set_base_acceleration(1e12),
        Ok(()),
        "ignored by the pulse, but in range"
    );
}

#[test]
fn configure_in_place_equals_new_and_a_refused_configuration_changes_nothing() {
    let p = Params::default();
    let h = p.effective_pulse_duration() / 500.0;
    let mut fresh = Simulator::<f64>::new(&p, h).unwrap();
    // A blank simulator refuses to advance until configured.
    let mut sim = Simulator::<f64>::BLANK;
    assert_eq!(sim.advance(h, 0.0, 0.0), Err(StepError::TooLong));
    sim.configure(&p, h).unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
        fresh.step().unwrap();
    }
    assert_eq!(sim.state(), fresh.state());
    let before = sim.state();
    let mut bad = p;
    bad.m2 = -1.0;
    assert!(matches!(
        sim.configure(&bad, h),
        Err(ParamError::MustBePositive { name: "m2", .. })
    ));
    assert!(matches!(sim.configure(&p, f64::NAN), Err(ParamError::BadStep { .. })));
    assert_eq!(sim.state(), before);
    assert_eq!(sim.params(), &p);
    sim.step().unwrap();
    fresh.step().unwrap();
    assert_eq!(sim.state(), fresh.state());
}

/// xorshift64*: reproducible pseudo-random numbers without a dependency.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Mostly sensible values, sometimes extreme or invalid ones.
    fn value(&mut self, default: f64) -> f64 {
        match (self.unit() * 10.0) as u32 {
            0 => {
                [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-300, 1e300, f64::MIN_POSITIVE][(self.unit() * 7.0) as usize % 7]
            }
            1 => 10f64.powf(self.unit() * 16.0 - 8.0),
            2 => (self.unit() * 3.0).floor(),
            _ => default * (0.2 + self.unit() * 3.0),
        }
    }
}

#[test]
fn random_parameters_steps_and_inputs_never_panic_and_stay_finite() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut valid, mut runs_with_events, mut checked32) = (0, 0, 0);
    for _ in 0..2000 {
        let mut p = Params::default();
        for (i, info) in PARAMETERS.iter().enumerate() {
            if rng.unit() < 0.5 {
                let _ = p.set_index(i, rng.value(info.default.max(0.5)));
            }
        }
        // Keep the smoothed laws rare: they are RK4 and slow by design.
        if rng.unit() < 0.98 {
            p.friction_law = isolator_core::FrictionLaw::Coulomb;
        }
        let h = rng.value(0.01);
        let Ok(mut sim) = Simulator::<f64>::new(&p, h) else {
            continue;
        };
        let mut sim32 = match Simulator::<f32>::new(&p, h) {
            Ok(sim) => sim,
            Err(ParamError::TooFastForScalar { scalar: "f32", .. }) => Simulator::BLANK,
            Err(e) => panic!("f32 refused what f64 took ({e}): {p:?}"),
        };
        valid += 1;
        for _ in 0..20 {
            // Up to ~1e4 internal steps a call keeps the test fast; longer calls are refused.
            let dt = rng.value(h).min(100.0 * sim.internal_step());
            let (a0, a1) = (rng.value(3.0) - 3.0, rng.value(3.0) - 3.0);
            let (a0, a1) = if rng.unit() < 0.1 {
                (a0, a1)
            } else {
                (a0.clamp(-1e6, 1e6), a1.clamp(-1e6, 1e6))
            };
            let ok = sim.advance(dt, a0, a1).is_ok();
            let ok32 = sim32.advance(dt as f32, a0 as f32, a1 as f32).is_ok();
            if ok {
                let o = sim.outputs().to_array();
                assert!(o.iter().all(|v| v.is_finite()), "{p:?}\n{o:?}");
            }
            if ok32 {
                let o = sim32.outputs().to_array();
                assert!(o.iter().all(|v| v.is_finite()), "f32: {p:?}\n{o:?}");
                checked32 += 1;
            }
        }
        if sim.outputs().events > 0 {
            runs_with_events += 1;
        }
    }
    assert!(
        valid > 500 && runs_with_events > 50 && checked32 > 5000,
        "coverage: {valid} valid runs, {runs_with_events} with events, {checked32} f32 advances"
    );
}

/// Fuzzing findings (target core_params, #21): a finite but huge state was accepted and its
/// outputs (k·x/m) or its next step were not finite; a step or an advance so long that it moves
/// a mass with no spring beyond f32's range was accepted. Now each is refused, changing nothing.
#[test]
fn states_and_steps_beyond_the_scalars_range_are_refused() {
    let h = 0.015426658093970591;
    let mut sim = Simulator::<f64>::new(&Params::default(), h).unwrap();
    let before = sim.state();
    for (index, value) in [(0, -7.261270309443668e307), (2, -4.185805088655234e307), (2, 1e13)] {
        let mut s = before;
        s.x[index] = value;
        assert_eq!(sim.set_state(&s), Err(StepError::BadState), "x[{index}] = {value:e}");
        assert_eq!(sim.state(), before);
    }
    sim.step().unwrap();
    assert!(sim.outputs().to_array().iter().all(|v| v.is_finite()));
    assert!(matches!(
        Simulator::<f64>::new(&Params::default(), 1e13),
        Err(ParamError::BadStep { .. })
    ));

    // No spring, no friction, the largest input: in f32 an advance of 1e19 s (within the work
    // limit at a step of 1e12 s) would move the mass by 5e49 m; a call is at most 1e12 s.
    let mut p = Params::default();
    for (name, value) in [
        ("excitation", 0.0),
        ("k1", 0.0),
        ("k2", 0.0),
        ("F", 0.0),
        ("pulse_duration", 1.0),
    ] {
        p.set(name, value).unwrap();
    }
    let mut sim = Simulator::<f32>::new(&p, 1e11).unwrap();
    let before = sim.state();
    assert_eq!(sim.advance(1e19, 1e12, 1e12), Err(StepError::TooLong));
    assert_eq!(sim.state(), before);

    // Calls of 1e11 s each, the input held at its bound: the 27th of 1e12 s would have taken
    // x_base to infinity (1e12·(2.7e13)²/2 > 3.4e38); the time ends at MAX_TIME instead.
    sim.set_base_acceleration(1e12).unwrap();
    for call in 0.. {
        let before = sim.state();
        let result = if call % 2 == 0 {
            sim.step()
        } else {
            sim.advance(1e11, 1e12, 1e12)
        };
        assert!(sim.outputs().to_array().iter().all(|v| v.is_finite()), "call {call}");
        if let Err(e) = result {
            assert_eq!(e, StepError::PastEnd);
            assert_eq!(sim.state(), before, "a refused call changes nothing");
            assert!(f64::from(sim.time()) > MAX_TIME - 1.5e11, "refused at {} s", sim.time());
            assert!(format!("{e}").contains("1e12 s"), "{e}");
            break;
        }
    }
    assert_eq!(sim.step_internal(), Err(StepError::PastEnd));
}

#[test]
fn a_state_past_the_end_of_time_or_with_the_base_beyond_range_is_refused() {
    let mut sim = Simulator::<f64>::new(&Params::default(), 1e-3).unwrap();
    let good = sim.state();
    for (what, change) in [
        (
            "time past the end",
            (|s: &mut State<f64>| s.t = MAX_TIME * 1.5) as fn(&mut State<f64>),
        ),
        ("negative time", |s| s.t = -1.0),
        ("base displacement", |s| s.ub = 1e13),
        ("base velocity", |s| s.vb = -1e13),
    ] {
        let mut s = good;
        change(&mut s);
        let e = sim.set_state(&s).unwrap_err();
        assert_eq!(e, StepError::BadState, "{what}");
        assert!(format!("{e}").contains("state"), "{what}: {e}");
        assert_eq!(sim.state(), good, "{what}");
    }
    let mut s = good;
    s.t = MAX_TIME;
    sim.set_state(&s).unwrap();
    assert_eq!(sim.step(), Err(StepError::PastEnd));
}
