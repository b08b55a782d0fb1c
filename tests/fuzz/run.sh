#!/usr/bin/env bash
# The fuzz targets of the FMUs' C ABI (issue 20), built with the nightly toolchain,
# AddressSanitizer and libFuzzer's coverage instrumentation (tests/fuzz/flags.sh: the flags
# cargo-fuzz sets), each run for a bounded time on the committed seeds:
#
#   bash tests/fuzz/run.sh [SECONDS]        # default 60 s per target ($HYDROARM_FUZZ_SECONDS)
#
# 1. builds fuzz_plant, fuzz_controller, fuzz_oscillator (and with them the FMU cdylibs with
#    ASan, which the misuse matrix under ASan loads: tests/python/test_misuse_asan.py);
# 2. checks that tests/fuzz/seeds is what `make_seeds` writes (the seeds decode as the cases
#    they are named after);
# 3. runs each for SECONDS from tests/fuzz/seeds (a fresh working corpus); a crash, an
#    ASan/LeakSanitizer report, a broken invariant or a call over its time limit stops
#    libFuzzer with a non-zero exit and the input in $TARGET/fuzz/artifacts/<target>/
#    (reproduce: the binary with that file as its argument).
# Without the nightly toolchain it says so and exits 0. The long run: tests/fuzz/README.md.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
SECONDS_EACH="${1:-${HYDROARM_FUZZ_SECONDS:-60}}"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
if ! rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
    echo "tests/fuzz: no nightly toolchain (rustup toolchain install nightly): fuzz targets not built or run"
    exit 0
fi
# shellcheck source=tests/fuzz/flags.sh
source "$HERE/flags.sh"
cd "$HERE"

# 1. the targets (and make_seeds, in the same build)
t0=$(date +%s)
RUSTFLAGS="$FUZZ_SANCOV $FUZZ_ASAN" cargo +nightly build -q --release --target "$FUZZ_TARGET_TRIPLE" \
    --target-dir "$TARGET/fuzz" -p hydroarm-fuzz -p hydroarm-fuzz-plant -p hydroarm-fuzz-controller \
    -p hydroarm-fuzz-oscillator
echo "tests/fuzz: ASan + coverage build $(( $(date +%s) - t0 ))s"
BIN="$TARGET/fuzz/$FUZZ_TARGET_TRIPLE/release"

# 2. the seeds
SEEDS_NOW="$(mktemp -d)"
trap 'rm -rf "$SEEDS_NOW"' EXIT
"$BIN/make_seeds" "$SEEDS_NOW" >/dev/null
diff -r "$HERE/seeds" "$SEEDS_NOW" >/dev/null || {
    echo "tests/fuzz/seeds differs from what make_seeds writes: see tests/fuzz/README.md, Seeds" >&2
    exit 1
}

# 3. bounded runs, each from the seeds alone (a fresh working corpus: the time stays bounded),
#    the three at once: $SECONDS_EACH of wall time each, the machine's cores shared among them
fuzz_one() {
    local t="$1" corpus="$SEEDS_NOW/corpus_$1" artifacts="$TARGET/fuzz/artifacts/$1" log="$TARGET/fuzz/$1.log"
    mkdir -p "$corpus" "$artifacts"
    if ! "$BIN/fuzz_$t" -max_total_time="$SECONDS_EACH" -print_final_stats=1 -artifact_prefix="$artifacts/" \
        "$corpus" "$HERE/seeds" >"$log" 2>&1; then
        tail -n 60 "$log" >&2
        echo "tests/fuzz: fuzz_$t failed (log $log, input in $artifacts/)" >&2
        return 1
    fi
    local runs cov
    runs="$(awk '/stat::number_of_executed_units/ {print $2}' "$log")"
    cov="$(grep -E '^#[0-9]+' "$log" | tail -n 1 | grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+' || true)"
    echo "tests/fuzz: fuzz_$t ${SECONDS_EACH}s: $runs inputs, 0 crashes; $cov"
}
pids=()
for t in plant controller oscillator; do
    fuzz_one "$t" &
    pids+=($!)
done
failed=0
for p in "${pids[@]}"; do wait "$p" || failed=1; done
exit "$failed"
