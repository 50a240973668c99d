//! Arbitrary link messages for the link and firmware-handler targets, built here from the
//! fuzzer's bytes rather than derived in isolator-link (which would need `arbitrary` support in
//! heapless and a feature in a crate the firmware ships), and the frames a host reads back.

use arbitrary::{Result, Unstructured};
use isolator_core::PARAMETERS;
use isolator_link::{
    decode_body, encode_frame, label, name_of, Ack, DecodeError, Decoder, DoneInfo, ErrorInfo, FrameError, HelloInfo,
    Param, Request, Response, RunSpec, SampleMsg, MAX_BATCH, MAX_PARAMS, MAX_PAYLOAD, MAX_WIRE, OUTPUT_COUNT,
    RESPONSE_VARIANTS,
};

/// Values a parameter or a run field is likely to be refused or to misbehave at; the rest of
/// the time a value is any f64 (all bit patterns, NaN and infinities included).
const EDGES: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    1e-9,
    1e12,
    1e-300,
    1e300,
    f64::MIN_POSITIVE,
    f64::MAX,
    f64::EPSILON,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
];

/// Any f64, with edge values and small integers (enumerations) often.
pub fn number(u: &mut Unstructured) -> Result<f64> {
    Ok(match u.int_in_range(0..=3u8)? {
        0 => *u.choose(&EDGES)?,
        1 => u.int_in_range(-2..=4i8)? as f64,
        2 => f64::from_bits(u.arbitrary()?),
        // Near a default: scaled by a power of two, so that runs often get to step.
        _ => {
            let p = u.choose(&PARAMETERS)?;
            p.default.max(0.01) * 2f64.powi(u.int_in_range(-12..=12i32)?)
        }
    })
}

/// A parameter name: mostly one of the core's, else any text (cut to the wire's length).
pub fn param_name(u: &mut Unstructured) -> Result<isolator_link::Name> {
    if u.ratio(7, 8)? {
        Ok(name_of(u.choose(&PARAMETERS)?.name))
    } else {
        Ok(name_of(u.arbitrary::<&str>()?))
    }
}

/// Any variant of a field-less enum, by its wire index: the variants are counted by decoding
/// (the first index that does not decode ends them), so this cannot fall behind the link.
fn variant<T: serde::de::DeserializeOwned>(u: &mut Unstructured) -> Result<T> {
    let count = (0..=u8::MAX)
        .find(|&i| decode_body::<T>(&[i], u8::MAX).is_err())
        .unwrap_or(u8::MAX);
    let i = u.int_in_range(0..=count.saturating_sub(1))?;
    decode_body(&[i], u8::MAX).map_err(|_| arbitrary::Error::IncorrectFormat)
}

/// A Run spec: steps mostly few (the target polls a bounded number of times), any h.
pub fn run_spec(u: &mut Unstructured) -> Result<RunSpec> {
    Ok(RunSpec {
        steps: if u.ratio(7, 8)? {
            u.int_in_range(0..=200)?
        } else {
            u.arbitrary()?
        },
        h: if u.ratio(3, 4)? {
            *u.choose(&[1e-3, 0.01, 0.013, 0.05, 0.1])?
        } else {
            number(u)?
        },
        last_step: if u.ratio(3, 4)? { 0.0 } else { number(u)? },
        every: u.int_in_range(0..=8)?,
        realtime: u.arbitrary()?,
        a0: if u.ratio(3, 4)? { 0.0 } else { number(u)? },
    })
}

/// Any request the protocol can carry.
pub fn request(u: &mut Unstructured) -> Result<Request> {
    Ok(match u.int_in_range(0..=4u8)? {
        0 => Request::Hello,
        1 => {
            let mut list = heapless::Vec::<Param, MAX_PARAMS>::new();
            for _ in 0..u.int_in_range(0..=MAX_PARAMS)? {
                let _ = list.push(Param {
                    name: param_name(u)?,
                    value: number(u)?,
                });
            }
            Request::Configure(list)
        }
        2 => Request::Reset,
        3 => Request::Run(run_spec(u)?),
        _ => {
            let mut batch = heapless::Vec::<f64, MAX_BATCH>::new();
            for _ in 0..u.int_in_range(0..=MAX_BATCH)? {
                let a = if u.ratio(7, 8)? {
                    u.int_in_range(-20..=20i8)? as f64
                } else {
                    number(u)?
                };
                let _ = batch.push(a);
            }
            Request::Step(batch)
        }
    })
}

/// Any response the protocol can carry.
pub fn response(u: &mut Unstructured) -> Result<Response> {
    Ok(match u.int_in_range(0..=RESPONSE_VARIANTS - 1)? {
        0 => Response::Hello(HelloInfo {
            protocol: u.arbitrary()?,
            build: label(u.arbitrary()?),
            board: label(u.arbitrary()?),
            scalar: label(u.arbitrary()?),
            capabilities: u.arbitrary()?,
            max_batch: u.arbitrary()?,
            queue: u.arbitrary()?,
            clock_hz: u.arbitrary()?,
        }),
        1 => Response::Ack(Ack {
            request: variant(u)?,
            count: u.arbitrary()?,
        }),
        2 => Response::Error(ErrorInfo::naming(variant(u)?, u.arbitrary()?, u.arbitrary()?)),
        3 => {
            let mut outputs = [0.0; OUTPUT_COUNT];
            for o in &mut outputs {
                *o = number(u)?;
            }
            Response::Sample(SampleMsg {
                step: u.arbitrary()?,
                time: number(u)?,
                outputs,
            })
        }
        _ => Response::Done(DoneInfo {
            steps: u.arbitrary()?,
            events: u.arbitrary()?,
            overruns: u.arbitrary()?,
            underruns: u.arbitrary()?,
            event_overflows: u.arbitrary()?,
            instructions_per_step: u.arbitrary()?,
            instructions_event_free: u.arbitrary()?,
            instructions_max: u.arbitrary()?,
            instructions_min: u.arbitrary()?,
            stack_peak: u.arbitrary()?,
            stack_peak_run: u.arbitrary()?,
        }),
    })
}

/// `msg` as a frame on the wire. Every message of the protocol fits [`MAX_PAYLOAD`]: a `None`
/// here would be a message the link cannot send.
pub fn frame<M: serde::Serialize + core::fmt::Debug>(msg: &M) -> Vec<u8> {
    let mut raw = [0u8; MAX_PAYLOAD];
    let mut wire = [0u8; MAX_WIRE];
    let n = encode_frame(msg, &mut raw, &mut wire).unwrap_or_else(|| panic!("{msg:?} does not fit a frame"));
    wire[..n].to_vec()
}

/// What a receiver makes of one completed frame.
pub type Received<T> = Result<T, Refused>;

/// Why a completed frame gave no message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refused {
    Frame(FrameError),
    Body(DecodeError),
}

/// Feeds `bytes` to `decoder`; the messages (or refusals) of the frames they complete.
pub fn receive<T: serde::de::DeserializeOwned>(decoder: &mut Decoder, bytes: &[u8], variants: u8) -> Vec<Received<T>> {
    let mut out = vec![];
    for &b in bytes {
        match decoder.push(b) {
            None => {}
            Some(Err(e)) => out.push(Err(Refused::Frame(e))),
            Some(Ok(body)) => out.push(decode_body::<T>(body, variants).map_err(Refused::Body)),
        }
    }
    out
}
