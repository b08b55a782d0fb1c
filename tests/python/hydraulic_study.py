"""Issue 18 studies (not a test: about 3 minutes): the paper scenario on hydraulics for the four
methods, nominal and robustness, beside the torque-driven runs; the coupling-step study; the CSV
the hydraulic page of `hydroarm demo` plots.

    tests/.venv/bin/python tests/python/hydraulic_study.py [--out out/hydraulic] [--skip-steps]

Writes <out>/results.json, <out>/table.md, <out>/steps.md and <out>/hydraulic_afsmc.csv.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import cosim  # noqa: E402
import hydraulic_system as hs  # noqa: E402

STEPS_MS = (0.1, 0.2, 0.5, 1.0, 2.0, 2.5, 5.0, 10.0)  # each divides the 10 ms metric period


def scenario_table(out: pathlib.Path) -> list[dict]:
    rows = []
    for scenario in ("nominal", "robustness"):
        for method in cosim.METHODS:
            h = hs.run(method, scenario)
            t = cosim.run(method, scenario)
            s = h.summary()
            s["torque_ce"], s["torque_ec"] = t.metrics.ce, t.metrics.ec
            s["torque_rms"], s["torque_max"] = t.metrics.rms.tolist(), t.metrics.max.tolist()
            rows.append(s)
            print(f"{scenario:10s} {method:14s} CE {s['ce']:.4f} (torque {t.metrics.ce:.4f}) "
                  f"peak {s['peak_pressure_MPa']:.2f} MPa sat {s['valve_saturation_s']:.3f} s", flush=True)
            if method == "afsmc" and scenario == "nominal":
                write_csv(h, out / "hydraulic_afsmc.csv")
    lines = [
        "| scenario | method | CE hydraulic (rad) | CE torque (rad) | EC hydraulic (N m) | EC torque (N m) "
        "| RMS e joints 1..7 (mrad) | max e joints 1..7 (mrad) | peak p (MPa) | min p (MPa) | valve sat. (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in rows:
        rms = " ".join(f"{x * 1e3:.3f}" for x in s["rms"])
        mx = " ".join(f"{x * 1e3:.3f}" for x in s["max"])
        lines.append(
            f"| {s['scenario']} | {s['method']} | {s['ce']:.4f} | {s['torque_ce']:.4f} | {s['ec']:.4e} | "
            f"{s['torque_ec']:.4e} | {rms} | {mx} | {s['peak_pressure_MPa']:.2f} | {s['min_pressure_MPa']:.2f} | "
            f"{s['valve_saturation_s']:.3f} |"
        )
    (out / "table.md").write_text("\n".join(lines) + "\n")
    return rows


def write_csv(r: hs.HydRun, path: pathlib.Path, every: int = 10) -> None:
    """Every `every`-th step: t, and per cylinder pA, pB (MPa), x_spool (mm), F, F_demand (kN)."""
    cols = ["t"]
    data = [r.t]
    for m, j in enumerate(hs.JOINTS):
        for name, x, scale in (("pA", r.circuit["pA"], 1e-6), ("pB", r.circuit["pB"], 1e-6),
                               ("x_spool", r.circuit["x_spool"], 1e3), ("F", r.circuit["F"], 1e-3),
                               ("F_demand", r.f_demand, 1e-3)):
            cols.append(f"cyl{j}.{name}")
            data.append(x[:, m] * scale)
    a = np.column_stack(data)[::every]
    header = ",".join(cols) + "\n# units: s, MPa, MPa, mm, kN, kN per cylinder"
    np.savetxt(path, a, delimiter=",", header=header, comments="", fmt="%.9g")


def step_study(out: pathlib.Path, schedule: str) -> list[dict]:
    rows = []
    ref = None
    for ms in STEPS_MS:
        try:
            r = hs.run("afsmc", "nominal", step=ms * 1e-3, schedule=schedule)
            ce, peak, sat = r.metrics.ce, float(np.max(r.circuit["p_peak"])), r.summary()["valve_saturation_s"]
            fin = bool(np.all(np.isfinite(r.q)))
        except Exception as exc:  # a diverged run: the FMUs report it as an error
            ce, peak, sat, fin = float("nan"), float("nan"), float("nan"), False
            print(f"{ms} ms: {exc}", flush=True)
        if ref is None:
            ref = ce
        rel = abs(ce - ref) / ref if fin else float("nan")
        torque = cosim.run("afsmc", "nominal", ms * 1e-3).metrics.ce if schedule == "gauss_seidel" else float("nan")
        rows.append({"step_ms": ms, "schedule": schedule, "ce": ce, "rel_to_0.1ms": rel, "torque_ce": torque,
                     "peak_pressure_MPa": peak / 1e6, "valve_saturation_s": sat, "finite": fin})
        print(f"{schedule} {ms:5.1f} ms CE {ce:.5f} ({rel * 100:.2f} %) torque {torque:.5f} peak {peak / 1e6:.2f} MPa "
              f"sat {sat}", flush=True)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/hydraulic"))
    ap.add_argument("--skip-steps", action="store_true")
    a = ap.parse_args(argv)
    a.out.mkdir(parents=True, exist_ok=True)
    res = {"table": scenario_table(a.out)}
    if not a.skip_steps:
        res["steps"] = step_study(a.out, "gauss_seidel") + step_study(a.out, "jacobi")
        lines = ["| step (ms) | schedule | CE (rad) | vs 0.1 ms | CE torque-driven (rad) | peak p (MPa) | valve sat. (s) |",
                 "|---|---|---|---|---|---|---|"]
        for s in res["steps"]:
            lines.append(f"| {s['step_ms']} | {s['schedule']} | {s['ce']:.5f} | {s['rel_to_0.1ms'] * 100:.2f} % | "
                         f"{s['torque_ce']:.5f} | {s['peak_pressure_MPa']:.2f} | {s['valve_saturation_s']:.3f} |")
        (a.out / "steps.md").write_text("\n".join(lines) + "\n")
    (a.out / "results.json").write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
