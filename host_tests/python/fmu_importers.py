"""Runs the FrictionIsolator FMU in one importer and writes one CSV per job.

    python fmu_importers.py fmpy|fmpy3|libcosim|ecos FMU JOBS.json OUTDIR

JOBS.json: [{"id", "start_values": {name: value}, "stop_time", "output_interval",
             "input": null | {"time": [...], INPUT: [...], ...}, "derivatives": bool}]
where each INPUT (a_in, F_command) is an input variable's values at the times.
Each OUTDIR/IMPORTER_ID.csv has the header `time,<the 16 outputs>` and values in repr form.
fmpy and fmpy3 modes also run validate_fmu and fail (exit 1) on any problem. fmpy3 runs the FMI 3.0
FMU; a job with "early_return": true sets early_return_at_events and earlyReturnAllowed, and its CSV
has a row at every early return besides the communication points. ecos runs either version.
Enumeration parameters are passed as integers, the rest as floats.
"""
import json
import os
import sys

# isolator_core::OUTPUTS, in its order (the FMU's output variables).
OUTPUTS = ["x_base", "v_base", "a_base", "x1", "v1", "a1", "x2", "v2", "a2", "friction_force",
           "stuck", "peak_x1", "peak_x2", "dissipated_energy", "events", "base_force"]
ENUMS = {"configuration", "friction_law", "excitation", "friction_source"}


def signal(job):
    """fmpy's input signal of a job: a structured array with `time` and each input."""
    import numpy as np
    names = ["time"] + [k for k in job["input"] if k != "time"]
    return np.array(list(zip(*(job["input"][n] for n in names))),
                    dtype=[(n, np.float64) for n in names])


def write(path, rows):
    with open(path, "w") as f:
        f.write("time," + ",".join(OUTPUTS) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")


def typed(name, value):
    return int(value) if name in ENUMS else float(value)


def run_fmpy3(fmu, jobs, out):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    problems = validate_fmu(fmu)
    if problems:
        print("validate_fmu problems:\n" + "\n".join(problems), file=sys.stderr)
        sys.exit(1)
    print("fmpy validate_fmu (FMI 3.0): no problems")
    for job in jobs:
        kw = {}
        if job.get("input"):
            kw["input"] = signal(job)
        start = {k: typed(k, v) for k, v in job["start_values"].items()}
        if job.get("early_return"):
            start["early_return_at_events"] = True
            kw["early_return_allowed"] = True
        r = simulate_fmu(fmu, start_values=start, stop_time=job["stop_time"],
                         output_interval=job["output_interval"], output=OUTPUTS, **kw)
        write(os.path.join(out, "fmpy3_" + job["id"] + ".csv"),
              [[row["time"]] + [row[n] for n in OUTPUTS] for row in r])


def run_fmpy_me(fmu, jobs, out, solver):
    """Model Exchange through fmpy with the events recorded (a row just before and one just
    after each, at its time): CVode at rtol 1e-10, or fmpy's fixed-step Euler at job["euler_step"]."""
    from fmpy import simulate_fmu

    for job in jobs:
        start = {k: typed(k, v) for k, v in job["start_values"].items()}
        # fmpy's Euler steps from output point to output point: its step is the interval.
        kw = dict(solver="CVode", relative_tolerance=1e-10, output_interval=job["output_interval"]) \
            if solver == "cvode" else \
            dict(solver="Euler", step_size=job["euler_step"], output_interval=job["euler_step"])
        r = simulate_fmu(fmu, fmi_type="ModelExchange", start_values=start, stop_time=job["stop_time"],
                         output=OUTPUTS, record_events=True, **kw)
        write(os.path.join(out, f"me_{solver}_" + job["id"] + ".csv"),
              [[row["time"]] + [row[n] for n in OUTPUTS] for row in r])


def run_fmpy(fmu, jobs, out):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    problems = validate_fmu(fmu)
    if problems:
        print("validate_fmu problems:\n" + "\n".join(problems), file=sys.stderr)
        sys.exit(1)
    print("fmpy validate_fmu: no problems")
    for job in jobs:
        if job.get("derivatives"):
            # fmpy 0.3.32's simulate_fmu(set_input_derivatives=True) fails for a single input
            # ("Can only assign sequence of same size"): drive fmpy's FMU2Slave directly.
            write(os.path.join(out, "fmpy_" + job["id"] + ".csv"), fmpy_ramped(fmu, job))
            continue
        kw = {}
        if job.get("input"):
            kw["input"] = signal(job)
            kw["set_input_derivatives"] = bool(job.get("derivatives"))
        start = {k: typed(k, v) for k, v in job["start_values"].items()}
        r = simulate_fmu(fmu, start_values=start, stop_time=job["stop_time"],
                         output_interval=job["output_interval"], output=OUTPUTS, **kw)
        write(os.path.join(out, "fmpy_" + job["id"] + ".csv"),
              [[row["time"]] + [row[n] for n in OUTPUTS] for row in r])


def fmpy_ramped(fmu, job):
    import shutil
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(fmu)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ramped")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0, stopTime=job["stop_time"])
    slave.enterInitializationMode()
    for k, v in job["start_values"].items():
        if k in ENUMS:
            slave.setInteger([vr[k]], [int(v)])
        else:
            slave.setReal([vr[k]], [float(v)])
    t, a = job["input"]["time"], job["input"]["a_in"]
    slave.setReal([vr["a_in"]], [a[0]])
    slave.exitInitializationMode()
    outs = [vr[n] for n in OUTPUTS]
    rows = [[0.0] + slave.getReal(outs)]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        slave.setReal([vr["a_in"]], [a[k]])
        slave.setRealInputDerivatives([vr["a_in"]], [1], [(a[k + 1] - a[k]) / h])
        slave.doStep(currentCommunicationPoint=t[k], communicationStepSize=h)
        rows.append([t[k + 1]] + slave.getReal(outs))
    slave.terminate()
    slave.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)
    return rows


def run_libcosim(fmu, jobs, out):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    for job in jobs:
        step_ns = int(round(job["output_interval"] * 1e9))
        n = int(round(job["stop_time"] / job["output_interval"]))
        execution = CosimExecution.from_step_size(step_size=step_ns)
        slave = CosimLocalSlave(fmu_path=fmu, instance_name="isolator")
        index = execution.add_local_slave(local_slave=slave)
        if index < 0:
            raise SystemExit("libcosim could not add the FMU")
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        for k, v in job["start_values"].items():
            ok = (execution.integer_initial_value(index, refs[k], int(v)) if k in ENUMS
                  else execution.real_initial_value(index, refs[k], float(v)))
            if not ok:
                raise SystemExit(f"libcosim could not set {k} = {v}")
        observer = CosimObserver.create_last_value()
        execution.add_observer(observer=observer)
        vrs = [refs[n_] for n_ in OUTPUTS]
        rows = []
        for k in range(n):
            if not execution.step():
                raise SystemExit(f"libcosim step {k} failed")
            t = execution.status().current_time * 1e-9
            rows.append([t] + list(observer.last_real_values(index, vrs)))
        write(os.path.join(out, "libcosim_" + job["id"] + ".csv"), rows)


def run_ecos(fmu, jobs, out):
    from ecospy.EcosSimulation import EcosSimulation
    from ecospy.EcosSimulationStructure import EcosSimulationStructure

    for job in jobs:
        h = job["output_interval"]
        n = int(round(job["stop_time"] / h))
        ss = EcosSimulationStructure()
        ss.add_model("isolator", fmu)
        ss.add_parameter_set("initials", {f"isolator::{k}": typed(k, v) for k, v in job["start_values"].items()})
        rows = []
        with EcosSimulation(structure=ss, step_size=h) as sim:
            sim.init(parameter_set="initials")
            for _ in range(n):
                sim.step(1)
                rows.append([sim.get_time()] + [sim.get_real(f"isolator::{o}") for o in OUTPUTS])
            sim.terminate()
        write(os.path.join(out, "ecos_" + job["id"] + ".csv"), rows)


def main():
    mode, fmu, jobs_path, out = sys.argv[1:5]
    with open(jobs_path) as f:
        jobs = json.load(f)
    {"fmpy": run_fmpy, "fmpy3": run_fmpy3, "fmpy_me_cvode": lambda *a: run_fmpy_me(*a, "cvode"),
     "fmpy_me_euler": lambda *a: run_fmpy_me(*a, "euler"), "libcosim": run_libcosim, "ecos": run_ecos}[mode](os.path.abspath(fmu), jobs, out)
    print(f"{mode}: {len(jobs)} job(s) done")


if __name__ == "__main__":
    main()
