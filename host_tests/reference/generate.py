#!/usr/bin/env python3
"""Independent reference solver for the friction shock-isolator model.

Writes cases.json and, for every case, CASE.csv + CASE.json into the folder
of this script.  `--check` additionally re-runs everything at tighter
tolerances, compares against the analytic friction-free SDOF solution and
prints a summary.  See README.md in this folder.

Model (base-relative coordinates z = x - u):
  config 1:  m1 z1'' + c1 z1' + k1 z1 + f = -m1 a_b          (friction on DOF 1)
  config 2:  m1 z1'' + c1 z1' + k1 z1 + c2(z1'-z2') + k2(z1-z2) = -m1 a_b
             m2 z2'' + c2(z2'-z1') + k2(z2-z1) + f            = -m2 a_b
             (friction on DOF 2)
Exact Coulomb friction with stick.  The solver is event driven: each mode
(slip+, slip-, stick) is a linear ODE y' = A y + b(t) integrated with
scipy's DOP853 until a terminal event ends the mode.

Requires numpy and scipy.
"""

import argparse
import bisect
import json
import math
import os
import sys

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

EPS = sys.float_info.epsilon
HERE = os.path.dirname(os.path.abspath(__file__))

STICK, SLIP_POS, SLIP_NEG = 0, 1, -1
MODE_NAME = {STICK: "stick", SLIP_POS: "slip+", SLIP_NEG: "slip-"}

DEFAULTS = dict(
    configuration=2, m1=1.0, m2=0.1, k1=1.0, k2=2.5, c1=0.0, c2=0.0,
    F=3.1, static_friction_ratio=1.0, pulse_amplitude=10.0, pulse_duration=0.0,
)

# Taylor order used for the analytic step-off after a switch and for the
# trend test at |f_req| == Fs.  With h = STEP_OFF_FRACTION * T_min the
# truncation error is ~ (2 pi 1e-5)^(ORDER+1)/(ORDER+1)!  -- far below eps.
TAYLOR_ORDER = 10
STEP_OFF_FRACTION = 1e-5


def first_period(p):
    """T1 of the undamped, friction-free system (used when pulse_duration=0)."""
    if int(p["configuration"]) == 1:
        return 2.0 * math.pi * math.sqrt(p["m1"] / p["k1"])
    m1, m2, k1, k2 = p["m1"], p["m2"], p["k1"], p["k2"]
    # eigenvalues of M^-1 K, K = [[k1+k2, -k2], [-k2, k2]]
    tr = (k1 + k2) / m1 + k2 / m2
    det = k1 * k2 / (m1 * m2)
    # smallest root written without cancellation
    lam_min = 2.0 * det / (tr + math.sqrt(tr * tr - 4.0 * det))
    return 2.0 * math.pi / math.sqrt(lam_min)


class Model:
    """Linear mode equations, base excitation and friction law."""

    def __init__(self, params):
        p = dict(DEFAULTS)
        p.update(params)
        self.p = p
        self.cfg = int(p["configuration"])
        if self.cfg == 1:
            self.n = 1
            M = np.array([p["m1"]])
            K = np.array([[p["k1"]]])
            C = np.array([[p["c1"]]])
            self.j = 0
        elif self.cfg == 2:
            self.n = 2
            M = np.array([p["m1"], p["m2"]])
            k1, k2, c1, c2 = p["k1"], p["k2"], p["c1"], p["c2"]
            K = np.array([[k1 + k2, -k2], [-k2, k2]])
            C = np.array([[c1 + c2, -c2], [-c2, c2]])
            self.j = 1
        else:
            raise ValueError("configuration must be 1 or 2")
        n, j = self.n, self.j
        self.M, self.K, self.C = M, K, C
        self.U = float(p["pulse_amplitude"])
        self.Tp = float(p["pulse_duration"]) or first_period(p)
        self.Omega = 2.0 * math.pi / self.Tp
        self.A0 = 0.5 * self.U * self.Omega ** 2      # peak base acceleration
        self.Fk = float(p["F"])
        ratio = float(p["static_friction_ratio"])
        if ratio < 1.0:
            raise ValueError("static_friction_ratio must be >= 1")
        self.Fs = ratio * self.Fk
        self.mj = M[j]

        # y = [z_1..z_n, v_1..v_n]
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -K / M[:, None]
        A[n:, n:] = -C / M[:, None]
        A_stick = A.copy()
        A_stick[n + j, :] = 0.0          # v_j' = 0 (and v_j = 0 => z_j' = 0)
        self.A = {SLIP_POS: A, SLIP_NEG: A, STICK: A_stick}
        # rows that receive the inertial load -a_b(t)
        mask = np.zeros(2 * n)
        mask[n:] = 1.0
        mask_stick = mask.copy()
        mask_stick[n + j] = 0.0
        self.load_mask = {SLIP_POS: mask, SLIP_NEG: mask, STICK: mask_stick}
        # constant friction term in the slip modes: -s F / m_j on v_j'
        self.fric = {}
        for s in (SLIP_POS, SLIP_NEG):
            f = np.zeros(2 * n)
            f[n + j] = -s * self.Fk / M[j]
            self.fric[s] = f
        self.fric[STICK] = np.zeros(2 * n)
        # f_req = c_f . y - m_j a_b(t): all non-friction forces on DOF j
        self.c_f = -np.concatenate([K[j], C[j]])

        # time / force / velocity scales for tolerances
        evals = np.linalg.eigvals(np.diag(1.0 / M) @ K).real
        w_max = math.sqrt(max(evals.max(), 1e-300))
        self.T_min = min(2.0 * math.pi / w_max, self.Tp)
        self.h_off = STEP_OFF_FRACTION * self.T_min
        self.vscale = self.U * 2.0 * math.pi / first_period(p)
        fscale = max(self.Fs, float(np.max(M)) * self.A0)
        self.ftol = 1e-9 * fscale
        self.vtol = 1e-9 * self.vscale

    # ---- base motion -------------------------------------------------
    def ab_deriv(self, t, k, phase):
        """k-th time derivative of the base acceleration (phase 1 = pulse on)."""
        if phase == 0:
            return 0.0
        w = self.Omega
        x = w * t
        c = (math.cos(x), -math.sin(x), -math.cos(x), math.sin(x))[k % 4]
        return self.A0 * w ** k * c

    def u(self, t):
        # U/2 (1 - cos) written as U sin^2 to avoid cancellation near t=0
        if t < 0.0 or t > self.Tp:
            return 0.0
        return self.U * math.sin(0.5 * self.Omega * t) ** 2

    def du(self, t, phase):
        if phase == 0:
            return 0.0
        return 0.5 * self.U * self.Omega * math.sin(self.Omega * t)

    # ---- mode dynamics -------------------------------------------------
    def rhs(self, mode, phase):
        A, mask, fr = self.A[mode], self.load_mask[mode], self.fric[mode]

        def f(t, y):
            return A @ y + fr - self.ab_deriv(t, 0, phase) * mask
        return f

    def taylor(self, t0, y0, mode, phase, order=TAYLOR_ORDER):
        """Exact derivatives y^(k)(t0), k=0..order, of the mode ODE."""
        A, mask = self.A[mode], self.load_mask[mode]
        D = [np.array(y0, dtype=float)]
        for k in range(order):
            b = -self.ab_deriv(t0, k, phase) * mask
            if k == 0:
                b = b + self.fric[mode]
            D.append(A @ D[k] + b)
        return D

    @staticmethod
    def taylor_eval(D, h):
        out = np.zeros_like(D[0])
        fact = 1.0
        hk = 1.0
        for k, d in enumerate(D):
            if k:
                fact *= k
                hk *= h
            out = out + d * (hk / fact)
        return out

    def f_req(self, t, y, phase):
        return float(self.c_f @ y) - self.mj * self.ab_deriv(t, 0, phase)

    def f_req_increment(self, t0, D, h, phase):
        """f_req(t0+h) - f_req(t0) from the Taylor series (no cancellation)."""
        acc = 0.0
        fact = 1.0
        hk = 1.0
        for k in range(1, len(D)):
            fact *= k
            hk *= h
            dk = float(self.c_f @ D[k]) - self.mj * self.ab_deriv(t0, k, phase)
            acc += dk * hk / fact
        return acc

    # ---- events ----------------------------------------------------------
    def terminal_events(self, mode, phase):
        """(function, direction, expected sign inside the mode, kind)."""
        n, j = self.n, self.j
        if mode != STICK:
            s = mode

            def g(t, y):
                return s * y[n + j]
            return [(g, -1, +1, "slip_end")]
        Fs = self.Fs

        def g_up(t, y):
            return self.f_req(t, y, phase) - Fs

        def g_dn(t, y):
            return self.f_req(t, y, phase) + Fs
        return [(g_up, +1, -1, "break+"), (g_dn, -1, +1, "break-")]

    def switch_slope(self, mode, phase):
        """Time derivative of the mode's switching function(s)."""
        n, j = self.n, self.j
        A, mask, fr = self.A[mode], self.load_mask[mode], self.fric[mode]
        if mode != STICK:
            row, s = A[n + j], mode

            def dg(t, y):      # s * a_j
                return s * (float(row @ y) + fr[n + j] - self.ab_deriv(t, 0, phase))
            return dg
        cA = self.c_f @ A

        def dg(t, y):          # d f_req / dt  (same for both stick events)
            ydot_load = -self.ab_deriv(t, 0, phase) * mask
            return (float(cA @ y) + float(self.c_f @ ydot_load)
                    - self.mj * self.ab_deriv(t, 1, phase))
        return dg

    def peak_events(self, mode, phase):
        """x_i' = v_i + u'(t) = 0, skipping those identically zero."""
        n = self.n
        evs = []
        for i in range(n):
            if mode == STICK and i == self.j and phase == 0:
                continue   # stuck mass after the pulse: x_j' == 0 identically

            def g(t, y, i=i):
                return y[n + i] + self.du(t, phase)
            evs.append((g, i))
        return evs

    # ---- switching logic ---------------------------------------------------
    def decide(self, t, y, mode, phase, slip_ended):
        """Mode right after time t.  Returns (new_mode, state).

        slip_ended: the call follows a slip-velocity zero crossing, so v_j is
        zero (set exactly).  Otherwise (interval start at 0 or Tp) a slipping
        mass keeps slipping unless its velocity is already ~0.
        """
        n, j = self.n, self.j
        y = np.array(y, dtype=float)
        if mode != STICK:
            if not slip_ended and mode * y[n + j] > self.vtol:
                return mode, y
            y[n + j] = 0.0
        fr = self.f_req(t, y, phase)
        s = SLIP_POS if fr >= 0.0 else SLIP_NEG
        excess = abs(fr) - self.Fs
        if excess > self.ftol:
            return s, y
        if excess < -self.ftol:
            return STICK, y
        # |f_req| == Fs to roundoff: either a genuine breakaway (|f_req|
        # increasing) or a tangential touch.  Decide on the trend of
        # s*f_req under stick dynamics over a small probe step; the step is
        # larger than the time uncertainty of an ill-conditioned (tangent)
        # root, so a touch located slightly before its apex is still seen
        # as a touch.
        D = self.taylor(t, y, STICK, phase)
        trend = s * self.f_req_increment(t, D, self.h_off, phase)
        return (s if trend > 0.0 else STICK), y


class Segment:
    """One mode on [t0, t_end]: Taylor polynomial on [t0, t1], dense output after."""

    def __init__(self, mode, phase, t0, t1, t_end, D, sol, y_end):
        self.mode, self.phase = mode, phase
        self.t0, self.t1, self.t_end = t0, t1, t_end
        self.D, self.sol, self.y_end = D, sol, y_end

    def y(self, t):
        if self.sol is None or t <= self.t1:
            return Model.taylor_eval(self.D, t - self.t0)
        return self.sol(t)


def simulate(model, stop, rtol=1e-12, atol_factor=1e-13):
    n, j = model.n, model.j
    atol = np.concatenate([np.full(n, atol_factor * model.U),
                           np.full(n, atol_factor * model.vscale)])
    max_step = model.T_min / 16.0
    Tp = model.Tp
    if stop > Tp:
        intervals = [(0.0, Tp, 1), (Tp, stop, 0)]
    else:
        intervals = [(0.0, stop, 1)]

    segs, trans_t, trans_k = [], [], []
    missed_pairs = [0]    # root pairs recovered via the extremum check
    peak = [0.0, 0.0]
    peak_t = [0.0, 0.0]

    def note_peak(t, y):
        ub = model.u(t)
        for i in range(n):
            x = abs(y[i] + ub)
            if x > peak[i]:
                peak[i], peak_t[i] = x, t

    def record(t, old, new):
        if new != old:
            trans_t.append(float(t))
            trans_k.append(f"{MODE_NAME[old]}->{MODE_NAME[new]}")

    y = np.zeros(2 * n)
    mode = STICK          # at rest on the base just before t = 0
    for (ta, tb, phase) in intervals:
        t = ta
        new, y = model.decide(t, y, mode, phase, slip_ended=False)
        record(t, mode, new)
        mode = new
        while t < tb:
            term = model.terminal_events(mode, phase)
            D = model.taylor(t, y, mode, phase)
            h = model.h_off
            if tb - t <= 2.0 * h:
                # remaining piece too short for solve_ivp: Taylor all the way
                y_end = Model.taylor_eval(D, tb - t)
                for g, _, sgn, kind in term:
                    gv = sgn * g(tb, y_end)
                    tol = 1e3 * (model.vtol if kind == "slip_end" else model.ftol)
                    if gv < -tol:
                        raise RuntimeError(f"event {kind} inside final Taylor piece at t={t}")
                segs.append(Segment(mode, phase, t, tb, tb, D, None, y_end))
                note_peak(tb, y_end)
                t, y = tb, y_end
                break
            # Step off the switch point by an exact Taylor step so the
            # event functions (0 at the switch, possibly with 0 slope when
            # Fs == F) are strictly on the correct side when solve_ivp starts.
            t1 = t + h
            y1 = Model.taylor_eval(D, h)
            for g, _, sgn, kind in term:
                gv = sgn * g(t1, y1)
                if not gv > 0.0:
                    raise RuntimeError(
                        f"mode {MODE_NAME[mode]} at t={t}: event {kind} not cleared "
                        f"after step-off (g={gv!r}); genuine ultra-short mode?")
            ev_funcs, ev_info = [], []

            def add_event(g, terminal, direction, info):
                def fn(tt, yy):
                    return g(tt, yy)
                fn.terminal = terminal
                fn.direction = direction
                ev_funcs.append(fn)
                ev_info.append(info)
            for g, direction, _, kind in term:
                add_event(g, True, direction, ("term", kind))
            # Roots of the switching function's time derivative (extrema of
            # f_req in stick, of v_j in slip).  solve_ivp only compares signs
            # at step ends, so a pair of roots inside one step (a short
            # excursion of |f_req| over Fs, or of v_j through 0) would be
            # missed; between consecutive extrema the switching functions are
            # monotone, so checking their sign at every extremum catches it.
            add_event(model.switch_slope(mode, phase), False, 0, ("ext", None))
            for g, i in model.peak_events(mode, phase):
                add_event(g, False, 0, ("peak", i))
            sol = solve_ivp(model.rhs(mode, phase), (t1, tb), y1, method="DOP853",
                            rtol=rtol, atol=atol, dense_output=True,
                            events=ev_funcs, max_step=max_step)
            if sol.status < 0:
                raise RuntimeError(sol.message)
            hit = None
            for (typ, kind), ts, ys in zip(ev_info, sol.t_events, sol.y_events):
                if typ == "term" and len(ts):
                    if hit is None or ts[0] < hit[0]:
                        hit = (float(ts[0]), np.array(ys[0]), kind)
            ext_t = sorted(float(x) for (typ, _), ts in zip(ev_info, sol.t_events)
                           if typ == "ext" for x in ts)
            prev = t1
            for tau in ext_t:
                if hit is not None and tau >= hit[0]:
                    break
                found = None
                for g, _, sgn, kind in term:
                    ga, gb = g(prev, sol.sol(prev)), g(tau, sol.sol(tau))
                    if sgn * gb < 0.0 and sgn * ga > 0.0:
                        tr = brentq(lambda q: g(q, sol.sol(q)), prev, tau,
                                    xtol=4 * EPS, rtol=4 * EPS)
                        if found is None or tr < found[0]:
                            found = (tr, sol.sol(tr), kind)
                if found is not None:
                    hit = found
                    missed_pairs[0] += 1
                    break
                prev = tau
            if hit is None:
                t_end, y_end = tb, sol.y[:, -1]
            else:
                t_end, y_end = hit[0], hit[1]
            note_peak(t, y)
            note_peak(t1, y1)
            for (typ, _), ts, ys in zip(ev_info, sol.t_events, sol.y_events):
                if typ == "peak":
                    for te, ye in zip(ts, ys):
                        if te <= t_end:
                            note_peak(te, ye)
            segs.append(Segment(mode, phase, t, t1, t_end, D, sol.sol, y_end))
            note_peak(t_end, y_end)
            t, y = t_end, y_end
            if hit is None:
                break
            new, y = model.decide(t, y, mode, phase, slip_ended=(hit[2] == "slip_end"))
            record(t, mode, new)
            mode = new
    # friction work: F |dz_j| over slip segments (z_j is monotone in a slip)
    work = 0.0
    for sg in segs:
        if sg.mode != STICK:
            work += model.Fk * abs(sg.y_end[j] - sg.D[0][j])
    return dict(segments=segs, trans_t=trans_t, trans_k=trans_k, peak=peak,
                peak_t=peak_t, work=work, final_mode=mode,
                missed_pairs=missed_pairs[0])


def sample(model, res, stop, dt):
    """Rows at k*dt, k=0..N; 'stuck' is the mode right after that time."""
    segs = res["segments"]
    starts = [s.t0 for s in segs]
    N = int(round(stop / dt))
    rows = []
    for k in range(N + 1):
        t = k * dt
        te = min(t, stop)
        i = max(bisect.bisect_right(starts, te) - 1, 0)
        sg = segs[i]
        y = sg.y(min(te, sg.t_end))
        ub = model.u(te)
        dub = model.du(te, 1 if te < model.Tp else 0)
        n = model.n
        x1, v1 = y[0] + ub, y[n] + dub
        if n == 2:
            x2, v2 = y[1] + ub, y[3] + dub
        else:
            x2, v2 = 0.0, 0.0
        # the printed time is the one evaluated (k*dt clamped to stop_time,
        # which only matters for the last row: k*dt may exceed it by an ulp)
        rows.append((te, ub, x1, v1, x2, v2, 1 if sg.mode == STICK else 0))
    return rows


TWO_PI = 2.0 * math.pi


def case_list():
    def c(cid, note, stop_mult, **kw):
        p = dict(DEFAULTS)
        p.update(kw)
        p = {k: (int(v) if k == "configuration" else float(v)) for k, v in p.items()}
        tp = float(p["pulse_duration"]) or first_period(p)
        # pulse_duration stays 0 (= "one first natural period T1"); the
        # resulting Tp is listed as tp for convenience.
        return dict(id=cid, description=note, params=p, tp=tp,
                    stop_time=stop_mult * tp, output_interval=tp / 200.0)
    sd = dict(configuration=1, m1=1.0, k1=1.0, c1=0.0)
    return [
        c("sdof_F0", "SDOF, no friction; analytic x1 = 5(1-cos t) - 2.5 t sin t, peak/U = 1.70514",
          1, F=0.0, **sd),
        c("sdof_F1.5", "SDOF, F=1.5", 1, F=1.5, **sd),
        c("sdof_F3", "SDOF, F=3", 1, F=3.0, **sd),
        c("sdof_F4", "SDOF, F=4 (paper: peak/U ~ 0.99)", 1, F=4.0, **sd),
        c("sdof_F5", "SDOF, F=5 = peak inertial load: stuck throughout, peak/U = 1",
          1, F=5.0, **sd),
        c("tdof_k0.4_F0.6", "2DOF m2=0.1 k2=0.4 F=0.6 (paper: peak/U ~ 1.5617)", 1,
          configuration=2, m2=0.1, k2=0.4, F=0.6),
        c("tdof_k2.5_F3.1", "2DOF defaults", 1, configuration=2),
        c("tdof_k10_F5.3", "2DOF k2=10 F=5.3", 1, configuration=2, k2=10.0, F=5.3),
        c("tdof_k250_F4", "2DOF stiff k2=250 F=4", 1, configuration=2, k2=250.0, F=4.0),
        c("tdof_mu1_k0.4_F1", "2DOF m2=1 k2=0.4 F=1, run 2 Tp", 2,
          configuration=2, m2=1.0, k2=0.4, F=1.0),
        c("sdof_damped_static", "SDOF c1=0.05 F=2 Fs=1.4F, run 3 Tp", 3,
          F=2.0, static_friction_ratio=1.4, **dict(sd, c1=0.05)),
        c("tdof_damped_static", "2DOF c1=0.03 c2=0.02 F=1.2 Fs=1.3F, run 3 Tp", 3,
          configuration=2, c1=0.03, c2=0.02, F=1.2, static_friction_ratio=1.3),
        c("sdof_grazing", "SDOF F=2 Fs=F (zero-slope restarts), run 3 Tp", 3,
          F=2.0, static_friction_ratio=1.0, **sd),
        c("tdof_grazing", "2DOF defaults with F=2 (Fs=F), run 3 Tp", 3,
          configuration=2, F=2.0),
        # Extra (not in the original list): a stuck mass broken loose by the
        # jump of a_b at Tp (f_req(Tp-) = 1.58 inside the cone, f_req(Tp+) =
        # 3.39 > Fs = 3.35).  Also exercises an explicit pulse_duration.
        c("tdof_tp_breakaway", "2DOF defaults, F=3.35, Tp = T1/2 explicit: stick->slip+ at Tp",
          2, configuration=2, F=3.35, pulse_duration=0.5 * first_period(DEFAULTS)),
    ]


def run_case(case, rtol=1e-12, atol_factor=1e-13):
    model = Model(case["params"])
    res = simulate(model, case["stop_time"], rtol, atol_factor)
    rows = sample(model, res, case["stop_time"], case["output_interval"])
    return model, res, rows


def summary_json(model, res):
    return dict(
        tp=model.Tp,
        peak_x1=res["peak"][0],
        peak_x2=res["peak"][1] if model.n == 2 else 0.0,
        peak_x1_time=res["peak_t"][0],
        peak_x2_time=res["peak_t"][1] if model.n == 2 else 0.0,
        peak_x1_over_U=res["peak"][0] / model.U,
        peak_x2_over_U=(res["peak"][1] / model.U) if model.n == 2 else 0.0,
        events=len(res["trans_t"]),
        event_times=res["trans_t"],
        event_kinds=res["trans_k"],
        dissipated_energy=res["work"],
        final_mode=MODE_NAME[res["final_mode"]],
    )


def write_all(outdir):
    cases = case_list()
    with open(os.path.join(outdir, "cases.json"), "w") as fh:
        json.dump(dict(generator="generate.py", scipy=scipy.__version__,
                       numpy=np.__version__, cases=cases), fh, indent=2)
        fh.write("\n")
    results = {}
    for case in cases:
        model, res, rows = run_case(case)
        with open(os.path.join(outdir, case["id"] + ".csv"), "w") as fh:
            fh.write("time,x_base,x1,v1,x2,v2,stuck\n")
            for r in rows:
                fh.write(",".join(repr(float(v)) for v in r[:6]) + f",{r[6]}\n")
        summ = summary_json(model, res)
        with open(os.path.join(outdir, case["id"] + ".json"), "w") as fh:
            json.dump(summ, fh, indent=2)
            fh.write("\n")
        results[case["id"]] = (model, res, rows, summ)
        print(f"{case['id']:20s} peak_x1/U={summ['peak_x1_over_U']:.10f} "
              f"peak_x2/U={summ['peak_x2_over_U']:.10f} events={summ['events']:3d} "
              f"W={summ['dissipated_energy']:.10g} final={summ['final_mode']}")
    return cases, results


def physics_check(model, res):
    """Constraint and energy-balance audit of one run (dense sampling).

    Returns (worst stick-cone violation / Fs, worst wrong-sign slip velocity
    / vscale, energy-balance residual relative to the input work).
    Energy in the relative frame: E = v.Mv/2 + z.Kz/2,
      dE/dt = -a_b sum(m_i v_i) - v.Cv - f v_j,
    so E_end - E_0 = W_in - W_damp - W_friction.
    """
    n, j = model.n, model.j
    xg, wg = np.polynomial.legendre.leggauss(20)
    cone = -math.inf      # closest approach of |f_req| to Fs while stuck
    vwrong = -math.inf    # closest approach of s*v_j to 0 while slipping
    w_in = w_damp = 0.0
    for sg in res["segments"]:
        L = sg.t_end - sg.t0
        if L <= 0.0:
            continue
        m = max(1, int(math.ceil(L / (model.T_min / 40.0))))
        edges = np.linspace(sg.t0, sg.t_end, m + 1)
        for a, b in zip(edges[:-1], edges[1:]):
            for xi, wi in zip(xg, wg):
                t = 0.5 * (a + b) + 0.5 * (b - a) * xi
                y = sg.y(t)
                v = y[n:]
                w = 0.5 * (b - a) * wi
                w_in += -w * model.ab_deriv(t, 0, sg.phase) * float(model.M @ v)
                w_damp += w * float(v @ model.C @ v)
                if sg.mode == STICK:
                    if model.Fs > 0.0:
                        cone = max(cone, (abs(model.f_req(t, y, sg.phase)) - model.Fs) / model.Fs)
                else:
                    vwrong = max(vwrong, -sg.mode * v[j] / model.vscale)
    yend = res["segments"][-1].y_end
    z, v = yend[:n], yend[n:]
    e_end = 0.5 * float(v @ (model.M * v)) + 0.5 * float(z @ model.K @ z)
    resid = (e_end - (w_in - w_damp - res["work"])) / max(abs(w_in), 1e-300)
    return cone, vwrong, resid


def check(cases, results):
    print("\n== physics audit (dense sampling of every segment) ==")
    for case in cases:
        model, res = results[case["id"]][:2]
        cone, vwrong, resid = physics_check(model, res)
        print(f"{case['id']:20s} max(|f_req|-Fs)/Fs stuck={cone:+.1e} "
              f"max(-s*v_j)/vscale slipping={vwrong:+.1e} energy residual={resid:+.1e} "
              f"recovered root pairs={res['missed_pairs']}")
    print("\n== self-check: rerun at rtol=1e-13, atol factor 1e-14 ==")
    worst = 0.0
    for case in cases:
        model, res, rows, summ = results[case["id"]]
        _, res2, rows2 = run_case(case, rtol=1e-13, atol_factor=1e-14)
        a = np.array([[r[2], r[4]] for r in rows])
        b = np.array([[r[2], r[4]] for r in rows2])
        d = float(np.max(np.abs(a - b))) / model.U
        dpk = max(abs(res["peak"][i] - res2["peak"][i]) for i in range(model.n)) / model.U
        same_ev = res["trans_k"] == res2["trans_k"]
        dte = (max((abs(x - y) for x, y in zip(res["trans_t"], res2["trans_t"])), default=0.0)
               if same_ev else float("nan"))
        dw = abs(res["work"] - res2["work"])
        worst = max(worst, d)
        print(f"{case['id']:20s} max|dx|/U={d:.2e} dpeak/U={dpk:.2e} "
              f"events_same={same_ev} max|dt_event|={dte:.2e} dW={dw:.2e}")
    print(f"worst max|dx|/U over all cases: {worst:.2e}")

    print("\n== analytic check sdof_F0 (U=10, Tp=2pi, m=k=1) ==")
    case = next(c for c in cases if c["id"] == "sdof_F0")
    model, res, rows, summ = results["sdof_F0"]
    t = np.array([r[0] for r in rows])
    x1 = np.array([r[2] for r in rows])
    v1 = np.array([r[3] for r in rows])
    ub = np.array([r[1] for r in rows])
    yan = 5.0 * (1.0 - np.cos(t)) - 2.5 * t * np.sin(t)
    dyan = 2.5 * np.sin(t) - 2.5 * t * np.cos(t)
    print(f"max|x1 - y|/U (y as ABSOLUTE displacement) = {np.max(np.abs(x1 - yan)) / 10:.2e}")
    print(f"max|v1 - y'|/U                              = {np.max(np.abs(v1 - dyan)) / 10:.2e}")
    print(f"max|z1 - y|/U (y as RELATIVE displacement) = {np.max(np.abs(x1 - ub - yan)) / 10:.2e}")
    # analytic peak: y' = 2.5 (sin t - t cos t) = 0  <=>  tan t = t, t in (pi, 3pi/2)
    ts = brentq(lambda s: math.sin(s) - s * math.cos(s), math.pi + 0.1, 1.5 * math.pi - 1e-9,
                xtol=1e-15, rtol=4 * sys.float_info.epsilon)
    ypk = 5.0 * (1.0 - math.cos(ts)) - 2.5 * ts * math.sin(ts)
    print(f"analytic peak |x1|/U = {abs(ypk) / 10:.15f} at t = {ts:.15f}")
    print(f"solver   peak |x1|/U = {res['peak'][0] / 10:.15f} at t = {res['peak_t'][0]:.15f}"
          f"  (diff {abs(res['peak'][0] - abs(ypk)) / 10:.1e})")
    print("\n== peaks ==")
    for case in cases:
        s = results[case["id"]][3]
        print(f"{case['id']:20s} peak_x1/U={s['peak_x1_over_U']:.12f} "
              f"peak_x2/U={s['peak_x2_over_U']:.12f}")


def sweep(count, seed=7):
    """Robustness sweep: random parameter sets (both configurations, Fs == F
    often), each solved at two tolerance levels; the event sequences must
    agree and the solver must not raise."""
    import random
    rnd = random.Random(seed)
    bad = 0
    for _ in range(count):
        cfg = rnd.choice([1, 2])
        p = dict(DEFAULTS, configuration=cfg, m2=rnd.choice([0.1, 0.5, 1.0]),
                 k2=rnd.choice([0.4, 2.5, 10.0, 50.0, 250.0]), c1=rnd.choice([0.0, 0.05]),
                 c2=rnd.choice([0.0, 0.02]), F=rnd.uniform(0.0, 6.0),
                 static_friction_ratio=rnd.choice([1.0, 1.0, 1.2, 1.5]))
        tp = first_period(p)
        case = dict(id="sweep", params=p, stop_time=3 * tp, output_interval=tp)
        try:
            _, r1, _ = run_case(case)
            _, r2, _ = run_case(case, rtol=1e-13, atol_factor=1e-14)
            if r1["trans_k"] != r2["trans_k"] or abs(r1["peak"][0] - r2["peak"][0]) > 1e-9 * p["pulse_amplitude"]:
                bad += 1
                print("MISMATCH", p)
        except Exception as exc:   # report and go on
            bad += 1
            print("ERROR", p, exc)
    print(f"sweep: {count} random cases, {bad} failures")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="also rerun at tighter tolerances and verify sdof_F0 analytically")
    ap.add_argument("--sweep", type=int, default=0, metavar="N",
                    help="also run N random parameter sets as a robustness test")
    ap.add_argument("--outdir", default=HERE)
    args = ap.parse_args()
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, python {sys.version.split()[0]}")
    cases, results = write_all(args.outdir)
    if args.check:
        check(cases, results)
    if args.sweep:
        sweep(args.sweep)


if __name__ == "__main__":
    main()
