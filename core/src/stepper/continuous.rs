//! Model Exchange: an importer's solver integrates the continuous states; the simulator gives
//! their rates in the current mode, the event indicator and the time event at the pulse end,
//! and at an event takes the stick–slip decision with the same code as its own steps
//! (`mode_at_rest`, `end_pulse`), so that both take the same decisions; only where an
//! importer's event lands on a needed force that just touches Fs does it look further ahead
//! than the stepper needs to (`mode_at_event`).
//!
//! Call order, as FMI's: [`Simulator::set_time`], [`Simulator::set_base_acceleration`] (external
//! input), [`Simulator::set_continuous_states`], then any of [`Simulator::derivatives`],
//! [`Simulator::event_indicators`], [`Simulator::outputs`]; at an accepted point
//! [`Simulator::completed_integrator_step`]; at an event (the indicator changed sign, the time
//! reached [`Simulator::next_time_event`], or the accepted point asked for one)
//! [`Simulator::update_at_event`].

pub use super::jacobian::{Jacobian, KNOWNS, KNOWN_A_IN, KNOWN_COUNT, KNOWN_FRICTION};
use super::{Event, Simulator, StepError};
use crate::params::{FrictionLaw, MAX_MAGNITUDE};
use crate::scalar::Real;
use crate::system::{dot, Mode, Vector, HC, HS, N, V1, V2, Z1, Z2};

/// The continuous states, in order: (name, unit, description). The base's displacement and
/// velocity integrate an external input (the pulse's are known functions of time, and the
/// outputs use those); the friction work makes `dissipated_energy` exact.
pub const CONTINUOUS_STATES: [(&str, &str, &str); 7] = [
    ("z1", "m", "displacement of mass 1 relative to the base"),
    (
        "z2",
        "m",
        "displacement of mass 2 relative to the base (0 in configuration 1)",
    ),
    ("w1", "m/s", "velocity of mass 1 relative to the base"),
    (
        "w2",
        "m/s",
        "velocity of mass 2 relative to the base (0 in configuration 1)",
    ),
    (
        "base_x",
        "m",
        "base displacement integrated from the input a_in (excitation = 0)",
    ),
    (
        "base_v",
        "m/s",
        "base velocity integrated from the input a_in (excitation = 0)",
    ),
    (
        "friction_work",
        "J",
        "work done by friction since t = 0 (the output dissipated_energy)",
    ),
];

/// Number of continuous states ([`CONTINUOUS_STATES`]).
pub const STATE_COUNT: usize = CONTINUOUS_STATES.len();

/// Number of event indicators: one, the slip velocity while sliding (in the direction of
/// sliding) and the stick margin Fs − |f_req| while stuck; a constant 1 without modes.
pub const EVENT_INDICATOR_COUNT: usize = 1;

/// The positions of [`CONTINUOUS_STATES`] in the stepper's state vector (the base and the
/// friction work live outside it): the first four in place, so that a stepper index is also
/// the state's.
pub(super) const RELATIVE: [usize; 4] = [Z1, Z2, V1, V2];
const _: () = assert!(Z1 == 0 && Z2 == 1 && V1 == 2 && V2 == 3);

/// The positions of the base's displacement and velocity and of the friction work in
/// [`CONTINUOUS_STATES`].
pub(super) const BASE_X: usize = 4;
pub(super) const BASE_V: usize = 5;
pub(super) const FRICTION_WORK: usize = 6;

impl<T: Real> Simulator<T> {
    /// Sets the time (s since the start) the next rates and outputs are for. While the pulse
    /// lasts its harmonic states follow: (cos Ωt, sin Ωt).
    pub fn set_time(&mut self, t: T) -> Result<(), StepError> {
        if !(t >= T::zero() && t <= T::of(super::MAX_TIME)) {
            return Err(StepError::PastEnd);
        }
        (self.s.t, self.s.t_lost) = (t, T::zero());
        if self.s.pulse_active {
            let phase = self.system.omega * t;
            (self.s.x[HC], self.s.x[HS]) = (phase.cos(), phase.sin());
        }
        Ok(())
    }

    /// The continuous states ([`CONTINUOUS_STATES`]): m, m/s and J.
    pub fn continuous_states(&self) -> [T; STATE_COUNT] {
        let x = &self.s.x;
        [x[Z1], x[Z2], x[V1], x[V2], self.s.ub, self.s.vb, self.s.dissipated]
    }

    /// Sets the continuous states; each must be finite and within the parameters' range
    /// ([`MAX_MAGNITUDE`]), else nothing changes. In configuration 1 the second mass's states
    /// stay 0 whatever is given (their rates are 0 too).
    pub fn set_continuous_states(&mut self, states: &[T; STATE_COUNT]) -> Result<(), StepError> {
        let limit = T::of(MAX_MAGNITUDE);
        if !states.iter().all(|v| v.is_finite() && v.abs() <= limit) {
            return Err(StepError::BadState);
        }
        for (&i, &v) in RELATIVE.iter().zip(states) {
            self.s.x[i] = v;
        }
        if !self.system.two_dof() {
            (self.s.x[Z2], self.s.x[V2]) = (T::zero(), T::zero());
        }
        (self.s.ub, self.s.vb, self.s.dissipated) = (states[BASE_X], states[BASE_V], states[FRICTION_WORK]);
        Ok(())
    }

    /// Nominal magnitudes of the states, for an importer's error control: the pulse's
    /// displacement U (m), its velocity scale U·2π/T_p (m/s) and the work scale F·U (J), each
    /// 1 where its scale is 0.
    pub fn nominals(&self) -> [T; STATE_COUNT] {
        let p = &self.system.params;
        let (u, tp) = (p.pulse_amplitude, p.effective_pulse_duration());
        let v = if tp > 0.0 {
            u * 2.0 * core::f64::consts::PI / tp
        } else {
            0.0
        };
        [u, u, v, v, u, v, p.F * u].map(|s| T::of(if s > 0.0 && s.is_finite() { s } else { 1.0 }))
    }

    /// The states' time derivatives now, exact for the mode: x' = A_mode x (+ the smoothed
    /// friction force over its mass); while stuck the friction DOF's rates are 0.
    pub fn derivatives(&self) -> [T; STATE_COUNT] {
        let (m, x) = (&self.system, &self.s.x);
        let (_, vb, ab) = self.base();
        let friction = self.friction_force();
        let xv = Vector::from(*x);
        let mut d = [T::zero(); STATE_COUNT];
        for (k, &i) in RELATIVE.iter().enumerate() {
            d[k] = m.rate(self.s.mode, i, &xv);
        }
        if m.params.friction_law != FrictionLaw::Coulomb {
            // The mode matrix holds no friction for the smoothed laws.
            d[m.fv] += friction / m.fm;
        }
        (d[BASE_X], d[BASE_V]) = (vb, ab);
        // Friction work rate: the force against the relative motion, −f·v ≥ 0.
        d[FRICTION_WORK] = -friction * x[m.fv];
        d
    }

    /// The event indicator: σ·v (m/s, the slip velocity in the direction of sliding) while
    /// sliding, the margin Fs − |f_req| (N) while stuck; it falls through 0 at a transition.
    /// 1 without stick–slip modes (the smoothed laws, F = 0: the importer's solver does it all).
    pub fn event_indicators(&self) -> [T; EVENT_INDICATOR_COUNT] {
        let (m, x) = (&self.system, &self.s.x);
        [match self.s.mode {
            Mode::SlipPos | Mode::SlipNeg => self.s.mode.sigma::<T>() * x[m.fv],
            Mode::Stick => m.f_static - dot(&m.r_stick, x).abs(),
            Mode::Free => T::one(),
        }]
    }

    /// The next time event (s): the pulse end while the pulse lasts, else none.
    pub fn next_time_event(&self) -> Option<T> {
        self.s.pulse_active.then_some(self.system.tp)
    }

    /// At an event: ends the pulse if its time has come, stops a sliding mass whose slip
    /// velocity has reached 0 (it then sticks or slides back, as the stepper decides), and
    /// frees a stuck one whose needed force has reached Fs. Returns the transition, if any
    /// (its `from` the mode before the event); the states may change (a stopped mass's slip
    /// velocity is set to exactly 0), so read them again.
    pub fn update_at_event(&mut self) -> Option<Event<T>> {
        let (before, events) = (self.s.mode, self.s.events);
        if self.s.pulse_active && self.ends_within(self.system.tp - self.s.t, T::zero()) {
            self.s.t = self.system.tp;
            self.end_pulse();
        }
        match before {
            // Not just after a switch: a mass that just broke loose (or slid back) has slip
            // velocity 0 by construction until the solver has taken a step.
            Mode::SlipPos | Mode::SlipNeg if !self.s.just_switched && self.event_indicators()[0] <= T::zero() => {
                self.s.x[self.system.fv] = T::zero();
                let to = self.mode_at_rest();
                self.switch(self.s.mode, to, self.s.t);
            }
            // Still stuck after the pulse end, if that came now.
            Mode::Stick if self.s.mode == Mode::Stick => {
                let to = self.mode_at_event();
                if to != Mode::Stick {
                    self.switch(Mode::Stick, to, self.s.t);
                }
            }
            _ => {}
        }
        self.raise_peaks_now();
        (self.s.events != events).then_some(Event {
            time: self.s.t,
            from: before,
            to: self.s.mode,
        })
    }

    /// At a point the importer's solver accepted: the motion has gone on from the last switch,
    /// and the running peaks take the point's |x1|, |x2|, |x1 − x2| (under Model Exchange the
    /// peaks are those of the accepted points and events). Returns true if a transition is due
    /// here though no event was taken: the importer then enters event mode (a step event). A
    /// solver that locates the indicator's crossings never sees this; one that checks them
    /// against a lagging time (fmpy's Euler evaluates them before it sets the step's end time)
    /// would otherwise leave a mass stuck past its breakaway.
    pub fn completed_integrator_step(&mut self) -> bool {
        self.s.just_switched = false;
        self.raise_peaks_now();
        match self.s.mode {
            Mode::SlipPos | Mode::SlipNeg => self.event_indicators()[0] < T::zero(),
            Mode::Stick => self.mode_at_event() != Mode::Stick,
            Mode::Free => false,
        }
    }

    /// The mode of a stuck mass at an event the importer placed: the stepper's decision
    /// (`mode_at_rest`), except that a needed force at Fs (within rounding) and still growing
    /// breaks it loose only if it will pass Fs by more than rounding before it turns. An event
    /// can land anywhere, and where it lands on the top of a needed force that only touches Fs
    /// (F = Fs grazing, as at an extremum of the base's velocity for a stuck single mass),
    /// the growth that `mode_at_rest` sees is rounding: the stepper never looks there.
    fn mode_at_event(&self) -> Mode {
        let to = self.mode_at_rest();
        let (m, x) = (&self.system, &self.s.x);
        let f = dot(&m.r_stick, x);
        let limit = m.f_static * (T::one() + T::SLACK);
        if to == Mode::Stick || f.abs() > limit {
            return to;
        }
        // The needed force's rate and its second derivative while stuck (N/s, N/s²).
        let (fd, xv) = (dot(&m.r_stick_dot, x), Vector::from(*x));
        let f2 = (0..N)
            .map(|j| m.r_stick_dot[j] * m.rate(Mode::Stick, j, &xv))
            .fold(T::zero(), |a, b| a + b);
        // Turning (f'' against f): the largest |f| ahead is |f| + f'²/(2|f''|).
        let turns = f * f2 < T::zero();
        if turns && f.abs() + fd * fd / (T::of(2.0) * f2.abs()) <= limit {
            Mode::Stick
        } else {
            to
        }
    }

    fn raise_peaks_now(&mut self) {
        let (x, (u, _, _)) = (self.s.x, self.base());
        self.raise_peaks_at_end(x[Z1], x[Z2], u);
    }
}
