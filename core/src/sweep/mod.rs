//! A sweep's stepping: thousands of runs that read a1 after every internal step, most of
//! which cross nothing. [`SweepStepper`] owns a [`Simulator`] and the tables of its runs of
//! quiet steps (some 11 KB), so that no other simulator (an FMU instance, the firmware's)
//! carries them. Feature `sweep`.

mod lanes;
mod tables;

use crate::params::{ParamError, Params};
use crate::scalar::Real;
use crate::step_matrix::{MOVING, QDOT_END, QDOT_START, Q_END, Q_START};
use crate::system::{Mode, N};
use crate::Simulator;
use lanes::{accept_lanes, run_base, run_screen, RunLanes};
use tables::{Runs, A1_AFTER_FIRST, GROUP_A1, GROUP_Q, GROUP_QDOT, RUN};

/// A simulator stepped internal step by internal step, in runs of quiet steps where it can:
/// bit for bit what [`Simulator::step_internal`] gives, to rounding in a1 within a run
/// (see [`SweepStepper::step_internals`]).
#[derive(Clone, Debug)]
pub struct SweepStepper<T: Real> {
    sim: Simulator<T>,
    runs: Runs<T>,
}

impl<T: Real> SweepStepper<T> {
    /// Storage for [`SweepStepper::configure`], like [`Simulator::BLANK`].
    pub const BLANK: Self = SweepStepper {
        sim: Simulator::BLANK,
        runs: Runs::OFF,
    };

    /// [`Simulator::new`] with its runs.
    pub fn new(params: &Params, h: f64) -> Result<Self, ParamError> {
        let mut sweep = Self::BLANK;
        sweep.configure(params, h).map(|_| sweep)
    }

    /// [`Simulator::configure`] and the runs of its parameters, in place. On error both are
    /// unchanged.
    pub fn configure(&mut self, params: &Params, h: f64) -> Result<(), ParamError> {
        self.sim.configure(params, h)?;
        self.runs.configure(&self.sim.system, &self.sim.tables);
        Ok(())
    }

    /// [`Simulator::set_friction`], and the runs' sliding columns with it.
    pub fn set_friction(&mut self, f: f64) -> Result<(), ParamError> {
        self.sim.set_friction(f)?;
        self.runs.set_friction(self.sim.system.f_kin);
        Ok(())
    }

    /// Back to rest at t = 0 ([`Simulator::reset`]).
    pub fn reset(&mut self) {
        self.sim.reset();
    }

    /// The simulator, for its outputs and accessors.
    pub fn simulator(&self) -> &Simulator<T> {
        &self.sim
    }

    /// [`Simulator::set_base_acceleration`]: a held external input.
    pub fn set_base_acceleration(&mut self, a: T) -> Result<(), crate::StepError> {
        self.sim.set_base_acceleration(a)
    }

    /// [`Simulator::advance`] (a run's last, shorter step).
    pub fn advance(&mut self, dt: T, a_start: T, a_end: T) -> Result<(), crate::StepError> {
        self.sim.advance(dt, a_start, a_end)
    }

    /// Up to `max` (≥ 1) internal steps like [`Simulator::step_internal`], calling `each` with
    /// a1 (m/s²) after each of them; returns how many. One product takes a run of quiet steps
    /// and gives a1 after each (state and a1 agree with single steps to rounding); the rest
    /// are single steps. Refused, like a single step, only past [`crate::MAX_TIME`].
    pub fn step_internals(&mut self, max: usize, mut each: impl FnMut(T)) -> Result<usize, crate::StepError> {
        // Each run checks the pulse end over its own span.
        if max > 1 && self.sim.input_held() && self.sim.quiet_mode() {
            let taken = match self.sim.s.mode {
                Mode::Stick if self.runs.stuck_steps > 1 => self.stuck_run(max, &mut each),
                _ => self.quiet_run(max, &mut each),
            };
            if taken > 0 {
                return Ok(taken);
            }
        }
        self.sim.step_internal()?;
        each(self.sim.a1());
        Ok(1)
    }

    /// A stuck run of [`Runs::stuck_steps`] internal steps, if its screens (the quiet step's,
    /// over the whole run) prove that the mass stays stuck and no peak is passed. Returns the
    /// steps taken: all or none.
    fn stuck_run(&mut self, max: usize, each: &mut impl FnMut(T)) -> usize {
        let (h, m) = (self.sim.tables.h, self.runs.stuck_steps);
        let span = h * T::of(m as f64);
        if max < m || !self.sim.before_pulse_end(span) {
            return 0;
        }
        let x0 = &self.sim.s.x;
        let y = self.runs.stuck.product(Mode::Stick, x0);
        let x1: [T; N] = core::array::from_fn(|i| if i < MOVING { x0[i] + y[i] } else { x0[i] });
        let ends = ((x0, [y[Q_START], y[QDOT_START]]), (&x1, [y[Q_END], y[QDOT_END]]));
        if self.sim.may_transition(ends.0, ends.1, span) {
            return 0;
        }
        let base = self.sim.base_motion(x0, &x1, span);
        if self.sim.peaks_in_reach(x0, &x1, span, base) != [false; 3] {
            return 0;
        }
        for &a1 in y.iter().skip(A1_AFTER_FIRST).take(m - 1) {
            each(a1);
        }
        self.sim.accept_with_base(T::zero(), &x1, span, base[1]);
        self.sim.s.window_events = 0;
        self.sim.add_time_exactly(self.runs.spans[m]);
        each(self.sim.a1());
        m
    }

    /// Takes up to `max` steps of a run in lanes while they are quiet, by the quiet
    /// step's screens: their fast tests for all of them together from the run's rows, the
    /// whole screen for a step that fails them; and the step after them if it may cross a
    /// transition. Returns the steps taken.
    #[inline(never)]
    fn quiet_run(&mut self, max: usize, each: &mut impl FnMut(T)) -> usize {
        let h = self.sim.tables.h;
        // As many steps as end before the pulse does.
        let mut n = RUN.min(max);
        while n > 1 && !self.sim.before_pulse_end(h * T::of(n as f64)) {
            n -= 1;
        }
        if n == 1 {
            return 0;
        }
        let y = self.runs.lanes.product(self.sim.s.mode, &self.sim.s.x);
        let lanes = RunLanes {
            y: &y,
            base: run_base(&self.sim, &y, h),
        };
        // Steps (bit k: the step to lane k) that fail a fast test, or lie beyond n.
        let mut slow = run_screen(&self.sim, &lanes, h) | !((2u32 << n) - 1);
        if slow == !((2u32 << RUN) - 1) {
            // The common case, in straight-line code (no loop exit to mispredict).
            accept_lanes(&mut self.sim, &self.runs.spans, &lanes, 0, RUN, each);
            return RUN;
        }
        let mut taken = 0;
        loop {
            let next = (slow >> (taken + 1) << (taken + 1)).trailing_zeros() as usize;
            if next > taken + 1 {
                accept_lanes(&mut self.sim, &self.runs.spans, &lanes, taken, next - 1, each);
                taken = next - 1;
            }
            if next > n {
                return taken;
            }
            // The step to lane `next` on its own, screened as a quiet step.
            let x1 = lanes.state_at(next);
            let q = |k: usize| [lanes.at(GROUP_Q, k), lanes.at(GROUP_QDOT, k)];
            let x = &self.sim.s.x;
            if self.sim.system.has_modes() && self.sim.may_transition((x, q(taken)), (&x1, q(next)), h) {
                // Refused as a quiet step: straight to the segments that locate the transition.
                self.sim.advance_by_segments(h, false, true);
                each(self.sim.a1());
                return next;
            }
            self.sim
                .accept_quiet(x1[self.sim.system.fz] - x[self.sim.system.fz], &x1);
            self.sim.s.window_events = 0;
            self.sim.add_time(h);
            each(lanes.at(GROUP_A1, next));
            taken = next;
            slow &= !(1 << next);
        }
    }
}
