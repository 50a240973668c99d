//! The generic FMI layer: one instance with an explicit state machine, value access through
//! the variable table, the communication step, FMU state snapshots and their byte format.
//! Nothing here knows the C types of an FMI version; `fmi2/` and `fmi3/` adapt it to the
//! C APIs of FMI 2.0 and FMI 3.0 (the differences are in [`Version`]).

use crate::model_description::{guid, instantiation_token, LOG_CATEGORIES};
use crate::variables::{by_vr, Causality, Source, Type, Variability, Variable};
use isolator_core::{Excitation, Params, Simulator, StepError, TunableNames, Work, MAX_TIME, MAX_WORK_PER_CALL};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

mod exchange;
mod jacobian;
pub use exchange::EventInfo;

/// Status of a call, the FMI meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// The FMI version an instance was made through: it decides which variables exist, the names
/// in messages, the token of serialized states and whether early return is possible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

impl Version {
    /// The guid (FMI 2.0) or instantiationToken (FMI 3.0) of this interface.
    ///
    /// Each is a hash of the whole generated model description, so it is computed once per
    /// process: every instantiation, serialization and deserialization checks it, and
    /// regenerating the description each time made those calls cost milliseconds (found by
    /// the `fmu_state` fuzzer at 53 runs/s). Immutable once set, so no shared mutable state.
    pub fn token(self) -> &'static str {
        static GUID: OnceLock<Token> = OnceLock::new();
        static TOKEN: OnceLock<Token> = OnceLock::new();
        let token = match self {
            Version::Fmi2 => GUID.get_or_init(|| Token::of(&guid())),
            Version::Fmi3 => TOKEN.get_or_init(|| Token::of(&instantiation_token())),
        };
        token.as_str()
    }
}

/// A token kept in a fixed buffer, not a `String`: nothing frees a static's heap block, and
/// when an importer unloads the library valgrind counts it as lost.
struct Token {
    bytes: [u8; 64],
    len: usize,
}

impl Token {
    fn of(s: &str) -> Self {
        let mut bytes = [0; 64];
        let len = s.len().min(bytes.len());
        bytes[..len].copy_from_slice(&s.as_bytes()[..len]);
        Token { bytes, len }
    }

    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

/// Value type of a get/set call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// fmi2Real / fmi3Float64.
    Real,
    /// fmi2Integer / fmi3Int32 (the enumerations).
    Integer,
    /// fmi3Boolean (values as 0.0 / 1.0).
    Boolean,
}

/// What a failed call returns: the status and the message logged.
pub type Failure = (Status, String);

/// Result of a call of the layer.
pub type CallResult<T = ()> = Result<T, Failure>;

/// An error that leaves the instance as it was.
pub fn error<T>(msg: impl Into<String>) -> CallResult<T> {
    Err(failure(msg))
}

/// The [`Failure`] of [`error`], for `map_err`.
pub fn failure(msg: impl Into<String>) -> Failure {
    (Status::Error, msg.into())
}

/// A state of the FMI state machine (co-simulation: StepComplete; Model Exchange: EventMode
/// and ContinuousTimeMode).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    /// After a failure that may have left the instance inconsistent (a caught panic):
    /// only reading, reset and free are allowed.
    Error,
}

impl State {
    /// Every state, in the order of the state machine (and of the log's lists).
    pub const ALL: [State; 7] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::EventMode,
        State::ContinuousTimeMode,
        State::Terminated,
        State::Error,
    ];

    /// The name of the state in the log.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
            State::Terminated => "Terminated",
            State::Error => "Error",
        }
    }
}

impl std::fmt::Display for State {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of [`State`]s: those a function is allowed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct States(u8);

impl States {
    pub const ANY: States = States::of(&State::ALL);

    /// The set of `states`: `States::of(&[State::Instantiated, State::InitializationMode])`.
    pub const fn of(states: &[State]) -> States {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= 1 << states[i] as u8;
            i += 1;
        }
        States(bits)
    }

    pub const fn contains(self, s: State) -> bool {
        self.0 & (1 << s as u8) != 0
    }
}

/// How the importer runs the instance: it steps it (co-simulation), or integrates its
/// continuous states with its own solver (Model Exchange).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl From<State> for States {
    fn from(s: State) -> States {
        States::of(&[s])
    }
}

/// The importer's logger: (status, category, message). Wraps the C callback with the
/// instance name and the importer's environment pointer.
pub type LogFn = Box<dyn Fn(Status, &str, &str) + Send>;

/// Relative tolerance of the communication-point check (accumulated rounding of the importer's
/// time; 1e-9 of the time scale, at least 1e-12 s).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Marker stored first in an [`Instance`] and a [`Snapshot`] to recognise stale pointers.
pub const INSTANCE_TAG: u64 = 0x4649_534f_494e_5354; // "FISOINST"
pub const SNAPSHOT_TAG: u64 = 0x4649_534f_534e_4150; // "FISOSNAP"

/// One FMU instance.
pub struct Instance {
    /// [`INSTANCE_TAG`] while alive.
    pub tag: u64,
    pub name: String,
    pub version: Version,
    pub interface: Interface,
    /// FMI 3.0 `earlyReturnAllowed` of fmi3InstantiateCoSimulation (kept across reset).
    pub early_return_allowed: bool,
    log: LogFn,
    /// Debug-logging categories switched on (indices into [`LOG_CATEGORIES`]).
    debug: [bool; LOG_CATEGORIES.len()],
    pub state: State,
    setup: Setup,
    /// The running simulator: built on first need, dropped when a fixed parameter changes.
    sim: Option<Simulator<f64>>,
    /// Tunable parameters other than `F` were set during the run: the simulator takes them
    /// ([`Simulator::retune`]) when next needed, so that several may change in separate calls.
    retune_pending: bool,
    /// Snapshots this instance handed out (fmi2GetFMUstate / fmi2DeSerializeFMUstate), by address.
    pub snapshots: Vec<*mut Snapshot>,
}

// SAFETY: the raw pointers in `snapshots` are owned boxes used only through this instance.
unsafe impl Send for Instance {}

/// Everything but the simulator's dynamic state: what fmi2Reset restores to its defaults.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Setup {
    pub params: Params,
    /// Base acceleration input a_in (m/s²) and its derivative (m/s³) for the next step.
    pub a_in: f64,
    pub a_in_der: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Nominal step (s) the simulator's internal steps divide: the first communication step.
    pub h: Option<f64>,
    /// FMI 3.0 parameter `early_return_at_events`.
    pub early_return: bool,
    /// `friction_source` = 1: the kinetic friction force is the input `F_command` (N).
    pub friction_from_input: bool,
    pub f_command: f64,
}

impl Setup {
    /// The parameters the simulator runs with: those set, with F from `F_command` when
    /// `friction_source` = 1.
    fn run_params(&self) -> Params {
        let mut p = self.params;
        if self.friction_from_input {
            p.F = self.f_command;
        }
        p
    }

    /// The parameters of `sim` as this setup shows them: with `friction_source` = 1, F is the
    /// parameter set, not the F_command the simulator runs with.
    fn shown_params(&self, sim: &Simulator<f64>) -> Params {
        let mut p = *sim.params();
        if self.friction_from_input {
            p.F = self.params.F;
        }
        p
    }
}

impl Default for Setup {
    fn default() -> Self {
        Setup {
            params: Params::default(),
            a_in: 0.0,
            a_in_der: 0.0,
            start_time: 0.0,
            stop_time: None,
            h: None,
            early_return: false,
            friction_from_input: false,
            f_command: 0.0,
        }
    }
}

/// What an FMU state holds: the setup and the simulator's dynamic state (None before
/// initialization ended).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Saved {
    pub setup: Setup,
    pub sim: Option<isolator_core::State<f64>>,
}

/// A saved FMU state (fmi2FMUstate points at one).
pub struct Snapshot {
    pub tag: u64,
    pub saved: Saved,
}

/// Version of the serialized FMU state format.
pub const STATE_FORMAT_VERSION: u16 = 3;
const STATE_MAGIC: &[u8; 4] = b"FISO";

/// The serialized payload.
#[derive(Serialize, Deserialize)]
struct Serialized {
    /// guid (FMI 2.0) or instantiationToken (FMI 3.0) of the interface that saved it.
    guid: String,
    saved: Saved,
}

/// Nominal step used before any communication step is known (the default experiment's).
const FALLBACK_STEP: f64 = crate::model_description::DEFAULT_EXPERIMENT.2;

/// The step to configure for before the first communication step is known: the default
/// experiment's, or for a set too costly for it, one internal step (the first DoStep then
/// configures for its own step and refuses it, if too costly, naming it).
fn nominal_step(params: &Params) -> f64 {
    match Work::of(params, FALLBACK_STEP) {
        Ok(work) if work.within(MAX_WORK_PER_CALL).is_err() => work.internal_step,
        _ => FALLBACK_STEP,
    }
}

/// A parameter error, with F named as the input `F_command` when it comes from there.
fn run_error(setup: &Setup, e: isolator_core::ParamError) -> String {
    match e.name() {
        Some("F") if setup.friction_from_input => format!("input `F_command` = {} rejected: {e}", setup.f_command),
        _ => e.to_string(),
    }
}

/// A simulator for `setup` at rest (held input applied), or in `state`.
fn build(setup: &Setup, state: Option<&isolator_core::State<f64>>) -> CallResult<Simulator<f64>> {
    let h = setup.h.unwrap_or_else(|| nominal_step(&setup.params));
    let mut sim = Simulator::<f64>::new(&setup.run_params(), h).map_err(|e| failure(run_error(setup, e)))?;
    if setup.params.excitation == Excitation::External {
        sim.set_base_acceleration(setup.a_in)
            .map_err(|e| failure(e.to_string()))?;
    }
    if let Some(s) = state {
        sim.set_state(s)
            .map_err(|e| failure(format!("the saved state is refused: {e}")))?;
    }
    Ok(sim)
}

impl Instance {
    pub fn new(name: String, log: LogFn, version: Version, interface: Interface) -> Self {
        Instance {
            tag: INSTANCE_TAG,
            name,
            version,
            interface,
            early_return_allowed: false,
            log,
            debug: [false; LOG_CATEGORIES.len()],
            state: State::Instantiated,
            setup: Setup::default(),
            sim: None,
            retune_pending: false,
            snapshots: vec![],
        }
    }

    /// Logs `msg` in `category` with `status` (errors and warnings always; others if switched on).
    pub fn log(&self, status: Status, category: &str, msg: &str) {
        let always = matches!(category, "logStatusError" | "logStatusWarning");
        if always || self.logging(category) {
            (self.log)(status, category, msg);
        }
    }

    /// Whether a debug category is on (to skip formatting messages nobody reads).
    pub fn logging(&self, category: &str) -> bool {
        LOG_CATEGORIES
            .iter()
            .position(|(c, _)| *c == category)
            .is_some_and(|i| self.debug[i])
    }

    /// fmi2SetDebugLogging: `categories` empty switches all on (or off).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> CallResult {
        if categories.is_empty() {
            self.debug = [on; LOG_CATEGORIES.len()];
            return Ok(());
        }
        let mut debug = self.debug;
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => debug[i] = on,
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|c| c.0).collect();
                    return error(format!("unknown log category `{c}`; known: {}", known.join(", ")));
                }
            }
        }
        self.debug = debug;
        Ok(())
    }

    /// The guid / instantiationToken of this instance's interface.
    pub fn token(&self) -> &'static str {
        self.version.token()
    }

    /// The variable `vr` of this instance's interface.
    pub fn var(&self, vr: u32) -> CallResult<&'static Variable> {
        match by_vr(vr) {
            Some(v) if !(v.fmi3_only && self.version == Version::Fmi2) => Ok(v),
            _ => error(format!("unknown value reference {vr}")),
        }
    }

    /// Checks that the call `function` is allowed in the current state.
    pub fn check_state(&self, function: &str, allowed: States) -> CallResult {
        if !allowed.contains(self.state) {
            let names: Vec<&str> = State::ALL
                .iter()
                .filter(|s| allowed.contains(**s))
                .map(|s| s.name())
                .collect();
            // A function of the other interface can never be allowed: say so.
            let exchange = allowed.contains(State::EventMode) || allowed.contains(State::ContinuousTimeMode);
            let cosim = allowed.contains(State::StepComplete);
            let other = match self.interface {
                Interface::CoSimulation if exchange && !cosim => {
                    " (a Model Exchange function; this instance is a co-simulation one)"
                }
                Interface::ModelExchange if cosim && !exchange => {
                    " (a co-simulation function; this instance is a Model Exchange one)"
                }
                _ => "",
            };
            return error(format!(
                "{function}: illegal call sequence: the instance is in state {}, allowed only in {}{other}",
                self.state,
                names.join(", ")
            ));
        }
        Ok(())
    }

    /// fmi2Reset: back to the state just after instantiation, defaults included.
    pub fn reset(&mut self) {
        self.setup = Setup::default();
        self.sim = None;
        self.retune_pending = false;
        self.state = State::Instantiated;
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return error(format!("startTime {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return error(format!("stopTime {stop} is not a finite time >= startTime {start}"));
            }
            if stop - start > MAX_TIME {
                return error(format!(
                    "stopTime {stop} is {:e} s after startTime {start}: a run lasts at most {MAX_TIME:e} s",
                    stop - start
                ));
            }
        }
        self.setup.start_time = start;
        self.setup.stop_time = stop;
        Ok(())
    }

    pub fn enter_initialization(&mut self) -> CallResult {
        self.state = State::InitializationMode;
        Ok(())
    }

    /// Initialization ends only if the parameters are valid (the simulator builds); Model
    /// Exchange goes on in event mode.
    pub fn exit_initialization(&mut self) -> CallResult {
        self.simulator()?;
        self.state = match self.interface {
            Interface::CoSimulation => State::StepComplete,
            Interface::ModelExchange => State::EventMode,
        };
        Ok(())
    }

    /// The simulator, built if needed, with the tunable parameters set since it last ran.
    fn simulator(&mut self) -> CallResult<&mut Simulator<f64>> {
        match self.sim.as_mut() {
            None => self.sim = Some(build(&self.setup, None)?),
            Some(sim) if self.retune_pending => {
                self.retune_pending = false;
                if let Err(e) = sim.retune(&self.setup.run_params()) {
                    // Back to what the simulator runs with, so that every later call works.
                    self.setup.params = self.setup.shown_params(sim);
                    return error(format!(
                        "the tunable parameters set since the last step are refused and back to their values \
                         before: {e}"
                    ));
                }
                // A pulse_duration of 0 (T1) now reads as the length of the pulse under way.
                self.setup.params = self.setup.shown_params(sim);
            }
            Some(_) => {}
        }
        Ok(self.sim.as_mut().expect("just built"))
    }

    /// Has initialization ended (fixed parameters can no longer change)?
    fn running(&self) -> bool {
        !matches!(self.state, State::Instantiated | State::InitializationMode)
    }

    /// Instance time (s): start time plus the simulator's time.
    pub fn time(&self) -> f64 {
        self.setup.start_time + self.sim.as_ref().map_or(0.0, |s| s.time())
    }

    /// Reads variables as floats (reals, and enumerations as their integer).
    pub fn get_many(&mut self, vrs: &[u32], values: &mut [f64], kind: Kind) -> CallResult {
        let mut outputs = None;
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            let var = self.var(*vr)?;
            check_type(var, kind, self.version)?;
            *value = match var.source {
                Source::EarlyReturn => self.setup.early_return as u8 as f64,
                Source::Time => self.time(),
                Source::Param(i) => self.setup.params.get_index(i).unwrap_or(f64::NAN),
                Source::NaturalPeriod => self.setup.params.first_natural_period().unwrap_or(0.0),
                Source::BaseAcceleration => self.setup.a_in,
                Source::FrictionSource => self.setup.friction_from_input as u8 as f64,
                Source::FrictionCommand => self.setup.f_command,
                Source::BaseAccelerationSlope => self.setup.a_in_der,
                Source::ContinuousState(k) => self.simulator()?.continuous_states()[k],
                Source::StateDerivative(k) => self.simulator()?.derivatives()[k],
                Source::EventIndicator => self.simulator()?.event_indicators()[0],
                Source::Output(k) => {
                    if outputs.is_none() {
                        outputs = Some(
                            self.simulator()
                                .map_err(|(s, e)| (s, format!("cannot compute the outputs: {e}")))?
                                .outputs()
                                .to_array(),
                        );
                    }
                    outputs.as_ref().map_or(f64::NAN, |o| o[k])
                }
            };
        }
        Ok(())
    }

    /// Writes variables; all are checked before any changes (all or nothing).
    pub fn set_many(&mut self, vrs: &[u32], values: &[f64], kind: Kind) -> CallResult {
        let mut setup = self.setup.clone();
        let running = self.running();
        let mut fixed_changed = false;
        let mut retune = false;
        let mut input_changed = false;
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let var = self.var(*vr)?;
            check_type(var, kind, self.version)?;
            match var.source {
                Source::EarlyReturn => {
                    if running {
                        return error(format!(
                            "parameter `{}` is fixed: it can be set only before initialization ends \
                             (the instance is in state {})",
                            var.name, self.state
                        ));
                    }
                    setup.early_return = *value != 0.0;
                }
                Source::Param(i) => {
                    if running && var.variability != Variability::Tunable {
                        return error(format!(
                            "parameter `{}` is fixed: it can be set only before initialization ends \
                             (the instance is in state {}); tunable during a run: {TunableNames}",
                            var.name, self.state
                        ));
                    }
                    let before = setup.params.get_index(i);
                    setup
                        .params
                        .set_index(i, *value)
                        .map_err(|e| failure(format!("`{}` = {value} rejected: {e}", var.name)))?;
                    fixed_changed |= var.variability != Variability::Tunable;
                    // F alone changes the constant column only (Simulator::set_friction, below).
                    retune |= var.name != "F" && setup.params.get_index(i) != before;
                }
                Source::BaseAcceleration => {
                    if !value.is_finite() {
                        return error(format!("input `a_in` = {value} rejected: it must be finite"));
                    }
                    setup.a_in = *value;
                    // FMI 2.0: a new value holds over the next step unless its derivative is
                    // set again. FMI 3.0's slope is the input `der(a_in)`, which keeps its value
                    // until the importer sets it, in either order with a_in.
                    if self.version == Version::Fmi2 {
                        setup.a_in_der = 0.0;
                    }
                    input_changed = true;
                }
                Source::FrictionSource => {
                    if running {
                        return error(format!(
                            "parameter `friction_source` is fixed: it can be set only before initialization ends \
                             (the instance is in state {})",
                            self.state
                        ));
                    }
                    if *value != 0.0 && *value != 1.0 {
                        return error(format!(
                            "parameter `friction_source` has no option {value}; allowed: 0 (the parameter F), \
                             1 (the input F_command)"
                        ));
                    }
                    setup.friction_from_input = *value == 1.0;
                }
                Source::FrictionCommand => {
                    if !(value.is_finite() && *value >= 0.0) {
                        return error(format!(
                            "input `F_command` = {value} rejected: it must be finite and >= 0"
                        ));
                    }
                    setup.f_command = *value;
                }
                Source::BaseAccelerationSlope => {
                    if !value.is_finite() {
                        return error(format!("input `der(a_in)` = {value} rejected: it must be finite"));
                    }
                    // Used over the next doStep only: the outputs now do not depend on it.
                    setup.a_in_der = *value;
                }
                Source::NaturalPeriod
                | Source::Output(_)
                | Source::Time
                | Source::ContinuousState(_)
                | Source::StateDerivative(_)
                | Source::EventIndicator => {
                    let what = match var.causality {
                        Causality::Output => "an output",
                        Causality::Local if matches!(var.source, Source::ContinuousState(_)) => {
                            "a continuous state (set it with fmi2SetContinuousStates / fmi3SetContinuousStates)"
                        }
                        Causality::Local => "calculated from the state",
                        Causality::Independent => "the independent variable",
                        _ => "a calculated parameter",
                    };
                    return error(format!(
                        "variable `{}` (value reference {vr}) is {what} and cannot be set",
                        var.name
                    ));
                }
            }
        }
        if !running {
            // Before initialization ends the simulator is rebuilt on next need.
            self.setup = setup;
            self.sim = None;
            return Ok(());
        }
        debug_assert!(!fixed_changed);
        let sim = self.simulator()?;
        let mut next = sim.clone();
        let retune = retune || self.retune_pending;
        if retune {
            // Taken when the simulator is next needed (Instance::simulator). The pulse under way
            // keeps its length: a pulse_duration of 0 (T1) is pinned now, so that a state saved
            // before the retune is taken restores the same pulse.
            if setup.params.pulse_duration == 0.0 {
                setup.params.pulse_duration = next.params().effective_pulse_duration();
            }
        } else {
            let f = setup.run_params().F;
            if f != next.params().F {
                next.set_friction(f).map_err(|e| failure(run_error(&setup, e)))?;
            }
        }
        if input_changed && setup.params.excitation == Excitation::External {
            // Direct feedthrough: the outputs at the current time see the new input at once.
            next.set_base_acceleration(setup.a_in)
                .map_err(|e| failure(e.to_string()))?;
        }
        self.sim = Some(next);
        self.setup = setup;
        self.retune_pending = retune;
        Ok(())
    }

    /// fmi2SetRealInputDerivatives for `a_in` (order 1 only): the input ramps over the next step
    /// (FMI 3.0 sets the same slope through the input `der(a_in)`).
    pub fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> CallResult {
        if vr != crate::variables::VR_A_IN {
            return error(format!(
                "value reference {vr} is not the input `a_in`: only its derivative can be set"
            ));
        }
        if order != 1 {
            return error(format!(
                "derivative order {order} of `a_in` is not supported (only 1: the input ramps linearly over the step)"
            ));
        }
        if !value.is_finite() {
            return error(format!("derivative of `a_in` = {value} rejected: it must be finite"));
        }
        self.setup.a_in_der = value;
        Ok(())
    }

    /// fmi2DoStep / fmi3DoStep: advances exactly from `t` by `dt` (s), through every stick-slip
    /// transition, or (FMI 3.0 with `earlyReturnAllowed` and `early_return_at_events`) up to the
    /// first one only.
    pub fn do_step(&mut self, t: f64, dt: f64) -> CallResult<StepResult> {
        if !(dt.is_finite() && dt > 0.0) {
            return error(format!(
                "communicationStepSize = {dt} rejected: it must be finite and > 0"
            ));
        }
        let now = self.time();
        let tol = TIME_TOLERANCE * now.abs().max(dt).max(1e-3);
        if !t.is_finite() || (t - now).abs() > tol {
            return error(format!(
                "currentCommunicationPoint = {t} s but the instance is at time {now} s \
                 (difference {:e} s, tolerance {tol:e} s)",
                t - now
            ));
        }
        if let Some(stop) = self.setup.stop_time {
            if now + dt > stop + tol {
                return error(format!(
                    "a step of {dt} s from {now} s would end at {} s, past the stop time {stop} s",
                    now + dt
                ));
            }
        }
        // The internal steps divide the first communication step (as the native backend's
        // divide its output interval), so an importer stepping like the native backend
        // reproduces it bit for bit; any other step is exact as well.
        let at_start = self.sim.as_ref().is_none_or(|s| s.time() == 0.0);
        if at_start && self.setup.h != Some(dt) {
            let mut setup = self.setup.clone();
            setup.h = Some(dt);
            let sim =
                build(&setup, None).map_err(|(status, e)| (status, format!("communicationStepSize = {dt} s: {e}")))?;
            self.sim = Some(sim);
            self.setup = setup;
        }
        let (a0, der) = (self.setup.a_in, self.setup.a_in_der);
        let early = self.version == Version::Fmi3 && self.early_return_allowed && self.setup.early_return;
        let params = self.setup.params;
        let sim = self.simulator()?;
        let events0 = sim.state().events;
        let failed = |e: StepError| {
            let why = match (e, Work::of(&params, dt)) {
                (StepError::TooLong, Ok(work)) => format!("{e}: {work}"),
                _ => e.to_string(),
            };
            failure(format!("step of {dt} s at t = {now} s: {why}"))
        };
        let (advanced, early_return) = if early {
            let adv = sim.advance_until_event(dt, a0, a0 + der * dt).map_err(failed)?;
            (adv.advanced, adv.event.is_some() && adv.advanced < dt)
        } else {
            sim.advance(dt, a0, a0 + der * dt).map_err(failed)?;
            (dt, false)
        };
        let events = sim.state().events - events0;
        self.setup.a_in = a0 + der * advanced;
        Ok(StepResult { events, early_return })
    }

    /// Everything an FMU state holds.
    pub fn save(&self) -> Saved {
        Saved {
            setup: self.setup.clone(),
            sim: self.sim.as_ref().map(|s| s.state()),
        }
    }

    /// Restores an FMU state (checked like deserialized bytes; nothing changes on error).
    pub fn restore(&mut self, saved: &Saved) -> CallResult {
        let running = self.running();
        let sim = match &saved.sim {
            Some(s) => Some(build(&saved.setup, Some(s))?),
            None if running => return error(
                "the FMU state was saved before initialization ended and cannot be restored into a running instance",
            ),
            None => None,
        };
        self.setup = saved.setup.clone();
        self.sim = sim;
        self.retune_pending = false;
        Ok(())
    }

    /// Is `p` a snapshot this instance handed out and has not freed?
    pub fn owns(&self, p: *mut Snapshot) -> bool {
        !p.is_null() && self.snapshots.contains(&p)
    }
}

/// What [`Instance::do_step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepResult {
    /// Stick-slip transitions in the step.
    pub events: u32,
    /// The step stopped at a transition before its end (FMI 3.0 early return).
    pub early_return: bool,
}

fn check_type(var: &Variable, kind: Kind, version: Version) -> CallResult {
    let is = match var.ty {
        Type::Real => Kind::Real,
        Type::Integer(_) => Kind::Integer,
        Type::Boolean => Kind::Boolean,
    };
    if is != kind {
        let (article, name) = match (is, version) {
            (Kind::Real, Version::Fmi2) => ("a", "Real"),
            (Kind::Real, Version::Fmi3) => ("a", "Float64"),
            (Kind::Integer, Version::Fmi2) => ("an", "Integer"),
            (Kind::Integer, Version::Fmi3) => ("an", "Int32"),
            (Kind::Boolean, _) => ("a", "Boolean"),
        };
        let prefix = match version {
            Version::Fmi2 => "fmi2",
            Version::Fmi3 => "fmi3",
        };
        return error(format!(
            "variable `{}` (value reference {}) is {article} {name}; use {prefix}Get/Set{name}",
            var.name, var.vr
        ));
    }
    Ok(())
}

/// 64-bit FNV-1a: the serialized state's checksum, over everything before it. Public so that
/// a fuzzer can re-seal a mutated state and reach the checks behind the checksum.
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Serializes a snapshot: `FISO`, format version (u16 LE), postcard(guid, data), FNV-1a-64 (LE).
pub fn serialize(saved: &Saved, token: &str) -> CallResult<Vec<u8>> {
    let payload = postcard::to_allocvec(&Serialized {
        guid: token.to_string(),
        saved: saved.clone(),
    })
    .map_err(|e| failure(format!("cannot serialize the FMU state: {e}")))?;
    let mut out = Vec::with_capacity(payload.len() + 14);
    out.extend_from_slice(STATE_MAGIC);
    out.extend_from_slice(&STATE_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&payload);
    let sum = checksum(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    Ok(out)
}

/// Parses bytes made by [`serialize`] with the same `token`; anything else is rejected with the reason.
pub fn deserialize(bytes: &[u8], token: &str) -> CallResult<Saved> {
    let bad = |why: String| failure(format!("serialized FMU state rejected: {why}"));
    if bytes.len() < 14 {
        return Err(bad(format!("{} bytes is shorter than the 14-byte frame", bytes.len())));
    }
    if &bytes[..4] != STATE_MAGIC {
        return Err(bad(
            "it does not start with the FrictionIsolator state marker `FISO`".into()
        ));
    }
    let version = u16::from_le_bytes([bytes[4], bytes[5]]);
    if version != STATE_FORMAT_VERSION {
        return Err(bad(format!(
            "format version {version}, this FMU reads version {STATE_FORMAT_VERSION}"
        )));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let expected = u64::from_le_bytes(sum.try_into().unwrap_or([0; 8]));
    if checksum(body) != expected {
        return Err(bad("checksum mismatch: the bytes are corrupt or truncated".into()));
    }
    let (s, rest): (Serialized, _) =
        postcard::take_from_bytes(&body[6..]).map_err(|e| bad(format!("cannot decode: {e}")))?;
    if !rest.is_empty() {
        return Err(bad(format!("{} trailing bytes", rest.len())));
    }
    if s.guid != token {
        return Err(bad(format!(
            "it was saved by an FMU interface with token {}, this one is {token}",
            s.guid
        )));
    }
    let setup = &s.saved.setup;
    setup
        .params
        .validate()
        .map_err(|e| bad(format!("invalid parameters: {e}")))?;
    if let Some(h) = setup.h {
        if !(h.is_finite() && h > 0.0) {
            return Err(bad(format!("invalid nominal step {h}")));
        }
    }
    if !(setup.a_in.is_finite() && setup.a_in_der.is_finite() && setup.start_time.is_finite()) {
        return Err(bad("non-finite input or start time".into()));
    }
    if !(setup.f_command.is_finite() && setup.f_command >= 0.0) {
        return Err(bad(format!("invalid F_command {}", setup.f_command)));
    }
    Ok(s.saved)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inst() -> Instance {
        Instance::new(
            "t".into(),
            Box::new(|_, _, _| {}),
            Version::Fmi2,
            Interface::CoSimulation,
        )
    }

    #[test]
    fn state_sets() {
        let s = States::of(&[State::Instantiated, State::Error]);
        assert!(s.contains(State::Error) && s.contains(State::Instantiated) && !s.contains(State::StepComplete));
        assert!(State::ALL.iter().all(|x| States::ANY.contains(*x)));
        assert_eq!(States::from(State::Terminated), States::of(&[State::Terminated]));
        let get = States::of(&[
            State::InitializationMode,
            State::StepComplete,
            State::Terminated,
            State::Error,
        ]);
        assert_eq!(
            inst().check_state("fmi2GetReal", get).unwrap_err().1,
            "fmi2GetReal: illegal call sequence: the instance is in state Instantiated, \
             allowed only in InitializationMode, StepComplete, Terminated, Error"
        );
    }

    #[test]
    fn a_run_longer_than_the_end_of_time_is_refused_at_setup_and_at_the_step() {
        let mut i = inst();
        let (_, msg) = i.setup_experiment(5.0, Some(5.0 + 2e12)).unwrap_err();
        assert!(msg.contains("a run lasts at most 1e12 s"), "{msg}");
        i.setup_experiment(5.0, Some(5.0 + 1e12)).unwrap();
        i.setup_experiment(5.0, None).unwrap();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        let mut state = i.save();
        let sim_state = state.sim.as_mut().unwrap();
        sim_state.t = MAX_TIME - 0.005;
        i.restore(&state).unwrap();
        let (_, msg) = i.do_step(5.0 + MAX_TIME - 0.005, 0.01).unwrap_err();
        assert!(msg.contains("past 1e12 s"), "{msg}");
    }

    fn vr(name: &str) -> u32 {
        crate::variables::by_name(name).unwrap().vr
    }

    fn running(params: &[(&str, f64)]) -> Instance {
        let mut i = inst();
        for (name, value) in params {
            let kind = match crate::variables::by_name(name).unwrap().ty {
                Type::Integer(_) => Kind::Integer,
                _ => Kind::Real,
            };
            i.set_many(&[vr(name)], &[*value], kind).unwrap();
        }
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        i
    }

    fn get(i: &mut Instance, name: &str) -> f64 {
        let mut v = [0.0];
        i.get_many(&[vr(name)], &mut v, Kind::Real).unwrap();
        v[0]
    }

    /// Tunable parameters set in separate calls are taken together at the next step, which
    /// goes on as the core's retune does; the pulse keeps the length it started with.
    #[test]
    fn physical_parameters_change_between_steps() {
        let mut i = running(&[("c1", 0.05)]);
        let p = i.setup.params;
        let mut core = Simulator::<f64>::new(&p, 0.01).unwrap();
        for k in 0..100 {
            i.do_step(k as f64 * 0.01, 0.01).unwrap();
            core.step().unwrap();
        }
        // k1 in one call, m1 and c2 in another: taken together at the next step.
        i.set_many(&[vr("k1")], &[4.0], Kind::Real).unwrap();
        i.set_many(&[vr("m1"), vr("c2")], &[2.0, 0.01], Kind::Real).unwrap();
        let t1 = p.first_natural_period().unwrap();
        core.retune(&Params {
            k1: 4.0,
            m1: 2.0,
            c2: 0.01,
            ..p
        })
        .unwrap();
        for k in 100..200 {
            i.do_step(k as f64 * 0.01, 0.01).unwrap();
            core.step().unwrap();
        }
        assert_eq!(i.sim.as_ref().unwrap().outputs(), core.outputs());
        assert_eq!(get(&mut i, "k1"), 4.0);
        assert_eq!(get(&mut i, "pulse_duration"), t1, "pinned to the pulse under way");
    }

    /// A combination refused at the step names the reason, and the parameters are back to
    /// those the run has, so that the next step works.
    #[test]
    fn a_refused_combination_goes_back_to_the_parameters_before() {
        let mut i = running(&[("friction_law", 2.0), ("smoothing", 10.0)]);
        i.do_step(0.0, 0.01).unwrap();
        // The smoothed law on a 1e8 times lighter mass: too much work per step.
        i.set_many(&[vr("m2")], &[1e-9], Kind::Real).unwrap();
        let (_, msg) = i.do_step(0.01, 0.01).unwrap_err();
        assert!(
            msg.contains("refused and back to their values before") && msg.contains("too much work per step"),
            "{msg}"
        );
        assert_eq!(get(&mut i, "m2"), 0.1);
        i.do_step(0.01, 0.01).unwrap();
        // Fixed parameters are refused at once, and the message lists the tunable ones.
        let (_, msg) = i.set_many(&[vr("excitation")], &[0.0], Kind::Integer).unwrap_err();
        assert!(
            msg.contains("`excitation` is fixed") && msg.contains("m1, m2, k1, k2, c1, c2, F"),
            "{msg}"
        );
    }

    /// With friction_source = 1 the friction force follows the input F_command, as the core's
    /// set_friction does at the same points; the parameter F is kept but not used.
    #[test]
    fn the_friction_command_drives_the_friction_force() {
        let mut i = inst();
        i.set_many(&[vr("friction_source")], &[1.0], Kind::Integer).unwrap();
        i.set_many(&[vr("F_command"), vr("configuration")], &[1.5, 1.0], Kind::Real)
            .unwrap_err(); // configuration is an Integer: nothing of the call is taken
        i.set_many(&[vr("F_command")], &[1.5], Kind::Real).unwrap();
        i.set_many(&[vr("configuration")], &[1.0], Kind::Integer).unwrap();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        let p = Params {
            F: 1.5,
            ..i.setup.params
        };
        let mut core = Simulator::<f64>::new(&p, 0.01).unwrap();
        for k in 0..400 {
            if k % 50 == 0 && k > 0 {
                let f = [1.0, 4.0, 6.0][k / 50 % 3];
                i.set_many(&[vr("F_command")], &[f], Kind::Real).unwrap();
                core.set_friction(f).unwrap();
                assert_eq!(i.sim.as_ref().unwrap().outputs(), core.outputs(), "at once, step {k}");
            }
            if k == 120 {
                i.set_many(&[vr("F")], &[9.0], Kind::Real).unwrap();
            }
            i.do_step(k as f64 * 0.01, 0.01).unwrap();
            core.step().unwrap();
        }
        assert_eq!(i.sim.as_ref().unwrap().outputs(), core.outputs());
        assert!(core.outputs().events > 2, "it sticks and slides");
        assert_eq!(get(&mut i, "F"), 9.0);
        let (_, msg) = i.set_many(&[vr("F_command")], &[-1.0], Kind::Real).unwrap_err();
        assert!(msg.contains("`F_command` = -1 rejected"), "{msg}");
        let (_, msg) = i.set_many(&[vr("friction_source")], &[0.0], Kind::Integer).unwrap_err();
        assert!(msg.contains("`friction_source` is fixed"), "{msg}");
    }

    /// Regression (fmu_state fuzzer, 53 runs/s): the tokens were regenerated from the whole
    /// model description at every instantiation, serialization and deserialization.
    #[test]
    fn tokens_are_computed_once() {
        for (v, token) in [(Version::Fmi2, guid()), (Version::Fmi3, instantiation_token())] {
            assert_eq!(v.token(), token);
            assert!(
                std::ptr::eq(v.token(), v.token()),
                "{v:?}: the same string, not a new one"
            );
        }
    }

    #[test]
    fn serialize_round_trip_and_rejects_garbage() {
        let mut i = inst();
        i.enter_initialization().unwrap();
        i.exit_initialization().unwrap();
        i.do_step(0.0, 0.01).unwrap();
        let g = guid();
        let bytes = serialize(&i.save(), &g).unwrap();
        assert_eq!(deserialize(&bytes, &g).unwrap(), i.save());
        assert!(deserialize(&bytes, &instantiation_token()).is_err());
        assert!(deserialize(&bytes[..bytes.len() - 1], &g).is_err());
        let mut c = bytes.clone();
        c[10] ^= 1;
        assert!(deserialize(&c, &g).is_err());
        assert!(deserialize(b"garbage garbage garbage", &g).is_err());
    }
}
