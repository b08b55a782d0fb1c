"""A small fmpy co-simulation master for the two packaged FMUs (plant + controller).

It uses fmpy's low-level FMU2Slave API only (no ``simulate_fmu``): each FMU is extracted once
per process, instantiated, ``setupExperiment``, parameters set, enter/exit initialization, then
the fixed-step loop (the controller's outputs depend on its inputs at the same
instant, the plant's q, dq on none of its inputs):

    for k = 0..n, t_k = k h (a product, never accumulated), n = round(t_end / h):
        1. plant getReal (q, dq, tau_f)                -> one fmi2GetReal call
        2. controller setReal (q, dq)                  -> one fmi2SetReal call (same buffer)
        3. controller getReal (tau, cyl F, q_d, ...)   -> one fmi2GetReal call
        4. record sample k; stop if k == n
        5. plant setReal (tau, and tau_ext(t_k) in the disturbance scenarios, held)
        6. plant doStep(t_k, h); controller doStep(t_k, h)

This is the step sequence of ``control/src/closed_loop.rs`` (the in-process Rust reference),
so a nominal run reproduces its CE/EC to rounding. Value references, ctypes buffers and numpy
views on them are allocated once per run; the loop copies nothing but one row of the record.

The paper's figures of merit are computed here independently of the Rust code
(``paper_metrics``): CE = sum_j sum_i |e_i(t_j)| / 7 (rad), EC = sum_j sum_k |tau_k(t_j)| / 7
(N m) over the 10 ms instants t_j = 0, 10 ms, ..., <= 13.87 s, chosen by integer step index
(every round(10 ms / h)-th step); RMS and max |e| per joint on every step with t >= 0.2 s.

Command line: ``python tests/python/cosim.py --method afsmc --scenario nominal --step 1e-3``.
"""
from __future__ import annotations

import ctypes
import math
import os
import pathlib
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2True, fmi2ValueReference

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import fmu_info  # noqa: E402

N = 7
NCYL = 5
METHODS = ("afsmc", "afsmc_nofuzzy", "smc_exp", "tsmc_leso")
SCENARIOS = ("nominal", "robustness", "observer_check")
# Table 2 torque limits (N m), SPEC.md: scale of the disturbance torques of the scenarios.
TAU_MAX = np.array([9000.0, 8000.0, 7000.0, 3000.0, 800.0, 100.0, 50.0])
# Paper's metric sampling period (s) and the start of the RMS/max statistics (s).
SAMPLE_PERIOD = 0.01
STATS_FROM = 0.2
# Controller outputs recorded every step, in this order (tau first: it is also the plant input).
CONTROLLER_GROUPS = ("tau", "q_d", "dq_d", "ddq_d", "e", "s", "F_obs", "F_fuzzy")
# Plant outputs recorded every step (q, dq first: they are the controller's inputs).
PLANT_GROUPS = ("q", "dq", "tau_f")
CYL_NAMES = tuple(f"cyl{j}.F" for j in range(2, 2 + NCYL))


# --------------------------------------------------------------------------- the trajectory
# Written here independently of model/src/trajectory.rs: an independent evaluation of the
# 7th-order trajectory, in the harness itself.
# Tables 5 and 6 of the paper: rows are joints 1..7, columns waypoints 1..8 (rad).
WAYPOINTS_BY_JOINT = (
    (0.0, 0.1745, 0.3491, 0.5236, 0.6981, 0.7854, 0.8727, 1.0472),
    (-1.2217, -1.3089, -1.3963, -1.3089, -1.3089, -1.3089, -1.3963, -1.3089),
    (1.0472, 0.9599, 0.8727, 0.7854, 0.9599, 1.0472, 0.9599, 0.7854),
    (0.5236, 0.3491, 0.4363, 0.5236, 0.1745, 0.3491, 0.4363, 0.5236),
    (0.6109, 0.6981, 0.7854, 1.0472, 0.8727, 1.0472, 0.9599, 0.5236),
    (1.7453, 1.9199, 1.8326, 1.5708, 1.6581, 1.6581, 1.7453, 1.7453),
    (0.0, 0.0873, 0.1745, 0.1745, 0.2618, 0.1745, 0.0873, 0.0),
)
WAYPOINTS = np.array(WAYPOINTS_BY_JOINT).T  # (8 waypoints, 7 joints)
# Segment times after the paper's GA (s), total 13.87 s.
T_SEG = (1.82, 1.78, 2.20, 2.12, 1.92, 1.69, 2.34)


def trajectory_duration(t_seg=T_SEG) -> float:
    d = 0.0
    for T in t_seg:
        d += T
    return d


def reference(t: np.ndarray, waypoints=WAYPOINTS, t_seg=T_SEG):
    """q_d, dq_d, ddq_d (rad, rad/s, rad/s^2) at the instants t (s), shape (len(t), 7).

    Each segment j: q = q_j + (q_{j+1} - q_j) p(u), u = (t - t_j) / T_j, with the rest-to-rest
    7th-order blend p(u) = 35u^4 - 84u^5 + 70u^6 - 20u^7 (zero velocity, acceleration and jerk
    at both ends). Before 0 the first waypoint, after the end the last one, at rest."""
    t = np.asarray(t, dtype=float)
    q = np.empty((t.size, N))
    dq = np.zeros((t.size, N))
    ddq = np.zeros((t.size, N))
    q[:] = waypoints[-1]
    q[t < 0.0] = waypoints[0]
    start = 0.0
    for j, T in enumerate(t_seg):
        end = start + T
        last = j == len(t_seg) - 1
        sel = (t >= start) & ((t <= end) if last else (t < end))
        u = (t[sel] - start) / T
        p = u**4 * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)))
        dp = u**3 * (140.0 + u * (-420.0 + u * (420.0 - 140.0 * u))) / T
        ddp = u**2 * (420.0 + u * (-1680.0 + u * (2100.0 - 840.0 * u))) / T**2
        dqw = waypoints[j + 1] - waypoints[j]
        q[sel] = waypoints[j] + np.outer(p, dqw)
        dq[sel] = np.outer(dp, dqw)
        ddq[sel] = np.outer(ddp, dqw)
        start = end
    return q, dq, ddq


# --------------------------------------------------------------------------- metrics
def sample_steps(n: int, h: float, t_end: float) -> np.ndarray:
    """Step indices k (0..n) of the paper's 10 ms instants with t_k = k h <= t_end."""
    m = round(SAMPLE_PERIOD / h)
    if m < 1 or abs(m * h - SAMPLE_PERIOD) > 1e-12:
        raise ValueError(f"step {h} s does not divide the {SAMPLE_PERIOD} s sampling period")
    k = np.arange(0, n + 1, m)
    return k[k * h <= t_end + 1e-9]


@dataclass
class Metrics:
    ce: float  # rad
    ec: float  # N m
    samples: int
    rms: np.ndarray  # rad, per joint, t >= 0.2 s
    max: np.ndarray  # rad, per joint, t >= 0.2 s
    peak_tau: np.ndarray  # N m, per joint, every step


def paper_metrics(t: np.ndarray, e: np.ndarray, tau: np.ndarray, h: float, t_end: float) -> Metrics:
    """CE, EC (10 ms sampling by step index) and per-joint RMS / max |e| after 0.2 s."""
    ks = sample_steps(len(t) - 1, h, t_end)
    ce = float(np.sum(np.abs(e[ks]).sum(axis=1) / N))
    ec = float(np.sum(np.abs(tau[ks]).sum(axis=1) / N))
    late = e[t >= STATS_FROM - 1e-12]
    none = np.zeros(N)  # no step after 0.2 s (short run): 0, as the Rust ErrorStats
    return Metrics(
        ce=ce,
        ec=ec,
        samples=len(ks),
        rms=np.sqrt(np.mean(late**2, axis=0)) if len(late) else none,
        max=np.max(np.abs(late), axis=0) if len(late) else none,
        peak_tau=np.max(np.abs(tau), axis=0),
    )


# --------------------------------------------------------------------------- FMU handling
_extracted: dict = {}


def dist_dir() -> pathlib.Path:
    return fmu_info.dist_dir()


def fmu_path(stem: str) -> pathlib.Path:
    p = dist_dir() / f"{stem}.fmu"
    if not p.exists():
        raise FileNotFoundError(f"{p} missing: run `cargo run --release --bin hydroarm -- package --out dist`")
    return p


class Slave:
    """One instantiated FMU: the FMU2Slave, its name -> variable map and the enumerations."""

    def __init__(self, path: pathlib.Path, instance: str):
        key = str(path)
        if key not in _extracted:
            root = tempfile.mkdtemp(prefix=f"cosim_{path.stem}_")
            _extracted[key] = (read_model_description(key, validate=False), extract(key, root))
        self.md, unzip = _extracted[key]
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.enums = {
            t.name: {i.name: int(i.value) for i in t.items}
            for t in self.md.typeDefinitions
            if t.type == "Enumeration"
        }
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzip,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance,
        )
        self.fmu.instantiate()
        self.c = self.fmu.component

    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def vrs(self, names) -> ctypes.Array:
        names = list(names)
        return (fmi2ValueReference * len(names))(*[self.vr(n) for n in names])

    def set(self, name: str, value) -> None:
        """Set a parameter or input by name, converting to the variable's type (an enumeration
        accepts its item name)."""
        v = self.vars[name]
        r = [v.valueReference]
        if v.type == "Real":
            self.fmu.setReal(r, [float(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean(r, [bool(value)])
        elif v.type == "Enumeration":
            if isinstance(value, str):
                value = self.enums[v.declaredType.name][value]
            self.fmu.setInteger(r, [int(value)])
        elif v.type == "Integer":
            self.fmu.setInteger(r, [int(value)])
        else:
            raise TypeError(f"{name}: unsupported type {v.type}")

    def close(self) -> None:
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def out_dir() -> pathlib.Path:
    """Folder of the harness's artefacts (tables for the README): out/cosim, or
    HYDROARM_COSIM_OUT."""
    d = pathlib.Path(os.environ.get("HYDROARM_COSIM_OUT", fmu_info.REPO / "out" / "cosim"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def real_buffer(n: int):
    """A ctypes fmi2Real array and a numpy view on the same memory."""
    buf = (fmi2Real * n)()
    return buf, np.ctypeslib.as_array(buf)


def disturbance(scenario: str, t: float, out: np.ndarray) -> None:
    """tau_ext(t) (N m) of the scenario into out (held over the step from t)."""
    if scenario == "robustness":
        out[:] = TAU_MAX * 0.05
        out *= math.sin(math.pi * t)
    elif scenario == "observer_check":
        out[:] = TAU_MAX * 0.1
        out[1::2] *= -1.0
    else:
        out[:] = 0.0


# --------------------------------------------------------------------------- the run
@dataclass
class Run:
    method: str
    scenario: str
    step: float
    t_end: float
    t: np.ndarray
    series: dict  # plant/controller output group -> (n+1, 7) array; "cyl_F" -> (n+1, 5)
    tau_ext: np.ndarray
    metrics: Metrics
    wall_s: float  # wall-clock seconds of the coupled loop (instantiation excluded)
    steps: int
    extra: dict = field(default_factory=dict)

    def __getattr__(self, name):
        s = self.__dict__.get("series", {})
        if name in s:
            return s[name]
        raise AttributeError(name)

    def columns(self) -> dict:
        """Flat name -> column (1-D array) view: t, q[i], dq[i], tau[i], q_d[i], ... cylN.F."""
        cols = {"t": self.t}
        for g in PLANT_GROUPS + CONTROLLER_GROUPS:
            for i in range(N):
                cols[f"{g}[{i + 1}]"] = self.series[g][:, i]
        for j, name in enumerate(CYL_NAMES):
            cols[name] = self.series["cyl_F"][:, j]
        for i in range(N):
            cols[f"tau_ext[{i + 1}]"] = self.tau_ext[:, i]
        return cols


def run(
    method: str = "afsmc",
    scenario: str = "nominal",
    step: float = 1e-3,
    stop_time: float | None = None,
    plant_params: dict | None = None,
    controller_params: dict | None = None,
) -> Run:
    """Couple plant and controller FMUs at the fixed step ``step`` (s) from 0 to ``stop_time``
    (default: the trajectory duration 13.87 s) and return the record with its metrics.

    ``scenario``: nominal (paper), robustness (plant mass_scale 1.1,
    tau_ext = 0.05 tau_max sin(pi t) set at each t_k) or observer_check (constant
    +-0.1 tau_max). ``plant_params`` / ``controller_params``: name -> value overrides set before
    initialization (they win over the scenario's)."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r} ({', '.join(METHODS)})")
    if scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {scenario!r} ({', '.join(SCENARIOS)})")
    if not (step > 0.0 and math.isfinite(step)):
        raise ValueError(f"bad step {step}")
    t_end = trajectory_duration() if stop_time is None else float(stop_time)
    n = round(t_end / step)

    pp = {"mass_scale": 1.1} if scenario == "robustness" else {}
    pp.update(plant_params or {})
    cp = {"method": method}
    cp.update(controller_params or {})

    plant = Slave(fmu_path("hydroarm_plant"), "plant")
    ctrl = Slave(fmu_path("hydroarm_controller"), "controller")
    try:
        for s, params in ((plant, pp), (ctrl, cp)):
            s.fmu.setupExperiment(startTime=0.0, stopTime=t_end)
            for k, v in params.items():
                s.set(k, v)
            s.fmu.enterInitializationMode()
            s.fmu.exitInitializationMode()

        joint = [f"[{i + 1}]" for i in range(N)]
        # q, dq first: the controller's inputs are the first 14 entries of the same buffer.
        p_out_vr = plant.vrs([f"{g}{j}" for g in PLANT_GROUPS for j in joint])
        c_in_vr = ctrl.vrs([f"q{j}" for j in joint] + [f"dq{j}" for j in joint])
        out_names = [f"{g}{j}" for g in CONTROLLER_GROUPS for j in joint] + list(CYL_NAMES)
        c_out_vr = ctrl.vrs(out_names)
        disturbed = scenario != "nominal"
        p_in_names = [f"tau{j}" for j in joint] + ([f"tau_ext{j}" for j in joint] if disturbed else [])
        p_in_vr = plant.vrs(p_in_names)
        n_y, n_u, n_in = len(p_out_vr), len(c_out_vr), len(p_in_vr)
        y, y_np = real_buffer(n_y)
        u, u_np = real_buffer(n_u)
        p_in, p_in_np = real_buffer(n_in)
        rec = np.empty((n + 1, n_y + n_u))
        ext = np.zeros((n + 1, N))
        ext_k = np.zeros(N)
        tau_bytes = N * ctypes.sizeof(fmi2Real)

        pf, cf = plant.fmu, ctrl.fmu
        pc, cc = plant.c, ctrl.c
        p_get, p_set, p_step = pf.fmi2GetReal, pf.fmi2SetReal, pf.fmi2DoStep
        c_get, c_set, c_step = cf.fmi2GetReal, cf.fmi2SetReal, cf.fmi2DoStep
        t0 = time.perf_counter()
        for k in range(n + 1):
            t = k * step
            p_get(pc, p_out_vr, n_y, y)
            c_set(cc, c_in_vr, 2 * N, y)
            c_get(cc, c_out_vr, n_u, u)
            rec[k, :n_y] = y_np
            rec[k, n_y:] = u_np
            if disturbed:
                disturbance(scenario, t, ext_k)
                ext[k] = ext_k
            if k == n:
                break
            ctypes.memmove(p_in, u, tau_bytes)
            if disturbed:
                p_in_np[N:] = ext_k
            p_set(pc, p_in_vr, n_in, p_in)
            p_step(pc, t, step, fmi2True)
            c_step(cc, t, step, fmi2True)
        wall = time.perf_counter() - t0
    finally:
        plant.close()
        ctrl.close()

    tt = np.arange(n + 1) * step
    groups = PLANT_GROUPS + CONTROLLER_GROUPS
    series = {g: rec[:, N * i : N * (i + 1)] for i, g in enumerate(groups)}
    series["cyl_F"] = rec[:, N * len(groups) :]
    metrics = paper_metrics(tt, series["e"], series["tau"], step, t_end)
    return Run(method, scenario, step, t_end, tt, series, ext, metrics, wall, n)


def _parse_value(text: str):
    """Command-line override value: true/false, an integer, a float, else the text (an
    enumeration item name such as a method)."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def main(argv=None) -> int:
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", default="afsmc", choices=METHODS)
    ap.add_argument("--scenario", default="nominal", choices=SCENARIOS)
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--stop-time", type=float, default=None)
    ap.add_argument("--set", action="append", default=[], metavar="plant.NAME=V|controller.NAME=V")
    a = ap.parse_args(argv)
    over = {"plant": {}, "controller": {}}
    for s in a.set:
        key, val = s.split("=", 1)
        fmu, name = key.split(".", 1)
        over[fmu][name] = _parse_value(val)
    r = run(a.method, a.scenario, a.step, a.stop_time, over["plant"], over["controller"])
    m = r.metrics
    print(json.dumps({
        "method": r.method, "scenario": r.scenario, "step": r.step, "steps": r.steps,
        "samples": m.samples, "ce": m.ce, "ec": m.ec, "rms": m.rms.tolist(), "max": m.max.tolist(),
        "peak_tau": m.peak_tau.tolist(), "wall_s": r.wall_s,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
