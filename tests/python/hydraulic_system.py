"""The arm on hydraulics (issue 18): plant + controller + hydraulic_circuit.fmu (pythonfmu), coupled
by our fmpy master or by libcosim, on the paper scenario.

Joints 1 and 7 stay torque-driven (plant tau[1], tau[7] <- controller tau[1], tau[7]); joints 2..6
are driven by the circuit's cylinders only (plant tau[2..6] stay 0):

    plant cylN.L, cylN.v      -> circuit cylN.L, cylN.v
    controller cylN.F         -> circuit cylN.F_demand      (= tau[N] / arm: the torque it wants)
    circuit cylN.F            -> plant cylN.F               (the plant applies F dL/dq)

Two schedules per communication step h (t_k = k h):

- ``gauss_seidel`` (default, the torque-driven harness's: cosim.py): plant outputs at t_k ->
  controller inputs -> controller outputs at t_k (it has direct feedthrough) -> circuit and plant
  inputs -> all three doStep(t_k, h). The circuit's outputs depend on its states only.
- ``jacobi`` (libcosim's fixed-step algorithm): every FMU steps with the inputs transferred from
  the outputs all FMUs had after the previous step, then all outputs are read; the controller's
  tau at t_k is thus evaluated with q(t_{k-1}): one step of delay on the controller's output.
  ``run_libcosim`` runs the same system in libcosim from dist/hydroarm_hydraulic.ssp and
  ``run(..., schedule="jacobi")`` reproduces it in fmpy (the cross-check).

Metrics as cosim.paper_metrics (CE and RMS/max |e| per joint from the plant's q against the
reference at t_k, EC from the controller's tau demands),
plus the circuit's peak chamber pressure and valve saturation time (the sub-steps with the
spool command beyond +-x_max, summed over cylinders: s).

Command line: ``python tests/python/hydraulic_system.py --method afsmc [--master libcosim]``.
"""
from __future__ import annotations

import ctypes
import math
import pathlib
import sys
import time
from dataclasses import dataclass

import numpy as np
from fmpy.fmi2 import fmi2True

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import cosim  # noqa: E402

N = cosim.N
JOINTS = (2, 3, 4, 5, 6)
TORQUE_JOINTS = (1, 7)
CIRCUIT = "hydraulic_circuit"
SSP = "hydroarm_hydraulic.ssp"
CIRCUIT_OUT = ("F", "pA", "pB", "x_spool", "x_cmd", "p_peak", "sat")


@dataclass
class HydRun:
    method: str
    scenario: str
    step: float
    schedule: str
    t: np.ndarray
    q: np.ndarray  # (n+1, 7) rad
    e: np.ndarray  # q - q_d(t_k) (rad), q_d evaluated by cosim.reference
    tau: np.ndarray  # controller tau demands (N m)
    f_demand: np.ndarray  # (n+1, 5) controller cylN.F (N)
    f_plant: np.ndarray  # (n+1, 5) the plant's cylN.F input applied over the step from t_k (N)
    circuit: dict  # name in CIRCUIT_OUT -> (n+1, 5)
    metrics: cosim.Metrics
    wall_s: float

    def summary(self) -> dict:
        m = self.metrics
        sat_time = float(np.sum(self.circuit["sat"][1:]) * self.step)
        return {
            "method": self.method, "scenario": self.scenario, "step": self.step, "schedule": self.schedule,
            "ce": m.ce, "ec": m.ec, "rms": m.rms.tolist(), "max": m.max.tolist(),
            "peak_pressure_MPa": float(np.max(self.circuit["p_peak"]) / 1e6),
            "min_pressure_MPa": float(min(self.circuit["pA"].min(), self.circuit["pB"].min()) / 1e6),
            "valve_saturation_s": sat_time,
            "rms_force_error_N": np.sqrt(np.mean((self.circuit["F"] - self.f_demand) ** 2, axis=0)).tolist(),
            "wall_s": self.wall_s,
        }


def _scenario_params(scenario: str) -> dict:
    return {"mass_scale": 1.1} if scenario == "robustness" else {}


def run(
    method: str = "afsmc",
    scenario: str = "nominal",
    step: float = 1e-3,
    stop_time: float | None = None,
    schedule: str = "gauss_seidel",
    circuit_params: dict | None = None,
    controller_params: dict | None = None,
) -> HydRun:
    """The three FMUs in our fmpy master (see the module docs for the schedules)."""
    if schedule not in ("gauss_seidel", "jacobi"):
        raise ValueError(f"unknown schedule {schedule!r}")
    t_end = cosim.trajectory_duration() if stop_time is None else float(stop_time)
    n = round(t_end / step)
    plant = cosim.Slave(cosim.fmu_path("hydroarm_plant"), "plant")
    ctrl = cosim.Slave(cosim.fmu_path("hydroarm_controller"), "controller")
    circ = cosim.Slave(cosim.fmu_path(CIRCUIT), "circuit")
    joint = [f"[{i + 1}]" for i in range(N)]
    disturbed = scenario != "nominal"
    try:
        for s, params in (
            (plant, _scenario_params(scenario)),
            (ctrl, {"method": method, **(controller_params or {})}),
            (circ, circuit_params or {}),
        ):
            s.fmu.setupExperiment(startTime=0.0, stopTime=t_end)
            for k, v in params.items():
                s.set(k, v)
            s.fmu.enterInitializationMode()
        # y: plant q, dq (controller inputs), cylN.L, cylN.v (circuit inputs)
        p_out = plant.vrs([f"q{j}" for j in joint] + [f"dq{j}" for j in joint]
                          + [f"cyl{j}.{x}" for j in JOINTS for x in ("L", "v")])
        c_in = ctrl.vrs([f"q{j}" for j in joint] + [f"dq{j}" for j in joint])
        # u: controller tau, e, cylN.F
        c_out = ctrl.vrs([f"tau{j}" for j in joint] + [f"e{j}" for j in joint] + [f"cyl{j}.F" for j in JOINTS])
        h_in = circ.vrs([f"cyl{j}.{x}" for j in JOINTS for x in ("L", "v", "F_demand")])
        h_out = circ.vrs([f"cyl{j}.{x}" for x in CIRCUIT_OUT for j in JOINTS])
        p_in_names = ["tau[1]", "tau[7]"] + [f"cyl{j}.F" for j in JOINTS]
        p_in_names += [f"tau_ext{j}" for j in joint] if disturbed else []
        p_in = plant.vrs(p_in_names)
        ny, nu, nh, nc = len(p_out), len(c_out), len(h_out), len(JOINTS)
        y, y_np = cosim.real_buffer(ny)
        u, u_np = cosim.real_buffer(nu)
        hy, hy_np = cosim.real_buffer(nh)
        hi, hi_np = cosim.real_buffer(len(h_in))
        pi, pi_np = cosim.real_buffer(len(p_in))
        ext_k = np.zeros(N)
        pf, cf, hf = plant.fmu, ctrl.fmu, circ.fmu
        pc, cc, hc = plant.c, ctrl.c, circ.c

        def circuit_inputs():
            for m in range(nc):
                hi_np[3 * m] = y_np[2 * N + 2 * m]
                hi_np[3 * m + 1] = y_np[2 * N + 2 * m + 1]
                hi_np[3 * m + 2] = u_np[2 * N + m]
            hf.fmi2SetReal(hc, h_in, len(h_in), hi)

        def plant_inputs(t):
            pi_np[0], pi_np[1] = u_np[0], u_np[N - 1]
            pi_np[2 : 2 + nc] = hy_np[:nc]
            if disturbed:
                cosim.disturbance(scenario, t, ext_k)
                pi_np[2 + nc :] = ext_k
            pf.fmi2SetReal(pc, p_in, len(p_in), pi)

        # Initialization: plant and controller leave it first (the controller's outputs at t = 0
        # need the plant's q(0)); the circuit gets its inputs in initialization mode and starts
        # in balance with the controller's first force demands.
        for s in (plant, ctrl):
            s.fmu.exitInitializationMode()
        pf.fmi2GetReal(pc, p_out, ny, y)
        cf.fmi2SetReal(cc, c_in, 2 * N, y)
        cf.fmi2GetReal(cc, c_out, nu, u)
        circuit_inputs()
        circ.fmu.exitInitializationMode()
        hf.fmi2GetReal(hc, h_out, nh, hy)

        rec = np.empty((n + 1, ny + nu + nh + nc))
        # t_k from an integer count of nanoseconds and h_k = t_{k+1} - t_k in double, as libcosim
        # computes them, so the two masters hand the FMUs bit-identical communication points.
        step_ns = round(step * 1e9)
        t0 = time.perf_counter()
        for k in range(n + 1):
            t = k * step_ns / 1e9
            h = (k + 1) * step_ns / 1e9 - t
            if schedule == "gauss_seidel" or k == 0:
                pf.fmi2GetReal(pc, p_out, ny, y)
                cf.fmi2SetReal(cc, c_in, 2 * N, y)
                cf.fmi2GetReal(cc, c_out, nu, u)
                hf.fmi2GetReal(hc, h_out, nh, hy)
            rec[k, :ny] = y_np
            rec[k, ny : ny + nu] = u_np
            rec[k, ny + nu : ny + nu + nh] = hy_np
            if k == n:
                break
            plant_inputs(t)
            rec[k, ny + nu + nh :] = pi_np[2 : 2 + nc]
            circuit_inputs()
            if schedule == "jacobi":
                cf.fmi2SetReal(cc, c_in, 2 * N, y)
            pf.fmi2DoStep(pc, t, h, fmi2True)
            cf.fmi2DoStep(cc, t, h, fmi2True)
            hf.fmi2DoStep(hc, t, h, fmi2True)
            if schedule == "jacobi":
                # libcosim: every output read after the step, before any input moves on.
                pf.fmi2GetReal(pc, p_out, ny, y)
                cf.fmi2GetReal(cc, c_out, nu, u)
                hf.fmi2GetReal(hc, h_out, nh, hy)
        rec[n, ny + nu + nh :] = np.nan
        wall = time.perf_counter() - t0
    finally:
        for s in (plant, ctrl, circ):
            s.close()
    return _result(method, scenario, step, schedule, t_end, rec, ny, nu, nh, wall)


def _result(method, scenario, step, schedule, t_end, rec, ny, nu, nh, wall) -> HydRun:
    n = rec.shape[0] - 1
    tt = np.arange(n + 1) * step
    u0, h0, nc = ny, ny + nu, len(JOINTS)
    tau = rec[:, u0 : u0 + N]
    # The tracking error from the plant's q and the reference evaluated here at t_k: under the
    # Jacobi schedule the controller's e output read after its step is q(t_{k-1}) - q_d(t_k),
    # off by about dq_d h (it is the same as the controller's e under Gauss-Seidel).
    q_d, _, _ = cosim.reference(tt)
    e = rec[:, :N] - q_d
    circuit = {name: rec[:, h0 + nc * i : h0 + nc * (i + 1)] for i, name in enumerate(CIRCUIT_OUT)}
    return HydRun(
        method=method, scenario=scenario, step=step, schedule=schedule, t=tt,
        q=rec[:, :N], e=e, tau=tau, f_demand=rec[:, u0 + 2 * N : u0 + 2 * N + nc],
        f_plant=rec[:, h0 + nh :], circuit=circuit,
        metrics=cosim.paper_metrics(tt, e, tau, step, t_end), wall_s=wall,
    )


# --------------------------------------------------------------------------- libcosim
def run_libcosim(
    method: str = "afsmc",
    scenario: str = "nominal",
    step: float = 1e-3,
    stop_time: float | None = None,
    ssp: pathlib.Path | None = None,
) -> HydRun:
    """The same system in libcosim (libcosimpy), loaded from dist/hydroarm_hydraulic.ssp (its
    fixed-step algorithm at ``step``); values read each step with a last-value observer. The
    robustness scenario's tau_ext(t_k) is set through an override manipulator before each step."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    t_end = cosim.trajectory_duration() if stop_time is None else float(stop_time)
    n = round(t_end / step)
    ssp = ssp or cosim.dist_dir() / SSP
    step_ns = round(step * 1e9)
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=step_ns)
    idx = {name: ex.slave_index_from_instance_name(name) for name in ("plant", "controller", "circuit")}
    vr = {s: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for s, i in idx.items()}
    # libcosim ignores FMI 2.0 Enumeration variables ("variable with name method will be
    # ignored"): the controller's `method` cannot be set, so libcosim runs its default.
    md = cosim.read_model_description(str(cosim.fmu_path("hydroarm_controller")), validate=False)
    var = next(v for v in md.modelVariables if v.name == "method")
    default = next(i.name for i in var.declaredType.items if int(i.value) == int(var.start))
    if method != default:
        raise ValueError(f"libcosim cannot set the enumeration `method`: only the default {default!r} runs there")
    for name, value in _scenario_params(scenario).items():
        ex.real_initial_value(idx["plant"], vr["plant"][name], value)
    obs = CosimObserver.create_time_series(buffer_size=n + 2)
    ex.add_observer(obs)
    man = CosimManipulator.create_override()
    ex.add_manipulator(man)
    disturbed = scenario != "nominal"
    joint = [f"[{i + 1}]" for i in range(N)]
    # The record's columns, as run() writes them: plant, controller, circuit outputs, plant cylN.F.
    columns = (
        [("plant", f"q{j}") for j in joint] + [("plant", f"dq{j}") for j in joint]
        + [("plant", f"cyl{j}.{x}") for j in JOINTS for x in ("L", "v")]
        + [("controller", f"tau{j}") for j in joint] + [("controller", f"e{j}") for j in joint]
        + [("controller", f"cyl{j}.F") for j in JOINTS]
        + [("circuit", f"cyl{j}.{x}") for x in CIRCUIT_OUT for j in JOINTS]
        + [("plant", f"cyl{j}.F") for j in JOINTS]
    )
    for s_name, v_name in columns:
        if not obs.start_time_series(idx[s_name], vr[s_name][v_name], CosimVariableType.REAL):
            raise RuntimeError(f"libcosim: cannot observe {s_name}.{v_name}")
    ext_vr = [vr["plant"][f"tau_ext{j}"] for j in joint]
    ext_k = np.zeros(N)
    t0 = time.perf_counter()
    if disturbed:
        for k in range(n):
            cosim.disturbance(scenario, k * step, ext_k)
            man.slave_real_values(idx["plant"], ext_vr, ext_k.tolist())
            ex.step()
    else:
        ex.step(n)
    wall = time.perf_counter() - t0
    rec = np.empty((n + 1, len(columns)))
    for c, (s_name, v_name) in enumerate(columns):
        i, r = idx[s_name], vr[s_name][v_name]
        # libcosimpy 0.0.6 trims as many trailing samples as there are step-0 entries: read
        # steps 0..n-1 and step n apart.
        _, steps, head = obs.time_series_real_samples(i, r, 0, n + 1)
        _, last_step, last = obs.time_series_real_samples(i, r, n, 1)
        if list(steps) != list(range(n)) or list(last_step) != [n]:
            raise RuntimeError(f"libcosim: {s_name}.{v_name} samples are not steps 0..{n}")
        rec[:n, c] = head
        rec[n, c] = last[0]
    ny, nu, nh = 2 * N + 2 * len(JOINTS), 2 * N + len(JOINTS), len(CIRCUIT_OUT) * len(JOINTS)
    # The plant's cylN.F observed after step k is the input it used over step k -> k+1 only from
    # the next step on (libcosim sets inputs at the start of a step): shift to run()'s convention
    # (the input applied over the step from t_k).
    rec[:-1, ny + nu + nh :] = rec[1:, ny + nu + nh :]
    rec[n, ny + nu + nh :] = np.nan
    return _result(method, scenario, step, "libcosim", t_end, rec, ny, nu, nh, wall)


def main(argv=None) -> int:
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", default="afsmc", choices=cosim.METHODS)
    ap.add_argument("--scenario", default="nominal", choices=("nominal", "robustness"))
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--stop-time", type=float, default=None)
    ap.add_argument("--master", default="fmpy", choices=("fmpy", "fmpy-jacobi", "libcosim"))
    ap.add_argument("--set", action="append", default=[], metavar="NAME=V", help="circuit parameter")
    a = ap.parse_args(argv)
    cp = {k: float(v) for k, v in (s.split("=", 1) for s in a.set)}
    if a.master == "libcosim":
        r = run_libcosim(a.method, a.scenario, a.step, a.stop_time)
    else:
        sched = "jacobi" if a.master == "fmpy-jacobi" else "gauss_seidel"
        r = run(a.method, a.scenario, a.step, a.stop_time, sched, cp)
    print(json.dumps(r.summary()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
