#!/usr/bin/env python3
"""Instructions per call of one function from a callgrind output file.

Usage: callgrind_calls.py CALLGRIND_OUT NAME_PREFIX [--label LABEL]

Sums, over every call site of the functions whose (demangled) name is NAME_PREFIX (exactly, or
followed by a non-identifier character such as '(' or '<'), the number of calls and the inclusive
cost, and prints one JSON line {"label", "function", "calls", "ir_per_call"}. Instruction counts
do not depend on the machine's load, unlike wall-clock timings on a shared machine.
"""
import argparse
import json
import re
import sys

IDENT = re.compile(r"[A-Za-z0-9_]")


def matches(name: str, prefix: str) -> bool:
    name = name.removeprefix("(anonymous namespace)::")
    if not name.startswith(prefix):
        return False
    rest = name[len(prefix):]
    return rest == "" or prefix.endswith("(") or not IDENT.match(rest[0])


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("file")
    ap.add_argument("prefix")
    ap.add_argument("--label", default="")
    args = ap.parse_args()

    names = {}  # compressed id -> name (for fn= / cfn=)
    events = None
    calls = 0
    inclusive = 0
    found = set()
    pending_target = None  # name of the cfn whose calls= line comes next
    expect_cost = False
    call_count = 0

    def resolve(spec: str) -> str:
        m = re.match(r"\((\d+)\)(?:\s+(.*))?$", spec)
        if not m:
            return spec
        if m.group(2) is not None:
            names[m.group(1)] = m.group(2)
        return names.get(m.group(1), spec)

    with open(args.file, encoding="utf-8", errors="replace") as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("events:"):
                events = line.split()[1:]
            elif line.startswith("cfn="):
                pending_target = resolve(line[4:])
            elif line.startswith("fn="):
                resolve(line[3:])
                pending_target = None
            elif line.startswith("calls="):
                call_count = int(line[6:].split()[0])
                expect_cost = True
            elif expect_cost:
                expect_cost = False
                if pending_target is not None and matches(pending_target, args.prefix):
                    fields = line.split()
                    ir_index = 1 + (events.index("Ir") if events and "Ir" in events else 0)
                    inclusive += int(fields[ir_index])
                    calls += call_count
                    found.add(pending_target)
                pending_target = None
    if calls == 0:
        print(f"callgrind_calls.py: no call of {args.prefix!r} in {args.file}", file=sys.stderr)
        print(json.dumps({"label": args.label, "function": args.prefix, "calls": 0, "ir_per_call": None}))
        return 0
    print(json.dumps({
        "label": args.label,
        "function": sorted(found)[0][:120],
        "calls": calls,
        "ir_per_call": inclusive / calls,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
