//! Model parameters: one table of names, units and defaults shared by the CLI (`--set`),
//! the FMU's variables and the firmware's Configure message.

use crate::work::{StepSetBy, Work};
use core::fmt;
use serde::{Deserialize, Serialize};

/// Which of the paper's two models is simulated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Configuration {
    /// Single-DOF benchmark (eq. 3.1): friction between mass 1 and the base.
    SingleDof = 1,
    /// Two-DOF design (eqs. 4.1–4.2): friction between mass 2 and the base.
    TwoDof = 2,
}

/// Friction law acting at the friction interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrictionLaw {
    /// Exact Coulomb stick–slip (eqs. 2.1–2.2), advanced by exact per-mode flows.
    Coulomb = 0,
    /// The paper's smoothed law F·erf(a·v), advanced by RK4 (stiff: for comparison).
    Erf = 1,
    /// F·tanh(a·v), advanced by RK4 (stiff: for comparison).
    Tanh = 2,
}

/// Source of the base acceleration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Excitation {
    /// Base acceleration `a_in` supplied by the caller at step boundaries.
    External = 0,
    /// The versed-sine displacement pulse of eqs. 3.2–3.3.
    VersedSine = 1,
}

/// All parameters, SI units. Field names are the shared parameter names.
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub configuration: Configuration,
    /// Primary (isolated) mass, kg.
    pub m1: f64,
    /// Secondary (friction) mass, kg; configuration 2 only.
    pub m2: f64,
    /// Stiffness mass 1–base, N/m.
    pub k1: f64,
    /// Stiffness mass 1–mass 2, N/m.
    pub k2: f64,
    /// Viscous damping parallel to k1, N·s/m.
    pub c1: f64,
    /// Viscous damping parallel to k2, N·s/m.
    pub c2: f64,
    /// Kinetic friction force, N.
    pub F: f64,
    /// Static over kinetic friction, Fs/F ≥ 1.
    pub static_friction_ratio: f64,
    pub friction_law: FrictionLaw,
    /// Slope parameter a of the smoothed laws, s/m.
    pub smoothing: f64,
    pub excitation: Excitation,
    /// Versed-sine amplitude u_mag, m.
    pub pulse_amplitude: f64,
    /// Pulse length T_p, s; 0 means one first natural period T1 (friction ignored).
    pub pulse_duration: f64,
    /// Largest internal step, s; 0 means automatic (half a radian of the fastest mode).
    pub max_internal_step: f64,
}

impl Params {
    /// All zero (not valid): what an unconfigured simulator reports; defaults start from it.
    pub const BLANK: Params = Params {
        configuration: Configuration::TwoDof,
        m1: 0.0,
        m2: 0.0,
        k1: 0.0,
        k2: 0.0,
        c1: 0.0,
        c2: 0.0,
        F: 0.0,
        static_friction_ratio: 0.0,
        friction_law: FrictionLaw::Coulomb,
        smoothing: 0.0,
        excitation: Excitation::VersedSine,
        pulse_amplitude: 0.0,
        pulse_duration: 0.0,
        max_internal_step: 0.0,
    };
}

impl Default for Params {
    fn default() -> Self {
        let mut p = Params::BLANK;
        for (i, info) in PARAMETERS.iter().enumerate() {
            // Defaults come from the table, so they cannot disagree with it.
            let _ = p.set_index(i, info.default);
        }
        p
    }
}

/// How a parameter's value is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    Real,
    /// An enumeration: the listed integers with their meaning.
    Enumeration(&'static [(i32, &'static str, &'static str)]),
}

/// One row of the parameter table.
#[derive(Clone, Copy, Debug)]
pub struct ParamInfo {
    pub name: &'static str,
    pub unit: &'static str,
    pub default: f64,
    pub kind: ParamKind,
    pub description: &'static str,
    /// May change during a run ([`crate::Simulator::retune`]): the isolator's physical
    /// parameters (masses, stiffnesses, dampers, friction). The configuration, the friction
    /// law, the excitation and the internal step may not.
    pub tunable: bool,
}

const CONFIGURATIONS: &[(i32, &str, &str)] = &[
    (1, "SingleDof", "single-DOF benchmark, friction on mass 1 (eq. 3.1)"),
    (2, "TwoDof", "two-DOF design, friction on mass 2 (eqs. 4.1-4.2)"),
];
const FRICTION_LAWS: &[(i32, &str, &str)] = &[
    (0, "Coulomb", "exact Coulomb stick-slip"),
    (1, "Erf", "smoothed F*erf(a*v)"),
    (2, "Tanh", "smoothed F*tanh(a*v)"),
];
const EXCITATIONS: &[(i32, &str, &str)] = &[
    (0, "External", "external base acceleration a_in"),
    (1, "VersedSine", "internal versed-sine pulse (eq. 3.2)"),
];

/// The parameter table, in value-reference order.
pub const PARAMETERS: [ParamInfo; 15] = [
    p(
        "configuration",
        "",
        2.0,
        ParamKind::Enumeration(CONFIGURATIONS),
        "1 = single-DOF benchmark, 2 = two-DOF with friction on mass 2",
    ),
    p("m1", "kg", 1.0, ParamKind::Real, "primary (isolated) mass").tunable(),
    p(
        "m2",
        "kg",
        0.1,
        ParamKind::Real,
        "secondary (friction) mass, configuration 2",
    )
    .tunable(),
    p(
        "k1",
        "N/m",
        1.0,
        ParamKind::Real,
        "stiffness between mass 1 and the base",
    )
    .tunable(),
    p("k2", "N/m", 2.5, ParamKind::Real, "stiffness between mass 1 and mass 2").tunable(),
    p("c1", "N.s/m", 0.0, ParamKind::Real, "viscous damper parallel to k1").tunable(),
    p("c2", "N.s/m", 0.0, ParamKind::Real, "viscous damper parallel to k2").tunable(),
    p("F", "N", 3.1, ParamKind::Real, "kinetic friction force").tunable(),
    p(
        "static_friction_ratio",
        "1",
        1.0,
        ParamKind::Real,
        "static over kinetic friction Fs/F, >= 1",
    )
    .tunable(),
    p(
        "friction_law",
        "",
        0.0,
        ParamKind::Enumeration(FRICTION_LAWS),
        "0 exact Coulomb stick-slip, 1 F*erf(a*v), 2 F*tanh(a*v)",
    ),
    p(
        "smoothing",
        "s/m",
        1000.0,
        ParamKind::Real,
        "slope parameter a of the smoothed friction laws",
    )
    .tunable(),
    p(
        "excitation",
        "",
        1.0,
        ParamKind::Enumeration(EXCITATIONS),
        "1 internal versed-sine pulse, 0 external base acceleration a_in",
    ),
    p(
        "pulse_amplitude",
        "m",
        10.0,
        ParamKind::Real,
        "versed-sine displacement amplitude u_mag",
    ),
    p(
        "pulse_duration",
        "s",
        0.0,
        ParamKind::Real,
        "pulse length T_p; 0 = one first natural period T1 (friction ignored)",
    ),
    p(
        "max_internal_step",
        "s",
        0.0,
        ParamKind::Real,
        "largest internal step; 0 = automatic",
    ),
];

const fn p(
    name: &'static str,
    unit: &'static str,
    default: f64,
    kind: ParamKind,
    description: &'static str,
) -> ParamInfo {
    ParamInfo {
        name,
        unit,
        default,
        kind,
        description,
        tunable: false,
    }
}

impl ParamInfo {
    const fn tunable(self) -> Self {
        ParamInfo { tunable: true, ..self }
    }
}

/// Smallest mass, kg.
pub const MIN_MASS: f64 = 1e-9;

/// Largest magnitude of any parameter value (SI units).
pub const MAX_MAGNITUDE: f64 = 1e12;

/// Index of a parameter in [`PARAMETERS`].
pub fn param_index(name: &str) -> Option<usize> {
    PARAMETERS.iter().position(|p| p.name == name)
}

/// What is wrong with a parameter value or combination.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamError {
    UnknownName,
    /// A mass below [`MIN_MASS`] (its rates would overflow).
    TooSmall {
        name: &'static str,
        value: f64,
    },
    /// Beyond [`MAX_MAGNITUDE`]: no physical isolator, and the arithmetic would overflow.
    TooLarge {
        name: &'static str,
        value: f64,
    },
    NotFinite {
        name: &'static str,
    },
    MustBePositive {
        name: &'static str,
        value: f64,
    },
    MustBeNonNegative {
        name: &'static str,
        value: f64,
    },
    /// Fs < F.
    StaticBelowKinetic {
        value: f64,
    },
    NotAnOption {
        name: &'static str,
        value: f64,
    },
    /// The parameters give no usable time scale (e.g. k1 = k2 = 0 with pulse_duration = 0, or
    /// a natural period beyond [`MAX_MAGNITUDE`] seconds).
    NoTimeScale,
    /// A step that is not > 0 and at most [`MAX_MAGNITUDE`] s.
    BadStep {
        value: f64,
    },
    /// A smoothed friction law whose stiffness (its largest rate, 1/s) would need more than
    /// `limit` RK4 sub-steps per internal step of `step` (s).
    TooStiff {
        stiffness: f64,
        step: f64,
        limit: f64,
    },
    /// A system whose fastest rate `rate` (1/s) is beyond `limit`, the fastest whose Taylor
    /// terms stay finite in the `scalar` the stepper runs in (f32: about 1e3 1/s).
    TooFastForScalar {
        rate: f64,
        limit: f64,
        scalar: &'static str,
    },
    /// A caller's step that would take more than `limit` work units (see [`crate::work`]).
    TooMuchWork {
        work: Work,
        limit: f64,
    },
    /// A parameter that is not [`ParamInfo::tunable`] was changed during a run.
    NotTunable {
        name: &'static str,
    },
    /// Parameters taken during a run ([`crate::Simulator::retune`]) under which the run's
    /// state has outputs beyond the scalar's range (a stiff spring on a mass far away).
    StateBeyondRange,
}

impl ParamError {
    /// The parameter the error is about, if one.
    pub fn name(&self) -> Option<&'static str> {
        match *self {
            ParamError::NotFinite { name }
            | ParamError::MustBePositive { name, .. }
            | ParamError::MustBeNonNegative { name, .. }
            | ParamError::NotAnOption { name, .. }
            | ParamError::TooLarge { name, .. }
            | ParamError::TooSmall { name, .. }
            | ParamError::NotTunable { name } => Some(name),
            ParamError::StaticBelowKinetic { .. } => Some("static_friction_ratio"),
            ParamError::NoTimeScale => Some("pulse_duration"),
            ParamError::TooStiff { .. } => Some("smoothing"),
            ParamError::UnknownName
            | ParamError::BadStep { .. }
            | ParamError::TooFastForScalar { .. }
            | ParamError::TooMuchWork { .. }
            | ParamError::StateBeyondRange => None,
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::UnknownName => write!(f, "unknown parameter name"),
            ParamError::TooSmall { name, value } => {
                write!(f, "parameter `{name}` must be at least {MIN_MASS:e} kg (got {value:e})")
            }
            ParamError::TooLarge { name, value } => {
                write!(f, "parameter `{name}` must be at most {MAX_MAGNITUDE:e} in magnitude (got {value:e})")
            }
            ParamError::NotFinite { name } => write!(f, "parameter `{name}` must be a finite number"),
            ParamError::MustBePositive { name, value } => write!(f, "parameter `{name}` must be > 0 (got {value})"),
            ParamError::MustBeNonNegative { name, value } => write!(f, "parameter `{name}` must be >= 0 (got {value})"),
            ParamError::StaticBelowKinetic { value } => write!(
                f,
                "parameter `static_friction_ratio` must be >= 1, static friction below kinetic friction is not physical (got {value})"
            ),
            ParamError::NotAnOption { name, value } => {
                write!(f, "parameter `{name}` has no option {value}; allowed: ")?;
                if let Some(ParamKind::Enumeration(opts)) = param_index(name).map(|i| PARAMETERS[i].kind) {
                    for (k, (v, _, d)) in opts.iter().enumerate() {
                        write!(f, "{}{v} ({d})", if k > 0 { ", " } else { "" })?;
                    }
                }
                Ok(())
            }
            ParamError::NoTimeScale => write!(
                f,
                "parameter `pulse_duration` is 0 (one natural period) but the system has no stiffness to give a period of at most {MAX_MAGNITUDE:e} s; set pulse_duration > 0"
            ),
            ParamError::BadStep { value } => {
                write!(f, "the step must be > 0 and at most {MAX_MAGNITUDE:e} s (got {value})")
            }
            ParamError::TooStiff { stiffness, step, limit } => write!(
                f,
                "the smoothed friction law is too stiff: its rate F·smoothing/m (times 2/√π for erf) is {stiffness:e} 1/s, \
                 which needs {:e} RK4 sub-steps per internal step of {step:e} s, more than {limit:e}; \
                 lower `smoothing` or `F`, or `max_internal_step`",
                libm::ceil(stiffness * step)
            ),
            ParamError::TooFastForScalar { rate, limit, scalar } => write!(
                f,
                "the system's fastest rate (natural frequency, damping, pulse) is {rate:e} 1/s, beyond the {limit:e} 1/s \
                 that {scalar} arithmetic can step (its Taylor terms would overflow); soften k1/k2, add mass, \
                 lengthen the pulse, or run in f64"
            ),
            ParamError::TooMuchWork { work, limit } => {
                write!(f, "too much work per step: {work}, more than the limit of {limit:.3e} work units per step; ")?;
                if work.stiffness > 0.0 {
                    f.write_str("lower `smoothing` or `F`, or use the exact law (friction_law = 0)")
                } else if work.step_set_by == StepSetBy::MaxInternalStep {
                    f.write_str("raise `max_internal_step` (0: automatic) or make the step shorter")
                } else {
                    let (_, names) = work.leading_term.describe(work.configuration);
                    write!(f, "make the system slower (change {names}) or the step shorter")
                }
            }
            ParamError::StateBeyondRange => f.write_str(
                "under these parameters the run's state (its displacements and velocities) has outputs beyond the \
                 arithmetic's range; change them earlier in the run, or less",
            ),
            ParamError::NotTunable { name } => write!(
                f,
                "parameter `{name}` cannot change during a run; only the masses, stiffnesses, dampers and friction \
                 ({TunableNames}) can"
            ),
        }
    }
}

impl core::error::Error for ParamError {}

/// The names of the [`ParamInfo::tunable`] parameters, comma-separated, for messages (a
/// `Display` rather than a string: the core does not allocate).
pub struct TunableNames;

impl fmt::Display for TunableNames {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, p) in PARAMETERS.iter().filter(|p| p.tunable).enumerate() {
            write!(f, "{}{}", if k > 0 { ", " } else { "" }, p.name)?;
        }
        Ok(())
    }
}

fn option<E: Copy>(name: &'static str, value: f64, opts: &[(i32, E)]) -> Result<E, ParamError> {
    opts.iter()
        .find(|(k, _)| *k as f64 == value)
        .map(|(_, e)| *e)
        .ok_or(ParamError::NotAnOption { name, value })
}

impl Params {
    /// Value of parameter `i` of [`PARAMETERS`] (enumerations as their integer).
    pub fn get_index(&self, i: usize) -> Option<f64> {
        Some(match i {
            0 => self.configuration as i32 as f64,
            1 => self.m1,
            2 => self.m2,
            3 => self.k1,
            4 => self.k2,
            5 => self.c1,
            6 => self.c2,
            7 => self.F,
            8 => self.static_friction_ratio,
            9 => self.friction_law as i32 as f64,
            10 => self.smoothing,
            11 => self.excitation as i32 as f64,
            12 => self.pulse_amplitude,
            13 => self.pulse_duration,
            14 => self.max_internal_step,
            _ => return None,
        })
    }

    /// Sets parameter `i`, checking the value on its own (ranges across parameters are
    /// checked by [`Params::validate`]). On error nothing changes.
    pub fn set_index(&mut self, i: usize, value: f64) -> Result<(), ParamError> {
        let info = PARAMETERS.get(i).ok_or(ParamError::UnknownName)?;
        let name = info.name;
        if !value.is_finite() {
            return Err(ParamError::NotFinite { name });
        }
        if value.abs() > MAX_MAGNITUDE {
            return Err(ParamError::TooLarge { name, value });
        }
        let positive = |v: f64| {
            if v > 0.0 {
                Ok(v)
            } else {
                Err(ParamError::MustBePositive { name, value: v })
            }
        };
        let mass = |v: f64| match positive(v)? {
            v if v < MIN_MASS => Err(ParamError::TooSmall { name, value: v }),
            v => Ok(v),
        };
        let non_negative = |v: f64| {
            if v >= 0.0 {
                Ok(v)
            } else {
                Err(ParamError::MustBeNonNegative { name, value: v })
            }
        };
        match i {
            0 => {
                self.configuration = option(
                    name,
                    value,
                    &[(1, Configuration::SingleDof), (2, Configuration::TwoDof)],
                )?
            }
            1 => self.m1 = mass(value)?,
            2 => self.m2 = mass(value)?,
            3 => self.k1 = non_negative(value)?,
            4 => self.k2 = non_negative(value)?,
            5 => self.c1 = non_negative(value)?,
            6 => self.c2 = non_negative(value)?,
            7 => self.F = non_negative(value)?,
            8 => {
                if value < 1.0 {
                    return Err(ParamError::StaticBelowKinetic { value });
                }
                self.static_friction_ratio = value
            }
            9 => {
                self.friction_law = option(
                    name,
                    value,
                    &[(0, FrictionLaw::Coulomb), (1, FrictionLaw::Erf), (2, FrictionLaw::Tanh)],
                )?
            }
            10 => self.smoothing = positive(value)?,
            11 => self.excitation = option(name, value, &[(0, Excitation::External), (1, Excitation::VersedSine)])?,
            12 => self.pulse_amplitude = non_negative(value)?,
            13 => self.pulse_duration = non_negative(value)?,
            14 => self.max_internal_step = non_negative(value)?,
            _ => return Err(ParamError::UnknownName),
        }
        Ok(())
    }

    /// Sets a parameter by its shared name.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        self.set_index(param_index(name).ok_or(ParamError::UnknownName)?, value)
    }

    /// Reads a parameter by its shared name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.get_index(param_index(name)?)
    }

    /// Checks every value and their combination (a `Params` built field by field,
    /// or deserialized, may hold anything).
    pub fn validate(&self) -> Result<(), ParamError> {
        let mut copy = *self;
        for i in 0..PARAMETERS.len() {
            // get_index never fails for i < len; set_index re-checks the single value.
            copy.set_index(i, self.get_index(i).unwrap_or(f64::NAN))?;
        }
        // A period beyond MAX_MAGNITUDE (k1 = 1e-300) would make the pulse's time overflow f32.
        let usable = |t: f64| t <= MAX_MAGNITUDE;
        if self.pulse_duration == 0.0 && !self.first_natural_period().is_some_and(usable) {
            return Err(ParamError::NoTimeScale);
        }
        Ok(())
    }

    /// Number of degrees of freedom (1 or 2).
    pub fn dofs(&self) -> usize {
        match self.configuration {
            Configuration::SingleDof => 1,
            Configuration::TwoDof => 2,
        }
    }

    /// Static friction force Fs = static_friction_ratio·F, N.
    pub fn static_friction(&self) -> f64 {
        self.static_friction_ratio * self.F
    }

    /// Squared undamped natural frequencies (ω², rad²/s²) of the friction-free system,
    /// ascending; configuration 1 has one (the second is returned as equal).
    pub fn natural_frequencies_squared(&self) -> (f64, f64) {
        match self.configuration {
            Configuration::SingleDof => {
                let w2 = self.k1 / self.m1;
                (w2, w2)
            }
            Configuration::TwoDof => {
                // det(K − ω²M) = 0 for M = diag(m1, m2), K = [[k1+k2, −k2], [−k2, k2]].
                let a = (self.k1 + self.k2) / self.m1;
                let d = self.k2 / self.m2;
                let b = self.k2 * self.k2 / (self.m1 * self.m2);
                let half_sum = 0.5 * (a + d);
                let disc = libm::sqrt((0.25 * (a - d) * (a - d) + b).max(0.0));
                // Smaller root without cancellation: product of roots = a·d − b = k1·k2/(m1·m2).
                let hi = half_sum + disc;
                let prod = self.k1 * self.k2 / (self.m1 * self.m2);
                let lo = if hi > 0.0 { prod / hi } else { 0.0 };
                (lo, hi)
            }
        }
    }

    /// First natural period T1 = 2π/ω1 of the undamped, friction-free system, s;
    /// `None` when ω1 = 0 (no stiffness to the base).
    pub fn first_natural_period(&self) -> Option<f64> {
        let (w2, _) = self.natural_frequencies_squared();
        if w2 > 0.0 && w2.is_finite() {
            Some(2.0 * core::f64::consts::PI / libm::sqrt(w2))
        } else {
            None
        }
    }

    /// Pulse length in effect, s (`pulse_duration`, or T1 when that is 0).
    pub fn effective_pulse_duration(&self) -> f64 {
        if self.pulse_duration > 0.0 {
            self.pulse_duration
        } else {
            self.first_natural_period().unwrap_or(0.0)
        }
    }
}
