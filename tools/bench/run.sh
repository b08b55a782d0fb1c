#!/usr/bin/env bash
# Side-by-side performance run of issue 8: our dynamics (criterion) against Pinocchio 4 (C++),
# on the same machine, in the same run. Not part of the test suite.
#
#   tools/bench/run.sh                # everything: venv, build, Pinocchio timings, our benches, table
#   tools/bench/run.sh --callgrind    # also instructions per call (valgrind), independent of load
#   tools/bench/run.sh --reference    # only (re)write tools/bench/pinocchio_reference.json
#   tools/bench/run.sh --no-ours      # Pinocchio only (skip cargo bench)
#
# Steps:
#  (a) tools/bench/.venv (gitignored) with the PyPI wheels `pin` (Pinocchio 4 headers + shared
#      library, pulls cmeel-boost, ...) and `cmeel-eigen` (Eigen headers), versions pinned in
#      tools/bench/requirements.txt; created if missing.
#  (b) tools/bench/pinocchio_bench.cpp built twice with g++ -std=c++17 -O3 -DNDEBUG (no
#      -march=native: our Rust code is built for the default x86-64 target, so both sides use the
#      same baseline ISA): "header-only" (every Pinocchio template instantiated and inlined in our
#      translation unit) and "wheel-lib" (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, the algorithms
#      come precompiled from the wheel's libpinocchio_default.so, what a CMake user gets). About
#      3 minutes each, once (rebuilt only when the .cpp changes). Then run, before and after (c):
#      median and min over 51 repeats of the mean ns/call over 256 random states within the
#      Table 2 limits; the table keeps the faster of the two runs (conservative for us).
#  (c) our criterion benches: cargo bench -p hydroarm-model --bench model -- --warm-up-time 1
#      --measurement-time 3; read target/criterion/<bench>/new/estimates.json (median, ns).
#  (d) the table "ours / Pinocchio" (FD vs ABA, ID vs RNEA, D(q) vs CRBA, Coriolis matrix, G),
#      median and min (criterion: min over its 100 sample means, from sample.json), with the
#      machine, the date and the load average, to stdout and to tools/bench/build/results.{json,md}.
#      On a machine shared with other builds the min ratio is the robust one; --callgrind adds
#      instructions per call, which do not depend on the load at all.
# C++ builds run under `nice -n 10` (the machine is shared).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
VENV="$HERE/.venv"
BUILD="$HERE/build"
mkdir -p "$BUILD"

CALLGRIND=0
REFERENCE_ONLY=0
OURS=1
for arg in "$@"; do
  case "$arg" in
    --callgrind) CALLGRIND=1 ;;
    --reference) REFERENCE_ONLY=1 ;;
    --no-ours) OURS=0 ;;
    -h|--help) sed -n '2,30p' "$0"; exit 0 ;;
    *) echo "unknown argument: $arg" >&2; exit 2 ;;
  esac
done

# ---- (a) venv ----------------------------------------------------------------------------------
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import cmeel" 2>/dev/null; then
  echo "== setting up $VENV (pip: pin, cmeel-eigen)" >&2
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install --quiet --upgrade pip
  "$VENV/bin/pip" install --quiet -r "$HERE/requirements.txt"
fi
PY="$VENV/bin/python"
PREFIX="$("$PY" -c 'import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), "cmeel.prefix"))' 2>/dev/null || true)"
if [ ! -d "$PREFIX/include/pinocchio" ]; then
  PREFIX="$(ls -d "$VENV"/lib/python3*/site-packages/cmeel.prefix | head -1)"
fi
[ -d "$PREFIX/include/pinocchio" ] || { echo "no Pinocchio headers under $PREFIX" >&2; exit 1; }

# ---- (b) build and run Pinocchio ----------------------------------------------------------------
# Definitions Pinocchio's CMake target exports (pinocchioTargets.cmake, pinocchio_headers).
DEFS=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
      -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12)
CXXFLAGS=(-std=c++17 -O3 -DNDEBUG)
INCS=(-I"$PREFIX/include" -I"$PREFIX/include/eigen3")
SRC="$HERE/pinocchio_bench.cpp"

build() {  # build <output> <extra flags...>
  local out="$1"; shift
  if [ ! -x "$out" ] || [ "$SRC" -nt "$out" ]; then
    echo "== g++ ${CXXFLAGS[*]} $* -> $(basename "$out") (a few minutes)" >&2
    nice -n 10 g++ "${CXXFLAGS[@]}" "${DEFS[@]}" "${INCS[@]}" "$SRC" -o "$out" "$@"
  fi
}
build "$BUILD/pinocchio_bench_header"
build "$BUILD/pinocchio_bench_lib" -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
  -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" -lpinocchio_default

if [ "$REFERENCE_ONLY" = 1 ]; then
  "$BUILD/pinocchio_bench_header" --reference > "$HERE/pinocchio_reference.json"
  echo "wrote $HERE/pinocchio_reference.json; check it: cargo test --release -p hydroarm-model --test pinocchio_reference" >&2
  exit 0
fi

LOAD_START="$(cut -d' ' -f1-3 /proc/loadavg)"
START_EPOCH="$(date +%s)"
echo "== Pinocchio timings (load average $LOAD_START)" >&2
: > "$BUILD/pinocchio_timings.jsonl"
run_pinocchio() {  # both variants; run before and after our benches, the table keeps the faster
  BENCH_VARIANT=header-only "$BUILD/pinocchio_bench_header" | tee -a "$BUILD/pinocchio_timings.jsonl" >&2
  BENCH_VARIANT=wheel-lib "$BUILD/pinocchio_bench_lib" | tee -a "$BUILD/pinocchio_timings.jsonl" >&2
}
run_pinocchio

# ---- (c) our criterion benches ----------------------------------------------------------------
if [ "$OURS" = 1 ]; then
  echo "== cargo bench -p hydroarm-model --bench model" >&2
  if ! (cd "$ROOT" && cargo bench -p hydroarm-model --bench model -- --warm-up-time 1 --measurement-time 3) >&2; then
    echo "warning: cargo bench failed; our column will read n/a (stale)" >&2
  fi
fi
echo "== Pinocchio timings again (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
run_pinocchio
LOAD_END="$(cut -d' ' -f1-3 /proc/loadavg)"

# ---- optional: instructions per call under callgrind ------------------------------------------
: > "$BUILD/callgrind.jsonl"
if [ "$CALLGRIND" = 1 ]; then
  command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 1; }
  echo "== callgrind (instructions per call)" >&2
  for algo in rnea aba crba crba_symmetric coriolis_matrix gravity; do
    for variant in header lib; do
      out="$BUILD/callgrind.pinocchio_${variant}_${algo}.out"
      BENCH_ONLY=$algo BENCH_CALLS=2000 valgrind --tool=callgrind --callgrind-out-file="$out" \
        "$BUILD/pinocchio_bench_$variant" 2>/dev/null
      "$PY" "$HERE/callgrind_calls.py" "$out" "call_${algo}(" \
        --label "pinocchio:$variant:$algo" >> "$BUILD/callgrind.jsonl"
    done
  done
  if [ "$OURS" = 1 ]; then
    # The criterion binary that step (c) built; --profile-time runs the routine without analysis.
    BENCH_BIN="$(cd "$ROOT" && cargo bench -p hydroarm-model --bench model --no-run --message-format=json 2>/dev/null \
      | "$PY" -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "model" and m.get("executable"):
        print(m["executable"])' | tail -1)" || BENCH_BIN=""
    if [ -z "$BENCH_BIN" ]; then
      echo "warning: could not locate the criterion binary of model/benches/model.rs; no callgrind of ours" >&2
    else
      for fn in inverse_dynamics forward_dynamics mass_matrix coriolis_matrix gravity; do
        out="$BUILD/callgrind.ours_${fn}.out"
        if (cd "$ROOT/model" && valgrind --tool=callgrind --callgrind-out-file="$out" \
              "$BENCH_BIN" --bench --profile-time 1 "^${fn}\$" >/dev/null 2>&1); then
          # forward dynamics: the ABA with the links' inertias built once (the bench's row)
          sym="hydroarm_model::dynamics::${fn}"
          [ "$fn" = forward_dynamics ] && sym="model::forward_dynamics_kept"
          "$PY" "$HERE/callgrind_calls.py" "$out" "$sym" \
            --label "ours:$fn" >> "$BUILD/callgrind.jsonl"
        else
          echo "warning: callgrind of our $fn failed" >&2
        fi
      done
    fi
  fi
fi

# ---- co-simulation timings (issue 8, phase 2): tools/bench/cosim.sh ----------------------------
# fmi_step (Rust master loop through the dlopen'ed FMUs: RTF, each FMI call, zero-work doStep),
# `hydroarm simulate --method afsmc`, the fmpy master and its split; with --callgrind also the
# instructions per communication step. Writes "$BUILD/cosim.jsonl" (report.py prints it).
if [ "$OURS" = 1 ]; then
  COSIM_ARGS=(); [ "$CALLGRIND" = 1 ] && COSIM_ARGS=(--callgrind)
  "$HERE/cosim.sh" "${COSIM_ARGS[@]}" || echo "co-simulation timings failed (see above); the table goes on without them" >&2
else
  : > "$BUILD/cosim.jsonl"
fi
# ---- end of co-simulation timings ---------------------------------------------------------------

# ---- (d) the table ----------------------------------------------------------------------------
MACHINE="$(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores"
"$PY" "$HERE/report.py" \
  --pinocchio "$BUILD/pinocchio_timings.jsonl" \
  --criterion "$ROOT/target/criterion" \
  --callgrind "$BUILD/callgrind.jsonl" \
  --cosim "$BUILD/cosim.jsonl" \
  --machine "$MACHINE" \
  --load "$LOAD_START -> $LOAD_END" \
  --ours "$OURS" --since "$START_EPOCH" \
  --json "$BUILD/results.json" --md "$BUILD/results.md"
