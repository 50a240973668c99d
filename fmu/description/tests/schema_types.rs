//! Both generated model descriptions, read back with rust-fmi's `fmi-schema` types (strict:
//! an attribute the standard does not define is an error), say what the variable table says:
//! every variable's value reference, description, causality, variability, initial, type, start
//! (and in FMI 3.0 unit, range and derivative), the guid or instantiationToken, and the
//! outputs' direct dependencies on the inputs and the continuous states.
//!
//! fmi-schema parses every causality, variability and initial word into its enums, so a word
//! the standard does not define fails; which word each variable gets is spot-checked by name.

use fmi_schema::fmi2::{Fmi2ModelDescription, ScalarVariableElement};
use fmi_schema::fmi3::{Fmi3ModelDescription, Variable as Var3};
use fmi_schema::traits::FmiModelDescription;
use fmu_description::model_description::{
    causality, direct_dependencies, fmi2_model_description, fmi2_variables, fmi3_model_description, guid, initial,
    instantiation_token, variability, MODEL_IDENTIFIER, MODEL_NAME,
};
use fmu_description::variables::{Causality, Type, Variable, VARIABLES};
use isolator_core::continuous::EVENT_INDICATOR_COUNT;

/// What the FMI words mean for a few variables, spelt out here so that a mapping that writes
/// a valid but wrong word fails (fmi-schema refuses any word the standard does not define).
#[test]
fn the_fmi_words_are_the_ones_the_standard_asks_for() {
    let words = |name: &str| {
        let v = VARIABLES.iter().find(|v| v.name == name).unwrap();
        (causality(v), variability(v), initial(v))
    };
    assert_eq!(words("pulse_duration"), ("parameter", "fixed", Some("exact")));
    assert_eq!(words("k2"), ("parameter", "tunable", Some("exact")));
    assert_eq!(words("F"), ("parameter", "tunable", Some("exact")));
    assert_eq!(words("friction_source"), ("parameter", "fixed", Some("exact")));
    assert_eq!(words("F_command"), ("input", "continuous", None));
    assert_eq!(
        words("first_natural_period"),
        ("calculatedParameter", "fixed", Some("calculated"))
    );
    assert_eq!(words("a_in"), ("input", "continuous", None));
    assert_eq!(words("x1"), ("output", "continuous", Some("calculated")));
    assert_eq!(words("events"), ("output", "discrete", Some("calculated")));
    assert_eq!(words("time"), ("independent", "continuous", None));
}

/// (min, max) of an option list.
fn range(items: &[(i32, &str, &str)]) -> (i32, i32) {
    let values = items.iter().map(|i| i.0);
    (values.clone().min().unwrap(), values.max().unwrap())
}

#[test]
fn the_fmi2_description_reads_back_as_the_table() {
    let md = Fmi2ModelDescription::deserialize(&fmi2_model_description()).expect("FMI 2.0 schema types");
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, MODEL_NAME);
    assert_eq!(md.guid, guid());
    let me = md.model_exchange.as_ref().expect("<ModelExchange>");
    assert_eq!(me.model_identifier, MODEL_IDENTIFIER);
    assert_eq!(md.number_of_event_indicators, Some(EVENT_INDICATOR_COUNT as u32));
    let cs = md.co_simulation.as_ref().expect("<CoSimulation>");
    assert_eq!(cs.model_identifier, MODEL_IDENTIFIER);
    assert_eq!(
        (
            cs.can_get_and_set_fmu_state,
            cs.can_serialize_fmu_state,
            cs.can_interpolate_inputs
        ),
        (Some(true), Some(true), Some(true))
    );
    let table: Vec<&Variable> = fmi2_variables().collect();
    assert_eq!(md.model_variables.variables.len(), table.len());
    for (x, v) in md.model_variables.variables.iter().zip(&table) {
        assert_eq!((x.name.as_str(), x.value_reference), (v.name, v.vr));
        assert_eq!(x.description.as_deref(), Some(v.description(false)), "{}", v.name);
        assert_eq!(x.causality.to_string(), causality(v), "{}", v.name);
        assert_eq!(
            x.variability.as_ref().map(|x| x.to_string()).as_deref(),
            Some(variability(v))
        );
        assert_eq!(
            x.initial.as_ref().map(|i| i.to_string()).as_deref(),
            initial(v),
            "{}",
            v.name
        );
        match (&x.elem, v.ty) {
            (ScalarVariableElement::Real(r), Type::Real) => assert_eq!(r.start, v.start, "{}", v.name),
            (ScalarVariableElement::Integer(i), Type::Integer(_)) => {
                assert_eq!(i.start, v.start.map(|s| s as i32), "{}", v.name)
            }
            (other, ty) => panic!("{}: {other:?} for {ty:?}", v.name),
        }
    }
    // Outputs by 1-based index; an input's index is where the table has it.
    let index = |name: &str| 1 + table.iter().position(|v| v.name == name).unwrap() as u32;
    let outputs = &md.model_structure.outputs.unknowns;
    let expected: Vec<&&Variable> = table.iter().filter(|v| v.causality == Causality::Output).collect();
    assert_eq!(outputs.len(), expected.len());
    for (u, v) in outputs.iter().zip(expected) {
        assert_eq!(table[u.index as usize - 1].name, v.name);
        let kinds: Vec<String> = u.dependencies_kind.iter().map(|k| k.to_string()).collect();
        let known = direct_dependencies(v.name);
        let expected: (Vec<u32>, Vec<String>) = (
            known.iter().map(|(i, _)| index(i)).collect(),
            known.iter().map(|(_, k)| k.to_string()).collect(),
        );
        assert_eq!((u.dependencies.clone(), kinds), expected, "{}", v.name);
    }
}

#[test]
fn the_fmi3_description_reads_back_as_the_table() {
    let md = Fmi3ModelDescription::deserialize(&fmi3_model_description()).expect("FMI 3.0 schema types");
    assert_eq!(md.fmi_version, "3.0");
    assert_eq!(md.model_name, MODEL_NAME);
    assert_eq!(md.instantiation_token, instantiation_token());
    assert_eq!(
        md.model_exchange.as_ref().map(|me| me.model_identifier.as_str()),
        Some(MODEL_IDENTIFIER)
    );
    assert!(md.scheduled_execution.is_none());
    let cs = md.co_simulation.as_ref().expect("<CoSimulation>");
    assert_eq!(cs.model_identifier, MODEL_IDENTIFIER);
    assert_eq!(
        (cs.might_return_early_from_do_step, cs.has_event_mode),
        (Some(true), Some(false))
    );
    let variables = &md.model_variables.variables;
    assert_eq!(variables.len(), VARIABLES.len());
    for (x, v) in md.model_variables.iter_abstract().zip(VARIABLES.iter()) {
        assert_eq!((x.name(), x.value_reference()), (v.name, v.vr));
        assert_eq!(x.description(), Some(v.description(true)), "{}", v.name);
        assert_eq!(x.causality().to_string(), causality(v), "{}", v.name);
        assert_eq!(x.variability().to_string(), variability(v), "{}", v.name);
    }
    use fmi_schema::fmi3::{InitializableVariableTrait, TypedVariableTrait};
    for (x, v) in variables.iter().zip(VARIABLES.iter()) {
        let init = |i: Option<fmi_schema::fmi3::Initial>| i.map(|i| i.to_string());
        assert_eq!(
            match x {
                Var3::Float64(f) => init(f.initial()),
                Var3::Int32(i) => init(i.initial()),
                Var3::Boolean(b) => init(b.initial()),
                other => panic!("{}: {other:?}", v.name),
            }
            .as_deref(),
            initial(v),
            "{}",
            v.name
        );
        match (x, v.ty) {
            (Var3::Float64(f), Type::Real) => {
                assert_eq!(f.start().map(|s| s.to_vec()), v.start.map(|s| vec![s]), "{}", v.name);
                let unit = (!v.unit.is_empty()).then_some(v.unit);
                assert_eq!(f.declared_type(), unit, "{}", v.name);
                assert_eq!(f.derivative(), v.derivative, "{}", v.name);
            }
            (Var3::Int32(i), Type::Integer(items)) => {
                assert_eq!(
                    i.start().map(|s| s.to_vec()),
                    v.start.map(|s| vec![s as i32]),
                    "{}",
                    v.name
                );
                assert_eq!(
                    (i.min, i.max),
                    {
                        let (a, b) = range(items);
                        (Some(a), Some(b))
                    },
                    "{}",
                    v.name
                );
            }
            (Var3::Boolean(b), Type::Boolean) => {
                assert_eq!(
                    b.start().map(|s| s.to_vec()),
                    v.start.map(|s| vec![s != 0.0]),
                    "{}",
                    v.name
                )
            }
            (other, ty) => panic!("{}: {other:?} for {ty:?}", v.name),
        }
    }
    // Every declaredType is a Float64Type of the unit it is named after.
    let types = &md
        .type_definitions
        .as_ref()
        .expect("<TypeDefinitions>")
        .type_definitions;
    assert!(!types.is_empty());
    for t in types {
        match t {
            fmi_schema::fmi3::TypeDefinition::Float64(t) => assert_eq!(t.unit.as_deref(), Some(t.name.as_str())),
            other => panic!("{other:?}"),
        }
    }
    let vr = |name: &str| VARIABLES.iter().find(|v| v.name == name).unwrap().vr;
    let outputs: Vec<_> = md.model_structure.outputs().collect();
    let expected: Vec<&Variable> = VARIABLES.iter().filter(|v| v.causality == Causality::Output).collect();
    assert_eq!(outputs.len(), expected.len());
    for (u, v) in outputs.iter().zip(expected) {
        assert_eq!(u.value_reference, v.vr);
        let deps = u.dependencies.as_ref().map(|d| d.0.clone());
        let kinds = u
            .dependencies_kind
            .as_ref()
            .map(|k| k.0.iter().map(|k| k.to_string()).collect::<Vec<_>>());
        let known = direct_dependencies(v.name);
        let expected = (
            Some(known.iter().map(|(i, _)| vr(i)).collect::<Vec<_>>()),
            // Present and empty dependencies: no known directly (absent would mean all of them).
            (!known.is_empty()).then(|| known.iter().map(|(_, k)| k.to_string()).collect::<Vec<_>>()),
        );
        assert_eq!((deps, kinds), expected, "{}", v.name);
    }
}
