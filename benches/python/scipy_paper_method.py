#!/usr/bin/env python3
"""The paper's numerical method in SciPy: the two-DOF isolator with Coulomb friction smoothed
as F*erf(a*v), a = 1000 s/m, integrated by solve_ivp (RK45 as MATLAB's ode45, LSODA and Radau
as stand-ins for ode23s), timed per simulation and compared with the exact reference
trajectories in host_tests/reference (absolute x1, x2 on the reference grid, and the peak of
|x1|), all normalised by U = 10.

    target/venv/bin/python benches/python/scipy_paper_method.py [--sweep-stride N] [--repeat N]
        [--sweep-repeat N] [--json PATH]

Part 1 runs every method on the four Table 1 reference cases. Part 2 runs the Table 1 sweep
(k2 in {0.4, 2.5, 10, 250} x F from 0 to 10 step 0.1, m2 = 0.1) with the fastest method that
is at least as accurate as LSODA at rtol 1e-6 on every Table 1 point whose index is a multiple
of --sweep-stride (default 10: 44 of the 404 runs; 1 = all), and reports the time per
simulation (the mean over the points, per k2 and overall) and the extrapolated time of the whole
sweep. Times are wall-clock, one process, one thread; the machine is shared, so each reference
case is timed as the best of --repeat runs and each sweep point as the best of --sweep-repeat
runs (best-of favours SciPy, so the speed ratios derived from it are conservative).

The JSON (--json) is what `cargo run --release -p benches --example paper_method_report [--
PATH]` reads to print the speed ratio of the exact core: "cases" (per reference case and
method: time, max_err, peak_err, nfev), "worst" (per method: [max_err, peak_err, mean time]),
"sweep" (method, runs, per_sim, per_k2, whole_sweep_estimate, ...).
"""

import argparse
import json
import math
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.special import erf

U = 10.0
A_SMOOTH = 1000.0
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
REF = os.path.join(ROOT, "host_tests", "reference")
CASES = [("tdof_k0.4_F0.6", 0.4, 0.6), ("tdof_k2.5_F3.1", 2.5, 3.1), ("tdof_k10_F5.3", 10.0, 5.3), ("tdof_k250_F4", 250.0, 4.0)]
# (label, method, rtol, atol): ode45's default tolerances, and the tighter runs.
METHODS = [
    ("RK45 rtol 1e-3 (ode45 default)", "RK45", 1e-3, 1e-6),
    ("RK45 rtol 1e-6", "RK45", 1e-6, 1e-9),
    ("LSODA rtol 1e-6", "LSODA", 1e-6, 1e-9),
    ("Radau rtol 1e-6", "Radau", 1e-6, 1e-9),
    ("LSODA rtol 1e-9", "LSODA", 1e-9, 1e-12),
]


def first_period(m1, m2, k1, k2):
    """T1 of the friction-free two-DOF system, s."""
    a = (k1 + k2) / m1
    d = k2 / m2
    b = k2 * k2 / (m1 * m2)
    hi = 0.5 * (a + d) + math.sqrt(max(0.25 * (a - d) ** 2 + b, 0.0))
    lo = (k1 * k2 / (m1 * m2)) / hi
    return 2.0 * math.pi / math.sqrt(lo)


class Model:
    """y = [z1, z2, v1, v2], relative to the base; F*erf(a*v2) on mass 2."""

    def __init__(self, k2, f, m1=1.0, m2=0.1, k1=1.0):
        self.m1, self.m2, self.k1, self.k2, self.f = m1, m2, k1, k2, f
        self.tp = first_period(m1, m2, k1, k2)
        self.omega = 2.0 * math.pi / self.tp
        self.amp = 0.5 * U * self.omega**2

    def rhs(self, t, y):
        ab = self.amp * math.cos(self.omega * t)
        spring = self.k2 * (y[0] - y[1])
        fr = self.f * math.erf(A_SMOOTH * y[3])
        return [y[2], y[3], -(self.k1 * y[0] + spring) / self.m1 - ab, (spring - fr) / self.m2 - ab]

    def jac(self, t, y):
        dfr = self.f * A_SMOOTH * 2.0 / math.sqrt(math.pi) * math.exp(-((A_SMOOTH * y[3]) ** 2))
        k1, k2, m1, m2 = self.k1, self.k2, self.m1, self.m2
        return np.array(
            [
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [-(k1 + k2) / m1, k2 / m1, 0.0, 0.0],
                [k2 / m2, -k2 / m2, 0.0, -dfr / m2],
            ]
        )

    def base(self, t):
        return 0.5 * U * (1.0 - np.cos(self.omega * np.asarray(t)))


def solve(model, method, rtol, atol, t_eval):
    """One pulse from rest; returns (absolute x1, x2 at t_eval, peak |x1| over steps and outputs, nfev)."""
    kw = {}
    if method in ("Radau", "BDF", "LSODA"):
        kw["jac"] = model.jac
    sol = solve_ivp(model.rhs, (0.0, model.tp), [0.0, 0.0, 0.0, 0.0], method=method, rtol=rtol, atol=atol, t_eval=t_eval, **kw)
    if not sol.success:
        raise RuntimeError(sol.message)
    x1 = sol.y[0] + model.base(sol.t)
    x2 = sol.y[1] + model.base(sol.t)
    return x1, x2, float(np.max(np.abs(x1))), sol.nfev


def reference(case):
    data = np.loadtxt(os.path.join(REF, case + ".csv"), delimiter=",", skiprows=1)
    with open(os.path.join(REF, case + ".json")) as f:
        summary = json.load(f)
    return data[:, 0], data[:, 2], data[:, 4], summary["peak_x1"]


def timed(fn, repeat):
    best = math.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep-stride", type=int, default=10, help="run every N-th point of the 404-point Table 1 sweep (1 = all)")
    ap.add_argument("--repeat", type=int, default=1, help="time each reference case as the best of N runs")
    ap.add_argument("--sweep-repeat", type=int, default=1, help="time each sweep point as the best of N runs")
    ap.add_argument("--json", help="also write the results as JSON to this path")
    ap.add_argument("--sweep-only", action="store_true", help="skip part 1 and run the sweep with LSODA rtol 1e-6")
    args = ap.parse_args()

    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, scipy {__import__('scipy').__version__}")
    print("== part 1: four Table 1 reference cases, erf a = 1000, errors against the exact references (/U)")
    print(f"{'case':<16} {'method':<32} {'time/sim s':>11} {'max err/U':>11} {'peak err/U':>11} {'nfev':>9}")
    results = {"cases": [], "sweep": None}
    worst = {label: [0.0, 0.0, 0.0] for label, *_ in METHODS}
    for case, k2, f in [] if args.sweep_only else CASES:
        t, x1r, x2r, peak_r = reference(case)
        model = Model(k2, f)
        assert abs(model.tp - t[-1]) < 1e-9, (model.tp, t[-1])
        for label, method, rtol, atol in METHODS:
            (x1, x2, peak, nfev), dt = timed(lambda: solve(model, method, rtol, atol, t), args.repeat)
            err = max(np.max(np.abs(x1 - x1r)), np.max(np.abs(x2 - x2r))) / U
            perr = abs(peak - peak_r) / U
            w = worst[label]
            w[0], w[1], w[2] = max(w[0], err), max(w[1], perr), w[2] + dt / len(CASES)
            print(f"{case:<16} {label:<32} {dt:>11.4f} {err:>11.2e} {perr:>11.2e} {nfev:>9}", flush=True)
            results["cases"].append(dict(case=case, method=label, time=dt, max_err=err, peak_err=perr, nfev=nfev))
    print("-- worst error and mean time per simulation over the four cases")
    for label, (e, p, t) in [] if args.sweep_only else worst.items():
        print(f"{label:<32} mean {t:.4f} s/sim, max err/U {e:.2e}, peak err/U {p:.2e}")
    results["worst"] = {} if args.sweep_only else worst

    # The fastest method at least as accurate as LSODA at rtol 1e-6 (the stand-in for ode23s).
    ref_err = worst["LSODA rtol 1e-6"][0]
    ok = [(t, label) for label, (e, p, t) in worst.items() if e <= ref_err * (1 + 1e-9)]
    _, best_label = (0.0, "LSODA rtol 1e-6") if args.sweep_only else min(ok)
    _, method, rtol, atol = next(m for m in METHODS if m[0] == best_label)
    print(f"== part 2: the Table 1 sweep with {best_label} (fastest at LSODA-1e-6 accuracy or better)")
    points = [(k2, round(i * 0.1, 10)) for k2 in (0.4, 2.5, 10.0, 250.0) for i in range(101)]
    chosen = points[:: args.sweep_stride]
    t0 = time.perf_counter()
    times = {}
    for k2, f in chosen:
        model = Model(k2, f)
        _, times[(k2, f)] = timed(lambda: solve(model, method, rtol, atol, None), args.sweep_repeat)
    el = time.perf_counter() - t0
    per = sum(times.values()) / len(chosen)
    per_k2 = {}
    for k2 in sorted({k for k, _ in chosen}):
        ts = [t for (k, _), t in times.items() if k == k2]
        per_k2[str(k2)] = sum(ts) / len(ts)
        print(f"  k2 = {k2:<6} {len(ts):>4} runs, mean {per_k2[str(k2)]:.4f} s/sim, fastest {min(ts):.4f}, slowest {max(ts):.4f}")
    print(
        f"{len(chosen)} of {len(points)} runs (each the best of {args.sweep_repeat}; {el:.2f} s in all): "
        f"{per:.4f} s/sim, whole sweep about {per * len(points):.1f} s"
    )
    results["sweep"] = dict(
        method=best_label,
        runs=len(chosen),
        repeat=args.sweep_repeat,
        seconds=sum(times.values()),
        wall_seconds=el,
        per_sim=per,
        per_k2=per_k2,
        whole_sweep_estimate=per * len(points),
    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
