//! Link robustness against the real firmware under QEMU: random bytes, truncated, over-long,
//! bad-CRC, wrong-version and unknown frames and invalid parameters each get an Error, and a
//! valid Run still succeeds afterwards. Also real-time pacing with overrun counting, Reset
//! during a run, and the protocol's refusals.

use isolator_cli::backend::qemu::{Build, Received, Session};
use isolator_core::Params;
use isolator_link::{
    encode_frame, frame_bytes, ErrorCode, ErrorInfo, Param, Request, RequestKind, Response, RunSpec, MAX_FRAME,
    MAX_PAYLOAD, MAX_WIRE, PROTOCOL_VERSION,
};
use std::time::Duration;

fn frame(req: &Request) -> Vec<u8> {
    let mut raw = [0u8; MAX_PAYLOAD];
    let mut wire = [0u8; MAX_WIRE];
    let n = encode_frame(req, &mut raw, &mut wire).unwrap();
    wire[..n].to_vec()
}

fn raw_frame(version: u8, body: &[u8]) -> Vec<u8> {
    let mut raw = [0u8; MAX_PAYLOAD];
    let mut wire = [0u8; MAX_WIRE];
    let n = frame_bytes(version, body, &mut raw, &mut wire).unwrap();
    wire[..n].to_vec()
}

fn pulse_run(steps: u32) -> RunSpec {
    RunSpec {
        steps,
        h: 0.02,
        last_step: 0.0,
        every: 5,
        realtime: false,
        a0: 0.0,
    }
}

/// Sends `bytes`, then a Hello as a marker; returns every Error that came before the Hello
/// (anything else before it fails the test).
fn errors_for(s: &mut Session, bytes: &[u8]) -> Vec<ErrorInfo> {
    s.send_raw(bytes).unwrap();
    s.send(&Request::Hello).unwrap();
    let mut errors = vec![];
    loop {
        match s.recv().unwrap() {
            Response::Error(e) => errors.push(e),
            Response::Hello(_) => return errors,
            other => panic!("expected only Errors before the Hello, got {other:?}"),
        }
    }
}

/// A valid run still works: Ack, Samples every 5 steps and Done with all steps.
fn valid_run_succeeds(s: &mut Session) {
    s.configure(&Params::default()).unwrap();
    let (samples, done) = s.run(&pulse_run(40), None).unwrap();
    assert_eq!(done.steps, 40);
    assert_eq!(samples.len(), 1 + 40 / 5);
    assert_eq!(samples.last().unwrap().step, 40);
}

fn robustness(build: Build) {
    let mut s = Session::start(build).unwrap();
    assert_eq!(s.hello.protocol, PROTOCOL_VERSION);
    assert_eq!(s.hello.scalar.as_str(), build.scalar);
    valid_run_succeeds(&mut s);

    // Random bytes (with zeros among them): every non-empty chunk is a bad frame.
    let mut seed = 0x1234_5678_9ABC_DEF1u64;
    let junk: Vec<u8> = (0..3000)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 56) as u8
        })
        .collect();
    let chunks = junk.split(|&b| b == 0).filter(|c| !c.is_empty()).count();
    let e = errors_for(&mut s, &junk);
    assert!(
        !e.is_empty() && e.len() <= chunks + 1,
        "random bytes: {} errors for {chunks} chunks",
        e.len()
    );
    valid_run_succeeds(&mut s);

    // Truncated: the first half of a valid frame, then a delimiter.
    let good = frame(&Request::Run(pulse_run(10)));
    let mut cut = good[..good.len() / 2].to_vec();
    cut.push(0);
    let e = errors_for(&mut s, &cut);
    assert_eq!(e.len(), 1, "truncated: {e:?}");
    assert!(matches!(
        e[0].code,
        ErrorCode::BadCrc | ErrorCode::Truncated | ErrorCode::Malformed
    ));
    valid_run_succeeds(&mut s);

    // Over-long: discarded to the next delimiter, one Overlong error.
    let mut long = vec![0u8];
    long.extend(std::iter::repeat_n(0x41u8, MAX_FRAME * 3));
    long.push(0);
    let e = errors_for(&mut s, &long);
    assert_eq!(e.len(), 1, "over-long: {e:?}");
    assert_eq!(e[0].code, ErrorCode::Overlong);
    valid_run_succeeds(&mut s);

    // Bad CRC: one data byte changed (kept non-zero so the COBS structure stays).
    let mut bad = frame(&Request::Run(pulse_run(10)));
    let i = bad.len() - 3;
    bad[i] = if bad[i] == 0x7F { 0x7E } else { 0x7F };
    let e = errors_for(&mut s, &bad);
    assert_eq!(e.len(), 1, "bad CRC: {e:?}");
    assert!(matches!(e[0].code, ErrorCode::BadCrc | ErrorCode::Malformed), "{e:?}");

    // Wrong version, with a valid CRC.
    let e = errors_for(&mut s, &raw_frame(PROTOCOL_VERSION + 1, &[0]));
    assert_eq!(e.len(), 1);
    assert_eq!(
        (e[0].code, e[0].detail),
        (ErrorCode::WrongVersion, PROTOCOL_VERSION as u32 + 1)
    );

    // Unknown message index; a known one with trailing garbage; an empty body.
    let e = errors_for(&mut s, &raw_frame(PROTOCOL_VERSION, &[42]));
    assert_eq!((e[0].code, e[0].detail), (ErrorCode::UnknownMessage, 42));
    let e = errors_for(&mut s, &raw_frame(PROTOCOL_VERSION, &[0, 1, 2]));
    assert_eq!(e[0].code, ErrorCode::Malformed);
    let e = errors_for(&mut s, &raw_frame(PROTOCOL_VERSION, &[]));
    assert_eq!(e.len(), 1);
    valid_run_succeeds(&mut s);

    // Invalid parameters: the Error names the parameter, nothing changes.
    for (name, value, code, named) in [
        ("m1", -1.0, ErrorCode::InvalidParameter, "m1"),
        (
            "static_friction_ratio",
            0.5,
            ErrorCode::InvalidParameter,
            "static_friction_ratio",
        ),
        ("configuration", 3.0, ErrorCode::InvalidParameter, "configuration"),
        ("k2", f64::NAN, ErrorCode::InvalidParameter, "k2"),
        ("mass", 1.0, ErrorCode::UnknownParameter, "mass"),
    ] {
        let mut list = heapless::Vec::new();
        list.push(Param {
            name: isolator_link::name_of(name),
            value,
        })
        .unwrap();
        let e = errors_for(&mut s, &frame(&Request::Configure(list)));
        assert_eq!(e.len(), 1, "{name}: {e:?}");
        assert_eq!((e[0].code, e[0].param.as_str()), (code, named), "{name}");
    }
    // A combination only the whole set can refuse: no stiffness and pulse_duration = 0.
    let mut list = heapless::Vec::new();
    for (n, v) in [("k1", 0.0), ("k2", 0.0)] {
        list.push(Param {
            name: isolator_link::name_of(n),
            value: v,
        })
        .unwrap();
    }
    let e = errors_for(&mut s, &frame(&Request::Configure(list)));
    assert_eq!(
        (e[0].code, e[0].param.as_str()),
        (ErrorCode::InvalidParameter, "pulse_duration")
    );
    // Bad Run fields name the field.
    let mut bad_run = pulse_run(10);
    bad_run.h = -1.0;
    let e = errors_for(&mut s, &frame(&Request::Run(bad_run)));
    assert_eq!((e[0].code, e[0].param.as_str()), (ErrorCode::BadRun, "h"));
    let mut bad_run = pulse_run(10);
    bad_run.every = 0;
    let e = errors_for(&mut s, &frame(&Request::Run(bad_run)));
    assert_eq!((e[0].code, e[0].param.as_str()), (ErrorCode::BadRun, "every"));
    // Step without an external-input run.
    let e = errors_for(
        &mut s,
        &frame(&Request::Step(heapless::Vec::from_slice(&[1.0]).unwrap())),
    );
    assert_eq!(e[0].code, ErrorCode::NotRunning);
    valid_run_succeeds(&mut s);
}

#[test]
fn m4f_link_robustness() {
    robustness(Build::M4F);
}

#[test]
fn m7_link_robustness() {
    robustness(Build::M7);
}

/// A run can be stopped by Reset (bytes are served between steps) and refused while busy.
#[test]
fn reset_interrupts_a_run_and_busy_is_refused() {
    let mut s = Session::start(Build::M4F).unwrap();
    s.configure(&Params::default()).unwrap();
    let mut long = pulse_run(2_000_000);
    long.every = 1_000_000;
    s.send(&Request::Run(long)).unwrap();
    s.expect_ack(RequestKind::Run).unwrap();
    assert!(matches!(s.recv().unwrap(), Response::Sample(x) if x.step == 0));
    s.send(&Request::Run(pulse_run(5))).unwrap();
    match s.recv().unwrap() {
        Response::Error(e) => assert_eq!(e.code, ErrorCode::Busy),
        other => panic!("expected Busy, got {other:?}"),
    }
    s.send(&Request::Reset).unwrap();
    loop {
        match s.recv().unwrap() {
            Response::Ack(a) if a.request == RequestKind::Reset => break,
            Response::Sample(_) => {}
            other => panic!("expected the Reset Ack, got {other:?}"),
        }
    }
    let (_, done) = s.run(&pulse_run(20), None).unwrap();
    assert_eq!(done.steps, 20);
    // Nothing else is pending.
    assert!(s.recv_raw(Duration::from_millis(200)).is_none());
}

/// Real time: SysTick paces the steps at 1/h; a period longer than a step gives no overrun,
/// one shorter than any step makes every step overrun.
#[test]
fn realtime_pacing_counts_overruns() {
    for build in Build::ALL {
        let mut s = Session::start(build).unwrap();
        s.configure(&Params::default()).unwrap();
        // 100 µs period (2500 SysTick counts; a step takes ~1-40 µs of icount time).
        let mut spec = pulse_run(300);
        spec.h = 1e-4;
        spec.realtime = true;
        spec.every = 100;
        let (_, done) = s.run(&spec, None).unwrap();
        eprintln!("{} real time at 10 kHz: {done:?}", build.name);
        assert_eq!((done.steps, done.overruns), (300, 0), "{}: {done:?}", build.name);
        // 120 ns period (3 counts): far below one step.
        spec.h = 1.2e-7;
        let (_, done) = s.run(&spec, None).unwrap();
        eprintln!("{} real time at 8.3 MHz: {done:?}", build.name);
        assert_eq!(done.steps, 300);
        assert!(done.overruns >= 290, "{}: {done:?}", build.name);
        // A period the 24-bit SysTick cannot hold is refused, naming h.
        spec.h = 10.0;
        s.send(&Request::Run(spec)).unwrap();
        match s.recv().unwrap() {
            Response::Error(e) => assert_eq!((e.code, e.param.as_str()), (ErrorCode::BadRun, "h")),
            other => panic!("expected BadRun, got {other:?}"),
        }
    }
}

/// A session's Drop kills and reaps its QEMU, also when the host side fails mid-run.
#[test]
fn session_drop_stops_qemu() {
    let gone = |pid: u32| !std::path::Path::new(&format!("/proc/{pid}")).exists();
    let s = Session::start(Build::M7).unwrap();
    let pid = s.qemu_pid();
    assert!(!gone(pid));
    drop(s);
    assert!(gone(pid), "QEMU {pid} still running after the session ended");
    // An error in the middle of a run (the host gives up waiting) ends QEMU too.
    let pid = std::thread::spawn(|| {
        let mut s = Session::start(Build::M4F).unwrap();
        let pid = s.qemu_pid();
        s.configure(&Params::default()).unwrap();
        s.send(&Request::Run(pulse_run(1_000_000))).unwrap();
        let _: Option<Received> = s.recv_raw(Duration::from_millis(100));
        // The host side gives up here, the run still going: dropping the session ends QEMU.
        pid
    })
    .join()
    .unwrap();
    assert!(gone(pid), "QEMU {pid} still running after a failed session");
}

/// A set the m4f's f32 core refuses (too fast for f32) is refused by the host before QEMU
/// starts, with the core's whole message; the m7's f64 core runs it.
#[test]
fn the_m4f_backend_names_what_its_f32_core_refuses() {
    use isolator_cli::backend::{qemu::Qemu, Backend};
    use isolator_cli::scenario::Scenario;
    let sc = Scenario::new(&["k1=1e9".to_string()], None, None, None).unwrap();
    let e = Qemu::new(Build::M4F).run(&sc).unwrap_err();
    let text = format!("{e:#}");
    assert!(
        text.contains("qemu-m4f (f32 core)") && text.contains("beyond the 1e3 1/s that f32 arithmetic can step"),
        "{text}"
    );
    let traj = Qemu::new(Build::M7).run(&sc).unwrap();
    assert!(traj.rows.iter().all(|r| r.iter().all(|v| v.is_finite())));
}

/// Issue 21's stiff set sent to the device itself (the host's pre-check bypassed): each build
/// refuses its Run at once, the m4f's f32 core as too fast for f32 (detail 8), the m7's as
/// more work per step than its limit (detail 10: the set took 2.49e9 instructions in one step
/// before), and the device answers on and runs a valid set.
#[test]
fn the_device_refuses_a_costly_set_at_once_and_answers_on() {
    for (build, detail) in [(Build::M4F, 8), (Build::M7, 10)] {
        let mut s = Session::start(build).unwrap();
        let mut p = Params::default();
        for (name, value) in [
            ("configuration", 1.0),
            ("m1", 1e-9),
            ("k1", 1e12),
            ("pulse_duration", 1.0),
        ] {
            p.set(name, value).unwrap();
        }
        s.configure(&p).unwrap();
        let mut run = pulse_run(10);
        run.h = 1e-3;
        let sent = std::time::Instant::now();
        let e = errors_for(&mut s, &frame(&Request::Run(run)));
        let waited = sent.elapsed();
        assert_eq!(e.len(), 1, "{}: {e:?}", build.name);
        assert_eq!(
            (e[0].code, e[0].param.as_str(), e[0].detail),
            (ErrorCode::BadRun, "h", detail),
            "{}",
            build.name
        );
        // Under QEMU with -icount a refusal after the exponentials would take seconds; the
        // work check comes before them (generous: a loaded CI machine).
        assert!(
            waited < Duration::from_secs(2),
            "{}: refused after {waited:?}",
            build.name
        );
        valid_run_succeeds(&mut s);
    }
}
