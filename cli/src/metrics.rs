//! The figures of one run that `sweep`, `optimize` and `paper` report: peaks, the largest
//! jump of the primary acceleration, the stuck fraction, events and dissipated energy.
//!
//! A run starts at rest at t = 0 and ends at the stop time (by default the end of the pulse,
//! T_p: the paper's first phase, during the shock). Units are SI throughout; the paper's
//! nondimensional numbers are these divided by `pulse_amplitude` (displacements) when
//! m1 = k1 = 1 (the defaults).

use anyhow::{bail, Result};
use isolator_core::{FrictionLaw, Params, Simulator, SweepStepper, PARAMETERS};

/// One metric: its column name, unit and meaning.
#[derive(Clone, Copy, Debug)]
pub struct MetricInfo {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
}

const fn m(name: &'static str, unit: &'static str, description: &'static str) -> MetricInfo {
    MetricInfo {
        name,
        unit,
        description,
    }
}

/// The metrics in CSV column order (the order of [`RunMetrics::to_array`]).
pub const METRICS: [MetricInfo; 9] = [
    m(
        "peak_x1",
        "m",
        "largest |x1| over the run (exact, extrema inside steps included)",
    ),
    m("peak_x2", "m", "largest |x2| over the run (0 in configuration 1)"),
    m("peak_rel", "m", "largest |x1 - x2| over the run (0 in configuration 1)"),
    m("peak_a1", "m/s2", "largest |a1| at the internal step boundaries"),
    m(
        "max_a1_jump",
        "m/s2",
        "largest change of a1 across one internal step (the acceleration discontinuity)",
    ),
    m("stick_fraction", "1", "time the friction mass is stuck / run duration"),
    m("events", "", "stick/slip transitions (a breakaway at t = 0 included)"),
    m("dissipated_energy", "J", "work done by friction"),
    m(
        "internal_step",
        "s",
        "the internal step the run used (max_a1_jump depends on it)",
    ),
];

/// Index of a metric in [`METRICS`].
pub fn metric_index(name: &str) -> Option<usize> {
    METRICS.iter().position(|m| m.name == name)
}

/// The list of metric names, for error messages.
pub fn metric_names() -> String {
    METRICS.iter().map(|m| m.name).collect::<Vec<_>>().join(", ")
}

/// Is `name` a displacement metric (normalised by `pulse_amplitude` in the paper's tables)?
pub fn is_displacement(name: &str) -> bool {
    matches!(name, "peak_x1" | "peak_x2" | "peak_rel")
}

/// The figures of one run, SI units (see [`METRICS`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunMetrics {
    pub peak_x1: f64,
    pub peak_x2: f64,
    pub peak_rel: f64,
    pub peak_a1: f64,
    pub max_a1_jump: f64,
    pub stick_fraction: f64,
    pub events: u32,
    pub dissipated_energy: f64,
    pub internal_step: f64,
}

impl RunMetrics {
    /// Values in [`METRICS`] order.
    pub fn to_array(&self) -> [f64; METRICS.len()] {
        [
            self.peak_x1,
            self.peak_x2,
            self.peak_rel,
            self.peak_a1,
            self.max_a1_jump,
            self.stick_fraction,
            self.events as f64,
            self.dissipated_energy,
            self.internal_step,
        ]
    }

    /// A metric by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        metric_index(name).map(|i| self.to_array()[i])
    }
}

/// The duration of a run, s: `stop_time`, or the pulse length T_p.
pub fn run_duration(params: &Params, stop_time: Option<f64>) -> Result<f64> {
    check_stop_time(stop_time.unwrap_or_else(|| params.effective_pulse_duration()))
}

/// `t` if it can end a run (a finite number of seconds > 0); the error names `--stop-time`.
pub fn check_stop_time(t: f64) -> Result<f64> {
    if !(t.is_finite() && t > 0.0) {
        bail!("--stop-time must be a finite number of seconds > 0 (got {t})");
    }
    Ok(t)
}

/// Runs one simulation from rest to `stop_time` (s; `None`: the end of the pulse) and
/// returns its figures. The simulator steps at its own internal step (automatic: half a
/// radian of the fastest mode, or `max_internal_step`), which divides the run evenly.
pub fn run(params: &Params, stop_time: Option<f64>) -> Result<RunMetrics> {
    Runner::new().run(params, stop_time)
}

/// Does `b` differ from `a` in F alone, bit for bit, with the exact (Coulomb) law? Then a
/// simulator configured for `a` serves `b` after `set_friction`: the flows do not depend on F
/// (for the smoothed laws the internal step's check does, so those are configured afresh).
fn same_but_friction(a: &Params, b: &Params) -> bool {
    a.friction_law == FrictionLaw::Coulomb
        && b.friction_law == FrictionLaw::Coulomb
        && (0..PARAMETERS.len())
            .filter(|&i| PARAMETERS[i].name != "F")
            .all(|i| a.get_index(i).map(f64::to_bits) == b.get_index(i).map(f64::to_bits))
}

/// One simulator reused from run to run: [`Runner::run`] gives exactly what [`run`] gives, but
/// a run whose parameters and duration differ from the previous run's in F alone (the last axis
/// of a sweep over F) skips the set-up, its two matrix exponentials: `set_friction` and `reset`
/// leave the simulator bit for bit as `configure` would build it with that F (`configure`
/// ends by the same change of F).
pub struct Runner {
    sim: SweepStepper<f64>,
    /// What `sim` was configured with (its F may since have changed), and the run duration, s.
    configured: Option<(Params, f64)>,
}

impl Default for Runner {
    fn default() -> Self {
        Self::new()
    }
}

impl Runner {
    pub fn new() -> Self {
        Runner {
            sim: SweepStepper::BLANK,
            configured: None,
        }
    }

    /// [`run`] on this runner's simulator.
    pub fn run(&mut self, params: &Params, stop_time: Option<f64>) -> Result<RunMetrics> {
        let duration = run_duration(params, stop_time)?;
        let reuse = matches!(&self.configured,
            Some((p, d)) if d.to_bits() == duration.to_bits() && same_but_friction(p, params));
        if reuse {
            self.sim.set_friction(params.F)?;
            self.sim.reset();
        } else {
            self.configured = None;
            self.sim.configure(params, duration)?;
            self.configured = Some((*params, duration));
        }
        simulate(&mut self.sim, duration)
    }
}

/// Runs a simulator at rest at t = 0 to `duration` (s) by its internal step (the input, if
/// external, is held at 0). After every internal step it reads a1 alone (`Simulator::a1`, bit
/// for bit `outputs().a1`; inside a run of quiet steps, from the run's product), not all the
/// outputs.
fn simulate(sim: &mut SweepStepper<f64>, duration: f64) -> Result<RunMetrics> {
    let h = sim.simulator().internal_step();
    let steps = (duration / h).round().max(1.0) as u64;
    let mut a_prev = sim.simulator().a1();
    let mut peak_a1 = a_prev.abs();
    let mut jump: f64 = 0.0;
    // Plain comparisons (a1 is finite): `f64::max` also sorts out NaN, at twice the cost.
    let greater = |a: f64, b: f64| if b > a { b } else { a };
    let mut after_step = |a: f64| {
        peak_a1 = greater(peak_a1, a.abs());
        jump = greater(jump, (a - a_prev).abs());
        a_prev = a;
    };
    let mut taken = 0;
    while taken + 1 < steps {
        taken += sim.step_internals((steps - 1 - taken) as usize, &mut after_step)? as u64;
    }
    // The last step ends exactly at the stop time, whatever the rounding of k·h.
    let rest = duration - sim.simulator().time();
    if rest > 0.0 {
        sim.advance(rest, 0.0, 0.0)?;
    }
    after_step(sim.simulator().a1());
    Ok(finished(sim.simulator(), duration, peak_a1, jump))
}

/// The figures of a run that has reached `duration` (s), given the two acceleration figures
/// gathered step by step (m/s²).
pub fn finished(sim: &Simulator<f64>, duration: f64, peak_a1: f64, max_a1_jump: f64) -> RunMetrics {
    let o = sim.outputs();
    RunMetrics {
        peak_x1: o.peak_x1,
        peak_x2: o.peak_x2,
        peak_rel: sim.peak_relative(),
        peak_a1,
        max_a1_jump,
        stick_fraction: (sim.stuck_time() / duration).clamp(0.0, 1.0),
        events: o.events,
        dissipated_energy: o.dissipated_energy,
        internal_step: sim.internal_step(),
    }
}
