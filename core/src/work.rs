//! The work model: what a parameter set costs per call and per simulated second, known from
//! the parameters alone, so that a set too costly for its caller is refused when it is
//! configured, in microseconds, instead of freezing the caller in its first step.
//!
//! Work is counted in **units**: one internal step of the exact law, or an eighth of an RK4
//! sub-step of a smoothed law ([`UNITS_PER_RK4_SUBSTEP`]: about as long). Everything inside a
//! unit is capped by constants, so a unit's worst cost is a constant of the machine: an internal step of the exact law locates at most
//! [`MAX_EVENTS_PER_STEP`](crate::MAX_EVENTS_PER_STEP) transitions, each in a Taylor segment of
//! at most [`MAX_TAYLOR_TERMS`](crate::MAX_TAYLOR_TERMS) terms with a bounded number of Newton
//! and bisection iterations per event quantity, plus at most two segments more (the pulse end,
//! the call's end).
//!
//! With ρ the bound on the system's rates (1/s: the fastest natural frequency, twice the
//! fastest damping rate and the pulse's Ω; see [`Work::fastest_rate`]), the internal step is
//!
//! > h = Δt / n,  n = ⌈Δt / min(Δt, 1/(2ρ), `max_internal_step`)⌉
//!
//! for a caller's step Δt (s). A smoothed law of stiffness s (1/s) takes ⌈h·s⌉ + 1 sub-steps
//! per internal step (at most [`MAX_RK4_SUBSTEPS`]; the + 1: a segment cut short at the pulse
//! end or at a call's end rounds up on its own), u = 8·(⌈h·s⌉ + 1) units; the exact law u = 1.
//! Then
//!
//! > work per caller step = n·u units,  work per simulated second = u / h units
//!
//! which is about 2ρ units per second when the fastest rate sets h. [`Simulator::configure`]
//! refuses a set whose work per caller step exceeds [`MAX_WORK_PER_CALL`] (a caller with its
//! own budget, the firmware, gives its own limit to [`Simulator::configure_within`]), and no
//! call accepts an advance longer than the limit allows.
//!
//! [`Simulator::configure`]: crate::Simulator::configure
//! [`Simulator::configure_within`]: crate::Simulator::configure_within

use crate::params::{Configuration, FrictionLaw, ParamError, Params, MAX_MAGNITUDE};
use crate::system::{smoothed_stiffness, Rates};
use core::fmt;

/// Most work units one call may take on a host (the CLI, the FMU): 10⁷, about half a second on
/// a desktop whatever the set (measured by `benches/examples/work_bound.rs`: 0.5 s mostly
/// event-free, 0.6 s with stick-slip at the fastest rate, 0.4 s for a smoothed law).
pub const MAX_WORK_PER_CALL: f64 = 1.0e7;

/// Most RK4 sub-steps one internal step of a smoothed law may take.
pub const MAX_RK4_SUBSTEPS: f64 = 1.0e6;

/// Work units of one RK4 sub-step: its four rate evaluations, the friction law and the peaks
/// cost about what eight internal steps of the exact law do (340 against 50 ns measured by
/// `benches/examples/work_bound.rs`), so that a call at the limit takes about as long.
pub const UNITS_PER_RK4_SUBSTEP: f64 = 8.0;

/// Which term of the rate bound ρ is the largest: what to change to make a set cheaper.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateTerm {
    /// The fastest undamped natural frequency, rad/s (k1, k2 over m1, m2).
    NaturalFrequency,
    /// Twice the fastest damping rate (c1 + c2)/m, 1/s.
    Damping,
    /// The versed-sine pulse's Ω = 2π/T_p, rad/s.
    Pulse,
}

impl RateTerm {
    /// The largest term of `rates`.
    pub(crate) fn leading(rates: &Rates) -> Self {
        let damping = 2.0 * rates.damping;
        if rates.pulse > rates.natural && rates.pulse > damping {
            RateTerm::Pulse
        } else if damping > rates.natural {
            RateTerm::Damping
        } else {
            RateTerm::NaturalFrequency
        }
    }

    /// What the term is, and the parameters it comes from in `configuration`.
    pub fn describe(self, configuration: Configuration) -> (&'static str, &'static str) {
        let two = configuration == Configuration::TwoDof;
        match self {
            RateTerm::NaturalFrequency if two => ("the fastest natural frequency", "k1, k2, m1 and m2"),
            RateTerm::NaturalFrequency => ("the natural frequency √(k1/m1)", "k1 and m1"),
            RateTerm::Damping if two => ("twice the damping rate (c1 + c2)/min(m1, m2)", "c1, c2, m1 and m2"),
            RateTerm::Damping => ("twice the damping rate c1/m1", "c1 and m1"),
            RateTerm::Pulse => ("the pulse's 2π/T_p", "pulse_duration"),
        }
    }
}

/// What sets the internal step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepSetBy {
    /// Half a radian of the fastest rate, 1/(2ρ).
    FastestRate,
    /// The parameter `max_internal_step`.
    MaxInternalStep,
    /// The caller's step itself (it is shorter than both).
    CallerStep,
}

/// The work of stepping one parameter set by a caller's step (see the module's model).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Work {
    /// The caller's step Δt, s.
    pub step: f64,
    /// The internal step h, s, and how many of them make up the caller's step.
    pub internal_step: f64,
    pub internal_steps: f64,
    pub step_set_by: StepSetBy,
    /// Work units per internal step: 1 for the exact law, 8 per RK4 sub-step otherwise.
    pub units_per_internal_step: f64,
    /// The bound ρ on the system's rates, 1/s, and its largest term.
    pub fastest_rate: f64,
    pub leading_term: RateTerm,
    /// The smoothed law's stiffness s, 1/s (0 for the exact law).
    pub stiffness: f64,
    pub configuration: Configuration,
}

impl Work {
    /// The work of steps of `step` (s) for `params` (already validated). Refuses a step that is
    /// not > 0 and at most [`MAX_MAGNITUDE`] s (a longer one could move a mass with no spring
    /// beyond f32's range in one step), and a smoothed law that needs more than [`MAX_RK4_SUBSTEPS`] per
    /// internal step.
    pub fn of(params: &Params, step: f64) -> Result<Self, ParamError> {
        Self::with_rates(params, step, &Rates::of(params))
    }

    /// [`Work::of`] with the parameters' `rates` known.
    pub(crate) fn with_rates(params: &Params, step: f64, rates: &Rates) -> Result<Self, ParamError> {
        if !(step > 0.0 && step <= MAX_MAGNITUDE) {
            return Err(ParamError::BadStep { value: step });
        }
        let rho = rates.bound();
        let h_auto = if rho > 0.0 { 0.5 / rho } else { f64::INFINITY };
        let (mut h, mut step_set_by) = (step, StepSetBy::CallerStep);
        if h_auto < h {
            (h, step_set_by) = (h_auto, StepSetBy::FastestRate);
        }
        if params.max_internal_step > 0.0 && params.max_internal_step < h {
            (h, step_set_by) = (params.max_internal_step, StepSetBy::MaxInternalStep);
        }
        let internal_steps = libm::ceil(step / h).max(1.0);
        let h = step / internal_steps;
        let (stiffness, units) = match params.friction_law {
            FrictionLaw::Coulomb => (0.0, 1.0),
            _ => {
                let s = smoothed_stiffness(params);
                if !(h * s <= MAX_RK4_SUBSTEPS) {
                    return Err(ParamError::TooStiff {
                        stiffness: s,
                        step: h,
                        limit: MAX_RK4_SUBSTEPS,
                    });
                }
                (s, (libm::ceil(h * s) + 1.0) * UNITS_PER_RK4_SUBSTEP)
            }
        };
        Ok(Work {
            step,
            internal_step: h,
            internal_steps,
            step_set_by,
            units_per_internal_step: units,
            fastest_rate: rho,
            leading_term: RateTerm::leading(rates),
            stiffness,
            configuration: params.configuration,
        })
    }

    /// Work units of one caller's step.
    pub fn per_step(&self) -> f64 {
        self.internal_steps * self.units_per_internal_step
    }

    /// Work units per simulated second.
    pub fn per_second(&self) -> f64 {
        self.units_per_internal_step / self.internal_step
    }

    /// Work units of a run of `duration` (s) in caller's steps.
    pub fn of_run(&self, duration: f64) -> f64 {
        libm::ceil(duration / self.step).max(1.0) * self.per_step()
    }

    /// Refuses a caller's step that takes more than `limit` units.
    pub fn within(&self, limit: f64) -> Result<(), ParamError> {
        if self.per_step() <= limit {
            Ok(())
        } else {
            Err(ParamError::TooMuchWork { work: *self, limit })
        }
    }

    /// The longest advance (s) one call may take within `limit` units, and at most
    /// [`MAX_MAGNITUDE`] s: from a state within [`MAX_MAGNITUDE`] (m, m/s) and inputs within
    /// theirs, one call then moves a mass by less than 1e36 m, within f32's range.
    pub(crate) fn longest_call(&self, limit: f64) -> f64 {
        (libm::floor(limit / self.units_per_internal_step) * self.internal_step).min(MAX_MAGNITUDE)
    }
}

impl fmt::Display for Work {
    /// Where the work comes from, for a refusal: the rate, its source, the internal step and
    /// the units of one caller's step.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (term, names) = self.leading_term.describe(self.configuration);
        write!(
            f,
            "the system's fastest rate is {:.3e} 1/s (led by {term}, from {names}); the internal step is {:.3e} s",
            self.fastest_rate, self.internal_step
        )?;
        match self.step_set_by {
            StepSetBy::FastestRate => f.write_str(" (half a radian of that rate)")?,
            StepSetBy::MaxInternalStep => f.write_str(" (`max_internal_step`)")?,
            StepSetBy::CallerStep => f.write_str(" (the step itself)")?,
        }
        write!(
            f,
            ", so a step of {} s takes {:.3e} internal steps",
            self.step, self.internal_steps
        )?;
        if self.stiffness > 0.0 {
            write!(
                f,
                " of {:.3e} RK4 sub-steps each (the smoothed law's stiffness is {:.3e} 1/s): {:.3e} work units",
                self.units_per_internal_step / UNITS_PER_RK4_SUBSTEP,
                self.stiffness,
                self.per_step()
            )?;
        }
        Ok(())
    }
}
