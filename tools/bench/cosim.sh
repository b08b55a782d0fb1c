#!/usr/bin/env bash
# Co-simulation timings of issue 8 (phase 2): the paper scenario (13.87 s, 1 ms communication
# step, nominal, afsmc) through the FMI C ABI of the packaged FMUs.
#
#   tools/bench/cosim.sh              build, package, then:
#     1. fmi_step (tools/bench/fmi_step): Rust master loop of our own through dlopen'ed FMUs:
#        wall, real-time factor, mean cost of each FMI call, zero-work doStep (oscillator FMU);
#     2. `hydroarm simulate --method afsmc` (the project's Rust master, hydroarm-fmi-host): its loop
#        wall time and real-time factor, as it reports them;
#     3. tools/bench/cosim_fmpy.py: fmpy as master, and the split fmpy wrapper / Python+ctypes /
#        inside our FMUs;
#   tools/bench/cosim.sh --callgrind  also instructions per communication step and per call
#                                     (valgrind, independent of the machine's load)
#
# Appends JSON lines to tools/bench/build/cosim.jsonl (the file tools/bench/report.py reads) and
# prints a summary. Not part of the test suite (timings only).
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="$HERE/build"
OUT="$BUILD/cosim.jsonl"
CALLGRIND=0
for a in "$@"; do
  case "$a" in
    --callgrind) CALLGRIND=1 ;;
    -h|--help) sed -n 2,17p "$0"; exit 0 ;;
    *) echo "unknown argument $a" >&2; exit 2 ;;
  esac
done
mkdir -p "$BUILD"
cd "$ROOT"

echo "== build (release) and package into $BUILD/dist"
cargo build --release -q -p hydroarm-fmu-plant -p hydroarm-fmu-controller -p hydroarm-fmu-oscillator \
  -p hydroarm-bench-fmi-step --bin fmi_step
cargo build --release -q --bin hydroarm
DIST="$BUILD/dist"
mkdir -p "$DIST"
./target/release/hydroarm package --out "$DIST" >/dev/null
if [ ! -f "$DIST/hydroarm_oscillator.fmu" ]; then
  # the packager writes the oscillator only into dist/: take the one built from this tree
  cp dist/hydroarm_oscillator.fmu "$DIST/" 2>/dev/null || true
fi

: > "$OUT"
echo "== 1. fmi_step: Rust master loop through the C ABI (dlopen)"
./target/release/fmi_step --dist "$DIST" --repeats 5 --jsonl "$OUT"

echo "== 2. hydroarm simulate --method afsmc (Rust master, hydroarm-fmi-host)"
SIM_OUT="$BUILD/simulate"
best=""
for i in 1 2 3; do
  line="$(./target/release/hydroarm simulate --method afsmc --dist "$DIST" --out "$SIM_OUT" --no-csv 2>&1 \
    | grep -E '^\| nominal \| afsmc ' | head -1)"
  [ -n "$line" ] || { echo "no result row from hydroarm simulate" >&2; break; }
  wall="$(echo "$line" | awk -F'|' '{gsub(/ /,"",$(NF-2)); print $(NF-2)}')"
  if [ -z "$best" ] || awk "BEGIN{exit !($wall < $best)}"; then best="$wall"; fi
done
if [ -n "$best" ]; then
  python3 - "$best" "$OUT" <<'EOF'
import json, sys
wall = float(sys.argv[1])
rec = {"what": "rust_master", "master": "hydroarm simulate --method afsmc (hydroarm-fmi-host)",
       "scenario": "paper 13.87 s, 1 ms step, nominal, afsmc", "wall_s": wall, "rtf": 13.87 / wall, "repeats": 3}
open(sys.argv[2], "a").write(json.dumps(rec) + "\n")
print(f"  hydroarm simulate: loop wall {wall * 1e3:.1f} ms, real-time factor {13.87 / wall:.0f}x (best of 3)")
EOF
fi

echo "== 3. fmpy master and its split"
PY="$ROOT/tests/.venv/bin/python"
if [ ! -x "$PY" ]; then
  PY="$HERE/.venv/bin/python"
  [ -x "$PY" ] || { python3 -m venv "$HERE/.venv" && "$PY" -m pip install -q fmpy numpy; }
fi
HYDROARM_DIST="$DIST" "$PY" "$HERE/cosim_fmpy.py" --repeats 3 --fmi-step "$OUT" --jsonl "$OUT"

if [ "$CALLGRIND" = 1 ]; then
  echo "== callgrind: instructions per communication step (difference of a 1000- and a 3000-step run)"
  for n in 1000 3000; do
    valgrind --tool=callgrind --toggle-collect='fmi_step::coupled' --callgrind-out-file="$BUILD/callgrind.cosim.$n.out" \
      ./target/release/fmi_step --dist "$DIST" --profile "$n" >/dev/null 2>&1
  done
  python3 "$HERE/cosim_callgrind.py" "$BUILD/callgrind.cosim.1000.out" "$BUILD/callgrind.cosim.3000.out" 1000 3000 \
    --jsonl "$OUT"
fi
echo "results: $OUT"
python3 "$HERE/cosim_report.py" "$OUT" | tee "$BUILD/cosim.md"
