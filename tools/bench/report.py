#!/usr/bin/env python3
"""The "ours / Pinocchio" table of tools/bench/run.sh.

Reads Pinocchio's timing lines (JSON, one per line, from pinocchio_bench), criterion's
target/criterion/<bench>/new/estimates.json (median, ns), optional callgrind lines
(callgrind_calls.py) and the co-simulation hook's lines, prints a Markdown table and writes
results.json / results.md.
"""
import argparse
import datetime
import json
import os
import sys

# (row label, our criterion bench, Pinocchio algorithm(s) for the ratio)
ROWS = [
    ("forward dynamics", "forward_dynamics", "aba"),
    ("inverse dynamics", "inverse_dynamics", "rnea"),
    ("mass matrix D(q)", "mass_matrix", "crba"),
    ("D(q), full symmetric", "mass_matrix", "crba_symmetric"),
    ("Coriolis matrix H(q, dq)", "coriolis_matrix", "coriolis_matrix"),
    ("gravity G(q)", "gravity", "gravity"),
]
PIN_NAMES = {
    "aba": "ABA",
    "rnea": "RNEA",
    "crba": "CRBA (upper triangle)",
    "crba_symmetric": "CRBA + copy to lower",
    "coriolis_matrix": "computeCoriolisMatrix",
    "gravity": "computeGeneralizedGravity",
}
VARIANTS = ["header-only", "wheel-lib"]


def read_jsonl(path):
    out = []
    if path and os.path.exists(path):
        with open(path) as f:
            for line in f:
                line = line.strip()
                if line.startswith("{"):
                    out.append(json.loads(line))
    return out


def criterion_ns(root, bench, since):
    """(median ns, min over samples of the per-sample mean ns, status) of one criterion bench."""
    path = os.path.join(root, bench, "new", "estimates.json")
    if not os.path.exists(path):
        return None, None, "missing"
    if since and os.path.getmtime(path) < since:
        return None, None, "stale"
    with open(path) as f:
        est = json.load(f)
    minimum = None
    sample_path = os.path.join(root, bench, "new", "sample.json")
    if os.path.exists(sample_path):
        with open(sample_path) as f:
            sample = json.load(f)
        minimum = min(t / n for t, n in zip(sample["times"], sample["iters"]))
    return est["median"]["point_estimate"], minimum, "ok"


def fmt_ns(x):
    return "n/a" if x is None else f"{x:,.0f}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pinocchio", required=True)
    ap.add_argument("--criterion", required=True)
    ap.add_argument("--callgrind")
    ap.add_argument("--cosim")
    ap.add_argument("--machine", default="")
    ap.add_argument("--load", default="")
    ap.add_argument("--ours", type=int, default=1)
    ap.add_argument("--since", type=float, default=0.0, help="ignore criterion results older than this epoch")
    ap.add_argument("--json")
    ap.add_argument("--md")
    a = ap.parse_args()

    pin = {}
    version = "?"
    for r in read_jsonl(a.pinocchio):  # several runs: keep the lowest median and min of each
        key = (r["variant"], r["algo"])
        if key in pin:
            for field in ("ns_per_call_median", "ns_per_call_min"):
                r[field] = min(r[field], pin[key][field])
        pin[key] = r
        version = r.get("version", version)

    rows = []
    for label, ours_bench, algo in ROWS:
        ours, ours_min, status = (None, None, "not run") if not a.ours else criterion_ns(a.criterion, ours_bench, a.since)
        per_variant = {v: pin.get((v, algo), {}).get("ns_per_call_median") for v in VARIANTS}
        per_variant_min = {v: pin.get((v, algo), {}).get("ns_per_call_min") for v in VARIANTS}
        known = [x for x in per_variant.values() if x is not None]
        known_min = [x for x in per_variant_min.values() if x is not None]
        best = min(known) if known else None
        best_min = min(known_min) if known_min else None
        rows.append({
            "quantity": label,
            "ours_bench": ours_bench,
            "ours_ns_median": ours,
            "ours_ns_min": ours_min,
            "ours_status": status,
            "pinocchio_algo": algo,
            "pinocchio_ns_median": per_variant,
            "pinocchio_ns_min": per_variant_min,
            "pinocchio_ns_best_median": best,
            "pinocchio_ns_best_min": best_min,
            "ratio_median": ours / best if (ours is not None and best) else None,
            "ratio_min": ours_min / best_min if (ours_min is not None and best_min) else None,
        })

    cg = read_jsonl(a.callgrind)
    cg_by = {r["label"]: r.get("ir_per_call") for r in cg}
    cg_rows = []
    if cg:
        for label, ours_bench, algo in ROWS:
            ours = cg_by.get(f"ours:{ours_bench}")
            pv = {v: cg_by.get(f"pinocchio:{'header' if v == 'header-only' else 'lib'}:{algo}") for v in VARIANTS}
            known = [x for x in pv.values() if x is not None]
            best = min(known) if known else None
            cg_rows.append({
                "quantity": label, "ours_ir": ours, "pinocchio_ir": pv, "pinocchio_ir_best": best,
                "ratio": (ours / best) if (ours is not None and best) else None,
            })

    cosim = read_jsonl(a.cosim)
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")

    md = []
    md.append(f"Machine: {a.machine}. Date: {now}. Load average (1/5/15 min) start -> end: {a.load}.")
    md.append(f"Pinocchio {version}, g++ -O3 -DNDEBUG (no -march=native); ours: rustc release profile "
              f"(opt-level 3), default x86-64 target. Command: `tools/bench/run.sh`.")
    md.append("")
    md.append("| quantity | Pinocchio | ours median (ns) | Pinocchio median (ns) | ours / Pinocchio (median) | ours min (ns) | Pinocchio min (ns) | ours / Pinocchio (min) |")
    md.append("|---|---|---:|---:|---:|---:|---:|---:|")
    ratio_txt = lambda x: "n/a" if x is None else f"{x:.2f}"
    for r in rows:
        if r["ours_status"] == "ok":
            ours, ours_min = fmt_ns(r["ours_ns_median"]), fmt_ns(r["ours_ns_min"])
        else:
            ours = ours_min = f"n/a ({r['ours_status']})"
        md.append(f"| {r['quantity']} | {PIN_NAMES[r['pinocchio_algo']]} | {ours} | {fmt_ns(r['pinocchio_ns_best_median'])} | "
                  f"{ratio_txt(r['ratio_median'])} | {ours_min} | {fmt_ns(r['pinocchio_ns_best_min'])} | {ratio_txt(r['ratio_min'])} |")
    md.append("")
    md.append("ns per call. Ours: criterion on one fixed state (median estimate; min = fastest of its 100 "
              "sample means). Pinocchio: mean over 256 random states per repeat, median and min over 51 "
              "repeats, best of its two builds (header-only / wheel library) and of two runs. On a "
              "machine shared with other builds the medians move with the load; the min columns and "
              "the instruction counts below are the robust comparison.")
    if cg_rows:
        md.append("")
        md.append("| quantity (callgrind) | ours (instr/call) | Pinocchio header-only | Pinocchio wheel-lib | ours / Pinocchio (best) |")
        md.append("|---|---:|---:|---:|---:|")
        for r in cg_rows:
            ratio = "n/a" if r["ratio"] is None else f"{r['ratio']:.2f}"
            md.append(f"| {r['quantity']} | {fmt_ns(r['ours_ir'])} | {fmt_ns(r['pinocchio_ir']['header-only'])} | "
                      f"{fmt_ns(r['pinocchio_ir']['wheel-lib'])} | {ratio} |")
    md.append("")
    # ---- co-simulation: the table of cosim_report.py --------------------------
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import cosim_report  # noqa: E402  (tools/bench/cosim_report.py)
    md.append(cosim_report.table(cosim))
    # ---- end of co-simulation section ---------------------------------------------------------------

    text = "\n".join(md)
    print(text)
    if a.md:
        with open(a.md, "w") as f:
            f.write(text + "\n")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"machine": a.machine, "date": now, "load": a.load, "pinocchio_version": version,
                       "rows": rows, "callgrind": cg_rows, "cosim": cosim}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
