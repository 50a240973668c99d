//! The Model Exchange Jacobian (`Simulator::jacobian`) against two independent references, in
//! every mode (stuck, sliding either way, free) of both configurations, under the pulse and
//! an external input, with the exact and the smoothed laws:
//! - central finite differences of `derivatives()` and `outputs()`, perturbing each state, a_in
//!   and F in turn, with the mode held (as between events);
//! - the mode matrices written out from the paper's equations (3.1, 4.1–4.2), and momentum
//!   balance for the base force.

use isolator_core::continuous::{Jacobian, KNOWN_A_IN, KNOWN_COUNT, KNOWN_FRICTION, STATE_COUNT};
use isolator_core::{Configuration, Excitation, FrictionLaw, Mode, Params, Simulator, OUTPUTS};

/// Cases whose runs visit every mode: stuck, sliding both ways and free.
fn cases() -> Vec<(&'static str, Params)> {
    let tdof = Params {
        F: 0.4,
        c1: 0.05,
        c2: 0.02,
        static_friction_ratio: 1.5,
        ..Default::default()
    };
    let sdof = Params {
        configuration: Configuration::SingleDof,
        F: 4.0,
        c1: 0.1,
        ..Default::default()
    };
    let external = Params {
        excitation: Excitation::External,
        ..tdof
    };
    let smoothed = |law, p: Params| Params {
        friction_law: law,
        smoothing: 50.0,
        ..p
    };
    vec![
        ("2-DOF, pulse", tdof),
        ("SDOF, pulse", sdof),
        ("2-DOF, external input", external),
        (
            "SDOF, external input",
            Params {
                excitation: Excitation::External,
                ..sdof
            },
        ),
        ("2-DOF, no friction", Params { F: 0.0, ..tdof }),
        ("2-DOF, tanh", smoothed(FrictionLaw::Tanh, tdof)),
        ("2-DOF, erf, external input", smoothed(FrictionLaw::Erf, external)),
        ("SDOF, erf", smoothed(FrictionLaw::Erf, sdof)),
    ]
}

/// The external input: a sine of 20 m/s² and period 2 s, ramped over each step.
fn a_in(t: f64) -> f64 {
    20.0 * (std::f64::consts::PI * t).sin()
}

/// The simulator in the middle of the first stretch of each mode its run visits, over 3 s.
fn in_every_mode(p: &Params) -> Vec<Simulator<f64>> {
    let dt = 1e-3;
    let mut sim = Simulator::<f64>::new(p, dt).unwrap();
    let mut run = Vec::new();
    for _ in 0..3000 {
        let t = sim.time();
        if p.excitation == Excitation::External {
            sim.advance(dt, a_in(t), a_in(t + dt)).unwrap();
            // Model Exchange holds a_in between the importer's settings.
            sim.set_base_acceleration(a_in(t + dt)).unwrap();
        } else {
            sim.step().unwrap();
        }
        run.push(sim.clone());
    }
    Mode::ALL
        .iter()
        .filter_map(|&mode| {
            let start = run.iter().position(|s| s.mode() == mode)?;
            let len = run[start..].iter().take_while(|s| s.mode() == mode).count();
            Some(run[start + len / 2].clone())
        })
        .collect()
}

/// The rates and outputs, the unknowns in the Jacobian's row order.
fn unknowns(sim: &Simulator<f64>) -> Vec<f64> {
    let mut u = sim.derivatives().to_vec();
    u.extend(sim.outputs().to_array());
    u
}

/// The simulator with known `k` moved by `delta` (the mode must stay).
fn perturbed(sim: &Simulator<f64>, k: usize, delta: f64) -> Simulator<f64> {
    let mut s = sim.clone();
    match k {
        KNOWN_A_IN => s.set_base_acceleration(s.outputs().a_base + delta).unwrap(),
        KNOWN_FRICTION => s.set_friction(s.params().F + delta).unwrap(),
        _ => {
            let mut x = s.continuous_states();
            x[k] += delta;
            s.set_continuous_states(&x).unwrap();
        }
    }
    assert_eq!(s.mode(), sim.mode(), "known {k} moved the mode");
    s
}

/// Every row of the Jacobian, rates first, as the unknowns.
fn rows(j: &Jacobian<f64>) -> Vec<[f64; KNOWN_COUNT]> {
    let row = |m: &dyn Fn(usize, usize) -> f64, i| std::array::from_fn(|k| m(i, k));
    let mut r: Vec<_> = (0..STATE_COUNT).map(|i| row(&|i, k| j.rates[(i, k)], i)).collect();
    r.extend((0..OUTPUTS.len()).map(|i| row(&|i, k| j.outputs[(i, k)], i)));
    r
}

fn name(row: usize) -> String {
    match row.checked_sub(STATE_COUNT) {
        Some(o) => OUTPUTS[o].name.to_string(),
        None => format!("der({})", isolator_core::continuous::CONTINUOUS_STATES[row].0),
    }
}

/// Central differences with steps of 1e-6 of each known's scale agree with the Jacobian to
/// 1e-6 of the row's size (the largest change of the unknown for a change of a known by its
/// scale; plus 1e-12 absolute): the functions are affine in all but
/// the smoothed law's force and the work rate, whose second derivatives give the largest
/// errors (measured: at most 3.8e-8 of the size).
#[test]
fn the_jacobian_is_the_derivative_of_the_rates_and_outputs_in_every_mode() {
    let mut modes_seen = Vec::new();
    let mut worst: f64 = 0.0;
    for (case, p) in cases() {
        for sim in in_every_mode(&p) {
            modes_seen.push((p.configuration, sim.mode()));
            let j = rows(&sim.jacobian());
            let x = sim.continuous_states();
            let scale = |k: usize| match k {
                KNOWN_A_IN => 20.0,
                KNOWN_FRICTION => p.F.max(1.0),
                _ => x[k].abs().max(0.01),
            };
            let movable = |k: usize| match k {
                KNOWN_A_IN => p.excitation == Excitation::External,
                KNOWN_FRICTION => p.F > 0.0,
                // Configuration 1 holds the second mass's states at 0.
                1 | 3 => p.configuration == Configuration::TwoDof,
                _ => true,
            };
            for k in 0..KNOWN_COUNT {
                if !movable(k) {
                    // The known does not act in this case: its column is 0.
                    for (r, row) in j.iter().enumerate() {
                        assert_eq!(row[k], 0.0, "{case}, {:?}: d {}/d known {k}", sim.mode(), name(r));
                    }
                    continue;
                }
                let h = 1e-6 * scale(k);
                let (up, down) = (unknowns(&perturbed(&sim, k, h)), unknowns(&perturbed(&sim, k, -h)));
                for (r, row) in j.iter().enumerate() {
                    let fd = (up[r] - down[r]) / (2.0 * h);
                    // The unknown's change for a change of each known by its scale.
                    let size = (0..KNOWN_COUNT).fold(0.0f64, |a, c| a.max(row[c].abs() * scale(c)));
                    let err = (fd - row[k]).abs() * scale(k);
                    worst = worst.max(err / size.max(1e-300));
                    assert!(
                        err <= 1e-6 * size + 1e-12,
                        "{case}, {:?}: d {}/d known {k} = {} but finite differences give {fd}",
                        sim.mode(),
                        name(r),
                        row[k]
                    );
                }
            }
        }
    }
    for config in [Configuration::SingleDof, Configuration::TwoDof] {
        for mode in Mode::ALL {
            assert!(modes_seen.contains(&(config, mode)), "{config:?} never in {mode:?}");
        }
    }
    println!("worst relative difference: {worst:.1e}");
}

/// The rate rows against the equations of motion written out (relative coordinates, base
/// acceleration a_b = a_in): M w' + C w + K z = −M·1·a_b + friction on the friction mass
/// (−σF sliding; while stuck its rates are 0 and the friction force is what holds it), and
/// the base force against momentum balance −(m1·a1 + m2·a2), in every mode (while stuck,
/// along the mode's constraint).
#[test]
fn the_jacobian_is_the_papers_mode_matrices() {
    for (case, p) in cases()
        .into_iter()
        .filter(|(_, p)| p.excitation == Excitation::External && p.friction_law == FrictionLaw::Coulomb)
    {
        for sim in in_every_mode(&p) {
            let j = sim.jacobian();
            let (m1, m2, k1, k2, c1, c2) = (p.m1, p.m2, p.k1, p.k2, p.c1, p.c2);
            let two = p.configuration == Configuration::TwoDof;
            let sigma = match sim.mode() {
                Mode::SlipPos => 1.0,
                Mode::SlipNeg => -1.0,
                _ => 0.0,
            };
            // Columns z1, z2, w1, w2, base_x, base_v, friction_work, a_in, F.
            let mut expected = [[0.0; KNOWN_COUNT]; 4];
            expected[0][2] = 1.0;
            if two {
                expected[1][3] = 1.0;
                expected[2] = [
                    -(k1 + k2) / m1,
                    k2 / m1,
                    -(c1 + c2) / m1,
                    c2 / m1,
                    0.0,
                    0.0,
                    0.0,
                    -1.0,
                    0.0,
                ];
                expected[3] = [k2 / m2, -k2 / m2, c2 / m2, -c2 / m2, 0.0, 0.0, 0.0, -1.0, -sigma / m2];
                if sim.mode() == Mode::Stick {
                    (expected[1], expected[3]) = ([0.0; KNOWN_COUNT], [0.0; KNOWN_COUNT]);
                }
            } else {
                expected[2] = [-k1 / m1, 0.0, -c1 / m1, 0.0, 0.0, 0.0, 0.0, -1.0, -sigma / m1];
                if sim.mode() == Mode::Stick {
                    (expected[0], expected[2]) = ([0.0; KNOWN_COUNT], [0.0; KNOWN_COUNT]);
                }
            }
            for (i, row) in expected.iter().enumerate() {
                for (k, &e) in row.iter().enumerate() {
                    let got = j.rates[(i, k)];
                    assert!(
                        (got - e).abs() <= 1e-12 * e.abs().max(1.0),
                        "{case}, {:?}: d der(state {i})/d known {k} = {got}, the equations give {e}",
                        sim.mode()
                    );
                }
            }
            let out = |name: &str| isolator_core::output_index(name).unwrap();
            // Momentum balance holds on the stuck mode's constraint (held velocity 0): not in
            // the direction of that velocity.
            let held_velocity = if two { 3 } else { 2 };
            for k in (0..KNOWN_COUNT).filter(|&k| sim.mode() != Mode::Stick || k != held_velocity) {
                let momentum = -(m1 * j.outputs[(out("a1"), k)] + m2 * j.outputs[(out("a2"), k)]);
                let got = j.outputs[(out("base_force"), k)];
                assert!(
                    (got - momentum).abs() <= 1e-12 * momentum.abs().max(1.0),
                    "{case}, {:?}: d base_force/d known {k} = {got}, momentum balance gives {momentum}",
                    sim.mode()
                );
            }
        }
    }
}
