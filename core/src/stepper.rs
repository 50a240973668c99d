//! The exact fixed-step stepper: per-mode exact flows, transitions located inside the step.

use crate::model::{Mode, Model, Vector, HC, HS, N, ONE, V1, V2, Z1, Z2};
use crate::outputs::Outputs;
use crate::params::{Excitation, FrictionLaw, ParamError, Params};
use crate::poly::Poly;
#[cfg(not(target_os = "none"))]
use crate::run::{Runs, A1_AFTER_FIRST, GROUP_A1, GROUP_Q, GROUP_QDOT, LANES, LANE_ROWS, RUN};
use crate::scalar::Real;
use crate::series::Series;
use crate::step_matrix::{MOVING, QDOT_END, QDOT_START, Q_END, Q_START};
use serde::{Deserialize, Serialize};

/// At most this many transitions are located in one internal step; past it the rest of the
/// step runs in the current mode and [`Simulator::event_overflows`] counts it. This bounds the
/// work per step (a real system with F > 0 never needs more than two or three).
pub const MAX_EVENTS_PER_STEP: u32 = 8;

/// Largest number of RK4 sub-steps per internal step for the smoothed laws.
pub(crate) const MAX_RK4_SUBSTEPS: f64 = 1.0e6;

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
    /// The base acceleration input is not finite.
    BadInput,
    /// The step spans more than [`MAX_INTERNAL_STEPS_PER_CALL`] internal steps.
    TooLong,
}

/// Longest advance accepted in one call, in internal steps (about a second of work), so that
/// no call can hang its caller (an FMU importer, the firmware's host).
pub const MAX_INTERNAL_STEPS_PER_CALL: f64 = 1.0e7;

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            StepError::BadStep => "the step must be finite and > 0",
            StepError::BadInput => {
                "the base acceleration a_in must be finite, within 1e12 m/s², and ramp by at most 1e18 m/s³"
            }
            StepError::TooLong => "the step spans more than 1e7 internal steps; advance in shorter calls",
        })
    }
}

impl core::error::Error for StepError {}

/// What [`Simulator::try_quiet_step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Quiet {
    /// Not one whole internal step that the quiet path may take (no attempt made).
    NotApplicable,
    /// Attempted: a transition or a new peak may fall inside; nothing changed.
    Refused,
    Taken,
}

/// A run's product read by quantity: lane k after k internal steps.
#[cfg(not(target_os = "none"))]
struct RunLanes<'a, T> {
    y: &'a [T; LANE_ROWS],
    /// Base displacement (m) and velocity (m/s).
    base: [[T; LANES]; 2],
}

#[cfg(not(target_os = "none"))]
impl<T: Real> RunLanes<'_, T> {
    /// Row group `g` (a moving state's index, or [`GROUP_Q`] and after) in lane `k`.
    #[inline(always)]
    fn at(&self, g: usize, k: usize) -> T {
        self.y[g * LANES + k]
    }

    #[inline(always)]
    fn state_at(&self, k: usize) -> [T; N] {
        let mut x = [T::one(); N];
        for (i, x) in x.iter_mut().enumerate().take(MOVING) {
            *x = self.at(i, k);
        }
        x
    }
}

/// `f(k)` in every lane, by a plain loop (`core::array::from_fn` is not always inlined here:
/// measured, a call per lane).
#[cfg(not(target_os = "none"))]
#[inline(always)]
fn in_lanes<T: Real>(f: impl Fn(usize) -> T) -> [T; LANES] {
    let mut v = [T::zero(); LANES];
    for (k, v) in v.iter_mut().enumerate() {
        *v = f(k);
    }
    v
}

/// Bits k (1 ≤ k < [`LANES`]) where the step from lane k − 1 to lane k, `h` (s) long, fails
/// [`clear_of_zero`] for the margins `g(k)` with rates `d(k)`.
#[cfg(not(target_os = "none"))]
#[inline(always)]
fn fast_event_test<T: Real>(g: impl Fn(usize) -> T, d: impl Fn(usize) -> T, h: T) -> u32 {
    let (g, d) = (in_lanes(g), in_lanes(d));
    let mut slow = 0;
    for k in 1..LANES {
        slow |= (!clear_of_zero(g[k - 1], d[k - 1], g[k], d[k], h) as u32) << k;
    }
    slow
}

/// Bits k where `peaks_in_reach`'s test lets the quantity `p(k)`, of rate `v(k)`, reach
/// `peak` between lanes k − 1 and k: first where the rate turns, all lanes at once, then
/// [`bulge_reaches`] only there (a lane or two a run).
#[cfg(not(target_os = "none"))]
#[inline(always)]
fn fast_peak_test<T: Real>(p: impl Fn(usize) -> T, v: impl Fn(usize) -> T, peak: T, h: T) -> u32 {
    let v = in_lanes(v);
    let mut negative = 0u32;
    for (k, v) in v.iter().enumerate() {
        negative |= ((*v < T::zero()) as u32) << k;
    }
    let mut turns = (negative ^ (negative << 1)) & ((1 << LANES) - 2);
    let mut slow = 0;
    while turns != 0 {
        let k = turns.trailing_zeros() as usize;
        turns &= turns - 1;
        if bulge_reaches(p(k - 1), v[k - 1], p(k), v[k], h, peak) {
            slow |= 1 << k;
        }
    }
    slow
}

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
    pub dissipated: T,
    pub events: u32,
    pub overflows: u32,
    pub window_left: T,
    pub window_events: u32,
    pub just_switched: bool,
}

/// A running simulation.
#[derive(Clone, Debug)]
// The state first: every step reads and writes it, and on the Cortex-M a floating-point load
// or store reaches only 1020 bytes from its base register.
#[repr(C)]
pub struct Simulator<T: Real> {
    s: State<T>,
    model: Model<T>,
    /// Off unless [`Simulator::enable_runs`] (a sweep's stepping; not on the firmware).
    #[cfg(not(target_os = "none"))]
    run: Runs<T>,
}

fn dot<T: Real>(a: &Vector<T>, b: &Vector<T>) -> T {
    a.dot(b)
}

/// The smaller and the larger of two values: one instruction each (`f64::min` and `max` also
/// sort out NaN, which the hot path never sees: every input is validated finite).
#[inline(always)]
fn lesser<T: Real>(a: T, b: T) -> T {
    if b < a {
        b
    } else {
        a
    }
}

#[inline(always)]
fn greater<T: Real>(a: T, b: T) -> T {
    if b > a {
        b
    } else {
        a
    }
}

/// Could a function with values g0, g1 and slopes d0, d1 at the ends of [0, tau] reach zero
/// inside? Checks the Hermite cubic with a margin for its interpolation error (tau is at
/// most half a radian of the fastest mode, so the quartic remainder is far smaller).
#[inline(always)]
fn may_reach_zero<T: Real>(g0: T, d0: T, g1: T, d1: T, tau: T) -> bool {
    if clear_of_zero(g0, d0, g1, d1, tau) {
        return false;
    }
    g1 <= T::zero() || g0 < T::zero() || cubic_reaches_margin(g0, d0 * tau, g1, d1 * tau)
}

/// [`may_reach_zero`]'s fast test, the common case: no sampling needed. The Hermite basis
/// functions of the slopes are at most 4/27 in magnitude, so the cubic stays above
/// min(g0, g1) − 0.15·(|m0| + |m1|), and its margin is 0.02·(|m0| + |m1|). (An end at or below
/// zero fails this test.)
#[inline(always)]
fn clear_of_zero<T: Real>(g0: T, d0: T, g1: T, d1: T, tau: T) -> bool {
    lesser(g0, g1) > (d0.abs() + d1.abs()) * tau * T::of(0.17)
}

/// [`Simulator::peaks_in_reach`]'s test for a quantity whose rate turns within `tau` (s): do
/// its larger end |q| and the bulge 0.25·τ·(|d0| + |d1|) reach `peak`?
#[inline(always)]
fn bulge_reaches<T: Real>(q0: T, d0: T, q1: T, d1: T, tau: T, peak: T) -> bool {
    greater(q0.abs(), q1.abs()) + tau * (d0.abs() + d1.abs()) * T::of(BULGE) >= peak
}

/// The bulge of [`Simulator::peaks_in_reach`]'s screen per τ·(|v0| + |v1|).
const BULGE: f64 = 0.25;

/// Raises `peak` to |p| at an extremum of the polynomial p inside [0, t_stop] (`d`: scratch).
#[inline(never)]
fn raise_peak<T: Real>(p: &Poly<T>, d: &mut Poly<T>, t_stop: T, peak: &mut T) {
    // Σ|c_k|·t^k bounds |p| on [0, t_stop]: below the running peak, no extremum can matter
    // (enlarged by far more than its rounding, so rounding never skips one).
    if p.bound(t_stop) * (T::one() + T::EPS * T::of(64.0)) < *peak {
        return;
    }
    p.derivative_into(d);
    if let Some(r) = d.sign_change_within(t_stop) {
        *peak = peak.max(p.eval(r).abs());
    }
}

/// Samples the Hermite cubic with end values g0, g1 and scaled slopes m0, m1 for a value within
/// its error margin 0.02·(|m0| + |m1|) of zero.
#[cold]
#[inline(never)]
fn cubic_reaches_margin<T: Real>(g0: T, m0: T, g1: T, m1: T) -> bool {
    let margin = (m0.abs() + m1.abs()) * T::of(0.02);
    let c2 = T::of(3.0) * (g1 - g0) - T::of(2.0) * m0 - m1;
    let c3 = T::of(2.0) * (g0 - g1) + m0 + m1;
    [0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875].iter().any(|&th| {
        let th = T::of(th);
        g0 + th * (m0 + th * (c2 + th * c3)) <= margin
    })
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
        model: Model::BLANK,
        s: Self::REST,
        #[cfg(not(target_os = "none"))]
        run: Runs::OFF,
    };

    /// [`Simulator::new`] in place, without simulator-sized temporaries (the firmware builds
    /// one in a static with a 4 KiB stack). On error the simulator is unchanged; on success
    /// it is at rest at t = 0.
    pub fn configure(&mut self, params: &Params, h: f64) -> Result<(), ParamError> {
        self.model.configure(params, h)?;
        #[cfg(not(target_os = "none"))]
        {
            self.run.on = false;
        }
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
        match self.model.params.excitation {
            Excitation::VersedSine => {
                self.s.x[HC] = T::one();
                self.s.pulse_active = self.model.tp > T::zero();
                if !self.s.pulse_active {
                    self.s.x[HC] = T::zero();
                }
            }
            Excitation::External => {}
        }
        self.s.mode = if self.model.has_modes() {
            Mode::Stick
        } else {
            Mode::Free
        };
        // The mass rests on the base before t = 0; the pulse's initial jerk may break it loose.
        self.reconsider_stick();
    }

    #[cfg(test)]
    pub(crate) fn step_matrices(&self) -> &crate::step_matrix::StepMatrices<T> {
        &self.model.steps
    }

    pub fn params(&self) -> &Params {
        &self.model.params
    }

    /// Internal step, s.
    pub fn internal_step(&self) -> T {
        self.model.h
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

    /// Restores a state taken from a simulator with the same parameters.
    /// Rejects one that is not finite or whose mode is impossible for these parameters.
    pub fn set_state(&mut self, s: &State<T>) -> Result<(), StepError> {
        let finite =
            s.x.iter()
                .chain(s.peak.iter())
                .chain([s.t, s.t_lost, s.ub, s.vb, s.dissipated, s.window_left, s.stuck_time].iter())
                .all(|v| v.is_finite());
        let mode_ok = match s.mode {
            Mode::Free => !self.model.has_modes(),
            _ => self.model.has_modes(),
        };
        if !finite || !mode_ok || s.x[ONE] != T::one() || s.t < T::zero() {
            return Err(StepError::BadInput);
        }
        self.s = *s;
        Ok(())
    }

    /// Changes the kinetic friction force F (N) during a run (semi-active friction).
    pub fn set_friction(&mut self, f: f64) -> Result<(), ParamError> {
        let had_modes = self.model.has_modes();
        // Validates before it changes anything: on error the model is as it was.
        self.model.set_friction(f)?;
        #[cfg(not(target_os = "none"))]
        self.run.set_friction(self.model.f_kin);
        match (had_modes, self.model.has_modes()) {
            (true, false) => self.s.mode = Mode::Free,
            (false, true) => {
                // Friction switched on: the mass sticks if it happens to be at rest, else slides.
                let v = self.s.x[self.model.fv];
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
        Ok(())
    }

    /// Sets the held external base acceleration (m/s²) before the first step, so that the
    /// outputs at t = 0 and the initial stick decision use it. Ignored for the pulse.
    pub fn set_base_acceleration(&mut self, a: T) -> Result<(), StepError> {
        if !a.is_finite() {
            return Err(StepError::BadInput);
        }
        if self.model.params.excitation == Excitation::External {
            self.s.x[HC] = a;
            self.s.x[HS] = T::zero();
            if self.s.t == T::zero() && self.s.events == 0 && self.model.has_modes() {
                self.s.mode = Mode::Stick;
                self.reconsider_stick();
            } else if self.s.t == T::zero() && self.s.events == 1 && self.s.x[self.model.fv] == T::zero() {
                // Still at rest at t = 0: decide the breakaway again for the new value.
                self.s.events = 0;
                self.s.mode = Mode::Stick;
                self.reconsider_stick();
            }
        }
        Ok(())
    }

    /// One step of the length given to [`Simulator::new`], with the versed-sine pulse or the
    /// held external input.
    pub fn step(&mut self) {
        self.step_by(self.model.step);
    }

    /// One internal step ([`Simulator::internal_step`]) like [`Simulator::step`]: for a caller
    /// that reads every internal step of a longer step (a sweep's acceleration figures).
    pub fn step_internal(&mut self) {
        self.step_by(self.model.h);
    }

    /// Lets [`Simulator::step_internals`] take runs of quiet steps, for these parameters (off
    /// again after [`Simulator::configure`]; a change of F keeps them).
    #[cfg(not(target_os = "none"))]
    pub fn enable_runs(&mut self) {
        self.run.configure(&self.model);
    }

    /// Up to `max` (≥ 1) internal steps like [`Simulator::step_internal`], calling `each` with
    /// a1 (m/s²) after each of them; returns how many. With [`Simulator::enable_runs`], one
    /// product takes a run of quiet steps and gives a1 after each (state and a1 agree with
    /// single steps to rounding); the rest are single steps.
    #[cfg(not(target_os = "none"))]
    pub fn step_internals(&mut self, max: usize, mut each: impl FnMut(T)) -> usize {
        // Each run checks the pulse end over its own span.
        if self.run.on && max > 1 && self.input_held() && self.quiet_mode() {
            let taken = match self.s.mode {
                Mode::Stick if self.run.stuck_steps > 1 => self.stuck_run(max, &mut each),
                _ => self.quiet_run(max, &mut each),
            };
            if taken > 0 {
                return taken;
            }
        }
        self.step_internal();
        each(self.a1());
        1
    }

    /// A stuck run of [`Runs::stuck_steps`] internal steps, if its screens (the quiet step's,
    /// over the whole run) prove that the mass stays stuck and no peak is passed. Returns the
    /// steps taken: all or none.
    #[cfg(not(target_os = "none"))]
    fn stuck_run(&mut self, max: usize, each: &mut impl FnMut(T)) -> usize {
        let (h, m) = (self.model.h, self.run.stuck_steps);
        let span = h * T::of(m as f64);
        if max < m || !self.before_pulse_end(span) {
            return 0;
        }
        let x0 = &self.s.x;
        let y = self.run.stuck.product(Mode::Stick, x0);
        let x1: [T; N] = core::array::from_fn(|i| if i < MOVING { x0[i] + y[i] } else { x0[i] });
        let ends = ((x0, [y[Q_START], y[QDOT_START]]), (&x1, [y[Q_END], y[QDOT_END]]));
        if self.may_transition(ends.0, ends.1, span) {
            return 0;
        }
        let base = self.base_motion(x0, &x1, span);
        if self.peaks_in_reach(x0, &x1, span, base) != [false; 3] {
            return 0;
        }
        for &a1 in y.iter().skip(A1_AFTER_FIRST).take(m - 1) {
            each(a1);
        }
        self.accept_with_base(T::zero(), &x1, span, base[1]);
        self.s.window_events = 0;
        self.add_time_exactly(self.run.spans[m]);
        each(self.a1());
        m
    }

    /// Takes up to `max` steps of a run in lanes while they are quiet, by the quiet
    /// step's screens: their fast tests for all of them together from the run's rows, the
    /// whole screen for a step that fails them; and the step after them if it may cross a
    /// transition. Returns the steps taken.
    #[cfg(not(target_os = "none"))]
    #[inline(never)]
    fn quiet_run(&mut self, max: usize, each: &mut impl FnMut(T)) -> usize {
        let h = self.model.h;
        // As many steps as end before the pulse does.
        let mut n = RUN.min(max);
        while n > 1 && !self.before_pulse_end(h * T::of(n as f64)) {
            n -= 1;
        }
        if n == 1 {
            return 0;
        }
        let y = self.run.lanes.product(self.s.mode, &self.s.x);
        let lanes = RunLanes {
            y: &y,
            base: self.run_base(&y, h),
        };
        // Steps (bit k: the step to lane k) that fail a fast test, or lie beyond n.
        let mut slow = self.run_screen(&lanes, h) | !((2u32 << n) - 1);
        if slow == !((2u32 << RUN) - 1) {
            // The common case, in straight-line code (no loop exit to mispredict).
            self.accept_lanes(&lanes, 0, RUN, each);
            return RUN;
        }
        let mut taken = 0;
        loop {
            let next = (slow >> (taken + 1) << (taken + 1)).trailing_zeros() as usize;
            if next > taken + 1 {
                self.accept_lanes(&lanes, taken, next - 1, each);
                taken = next - 1;
            }
            if next > n {
                return taken;
            }
            // The step to lane `next` on its own, screened as a quiet step.
            let x1 = lanes.state_at(next);
            let q = |k: usize| [lanes.at(GROUP_Q, k), lanes.at(GROUP_QDOT, k)];
            let x = &self.s.x;
            if self.model.has_modes() && self.may_transition((x, q(taken)), (&x1, q(next)), h) {
                // Refused as a quiet step: straight to the segments that locate the transition.
                self.advance_by_segments(h, false, true);
                each(self.a1());
                return next;
            }
            self.accept_quiet(x1[self.model.fz] - x[self.model.fz], &x1);
            self.s.window_events = 0;
            self.add_time(h);
            each(lanes.at(GROUP_A1, next));
            taken = next;
            slow &= !(1 << next);
        }
    }

    /// The base displacement (m) and velocity (m/s) in the lanes of a run's product
    /// `y`: the pulse's from its c and s, or the held external input's.
    #[cfg(not(target_os = "none"))]
    #[inline(always)]
    fn run_base(&self, y: &[T; LANE_ROWS], h: T) -> [[T; LANES]; 2] {
        let base = |k: usize| self.base_at(&self.s.x, (y[HC * LANES + k], y[HS * LANES + k]), h * T::of(k as f64));
        [in_lanes(|k| base(k).0), in_lanes(|k| base(k).1)]
    }

    /// The quiet step's fast tests for every step of a run in lanes: bit k set if the step to
    /// lane k might cross a transition or pass a peak (the running peaks at the run's start,
    /// at most those of later steps: a sound test) and so needs the whole screen.
    #[cfg(not(target_os = "none"))]
    #[inline(always)]
    fn run_screen(&self, lanes: &RunLanes<T>, h: T) -> u32 {
        let m = &self.model;
        let (q, d) = (|k| lanes.at(GROUP_Q, k), |k| lanes.at(GROUP_QDOT, k));
        let mut slow = match self.s.mode {
            _ if !m.has_modes() => 0,
            Mode::SlipPos | Mode::SlipNeg => {
                let sg = self.s.mode.sigma::<T>();
                fast_event_test(|k| sg * lanes.at(m.fv, k), d, h)
            }
            Mode::Stick => {
                let fs = m.f_static;
                fast_event_test(|k| fs - q(k), d, h) | fast_event_test(|k| fs + q(k), d, h)
            }
            Mode::Free => 0,
        };
        let [u, vb] = &lanes.base;
        let (z1, z2) = (|k| lanes.at(Z1, k), |k| lanes.at(Z2, k));
        let (v1, v2) = (|k| lanes.at(V1, k), |k| lanes.at(V2, k));
        let p = &self.s.peak;
        slow |= fast_peak_test(|k| z1(k) + u[k], |k| v1(k) + vb[k], p[0], h);
        if m.params.dofs() == 2 {
            slow |= fast_peak_test(|k| z2(k) + u[k], |k| v2(k) + vb[k], p[1], h);
            slow |= fast_peak_test(|k| z1(k) - z2(k), |k| v1(k) - v2(k), p[2], h);
        }
        slow
    }

    /// Takes a run's steps to lanes `from + 1 ..= to`, all of which passed the fast tests.
    #[cfg(not(target_os = "none"))]
    #[inline(always)]
    fn accept_lanes(&mut self, lanes: &RunLanes<T>, from: usize, to: usize, each: &mut impl FnMut(T)) {
        let [u, vb] = &lanes.base;
        for k in from + 1..to {
            self.raise_peaks_at_end(lanes.at(Z1, k), lanes.at(Z2, k), u[k]);
        }
        let (x1, fz, h) = (lanes.state_at(to), self.model.fz, self.model.h);
        self.accept_with_base(
            x1[fz] - self.s.x[fz],
            &x1,
            h * T::of((to - from) as f64),
            (u[to], vb[to]),
        );
        self.s.window_events = 0;
        self.add_time_exactly(self.run.spans[to - from]);
        for k in from + 1..=to {
            each(lanes.at(GROUP_A1, k));
        }
    }

    /// [`Simulator::advance`] by `dt` (s), a multiple of the internal step, with nothing to
    /// validate: the pulse, or an input held since the last step.
    #[inline]
    fn step_by(&mut self, dt: T) {
        if !self.input_held() {
            let a = self.s.x[HC];
            let _ = self.advance(dt, a, a);
        } else {
            let quiet = self.try_quiet_step(dt);
            if quiet != Quiet::Taken {
                let _ = self.advance_by_segments(dt, false, quiet == Quiet::Refused);
            }
        }
    }

    /// The common case: a call of exactly one internal step `dt` (s) that provably crosses
    /// nothing, taken by one matrix–vector product. Says whether it was tried and taken.
    #[inline(always)]
    fn try_quiet_step(&mut self, dt: T) -> Quiet {
        if !(dt == self.model.h && dt > T::zero() && self.quiet_applies(dt)) {
            return Quiet::NotApplicable;
        }
        if !self.quiet_step(self.model.has_modes()) {
            return Quiet::Refused;
        }
        // One whole internal step: its event window opened and closed with no events.
        self.s.window_events = 0;
        self.add_time(dt);
        Quiet::Taken
    }

    /// The pulse, or an external input held since the last step (no ramp to follow).
    #[inline]
    fn input_held(&self) -> bool {
        self.model.params.excitation == Excitation::VersedSine || self.s.x[HS] == T::zero()
    }

    /// May a stretch of `span` (s) from now be taken as one product? Not right after a
    /// transition, nor inside an event window, nor for a smoothed law, nor across the pulse end.
    #[inline]
    fn quiet_applies(&self, span: T) -> bool {
        self.quiet_mode() && self.before_pulse_end(span)
    }

    /// [`Self::quiet_applies`] but for the pulse end.
    #[inline(always)]
    fn quiet_mode(&self) -> bool {
        let s = &self.s;
        !s.just_switched && s.window_left <= T::zero() && self.model.params.friction_law == FrictionLaw::Coulomb
    }

    /// Does `span` (s) from now end before the pulse does (or is the pulse over)?
    #[inline(always)]
    fn before_pulse_end(&self, span: T) -> bool {
        let s = &self.s;
        !(s.pulse_active && self.ends_within((self.model.tp - s.t) + s.t_lost, span))
    }

    /// The step of [`Simulator::step`], s.
    pub fn nominal_step(&self) -> T {
        self.model.step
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

    fn advance_inner(&mut self, dt: T, a_start: T, a_end: T, stop_at_event: bool) -> Result<Advance<T>, StepError> {
        if !(dt.is_finite() && dt > T::zero()) {
            return Err(StepError::BadStep);
        }
        if !(a_start.is_finite() && a_end.is_finite()) {
            return Err(StepError::BadInput);
        }
        if !(dt <= self.model.longest_call) {
            return Err(StepError::TooLong);
        }
        if self.model.params.excitation == Excitation::External {
            // Bounds that keep every product in the flow finite (1e12 m/s², 1e18 m/s³).
            let slope = (a_end - a_start) / dt;
            let limit = T::of(crate::params::MAX_MAGNITUDE);
            if !(a_start.abs() <= limit && a_end.abs() <= limit && slope.abs() <= limit * T::of(1e6)) {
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

    /// Advances a validated `dt` (s) internal step by internal step, each by a quiet step or by
    /// segments that end at transitions (kept out of line so that the quiet path stays small).
    /// `quiet_tried`: the first internal step was just tried as a quiet step and refused.
    #[inline(never)]
    fn advance_by_segments(&mut self, dt: T, stop_at_event: bool, quiet_tried: bool) -> Advance<T> {
        let (t0, lost0) = (self.s.t, self.s.t_lost);
        let tiny = T::EPS * T::of(64.0);
        let h = self.model.h;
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
            let to_end = ((self.model.tp - t0) + lost0) - done;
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
                    (self.s.t, self.s.t_lost) = (self.model.tp, T::zero());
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
    fn ends_within(&self, to_end: T, tau: T) -> bool {
        to_end <= tau * (T::one() + T::EPS * T::of(64.0)) + self.model.tp * T::EPS * T::of(4.0)
    }

    /// Compensated t += dt + rest, `rest` the rounding of dt (a run's k·h, see [`Runs::spans`]):
    /// as accurate as k compensated additions of h, for the cost of one.
    #[inline(always)]
    fn add_time_exactly(&mut self, (dt, rest): (T, T)) {
        let y = dt - (self.s.t_lost - rest);
        let t = self.s.t + y;
        self.s.t_lost = (t - self.s.t) - y;
        self.s.t = t;
    }

    /// Compensated t += dt (lost − 0 is lost: the same operations as before the runs).
    fn add_time(&mut self, dt: T) {
        self.add_time_exactly((dt, T::zero()));
    }

    /// Advances up to `tau` ≤ h in the current mode; stops early at a transition.
    fn segment(&mut self, tau: T, quiet_tried: bool) -> (T, Option<Event<T>>) {
        if self.model.params.friction_law != FrictionLaw::Coulomb {
            self.rk4(tau);
            return (tau, None);
        }
        let watch = self.model.has_modes() && self.s.window_events < MAX_EVENTS_PER_STEP;
        if self.model.has_modes() && self.s.window_events == MAX_EVENTS_PER_STEP {
            // Counted once per exhausted internal step.
            self.s.overflows = self.s.overflows.saturating_add(1);
            self.s.window_events = MAX_EVENTS_PER_STEP + 1;
        }
        if tau == self.model.h && !self.s.just_switched && !quiet_tried && self.quiet_step(watch) {
            return (tau, None);
        }
        let x = self.s.x;
        self.taylor_segment(&x, tau, watch)
    }

    /// Takes a whole internal step by the step product if it provably crosses no transition
    /// (judged from the event quantity and its rate at both ends) and no new peak.
    #[inline]
    fn quiet_step(&mut self, watch: bool) -> bool {
        let m = &self.model;
        let (x0, h, mode) = (&self.s.x, m.h, self.s.mode);
        let y = m.steps.product(mode, x0);
        let x1: [T; N] = core::array::from_fn(|i| if i < MOVING { x0[i] + y[i] } else { x0[i] });
        let ends = ((x0, [y[Q_START], y[QDOT_START]]), (&x1, [y[Q_END], y[QDOT_END]]));
        if watch && self.may_transition(ends.0, ends.1, h) {
            return false;
        }
        self.accept_quiet(y[m.fz], &x1);
        true
    }

    /// Takes a quiet internal step to `x1`, the friction DOF moved by `dz` (m): its peaks
    /// (searched only where they may be passed) and the rest of [`Self::accept_with_base`].
    #[inline(always)]
    fn accept_quiet(&mut self, dz: T, x1: &[T; N]) {
        let (x0, h) = (&self.s.x, self.model.h);
        let base = self.base_motion(x0, x1, h);
        let reach = self.peaks_in_reach(x0, x1, h, base);
        if reach != [false; 3] {
            self.s.peak = self.peaks_over_step(x0, reach);
        }
        self.accept_with_base(dz, x1, h, base[1]);
    }

    /// Could the mode's event quantity reach zero within `tau` (s) from state `x0` to `x1`,
    /// given its values and rates [q, q'] at both ends (a product's event rows)? Sliding: the
    /// slip velocity σ·v_j (the states' own, as the step takes them); stuck: Fs ∓ f_req.
    #[inline(always)]
    fn may_transition(&self, (x0, [q0, d0]): (&[T; N], [T; 2]), (x1, [q1, d1]): (&[T; N], [T; 2]), tau: T) -> bool {
        match self.s.mode {
            Mode::SlipPos | Mode::SlipNeg => {
                let (sg, fv) = (self.s.mode.sigma::<T>(), self.model.fv);
                may_reach_zero(sg * x0[fv], sg * d0, sg * x1[fv], sg * d1, tau)
            }
            Mode::Stick => {
                let fs = self.model.f_static;
                may_reach_zero(fs - q0, -d0, fs - q1, -d1, tau) || may_reach_zero(fs + q0, d0, fs + q1, d1, tau)
            }
            Mode::Free => false,
        }
    }

    /// Base displacement (m) and velocity (m/s) at the start of a segment and at its end after `tau`.
    #[inline(always)]
    fn base_motion(&self, x0: &[T; N], x1: &[T; N], tau: T) -> [(T, T); 2] {
        if self.model.params.excitation == Excitation::External {
            return [(self.s.ub, self.s.vb), self.base_at(x0, (x1[HC], x1[HS]), tau)];
        }
        [
            self.base_at(x0, (x0[HC], x0[HS]), T::zero()),
            self.base_at(x0, (x1[HC], x1[HS]), tau),
        ]
    }

    /// Base displacement (m) and velocity (m/s) `t` (s) into a segment that starts at `x0`,
    /// where the pulse's harmonic states are (c, s): the pulse's from them; an external
    /// input's from its value and ramp at the start (x0's c and s) and the base at the start.
    #[inline(always)]
    fn base_at(&self, x0: &[T; N], (c, s): (T, T), t: T) -> (T, T) {
        match self.model.params.excitation {
            Excitation::VersedSine if self.s.pulse_active => {
                let (hu, w) = (self.model.half_u, self.model.omega);
                (hu * (T::one() - c), hu * w * s)
            }
            Excitation::VersedSine => (T::zero(), T::zero()),
            Excitation::External => {
                let (c, s, half) = (x0[HC], x0[HS], T::of(0.5));
                let (ub, vb) = (self.s.ub, self.s.vb);
                (
                    ub + t * (vb + t * (c * half + s * t / T::of(6.0))),
                    vb + t * (c + s * t * half),
                )
            }
        }
    }

    /// Which of |x1|, |x2| and |x1 − x2| could reach beyond its running peak inside the step?
    /// Only one whose velocity changes sign, and only if the larger end value plus a bulge
    /// of 0.25·τ·(|v0| + |v1|) reaches the peak. The Hermite cubic through the ends rises at
    /// most 4/27·τ·(|v0| + |v1|) above its larger end (its slope basis functions), 0.148; a
    /// motion of rates up to ω over τ ≤ 0.5/ω, at most tan(ωτ/4)/(2ωτ) ≤ 0.128 (the top
    /// frequency's extremum mid-step, the worst case found by search over sums of modes).
    #[inline(always)]
    fn peaks_in_reach(&self, x0: &[T; N], x1: &[T; N], tau: T, base: [(T, T); 2]) -> [bool; 3] {
        let [(u0, vb0), (u1, vb1)] = base;
        let beyond = |q0: T, d0: T, q1: T, d1: T, peak: T| {
            ((d0 < T::zero()) != (d1 < T::zero())) && bulge_reaches(q0, d0, q1, d1, tau, peak)
        };
        let p = &self.s.peak;
        let two = self.model.params.dofs() == 2;
        [
            beyond(x0[Z1] + u0, x0[V1] + vb0, x1[Z1] + u1, x1[V1] + vb1, p[0]),
            two && beyond(x0[Z2] + u0, x0[V2] + vb0, x1[Z2] + u1, x1[V2] + vb1, p[1]),
            two && beyond(x0[Z1] - x0[Z2], x0[V1] - x0[V2], x1[Z1] - x1[Z2], x1[V1] - x1[V2], p[2]),
        ]
    }

    /// Takes the segment's end state: friction work, external base motion, peaks.
    fn accept(&mut self, x0: &[T; N], x1: &[T; N], tau: T) {
        let base = self.base_motion(x0, x1, tau);
        self.accept_with_base(x1[self.model.fz] - x0[self.model.fz], x1, tau, base[1]);
    }

    /// [`Self::accept`] with the friction DOF's displacement increment `dz` (m) and the base
    /// displacement and velocity at the end already known.
    // Inlined into every run on the host; on the firmware, its frame would grow the
    // Taylor segment's.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline)]
    fn accept_with_base(&mut self, dz: T, x1: &[T; N], tau: T, (u, vb): (T, T)) {
        let m = &self.model;
        let sg = self.s.mode.sigma::<T>();
        if sg != T::zero() {
            // Slip direction is fixed within the segment, so the work is σF·Δz exactly.
            self.s.dissipated += m.f_kin * sg * dz;
        }
        if m.params.excitation == Excitation::External {
            (self.s.ub, self.s.vb) = (u, vb);
        }
        self.s.x = *x1;
        self.s.just_switched = false;
        self.raise_peaks_at_end(x1[Z1], x1[Z2], u);
        if self.s.mode == Mode::Stick {
            self.s.stuck_time += tau;
        }
    }

    /// Raises the running peaks of |x1|, |x2| and |x1 − x2| to their values at a step's end, where
    /// the masses' displacements are `z1`, `z2` and the base's `u` (m).
    #[inline(always)]
    fn raise_peaks_at_end(&mut self, z1: T, z2: T, u: T) {
        let p = &mut self.s.peak;
        p[0] = greater(p[0], (z1 + u).abs());
        if self.model.params.dofs() == 2 {
            p[1] = greater(p[1], (z2 + u).abs());
            p[2] = greater(p[2], (z1 - z2).abs());
        }
    }

    /// The step by the Taylor series of the exact flow: locates the first transition and the
    /// extrema of |x1|, |x2| inside it.
    // Out of line: its frame (19 state vectors, two polynomials) stays off the quiet path's stack.
    #[inline(never)]
    fn taylor_segment(&mut self, x: &[T; N], tau: T, watch: bool) -> (T, Option<Event<T>>) {
        let from = self.s.mode;
        let mut series = Series::EMPTY;
        self.model.expand(&mut series, from, x, tau);
        let event_at = if watch {
            self.first_transition(&series, tau)
        } else {
            None
        };
        let t_stop = event_at.unwrap_or(tau);
        let mut xn = series.state_at(t_stop);
        xn[ONE] = T::one();
        if !self.s.pulse_active && self.model.params.excitation == Excitation::VersedSine {
            xn[HC] = T::zero();
            xn[HS] = T::zero();
        }
        // The quiet step's screen (t_stop ≤ h): only a quantity that may pass its peak is searched.
        let base = self.base_motion(x, &xn, t_stop);
        let reach = self.peaks_in_reach(x, &xn, t_stop, base);
        if reach != [false; 3] {
            self.s.peak = self.peaks_through(&series, t_stop, reach);
        }
        self.accept_with_base(xn[self.model.fz] - x[self.model.fz], &xn, t_stop, base[1]);
        match event_at {
            None => (tau, None),
            Some(_) => {
                let to = match from {
                    Mode::SlipPos | Mode::SlipNeg => {
                        let fv = self.model.fv;
                        self.s.x[fv] = T::zero();
                        self.mode_at_rest()
                    }
                    _ => {
                        // Stick broke: slide the way the needed force points.
                        let f = dot(&self.model.r_stick, &Vector::from(self.s.x));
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
    fn first_transition(&self, series: &Series<T>, tau: T) -> Option<T> {
        let m = &self.model;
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
                let r = &m.r_stick.data.0[0];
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

    /// The running peaks raised by the extrema of |x1|, |x2| (with the base) and |x1 − x2|
    /// (those `which` selects) within [0, t_stop] of the series' segment.
    #[inline(never)]
    fn peaks_through(&self, series: &Series<T>, t_stop: T, which: [bool; 3]) -> [T; 3] {
        let m = &self.model;
        let (u, n) = (&series.u, series.n);
        let pulse = m.params.excitation == Excitation::VersedSine;
        let (ub, vb, c0, s0) = (self.s.ub, self.s.vb, u[0][HC], u[0][HS]);
        let base = |k: usize| match (pulse, k) {
            (true, _) if self.s.pulse_active => m.half_u * (u[k][ONE] - u[k][HC]),
            (true, _) => T::zero(),
            (false, 0) => ub,
            (false, 1) => vb,
            (false, 2) => c0 * T::of(0.5),
            (false, 3) => s0 / T::of(6.0),
            (false, _) => T::zero(),
        };
        self.raise_peaks(n, t_stop, which, |i, k| match i {
            0 => u[k][Z1] + base(k),
            1 => u[k][Z2] + base(k),
            _ => u[k][Z1] - u[k][Z2],
        })
    }

    /// [`Self::peaks_through`] a whole quiet step from `x0`, by the model's peak rows: the
    /// quantities' terms without the state's series.
    #[cfg(not(target_os = "none"))]
    #[inline(never)]
    fn peaks_over_step(&self, x0: &[T; N], which: [bool; 3]) -> [T; 3] {
        let m = &self.model;
        let family = (self.s.mode == Mode::Stick) as usize;
        let (rows, n) = (&m.peak_rows[family], m.peak_terms[family]);
        let mut x = *x0;
        x[ONE] = self.s.mode.sigma::<T>() * m.f_kin;
        let (u0, vb) = (self.base().0, self.s.vb);
        let external = m.params.excitation == Excitation::External;
        // The selected quantities' terms, from the rows a column per state (fixed lengths,
        // held in registers), then the searches.
        let mut terms = [[T::zero(); crate::scalar::MAX_TAYLOR_TERMS + 1]; 3];
        for (i, terms) in terms.iter_mut().enumerate().filter(|&(i, _)| which[i]) {
            terms[0] = match i {
                0 => x0[Z1] + u0,
                1 => x0[Z2] + u0,
                _ => x0[Z1] - x0[Z2],
            };
            for (column, &xj) in rows[i].iter().zip(&x) {
                for (t, &r) in terms[1..].iter_mut().zip(column) {
                    *t += r * xj;
                }
            }
            if external && i < 2 {
                terms[1] += vb;
            }
        }
        self.raise_peaks(n, m.h, which, |i, k| terms[i][k])
    }

    /// [`Self::peaks_through`] a whole quiet step from `x0` by the state's series (the
    /// firmware, which has no peak rows).
    #[cfg(target_os = "none")]
    #[inline(never)]
    fn peaks_over_step(&self, x0: &[T; N], which: [bool; 3]) -> [T; 3] {
        let mut series = Series::EMPTY;
        self.model.expand(&mut series, self.s.mode, x0, self.model.h);
        self.peaks_through(&series, self.model.h, which)
    }

    /// The running peaks raised by the extrema within [0, t_stop] of the quantities `which`
    /// selects (of |x1|, |x2|, |x1 − x2|), whose k-th Taylor terms are `term(quantity, k)`,
    /// k = 0..=n.
    #[inline(always)]
    fn raise_peaks(&self, n: usize, t_stop: T, which: [bool; 3], term: impl Fn(usize, usize) -> T) -> [T; 3] {
        let mut peaks = self.s.peak;
        // Two polynomial buffers serve all three quantities (the firmware's stack).
        let (mut p, mut d) = (Poly::zero(n), Poly::zero(n));
        let quantities = if self.model.params.dofs() == 2 { 3 } else { 1 };
        for (i, (peak, _)) in peaks
            .iter_mut()
            .zip(which)
            .enumerate()
            .take(quantities)
            .filter(|(_, (_, w))| *w)
        {
            for (k, c) in p.c.iter_mut().enumerate().take(n + 1) {
                *c = term(i, k);
            }
            raise_peak(&p, &mut d, t_stop, peak);
        }
        peaks
    }

    /// Enters mode `to` at time `time` (s) and counts the transition.
    fn switch(&mut self, from: Mode, to: Mode, time: T) -> Event<T> {
        self.s.mode = to;
        self.s.events = self.s.events.saturating_add(1);
        self.s.window_events = self.s.window_events.saturating_add(1);
        self.s.just_switched = true;
        Event { time, from, to }
    }

    /// The mode of a friction mass at rest relative to the base: stick if the needed force is
    /// within Fs (and not about to exceed it), else slide the way it points.
    fn mode_at_rest(&self) -> Mode {
        let x = Vector::from(self.s.x);
        let f = dot(&self.model.r_stick, &x);
        let fd = dot(&self.model.r_stick_dot, &x);
        let fs = self.model.f_static;
        let at_limit = f.abs() >= fs * (T::one() - T::EPS * T::of(64.0));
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
    fn reconsider_stick(&mut self) -> Option<Event<T>> {
        if self.s.mode != Mode::Stick {
            return None;
        }
        let to = self.mode_at_rest();
        (to != Mode::Stick).then(|| self.switch(Mode::Stick, to, self.s.t))
    }

    fn end_pulse(&mut self) -> Option<Event<T>> {
        self.s.pulse_active = false;
        self.s.x[HC] = T::zero();
        self.s.x[HS] = T::zero();
        self.reconsider_stick()
    }

    /// Smoothed friction laws: classical RK4 with sub-steps short enough for their stiffness.
    // Out of line: its stages stay off the stack of the exact law's segments.
    #[inline(never)]
    fn rk4(&mut self, tau: T) {
        let m = &self.model;
        let stiff = crate::model::smoothed_stiffness(&m.params);
        let n = libm::ceil(tau.as_f64() * stiff).clamp(1.0, MAX_RK4_SUBSTEPS);
        let hs = tau / T::of(n);
        let (fv, fm, fk) = (m.fv, m.fm, m.f_kin);
        let a_s = T::of(m.params.smoothing);
        let law = m.params.friction_law;
        let friction = move |v: T| -> T {
            let arg = a_s * v;
            fk * match law {
                FrictionLaw::Tanh => arg.tanh(),
                _ => arg.erf(),
            }
        };
        let a = m.a_free;
        // Derivative of the state and of the friction work.
        let f = |x: &Vector<T>| -> (Vector<T>, T) {
            let fr = friction(x[fv]);
            let mut d = a * x;
            d[fv] -= fr / fm;
            (d, fr * x[fv])
        };
        let two = T::of(2.0);
        let sixth = T::one() / T::of(6.0);
        for _ in 0..(n as u32) {
            let x0 = Vector::from(self.s.x);
            let (k1, w1) = f(&x0);
            let (k2, w2) = f(&(x0 + k1 * (hs / two)));
            let (k3, w3) = f(&(x0 + k2 * (hs / two)));
            let (k4, w4) = f(&(x0 + k3 * hs));
            let mut x1 = x0 + (k1 + k2 * two + k3 * two + k4) * (hs * sixth);
            x1[ONE] = T::one();
            self.s.dissipated += (w1 + w2 * two + w3 * two + w4) * (hs * sixth);
            self.accept(&x0.into(), &x1.into(), hs);
        }
    }

    /// Base displacement (m), velocity (m/s) and acceleration (m/s²) now.
    #[inline]
    fn base(&self) -> (T, T, T) {
        let (m, x) = (&self.model, &self.s.x);
        match m.params.excitation {
            Excitation::VersedSine if self.s.pulse_active => {
                (m.half_u * (T::one() - x[HC]), m.half_u * m.omega * x[HS], m.amp * x[HC])
            }
            Excitation::VersedSine => (T::zero(), T::zero(), T::zero()),
            Excitation::External => (self.s.ub, self.s.vb, x[HC]),
        }
    }

    /// Friction force on the friction mass now, N.
    #[inline]
    fn friction_force(&self) -> T {
        let (m, x) = (&self.model, &self.s.x);
        match self.s.mode {
            Mode::SlipPos => -m.f_kin,
            Mode::SlipNeg => m.f_kin,
            Mode::Stick => -dot(&m.r_stick, &Vector::from(*x)),
            Mode::Free if m.params.friction_law != FrictionLaw::Coulomb => {
                let arg = T::of(m.params.smoothing) * x[m.fv];
                -m.f_kin
                    * if m.params.friction_law == FrictionLaw::Tanh {
                        arg.tanh()
                    } else {
                        arg.erf()
                    }
            }
            Mode::Free => T::zero(),
        }
    }

    /// Absolute acceleration (m/s²) of the DOF whose velocity is state `v`, given the base
    /// acceleration `ab` and the friction force.
    #[inline]
    fn acceleration(&self, v: usize, ab: T, friction: T) -> T {
        let m = &self.model;
        let a = m.rate(self.s.mode, v, &Vector::from(self.s.x)) + ab;
        // The mode matrix holds no friction for the smoothed laws: add it.
        if m.params.friction_law != FrictionLaw::Coulomb && v == m.fv {
            a + friction / m.fm
        } else {
            a
        }
    }

    /// Absolute acceleration of mass 1 now, m/s²: `outputs().a1` (bit for bit) without the
    /// other outputs (a sweep needs it after every step).
    #[inline]
    pub fn a1(&self) -> T {
        let m = &self.model;
        if m.params.friction_law == FrictionLaw::Coulomb {
            // One row per mode: 7 multiply–adds in two chains.
            let (row, x) = (&m.a1_rows[self.s.mode as usize], &self.s.x);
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
        let m = &self.model;
        let x = &self.s.x;
        let ((xb, vb, ab), friction) = (self.base(), self.friction_force());
        let two = m.params.dofs() == 2;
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
        }
    }
}
