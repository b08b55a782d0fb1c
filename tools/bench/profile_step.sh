#!/usr/bin/env bash
# Instructions per communication step of the coupled paper run (callgrind, load-independent),
# with the top functions per step: the quick loop for performance work (issue 8).
#
#   tools/bench/profile_step.sh [--top N] [fmi_step args, e.g. --h-max 1e-3]
#
# Builds the FMUs and fmi_step (release), packages into a private temporary directory (so
# several people can run it at once), runs `fmi_step --profile 1000` and `--profile 3000` under
# callgrind and prints (I_3000 - I_1000) / 2000 overall and per function (exclusive), which
# removes instantiation and initialisation.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
TOP=25
ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --top) TOP="$2"; shift 2 ;;
    -h|--help) sed -n 2,10p "$0"; exit 0 ;;
    *) ARGS+=("$1"); shift ;;
  esac
done
cd "$ROOT"
cargo build --release -q -p hydroarm-fmu-plant -p hydroarm-fmu-controller -p hydroarm-fmu-oscillator \
  -p hydroarm-bench-fmi-step --bin fmi_step
cargo build --release -q --bin hydroarm
WORK="$(mktemp -d /tmp/hydroarm_profile.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT
./target/release/hydroarm package --no-build --linux host --win64 no --out "$WORK/dist" >/dev/null
[ -f "$WORK/dist/hydroarm_oscillator.fmu" ] || cp dist/hydroarm_oscillator.fmu "$WORK/dist/" 2>/dev/null || true
for n in 1000 3000; do
  valgrind --tool=callgrind --toggle-collect='fmi_step::coupled' --callgrind-out-file="$WORK/cg.$n.out" \
    ./target/release/fmi_step --dist "$WORK/dist" --profile "$n" ${ARGS[@]+"${ARGS[@]}"} >/dev/null 2>&1
done
python3 "$HERE/cosim_callgrind.py" "$WORK/cg.1000.out" "$WORK/cg.3000.out" 1000 3000 --top "$TOP"
