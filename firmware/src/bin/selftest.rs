//! On-target unit tests of the core and the link, run under QEMU with semihosting: one line per
//! test, a closing `N passed, N failed`, and the exit status of the result
//! (`cargo run --release --features m4f --bin isolator-selftest`).
#![no_std]
#![no_main]

use core::mem::MaybeUninit;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use isolator_core::{Excitation, ParamError, Params, Real, Simulator};
use isolator_firmware::app::App;
use isolator_firmware::board::Serial;
use isolator_firmware::clock::Clock;
use isolator_firmware::{Scalar, BUILD};
use isolator_link::{
    decode_body, encode_frame, frame_bytes, Decoder, ErrorCode, FrameError, Request, RequestKind, Response, RunSpec,
    MAX_FRAME, MAX_PAYLOAD, MAX_WIRE, RESPONSE_VARIANTS,
};

type R = Result<(), &'static str>;
/// A named test, and one that uses the SysTick clock.
type Test = (&'static str, fn() -> R);
type ClockTest = (&'static str, fn(&mut Clock) -> R);

/// Ends the QEMU run with the tests' status (semihosting SYS_EXIT).
fn exit(ok: bool) -> ! {
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    // Only reached without a semihosting host.
    loop {
        cortex_m::asm::wfi();
    }
}

fn check(ok: bool, what: &'static str) -> R {
    if ok {
        Ok(())
    } else {
        Err(what)
    }
}

/// Relative tolerance of this build's stepper on the paper's cases.
fn tol() -> f64 {
    if Scalar::EPS.as_f64() > 1e-10 {
        1e-4
    } else {
        1e-9
    }
}

fn pulse_sim(sets: &[(&str, f64)], steps: u32) -> Result<Simulator<Scalar>, &'static str> {
    let mut p = Params::default();
    for &(n, v) in sets {
        p.set(n, v).map_err(|_| "parameter refused")?;
    }
    let tp = p.effective_pulse_duration();
    let mut sim = Simulator::<Scalar>::new(&p, tp / steps as f64).map_err(|_| "simulator refused")?;
    for _ in 0..steps {
        sim.step().map_err(|_| "step refused")?;
    }
    Ok(sim)
}

/// SDOF without friction: x1 = 5(1 − cos t) − 2.5 t sin t, peak |x1|/U = 1.705143119 (t = 4.4934).
fn sdof_free_matches_analytic() -> R {
    let sim = pulse_sim(&[("configuration", 1.0), ("F", 0.0)], 200)?;
    let o = sim.outputs();
    let t = sim.time().as_f64();
    let exact = 5.0 * (1.0 - libm::cos(t)) - 2.5 * t * libm::sin(t);
    check(
        (o.x1.as_f64() - exact).abs() < tol() * 10.0,
        "x1(Tp) differs from the analytic solution",
    )?;
    check(
        (o.peak_x1.as_f64() / 10.0 - 1.705_143_119_240_731).abs() < tol(),
        "peak differs from 1.705143119",
    )
}

/// The paper's SDOF case F = 4: peak/U = 0.9935910432 with 5 transitions.
fn sdof_f4_peak_and_events() -> R {
    let sim = pulse_sim(&[("configuration", 1.0), ("F", 4.0)], 200)?;
    let o = sim.outputs();
    check(
        (o.peak_x1.as_f64() / 10.0 - 0.993_591_043_2).abs() < tol(),
        "peak/U != 0.9935910432",
    )?;
    check(o.events == 5, "events != 5")
}

/// Event counts do not depend on the step.
fn events_independent_of_step() -> R {
    let a = pulse_sim(&[("configuration", 1.0), ("F", 4.0)], 100)?.outputs().events;
    let b = pulse_sim(&[("configuration", 1.0), ("F", 4.0)], 700)?.outputs().events;
    check(a == 5 && b == 5, "event count changes with the step")
}

/// F = 5: the peak inertial load only touches Fs; the mass never slips (peak = U).
fn sdof_f5_stays_stuck() -> R {
    let o = pulse_sim(&[("configuration", 1.0), ("F", 5.0)], 200)?.outputs();
    check(o.events == 0 && o.stuck, "mass broke loose")?;
    check((o.peak_x1.as_f64() / 10.0 - 1.0).abs() < tol(), "peak != U")
}

/// The headline two-DOF case k2 = 2.5, F = 3.1: peaks 1.3109374925 and 1.2195967989, 7 events.
fn tdof_headline() -> R {
    let o = pulse_sim(&[("k2", 2.5), ("F", 3.1)], 200)?.outputs();
    check((o.peak_x1.as_f64() / 10.0 - 1.310_937_492_5).abs() < tol(), "peak_x1/U")?;
    check((o.peak_x2.as_f64() / 10.0 - 1.219_596_798_9).abs() < tol(), "peak_x2/U")?;
    check(o.events == 7, "events != 7")
}

/// A constant base acceleration a from rest: slides for π/ω, stops at z = −2(m a − F)/k, sticks.
fn constant_acceleration_step() -> R {
    let mut p = Params::default();
    for (n, v) in [("configuration", 1.0), ("F", 1.0), ("excitation", 0.0)] {
        p.set(n, v).map_err(|_| "parameter refused")?;
    }
    let a = Scalar::of(2.5);
    let h = 0.01;
    let mut sim = Simulator::<Scalar>::new(&p, h).map_err(|_| "simulator refused")?;
    sim.set_base_acceleration(a).map_err(|_| "input refused")?;
    for _ in 0..500 {
        sim.advance(Scalar::of(h), a, a).map_err(|_| "step refused")?;
    }
    let o = sim.outputs();
    let z = (o.x1 - o.x_base).as_f64();
    check((z + 3.0).abs() < tol() * 10.0, "rest position != -2(ma - F)/k")?;
    check(o.stuck && o.events == 2, "not stuck after one slide")?;
    // Work done by friction: F times the slide.
    check(
        (o.dissipated_energy.as_f64() - 3.0).abs() < tol() * 10.0,
        "dissipated energy != F·3",
    )
}

/// reset() gives the same run again.
fn reset_reproduces() -> R {
    let mut sim = pulse_sim(&[("k2", 2.5), ("F", 3.1)], 50)?;
    let first = sim.outputs();
    sim.reset();
    for _ in 0..50 {
        sim.step().map_err(|_| "step refused")?;
    }
    check(sim.outputs() == first, "second run differs")
}

/// Parameter errors name the parameter.
fn parameter_errors_name_the_parameter() -> R {
    let mut p = Params::default();
    check(p.set("m1", -1.0).err().and_then(|e| e.name()) == Some("m1"), "m1")?;
    check(
        p.set("static_friction_ratio", 0.5).err().and_then(|e| e.name()) == Some("static_friction_ratio"),
        "static_friction_ratio",
    )?;
    check(p.set("nope", 1.0) == Err(ParamError::UnknownName), "unknown name")?;
    check(p == Params::default(), "a refused value changed the parameters")?;
    check(Simulator::<Scalar>::new(&p, f64::NAN).is_err(), "NaN step accepted")
}

/// CRC-32 check value and a frame round trip through COBS.
fn link_frames_round_trip() -> R {
    check(
        isolator_link::crc::crc32(b"123456789") == 0xCBF4_3926,
        "CRC-32 check value",
    )?;
    let mut raw = [0u8; MAX_PAYLOAD];
    let mut wire = [0u8; MAX_WIRE];
    let spec = RunSpec {
        steps: 7,
        h: 0.25,
        last_step: 0.0,
        every: 2,
        realtime: false,
        a0: -1.5,
    };
    let n = encode_frame(&Request::Run(spec), &mut raw, &mut wire).ok_or("encode")?;
    let mut d = Decoder::new();
    let mut got = None;
    for &b in &wire[..n] {
        if let Some(r) = d.push(b) {
            got = Some(decode_body::<Request>(
                r.map_err(|_| "frame")?,
                isolator_link::REQUEST_VARIANTS,
            ));
        }
    }
    check(got == Some(Ok(Request::Run(spec))), "round trip")?;
    let n = frame_bytes(7, &[0], &mut raw, &mut wire).ok_or("frame_bytes")?;
    let mut last = None;
    for &b in &wire[..n] {
        if let Some(r) = d.push(b) {
            last = Some(r.map(|_| ()));
        }
    }
    check(last == Some(Err(FrameError::WrongVersion(7))), "wrong version not seen")?;
    for _ in 0..MAX_FRAME + 3 {
        d.push(0x55);
    }
    check(
        d.push(0).map(|r| r.map(|_| ())) == Some(Err(FrameError::Overlong)),
        "over-long",
    )
}

/// An in-memory UART: bytes to the device and the frames it sent back.
struct Loopback {
    rx: heapless::Deque<u8, 1024>,
    dec: Decoder,
    out: heapless::Vec<Response, 8>,
}

impl Serial for Loopback {
    fn read(&mut self) -> Option<u8> {
        self.rx.pop_front()
    }
    fn write(&mut self, b: u8) {
        if let Some(Ok(body)) = self.dec.push(b) {
            if let Ok(m) = decode_body::<Response>(body, RESPONSE_VARIANTS) {
                let _ = self.out.push(m);
            }
        }
    }
}

static mut APP: MaybeUninit<App> = MaybeUninit::uninit();
static mut LOOP: Loopback = Loopback {
    rx: heapless::Deque::new(),
    dec: Decoder::new(),
    out: heapless::Vec::new(),
};

/// The device answers garbage with Errors and still serves Hello and a Run.
fn app_answers_bad_frames(clock: &mut Clock) -> R {
    // SAFETY: the only references to these statics, taken once in this test.
    let app = App::init_in(unsafe { &mut *core::ptr::addr_of_mut!(APP) });
    let lb = unsafe { &mut *core::ptr::addr_of_mut!(LOOP) };
    let mut feed = |app: &mut App, lb: &mut Loopback, bytes: &[u8]| {
        lb.out.clear();
        for &b in bytes {
            let _ = lb.rx.push_back(b);
        }
        while let Some(b) = lb.rx.pop_front() {
            app.on_byte(b, lb, clock);
        }
        while app.running() {
            app.poll(lb, clock);
        }
    };
    feed(app, lb, &[0, 1, 2, 3, 0]);
    check(
        matches!(lb.out.first(), Some(Response::Error(e)) if e.code == ErrorCode::Truncated || e.code == ErrorCode::Malformed),
        "garbage not answered",
    )?;
    let mut raw = [0u8; MAX_PAYLOAD];
    let mut wire = [0u8; MAX_WIRE];
    let n = encode_frame(&Request::Hello, &mut raw, &mut wire).ok_or("encode")?;
    feed(app, lb, &wire[..n]);
    check(
        matches!(lb.out.first(), Some(Response::Hello(h)) if h.build.as_str() == BUILD),
        "no Hello",
    )?;
    let spec = RunSpec {
        steps: 3,
        h: 0.01,
        last_step: 0.0,
        every: 10,
        realtime: false,
        a0: 0.0,
    };
    let n = encode_frame(&Request::Run(spec), &mut raw, &mut wire).ok_or("encode")?;
    feed(app, lb, &wire[..n]);
    let kinds: heapless::Vec<u8, 8> = lb
        .out
        .iter()
        .map(|m| match m {
            Response::Ack(a) if a.request == RequestKind::Run => 1,
            Response::Sample(_) => 2,
            Response::Done(d) if d.steps == 3 => 3,
            _ => 0,
        })
        .collect();
    check(
        kinds.as_slice() == [1, 2, 2, 3],
        "Run did not answer Ack, Sample(0), Sample(3), Done",
    )
}

/// Instructions per step of the headline two-DOF case (printed; asserted by the host tests).
fn bench(clock: &mut Clock) -> R {
    let mut p = Params::default();
    p.set("excitation", 1.0).map_err(|_| "p")?;
    let tp = p.effective_pulse_duration();
    let mut sim = Simulator::<Scalar>::new(&p, tp / 1000.0).map_err(|_| "sim")?;
    let (mut sum, mut n, mut min) = (0u64, 0u32, u64::MAX);
    for _ in 0..1000 {
        let e0 = sim.outputs().events;
        let t0 = clock.now();
        let stepped = isolator_firmware_stepper::step(&mut sim);
        let dt = clock.now() - t0;
        stepped.map_err(|_| "step refused")?;
        if sim.outputs().events == e0 {
            sum += dt;
            n += 1;
            min = min.min(dt);
        }
    }
    let per = 1_000_000_000 / isolator_firmware::board::active::CLOCK_HZ as u64;
    hprintln!(
        "bench: event-free two-DOF step: mean {} min {} instructions ({} steps)",
        sum * per / n.max(1) as u64,
        min * per,
        n
    );
    check(p.excitation == Excitation::VersedSine, "excitation")
}

#[entry]
fn main() -> ! {
    let Some(core) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    let mut clock = Clock::new(core.SYST);
    let tests: &[Test] = &[
        ("sdof_free_matches_analytic", sdof_free_matches_analytic),
        ("sdof_f4_peak_and_events", sdof_f4_peak_and_events),
        ("events_independent_of_step", events_independent_of_step),
        ("sdof_f5_stays_stuck", sdof_f5_stays_stuck),
        ("tdof_headline", tdof_headline),
        ("constant_acceleration_step", constant_acceleration_step),
        ("reset_reproduces", reset_reproduces),
        (
            "parameter_errors_name_the_parameter",
            parameter_errors_name_the_parameter,
        ),
        ("link_frames_round_trip", link_frames_round_trip),
    ];
    let with_clock: &[ClockTest] = &[
        ("app_answers_bad_frames", app_answers_bad_frames),
        ("bench_instructions_per_step", bench),
    ];
    hprintln!(
        "running {} on-target tests ({} build, {})",
        tests.len() + with_clock.len(),
        BUILD,
        Scalar::NAME
    );
    let (mut passed, mut failed) = (0u32, 0u32);
    let mut report = |name: &str, r: R| match r {
        Ok(()) => {
            passed += 1;
            hprintln!("test {} ... ok", name);
        }
        Err(why) => {
            failed += 1;
            hprintln!("test {} ... FAILED: {}", name, why);
        }
    };
    for (name, f) in tests {
        report(name, f());
    }
    for (name, f) in with_clock {
        report(name, f(&mut clock));
    }
    hprintln!("{} passed, {} failed", passed, failed);
    exit(failed == 0)
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    hprintln!("panic: {}", info);
    hprintln!("0 passed, 1 failed");
    exit(false)
}
