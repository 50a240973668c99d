//! The directional-derivative tests' check, the same through both C APIs: the Jacobian's
//! columns against central finite differences of the unknowns, with the mode held.

use friction_isolator::variables::{Causality, Source, Type, Variable, VARIABLES};

/// The value references of the unknowns (the state derivatives and the real outputs) and the
/// knowns (the continuous states and the inputs a_in, F_command) among `table`.
pub fn unknowns_and_knowns<'a>(table: impl Iterator<Item = &'a Variable>) -> (Vec<u32>, Vec<u32>) {
    let table: Vec<&Variable> = table.collect();
    let unknown = |v: &Variable| {
        matches!(v.source, Source::StateDerivative(_)) || (v.causality == Causality::Output && v.ty == Type::Real)
    };
    let known = |v: &Variable| {
        matches!(
            v.source,
            Source::ContinuousState(_) | Source::BaseAcceleration | Source::FrictionCommand
        )
    };
    (
        table.iter().filter(|v| unknown(v)).map(|v| v.vr).collect(),
        table.iter().filter(|v| known(v)).map(|v| v.vr).collect(),
    )
}

/// How the check reaches the instance: the unknowns' values now, and a known set to a value
/// (a state through fmiXSetContinuousStates with the others as they were, an input through
/// fmiXSetFloat64/Real).
pub struct Access<'a> {
    pub unknowns: &'a dyn Fn() -> Vec<f64>,
    pub set: &'a dyn Fn(u32, f64),
}

/// Asserts that `columns` (J·e_k of each known, the unknowns in order) are the central finite
/// differences of the unknowns, with steps of 1e-6 of each known's size (at least 0.01),
/// within 1e-6·(1 + |entry|): the rates and outputs are affine in the knowns within a mode, so
/// only rounding separates the two. Also that they are not vacuous: a_in drives mass 1
/// (∂der(w1)/∂a_in = −1) and, while mass 2 slides, F_command drives it (|∂der(w2)/∂F| = 1/m2).
/// `knowns_now` are the knowns' values; every known is set back to its value at the end.
pub fn check_columns(
    t: f64,
    unknowns: &[u32],
    knowns: &[u32],
    knowns_now: &[f64],
    columns: &[Vec<f64>],
    access: Access,
) {
    let name = |vr: u32| VARIABLES[vr as usize].name;
    let entry = |unknown: &str, known: &str| {
        let k = knowns.iter().position(|&k| name(k) == known).unwrap();
        columns[k][unknowns.iter().position(|&u| name(u) == unknown).unwrap()]
    };
    assert_eq!(entry("der(w1)", "a_in"), -1.0, "t = {t}");
    let stuck = (access.unknowns)()[unknowns.iter().position(|&u| name(u) == "stuck").unwrap()];
    if stuck == 0.0 {
        assert_eq!(entry("der(w2)", "F_command").abs(), 10.0, "t = {t}");
    }
    let before = (access.unknowns)();
    for (k, (&known, &value)) in knowns.iter().zip(knowns_now).enumerate() {
        let delta = 1e-6 * value.abs().max(0.01);
        let moved = |d: f64| {
            (access.set)(known, value + d);
            (access.unknowns)()
        };
        let (up, down) = (moved(delta), moved(-delta));
        (access.set)(known, value);
        for (r, &unknown) in unknowns.iter().enumerate() {
            let (fd, j) = ((up[r] - down[r]) / (2.0 * delta), columns[k][r]);
            assert!(
                (fd - j).abs() <= 1e-6 * (1.0 + j.abs()),
                "t = {t}: d {}/d {} = {j} but finite differences give {fd}",
                name(unknown),
                name(known)
            );
        }
    }
    assert_eq!((access.unknowns)(), before, "t = {t}: every known back where it was");
}
