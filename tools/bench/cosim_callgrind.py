"""Instructions per communication step of the coupled paper run, from two callgrind profiles of
`fmi_step --profile N` (collection on fmi_step::coupled) with N1 < N2 steps: the difference
divided by N2 - N1 removes instantiation and initialisation.

    python3 cosim_callgrind.py A.out B.out N1 N2 [--jsonl FILE] [--top N]

Besides the total, the inclusive cost of the functions below (names unique to one FMU, so the
two libraries' identical fmi2* symbols do not mix) per step, summed where a row names several; with --top N also the N functions
with the largest exclusive cost per step (what tools/bench/profile_step.sh prints).
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess

FUNCTIONS = {
    "plant doStep (model part)": "<hydroarm_plant::Plant as hydroarm_fmi_export::model::FmuModel>::do_step",
    # pass 2a at the 3 positions of an RKN4 step + passes 1, 2b, 3 at its 4 stages (out of line
    # in `rate_passes`, which `Articulated::acceleration` calls inlined)
    "plant forward dynamics (ABA, all RKN4 stages)": (
        "hydroarm_model::dynamics::aba::Articulated::compute",
        "hydroarm_model::dynamics::aba::rate_passes",
    ),
    "plant friction of Eq. 47 (all stages + tau_f output)": "hydroarm_model::friction::friction_torque_terms",
    "controller outputs (ControllerFmu::update_outputs)": "<hydroarm_controller::ControllerFmu as hydroarm_fmi_export::model::FmuModel>::update_outputs",
    "controller doStep (model part)": "<hydroarm_controller::ControllerFmu as hydroarm_fmi_export::model::FmuModel>::do_step",
    "Controller::evaluate_into": "hydroarm_control::controller::Controller::evaluate_into",
}


LINE = re.compile(r"\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+(.*)$")


def annotate(path: str, inclusive: bool) -> tuple[int, list[tuple[int, str]]]:
    """PROGRAM TOTALS and the (instructions, "file:function [object]") rows of callgrind_annotate."""
    out = subprocess.run(["callgrind_annotate", f"--inclusive={'yes' if inclusive else 'no'}", "--threshold=100", path],
                         capture_output=True, text=True, check=True).stdout
    total, rows = None, []
    for line in out.splitlines():
        m = LINE.match(line)
        if not m:
            continue
        n = int(m.group(1).replace(",", ""))
        if "PROGRAM TOTALS" in m.group(2):
            total = n
        else:
            rows.append((n, m.group(2)))
    if total is None:
        raise SystemExit(f"{path}: no PROGRAM TOTALS")
    return total, rows


def totals(path: str) -> tuple[int, dict]:
    total, rows = annotate(path, inclusive=True)
    best = {}
    for n, rest in rows:
        # "file:function [object]": keep the largest inclusive figure per function name
        name = rest.split(" [")[0]
        for fns in FUNCTIONS.values():
            for fn in (fns,) if isinstance(fns, str) else fns:
                if name.endswith(":" + fn) or name == fn:
                    best[fn] = max(best.get(fn, 0), n)
    per = {}
    for label, fns in FUNCTIONS.items():
        fns = (fns,) if isinstance(fns, str) else fns
        if all(fn in best for fn in fns):
            per[label] = sum(best[fn] for fn in fns)
    return total, per


def exclusive(path: str) -> dict:
    """Exclusive cost per (function, object), the file prefix removed."""
    per = {}
    for n, rest in annotate(path, inclusive=False)[1]:
        name = rest.split(" [")[0]
        head = name.split(":", 1)[0]
        if ":" in name and not name.startswith("<") and "::" not in head:
            name = name.split(":", 1)[1]
        obj = rest.rsplit("/", 1)[-1].rstrip("]") if "[" in rest else ""
        per[(name, obj)] = per.get((name, obj), 0) + n
    return per


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("n1", type=int)
    ap.add_argument("n2", type=int)
    ap.add_argument("--jsonl")
    ap.add_argument("--top", type=int, default=0)
    x = ap.parse_args()
    ta, pa = totals(x.a)
    tb, pb = totals(x.b)
    d = x.n2 - x.n1
    per_step = (tb - ta) / d
    rec = {"what": "callgrind_step", "instructions_per_step": per_step, "calls": {}}
    print(f"  instructions per communication step (coupled loop, all FMI calls): {per_step:,.0f}")
    for label in FUNCTIONS:
        if label in pa and label in pb:
            v = (pb[label] - pa[label]) / d
            rec["calls"][label] = v
            print(f"    {label:55s} {v:>10,.0f}")
        else:
            # a renamed or inlined function: say so rather than drop the row silently
            print(f"    {label:55s} {'(function not found)':>10s}")
    if x.top:
        ea, eb = exclusive(x.a), exclusive(x.b)
        rows = sorted((((eb.get(k, 0) - ea.get(k, 0)) / d, k) for k in set(ea) | set(eb)), reverse=True)
        print(f"  top {x.top} functions, exclusive instructions per step:")
        for v, (name, obj) in rows[:x.top]:
            print(f"    {v:10,.0f}  {name[:110]}  [{obj}]")
    if x.jsonl:
        with open(x.jsonl, "a") as f:
            f.write(json.dumps(rec) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
