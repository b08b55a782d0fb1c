"""The paper scenario with fmpy as master, and where its time goes (issue 8, phase 2).

Three timings of the same coupled run (nominal, afsmc, 13.87 s at h = 1 ms, the step sequence of
tests/python/cosim.py, which is also the Rust master's), each the best of --repeats:

  fmpy       tests/python/cosim.py's ``run()``: fmpy's FMU2Slave methods (Python wrapper that
             looks the C function up, calls it through ctypes, checks the status);
  ctypes     the same loop calling the very ctypes function objects fmpy loaded
             (``FMU2Slave._functions``), without fmpy's wrapper;
  FMUs       the time spent inside our two FMUs for the same calls, from fmi_step's measurement
             of the same calls at the same states through the C ABI (``--fmi-step FILE``, the
             jsonl written by ``fmi_step --jsonl``).

Split: FMUs / fmpy wall = share of our code; (ctypes - FMUs) = Python loop + ctypes marshalling;
(fmpy - ctypes) = fmpy's wrapper. Run with tests/.venv (fmpy, numpy):

    tests/.venv/bin/python tools/bench/cosim_fmpy.py --fmi-step tools/bench/build/cosim.jsonl
"""
from __future__ import annotations

import argparse
import ctypes
import json
import pathlib
import sys
import time

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "python"))
import cosim  # noqa: E402  (the project's fmpy master)
from fmpy.fmi2 import fmi2True  # noqa: E402

N = cosim.N


def raw_ctypes_run(step: float = 1e-3) -> tuple[float, int]:
    """cosim.run()'s nominal loop on the ctypes functions fmpy loaded; (wall s, steps)."""
    t_end = cosim.trajectory_duration()
    n = round(t_end / step)
    plant = cosim.Slave(cosim.fmu_path("hydroarm_plant"), "plant")
    ctrl = cosim.Slave(cosim.fmu_path("hydroarm_controller"), "controller")
    try:
        for s, params in ((plant, {}), (ctrl, {"method": "afsmc"})):
            s.fmu.setupExperiment(startTime=0.0, stopTime=t_end)
            for k, v in params.items():
                s.set(k, v)
            s.fmu.enterInitializationMode()
            s.fmu.exitInitializationMode()
        joint = [f"[{i + 1}]" for i in range(N)]
        p_out_vr = plant.vrs([f"{g}{j}" for g in cosim.PLANT_GROUPS for j in joint])
        c_in_vr = ctrl.vrs([f"q{j}" for j in joint] + [f"dq{j}" for j in joint])
        c_out_vr = ctrl.vrs([f"{g}{j}" for g in cosim.CONTROLLER_GROUPS for j in joint] + list(cosim.CYL_NAMES))
        p_in_vr = plant.vrs([f"tau{j}" for j in joint])
        n_y, n_u, n_in = len(p_out_vr), len(c_out_vr), len(p_in_vr)
        y, y_np = cosim.real_buffer(n_y)
        u, u_np = cosim.real_buffer(n_u)
        p_in, _ = cosim.real_buffer(n_in)
        rec = np.empty((n + 1, n_y + n_u))
        tau_bytes = N * ctypes.sizeof(ctypes.c_double)
        pf, cf = plant.fmu._functions, ctrl.fmu._functions
        pc, cc = plant.c, ctrl.c
        p_get, p_set, p_step = pf["fmi2GetReal"], pf["fmi2SetReal"], pf["fmi2DoStep"]
        c_get, c_set, c_step = cf["fmi2GetReal"], cf["fmi2SetReal"], cf["fmi2DoStep"]
        bad = 0
        t0 = time.perf_counter()
        for k in range(n + 1):
            t = k * step
            bad |= p_get(pc, p_out_vr, n_y, y)
            bad |= c_set(cc, c_in_vr, 2 * N, y)
            bad |= c_get(cc, c_out_vr, n_u, u)
            rec[k, :n_y] = y_np
            rec[k, n_y:] = u_np
            if k == n:
                break
            ctypes.memmove(p_in, u, tau_bytes)
            bad |= p_set(pc, p_in_vr, n_in, p_in)
            bad |= p_step(pc, t, step, fmi2True)
            bad |= c_step(cc, t, step, fmi2True)
        wall = time.perf_counter() - t0
        if bad > 1:
            raise RuntimeError("an FMI call failed in the raw ctypes loop")
    finally:
        plant.close()
        ctrl.close()
    return wall, n


def fmu_ns_per_step(path: pathlib.Path) -> float | None:
    """Time inside our FMUs per communication step (ns) from fmi_step's jsonl: both doSteps plus
    the get/set calls (the last record of each kind wins)."""
    if not path or not path.exists():
        return None
    rec = {}
    for line in path.read_text().splitlines():
        d = json.loads(line)
        if d.get("what") == "dostep" and d.get("fmu") in ("plant", "controller"):
            rec[d["fmu"]] = d["ns_per_call"]
        elif d.get("what") == "getset_total":
            rec["getset"] = d["ns_per_step"]
    if {"plant", "controller", "getset"} <= rec.keys():
        return rec["plant"] + rec["controller"] + rec["getset"]
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--fmi-step", type=pathlib.Path, help="jsonl of fmi_step (FMU time per call)")
    ap.add_argument("--jsonl", type=pathlib.Path, help="append the results here (one JSON object per line)")
    a = ap.parse_args(argv)

    t_end = cosim.trajectory_duration()
    fm = [cosim.run("afsmc", "nominal", 1e-3) for _ in range(a.repeats)]
    best = min(fm, key=lambda r: r.wall_s)
    raw = min((raw_ctypes_run() for _ in range(a.repeats)), key=lambda x: x[0])
    steps = best.steps
    fmpy_s, ctypes_s = best.wall_s, raw[0]
    fmu_ns = fmu_ns_per_step(a.fmi_step)
    fmu_s = None if fmu_ns is None else fmu_ns * 1e-9 * steps
    print(f"fmpy master, paper scenario (nominal, afsmc) {t_end} s at 1 ms, {steps} steps, best of {a.repeats}:")
    print(f"  fmpy (FMU2Slave methods)    {fmpy_s * 1e3:8.1f} ms  real-time factor {t_end / fmpy_s:6.1f}x"
          f"  ({fmpy_s * 1e9 / steps:,.0f} ns/step)  CE {best.metrics.ce:.4f} rad")
    print(f"  same loop, raw ctypes       {ctypes_s * 1e3:8.1f} ms  real-time factor {t_end / ctypes_s:6.1f}x")
    out = {"what": "fmpy_master", "scenario": f"paper {t_end} s, 1 ms step, nominal, afsmc", "steps": steps,
           "wall_s": fmpy_s, "rtf": t_end / fmpy_s, "raw_ctypes_wall_s": ctypes_s,
           "fmpy_wrapper_s": fmpy_s - ctypes_s, "repeats": a.repeats}
    if fmu_s is not None:
        share = fmu_s / fmpy_s
        print(f"  split of the fmpy run: inside our FMUs {fmu_s * 1e3:.1f} ms ({100 * share:.0f} %), "
              f"Python loop + ctypes {(ctypes_s - fmu_s) * 1e3:.1f} ms ({100 * (ctypes_s - fmu_s) / fmpy_s:.0f} %), "
              f"fmpy wrapper {(fmpy_s - ctypes_s) * 1e3:.1f} ms ({100 * (fmpy_s - ctypes_s) / fmpy_s:.0f} %)")
        out.update({"fmu_s": fmu_s, "fmu_share": share, "python_ctypes_s": ctypes_s - fmu_s})
    else:
        print("  (no --fmi-step jsonl: FMU share not computed)")
    if a.jsonl:
        with open(a.jsonl, "a") as f:
            f.write(json.dumps(out) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
