//! The one variable table of the FMU: value references, names, types, causalities, units,
//! defaults and descriptions. It drives value-reference dispatch in the FMU's instance layer and the
//! generation of `modelDescription.xml` in [`crate::model_description`]; it is built at compile
//! time from the core's [`PARAMETERS`] and [`OUTPUTS`] so the three cannot disagree.

use isolator_core::continuous::{CONTINUOUS_STATES, STATE_COUNT};
use isolator_core::{ParamKind, OUTPUTS, PARAMETERS};

/// FMI causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    /// Model Exchange's continuous states, their derivatives and the event indicator.
    Local,
    /// The independent variable `time` (FMI 3.0 only).
    Independent,
}

/// FMI variability of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Set before initialization ends, never after.
    Fixed,
    /// May also be set between communication steps.
    Tunable,
    /// Changes only at events (piecewise constant).
    Discrete,
    Continuous,
}

/// Value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    /// A float (fmi2Real / fmi3Float64).
    Real,
    /// One of a list of options, read and written as an integer: (value, name, description).
    Integer(&'static [(i32, &'static str, &'static str)]),
    /// A Boolean (fmi3Boolean; FMI 3.0 only in this FMU).
    Boolean,
}

/// Where a variable's value lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// Parameter `i` of [`PARAMETERS`].
    Param(usize),
    /// The calculated parameter `first_natural_period`.
    NaturalPeriod,
    /// The input `a_in`.
    BaseAcceleration,
    /// The FMI 3.0 input `der(a_in)`: the slope of `a_in` over the next step.
    BaseAccelerationSlope,
    /// Output `i` of [`OUTPUTS`].
    Output(usize),
    /// The parameter `friction_source`: where the kinetic friction force comes from.
    FrictionSource,
    /// The input `F_command`: the kinetic friction force when `friction_source` = 1.
    FrictionCommand,
    /// Continuous state `k` of [`CONTINUOUS_STATES`] (Model Exchange).
    ContinuousState(usize),
    /// The time derivative of continuous state `k`.
    StateDerivative(usize),
    /// The stick-slip event indicator (Model Exchange).
    EventIndicator,
    /// The FMI 3.0 parameter `early_return_at_events`.
    EarlyReturn,
    /// The FMI 3.0 independent variable `time`.
    Time,
}

/// One model variable.
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    /// Value reference (= index in [`VARIABLES`]).
    pub vr: u32,
    pub name: &'static str,
    /// Unit symbol as in the core's tables ("" = none, "1" = dimensionless).
    pub unit: &'static str,
    /// The description in both interfaces, unless [`Variable::fmi3_description`] overrides it.
    pub description: &'static str,
    /// The FMI 3.0 interface's description where the two interfaces behave differently.
    pub fmi3_description: Option<&'static str>,
    pub ty: Type,
    pub causality: Causality,
    pub variability: Variability,
    /// Start value (parameters and the input; outputs are calculated).
    pub start: Option<f64>,
    pub source: Source,
    /// Only in the FMI 3.0 interface (the FMI 2.0 one has no early return, an implicit time and
    /// input derivatives through fmi2SetRealInputDerivatives).
    pub fmi3_only: bool,
    /// Value reference of the variable this one is the time derivative of (FMI 3.0 `derivative`).
    pub derivative: Option<u32>,
}

impl Variable {
    /// The description in the interface of FMI version `fmi3` (false: FMI 2.0).
    pub fn description(&self, fmi3: bool) -> &'static str {
        match self.fmi3_description {
            Some(d) if fmi3 => d,
            _ => self.description,
        }
    }
}

/// Number of variables: the parameters, `first_natural_period`, `a_in`, the outputs,
/// `friction_source` and `F_command`, the continuous states, their derivatives and the event
/// indicator of Model Exchange, and the three FMI 3.0-only variables
/// `early_return_at_events`, `time` and `der(a_in)` (last, so that the FMI 2.0 value references
/// and indices are those of a table without them).
pub const COUNT: usize = PARAMETERS.len() + 2 + OUTPUTS.len() + 2 + 2 * STATE_COUNT + 1 + 3;

/// Value reference of the parameter `friction_source`.
pub const VR_FRICTION_SOURCE: u32 = (PARAMETERS.len() + 2 + OUTPUTS.len()) as u32;

/// Value reference of the input `F_command`.
pub const VR_F_COMMAND: u32 = VR_FRICTION_SOURCE + 1;

/// Value reference of the first continuous state; its derivative's is `VR_STATES + STATE_COUNT`.
pub const VR_STATES: u32 = VR_F_COMMAND + 1;

/// Value reference of the event indicator `stick_slip_indicator`.
pub const VR_EVENT_INDICATOR: u32 = VR_STATES + 2 * STATE_COUNT as u32;

/// Value reference of the FMI 3.0 parameter `early_return_at_events`.
pub const VR_EARLY_RETURN: u32 = COUNT as u32 - 3;

/// Value reference of the FMI 3.0 independent variable `time`.
pub const VR_TIME: u32 = COUNT as u32 - 2;

/// Value reference of the FMI 3.0 input `der(a_in)`.
pub const VR_A_IN_SLOPE: u32 = COUNT as u32 - 1;

/// Value reference of the input `a_in`.
pub const VR_A_IN: u32 = PARAMETERS.len() as u32 + 1;

/// The variable table, in value-reference order.
pub const VARIABLES: [Variable; COUNT] = build();

const fn build() -> [Variable; COUNT] {
    let blank = Variable {
        vr: 0,
        name: "",
        unit: "",
        description: "",
        fmi3_description: None,
        ty: Type::Real,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        start: None,
        source: Source::NaturalPeriod,
        fmi3_only: false,
        derivative: None,
    };
    let mut v = [blank; COUNT];
    let mut i = 0;
    while i < PARAMETERS.len() {
        let p = &PARAMETERS[i];
        v[i] = Variable {
            vr: i as u32,
            name: p.name,
            unit: p.unit,
            description: p.description,
            fmi3_description: None,
            ty: match p.kind {
                ParamKind::Real => Type::Real,
                ParamKind::Enumeration(items) => Type::Integer(items),
            },
            causality: Causality::Parameter,
            // The isolator's physical parameters may change during a run (Simulator::retune).
            variability: if p.tunable {
                Variability::Tunable
            } else {
                Variability::Fixed
            },
            start: Some(p.default),
            source: Source::Param(i),
            fmi3_only: false,
            derivative: None,
        };
        i += 1;
    }
    let n = PARAMETERS.len();
    v[n] = Variable {
        vr: n as u32,
        name: "first_natural_period",
        unit: "s",
        description: "first natural period T1 = 2*pi/omega1 of the undamped friction-free system (0 without stiffness)",
        fmi3_description: None,
        ty: Type::Real,
        causality: Causality::CalculatedParameter,
        variability: Variability::Fixed,
        start: None,
        source: Source::NaturalPeriod,
        fmi3_only: false,
        derivative: None,
    };
    v[n + 1] = Variable {
        vr: n as u32 + 1,
        name: "a_in",
        unit: "m/s2",
        // FMI 2.0 ramps an input only through fmi2SetRealInputDerivatives; FMI 3.0 has no such
        // function, so its interface ramps with the input `der(a_in)` instead.
        description: "absolute base acceleration, used when excitation = 0: held over the next communication \
                      step, or ramped over it when its first derivative is set with fmi2SetRealInputDerivatives \
                      (a new a_in clears that derivative)",
        fmi3_description: Some(
            "absolute base acceleration, used when excitation = 0: ramps over the next communication step \
             with the slope der(a_in) (held while der(a_in) = 0, its start value)",
        ),
        ty: Type::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        start: Some(0.0),
        source: Source::BaseAcceleration,
        fmi3_only: false,
        derivative: None,
    };
    let mut k = 0;
    while k < OUTPUTS.len() {
        let o = &OUTPUTS[k];
        let j = n + 2 + k;
        // `stuck` and `events` are piecewise constant.
        let discrete = o.unit.is_empty();
        v[j] = Variable {
            vr: j as u32,
            name: o.name,
            unit: o.unit,
            description: o.description,
            fmi3_description: None,
            ty: Type::Real,
            causality: Causality::Output,
            variability: if discrete {
                Variability::Discrete
            } else {
                Variability::Continuous
            },
            start: None,
            source: Source::Output(k),
            fmi3_only: false,
            derivative: None,
        };
        k += 1;
    }
    // Semi-active control: importers drive inputs from a controller, not parameters.
    v[VR_FRICTION_SOURCE as usize] = Variable {
        vr: VR_FRICTION_SOURCE,
        name: "friction_source",
        unit: "",
        description: "0: the kinetic friction force is the parameter F; 1: it is the input F_command",
        fmi3_description: None,
        ty: Type::Integer(FRICTION_SOURCES),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        start: Some(0.0),
        source: Source::FrictionSource,
        fmi3_only: false,
        derivative: None,
    };
    v[VR_F_COMMAND as usize] = Variable {
        vr: VR_F_COMMAND,
        name: "F_command",
        unit: "N",
        description: "kinetic friction force when friction_source = 1 (semi-active control), >= 0: takes effect \
                      when set and holds over the next communication step; static friction is \
                      static_friction_ratio times it",
        fmi3_description: None,
        ty: Type::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        start: Some(0.0),
        source: Source::FrictionCommand,
        fmi3_only: false,
        derivative: None,
    };
    let mut k = 0;
    while k < STATE_COUNT {
        let (name, unit, description) = CONTINUOUS_STATES[k];
        let state = VR_STATES + k as u32;
        v[state as usize] = Variable {
            vr: state,
            name,
            unit,
            description,
            fmi3_description: None,
            ty: Type::Real,
            causality: Causality::Local,
            variability: Variability::Continuous,
            start: None,
            source: Source::ContinuousState(k),
            fmi3_only: false,
            derivative: None,
        };
        let der = state + STATE_COUNT as u32;
        v[der as usize] = Variable {
            vr: der,
            name: DERIVATIVE_NAMES[k],
            unit: DERIVATIVE_UNITS[k],
            description: "time derivative of the continuous state (Model Exchange)",
            fmi3_description: None,
            ty: Type::Real,
            causality: Causality::Local,
            variability: Variability::Continuous,
            start: None,
            source: Source::StateDerivative(k),
            fmi3_only: false,
            derivative: Some(state),
        };
        k += 1;
    }
    v[VR_EVENT_INDICATOR as usize] = Variable {
        vr: VR_EVENT_INDICATOR,
        name: "stick_slip_indicator",
        unit: "",
        description: "Model Exchange event indicator: while sliding the slip velocity in the direction of sliding \
                      (m/s), while stuck the margin Fs - |force needed to stay stuck| (N), 1 without stick-slip \
                      modes; it falls through 0 at each transition",
        fmi3_description: None,
        ty: Type::Real,
        causality: Causality::Local,
        variability: Variability::Continuous,
        start: None,
        source: Source::EventIndicator,
        fmi3_only: false,
        derivative: None,
    };
    let e = VR_EARLY_RETURN as usize;
    v[e] = Variable {
        vr: VR_EARLY_RETURN,
        name: "early_return_at_events",
        unit: "",
        description: "FMI 3.0: with earlyReturnAllowed, fmi3DoStep returns early at each stick-slip transition \
                      (earlyReturn = true, lastSuccessfulTime = the exact transition time)",
        fmi3_description: None,
        ty: Type::Boolean,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        start: Some(0.0),
        source: Source::EarlyReturn,
        fmi3_only: true,
        derivative: None,
    };
    v[e + 1] = Variable {
        vr: VR_TIME,
        name: "time",
        unit: "s",
        description: "simulation time",
        fmi3_description: None,
        ty: Type::Real,
        causality: Causality::Independent,
        variability: Variability::Continuous,
        start: None,
        source: Source::Time,
        fmi3_only: true,
        derivative: None,
    };
    // FMI 3.0 allows an input that is the derivative of another input (its `derivative`
    // attribute "signals this relationship to the importer", FMI 3.0 model variables): the FMU
    // applies it as FMI 2.0 applies fmi2SetRealInputDerivatives, over the next doStep.
    v[e + 2] = Variable {
        vr: VR_A_IN_SLOPE,
        name: "der(a_in)",
        unit: "m/s3",
        description: "FMI 3.0: slope of a_in over the next communication step, used when excitation = 0: \
                      a_in(t) = a_in + der(a_in) * (t - t_i) from the communication point t_i \
                      (set it with a_in at each point for a piecewise-linear input; 0 holds a_in)",
        fmi3_description: None,
        ty: Type::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        start: Some(0.0),
        source: Source::BaseAccelerationSlope,
        fmi3_only: true,
        derivative: Some(VR_A_IN),
    };
    v
}

/// The names of the continuous states' derivatives, `der(<state>)`.
const DERIVATIVE_NAMES: [&str; STATE_COUNT] = [
    "der(z1)",
    "der(z2)",
    "der(w1)",
    "der(w2)",
    "der(base_x)",
    "der(base_v)",
    "der(friction_work)",
];

/// Their units: the states' over seconds.
const DERIVATIVE_UNITS: [&str; STATE_COUNT] = ["m/s", "m/s", "m/s2", "m/s2", "m/s", "m/s2", "W"];

/// The options of `friction_source`.
const FRICTION_SOURCES: &[(i32, &str, &str)] = &[
    (0, "Parameter", "the kinetic friction force is the parameter F"),
    (1, "Input", "the kinetic friction force is the input F_command"),
];

/// The variable with value reference `vr`.
pub fn by_vr(vr: u32) -> Option<&'static Variable> {
    VARIABLES.get(vr as usize)
}

/// The variable named `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_core() {
        for name in ["m1", "k2", "c1", "F", "static_friction_ratio"] {
            assert_eq!(by_name(name).unwrap().variability, Variability::Tunable, "{name}");
        }
        for name in ["configuration", "excitation", "pulse_duration", "max_internal_step"] {
            assert_eq!(by_name(name).unwrap().variability, Variability::Fixed, "{name}");
        }
        assert_eq!(by_vr(VR_A_IN).unwrap().name, "a_in");
        assert_eq!(by_vr(VR_FRICTION_SOURCE).unwrap().name, "friction_source");
        assert_eq!(by_vr(VR_F_COMMAND).unwrap().name, "F_command");
        assert_eq!(by_vr(VR_EARLY_RETURN).unwrap().name, "early_return_at_events");
        for (k, (state, _, _)) in CONTINUOUS_STATES.iter().enumerate() {
            let der = by_vr(VR_STATES + (STATE_COUNT + k) as u32).unwrap();
            assert_eq!(der.name, format!("der({state})"));
            assert_eq!(by_vr(der.derivative.unwrap()).unwrap().name, *state);
        }
        assert_eq!(by_vr(VR_TIME).unwrap().name, "time");
        assert_eq!(by_vr(VR_A_IN_SLOPE).unwrap().derivative, Some(VR_A_IN));
        assert!(VARIABLES.iter().skip_while(|v| !v.fmi3_only).all(|v| v.fmi3_only));
        for (i, v) in VARIABLES.iter().enumerate() {
            assert_eq!(v.vr as usize, i);
            assert_eq!(by_name(v.name).unwrap().vr, v.vr, "duplicate name {}", v.name);
        }
    }
}
