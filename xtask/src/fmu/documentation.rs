//! `documentation/` of both FMUs: index.html (the model, the equations, every variable, the
//! licence and an fmpy example) and the licence texts.

use super::Fmi;
use fmu_description::model_description::{esc, AUTHOR, DEFAULT_EXPERIMENT, MODEL_NAME};
use fmu_description::variables::{Causality, Type, VARIABLES};
use std::fmt::Write as _;

/// The licence texts of the workspace (repository root), shipped in every FMU.
const LICENSES: [(&str, &str); 2] = [
    ("LICENSE-MIT", include_str!("../../../LICENSE-MIT")),
    ("LICENSE-APACHE", include_str!("../../../LICENSE-APACHE")),
];

/// The paper the model is from (the project's copy has no title line, so none is quoted).
pub const PAPER: &str = "M. I. Ismail and N. S. Ferguson (Institute of Sound and Vibration Research, University of \
                         Southampton): shock isolation with passive friction on an attached mass, two-DOF model and \
                         T-beam experiment. Shock and Vibration, vol. 2017, Article ID 7313809, doi:10.1155/2017/7313809";

/// The FMU's `documentation/` files: (path inside the FMU, contents).
pub fn files(fmi: Fmi) -> Vec<(String, Vec<u8>)> {
    let mut files = vec![("documentation/index.html".to_string(), documentation(fmi).into_bytes())];
    for (name, text) in LICENSES {
        files.push((format!("documentation/licenses/{name}"), text.as_bytes().to_vec()));
    }
    files
}

/// documentation/index.html: the model, the equations, every variable, an fmpy example.
fn documentation(fmi: Fmi) -> String {
    let mut rows = String::new();
    for v in VARIABLES.iter().filter(|v| fmi == Fmi::V3 || !v.fmi3_only) {
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculated parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local (Model Exchange)",
            Causality::Independent => "independent",
        };
        let (real, int) = if fmi == Fmi::V3 {
            ("Float64", "Int32")
        } else {
            ("Real", "Integer")
        };
        let ty = match v.ty {
            Type::Real => real.to_string(),
            Type::Integer(items) => {
                let list: Vec<String> = items.iter().map(|(k, n, _)| format!("{k} = {n}")).collect();
                format!("{int} ({})", list.join(", "))
            }
            Type::Boolean => "Boolean".to_string(),
        };
        let _ = writeln!(
            rows,
            "<tr><td>{}</td><td><code>{}</code></td><td>{causality}, {:?}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            v.vr,
            v.name,
            v.variability,
            esc(&ty),
            if v.unit.is_empty() { "-" } else { v.unit },
            v.start.map(|s| s.to_string()).unwrap_or_else(|| "calculated".into()),
            esc(v.description(fmi == Fmi::V3))
        );
    }
    let (start, stop, step) = DEFAULT_EXPERIMENT;
    let tunable = isolator_core::TunableNames;
    let adjoint = match fmi {
        Fmi::V2 => " (fmi2GetDirectionalDerivative)",
        Fmi::V3 => " (fmi3GetDirectionalDerivative) and the adjoint derivatives (fmi3GetAdjointDerivative)",
    };
    // The example's additions for this version: (start values, simulate_fmu arguments).
    let (version, file, extra, (start_values, arguments)) = match fmi {
        Fmi::V2 => (
            "FMI 2.0",
            format!("{MODEL_NAME}.fmu"),
            "<li><code>a_in</code> is held over a communication step, or ramps linearly when the importer sets its \
             first derivative (fmi2SetRealInputDerivatives; canInterpolateInputs).</li>",
            ("", ")"),
        ),
        Fmi::V3 => (
            "FMI 3.0",
            format!("{MODEL_NAME}-fmi3.fmu"),
            "<li><code>a_in</code> ramps linearly over the next communication step with the slope \
             <code>der(a_in)</code>, an input declared with <code>derivative</code> = the value reference of \
             <code>a_in</code> (FMI 3.0 has no fmi3SetRealInputDerivatives): set both at each communication \
             point, der(a_in) = (a_in(t<sub>i+1</sub>) - a_in(t<sub>i</sub>)) / h, for a piecewise-linear \
             input (second order in h, as FMI 2.0's input derivatives). With der(a_in) = 0, its start value, \
             a_in is held over the step (first order: about 1000 times the error at h = 0.01 s for a \
             versed-sine base).</li>\n\
             <li>Early return: with <code>earlyReturnAllowed</code> at instantiation and the parameter \
             <code>early_return_at_events</code> = true, fmi3DoStep stops at the first stick-slip transition \
             inside the step and reports <code>earlyReturn</code> = true with <code>lastSuccessfulTime</code> \
             = the exact transition time (mightReturnEarlyFromDoStep; no event mode: hasEventMode = false). \
             Otherwise it steps through transitions exactly like the FMI 2.0 FMU.</li>",
            (
                ", \"early_return_at_events\": True",
                ",\n                 early_return_allowed=True)  # rows also at each stick-slip transition",
            ),
        ),
    };
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_NAME}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:auto}} td,th{{border:1px solid #ccc;padding:2px 6px}} table{{border-collapse:collapse}}</style>
</head><body>
<h1>{MODEL_NAME}: friction shock isolator ({version} Model Exchange and co-simulation)</h1>
<p>The friction shock-isolation model of Ismail &amp; Ferguson: the single-DOF benchmark with Coulomb
friction on the isolated mass (configuration 1) and the two-DOF design with friction on a secondary
mass (configuration 2), under a versed-sine base pulse or an external base acceleration <code>a_in</code>.
The FMU advances the model with the core's exact stepper (exact per-mode flows, stick-slip
transitions located inside the step), so the outputs at the communication points do not depend on
the importer's communication step.</p>
<h2>Equations</h2>
<p>Single-DOF (eq. 3.1): m x'' + k x + F sgn(x' - u') = k u(t).</p>
<p>Two-DOF (eqs. 4.1-4.2): m1 x1'' + k1 x1 + k2 (x1 - x2) = k1 u(t);
m2 x2'' - k2 (x1 - x2) + F sgn(x2' - u') = 0 (with the dampers c1, c2 parallel to k1, k2).</p>
<p>Versed-sine base pulse (eqs. 3.2-3.3): u(t) = (u_mag / 2)(1 - cos(2 pi t / T_p)) for 0 &le; t &le; T_p,
u(t) = 0 after; T_p = <code>pulse_duration</code>, or the first natural period T1 when it is 0.</p>
<p>Coulomb stick-slip: the friction mass sticks while the force needed to hold it stays within
F_s = <code>static_friction_ratio</code> &middot; F, and slides against a force F otherwise.</p>
<h2>Co-simulation behaviour</h2>
<ul>
<li>Tunable during the run, taken together at the next step: {tunable}; the input
<code>F_command</code> commands the friction force when <code>friction_source</code> = 1 (semi-active
control). All other parameters are fixed.</li>
{extra}
<li>FMU state: get/set/free and serialize/deserialize (versioned, checked against the guid / instantiationToken).</li>
<li>Default experiment: {start} s to {stop} s, step {step} s. Its reference result, input and
options are in <code>extra/org.fmi-standard.fmi-ls-ref/</code>, described by the FMI-LS-REF manifest
<code>fmi-ls-manifest.xml</code> there.</li>
</ul>
<h2>Model Exchange behaviour</h2>
<ul>
<li>Seven continuous states (the relative displacements and velocities <code>z1 z2 w1 w2</code>, the base
motion <code>base_x base_v</code> an external <code>a_in</code> integrates to, and <code>friction_work</code>)
with exact rates in the current stick-slip mode; while stuck the friction mass's relative velocity
is held (rate 0).</li>
<li>One event indicator, <code>stick_slip_indicator</code>: the slip velocity in the direction of sliding while
sliding, the margin F_s - |force needed to stay stuck| while stuck. The pulse end is a time event. At
each event the FMU takes the stick-slip decision with the same code as its co-simulation steps, and
asks for an event at an accepted point where a transition is due (enterEventMode of
CompletedIntegratorStep).</li>
<li>The smoothed laws (<code>friction_law</code> erf, tanh) have no modes: the indicator stays 1 and the
importer's stiff solver does the work.</li>
<li>The peaks are those of the solver's accepted points and the events (exact in co-simulation): with
fmpy's CVode at an output interval of 0.01 s, within 2e-6 of the pulse amplitude at rtol &le; 1e-8, 2e-5 at
1e-6.</li>
</ul>
<h2>Partial derivatives</h2>
<p>The directional derivatives{adjoint} are exact: the partial derivatives of the state derivatives
and the Float64/Real outputs with respect to the continuous states and the inputs <code>a_in</code>,
<code>F_command</code>, in the current stick-slip mode (the mode matrices, and the smoothed laws'
analytic slope), in both interfaces; with respect to <code>F_command</code> they are 0 unless
<code>friction_source</code> = 1. They change at the stick-slip transitions.</p>
<h2>Variables</h2>
<table><tr><th>vr</th><th>name</th><th>causality, variability</th><th>type</th><th>unit</th><th>default</th><th>description</th></tr>
{rows}</table>
<h2>Example (fmpy)</h2>
<pre>
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
assert not validate_fmu("{file}")
r = simulate_fmu("{file}", start_values={{"configuration": 2, "k2": 2.5, "F": 3.1{start_values}}},
                 stop_time=6.2, output_interval=0.01, output=["x1", "x2", "peak_x1"]{arguments}
print(r["peak_x1"][-1] / 10.0)   # peak |x1| over the pulse amplitude
</pre>
<h2>Reference and licence</h2>
<p>The model is from {paper}.</p>
<p>This FMU is by {author}, version {crate_version}, licensed under {licence}, at your option:
<a href="licenses/LICENSE-MIT">licenses/LICENSE-MIT</a>,
<a href="licenses/LICENSE-APACHE">licenses/LICENSE-APACHE</a>.</p>
</body></html>
"#,
        paper = esc(PAPER),
        author = esc(AUTHOR),
        crate_version = env!("CARGO_PKG_VERSION"),
        licence = esc(env!("CARGO_PKG_LICENSE"))
    )
}
