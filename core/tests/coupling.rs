//! The coupling interface: the force on the base (`base_force`) and the physical parameters
//! changed during a run (`Simulator::retune`).

use isolator_core::{Configuration, Excitation, FrictionLaw, Mode, Outputs, ParamError, Params, Simulator, PARAMETERS};

/// Damped cases in every mode family: SDOF and 2-DOF, stick-slip with static friction, a
/// smoothed law, and the external input.
fn cases() -> Vec<(&'static str, Params)> {
    let tdof = Params {
        c1: 0.05,
        c2: 0.02,
        F: 0.6,
        static_friction_ratio: 1.3,
        ..Default::default()
    };
    vec![
        ("2-DOF stick-slip", tdof),
        (
            "SDOF stick-slip",
            Params {
                configuration: Configuration::SingleDof,
                c1: 0.1,
                F: 2.0,
                ..Default::default()
            },
        ),
        (
            "2-DOF tanh",
            Params {
                friction_law: FrictionLaw::Tanh,
                smoothing: 50.0,
                ..tdof
            },
        ),
        (
            "2-DOF external input",
            Params {
                excitation: Excitation::External,
                pulse_duration: 6.0,
                ..tdof
            },
        ),
    ]
}

/// The external input of the last case: a smooth shock, m/s².
fn input(t: f64) -> f64 {
    20.0 * (-t).exp() * (3.0 * t).sin()
}

/// Steps `sim` through `steps` steps of `h`, calling `each` with the time and the outputs after
/// every one (and at t = 0).
fn run(sim: &mut Simulator<f64>, h: f64, steps: usize, mut each: impl FnMut(f64, &Outputs<f64>)) {
    each(0.0, &sim.outputs());
    for k in 0..steps {
        let t = k as f64 * h;
        sim.advance(h, input(t), input(t + h)).unwrap();
        each(sim.time(), &sim.outputs());
    }
}

/// The force on the base is what the masses' momentum says it is, −(m1·a1 + m2·a2), at every
/// step and in every mode (the two are computed from different terms: the springs, damper and
/// friction at the base against the accelerations of each mass).
#[test]
fn the_force_on_the_base_balances_the_masses_momentum() {
    for (name, p) in cases() {
        let mut sim = Simulator::<f64>::new(&p, 0.01).unwrap();
        let m2 = if p.configuration == Configuration::TwoDof {
            p.m2
        } else {
            0.0
        };
        let mut stuck_and_sliding = [false; 2];
        run(&mut sim, 0.01, 1200, |t, o| {
            stuck_and_sliding[o.stuck as usize] = true;
            let momentum = -(p.m1 * o.a1 + m2 * o.a2);
            let scale = p.m1 * o.a1.abs() + m2 * o.a2.abs() + o.friction_force.abs() + 1e-300;
            assert!(
                (o.base_force - momentum).abs() <= 1e-12 * scale,
                "{name} at t = {t}: base_force {} but -(m1 a1 + m2 a2) = {momentum}",
                o.base_force
            );
        });
        if p.friction_law == FrictionLaw::Coulomb {
            assert_eq!(stuck_and_sliding, [true; 2], "{name}: both stuck and sliding");
        }
    }
}

/// Independently of the accelerations: the impulse of the force on the base over a run is the
/// change of the masses' absolute momentum, ∫ base_force dt = −Δ(m1·v1 + m2·v2). The integral
/// is Simpson's over 1e-4 s steps. The force is smooth between transitions and jumps at them
/// (by at most Fs + F, from a stuck force to the kinetic one), so the quadrature's error is at
/// most h·(Fs + F) per transition, plus 1e-9 of the momentum scale for the smooth parts.
#[test]
fn the_impulse_on_the_base_is_the_masses_change_of_momentum() {
    for (name, p) in cases() {
        let h = 1e-4;
        let steps = 60_000; // 6 s: the pulse and the motion after it
        let mut sim = Simulator::<f64>::new(&p, h).unwrap();
        let m2 = if p.configuration == Configuration::TwoDof {
            p.m2
        } else {
            0.0
        };
        let momentum = |o: &Outputs<f64>| p.m1 * o.v1 + m2 * o.v2;
        let start = momentum(&sim.outputs());
        let (mut forces, mut scale) = (Vec::with_capacity(steps + 1), 0.0f64);
        run(&mut sim, h, steps, |_, o| {
            forces.push(o.base_force);
            scale = scale.max(momentum(o).abs());
        });
        let impulse: f64 = h / 3.0
            * forces
                .iter()
                .enumerate()
                .map(|(k, f)| {
                    f * if k == 0 || k == steps {
                        1.0
                    } else if k % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    }
                })
                .sum::<f64>();
        let change = momentum(&sim.outputs()) - start;
        let jumps = sim.outputs().events as f64 * h * p.F * (1.0 + p.static_friction_ratio);
        assert!(
            (impulse + change).abs() <= 1e-9 * scale + jumps,
            "{name}: impulse {impulse} N·s, momentum change {change} N·s (scale {scale}, jumps {jumps})"
        );
    }
}

/// A retune with the parameters the run already has changes nothing, bit for bit.
#[test]
fn retuning_to_the_same_parameters_changes_nothing() {
    for (name, p) in cases() {
        let mut a = Simulator::<f64>::new(&p, 0.01).unwrap();
        let mut b = a.clone();
        for k in 0..300 {
            if k % 50 == 25 {
                b.retune(&p).unwrap();
            }
            let t = k as f64 * 0.01;
            a.advance(0.01, input(t), input(t + 0.01)).unwrap();
            b.advance(0.01, input(t), input(t + 0.01)).unwrap();
            assert_eq!(a.outputs(), b.outputs(), "{name}, step {k}");
        }
    }
}

/// A new stiffness takes effect from the moment it is set: an undamped SDOF without friction,
/// free after the pulse, vibrates at the new frequency from the state it had (the closed form,
/// to 1e-9 of the amplitude).
#[test]
fn a_new_stiffness_changes_the_free_vibration_from_the_state_it_had() {
    let p = Params {
        configuration: Configuration::SingleDof,
        F: 0.0,
        pulse_duration: 1.0,
        ..Default::default()
    };
    let h = 0.01;
    let mut sim = Simulator::<f64>::new(&p, h).unwrap();
    for _ in 0..200 {
        sim.step().unwrap(); // to t = 2 s, after the pulse: the base is still
    }
    let (t0, z0, v0) = {
        let o = sim.outputs();
        (sim.time(), o.x1 - o.x_base, o.v1 - o.v_base)
    };
    let stiffer = Params { k1: 4.0, ..p };
    sim.retune(&stiffer).unwrap();
    let w = (stiffer.k1 / stiffer.m1).sqrt();
    let amplitude = z0.hypot(v0 / w);
    for _ in 0..500 {
        sim.step().unwrap();
        let (o, tau) = (sim.outputs(), sim.time() - t0);
        let exact = z0 * (w * tau).cos() + v0 / w * (w * tau).sin();
        assert!(
            ((o.x1 - o.x_base) - exact).abs() <= 1e-9 * amplitude,
            "t = {}: z1 {} against {exact}",
            sim.time(),
            o.x1 - o.x_base
        );
    }
}

/// Friction lowered under a stuck mass lets it go at once; raised again, it can stick again.
#[test]
fn friction_lowered_under_a_stuck_mass_lets_it_slide() {
    // A held input of 1 m/s² needs 1 N on the 1 kg mass; F = 3 N holds it.
    let p = Params {
        configuration: Configuration::SingleDof,
        excitation: Excitation::External,
        pulse_duration: 1.0,
        F: 3.0,
        ..Default::default()
    };
    let mut sim = Simulator::<f64>::new(&p, 0.01).unwrap();
    sim.advance(0.01, 1.0, 1.0).unwrap();
    assert_eq!(sim.mode(), Mode::Stick);
    sim.retune(&Params { F: 0.5, ..p }).unwrap();
    assert_eq!(sim.mode(), Mode::SlipNeg, "1 N needed, 0.5 N available");
    assert_eq!(sim.params().F, 0.5);
    assert_eq!(sim.outputs().events, 1);
}

/// A parameter that is not tunable is refused by name and nothing changes; a length-0 pulse
/// keeps the length of the run's start.
#[test]
fn only_the_physical_parameters_change_during_a_run() {
    let p = Params::default();
    assert_eq!(p.pulse_duration, 0.0, "the default pulse lasts one natural period");
    let mut sim = Simulator::<f64>::new(&p, 0.01).unwrap();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let before = sim.state();
    let tunable: Vec<&str> = PARAMETERS.iter().filter(|p| p.tunable).map(|p| p.name).collect();
    assert_eq!(
        tunable,
        [
            "m1",
            "m2",
            "k1",
            "k2",
            "c1",
            "c2",
            "F",
            "static_friction_ratio",
            "smoothing"
        ]
    );
    for (name, value) in [
        ("configuration", 1.0),
        ("friction_law", 1.0),
        ("excitation", 0.0),
        ("pulse_amplitude", 5.0),
        ("pulse_duration", 3.0),
        ("max_internal_step", 1e-3),
    ] {
        let mut q = p;
        q.set(name, value).unwrap();
        let e = sim.retune(&q).unwrap_err();
        assert_eq!(e, ParamError::NotTunable { name }, "{name}");
        assert!(
            e.to_string().contains(name) && e.to_string().contains("static_friction_ratio"),
            "{e}"
        );
        assert_eq!(sim.state(), before, "{name}: a refused retune changes nothing");
    }
    // Refused for the new values themselves: nothing changes either.
    assert!(sim.retune(&Params { k1: -1.0, ..p }).is_err());
    assert_eq!(sim.state(), before);

    let t1 = p.first_natural_period().unwrap();
    sim.retune(&Params { m1: 2.0, ..p }).unwrap();
    assert_eq!(sim.params().pulse_duration, t1, "the pulse under way keeps its length");
    // Asked again with pulse_duration = 0, or with the length itself: both are the same pulse.
    sim.retune(&Params { m1: 1.5, ..p }).unwrap();
    sim.retune(&Params {
        m1: 1.5,
        pulse_duration: t1,
        ..p
    })
    .unwrap();
    assert_eq!(sim.state().t, before.t);
}

/// A stiff spring put on a mass that has drifted far: in f32 the new spring's force per kg
/// (k1/m1 · z1 = 8.1e5 · 1.2e33) is beyond f32's range, so the retune is refused and the run
/// goes on unchanged. (A free mass under a held 1e12 m/s² for 5e10 s; the new system's rate,
/// 900 1/s, is within what f32 steps, and its work within the limit.)
#[test]
fn a_retune_whose_outputs_would_overflow_is_refused() {
    let p = Params {
        configuration: Configuration::SingleDof,
        excitation: Excitation::External,
        pulse_duration: 1.0,
        k1: 0.0,
        F: 0.0,
        ..Default::default()
    };
    let h = 5e3;
    let mut sim = Simulator::<f32>::new(&p, h).unwrap();
    sim.advance(h as f32, 1e12, 1e12).unwrap();
    for _ in 1..10_000_000 {
        sim.step().unwrap();
    }
    let before = sim.state();
    // The mass stays where it was; the base, and with it z1 = x1 − x_base, has gone 1.2e33 m.
    let o = sim.outputs();
    assert!((o.x1 - o.x_base).abs() > 1e33, "{}", o.x1 - o.x_base);
    assert_eq!(
        sim.retune(&Params { k1: 8.1e5, ..p }),
        Err(ParamError::StateBeyondRange)
    );
    assert_eq!(sim.state(), before);
    assert_eq!(sim.params().k1, 0.0);
    sim.step().unwrap();
    assert!(sim.outputs().to_array().iter().all(|v| v.is_finite()));
}
