//! What the FMI 2.0 and FMI 3.0 backends share, as any importer does it: the FMU file, its
//! `modelDescription.xml` read with rust-fmi's `fmi-schema` (value references by variable name,
//! the guid or instantiationToken, the model identifier), its binary for this platform, the
//! scenario's parameters in the core's order and the run over the output grid.

use crate::scenario::Scenario;
use crate::trajectory::{Trajectory, COLUMNS};
use anyhow::{anyhow, bail, Context, Result};
use fmi_schema::traits::FmiModelDescription;
use fmu_description::paths::{self, Fmi};
use isolator_core::PARAMETERS;
use std::io::Read;
use std::path::PathBuf;

/// How a variable's value is read and written (its element in the model description).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueType {
    /// FMI 2.0 `Real`, FMI 3.0 `Float64`.
    Float,
    /// FMI 2.0 `Integer`, FMI 3.0 `Int32`.
    Integer,
    Boolean,
    /// Any other type: this program never sets or reads one.
    Other,
}

/// A variable as the FMU's model description declares it.
#[derive(Clone, Debug)]
pub struct Declared {
    pub name: String,
    pub value_reference: u32,
    pub ty: ValueType,
}

/// What the backends take from an FMU's `modelDescription.xml`.
#[derive(Debug)]
pub struct ModelDescription {
    /// The FMI 2.0 guid or the FMI 3.0 instantiationToken, passed back at instantiation.
    pub token: String,
    /// The binary's file name without extension (`<CoSimulation modelIdentifier>`).
    pub model_identifier: String,
    variables: Vec<Declared>,
}

/// The `<CoSimulation>` element, which this program needs (it only co-simulates).
fn co_simulation<T>(element: Option<T>) -> Result<T> {
    element.ok_or_else(|| anyhow!("the FMU's modelDescription.xml has no <CoSimulation>"))
}

impl ModelDescription {
    /// Reads an FMI 2.0 model description.
    pub fn fmi2(xml: &str) -> Result<Self> {
        use fmi_schema::fmi2::{Fmi2ModelDescription, ScalarVariableElement as E};
        let md = Fmi2ModelDescription::deserialize(xml).context("the FMI 2.0 modelDescription.xml")?;
        let variables = md.model_variables.variables.into_iter().map(|v| Declared {
            ty: match v.elem {
                E::Real(_) => ValueType::Float,
                E::Integer(_) => ValueType::Integer,
                E::Boolean(_) => ValueType::Boolean,
                _ => ValueType::Other,
            },
            name: v.name,
            value_reference: v.value_reference,
        });
        Ok(ModelDescription {
            token: md.guid,
            model_identifier: co_simulation(md.co_simulation)?.model_identifier,
            variables: variables.collect(),
        })
    }

    /// Reads an FMI 3.0 model description.
    pub fn fmi3(xml: &str) -> Result<Self> {
        use fmi_schema::fmi3::{Fmi3ModelDescription, Variable as V};
        let md = Fmi3ModelDescription::deserialize(xml).context("the FMI 3.0 modelDescription.xml")?;
        let all = &md.model_variables;
        // iter_abstract() yields the same variables in the same order, as their common attributes.
        let variables = all.variables.iter().zip(all.iter_abstract()).map(|(v, a)| Declared {
            ty: match v {
                V::Float64(_) => ValueType::Float,
                V::Int32(_) => ValueType::Integer,
                V::Boolean(_) => ValueType::Boolean,
                _ => ValueType::Other,
            },
            name: a.name().to_owned(),
            value_reference: a.value_reference(),
        });
        Ok(ModelDescription {
            variables: variables.collect(),
            token: md.instantiation_token,
            model_identifier: co_simulation(md.co_simulation)?.model_identifier,
        })
    }

    /// The variable called `name`, or an error naming it.
    pub fn variable(&self, name: &str) -> Result<&Declared> {
        self.variables
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| anyhow!("the FMU's modelDescription.xml declares no variable `{name}`"))
    }

    /// The value references of the variables `names`, in that order.
    pub fn value_references<'a>(&self, names: impl IntoIterator<Item = &'a str>) -> Result<Vec<u32>> {
        names
            .into_iter()
            .map(|n| self.variable(n).map(|v| v.value_reference))
            .collect()
    }
}

/// An FMU's binary for one platform, unpacked into a temporary directory that lives as long
/// as this value, and the FMU's model description.
pub struct Unpacked {
    _dir: tempfile::TempDir,
    pub binary: PathBuf,
    pub description: ModelDescription,
}

/// Opens the FMU of version `fmi` ([`paths::fmu`]: `$ISOLATOR_FMU` / `$ISOLATOR_FMU3`, else
/// what `cargo xtask fmu` builds), reads its model description and unpacks its binary from
/// `binaries/<platform>/`.
pub fn unpack(fmi: Fmi, platform: &str) -> Result<Unpacked> {
    let path = paths::fmu(fmi);
    let file = std::fs::File::open(&path)
        .with_context(|| format!("cannot open {} (build it with `cargo xtask fmu`)", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).with_context(|| format!("{} is not a zip", path.display()))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .with_context(|| format!("{} has no modelDescription.xml", path.display()))?
        .read_to_string(&mut xml)?;
    let description = match fmi {
        Fmi::V2 => ModelDescription::fmi2(&xml),
        Fmi::V3 => ModelDescription::fmi3(&xml),
    }
    .with_context(|| format!("in {}", path.display()))?;
    let dir = tempfile::tempdir()?;
    let file_name = format!("{}.so", description.model_identifier);
    let binary = dir.path().join(&file_name);
    let mut entry = zip
        .by_name(&format!("binaries/{platform}/{file_name}"))
        .with_context(|| format!("{} has no binary for {platform}", path.display()))?;
    std::io::copy(&mut entry, &mut std::fs::File::create(&binary)?)?;
    Ok(Unpacked {
        _dir: dir,
        binary,
        description,
    })
}

/// Sets every parameter of the core's table to the scenario's value through `set` (the
/// declared variable of that name and the value), failing with the parameter's name.
pub fn set_parameters(
    sc: &Scenario,
    md: &ModelDescription,
    mut set: impl FnMut(&Declared, f64) -> Result<()>,
) -> Result<()> {
    for (i, info) in PARAMETERS.iter().enumerate() {
        let value = sc.params.get_index(i).unwrap_or(f64::NAN);
        let var = md.variable(info.name)?;
        set(var, value).with_context(|| format!("setting `{}` = {value}", info.name))?;
    }
    Ok(())
}

/// The trajectory on the scenario's output times: the outputs `read` at the first time, then
/// for each interval (t0, t1) `advance` (set the input, step) and the outputs read at t1.
pub fn on_output_grid(
    sc: &Scenario,
    mut advance: impl FnMut(f64, f64) -> Result<()>,
    mut read: impl FnMut(&mut [f64]) -> Result<()>,
) -> Result<Trajectory> {
    let times = sc.output_times();
    let mut row = |t: f64| -> Result<[f64; COLUMNS]> {
        let mut r = [0.0; COLUMNS];
        r[0] = t;
        read(&mut r[1..])?;
        Ok(r)
    };
    let mut out = Trajectory {
        rows: Vec::with_capacity(times.len()),
    };
    out.rows.push(row(0.0)?);
    for w in times.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        advance(t0, t1).with_context(|| format!("at t = {t0} s"))?;
        out.rows.push(row(t1)?);
    }
    Ok(out)
}

/// An error unless `ok`: the FMU answered `what` with `status`; its reason is in the log the
/// backend printed to stderr just before.
pub fn check(ok: bool, status: impl std::fmt::Display, what: &str) -> Result<()> {
    if !ok {
        bail!("the FMU answered {what} with status {status} (see its log above)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_description::model_description::{
        fmi2_model_description, fmi3_model_description, guid, instantiation_token, MODEL_IDENTIFIER,
    };
    use fmu_description::variables::{Type, VARIABLES};

    /// The exporter's table (never read by the backends) as the oracle for what they read.
    fn expected_type(ty: Type) -> ValueType {
        match ty {
            Type::Real => ValueType::Float,
            Type::Integer(_) => ValueType::Integer,
            Type::Boolean => ValueType::Boolean,
        }
    }

    #[test]
    fn both_descriptions_give_the_tables_value_references_types_and_tokens() {
        let md2 = ModelDescription::fmi2(&fmi2_model_description()).unwrap();
        let md3 = ModelDescription::fmi3(&fmi3_model_description()).unwrap();
        assert_eq!(
            (md2.token.as_str(), md3.token.as_str()),
            (guid().as_str(), instantiation_token().as_str())
        );
        assert_eq!(
            (md2.model_identifier.as_str(), md3.model_identifier.as_str()),
            (MODEL_IDENTIFIER, MODEL_IDENTIFIER)
        );
        for v in VARIABLES.iter() {
            let d3 = md3.variable(v.name).unwrap();
            assert_eq!((d3.value_reference, d3.ty), (v.vr, expected_type(v.ty)), "{}", v.name);
            match md2.variable(v.name) {
                Ok(d2) => assert_eq!((d2.value_reference, d2.ty), (v.vr, expected_type(v.ty)), "{}", v.name),
                Err(e) => assert!(v.fmi3_only, "{e}"),
            }
        }
    }

    #[test]
    fn a_missing_variable_is_an_error_that_names_it() {
        let md = ModelDescription::fmi2(&fmi2_model_description()).unwrap();
        let e = md.value_references(["x1", "no_such_output"]).unwrap_err().to_string();
        assert!(
            e.contains("`no_such_output`") && e.contains("modelDescription.xml"),
            "{e}"
        );
    }

    #[test]
    fn a_description_of_the_other_version_or_none_is_refused() {
        assert!(ModelDescription::fmi2(&fmi3_model_description()).is_err());
        assert!(ModelDescription::fmi3(&fmi2_model_description()).is_err());
        assert!(ModelDescription::fmi2("<fmiModelDescription").is_err());
    }
}
