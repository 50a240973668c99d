//! The work model (`isolator_core::work`): costly sets are refused at configure time with the
//! parameters and numbers named, and whatever is accepted takes the work the model states.

use isolator_core::{
    Configuration, ParamError, Params, RateTerm, Simulator, StepError, StepSetBy, Work, MAX_WORK_PER_CALL,
    UNITS_PER_RK4_SUBSTEP,
};

/// The error of a refused configuration (a simulator's Debug is too long for a failure message).
fn refusal<T>(result: Result<T, ParamError>) -> ParamError {
    match result {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

/// A row of the refusals' table: the set, and what its refusal must say.
type Refusal<'a> = (&'a [(&'a str, f64)], RateTerm, StepSetBy, &'a str);

fn params(sets: &[(&str, f64)]) -> Params {
    let mut p = Params::default();
    for &(name, value) in sets {
        p.set(name, value).unwrap();
    }
    p
}

/// Issue 21's stiff set and its relatives: each fast term of the rate bound, and a tiny
/// `max_internal_step`, are refused as too much work, naming what to change.
#[test]
fn costly_sets_are_refused_naming_the_parameters_and_the_numbers() {
    let stiff_sdof = [
        ("configuration", 1.0),
        ("m1", 1e-9),
        ("k1", 1e12),
        ("pulse_duration", 1.0),
    ];
    let cases: &[Refusal] = &[
        (
            &stiff_sdof,
            RateTerm::NaturalFrequency,
            StepSetBy::FastestRate,
            "k1 and m1",
        ),
        (
            &[("m2", 1e-9), ("k2", 1e12)],
            RateTerm::NaturalFrequency,
            StepSetBy::FastestRate,
            "k1, k2, m1 and m2",
        ),
        (
            &[("configuration", 1.0), ("m1", 1e-9), ("c1", 1.0)],
            RateTerm::Damping,
            StepSetBy::FastestRate,
            "c1 and m1",
        ),
        (
            &[("pulse_duration", 1e-12)],
            RateTerm::Pulse,
            StepSetBy::FastestRate,
            "pulse_duration",
        ),
        (
            &[("max_internal_step", 1e-12)],
            RateTerm::NaturalFrequency,
            StepSetBy::MaxInternalStep,
            "max_internal_step",
        ),
    ];
    for &(sets, term, set_by, named) in cases {
        let p = params(sets);
        let e = refusal(Simulator::<f64>::new(&p, 0.1));
        let ParamError::TooMuchWork { work, limit } = e else {
            panic!("{sets:?}: {e}");
        };
        assert_eq!(
            (work.leading_term, work.step_set_by, limit),
            (term, set_by, MAX_WORK_PER_CALL),
            "{sets:?}"
        );
        assert!(work.per_step() > limit);
        let message = e.to_string();
        for part in [named, &format!("{:.3e}", work.internal_steps), "1.000e7"] {
            assert!(message.contains(part), "{sets:?}: `{part}` missing from: {message}");
        }
    }
    // The example in numbers: ρ = √(k1/m1) = 3.162e10 1/s, h = 1/(2ρ), 6.3e9 steps.
    let p = params(&stiff_sdof);
    let work = Work::of(&p, 0.1).unwrap();
    let rho = (p.k1 / p.m1).sqrt() + 2.0 * (p.c1 + p.c2) / p.m1 + 2.0 * std::f64::consts::PI / p.pulse_duration;
    assert!(
        (work.fastest_rate / rho - 1.0).abs() < 1e-15,
        "{} vs {rho}",
        work.fastest_rate
    );
    assert!((3.16e10..3.17e10).contains(&rho));
    assert_eq!(work.internal_steps, (0.1 * 2.0 * work.fastest_rate).ceil());
}

/// A smoothed law is refused as too stiff per internal step, or as too much work per step
/// (its RK4 sub-steps counted), naming `smoothing`.
#[test]
fn a_costly_smoothed_law_is_refused_with_its_sub_steps_counted() {
    let p = params(&[("friction_law", 1.0), ("smoothing", 1e6), ("F", 1.0)]);
    let work = Work::of(&p, 1.0).unwrap();
    let sub_steps = (work.internal_step * work.stiffness).ceil() + 1.0;
    assert_eq!(work.units_per_internal_step, sub_steps * UNITS_PER_RK4_SUBSTEP);
    let e = refusal(Simulator::<f64>::new(&p, 1.0));
    assert!(matches!(e, ParamError::TooMuchWork { .. }), "{e}");
    assert!(e.to_string().contains("`smoothing`"), "{e}");
    // Within a smaller step it fits.
    let short = MAX_WORK_PER_CALL / work.per_second() / 2.0;
    Simulator::<f64>::new(&p, short).unwrap();
}

/// The default sets cost what the model says: a step of the internal step is one unit, and
/// a simulated second about 2ρ units.
#[test]
fn the_model_states_the_work_per_step_and_per_second() {
    for configuration in [Configuration::SingleDof, Configuration::TwoDof] {
        let p = Params {
            configuration,
            ..Default::default()
        };
        let tp = p.effective_pulse_duration();
        let work = Work::of(&p, tp).unwrap();
        assert_eq!(work.step_set_by, StepSetBy::FastestRate);
        let two_rho = 2.0 * work.fastest_rate;
        assert!(work.per_second() >= two_rho && work.per_second() < two_rho * (1.0 + 1.0 / work.internal_steps));
        assert_eq!(work.of_run(10.0 * tp), 10.0 * work.per_step());
        let sim = Simulator::<f64>::new(&p, tp).unwrap();
        assert_eq!(sim.internal_step(), work.internal_step);
        // A step shorter than the internal step is one unit.
        let short = Work::of(&p, work.internal_step / 3.0).unwrap();
        assert_eq!((short.per_step(), short.step_set_by), (1.0, StepSetBy::CallerStep));
    }
}

/// A caller's own limit (the firmware's) refuses what the host accepts, and bounds every
/// later advance: nothing longer than the limit allows is taken.
#[test]
fn a_callers_limit_bounds_the_set_and_every_advance() {
    let mut p = Params::default();
    p.set("excitation", 0.0).unwrap();
    let h = 1.0;
    let work = Work::of(&p, h).unwrap();
    assert!(work.per_step() > 1.0);
    let mut sim = Simulator::<f64>::BLANK;
    let e = refusal(sim.configure_within(&p, h, work.per_step() - 1.0));
    assert!(matches!(e, ParamError::TooMuchWork { .. }), "{e}");
    sim.configure_within(&p, h, work.per_step()).unwrap();
    sim.advance(h, 0.0, 0.0).unwrap();
    let before = sim.state();
    assert_eq!(sim.advance(h * 1.5, 0.0, 0.0), Err(StepError::TooLong));
    assert_eq!(sim.state(), before);
    // The host's limit: the longest advance is MAX_WORK_PER_CALL internal steps.
    let mut sim = Simulator::<f64>::new(&p, h).unwrap();
    let longest = MAX_WORK_PER_CALL * work.internal_step;
    assert_eq!(sim.advance(longest * 1.000001, 0.0, 0.0), Err(StepError::TooLong));
}

/// Random accepted sets never exceed the limit: configure's answer and the model agree.
#[test]
fn every_accepted_set_is_within_the_limit() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let (mut accepted, mut refused) = (0, 0);
    for _ in 0..2000 {
        let mut p = Params::default();
        // Log-uniform masses, stiffnesses and dampings over the accepted range.
        for name in ["m1", "m2", "k1", "k2", "c1", "c2"] {
            let exponent = (next() % 22) as i32 - 9;
            let _ = p.set(name, 10f64.powi(exponent));
        }
        p.configuration = if next() % 2 == 0 {
            Configuration::SingleDof
        } else {
            Configuration::TwoDof
        };
        let h = 10f64.powi((next() % 8) as i32 - 6);
        let Ok(work) = Work::of(&p, h) else { continue };
        match Simulator::<f64>::new(&p, h) {
            Ok(_) => {
                assert!(work.per_step() <= MAX_WORK_PER_CALL, "{p:?} h {h}");
                accepted += 1;
            }
            Err(ParamError::TooMuchWork { work: w, .. }) => {
                assert_eq!(w, work);
                refused += 1;
            }
            Err(_) => {}
        }
    }
    assert!(
        accepted > 100 && refused > 100,
        "accepted {accepted}, refused {refused}"
    );
}

/// A fuzzing finding (fmu_state, #21): a smoothed law's sub-steps were capped per internal
/// step and internal steps per call, separately, so one accepted call could take 1e13 RK4
/// sub-steps (an fmi3DoStep ran for more than 87 s). Now a call's sub-steps count against the
/// limit, also after F (which the law's stiffness grows with) is raised during the run.
#[test]
fn a_smoothed_laws_call_is_bounded_also_after_friction_is_raised() {
    let p = params(&[("friction_law", 1.0), ("smoothing", 1e6), ("F", 1.0)]);
    let h = 0.01;
    let mut sim = Simulator::<f64>::new(&p, h).unwrap();
    let work = Work::of(&p, h).unwrap();
    let longest = (MAX_WORK_PER_CALL / work.units_per_internal_step).floor() * work.internal_step;
    assert_eq!(sim.advance(longest * 1.01, 0.0, 0.0), Err(StepError::TooLong));
    // Five times the friction: five times the sub-steps, a fifth of the longest call.
    sim.set_friction(5.0).unwrap();
    let stiffer = Work::of(&Params { F: 5.0, ..p }, h).unwrap();
    let longest = (MAX_WORK_PER_CALL / stiffer.units_per_internal_step).floor() * stiffer.internal_step;
    assert_eq!(sim.advance(longest * 1.01, 0.0, 0.0), Err(StepError::TooLong));
    // So stiff that one step is beyond the limit: refused, nothing changes.
    let before = sim.state();
    let e = refusal(sim.set_friction(1e3));
    assert!(
        matches!(e, ParamError::TooMuchWork { .. } | ParamError::TooStiff { .. }),
        "{e}"
    );
    assert_eq!((sim.state(), sim.params().F), (before, 5.0));
    sim.advance(h, 0.0, 0.0).unwrap();
}
