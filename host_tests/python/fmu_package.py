"""What an FMU user reads and relies on, checked on a packaged FMU (run by tests/fmu_package.rs).

    fmu_package.py validate FMU                 fmpy.validation.validate_fmu's problems
    fmu_package.py lsref FMU SCHEMA_DIR         the FMI-LS-REF manifest against the draft's XSD
    fmu_package.py example FMU WORKDIR          runs the example of documentation/index.html
    fmu_package.py feedthrough FMU              which outputs a change of each known changes
    fmu_package.py ramp FMU JOB.json            peak_x1 of an external-excitation run

Each prints one JSON document on stdout; the Rust test judges it. Anything unexpected raises,
so the test fails with the traceback.
"""

import html
import json
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

LSREF_DIR = "extra/org.fmi-standard.fmi-ls-ref"
# The draft's XSD imports these two from fmi-standard's main branch; host_tests/schema has them.
SCHEMA_URLS = {
    "https://raw.githubusercontent.com/modelica/fmi-standard/main/schema/fmi3LayeredStandardManifest.xsd":
        "fmi3LayeredStandardManifest.xsd",
    "https://raw.githubusercontent.com/modelica/fmi-standard/main/schema/fmi3Annotation.xsd":
        "fmi3Annotation.xsd",
}
# A change smaller than this (relative to max(1, |value|)) is rounding, not a dependency.
CHANGE_TOL = 1e-9


def validate(fmu):
    return {"problems": [str(p) for p in validate_fmu(fmu)]}


def lsref(fmu, schema_dir):
    from lxml import etree

    class Local(etree.Resolver):
        def resolve(self, url, pubid, context):
            if url in SCHEMA_URLS:
                return self.resolve_filename(str(Path(schema_dir) / SCHEMA_URLS[url]), context)
            return None

    parser = etree.XMLParser(no_network=True)
    parser.resolvers.add(Local())
    xsd = etree.parse(str(Path(schema_dir) / "fmi3LayeredStandardReferenceManifest.xsd"), parser)
    schema = etree.XMLSchema(xsd)
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        manifest = etree.fromstring(z.read(f"{LSREF_DIR}/fmi-ls-manifest.xml"))
    schema.validate(manifest)
    related = [r.attrib for r in manifest.iter("Related")]
    return {
        "root": manifest.tag,
        "errors": [str(e) for e in schema.error_log],
        "related": [dict(r) for r in related],
        "missing": [r["source"] for r in related if f"{LSREF_DIR}/{r['source']}" not in names],
        "unlisted": [
            n[len(LSREF_DIR) + 1:] for n in names
            if n.startswith(LSREF_DIR + "/") and not n.endswith("/fmi-ls-manifest.xml")
            and n[len(LSREF_DIR) + 1:] not in {r["source"] for r in related}
        ],
        "licenses": sorted(n for n in names if n.startswith("documentation/licenses/")),
    }


def example(fmu, workdir):
    """The <pre> block of documentation/index.html, run as written next to a copy of the FMU."""
    with zipfile.ZipFile(fmu) as z:
        page = z.read("documentation/index.html").decode()
    blocks = re.findall(r"<pre>(.*?)</pre>", page, re.S)
    if len(blocks) != 1:
        raise SystemExit(f"expected one <pre> example in index.html, found {len(blocks)}")
    code = html.unescape(blocks[0])
    file = re.search(r'validate_fmu\("([^"]+)"\)', code).group(1)
    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    shutil.copy(fmu, work / file)
    (work / "example.py").write_text(code)
    run = subprocess.run([sys.executable, "example.py"], cwd=work, capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit(f"the example failed:\n{code}\n{run.stderr}")
    return {"code": code, "printed": run.stdout.strip().splitlines()[-1], "page": page}


class Slave:
    """One instance of either FMI version through fmpy, by variable name."""

    def __init__(self, fmu, md, unzipdir):
        self.md = md
        self.fmi3 = md.fmiVersion.startswith("3")
        self.var = {v.name: v for v in md.modelVariables}
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        self.s = cls(guid=md.guid, unzipDirectory=unzipdir,
                     modelIdentifier=md.coSimulation.modelIdentifier, instanceName="dep")
        if self.fmi3:
            self.s.instantiate()
        else:
            self.s.instantiate()
            self.s.setupExperiment(startTime=0.0)
        self.t = 0.0

    def set(self, name, value):
        v = self.var[name]
        vr = [v.valueReference]
        if v.type in ("Integer", "Int32"):
            (self.s.setInt32 if self.fmi3 else self.s.setInteger)(vr, [int(value)])
        elif v.type == "Boolean":
            self.s.setBoolean(vr, [bool(value)])
        else:
            (self.s.setFloat64 if self.fmi3 else self.s.setReal)(vr, [float(value)])

    def get(self, names):
        vrs = [self.var[n].valueReference for n in names]
        return (self.s.getFloat64 if self.fmi3 else self.s.getReal)(vrs)

    def slope(self, value):
        """The slope of a_in over the next step: der(a_in) (FMI 3.0) or its input derivative."""
        if self.fmi3:
            self.set("der(a_in)", value)
        else:
            self.s.setRealInputDerivatives([self.var["a_in"].valueReference], [1], [value])

    def enter(self):
        if self.fmi3:
            self.s.enterInitializationMode(startTime=0.0)
        else:
            self.s.enterInitializationMode()

    def exit(self):
        self.s.exitInitializationMode()

    def step(self, h):
        self.s.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def free(self):
        # fmiFreeInstance is allowed in every state (terminate is not in initialization mode).
        self.s.freeInstance()


def changed(a, b, names):
    return sorted(n for n, x, y in zip(names, a, b) if abs(x - y) > CHANGE_TOL * max(1.0, abs(x)))


def perturbed(v, value):
    """Other values of the known `v` (start `value`): each other option, or a 25 % change."""
    if v.type in ("Integer", "Int32"):
        return [k for k in range(int(v.min), int(v.max) + 1) if k != int(value)]
    if v.type == "Boolean":
        return [not bool(value)]
    return [value * 1.25 if value else 0.5]


# Setups that bring out each way a known can act at t = 0: the pulse with the friction mass
# sticking or breaking away in either configuration, the external base, the smoothed law.
INITIAL_BASES = [
    {},
    {"configuration": 1},
    {"configuration": 1, "F": 6.0},
    {"excitation": 0, "a_in": 2.0},
    {"excitation": 0, "a_in": 100.0},
    {"excitation": 0, "a_in": 2.0, "configuration": 1},
    {"friction_law": 1},
    {"friction_source": 1, "F_command": 2.0},
    {"friction_source": 1, "F_command": 2.0, "configuration": 1},
]

# Setups for the outputs' feedthrough from an input at a communication point: (start values,
# steps of 0.01 s before the input changes, the input, its new value). For a_in: stuck in
# configuration 2 and 1, slipping, a breakaway at t = 0 at rest, and the internal pulse, which
# ignores a_in. For F_command: sliding in configuration 1 (a1) and 2 (a2), a stuck mass let go,
# and friction_source = 0, which ignores it.
FEEDTHROUGH_CASES = [
    ({"excitation": 0, "a_in": 2.0}, 5, "a_in", 3.0),
    ({"excitation": 0, "a_in": 2.0, "configuration": 1}, 5, "a_in", 3.0),
    ({"excitation": 0, "a_in": 100.0}, 5, "a_in", 120.0),
    ({"excitation": 0, "a_in": 2.0}, 0, "a_in", 100.0),
    ({}, 5, "a_in", 3.0),
    ({"friction_source": 1, "F_command": 1.0, "configuration": 1}, 5, "F_command", 2.0),
    ({"friction_source": 1, "F_command": 0.5}, 5, "F_command", 1.0),
    ({"friction_source": 1, "F_command": 3.0, "excitation": 0, "a_in": 2.0}, 5, "F_command", 0.01),
    ({"F_command": 1.0}, 5, "F_command", 2.0),
]


def feedthrough(fmu):
    md = read_model_description(fmu)
    from fmpy import extract
    unzipdir = extract(fmu)
    vars_ = md.modelVariables
    knowns = [v for v in vars_ if v.causality == "input" or (v.causality == "parameter" and v.initial != "calculated")]
    unknowns = [u.variable.name for u in md.initialUnknowns]
    outputs = [o.variable.name for o in md.outputs]

    def initial(sets):
        s = Slave(fmu, md, unzipdir)
        for k, x in sets.items():
            s.set(k, x)
        s.enter()
        vals = s.get(unknowns)
        s.free()
        return vals

    initial_changes = {}
    for base in INITIAL_BASES:
        ref = initial(base)
        for v in knowns:
            start = base.get(v.name, float(v.start) if v.type != "Boolean" else v.start == "true")
            for x in perturbed(v, start):
                for n in changed(ref, initial({**base, v.name: x}), unknowns):
                    initial_changes.setdefault(n, set()).add(v.name)

    output_changes = []
    for sets, steps, name, new in FEEDTHROUGH_CASES:
        s = Slave(fmu, md, unzipdir)
        for k, x in sets.items():
            s.set(k, x)
        s.enter()
        s.exit()
        for _ in range(steps):
            s.step(0.01)
        before = s.get(outputs)
        s.set(name, new)
        output_changes.append({"case": sets, "steps": steps, "input": name,
                               "changed": changed(before, s.get(outputs), outputs)})
        s.free()

    def declared(unknown_list):
        return {u.variable.name: None if u.dependencies is None else sorted(d.name for d in u.dependencies)
                for u in unknown_list}

    def kinds(unknown_list):
        return {u.variable.name: u.dependenciesKind for u in unknown_list}

    return {
        "outputs": outputs,
        "declared_outputs": declared(md.outputs),
        "declared_output_kinds": kinds(md.outputs),
        "declared_initial": declared(md.initialUnknowns),
        "initial_changes": {k: sorted(v) for k, v in initial_changes.items()},
        "output_changes": output_changes,
    }


def ramp(fmu, job):
    """peak_x1 at the end of an external-excitation run: a_in at each communication point and,
    if job["slope"], its slope over the step."""
    md = read_model_description(fmu)
    from fmpy import extract
    s = Slave(fmu, md, extract(fmu))
    for k, x in job["start_values"].items():
        s.set(k, x)
    times, a = job["time"], job["a_in"]
    s.set("a_in", a[0])
    s.enter()
    s.exit()
    for i in range(len(times) - 1):
        h = times[i + 1] - times[i]
        s.set("a_in", a[i])
        if job["slope"]:
            s.slope((a[i + 1] - a[i]) / h)
        s.step(h)
    (peak,) = s.get(["peak_x1"])
    s.free()
    return {"peak_x1": peak}


def main():
    cmd, fmu = sys.argv[1], sys.argv[2]
    if cmd == "validate":
        out = validate(fmu)
    elif cmd == "lsref":
        out = lsref(fmu, sys.argv[3])
    elif cmd == "example":
        out = example(fmu, sys.argv[3])
    elif cmd == "feedthrough":
        out = feedthrough(fmu)
    elif cmd == "ramp":
        out = ramp(fmu, json.loads(Path(sys.argv[3]).read_text()))
    else:
        raise SystemExit(f"unknown command {cmd}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
