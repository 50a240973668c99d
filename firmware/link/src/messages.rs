//! The messages. Variants and fields are only ever appended (postcard encodes variants by index).
//! Units are SI: seconds, metres, m/s, m/s², newtons, joules.

use heapless::{String, Vec};
use serde::{Deserialize, Serialize};

/// Longest parameter name on the wire (the core's longest is 21 bytes).
pub const MAX_NAME: usize = 24;
/// Most parameters in one Configure.
pub const MAX_PARAMS: usize = 16;
/// Most base-acceleration samples in one Step batch.
pub const MAX_BATCH: usize = 32;
/// Number of core outputs in a Sample (the core's `OUTPUTS` table, in its order).
pub const OUTPUT_COUNT: usize = 16;

/// A parameter name as carried in messages.
pub type Name = String<MAX_NAME>;

/// A short text field (build, board, scalar type).
pub type Label = String<16>;

/// One parameter by the core's shared name (`isolator_core::PARAMETERS`), SI units;
/// enumerations as their integer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: Name,
    pub value: f64,
}

/// What a Run does. With the internal pulse (`excitation = 1`) the device steps on its own;
/// with external input (`excitation = 0`) each step consumes one sample of a [`Request::Step`]
/// batch, the base acceleration at the end of that step (linear from the previous sample).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Number of steps, ≥ 0.
    pub steps: u32,
    /// Step h, s (> 0): the simulator's output step and, in real time, the timer period.
    pub h: f64,
    /// Length of the final step, s, when it is shorter than `h` (0: a full step).
    pub last_step: f64,
    /// A Sample after every `every` steps (≥ 1) and after the last one; one at step 0 always.
    pub every: u32,
    /// Steps paced by the device's timer at 1/h (overruns counted) instead of as fast as possible.
    pub realtime: bool,
    /// External input only: the base acceleration at t = 0, m/s².
    pub a0: f64,
}

/// Host → device.
// No heap to box the large variant into: a request is decoded into one fixed-size value.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Request {
    /// Asks for [`Response::Hello`].
    Hello,
    /// Sets parameters (all or nothing); answered by Ack, or Error naming the bad parameter.
    Configure(Vec<Param, MAX_PARAMS>),
    /// Stops any run and puts the simulator back at rest at t = 0; answered by Ack.
    Reset,
    /// Starts a run: Ack, Sample at step 0, Samples, then Done.
    Run(RunSpec),
    /// External base-acceleration samples for the next steps, m/s²; answered by
    /// `Ack { request: Step, count: steps done }` once all of them have been stepped.
    Step(Vec<f64, MAX_BATCH>),
}

/// Number of [`Request`] variants (a larger index is an unknown message).
pub const REQUEST_VARIANTS: u8 = 5;

/// Which request an [`Ack`] answers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RequestKind {
    Hello,
    Configure,
    Reset,
    Run,
    Step,
}

/// Capability bits of [`HelloInfo::capabilities`].
pub mod caps {
    /// Internal versed-sine pulse runs.
    pub const PULSE: u32 = 1;
    /// External base acceleration through Step batches.
    pub const EXTERNAL: u32 = 2;
    /// Timer-paced real-time runs with overrun counting.
    pub const REALTIME: u32 = 4;
    /// Time per step from SysTick (instructions under QEMU `-icount shift=0`).
    pub const STEP_TIMING: u32 = 8;
    /// Peak stack by stack painting.
    pub const STACK_PAINT: u32 = 16;
}

/// The device introduces itself.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HelloInfo {
    pub protocol: u8,
    /// Build name: `m4f` or `m7`.
    pub build: Label,
    /// Board module, e.g. `mps2-an386`.
    pub board: Label,
    /// Scalar type of the stepper: `f32` or `f64`.
    pub scalar: Label,
    /// Bits of [`caps`].
    pub capabilities: u32,
    /// Largest Step batch.
    pub max_batch: u16,
    /// Samples the device can hold queued (so at most this many may be in flight).
    pub queue: u16,
    /// Timer clock, Hz.
    pub clock_hz: u32,
}

/// A request was carried out.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ack {
    pub request: RequestKind,
    /// Configure: parameters set; Run: steps planned; Step: steps done so far in the run.
    pub count: u32,
}

/// Why a frame or request was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ErrorCode {
    /// Not valid COBS, or a postcard body that does not decode.
    Malformed,
    /// Too short to hold a version byte and a CRC.
    Truncated,
    /// Longer than [`crate::MAX_FRAME`]: discarded up to the next delimiter.
    Overlong,
    /// The CRC-32 does not match.
    BadCrc,
    /// Another protocol version (`detail` holds the version received).
    WrongVersion,
    /// A message index this protocol version does not know (`detail` holds it).
    UnknownMessage,
    /// A parameter value or combination the core refuses (`param` names it).
    InvalidParameter,
    /// A parameter name the core does not know (`param` repeats it).
    UnknownParameter,
    /// A Run field out of range (`param` names it: steps, h, last_step, every, a0).
    BadRun,
    /// A Step batch without an external-input run in progress.
    NotRunning,
    /// A Step batch that does not fit the queue (`detail`: free places).
    QueueFull,
    /// More samples than the run has steps left (`detail`: steps left).
    TooManySamples,
    /// The core refused a step (`detail`: step index); the run ends.
    StepFailed,
    /// A Run while another is in progress (send Reset first).
    Busy,
    /// A sample that is not a finite number (`detail`: its index in the batch).
    BadSample,
    /// The firmware hit a panic and resets (should never be seen).
    Panic,
}

/// A refusal; the device then serves the next frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ErrorInfo {
    pub code: ErrorCode,
    /// The parameter or field at fault, or empty.
    pub param: Name,
    /// A number that goes with the code (see [`ErrorCode`]).
    pub detail: u32,
}

/// The outputs after a step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleMsg {
    /// Steps done in this run.
    pub step: u32,
    /// Simulation time, s.
    pub time: f64,
    /// Every core output, in the order of `isolator_core::OUTPUTS`.
    pub outputs: [f64; OUTPUT_COUNT],
}

/// A run has ended. Step times come from SysTick as nanoseconds at the timer clock; under QEMU
/// `-icount shift=0` one instruction takes exactly 1 ns, so they are instruction counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DoneInfo {
    pub steps: u32,
    /// Stick/slip transitions in the run.
    pub events: u32,
    /// Real-time steps that finished after the next timer tick.
    pub overruns: u32,
    /// Real-time steps that were due before their input sample had arrived.
    pub underruns: u32,
    /// Steps whose transitions exceeded the core's per-step bound.
    pub event_overflows: u32,
    /// Mean per step (instructions under icount).
    pub instructions_per_step: u32,
    /// Mean over the steps without a transition.
    pub instructions_event_free: u32,
    /// Largest single step.
    pub instructions_max: u32,
    /// Smallest single step (SysTick resolution: 1e9/clock_hz).
    pub instructions_min: u32,
    /// Peak stack since boot by stack painting (set-up included), bytes.
    pub stack_peak: u32,
    /// Peak stack of this run's stepping, serving and reporting (after its set-up), bytes.
    pub stack_peak_run: u32,
}

/// Device → host.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Response {
    Hello(HelloInfo),
    Ack(Ack),
    Error(ErrorInfo),
    Sample(SampleMsg),
    Done(DoneInfo),
}

/// Number of [`Response`] variants.
pub const RESPONSE_VARIANTS: u8 = 5;

impl ErrorInfo {
    /// An error without a parameter name.
    pub fn new(code: ErrorCode, detail: u32) -> Self {
        ErrorInfo {
            code,
            param: Name::new(),
            detail,
        }
    }

    /// An error naming a parameter or field (cut to [`MAX_NAME`] bytes at a char boundary).
    pub fn naming(code: ErrorCode, name: &str, detail: u32) -> Self {
        ErrorInfo {
            code,
            param: name_of(name),
            detail,
        }
    }
}

/// `name` as a [`Name`], cut to [`MAX_NAME`] bytes at a char boundary.
pub fn name_of(name: &str) -> Name {
    let mut n = Name::new();
    for c in name.chars() {
        if n.push(c).is_err() {
            break;
        }
    }
    n
}

/// `text` as a [`Label`], cut to fit.
pub fn label(text: &str) -> Label {
    let mut n = Label::new();
    for c in text.chars() {
        if n.push(c).is_err() {
            break;
        }
    }
    n
}
