//! The device: frames in, requests carried out, responses out; runs stepped as fast as
//! possible or on timer ticks. Every bad frame or request is answered with an Error and the
//! next frame is served.

use crate::board::{active as board, Serial};
use crate::timer::{Timer, MAX_RELOAD};
use crate::{stack, Scalar, BUILD};
use core::mem::MaybeUninit;
use core::ptr::addr_of_mut;
use heapless::Deque;
use isolator_core::{Excitation, ParamError, Params, Real, Simulator};
use isolator_link::{
    caps, decode_body, encode_frame, label, Ack, DecodeError, DoneInfo, ErrorCode, ErrorInfo, FrameError, HelloInfo,
    Param, Request, RequestKind, Response, RunSpec, SampleMsg, MAX_BATCH, MAX_PAYLOAD, MAX_WIRE, PROTOCOL_VERSION,
    REQUEST_VARIANTS,
};

/// Samples the device holds queued: two full batches, so a host may keep two in flight.
pub const QUEUE: usize = 2 * MAX_BATCH;

/// Per-step timing of a run, in timer counts.
#[derive(Clone, Copy)]
struct Stats {
    sum: u64,
    sum_free: u64,
    n_free: u32,
    max: u32,
    min: u32,
    overruns: u32,
    underruns: u32,
}

impl Stats {
    const ZERO: Stats = Stats {
        sum: 0,
        sum_free: 0,
        n_free: 0,
        max: 0,
        min: u32::MAX,
        overruns: 0,
        underruns: 0,
    };
}

/// A run in progress.
#[derive(Clone, Copy)]
struct Run {
    spec: RunSpec,
    h: Scalar,
    last: Scalar,
    done: u32,
    external: bool,
    a_prev: Scalar,
    events0: u32,
    overflows0: u32,
    /// The stack has been repainted after the set-up.
    repainted: bool,
    /// Steps left before the next Sample.
    until_sample: u32,
    /// Real time: step `done` falls due when SysTick has counted `done + 1` periods; set once
    /// its missing input has been counted as an underrun.
    waiting_counted: bool,
    stats: Stats,
}

/// Everything the device holds. Large (the simulator, frame buffers): lives in a static.
pub struct App {
    decoder: isolator_link::Decoder,
    raw: [u8; MAX_PAYLOAD],
    wire: [u8; MAX_WIRE],
    params: Params,
    /// Built in place (blank) with the App and configured in place by a Run: the simulator is
    /// larger than the stack budget, so it is never built on the stack and moved.
    sim: Simulator<Scalar>,
    /// The step `sim` is configured for with `params`; `None` while it is blank or its
    /// parameters are stale (a Configure since), when it must not be used.
    sim_h: Option<f64>,
    run: Option<Run>,
    queue: Deque<Scalar, QUEUE>,
    /// Step counts at which a Step batch has been fully stepped (then it is acknowledged).
    batch_ends: Deque<u32, 4>,
    /// Samples received in the current run.
    received: u32,
}

/// Which [`ParamError`] it is, as the Error's `detail`.
fn param_error_kind(e: &ParamError) -> u32 {
    match e {
        ParamError::UnknownName => 0,
        ParamError::NotFinite { .. } => 1,
        ParamError::MustBePositive { .. } => 2,
        ParamError::MustBeNonNegative { .. } => 3,
        ParamError::StaticBelowKinetic { .. } => 4,
        ParamError::NotAnOption { .. } => 5,
        ParamError::NoTimeScale => 6,
        ParamError::BadStep { .. } => 7,
        ParamError::TooStiff { .. } => 9,
        ParamError::TooMuchWork { .. } => 10,
        _ => 8,
    }
}

fn frame_error(e: FrameError) -> ErrorInfo {
    match e {
        FrameError::Overlong => ErrorInfo::new(ErrorCode::Overlong, 0),
        FrameError::Malformed => ErrorInfo::new(ErrorCode::Malformed, 0),
        FrameError::Truncated => ErrorInfo::new(ErrorCode::Truncated, 0),
        FrameError::BadCrc => ErrorInfo::new(ErrorCode::BadCrc, 0),
        FrameError::WrongVersion(v) => ErrorInfo::new(ErrorCode::WrongVersion, v as u32),
    }
}

/// Nanoseconds per timer count (40 at 25 MHz: one count is 40 instructions under icount).
const NS_PER_COUNT: u32 = 1_000_000_000 / board::CLOCK_HZ;
const _: () = assert!(1_000_000_000 % board::CLOCK_HZ == 0);

/// Timer counts as nanoseconds (instructions under QEMU `-icount shift=0`).
fn counts_to_ns(counts: u32) -> u32 {
    counts.saturating_mul(NS_PER_COUNT)
}

/// Mean of `sum` counts over `n` steps, in nanoseconds (in f64: no 64-bit division routine
/// in the firmware).
fn mean_ns(sum: u64, n: u32) -> u32 {
    let mean = sum as f64 * NS_PER_COUNT as f64 / n.max(1) as f64;
    if mean < u32::MAX as f64 {
        mean as u32
    } else {
        u32::MAX
    }
}

impl App {
    /// Builds an idle device in place in `slot` (the device is too large to be built on the
    /// stack and moved), with the table's default parameters. Out of line: whatever the
    /// compiler keeps on the stack to build it is not part of the caller's (the main loop's)
    /// frame, which stays on the stack for good.
    #[inline(never)]
    pub fn init_in(slot: &mut MaybeUninit<App>) -> &mut App {
        let p = slot.as_mut_ptr();
        // SAFETY: every field is written once through a raw pointer into `slot` before the
        // reference to the whole is made.
        unsafe {
            addr_of_mut!((*p).decoder).write(isolator_link::Decoder::new());
            addr_of_mut!((*p).raw).write_bytes(0, 1);
            addr_of_mut!((*p).wire).write_bytes(0, 1);
            addr_of_mut!((*p).params).write(Params::default());
            addr_of_mut!((*p).sim).write(Simulator::BLANK);
            addr_of_mut!((*p).sim_h).write(None);
            addr_of_mut!((*p).run).write(None);
            addr_of_mut!((*p).queue).write(Deque::new());
            addr_of_mut!((*p).batch_ends).write(Deque::new());
            addr_of_mut!((*p).received).write(0);
            &mut *p
        }
    }

    /// Back to the state after reset: default parameters, no configured simulator, no run.
    pub fn init(&mut self) {
        self.decoder.clear();
        self.params = Params::default();
        self.sim_h = None;
        self.end_run();
    }

    fn end_run(&mut self) {
        self.run = None;
        self.queue.clear();
        self.batch_ends.clear();
        self.received = 0;
    }

    /// The simulator, if it is configured for the current parameters.
    fn sim(&self) -> Option<&Simulator<Scalar>> {
        self.sim_h.map(|_| &self.sim)
    }

    /// Is a run in progress?
    pub fn running(&self) -> bool {
        self.run.is_some()
    }

    fn send<S: Serial>(&mut self, serial: &mut S, msg: &Response) {
        if let Some(n) = encode_frame(msg, &mut self.raw, &mut self.wire) {
            serial.write_all(self.wire.get(..n).unwrap_or(&[]));
        }
    }

    fn error<S: Serial>(&mut self, serial: &mut S, e: ErrorInfo) {
        self.send(serial, &Response::Error(e));
    }

    fn ack<S: Serial>(&mut self, serial: &mut S, request: RequestKind, count: u32) {
        self.send(serial, &Response::Ack(Ack { request, count }));
    }

    /// Feeds one received byte; a completed frame is carried out. Out of line: the decoded
    /// request's frame is then not part of the stepping path's stack. A Run is started here,
    /// after [`App::serve`] has returned: the set-up's deep frames (matrix exponentials) then
    /// do not sit on top of the decoded request's.
    #[inline(never)]
    pub fn on_byte<S: Serial, C: Timer>(&mut self, byte: u8, serial: &mut S, clock: &mut C) {
        if let Some(spec) = self.serve(byte, serial, clock) {
            self.start(&spec, serial, clock);
        }
    }

    /// Decodes a completed frame and carries it out, except a Run, whose spec it returns.
    #[inline(never)]
    fn serve<S: Serial, C: Timer>(&mut self, byte: u8, serial: &mut S, clock: &mut C) -> Option<RunSpec> {
        let req = match self.decoder.push(byte) {
            None => return None,
            Some(Err(e)) => Err(frame_error(e)),
            Some(Ok(body)) => decode_body::<Request>(body, REQUEST_VARIANTS).map_err(|e| match e {
                DecodeError::UnknownMessage(i) => ErrorInfo::new(ErrorCode::UnknownMessage, i),
                DecodeError::Malformed => ErrorInfo::new(ErrorCode::Malformed, 0),
            }),
        };
        match req {
            Err(e) => {
                self.error(serial, e);
                None
            }
            Ok(req) => self.handle(&req, serial, clock),
        }
    }

    /// Carries out a request; a Run is left to the caller (see [`App::on_byte`]).
    fn handle<S: Serial, C: Timer>(&mut self, req: &Request, serial: &mut S, clock: &mut C) -> Option<RunSpec> {
        match req {
            Request::Hello => {
                let hello = HelloInfo {
                    protocol: PROTOCOL_VERSION,
                    build: label(BUILD),
                    board: label(board::NAME),
                    scalar: label(Scalar::NAME),
                    capabilities: caps::PULSE | caps::EXTERNAL | caps::REALTIME | caps::STEP_TIMING | caps::STACK_PAINT,
                    max_batch: MAX_BATCH as u16,
                    queue: QUEUE as u16,
                    clock_hz: board::CLOCK_HZ,
                };
                self.send(serial, &Response::Hello(hello));
            }
            Request::Configure(list) => self.configure(list, serial, clock),
            Request::Reset => {
                self.stop(clock);
                if self.sim_h.is_some() {
                    self.sim.reset();
                }
                self.ack(serial, RequestKind::Reset, 0);
            }
            Request::Run(spec) => return Some(*spec),
            Request::Step(batch) => self.enqueue(batch, serial),
        }
        None
    }

    fn stop<C: Timer>(&mut self, clock: &mut C) {
        if self.run.is_some_and(|r| r.spec.realtime) {
            clock.start(MAX_RELOAD);
        }
        self.end_run();
    }

    // Set-up (parameters, matrix exponentials) stays out of line, so that its large frames are
    // on the stack only while it runs, not while frames are served during a run.
    #[inline(never)]
    fn configure<S: Serial, C: Timer>(&mut self, list: &[Param], serial: &mut S, clock: &mut C) {
        let mut p = self.params;
        for prm in list {
            if let Err(e) = p.set(&prm.name, prm.value) {
                let info = match e {
                    ParamError::UnknownName => ErrorInfo::naming(ErrorCode::UnknownParameter, &prm.name, 0),
                    e => ErrorInfo::naming(
                        ErrorCode::InvalidParameter,
                        e.name().unwrap_or(&prm.name),
                        param_error_kind(&e),
                    ),
                };
                return self.error(serial, info);
            }
        }
        if let Err(e) = p.validate() {
            let info = ErrorInfo::naming(
                ErrorCode::InvalidParameter,
                e.name().unwrap_or(""),
                param_error_kind(&e),
            );
            return self.error(serial, info);
        }
        self.stop(clock);
        self.params = p;
        self.sim_h = None;
        self.ack(serial, RequestKind::Configure, list.len() as u32);
    }

    #[inline(never)]
    fn start<S: Serial, C: Timer>(&mut self, spec: &RunSpec, serial: &mut S, clock: &mut C) {
        if self.run.is_some() {
            return self.error(serial, ErrorInfo::new(ErrorCode::Busy, 0));
        }
        let bad = |name: &str| ErrorInfo::naming(ErrorCode::BadRun, name, 0);
        if !(spec.h.is_finite() && spec.h > 0.0) {
            return self.error(serial, bad("h"));
        }
        if !(spec.last_step.is_finite() && spec.last_step >= 0.0 && spec.last_step <= spec.h) {
            return self.error(serial, bad("last_step"));
        }
        if spec.every == 0 {
            return self.error(serial, bad("every"));
        }
        if !spec.a0.is_finite() {
            return self.error(serial, bad("a0"));
        }
        let period = spec.h * board::CLOCK_HZ as f64;
        if spec.realtime && !(period >= 2.0 && period <= MAX_RELOAD as f64 + 1.0) {
            return self.error(
                serial,
                ErrorInfo::naming(ErrorCode::BadRun, "h", period.min(4e9) as u32),
            );
        }
        if self.sim_h != Some(spec.h) {
            // In place (the simulator is larger than the stack budget). On error it is
            // unchanged, so whatever `sim_h` said still holds.
            let limit = crate::THIS.work_limit();
            if let Err(e) = self.sim.configure_within(&self.params, spec.h, limit) {
                let info = match e.name() {
                    Some(name) => ErrorInfo::naming(ErrorCode::InvalidParameter, name, param_error_kind(&e)),
                    None => ErrorInfo::naming(ErrorCode::BadRun, "h", param_error_kind(&e)),
                };
                return self.error(serial, info);
            }
            self.sim_h = Some(spec.h);
        }
        let external = self.params.excitation == Excitation::External;
        let sim = &mut self.sim;
        sim.reset();
        let a0 = Scalar::of(spec.a0);
        if external && sim.set_base_acceleration(a0).is_err() {
            return self.error(serial, bad("a0"));
        }
        let state = sim.state();
        let h = Scalar::of(spec.h);
        self.end_run();
        self.run = Some(Run {
            spec: *spec,
            h,
            last: if spec.last_step > 0.0 {
                Scalar::of(spec.last_step)
            } else {
                h
            },
            done: 0,
            external,
            a_prev: a0,
            events0: state.events,
            overflows0: state.overflows,
            repainted: false,
            until_sample: spec.every,
            waiting_counted: false,
            stats: Stats::ZERO,
        });
        self.ack(serial, RequestKind::Run, spec.steps);
        self.sample(serial, 0);
        if spec.realtime {
            clock.start((period + 0.5) as u32 - 1);
        }
        if spec.steps == 0 {
            self.finish(serial, clock);
        }
    }

    fn enqueue<S: Serial>(&mut self, batch: &[f64], serial: &mut S) {
        let Some(run) = self.run.filter(|r| r.external) else {
            return self.error(serial, ErrorInfo::new(ErrorCode::NotRunning, 0));
        };
        let left = run.spec.steps.saturating_sub(self.received);
        if batch.len() as u32 > left {
            return self.error(serial, ErrorInfo::new(ErrorCode::TooManySamples, left));
        }
        let free = (self.queue.capacity() - self.queue.len()) as u32;
        if batch.len() as u32 > free || self.batch_ends.is_full() {
            return self.error(serial, ErrorInfo::new(ErrorCode::QueueFull, free));
        }
        if let Some(i) = batch.iter().position(|a| !a.is_finite()) {
            return self.error(serial, ErrorInfo::new(ErrorCode::BadSample, i as u32));
        }
        for &a in batch {
            // Cannot fail: the free space was checked above.
            let _ = self.queue.push_back(Scalar::of(a));
        }
        self.received += batch.len() as u32;
        let _ = self.batch_ends.push_back(self.received);
        self.ack_stepped_batches(serial, run.done);
    }

    fn ack_stepped_batches<S: Serial>(&mut self, serial: &mut S, done: u32) {
        while let Some(&end) = self.batch_ends.front() {
            if end > done {
                break;
            }
            self.batch_ends.pop_front();
            self.ack(serial, RequestKind::Step, done);
        }
    }

    #[inline(never)]
    fn sample<S: Serial>(&mut self, serial: &mut S, step: u32) {
        let Some(sim) = self.sim() else { return };
        let o = sim.outputs().to_array();
        let msg = SampleMsg {
            step,
            time: sim.time().as_f64(),
            outputs: core::array::from_fn(|i| o.get(i).map_or(f64::NAN, |v| v.as_f64())),
        };
        self.send(serial, &Response::Sample(msg));
    }

    #[inline(never)]
    fn finish<S: Serial, C: Timer>(&mut self, serial: &mut S, clock: &mut C) {
        let Some(run) = self.run else { return };
        let state = self.sim().map(|s| s.state());
        let st = run.stats;
        let done = DoneInfo {
            steps: run.done,
            events: state.map_or(0, |s| s.events.wrapping_sub(run.events0)),
            overruns: st.overruns,
            underruns: st.underruns,
            event_overflows: state.map_or(0, |s| s.overflows.wrapping_sub(run.overflows0)),
            instructions_per_step: mean_ns(st.sum, run.done),
            instructions_event_free: mean_ns(st.sum_free, st.n_free),
            instructions_max: counts_to_ns(st.max),
            instructions_min: if st.min == u32::MAX { 0 } else { counts_to_ns(st.min) },
            stack_peak: stack::peak_since_reset(),
            stack_peak_run: stack::peak(),
        };
        self.stop(clock);
        self.send(serial, &Response::Done(done));
    }

    /// Does the next step of a run if one is due (and its input is there). The run is updated
    /// where it is, not copied to the stack and back: this frame is under every step's.
    #[inline(never)]
    pub fn poll<S: Serial, C: Timer>(&mut self, serial: &mut S, clock: &mut C) {
        let Some(run) = self.run.as_mut() else { return };
        if run.done == 0 && !run.repainted {
            // From here the stack measures the run (set-up is done), from the shallow main loop.
            stack::repaint();
            run.repainted = true;
        }
        if run.done >= run.spec.steps {
            return self.finish(serial, clock);
        }
        if run.spec.realtime && clock.ticks() <= run.done {
            return;
        }
        let a_end = if run.external {
            match self.queue.pop_front() {
                Some(a) => a,
                None => {
                    if run.spec.realtime && !run.waiting_counted {
                        run.stats.underruns += 1;
                        run.waiting_counted = true;
                    }
                    return;
                }
            }
        } else {
            Scalar::of(0.0)
        };
        if self.sim_h.is_none() {
            self.end_run();
            return self.error(serial, ErrorInfo::new(ErrorCode::NotRunning, 0));
        }
        let sim = &mut self.sim;
        let dt = if run.done + 1 == run.spec.steps {
            run.last
        } else {
            run.h
        };
        let events_before = sim.state().events;
        let t0 = clock.now();
        let result = isolator_firmware_stepper::advance(sim, dt, run.a_prev, a_end);
        let t1 = clock.now();
        let events_after = sim.state().events;
        if result.is_err() {
            let step = run.done;
            self.end_run();
            return self.error(serial, ErrorInfo::new(ErrorCode::StepFailed, step));
        }
        let counts = t1.saturating_sub(t0).min(u32::MAX as u64) as u32;
        let st = &mut run.stats;
        st.sum += counts as u64;
        st.max = st.max.max(counts);
        st.min = st.min.min(counts);
        if events_after == events_before {
            st.sum_free += counts as u64;
            st.n_free += 1;
        }
        run.a_prev = a_end;
        run.done += 1;
        run.waiting_counted = false;
        if run.spec.realtime && clock.ticks() > run.done {
            st.overruns += 1;
        }
        run.until_sample = run.until_sample.saturating_sub(1);
        let sample_due = run.until_sample == 0 || run.done == run.spec.steps;
        if sample_due {
            run.until_sample = run.spec.every;
        }
        let (done, last, external) = (run.done, run.done == run.spec.steps, run.external);
        if sample_due {
            self.sample(serial, done);
        }
        if external {
            self.ack_stepped_batches(serial, done);
        }
        if last {
            self.finish(serial, clock);
        }
    }
}
