//! What the bytes decode to (with `arbitrary`): a sequence of FMI calls with their arguments,
//! and the argument types, each biased towards values the FMU accepts (known value
//! references, the right token, the current time, short steps) beside arbitrary ones, so
//! that a sequence gets past instantiation and initialization often enough to step.

use arbitrary::Arbitrary;
use friction_isolator::instance::Version;
use friction_isolator::model_description::LOG_CATEGORIES;
use friction_isolator::variables::COUNT;
use std::ffi::{c_char, CString};

/// Which FMI version's function a call uses.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Fmi {
    V2,
    V3,
}

/// Picks an instance of the live ones, or NULL (one past the last).
#[derive(Arbitrary, Debug, Clone, Copy)]
pub struct Slot(pub u8);

/// A C string argument.
#[derive(Arbitrary, Debug)]
pub enum Text {
    Null,
    Empty,
    /// One of [`known`]: an instance name, every log category, both tokens, a resource URI.
    Known(u8),
    /// Any bytes up to the first NUL (as C reads them), valid UTF-8 or not.
    Bytes(Vec<u8>),
}

/// The strings an importer passes that mean something to the FMU.
fn known_strings() -> Vec<&'static str> {
    let mut all = vec!["inst", "file:///tmp/fuzz/resources/"];
    all.extend(LOG_CATEGORIES.iter().map(|(c, _)| *c));
    all.extend([Version::Fmi2.token(), Version::Fmi3.token()]);
    all
}

/// The `k`-th of [`known_strings`] (modulo their number).
fn known(k: u8) -> &'static str {
    let all = known_strings();
    all[k as usize % all.len()]
}

/// Where `s` is in [`known_strings`].
fn known_index(s: &str) -> u8 {
    known_strings().iter().position(|k| *k == s).expect("a known string") as u8
}

impl Text {
    /// The pointer to pass; the string is kept alive in `keep` until the call returns.
    pub fn ptr(&self, keep: &mut Vec<CString>) -> *const c_char {
        let s = match self {
            Text::Null => return std::ptr::null(),
            Text::Empty => CString::default(),
            Text::Known(k) => CString::new(known(*k)).unwrap_or_default(),
            Text::Bytes(b) => {
                let end = b.iter().position(|x| *x == 0).unwrap_or(b.len());
                CString::new(&b[..end]).unwrap_or_default()
            }
        };
        keep.push(s);
        keep.last().map_or(std::ptr::null(), |s| s.as_ptr())
    }
}

/// The guid / instantiationToken argument.
#[derive(Arbitrary, Debug)]
pub enum Token {
    /// The one of the version instantiated.
    Right,
    /// The other version's (a modelDescription.xml of the other FMI version).
    Other,
    Any(Text),
}

impl Token {
    /// The pointer to pass to an instantiation of `version` (kept alive in `keep`).
    pub fn ptr(&self, version: Version, keep: &mut Vec<CString>) -> *const c_char {
        let other = match version {
            Version::Fmi2 => Version::Fmi3,
            Version::Fmi3 => Version::Fmi2,
        };
        match self {
            Token::Right => Text::Known(known_index(version.token())).ptr(keep),
            Token::Other => Text::Known(known_index(other.token())).ptr(keep),
            Token::Any(t) => t.ptr(keep),
        }
    }
}

/// A float argument: any bits, a small decimal, or a special value.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Real {
    Bits(f64),
    /// k / 100: plausible parameter values.
    Hundredths(i16),
    Special(u8),
}

impl Real {
    pub fn get(self) -> f64 {
        const SPECIAL: [f64; 12] = [
            0.0,
            -0.0,
            1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            1e-300,
            1e300,
            1e12,
        ];
        match self {
            Real::Bits(x) => x,
            Real::Hundredths(k) => k as f64 / 100.0,
            Real::Special(k) => SPECIAL[k as usize % SPECIAL.len()],
        }
    }
}

/// A value reference: one of this FMU's (FMI 3.0-only ones included) or any u32.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Vr {
    Known(u8),
    Any(u32),
}

impl Vr {
    pub fn get(self) -> u32 {
        match self {
            Vr::Known(k) => k as u32 % COUNT as u32,
            Vr::Any(v) => v,
        }
    }
}

/// The `currentCommunicationPoint` of a doStep.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Time {
    /// The instance's time (as the FMU reports it).
    Now,
    /// The instance's time plus k·1e-12 s (an importer's rounding).
    Near(i8),
    Any(Real),
}

/// The `communicationStepSize` of a doStep.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Step {
    /// (k + 1) ms.
    Millis(u8),
    Any(Real),
}

impl Step {
    pub fn get(self) -> f64 {
        match self {
            Step::Millis(k) => (k as f64 + 1.0) * 1e-3,
            Step::Any(r) => r.get(),
        }
    }
}

/// An FMU state argument: a new one (a NULL slot or state) or one of every state pointer the
/// FMU ever handed out in this sequence, whichever instance made it, freed or not.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum StateRef {
    Null,
    Seen(u8),
}

/// The byte-array argument of a deserialization.
#[derive(Arbitrary, Debug)]
pub enum StateBytes {
    /// One of the states serialized earlier in the sequence, with one byte changed and
    /// optionally re-sealed (a valid checksum over the change).
    Serialized {
        which: u8,
        change: Option<(u16, u8)>,
        reseal: bool,
    },
    Raw(Vec<u8>),
}

/// The `size` of a serialization, relative to what fmiXSerializedFMUstateSize said.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Size {
    Exact,
    Less(u8),
    More(u8),
}

/// The value types of FMI 3.0 get/set.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Type3 {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Clock,
}

/// The value types of FMI 2.0 get/set.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Type2 {
    Real,
    Integer,
    Boolean,
    String,
}

/// The values of an FMI 2.0 set: one per value reference (the standard has one count).
#[derive(Arbitrary, Debug)]
pub enum Values2 {
    Real(Vec<(Vr, Real)>),
    Integer(Vec<(Vr, i32)>),
    Boolean(Vec<(Vr, i32)>),
    String(Vec<(Vr, Text)>),
}

/// FMI 2.0 `fmi2Instantiate`'s callbacks argument.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Callbacks {
    Null,
    NoLogger,
    Logger,
}

/// FMI 3.0's three instantiate functions.
#[derive(Arbitrary, Debug, Clone, Copy)]
pub enum Interface3 {
    ModelExchange,
    CoSimulation,
    ScheduledExecution,
}

/// One FMI call.
#[derive(Arbitrary, Debug)]
pub enum Call {
    Instantiate2 {
        name: Text,
        /// fmi2ModelExchange = 0, fmi2CoSimulation = 1, anything else.
        fmu_type: u8,
        guid: Token,
        resources: Text,
        callbacks: Callbacks,
        visible: bool,
        logging_on: bool,
    },
    Instantiate3 {
        interface: Interface3,
        name: Text,
        token: Token,
        resources: Text,
        visible: bool,
        logging_on: bool,
        event_mode_used: bool,
        early_return_allowed: bool,
        required_intermediate: Vec<Vr>,
        logger: bool,
    },
    Free(Fmi, Slot),
    Versions,
    DebugLogging {
        fmi: Fmi,
        slot: Slot,
        on: bool,
        categories: Vec<Text>,
    },
    Setup2 {
        slot: Slot,
        tolerance: Option<Real>,
        start: Real,
        stop: Option<Real>,
    },
    EnterInit2(Slot),
    EnterInit3 {
        slot: Slot,
        tolerance: Option<Real>,
        start: Real,
        stop: Option<Real>,
    },
    ExitInit(Fmi, Slot),
    Terminate(Fmi, Slot),
    Reset(Fmi, Slot),
    Get2 {
        slot: Slot,
        ty: Type2,
        vrs: Vec<Vr>,
    },
    Set2 {
        slot: Slot,
        values: Values2,
    },
    /// fmi3Get*: `n_values` values of `ty` (FMI 3.0 counts values apart from references).
    Get3 {
        slot: Slot,
        ty: Type3,
        vrs: Vec<Vr>,
        n_values: u8,
    },
    /// fmi3Set*: `values` (as many as there are) of `ty`; Float64 values from `reals`.
    Set3 {
        slot: Slot,
        ty: Type3,
        vrs: Vec<Vr>,
        values: Vec<u8>,
        reals: Vec<Real>,
    },
    InputDerivatives2 {
        slot: Slot,
        derivatives: Vec<(Vr, i32, Real)>,
    },
    DoStep2 {
        slot: Slot,
        t: Time,
        dt: Step,
        no_set_prior: bool,
    },
    DoStep3 {
        slot: Slot,
        t: Time,
        dt: Step,
        no_set_prior: bool,
        /// Bit k set: the k-th output pointer is NULL (the FMU checks them).
        null_outputs: u8,
    },
    /// fmi2Get{,Real,Integer,Boolean,String}Status (`which` mod 5) of any status kind.
    Status2 {
        slot: Slot,
        which: u8,
        kind: u32,
        null_value: bool,
    },
    GetState {
        fmi: Fmi,
        slot: Slot,
        into: StateRef,
    },
    SetState {
        fmi: Fmi,
        slot: Slot,
        state: StateRef,
    },
    FreeState {
        fmi: Fmi,
        slot: Slot,
        state: StateRef,
    },
    /// Size, then serialization into a buffer of `size` (valid buffers only).
    Serialize {
        fmi: Fmi,
        slot: Slot,
        state: StateRef,
        size: Size,
    },
    Deserialize {
        fmi: Fmi,
        slot: Slot,
        bytes: StateBytes,
        into: StateRef,
    },
    /// One of the functions that do not apply to this FMU (`which` picks it), with valid
    /// arguments: the FMU must refuse it with a status and a log line.
    NotApplicable {
        fmi: Fmi,
        slot: Slot,
        which: u8,
    },
}
