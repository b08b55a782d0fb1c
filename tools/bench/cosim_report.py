"""Markdown table of the co-simulation timings (tools/bench/build/cosim.jsonl, written by
cosim.sh: fmi_step, hydroarm simulate, cosim_fmpy.py, cosim_callgrind.py).

    python3 cosim_report.py [build/cosim.jsonl]

`table(records)` is what tools/bench/report.py prints in its co-simulation section.
"""
from __future__ import annotations

import json
import sys

T_STOP = 13.87
TARGET_RTF = 200.0


def _last(recs, **kv):
    hit = [r for r in recs if all(r.get(k) == v for k, v in kv.items())]
    return hit[-1] if hit else None


def table(recs: list[dict]) -> str:
    if not recs:
        return "Co-simulation: not measured (run tools/bench/cosim.sh)."
    lines = [
        "| paper scenario (13.87 s, 1 ms step, nominal, afsmc) | wall (ms) | ns per step | real-time factor | target |",
        "|---|---:|---:|---:|---|",
    ]
    loop = _last(recs, what="rust_master_loop")
    sim = _last(recs, what="rust_master")
    fm = _last(recs, what="fmpy_master")
    for label, r in (("Rust master loop, C ABI via dlopen (fmi_step)", loop),
                     ("`hydroarm simulate --method afsmc` (hydroarm-fmi-host)", sim),
                     ("fmpy master (tests/python/cosim.py)", fm)):
        if r:
            steps = r.get("steps", round(T_STOP / 1e-3))
            ok = "" if "fmpy" in label else (" met" if r["rtf"] >= TARGET_RTF else " **not met**")
            lines.append(f"| {label} | {r['wall_s'] * 1e3:,.1f} | {r['wall_s'] * 1e9 / steps:,.0f} | {r['rtf']:.0f}x |"
                         + (f" >= {TARGET_RTF:.0f}x:{ok} |" if ok else " |"))
    lines += ["", "| one FMI call (mean over the paper run, C ABI) | ns per call |", "|---|---:|"]
    for r in recs:
        if r.get("what") in ("dostep", "getset"):
            name = f"{r['fmu']} " + ("fmi2DoStep" if r["what"] == "dostep" else r.get("call", ""))
            lines.append(f"| {name} | {r['ns_per_call']:,.0f} |")
    if fm and "fmu_share" in fm:
        w = fm["wall_s"]
        lines += ["", "| fmpy run split | ms | share |", "|---|---:|---:|",
                  f"| inside our FMUs (fmi_step's per-call costs x steps) | {fm['fmu_s'] * 1e3:,.1f} | {100 * fm['fmu_share']:.0f} % |",
                  f"| Python loop + ctypes (raw ctypes run - FMUs) | {fm['python_ctypes_s'] * 1e3:,.1f} | {100 * fm['python_ctypes_s'] / w:.0f} % |",
                  f"| fmpy's wrapper (fmpy run - raw ctypes run) | {fm['fmpy_wrapper_s'] * 1e3:,.1f} | {100 * fm['fmpy_wrapper_s'] / w:.0f} % |"]
    cg = _last(recs, what="callgrind_step")
    if cg:
        lines += ["", "| callgrind, per communication step | instructions |", "|---|---:|",
                  f"| whole coupled step (all FMI calls) | {cg['instructions_per_step']:,.0f} |"]
        for k, v in cg.get("calls", {}).items():
            lines.append(f"| {k} | {v:,.0f} |")
    return "\n".join(lines)


def main() -> int:
    path = sys.argv[1] if len(sys.argv) > 1 else "tools/bench/build/cosim.jsonl"
    with open(path) as f:
        recs = [json.loads(x) for x in f if x.strip().startswith("{")]
    print(table(recs))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
