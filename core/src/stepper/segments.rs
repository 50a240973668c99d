//! Steps that may cross a transition: Taylor segments of the exact flow that end at the first
//! transition (or the pulse end), and the mode that follows it.

use super::{Advance, Event, Simulator, MAX_EVENTS_PER_STEP};
use crate::params::FrictionLaw;
use crate::poly::Poly;
use crate::scalar::Real;
use crate::series::Series;
use crate::system::{dot, Mode, HC, HS, N, ONE};

impl<T: Real> Simulator<T> {
    /// Advances a validated `dt` (s) internal step by internal step, each by a quiet step or by
    /// segments that end at transitions (kept out of line so that the quiet path stays small).
    /// `quiet_tried`: the first internal step was just tried as a quiet step and refused.
    #[inline(never)]
    pub(crate) fn advance_by_segments(&mut self, dt: T, stop_at_event: bool, quiet_tried: bool) -> Advance<T> {
        let (t0, lost0) = (self.s.t, self.s.t_lost);
        let tiny = T::SLACK;
        let h = self.tables.h;
        let mut done = T::zero();
        loop {
            let remaining = dt - done;
            if remaining <= dt * tiny {
                break;
            }
            let mut tau = if remaining <= h * (T::one() + tiny) {
                remaining
            } else {
                h
            };
            let to_end = ((self.system.tp - t0) + lost0) - done;
            let pulse_end = self.s.pulse_active && self.ends_within(to_end, tau);
            if pulse_end {
                tau = to_end.max(T::zero());
            }
            // Within rounding of h (a call's last step after sums of h; the pulse end after
            // k·h, whose rounding grows with k: a few ulps of the time) the segment is the
            // internal step itself, which the quiet step may take. Not by more than rounding
            // of h where the call returns at transitions: stretched to h, the segment could
            // find one at the call's end an early return.
            let slack = if stop_at_event {
                h * tiny
            } else {
                h * tiny + (t0.abs() + dt) * T::EPS * T::of(4.0)
            };
            if (tau - h).abs() <= slack {
                tau = h;
            }
            if self.s.window_left <= T::zero() {
                self.s.window_left = h;
                self.s.window_events = 0;
            }
            let (advanced, event) = if tau > T::zero() {
                self.segment(tau, quiet_tried && done == T::zero())
            } else {
                (T::zero(), None)
            };
            done += advanced;
            // Plain sum inside a call (event times, the pulse-end test); compensated at the end.
            self.s.t = t0 + done;
            self.s.window_left -= advanced;
            let event = match event {
                Some(e) => Some(e),
                None if pulse_end => {
                    (self.s.t, self.s.t_lost) = (self.system.tp, T::zero());
                    self.end_pulse()
                }
                None => None,
            };
            if let (true, Some(e)) = (stop_at_event, event) {
                (self.s.t, self.s.t_lost) = (t0, lost0);
                self.add_time(done);
                return Advance {
                    advanced: done,
                    event: Some(e),
                };
            }
        }
        (self.s.t, self.s.t_lost) = (t0, lost0);
        self.add_time(dt);
        Advance {
            advanced: dt,
            event: None,
        }
    }

    /// Does a pulse end `to_end` (s) away fall within a segment of `tau` (s)? Within rounding of
    /// T_p too, so that a step ending a few ulps short of T_p (an importer's communication point)
    /// ends the pulse rather than leave it to a zero-length segment of the next step.
    #[inline]
    pub(crate) fn ends_within(&self, to_end: T, tau: T) -> bool {
        to_end <= tau * (T::one() + T::SLACK) + self.system.tp * T::EPS * T::of(4.0)
    }

    /// Compensated t += dt + rest, `rest` the rounding of dt (a run's k·h, see [`Runs::spans`]):
    /// as accurate as k compensated additions of h, for the cost of one.
    #[inline(always)]
    pub(crate) fn add_time_exactly(&mut self, (dt, rest): (T, T)) {
        let y = dt - (self.s.t_lost - rest);
        let t = self.s.t + y;
        self.s.t_lost = (t - self.s.t) - y;
        self.s.t = t;
    }

    /// Compensated t += dt (lost − 0 is lost: the same operations as before the runs).
    pub(crate) fn add_time(&mut self, dt: T) {
        self.add_time_exactly((dt, T::zero()));
    }

    /// Advances up to `tau` ≤ h in the current mode; stops early at a transition.
    pub(crate) fn segment(&mut self, tau: T, quiet_tried: bool) -> (T, Option<Event<T>>) {
        if self.system.params.friction_law != FrictionLaw::Coulomb {
            self.rk4(tau);
            return (tau, None);
        }
        let watch = self.system.has_modes() && self.s.window_events < MAX_EVENTS_PER_STEP;
        if self.system.has_modes() && self.s.window_events == MAX_EVENTS_PER_STEP {
            // Counted once per exhausted internal step.
            self.s.overflows = self.s.overflows.saturating_add(1);
            self.s.window_events = MAX_EVENTS_PER_STEP + 1;
        }
        if tau == self.tables.h && !self.s.just_switched && !quiet_tried && self.quiet_step(watch) {
            return (tau, None);
        }
        let x = self.s.x;
        self.taylor_segment(&x, tau, watch)
    }

    /// The step by the Taylor series of the exact flow: locates the first transition and the
    /// extrema of |x1|, |x2| inside it.
    // Out of line: its frame (19 state vectors, two polynomials) stays off the quiet path's stack.
    #[inline(never)]
    pub(crate) fn taylor_segment(&mut self, x: &[T; N], tau: T, watch: bool) -> (T, Option<Event<T>>) {
        let from = self.s.mode;
        let mut series = Series::EMPTY;
        self.tables.expand(&self.system, &mut series, from, x, tau);
        let event_at = if watch {
            self.first_transition(&series, tau)
        } else {
            None
        };
        let t_stop = event_at.unwrap_or(tau);
        let mut xn = series.state_at(t_stop);
        xn[ONE] = T::one();
        if !self.s.pulse_active && self.system.pulse() {
            xn[HC] = T::zero();
            xn[HS] = T::zero();
        }
        // The quiet step's screen (t_stop ≤ h): only a quantity that may pass its peak is searched.
        let base = self.base_motion(x, &xn, t_stop);
        let reach = self.peaks_in_reach(x, &xn, t_stop, base);
        if reach != [false; 3] {
            self.s.peak = self.peaks_through(&series, t_stop, reach);
        }
        self.accept_with_base(xn[self.system.fz] - x[self.system.fz], &xn, t_stop, base[1]);
        match event_at {
            None => (tau, None),
            Some(_) => {
                let to = match from {
                    Mode::SlipPos | Mode::SlipNeg => {
                        let fv = self.system.fv;
                        self.s.x[fv] = T::zero();
                        self.mode_at_rest()
                    }
                    _ => {
                        // Stick broke: slide the way the needed force points.
                        let f = dot(&self.system.r_stick, &self.s.x);
                        if f > T::zero() {
                            Mode::SlipPos
                        } else {
                            Mode::SlipNeg
                        }
                    }
                };
                (t_stop, Some(self.switch(from, to, self.s.t + t_stop)))
            }
        }
    }

    /// The first time within the series' segment of `tau` (s) at which the mode's event
    /// quantity (slip velocity; the force margins Fs ∓ f_req while stuck) falls below zero.
    // Out of line, one polynomial for all quantities: the firmware's stack.
    #[inline(never)]
    pub(crate) fn first_transition(&self, series: &Series<T>, tau: T) -> Option<T> {
        let m = &self.system;
        let (u, n) = (&series.u, series.n);
        // Grazing restart: the event value is zero (and, with Fs = F, so is its slope);
        // rounding must neither start below zero nor dive at once.
        let grazing = |p: &mut Poly<T>| {
            if self.s.just_switched {
                p.c[0] = p.c[0].max(T::zero());
                if p.c[0] == T::zero() {
                    p.c[1] = p.c[1].max(T::zero());
                }
            }
        };
        let mut p = Poly::zero(n);
        match self.s.mode {
            Mode::SlipPos | Mode::SlipNeg => {
                let (sg, fv) = (self.s.mode.sigma::<T>(), m.fv);
                for (k, u) in u.iter().enumerate().take(n + 1) {
                    p.c[k] = sg * u[fv];
                    p.mag[k] = u[fv].abs();
                }
                grazing(&mut p);
                p.first_descent(tau)
            }
            Mode::Stick => {
                let r = &m.r_stick;
                // The margins Fs − f_req and Fs + f_req: f_req's terms once, sampled once; the
                // second margin differs in its first two terms and the sign of the rest.
                for (k, u) in u.iter().enumerate().take(n + 1) {
                    let (c, mag) = (0..N).fold((T::zero(), T::zero()), |(c, mag), j| {
                        (c + r[j] * u[j], mag + r[j].abs() * u[j].abs())
                    });
                    (p.c[k], p.mag[k]) = (-c, mag);
                }
                let (f0, f1) = (-p.c[0], -p.c[1]);
                p.c[0] += m.f_static;
                p.mag[0] += m.f_static.abs();
                let samples = p.samples(tau);
                grazing(&mut p);
                let below = p.first_descent_in(&samples, T::one());
                (p.c[0], p.c[1]) = (f0 + m.f_static, f1);
                for c in p.c.iter_mut().take(n + 1).skip(2) {
                    *c = -*c;
                }
                grazing(&mut p);
                let above = p.first_descent_in(&samples, -T::one());
                match (below, above) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                }
            }
            Mode::Free => None,
        }
    }

    /// Enters mode `to` at time `time` (s) and counts the transition.
    pub(crate) fn switch(&mut self, from: Mode, to: Mode, time: T) -> Event<T> {
        self.s.mode = to;
        self.s.events = self.s.events.saturating_add(1);
        self.s.window_events = self.s.window_events.saturating_add(1);
        self.s.just_switched = true;
        Event { time, from, to }
    }

    /// The mode of a friction mass at rest relative to the base: stick if the needed force is
    /// within Fs (and not about to exceed it), else slide the way it points.
    pub(crate) fn mode_at_rest(&self) -> Mode {
        let x = &self.s.x;
        let f = dot(&self.system.r_stick, x);
        let fd = dot(&self.system.r_stick_dot, x);
        let fs = self.system.f_static;
        let at_limit = f.abs() >= fs * (T::one() - T::SLACK);
        if f.abs() > fs || (at_limit && f * fd > T::zero()) {
            if f > T::zero() {
                Mode::SlipPos
            } else {
                Mode::SlipNeg
            }
        } else {
            Mode::Stick
        }
    }

    /// After a jump of the base acceleration (t = 0, pulse end) a stuck mass may break loose.
    pub(crate) fn reconsider_stick(&mut self) -> Option<Event<T>> {
        if self.s.mode != Mode::Stick {
            return None;
        }
        let to = self.mode_at_rest();
        (to != Mode::Stick).then(|| self.switch(Mode::Stick, to, self.s.t))
    }

    pub(crate) fn end_pulse(&mut self) -> Option<Event<T>> {
        self.s.pulse_active = false;
        self.s.x[HC] = T::zero();
        self.s.x[HS] = T::zero();
        self.reconsider_stick()
    }
}
