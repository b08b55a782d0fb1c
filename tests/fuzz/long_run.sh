#!/usr/bin/env bash
# The long run of the fuzz targets (tests/fuzz/README.md, "Long run"): each target given runs
# from its persistent corpus (target/fuzz/corpus/<target>, grown from tests/fuzz/seeds) until
# RUNS executions or SECONDS of wall time, whichever comes first, all at once in the
# background, each with its own log; WORKERS=n runs n processes per target on its one corpus
# (each picks up what the others add: libFuzzer rereads the corpus directory), RUNS each.
# `summary` prints the table of the README from the logs (executions summed over workers).
#
#   [WORKERS=2] bash tests/fuzz/long_run.sh start RUNS SECONDS plant [controller oscillator]
#   bash tests/fuzz/long_run.sh summary plant controller oscillator
#   bash tests/fuzz/long_run.sh coverage plant      # edges covered by the corpus, per folder
#
# Build first: bash tests/fuzz/run.sh 1. Options of the long run, as against the 60-s stage of
# tests/run.sh: ASan's fake stacks are off (detect_stack_use_after_return=0), which makes each
# input 1.45x faster: they catch a pointer to a returned stack frame, which only unsafe code
# can make, and every pointer the C ABI hands out points into the instance's heap (the 60-s
# stage and the ASan misuse matrix keep them on); allocation stacks are 8 frames deep; and
# libFuzzer's plain schedule (-entropic=0), whose bookkeeping costs 9 % less per input than
# the entropic one's.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
# shellcheck source=tests/fuzz/flags.sh
source "$HERE/flags.sh"
BIN="$TARGET/fuzz/$FUZZ_TARGET_TRIPLE/release"
LOGS="$TARGET/fuzz/long"
mkdir -p "$LOGS"

case "${1:-}" in
start)
    runs="$2" secs="$3"
    shift 3
    for t in "$@"; do
        corpus="$TARGET/fuzz/corpus/$t" artifacts="$TARGET/fuzz/artifacts/$t"
        mkdir -p "$corpus" "$artifacts"
        for w in $(seq 1 "${WORKERS:-1}"); do
            log="$LOGS/$t.w$w.log"
            # setsid: each worker in its own scheduling group, so that a build beside it takes
            # a core of its own and leaves the worker its core
            setsid env ASAN_OPTIONS=detect_stack_use_after_return=0:malloc_context_size=8 \
                "$BIN/fuzz_$t" -entropic=0 -runs="$runs" -max_total_time="$secs" -print_final_stats=1 \
                -artifact_prefix="$artifacts/" "$corpus" "$HERE/seeds" >"$log" 2>&1 </dev/null &
            echo "fuzz_$t worker $w: started (log $log)"
        done
    done
    ;;
summary)
    shift
    echo "| target | executions | exec/s | cov | ft | corpus | crashes, ASan/LSan reports, broken invariants |"
    echo "|---|---|---|---|---|---|---|"
    for t in "$@"; do
        # per worker: executions, exec/s, cov, ft, corpus (the last status line, or the final
        # stats), findings; then summed (executions, exec/s, findings) or the largest (the rest)
        for log in "$LOGS/$t".w*.log; do
            last="$(grep -E '^#[0-9]+' "$log" | tail -n 1)"
            n="$(awk '/stat::number_of_executed_units/ {print $2}' "$log")"
            n="${n:-$(sed -E 's/^#([0-9]+).*/\1/' <<<"$last")}"
            rate="$(grep -oE 'exec/s: [0-9]+' <<<"$last" | grep -oE '[0-9]+')"
            bad="$(grep -cE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|panicked at|deadly signal' "$log" || true)"
            echo "$n $rate $(grep -oE '(cov|ft|corp): [0-9]+' <<<"$last" | grep -oE '[0-9]+' | tr '\n' ' ') $bad"
        done | awk -v t="$t" '{n+=$1; r+=$2; if($3>c)c=$3; if($4>f)f=$4; if($5>p)p=$5; b+=$6; w++}
            END {printf "| fuzz_%s | %d (%d worker%s) | %d | %d | %d | %d | %d |\n", t, n, w, (w>1 ? "s" : ""), r, c, f, p, b}'
    done
    ;;
coverage)
    # The corpus replayed once (-runs=0) with -print_coverage=1: the functions of the workspace
    # it runs, per source folder (a generic function once per instantiation), and their edges.
    # Under ASan every checked access adds a never-taken report edge, so edge shares read low;
    # the function share is the one to compare. The uncovered ones: $LOGS/<target>.coverage.txt
    t="$2"
    ASAN_OPTIONS=detect_stack_use_after_return=0 "$BIN/fuzz_$t" -runs=0 -print_coverage=1 \
        "$TARGET/fuzz/corpus/$t" >"$LOGS/$t.coverage.txt" 2>&1
    echo "| folder (fuzz_$t corpus) | functions run | of | % | edges run | of |"
    echo "|---|---|---|---|---|---|"
    grep -E '^(UN)?COVERED_FUNC' "$LOGS/$t.coverage.txt" | grep -F " $ROOT/" |
        sed -E "s#^(UN)?COVERED_FUNC: .* edges: ([0-9]+)/([0-9]+) .* $ROOT/(.*)/[^/]+\.rs:[0-9]+\$#\4 \1x \2 \3#" |
        awk '{n[$1]++; if ($2 == "x") f[$1]++; c[$1]+=$3; e[$1]+=$4}
             END {for (d in n) printf "| %s | %d | %d | %.0f | %d | %d |\n", d, f[d], n[d], 100*f[d]/n[d], c[d], e[d]}' |
        sort
    ;;
*)
    sed -n '2,20p' "$0"
    exit 2
    ;;
esac
