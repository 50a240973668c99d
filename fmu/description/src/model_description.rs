//! `modelDescription.xml`, generated from [`VARIABLES`] (never hand-edited), and the guid: a
//! fingerprint of everything in it, so it changes whenever any variable, unit or capability does.

use crate::variables::{Causality, Source, Type, Variability, Variable, VARIABLES};
use isolator_core::continuous::EVENT_INDICATOR_COUNT;
use std::fmt::Write;

/// The model's name (`modelName`, and the FMU's file name).
pub const MODEL_NAME: &str = "FrictionIsolator";
/// `modelIdentifier`: the shared library's file name without extension.
pub const MODEL_IDENTIFIER: &str = "friction_isolator";

/// Log categories: (name, description). `logStatusError` and `logStatusWarning` are always
/// reported; the others only after fmi2SetDebugLogging switches them on.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logStatusError",
        "errors: illegal calls, rejected values, failed steps (always on)",
    ),
    ("logStatusWarning", "warnings (always on)"),
    ("logEvents", "stick-slip transitions found during a communication step"),
    ("logCalls", "every FMI call with its arguments"),
];

/// Default experiment: start, stop and communication step (s).
pub const DEFAULT_EXPERIMENT: (f64, f64, f64) = (0.0, 10.0, 0.01);

/// `author` of both model descriptions (and the LICENSE files' copyright holder).
pub const AUTHOR: &str = "the friction-isolator developers";

/// `copyright` of both model descriptions.
pub const COPYRIGHT: &str = "Copyright (c) the friction-isolator developers";

/// `license` of both model descriptions: the workspace's licence expression and where the
/// texts are inside the FMU.
pub fn license() -> String {
    format!(
        "{} (texts in documentation/licenses/LICENSE-MIT and documentation/licenses/LICENSE-APACHE)",
        env!("CARGO_PKG_LICENSE")
    )
}

/// What both model descriptions say the model is; each version adds how its interface differs.
const DESCRIPTION: &str = "Friction shock isolator (Ismail & Ferguson): single-DOF benchmark or two-DOF design with \
                           Coulomb stick-slip friction, versed-sine base pulse or external base acceleration";

/// The XML declaration and the `<fmiModelDescription ...>` start tag of FMI version `fmi_version`:
/// its fingerprint attribute `token_attribute` (`guid` or `instantiationToken`) holding the
/// [`GUID_PLACEHOLDER`], the attributes both versions share (description, author, version,
/// copyright, license, generationTool, variableNamingConvention), then `more_attributes`.
fn root_element(fmi_version: &str, token_attribute: &str, description: &str, more_attributes: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <fmiModelDescription fmiVersion=\"{fmi_version}\" modelName=\"{MODEL_NAME}\" {token_attribute}=\"{GUID_PLACEHOLDER}\"\n  \
         description=\"{}\"\n  author=\"{}\" version=\"{}\" copyright=\"{}\"\n  license=\"{}\"\n  \
         generationTool=\"isolator-fmu {}\" variableNamingConvention=\"flat\"{more_attributes}>\n",
        esc(description),
        esc(AUTHOR),
        env!("CARGO_PKG_VERSION"),
        esc(COPYRIGHT),
        esc(&license()),
        env!("CARGO_PKG_VERSION")
    )
}

// Direct feedthrough from the inputs `a_in` and `F_command` (what `<ModelStructure>` declares).
//
// In co-simulation an output depends on an input directly when setting the input at a
// communication point changes it at that same point, before any doStep. `Instance::set_many`
// hands a new a_in to `Simulator::set_base_acceleration` at once, which (core/src/stepper/mod.rs)
// writes it into the state's base-acceleration component and, only at t = 0 while still at
// rest, decides the breakaway again. The state is in base-relative coordinates, so from
// `Simulator::outputs`:
// - x_base, v_base, x1, v1, x2, v2: integrals of the motion; a_in reaches them only through a
//   doStep (state). Likewise peak_x1, peak_x2 and dissipated_energy, accumulated over steps.
// - a_base = a_in itself (factor 1 with excitation = 0, 0 with the internal pulse: a factor
//   fixed by a fixed parameter, dependenciesKind "fixed").
// - a1, a2 while slipping or with the smoothed laws: the spring, damper and kinetic friction
//   forces over the mass, all of relative motion: no a_in. While the friction mass sticks it
//   moves with the base, so its absolute acceleration is a_in (a1 in configuration 1, a2 in
//   configuration 2), and the force holding it, friction_force, is m·a_in minus the spring and
//   damper forces. The factor depends on the stick/slip mode, a discrete state: "discrete".
//   base_force = k1·z1 + c1·v1 − friction_force follows friction_force.
// - stuck and events: at t = 0 at rest a new a_in may turn a stick into a breakaway (counted as
//   an event at t = 0) or back: a threshold, "dependent". Later the mode changes only in steps.
// `der(a_in)` (FMI 3.0) acts only over the next doStep: no output depends on it directly.
//
// A new F_command (with friction_source = 1) goes to `Simulator::set_friction` at once: while
// sliding the friction force is ∓F_command (a factor of the mode), with a smoothed law
// −F_command·g(a·v) (a factor that moves with the velocity: so "dependent" for every law), and
// with it a1 (configuration 1), a2 (configuration 2) and base_force; a stuck mass breaks loose
// at once when the new static friction cannot hold it, which changes stuck and events
// ("dependent").

/// The inputs the output named `name` depends on directly, each with its dependenciesKind
/// (empty: it depends on the inputs only through the state).
pub fn feedthrough(name: &str) -> &'static [(&'static str, &'static str)] {
    match name {
        "a_base" => &[("a_in", "fixed")],
        "a1" | "a2" | "friction_force" | "base_force" => &[("a_in", "discrete"), ("F_command", "dependent")],
        "stuck" | "events" => &[("a_in", "dependent"), ("F_command", "dependent")],
        _ => &[],
    }
}

// Dependencies on the continuous states (Model Exchange, `core/src/stepper/continuous.rs`),
// the union over the modes and configurations, all of kind "dependent":
// - x1 = z1 + x_base and x2 = z2 + x_base, v1 = w1 + v_base, v2 = w2 + v_base, where the
//   base's motion is the states base_x, base_v with the external input (the pulse's is a
//   function of time); dissipated_energy is friction_work.
// - the accelerations and forces come from the mode's matrix row: every relative state (while
//   stuck, f_req = r·x; while sliding, the springs and dampers).
// - der(z) = w, der(base_x) = base_v, der(friction_work) = −friction_force·w (the friction
//   mass's w), der(w1), der(w2) as the accelerations.
// The peaks, stuck and events change only at accepted points and events.

/// The continuous states the output or state derivative `name` depends on directly.
pub fn state_dependencies(name: &str) -> &'static [&'static str] {
    const MOTION: &[&str] = &["z1", "z2", "w1", "w2"];
    match name {
        "x_base" => &["base_x"],
        "v_base" => &["base_v"],
        "x1" => &["z1", "base_x"],
        "x2" => &["z2", "base_x"],
        "v1" => &["w1", "base_v"],
        "v2" => &["w2", "base_v"],
        "dissipated_energy" => &["friction_work"],
        "a1" | "a2" | "friction_force" | "base_force" => MOTION,
        "der(z1)" => &["w1"],
        "der(z2)" => &["w2"],
        "der(base_x)" => &["base_v"],
        "der(w1)" | "der(w2)" | "der(friction_work)" => MOTION,
        _ => &[],
    }
}

/// The inputs a state derivative depends on directly: the base acceleration drives the
/// relative motion and the base velocity; the friction command the relative motion and the work.
pub fn derivative_feedthrough(name: &str) -> &'static [(&'static str, &'static str)] {
    match name {
        "der(w1)" | "der(w2)" | "der(friction_work)" => &[("a_in", "dependent"), ("F_command", "dependent")],
        "der(base_v)" => &[("a_in", "dependent")],
        _ => &[],
    }
}

/// Is `v` a continuous state, or a state's derivative (Model Exchange)?
pub fn is_state_or_derivative(v: &Variable) -> bool {
    matches!(v.source, Source::ContinuousState(_) | Source::StateDerivative(_))
}

/// Parameters the versed-sine pulse's acceleration at t = 0 depends on (its amplitude and
/// duration, which defaults to T1, hence the masses, stiffnesses and configuration), and a_in.
const PULSE_START: &[&str] = &[
    "configuration",
    "m1",
    "m2",
    "k1",
    "k2",
    "excitation",
    "pulse_amplitude",
    "pulse_duration",
    "a_in",
];

/// The stick-or-breakaway decision at t = 0 adds the friction law and forces.
const FRICTION_START: &[&str] = &[
    "F",
    "static_friction_ratio",
    "friction_law",
    "friction_source",
    "F_command",
];

/// The knowns (parameters and inputs, by name) an initial unknown depends on, or None for all.
///
/// After initialization the model is at rest at t = 0: relative displacements and velocities,
/// the base's displacement and velocity (the versed sine starts at zero, the external base at
/// rest), the peaks and the dissipated energy are all zero whatever the parameters. What is
/// not zero comes from the base acceleration at t = 0 ([`PULSE_START`]): a_base itself, and
/// whether the friction mass sticks with it or breaks away ([`FRICTION_START`]), which sets
/// a1, a2, friction_force, stuck and events. Dampers act on velocities (zero), the smoothed
/// laws on the slip velocity (zero), so c1, c2, smoothing and max_internal_step do not enter.
pub fn initial_dependencies(v: &Variable) -> Option<Vec<&'static str>> {
    if v.causality == Causality::CalculatedParameter {
        // T1 of the undamped friction-free system.
        return Some(vec!["configuration", "m1", "m2", "k1", "k2"]);
    }
    Some(match v.name {
        "a_base" => PULSE_START.to_vec(),
        // base_force = k1·z1 + c1·v1 − friction_force, and z1 = v1 = 0 at rest.
        "a1" | "a2" | "friction_force" | "base_force" | "stuck" | "events" => [PULSE_START, FRICTION_START].concat(),
        "x_base" | "v_base" | "x1" | "v1" | "x2" | "v2" | "peak_x1" | "peak_x2" | "dissipated_energy" => vec![],
        // Model Exchange: the states start at rest and at 0; so do their derivatives but the
        // accelerations (as a1, a2) and the base's (as a_base).
        "der(w1)" | "der(w2)" => [PULSE_START, FRICTION_START].concat(),
        "der(base_v)" => PULSE_START.to_vec(),
        _ if is_state_or_derivative(v) => vec![],
        _ => return None,
    })
}

/// SI base-unit exponents (kg, m, s) of every unit symbol the core's tables use.
pub fn base_unit(unit: &str) -> Option<(i32, i32, i32)> {
    Some(match unit {
        "1" => (0, 0, 0),
        "kg" => (1, 0, 0),
        "m" => (0, 1, 0),
        "s" => (0, 0, 1),
        "m/s" => (0, 1, -1),
        "m/s2" => (0, 1, -2),
        "m/s3" => (0, 1, -3),
        "N" => (1, 1, -2),
        "N/m" => (1, 0, -2),
        "N.s/m" => (1, 0, -1),
        "J" => (1, 2, -2),
        "W" => (1, 2, -3),
        "s/m" => (0, -1, 1),
        _ => return None,
    })
}

/// Escapes text for an XML attribute.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `causality` of `v` as the model descriptions write it.
pub fn causality(v: &Variable) -> &'static str {
    match v.causality {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// `variability` of `v` as the model descriptions write it.
pub fn variability(v: &Variable) -> &'static str {
    match v.variability {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// `initial` as the standard requires it for each causality (None: no attribute, inputs).
pub fn initial(v: &Variable) -> Option<&'static str> {
    match v.causality {
        Causality::Parameter => Some("exact"),
        Causality::CalculatedParameter | Causality::Output | Causality::Local => Some("calculated"),
        Causality::Input | Causality::Independent => None,
    }
}

/// The variables of the FMI 2.0 interface (the FMI 3.0 one has all of [`VARIABLES`]).
pub fn fmi2_variables() -> impl Iterator<Item = &'static Variable> {
    fmi2_subset(&VARIABLES)
}

/// The variables of `table` the FMI 2.0 interface has.
fn fmi2_subset(table: &[Variable]) -> impl Iterator<Item = &Variable> {
    table.iter().filter(|v| !v.fmi3_only)
}

/// Units used by `variables`, in first-use order.
fn units<'a>(variables: impl Iterator<Item = &'a Variable>) -> Vec<&'static str> {
    let mut u: Vec<&str> = vec![];
    for v in variables.filter(|v| !v.unit.is_empty()) {
        if !u.contains(&v.unit) {
            u.push(v.unit);
        }
    }
    u
}

/// 1-based indices (in ModelVariables) of the outputs and of the initial unknowns
/// (outputs, calculated parameters, states and state derivatives, all with initial = calculated).
pub fn model_structure() -> (Vec<usize>, Vec<usize>) {
    model_structure_of(&VARIABLES)
}

fn model_structure_of(table: &[Variable]) -> (Vec<usize>, Vec<usize>) {
    let outputs = fmi2_subset(table)
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let initial = fmi2_subset(table)
        .enumerate()
        .filter(|(_, v)| is_initial_unknown(v))
        .map(|(i, _)| i + 1)
        .collect();
    (outputs, initial)
}

/// Is `v` an initial unknown: an output, a calculated parameter, a continuous state or a
/// state derivative (all have initial = calculated)?
fn is_initial_unknown(v: &Variable) -> bool {
    matches!(v.causality, Causality::Output | Causality::CalculatedParameter) || is_state_or_derivative(v)
}

/// The state derivatives of `table`, in table order.
fn derivatives(table: &[Variable]) -> impl Iterator<Item = &Variable> {
    table.iter().filter(|v| matches!(v.source, Source::StateDerivative(_)))
}

/// 128-bit FNV-1a fingerprint of `text` as a guid `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
pub fn fingerprint(text: &str) -> String {
    const PRIME: u128 = 0x0000000001000000000000000000013B;
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in text.bytes() {
        h ^= b as u128;
        h = h.wrapping_mul(PRIME);
    }
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}

const GUID_PLACEHOLDER: &str = "@GUID@";

/// The FMI 2.0 interface's guid (hash of the model description without its guid).
pub fn guid() -> String {
    fingerprint(&fmi2_template(&VARIABLES))
}

/// The FMI 2.0 `modelDescription.xml`.
pub fn fmi2_model_description() -> String {
    with_fingerprint(fmi2_template(&VARIABLES))
}

/// `template` with its [`GUID_PLACEHOLDER`] replaced by the template's [`fingerprint`].
fn with_fingerprint(template: String) -> String {
    template.replace(GUID_PLACEHOLDER, &fingerprint(&template))
}

/// `<UnitDefinitions>` of the units `units`.
fn unit_definitions(units: &[&str]) -> String {
    let mut x = String::from("  <UnitDefinitions>\n");
    for u in units {
        let (kg, m, s) = base_unit(u).unwrap_or_else(|| panic!("unit `{u}` has no SI base-unit exponents"));
        let mut attrs = String::new();
        for (name, e) in [("kg", kg), ("m", m), ("s", s)] {
            if e != 0 {
                let _ = write!(attrs, " {name}=\"{e}\"");
            }
        }
        let _ = writeln!(
            x,
            "    <Unit name=\"{}\">\n      <BaseUnit{attrs}/>\n    </Unit>",
            esc(u)
        );
    }
    x.push_str("  </UnitDefinitions>\n");
    x
}

/// `<LogCategories>` and `<DefaultExperiment>` (the same in FMI 2.0 and 3.0).
fn log_categories_and_experiment() -> String {
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    let mut x = String::from("  <LogCategories>\n");
    for (name, d) in LOG_CATEGORIES {
        let _ = writeln!(x, "    <Category name=\"{name}\" description=\"{}\"/>", esc(d));
    }
    x.push_str("  </LogCategories>\n");
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"{start}\" stopTime=\"{stop}\" stepSize=\"{step}\"/>"
    );
    x
}

/// The FMI 2.0 model description of the variable table `table`, its guid still a placeholder.
fn fmi2_template(table: &[Variable]) -> String {
    let mut x = root_element(
        "2.0",
        "guid",
        &format!("{DESCRIPTION}, exact stepper"),
        &format!(" numberOfEventIndicators=\"{EVENT_INDICATOR_COUNT}\""),
    );
    let _ = writeln!(
        x,
        "  <ModelExchange modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" \
         completedIntegratorStepNotNeeded=\"false\"\n    \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\"\n    \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"/>"
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" \
         canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"true\" maxOutputDerivativeOrder=\"0\"\n    \
         canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" canNotUseMemoryManagementFunctions=\"true\"\n    \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"/>"
    );
    x.push_str(&unit_definitions(&units(fmi2_subset(table))));
    x.push_str(&log_categories_and_experiment());
    x.push_str("  <ModelVariables>\n");
    for (i, v) in fmi2_subset(table).enumerate() {
        let _ = write!(
            x,
            "    <!-- {} --><ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
            i + 1,
            v.name,
            v.vr,
            esc(v.description(false)),
            causality(v),
            variability(v)
        );
        if let Some(init) = initial(v) {
            let _ = write!(x, " initial=\"{init}\"");
        }
        x.push_str(">\n      ");
        let start = v.start.map(|s| format!(" start=\"{s}\"")).unwrap_or_default();
        match v.ty {
            Type::Real => {
                let unit = if v.unit.is_empty() {
                    String::new()
                } else {
                    format!(" unit=\"{}\"", esc(v.unit))
                };
                // FMI 2.0 names the state by its 1-based index (the FMI 2.0 table's order).
                let derivative = v
                    .derivative
                    .map(|d| format!(" derivative=\"{}\"", fmi2_index(table, VARIABLES[d as usize].name)))
                    .unwrap_or_default();
                let _ = writeln!(x, "<Real{unit}{start}{derivative}/>");
            }
            Type::Integer(items) => {
                // Integer rather than Enumeration: libcosim and ecos ignore FMI 2.0 enumerations.
                let min = items.iter().map(|i| i.0).min().unwrap_or(0);
                let max = items.iter().map(|i| i.0).max().unwrap_or(0);
                let _ = writeln!(x, "<Integer min=\"{min}\" max=\"{max}\"{start}/>");
            }
            Type::Boolean => {
                let start = v.start.map(|s| format!(" start=\"{}\"", s != 0.0)).unwrap_or_default();
                let _ = writeln!(x, "<Boolean{start}/>");
            }
        }
        x.push_str("    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let (outputs, initial) = model_structure_of(table);
    let index = |name: &str| fmi2_index(table, name).to_string();
    for i in outputs {
        let attrs = output_dependencies(fmi2_variable(table, i), index);
        let _ = writeln!(x, "      <Unknown index=\"{i}\"{attrs}/>");
    }
    x.push_str("    </Outputs>\n    <Derivatives>\n");
    for v in derivatives(table) {
        let i = fmi2_index(table, v.name);
        let _ = writeln!(x, "      <Unknown index=\"{i}\"{}/>", output_dependencies(v, index));
    }
    x.push_str("    </Derivatives>\n    <InitialUnknowns>\n");
    for i in initial {
        let attrs = initial_dependencies_attribute(fmi2_variable(table, i), index);
        let _ = writeln!(x, "      <Unknown index=\"{i}\"{attrs}/>");
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

/// The FMI 2.0 variable of `table` with 1-based ModelVariables index `i`.
fn fmi2_variable(table: &[Variable], i: usize) -> &Variable {
    fmi2_subset(table).nth(i - 1).expect("ModelStructure index")
}

/// 1-based ModelVariables index of the FMI 2.0 variable `name` of `table`.
fn fmi2_index(table: &[Variable], name: &str) -> usize {
    1 + fmi2_subset(table)
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no FMI 2.0 variable `{name}`"))
}

/// ` dependencies=".." dependenciesKind=".."` of an output or a state derivative: the
/// continuous states ([`state_dependencies`], kind "dependent") and the inputs
/// ([`feedthrough`], [`derivative_feedthrough`]) it depends on directly, named by `id`, the
/// version's way to refer to a variable.
fn output_dependencies(v: &Variable, id: impl Fn(&str) -> String) -> String {
    let known = direct_dependencies(v.name);
    if known.is_empty() {
        return " dependencies=\"\"".into();
    }
    let ids: Vec<String> = known.iter().map(|(k, _)| id(k)).collect();
    let kinds: Vec<&str> = known.iter().map(|(_, kind)| *kind).collect();
    format!(
        " dependencies=\"{}\" dependenciesKind=\"{}\"",
        ids.join(" "),
        kinds.join(" ")
    )
}

/// The knowns (states, then inputs) the output or state derivative `name` depends on
/// directly, each with its dependenciesKind.
pub fn direct_dependencies(name: &str) -> Vec<(&'static str, &'static str)> {
    let states = state_dependencies(name).iter().map(|s| (*s, "dependent"));
    states
        .chain(feedthrough(name).iter().copied())
        .chain(derivative_feedthrough(name).iter().copied())
        .collect()
}

/// ` dependencies=".."` of an initial unknown ([`initial_dependencies`]; no attribute: all).
fn initial_dependencies_attribute(v: &Variable, id: impl Fn(&str) -> String) -> String {
    initial_dependencies(v).map_or_else(String::new, |names| {
        let ids: Vec<String> = names.iter().map(|n| id(n)).collect();
        format!(" dependencies=\"{}\"", ids.join(" "))
    })
}

/// The FMI 3.0 interface's instantiationToken (hash of the model description without it).
pub fn instantiation_token() -> String {
    fingerprint(&fmi3_template(&VARIABLES))
}

/// The FMI 3.0 `modelDescription.xml`: the same variable table (plus `early_return_at_events`
/// and the independent `time`), Float64 / Int32 / Boolean types, ModelStructure by value reference.
pub fn fmi3_model_description() -> String {
    with_fingerprint(fmi3_template(&VARIABLES))
}

/// Whether fmi3DoStep may return early (it does with earlyReturnAllowed and the parameter
/// `early_return_at_events`); the FMU has no event mode.
pub const FMI3_HAS_EVENT_MODE: bool = false;

/// The FMI 3.0 model description of the variable table `table`, its token still a placeholder.
fn fmi3_template(table: &[Variable]) -> String {
    let mut x = root_element(
        "3.0",
        "instantiationToken",
        &format!(
            "{DESCRIPTION} (ramped with der(a_in)), exact stepper; optional early return at stick-slip transitions"
        ),
        "",
    );
    let _ = writeln!(
        x,
        "  <ModelExchange modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\"\n    \
         canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
         providesAdjointDerivatives=\"true\"\n    \
         needsCompletedIntegratorStep=\"true\" providesEvaluateDiscreteStates=\"false\"/>"
    );
    let _ = writeln!(
        x,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\"\n    \
         canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
         providesAdjointDerivatives=\"true\"\n    \
         canHandleVariableCommunicationStepSize=\"true\" maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\"\n    \
         mightReturnEarlyFromDoStep=\"true\" canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"{FMI3_HAS_EVENT_MODE}\" \
         providesEvaluateDiscreteStates=\"false\"/>"
    );
    let units = units(table.iter());
    x.push_str(&unit_definitions(&units));
    // Units through one Float64Type per unit (declaredType): the standard's other way, and
    // the one fmi-rs 0.8 reads (its Float64 variables have no `unit` attribute).
    x.push_str("  <TypeDefinitions>\n");
    for u in &units {
        let _ = writeln!(x, "    <Float64Type name=\"{}\" unit=\"{}\"/>", esc(u), esc(u));
    }
    x.push_str("  </TypeDefinitions>\n");
    x.push_str(&log_categories_and_experiment());
    x.push_str("  <ModelVariables>\n");
    for v in table {
        let (element, attrs) = match v.ty {
            Type::Real => {
                let unit = if v.unit.is_empty() {
                    String::new()
                } else {
                    format!(" declaredType=\"{}\"", esc(v.unit))
                };
                let start = v.start.map(|s| format!(" start=\"{s}\"")).unwrap_or_default();
                let derivative = v.derivative.map(|d| format!(" derivative=\"{d}\"")).unwrap_or_default();
                ("Float64", format!("{unit}{start}{derivative}"))
            }
            Type::Integer(items) => {
                // Int32 rather than Enumeration, as in the FMI 2.0 interface.
                let min = items.iter().map(|i| i.0).min().unwrap_or(0);
                let max = items.iter().map(|i| i.0).max().unwrap_or(0);
                let start = v.start.map(|s| format!(" start=\"{s}\"")).unwrap_or_default();
                ("Int32", format!(" min=\"{min}\" max=\"{max}\"{start}"))
            }
            Type::Boolean => {
                let start = v.start.map(|s| format!(" start=\"{}\"", s != 0.0)).unwrap_or_default();
                ("Boolean", start)
            }
        };
        let _ = write!(
            x,
            "    <{element} name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
            esc(v.name),
            v.vr,
            esc(v.description(true)),
            causality(v),
            variability(v)
        );
        if let Some(init) = initial(v) {
            let _ = write!(x, " initial=\"{init}\"");
        }
        let _ = writeln!(x, "{attrs}/>");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let vr = |name: &str| {
        table
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable `{name}`"))
            .vr
            .to_string()
    };
    for v in table.iter().filter(|v| v.causality == Causality::Output) {
        let attrs = output_dependencies(v, vr);
        let _ = writeln!(x, "    <Output valueReference=\"{}\"{attrs}/>", v.vr);
    }
    for v in derivatives(table) {
        let attrs = output_dependencies(v, vr);
        let _ = writeln!(x, "    <ContinuousStateDerivative valueReference=\"{}\"{attrs}/>", v.vr);
    }
    for v in table.iter().filter(|v| is_initial_unknown(v)) {
        let attrs = initial_dependencies_attribute(v, vr);
        let _ = writeln!(x, "    <InitialUnknown valueReference=\"{}\"{attrs}/>", v.vr);
    }
    for v in table.iter().filter(|v| v.source == Source::EventIndicator) {
        let _ = writeln!(x, "    <EventIndicator valueReference=\"{}\"/>", v.vr);
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::variables::by_name;

    /// A copy of the variable table with the variable `name` changed by `change`.
    fn table_with(name: &str, change: impl Fn(&mut Variable)) -> Vec<Variable> {
        let mut table = VARIABLES.to_vec();
        change(
            table
                .iter_mut()
                .find(|v| v.name == name)
                .expect("a variable of the table"),
        );
        table
    }

    #[test]
    fn guid_and_token_are_fingerprints_of_the_table_content() {
        // Deterministic from the content: a separate copy of the table gives the same values.
        let copy = VARIABLES.to_vec();
        assert_eq!(fingerprint(&fmi2_template(&copy)), guid());
        assert_eq!(fingerprint(&fmi3_template(&copy)), instantiation_token());
        // Whatever either interface says about a variable changes both fingerprints.
        let changed = [
            table_with("k2", |v| v.start = v.start.map(|s| s * 2.0)),
            table_with("k2", |v| v.causality = Causality::Input),
            table_with("F", |v| v.variability = Variability::Fixed),
            table_with("x1", |v| v.unit = "s"),
            table_with("x1", |v| v.description = "something else"),
        ];
        for table in &changed {
            assert_ne!(fingerprint(&fmi2_template(table)), guid());
            assert_ne!(fingerprint(&fmi3_template(table)), instantiation_token());
        }
        // A variable only the FMI 3.0 interface has leaves the FMI 2.0 guid as it is.
        let fmi3_only = table_with("early_return_at_events", |v| v.start = Some(1.0));
        assert_eq!(fingerprint(&fmi2_template(&fmi3_only)), guid());
        assert_ne!(fingerprint(&fmi3_template(&fmi3_only)), instantiation_token());
        assert_ne!(guid(), instantiation_token());
    }

    #[test]
    fn each_description_carries_its_own_fingerprint_in_place_of_the_placeholder() {
        for (xml, template, attribute) in [
            (fmi2_model_description(), fmi2_template(&VARIABLES), "guid"),
            (
                fmi3_model_description(),
                fmi3_template(&VARIABLES),
                "instantiationToken",
            ),
        ] {
            let tagged = format!("{attribute}=\"{}\"", fingerprint(&template));
            assert_eq!(xml.matches(&tagged).count(), 1, "{attribute}");
            assert_eq!(
                xml.replace(&tagged, &format!("{attribute}=\"{GUID_PLACEHOLDER}\"")),
                template
            );
        }
        let (xml2, xml3) = (fmi2_model_description(), fmi3_model_description());
        assert!(!xml2.contains("early_return_at_events") && xml3.contains("early_return_at_events"));
    }

    #[test]
    fn every_unit_has_base_units() {
        for u in units(VARIABLES.iter()) {
            assert!(base_unit(u).is_some(), "{u}");
        }
    }

    #[test]
    fn dependencies_name_existing_variables() {
        let outputs: Vec<&str> = isolator_core::OUTPUTS.iter().map(|o| o.name).collect();
        for name in ["a_base", "a1", "a2", "friction_force", "stuck", "events", "base_force"] {
            assert!(outputs.contains(&name) && !feedthrough(name).is_empty(), "{name}");
            for (input, _) in feedthrough(name) {
                assert_eq!(by_name(input).unwrap().causality, Causality::Input, "{input}");
            }
        }
        for v in VARIABLES.iter() {
            for known in initial_dependencies(v).unwrap_or_default() {
                let k = by_name(known).unwrap_or_else(|| panic!("{}: no variable `{known}`", v.name));
                assert!(
                    matches!(k.causality, Causality::Parameter | Causality::Input),
                    "{known}"
                );
            }
        }
        // Every initial unknown has its dependencies declared (None would mean "all knowns").
        for v in VARIABLES
            .iter()
            .filter(|v| matches!(v.causality, Causality::Output | Causality::CalculatedParameter))
        {
            assert!(initial_dependencies(v).is_some(), "{}", v.name);
        }
    }
}
