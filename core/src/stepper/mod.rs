//! The exact fixed-step stepper: per-mode exact flows, transitions located inside the step.
//!
//! [`Simulator`] is the whole public surface:
//!
//! | call | advances | input |
//! |---|---|---|
//! | [`Simulator::step`] | the step given to [`Simulator::new`] | the pulse, or the held external input |
//! | [`Simulator::step_internal`] | one internal step | as `step` |
//! | [`Simulator::advance`] | any `dt` | the pulse, or a_in ramped from `a_start` to `a_end` |
//! | [`Simulator::advance_until_event`] | `dt`, or to the first transition | as `advance` |
//!
//! A sweep that reads a1 after every internal step steps faster through
//! `crate::SweepStepper` (feature `sweep`).
//!
//! Inside, by concern: `screen` proves that a whole internal step crosses nothing (one
//! matrix–vector product then takes it); `segments` takes every other step in Taylor segments
//! that end at transitions; `peaks` keeps the running peaks; `kinematics` gives the base motion
//! and the outputs' accelerations; `smooth` steps the smoothed friction laws; `tables` holds
//! what all of them precompute.

pub mod continuous;
mod jacobian;
mod kinematics;
mod peaks;
pub(crate) mod screen;
mod segments;
mod smooth;
pub(crate) mod tables;

use crate::outputs::Outputs;
use crate::params::{FrictionLaw, ParamError, Params, MAX_MAGNITUDE, PARAMETERS};
use crate::scalar::Real;
use crate::system::{ContinuousSystem, Mode, Rates, System, HC, HS, N, ONE, V1, V2, Z1, Z2};
use crate::work::{Work, MAX_WORK_PER_CALL};
use screen::Quiet;
use serde::{Deserialize, Serialize};
use tables::{Flows, Tables};

/// At most this many transitions are located in one internal step; past it the rest of the
/// step runs in the current mode and [`Simulator::event_overflows`] counts it. This bounds the
/// work per step (a real system with F > 0 never needs more than two or three).
pub const MAX_EVENTS_PER_STEP: u32 = 8;

/// Steepest ramp of the external input per m/s² of [`MAX_MAGNITUDE`], 1/s.
const MAX_RAMP_RATE: f64 = 1.0e6;

/// The end of every run, s (about 31,700 years). Up to it, from a state within
/// [`MAX_MAGNITUDE`] (m, m/s) and inputs within theirs, even a free mass moves less than
/// 1e36 m, inside f32's range; past it a held input of 1e12 m/s² takes f32 to infinity (at
/// 2.7e13 s). A call that would pass it is refused ([`StepError::PastEnd`]).
pub const MAX_TIME: f64 = MAX_MAGNITUDE;

/// A stick–slip transition.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event<T> {
    /// Time of the transition, s.
    pub time: T,
    pub from: Mode,
    pub to: Mode,
}

/// Why a step was refused (the state is unchanged).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepError {
    /// The step is not finite and > 0.
    BadStep,
    /// The base acceleration input is not finite, too large or ramps too fast.
    BadInput,
    /// The step takes more work than the limit the simulator was configured with (by default
    /// [`MAX_WORK_PER_CALL`] units; see [`crate::work`]).
    TooLong,
    /// The step would take the time past [`MAX_TIME`].
    PastEnd,
    /// A state given to [`Simulator::set_state`] is not one these parameters can be in.
    BadState,
}

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::BadStep => f.write_str("the step must be finite and > 0"),
            StepError::BadInput => write!(
                f,
                "the base acceleration a_in must be finite, within {MAX_MAGNITUDE:e} m/s², and ramp by at most {:e} m/s³",
                MAX_MAGNITUDE * MAX_RAMP_RATE
            ),
            StepError::TooLong => f.write_str(
                "the step takes more internal steps (work units) than the simulator's work limit allows in one call; \
                 advance in shorter calls",
            ),
            StepError::PastEnd => write!(
                f,
                "the step would take the time past {MAX_TIME:e} s, the end of every run (beyond it the motion \
                 could leave the arithmetic's range)"
            ),
            StepError::BadState => write!(
                f,
                "the state is not one of these parameters: each value must be finite, the motion within \
                 {MAX_MAGNITUDE:e} (m, m/s), the time within 0 to {MAX_TIME:e} s, every output finite, and the \
                 mode one this configuration has"
            ),
        }
    }
}

impl core::error::Error for StepError {}

/// What one call to [`Simulator::advance_until_event`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Advance<T> {
    /// Time actually advanced, s (less than asked when it stopped at an event).
    pub advanced: T,
    pub event: Option<Event<T>>,
}

/// The dynamic state, everything needed to resume a run bit for bit (with the same params).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct State<T> {
    /// [z1, z2, v1, v2, c, s, 1] (see [`crate::state_layout`]).
    pub x: [T; N],
    pub mode: Mode,
    /// Time, s, and the low-order part lost in summing it (Kahan): with f32 and thousands of
    /// steps a plain sum drifts by ~1e-7 s a step, which would move the pulse end.
    pub t: T,
    pub t_lost: T,
    pub pulse_active: bool,
    /// External excitation only: base displacement (m) and velocity (m/s).
    pub ub: T,
    pub vb: T,
    /// Running peaks of |x1|, |x2| and |x1 − x2|, m.
    pub peak: [T; 3],
    /// Time spent stuck since t = 0, s.
    pub stuck_time: T,
    /// Energy dissipated by friction since t = 0, J.
    pub dissipated: T,
    /// Transitions since t = 0, and internal steps that had more than
    /// [`MAX_EVENTS_PER_STEP`] (see [`Simulator::event_overflows`]).
    pub events: u32,
    pub overflows: u32,
    /// Time left (s) in the internal step now under way, and the transitions located in it.
    pub window_left: T,
    pub window_events: u32,
    /// A transition was just taken: the next segment starts on its event quantity's zero.
    pub just_switched: bool,
}

/// A running simulation of one parameter set: the state, the physics and what the stepper
/// precomputed for its internal step.
#[derive(Clone, Debug)]
// The state first: every step reads and writes it, and on the Cortex-M a floating-point load
// or store reaches only 1020 bytes from its base register.
#[repr(C)]
pub struct Simulator<T: Real> {
    pub(crate) s: State<T>,
    pub(crate) system: System<T>,
    pub(crate) tables: Tables<T>,
}

impl<T: Real> Simulator<T> {
    /// A simulation at rest at t = 0 whose internal steps divide `h` (s) evenly.
    pub fn new(params: &Params, h: f64) -> Result<Self, ParamError> {
        let mut sim = Self::BLANK;
        sim.configure(params, h).map(|_| sim)
    }

    /// Storage for [`Simulator::configure`]: refuses every advance until configured. A constant,
    /// so that a static can be initialised from it without a simulator-sized stack copy.
    pub const BLANK: Self = Simulator {
        s: Self::REST,
        system: System::BLANK,
        tables: Tables::BLANK,
    };

    /// [`Simulator::new`] in place, without simulator-sized temporaries (the firmware builds
    /// one in a static with a 4 KiB stack), within the host's work limit [`MAX_WORK_PER_CALL`].
    /// On error the simulator is unchanged; on success it is at rest at t = 0.
    pub fn configure(&mut self, params: &Params, h: f64) -> Result<(), ParamError> {
        self.configure_within(params, h, MAX_WORK_PER_CALL)
    }

    /// [`Simulator::configure`] for a caller with its own budget: refuses a set whose step of
    /// `h` (s) takes more than `limit` work units (see [`crate::work`]), and so does every later
    /// advance longer than `limit` allows.
    pub fn configure_within(&mut self, params: &Params, h: f64, limit: f64) -> Result<(), ParamError> {
        params.validate()?;
        let rates = Rates::of(params);
        let work = Work::with_rates(params, h, &rates)?;
        let continuous = ContinuousSystem::of(params, &rates);
        // Faster, and the series' terms would overflow T (f32: about 1e3 1/s).
        if !(continuous.rho <= T::MAX_RATE) {
            return Err(ParamError::TooFastForScalar {
                rate: continuous.rho,
                limit: T::MAX_RATE,
                scalar: T::NAME,
            });
        }
        // Before the exponentials: a refusal in microseconds.
        work.within(limit)?;
        let mut flows = Flows::ZERO;
        flows.compute(&continuous, work.internal_step)?;
        // Validated and computed: from here on nothing fails.
        self.system.set(params, &continuous);
        self.tables.set(&continuous, &self.system, &work, &flows, limit);
        self.system.set_friction(params.F)?;
        self.tables.set_friction(self.system.f_kin);
        self.reset();
        Ok(())
    }

    const REST: State<T> = State {
        x: [T::ZERO; N],
        mode: Mode::Free,
        t: T::ZERO,
        t_lost: T::ZERO,
        pulse_active: false,
        ub: T::ZERO,
        vb: T::ZERO,
        peak: [T::ZERO; 3],
        stuck_time: T::ZERO,
        dissipated: T::ZERO,
        events: 0,
        overflows: 0,
        window_left: T::ZERO,
        window_events: 0,
        just_switched: false,
    };

    /// Back to rest at t = 0 with the same parameters.
    pub fn reset(&mut self) {
        self.s = Self::REST;
        self.s.x[ONE] = T::one();
        if self.system.pulse() {
            self.s.pulse_active = self.system.tp > T::zero();
            if self.s.pulse_active {
                self.s.x[HC] = T::one();
            }
        }
        self.s.mode = if self.system.has_modes() {
            Mode::Stick
        } else {
            Mode::Free
        };
        // The mass rests on the base before t = 0; the pulse's initial jerk may break it loose.
        self.reconsider_stick();
    }

    pub fn params(&self) -> &Params {
        &self.system.params
    }

    /// Internal step, s.
    pub fn internal_step(&self) -> T {
        self.tables.h
    }

    /// Current time, s.
    pub fn time(&self) -> T {
        self.s.t
    }

    pub fn mode(&self) -> Mode {
        self.s.mode
    }

    /// Largest |x1 − x2| since t = 0, m (0 in configuration 1).
    pub fn peak_relative(&self) -> T {
        self.s.peak[2]
    }

    /// Time the friction mass has spent stuck since t = 0, s.
    pub fn stuck_time(&self) -> T {
        self.s.stuck_time
    }

    /// Steps whose transitions exceeded [`MAX_EVENTS_PER_STEP`].
    pub fn event_overflows(&self) -> u32 {
        self.s.overflows
    }

    /// The dynamic state, for saving and restoring (FMU state, firmware).
    pub fn state(&self) -> State<T> {
        self.s
    }

    /// Restores a state taken from a simulator with the same parameters. Rejects
    /// ([`StepError::BadState`]) one that is not finite, whose motion (the masses' and the
    /// base's) is beyond [`MAX_MAGNITUDE`] (m, m/s, m/s²), whose time is past [`MAX_TIME`],
    /// whose outputs are not finite, or whose mode is impossible for these parameters.
    pub fn set_state(&mut self, s: &State<T>) -> Result<(), StepError> {
        let finite =
            s.x.iter()
                .chain(s.peak.iter())
                .chain([s.t, s.t_lost, s.ub, s.vb, s.dissipated, s.window_left, s.stuck_time].iter())
                .all(|v| v.is_finite());
        let mode_ok = match s.mode {
            Mode::Free => !self.system.has_modes(),
            _ => self.system.has_modes(),
        };
        // Displacements (m), velocities (m/s) and the input's value within the parameters'
        // range, its ramp within the inputs': a state an advance can come from.
        let limit = T::of(MAX_MAGNITUDE);
        let bounded = [Z1, Z2, V1, V2, HC].iter().all(|&i| s.x[i].abs() <= limit)
            && s.ub.abs() <= limit
            && s.vb.abs() <= limit
            && s.x[HS].abs() <= limit * T::of(MAX_RAMP_RATE);
        let in_time = s.t >= T::zero() && s.t <= T::of(MAX_TIME);
        if !finite || !bounded || !in_time || !mode_ok || s.x[ONE] != T::one() {
            return Err(StepError::BadState);
        }
        let before = core::mem::replace(&mut self.s, *s);
        // Finite, but so large that an output (an acceleration k·x/m, the friction work) is not.
        if !self.outputs_finite() {
            self.s = before;
            return Err(StepError::BadState);
        }
        Ok(())
    }

    /// Changes the kinetic friction force F (N) during a run (semi-active friction), without
    /// recomputing any exponential: the slip flows depend on F only through their constant
    /// column. A smoothed law's stiffness grows with F, and with it the work of a call: an F
    /// that needs more than the work limit per step is refused. On error nothing changes.
    pub fn set_friction(&mut self, f: f64) -> Result<(), ParamError> {
        let mut longest_call = self.tables.longest_call;
        if self.system.params.friction_law != FrictionLaw::Coulomb {
            let mut p = self.system.params;
            p.set("F", f)?;
            let work = Work::of(&p, self.tables.step.as_f64())?;
            work.within(self.tables.work_limit)?;
            longest_call = T::of(work.longest_call(self.tables.work_limit));
        }
        let had_modes = self.system.has_modes();
        self.system.set_friction(f)?;
        self.tables.set_friction(self.system.f_kin);
        self.tables.longest_call = longest_call;
        self.settle_mode(had_modes);
        Ok(())
    }

    /// Changes the isolator's physical parameters during a run: those [`crate::ParamInfo::tunable`]
    /// (masses, stiffnesses, dampers, friction), any number at once. The system and its flows
    /// are recomputed for the same step and work limit; the time, the motion, the peaks and the
    /// counts go on, and the mode where it is still possible (a stuck mass breaks loose if the
    /// new friction cannot hold it). The pulse under way keeps its length: a `pulse_duration`
    /// of 0 stays the first natural period of the parameters the run started with, and
    /// [`Simulator::params`] then shows that length. Refuses a change of any other parameter
    /// ([`ParamError::NotTunable`]), a set [`Simulator::configure_within`] would refuse, and
    /// one under which the state's outputs are not finite ([`ParamError::StateBeyondRange`]);
    /// on error nothing changes.
    pub fn retune(&mut self, params: &Params) -> Result<(), ParamError> {
        // Both with the length of the pulse under way (0 means T1, which new masses change).
        let mut now = self.system.params;
        now.pulse_duration = now.effective_pulse_duration();
        let mut next = *params;
        if next.pulse_duration == 0.0 {
            next.pulse_duration = now.pulse_duration;
        }
        for (i, info) in PARAMETERS.iter().enumerate().filter(|(_, p)| !p.tunable) {
            if next.get_index(i) != now.get_index(i) {
                return Err(ParamError::NotTunable { name: info.name });
            }
        }
        let (before, had_modes) = (self.clone(), self.system.has_modes());
        self.configure_within(&next, self.tables.step.as_f64(), self.tables.work_limit)?;
        // A fresh internal step: the new one may be shorter than what was left of the old.
        self.s = State {
            window_left: T::zero(),
            window_events: 0,
            ..before.s
        };
        self.settle_mode(had_modes);
        if !self.outputs_finite() {
            *self = before;
            return Err(ParamError::StateBeyondRange);
        }
        Ok(())
    }

    /// After the friction changed: the mode the mass is in now, from the one it was in.
    fn settle_mode(&mut self, had_modes: bool) {
        match (had_modes, self.system.has_modes()) {
            (true, false) => self.s.mode = Mode::Free,
            (false, true) => {
                // Friction switched on: the mass sticks if it happens to be at rest, else slides.
                let v = self.s.x[self.system.fv];
                self.s.mode = if v > T::zero() {
                    Mode::SlipPos
                } else if v < T::zero() {
                    Mode::SlipNeg
                } else {
                    Mode::Stick
                };
                if self.s.mode == Mode::Stick {
                    self.reconsider_stick();
                }
            }
            _ => {
                if self.s.mode == Mode::Stick {
                    self.reconsider_stick();
                }
            }
        }
    }

    /// Sets the held external base acceleration (m/s²) before the first step, so that the
    /// outputs at t = 0 and the initial stick decision use it. Ignored for the pulse. Refuses
    /// ([`StepError::BadInput`]) a value that is not finite or beyond [`MAX_MAGNITUDE`], as
    /// [`Simulator::advance`] does: the steps that hold it check nothing.
    pub fn set_base_acceleration(&mut self, a: T) -> Result<(), StepError> {
        if !(a.is_finite() && a.abs() <= T::of(MAX_MAGNITUDE)) {
            return Err(StepError::BadInput);
        }
        if !self.system.pulse() {
            self.s.x[HC] = a;
            self.s.x[HS] = T::zero();
            if self.s.t == T::zero() && self.s.events == 0 && self.system.has_modes() {
                self.s.mode = Mode::Stick;
                self.reconsider_stick();
            } else if self.s.t == T::zero() && self.s.events == 1 && self.s.x[self.system.fv] == T::zero() {
                // Still at rest at t = 0: decide the breakaway again for the new value.
                self.s.events = 0;
                self.s.mode = Mode::Stick;
                self.reconsider_stick();
            }
        }
        Ok(())
    }

    /// One step of the length given to [`Simulator::new`], with the versed-sine pulse or the
    /// held external input. Refused only past [`MAX_TIME`].
    pub fn step(&mut self) -> Result<(), StepError> {
        // `within_time` less its addition: the firmware's step is counted in instructions.
        if !(self.s.t <= self.tables.last_step_start) {
            return Err(StepError::PastEnd);
        }
        self.step_by(self.tables.step)
    }

    /// One internal step ([`Simulator::internal_step`]) like [`Simulator::step`]: for a caller
    /// that reads every internal step of a longer step (a sweep's acceleration figures).
    pub fn step_internal(&mut self) -> Result<(), StepError> {
        self.within_time(self.tables.h)?;
        self.step_by(self.tables.h)
    }

    /// Refuses a step of `dt` (s) that would take the time past [`MAX_TIME`].
    #[inline]
    fn within_time(&self, dt: T) -> Result<(), StepError> {
        if self.s.t + dt <= T::of(MAX_TIME) {
            Ok(())
        } else {
            Err(StepError::PastEnd)
        }
    }

    /// Advances by `dt` (s). For external excitation the base acceleration goes linearly from
    /// `a_start` to `a_end` (m/s²) over the step (equal values: held); the pulse ignores them.
    pub fn advance(&mut self, dt: T, a_start: T, a_end: T) -> Result<(), StepError> {
        self.advance_inner(dt, a_start, a_end, false).map(|_| ())
    }

    /// Like [`Simulator::advance`] but returns at the first transition (FMI 3.0 early return).
    pub fn advance_until_event(&mut self, dt: T, a_start: T, a_end: T) -> Result<Advance<T>, StepError> {
        self.advance_inner(dt, a_start, a_end, true)
    }

    /// Absolute acceleration of mass 1 now, m/s²: `outputs().a1` (bit for bit) without the
    /// other outputs (a sweep needs it after every step).
    #[inline]
    pub fn a1(&self) -> T {
        let m = &self.system;
        if m.params.friction_law == FrictionLaw::Coulomb {
            // One row per mode: 7 multiply–adds in two chains.
            let (row, x) = (&m.a1_rows[self.s.mode.index()], &self.s.x);
            let (mut even, mut odd) = (row[N - 1] * x[N - 1], T::zero());
            for j in 0..N / 2 {
                even += row[2 * j] * x[2 * j];
                odd += row[2 * j + 1] * x[2 * j + 1];
            }
            return even + odd;
        }
        let friction = if m.fv == V1 { self.friction_force() } else { T::zero() };
        self.acceleration(V1, self.base().2, friction)
    }

    /// Every output at the current time.
    pub fn outputs(&self) -> Outputs<T> {
        let x = &self.s.x;
        let ((xb, vb, ab), friction) = (self.base(), self.friction_force());
        let two = self.system.two_dof();
        let (a1, a2) = (self.a1(), self.acceleration(V2, ab, friction));
        let zero = T::zero();
        Outputs {
            x_base: xb,
            v_base: vb,
            a_base: ab,
            x1: x[Z1] + xb,
            v1: x[V1] + vb,
            a1,
            x2: if two { x[Z2] + xb } else { zero },
            v2: if two { x[V2] + vb } else { zero },
            a2: if two { a2 } else { zero },
            friction_force: friction,
            stuck: self.s.mode == Mode::Stick,
            peak_x1: self.s.peak[0],
            peak_x2: self.s.peak[1],
            dissipated_energy: self.s.dissipated,
            events: self.s.events,
            base_force: self.base_force(friction),
        }
    }

    /// The force the isolator exerts on its base, N: its spring and damper to mass 1, and
    /// the reaction to `friction` (the force on the friction mass, which rubs on the base).
    fn base_force(&self, friction: T) -> T {
        let p = &self.system.params;
        T::of(p.k1) * self.s.x[Z1] + T::of(p.c1) * self.s.x[V1] - friction
    }

    fn advance_inner(&mut self, dt: T, a_start: T, a_end: T, stop_at_event: bool) -> Result<Advance<T>, StepError> {
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(StepError::BadStep);
        }
        if !(a_start.is_finite() && a_end.is_finite()) {
            return Err(StepError::BadInput);
        }
        if !(dt <= self.tables.longest_call) {
            return Err(StepError::TooLong);
        }
        self.within_time(dt)?;
        if !self.system.pulse() {
            // Bounds that keep every product in the flow finite.
            let slope = (a_end - a_start) / dt;
            let limit = T::of(MAX_MAGNITUDE);
            if !(a_start.abs() <= limit && a_end.abs() <= limit && slope.abs() <= limit * T::of(MAX_RAMP_RATE)) {
                return Err(StepError::BadInput);
            }
            if self.s.t == T::zero() && self.s.x[HC] != a_start {
                self.set_base_acceleration(a_start)?;
            }
            self.s.x[HC] = a_start;
            self.s.x[HS] = slope;
        }
        match self.try_quiet_step(dt) {
            Quiet::Taken => Ok(Advance {
                advanced: dt,
                event: None,
            }),
            quiet => Ok(self.advance_by_segments(dt, stop_at_event, quiet == Quiet::Refused)),
        }
    }

    /// Are the state, the time and every output finite?
    fn outputs_finite(&self) -> bool {
        let s = &self.s;
        s.x.iter().chain(&s.peak).all(|v| v.is_finite())
            && [s.t, s.ub, s.vb, s.stuck_time, s.dissipated]
                .iter()
                .all(|v| v.is_finite())
            && self.outputs().to_array().iter().all(|v| v.is_finite())
    }

    /// [`Simulator::advance`] by `dt` (s), a multiple of the internal step that ends by
    /// [`MAX_TIME`] (the caller checks), with nothing to validate: the pulse, or an input held
    /// since the last step.
    #[inline]
    pub(crate) fn step_by(&mut self, dt: T) -> Result<(), StepError> {
        if !self.input_held() {
            let a = self.s.x[HC];
            return self.advance(dt, a, a);
        }
        let quiet = self.try_quiet_step(dt);
        if quiet != Quiet::Taken {
            self.advance_by_segments(dt, false, quiet == Quiet::Refused);
        }
        Ok(())
    }
}
