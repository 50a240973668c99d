//! The firmware's request handler (firmware/src/app.rs `App`, the m4f build's code: f32
//! stepper) on the host, fed a sequence of operations decoded from the fuzzer's bytes: valid
//! request frames of any content (Configure with any names and values, Run with any spec,
//! Step batches of any samples), raw bytes, polls (the main loop's stepping) and timer ticks
//! (real-time runs).
//!
//! Checked, besides never panicking:
//! - every byte the device sends is a well-formed Response frame;
//! - every request frame is answered at once, except a Step batch the device accepted, which
//!   is acknowledged once it has been stepped (the documented silence; a run is then going);
//! - after any sequence the device still answers a Hello with its Hello, and a Reset with an Ack.
#![no_main]

// Only the request side of the shared generators is used here (the device sends responses).
#[allow(dead_code)]
#[path = "link_common/mod.rs"]
mod link_common;

use arbitrary::{Result, Unstructured};
use isolator_firmware::app::App;
use isolator_firmware::board::Serial;
use isolator_firmware::timer::Timer;
use isolator_link::{Decoder, Request, RequestKind, Response, RESPONSE_VARIANTS};
use libfuzzer_sys::fuzz_target;
use link_common::{frame, receive, request};
use std::cell::Cell;
use std::mem::MaybeUninit;

/// Most operations of one input, and polls of one operation: the work per input stays bounded.
const MAX_OPS: usize = 48;
const MAX_POLLS: u32 = 300;

/// The host's UART: what the device sends is kept for the checks.
#[derive(Default)]
struct Wire(Vec<u8>);

impl Serial for Wire {
    fn read(&mut self) -> Option<u8> {
        None
    }

    fn write(&mut self, byte: u8) {
        self.0.push(byte);
    }
}

/// A timer whose periods pass when the input says (`Op::Tick`) and whose counts advance on
/// every read, as a running SysTick's would.
#[derive(Default)]
struct FakeTimer {
    ticks: u32,
    counts: Cell<u64>,
}

impl Timer for FakeTimer {
    fn start(&mut self, _reload: u32) {
        self.ticks = 0;
        self.counts.set(0);
    }

    fn ticks(&self) -> u32 {
        self.ticks
    }

    fn now(&self) -> u64 {
        let c = self.counts.get() + 40;
        self.counts.set(c);
        c
    }
}

#[derive(Debug)]
enum Op {
    Request(Request),
    Bytes(Vec<u8>),
    Poll(u32),
    Tick(u32),
}

fn op(u: &mut Unstructured) -> Result<Op> {
    Ok(match u.int_in_range(0..=7u8)? {
        0..=3 => Op::Request(request(u)?),
        4 => Op::Bytes(u.arbitrary()?),
        5 | 6 => Op::Poll(u.int_in_range(1..=MAX_POLLS)?),
        _ => Op::Tick(u.int_in_range(0..=1000)?),
    })
}

/// The device and the host's view of it.
struct Bench {
    app: Box<MaybeUninit<App>>,
    wire: Wire,
    timer: FakeTimer,
    host: Decoder,
}

impl Bench {
    fn new() -> Self {
        let mut app = Box::new_uninit();
        App::init_in(&mut app);
        Bench {
            app,
            wire: Wire::default(),
            timer: FakeTimer::default(),
            host: Decoder::new(),
        }
    }

    fn app(&mut self) -> &mut App {
        // SAFETY: written whole by `App::init_in` in `new`.
        unsafe { self.app.assume_init_mut() }
    }

    /// The responses sent since the last call; every frame must be a valid response.
    fn responses(&mut self) -> Vec<Response> {
        let bytes = std::mem::take(&mut self.wire.0);
        receive::<Response>(&mut self.host, &bytes, RESPONSE_VARIANTS)
            .into_iter()
            .map(|r| r.unwrap_or_else(|e| panic!("the device sent a bad frame: {e:?}")))
            .collect()
    }

    fn feed(&mut self, bytes: &[u8]) -> Vec<Response> {
        for &b in bytes {
            // SAFETY: as in `app`; the fields are borrowed apart.
            let app = unsafe { self.app.assume_init_mut() };
            app.on_byte(b, &mut self.wire, &mut self.timer);
        }
        self.responses()
    }

    fn poll(&mut self, n: u32) -> Vec<Response> {
        for _ in 0..n {
            let app = unsafe { self.app.assume_init_mut() };
            app.poll(&mut self.wire, &mut self.timer);
        }
        self.responses()
    }
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let mut b = Bench::new();
    let trace = std::env::var_os("FUZZ_TRACE").is_some();
    for _ in 0..MAX_OPS {
        let Ok(op) = op(&mut u) else { break };
        // To read a finding: FUZZ_TRACE=1 cargo +nightly fuzz run firmware_handler ARTIFACT
        if trace {
            eprintln!("{op:?}");
        }
        match op {
            Op::Request(req) => {
                // A delimiter first ends whatever partial frame raw bytes left, so that what
                // comes back below answers this request alone.
                b.feed(&[0]);
                let got = b.feed(&frame(&req));
                let accepted_step = matches!(req, Request::Step(_)) && got.is_empty();
                assert!(!got.is_empty() || accepted_step, "{req:?} was not answered");
                if accepted_step {
                    assert!(b.app().running(), "{req:?} accepted silently without a run");
                }
                if req == Request::Hello {
                    assert!(
                        matches!(got.as_slice(), [Response::Hello(_)]),
                        "Hello answered by {got:?}"
                    );
                }
            }
            Op::Bytes(bytes) => {
                b.feed(&bytes);
            }
            Op::Poll(n) => {
                b.poll(n);
            }
            Op::Tick(n) => b.timer.ticks = b.timer.ticks.saturating_add(n),
        }
    }
    // Never deaf: whatever came before (a partial frame included: the Hello frame's leading
    // delimiter ends it), a Hello is answered by a Hello and a Reset by its Ack.
    let got = b.feed(&frame(&Request::Hello));
    assert!(
        matches!(got.last(), Some(Response::Hello(_))),
        "Hello answered by {got:?}"
    );
    let got = b.feed(&frame(&Request::Reset));
    assert!(
        matches!(got.last(), Some(Response::Ack(a)) if a.request == RequestKind::Reset),
        "Reset answered by {got:?}"
    );
    assert!(!b.app().running());
});
