"""Peak |x1| of one pulse through the FMU in fmpy: fmpy_demo.py FMU STOP STEP NAME=VALUE..."""
import sys

from fmpy import simulate_fmu

fmu, stop, step = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
start_values = {k: float(v) for k, v in (a.split("=") for a in sys.argv[4:])}
r = simulate_fmu(fmu, start_values=start_values, stop_time=stop, output_interval=step, output=["peak_x1"])
print(repr(float(r["peak_x1"][-1])))
