#!/usr/bin/env bash
# Every test of the project, the one command a new user (and CI, through .ci/run) runs:
#   bash tests/run.sh
# 1. installs the Debian packages the tests need, if missing (apt-get update once, only then)
# 2. creates tests/.venv with tests/requirements.txt (reused while the requirements are unchanged)
# 3. packages the FMUs into dist/ (`hydroarm package --out dist`)
# 4. cargo test --workspace --release (includes the `fmi`-crate importer test on dist/*.fmu)
# 5. pytest tests/python: fmpy + fmutool conformance, misuse matrix through the C ABI, the same
#    matrix under valgrind memcheck, eight concurrent instances, the co-simulation harness
# Works non-interactively (CI=true, no stdin). Exits non-zero if any stage fails.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export HYDROARM_DIST="$ROOT/dist"
exec </dev/null

T0=$(date +%s)
declare -a SUMMARY=()
stage_start() { STAGE="$1"; TS=$(date +%s); echo; echo "=== [$STAGE] $(date -u +%H:%M:%S)"; }
stage_end() { SUMMARY+=("$(printf '%-28s ok   %4ds' "$STAGE" $(( $(date +%s) - TS )))"); }
on_exit() {
    local rc=$?
    echo
    echo "=== summary (total $(( $(date +%s) - T0 ))s)"
    for l in "${SUMMARY[@]}"; do echo "  $l"; done
    if [ "$rc" -ne 0 ]; then
        echo "  $(printf '%-28s FAILED (exit %d)' "${STAGE:-setup}" "$rc")"
        echo "tests/run.sh: FAILED"
        echo "stages: ${#SUMMARY[@]} passed, 1 failed"
    else
        echo "tests/run.sh: all stages passed"
        echo "stages: ${#SUMMARY[@]} passed, 0 failed"
    fi
}
trap on_exit EXIT

# ---------------------------------------------------------------- 1. system packages
stage_start "debian packages"
missing=()
have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
command -v gcc >/dev/null || missing+=(gcc libc6-dev)
command -v valgrind >/dev/null || missing+=(valgrind)
# bindgen (fmi-sys, used by the `fmi` importer crate) needs libclang
have_pkg libclang-dev || ls /usr/lib/llvm-*/lib/libclang.so >/dev/null 2>&1 || missing+=(libclang-dev)
command -v python3 >/dev/null || missing+=(python3)
python3 -c 'import venv, ensurepip' 2>/dev/null || missing+=(python3-venv)
if [ "${#missing[@]}" -gt 0 ]; then
    echo "installing: ${missing[*]}"
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo -n"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
    echo "all present (gcc, valgrind, libclang, python3 venv)"
fi
stage_end

# ---------------------------------------------------------------- 2. python venv
stage_start "python venv"
VENV="$ROOT/tests/.venv"
REQ="$ROOT/tests/requirements.txt"
STAMP="$VENV/.requirements.sha256"
want="$( (cat "$REQ"; python3 --version) | sha256sum | cut -d' ' -f1)"
if [ -x "$VENV/bin/python" ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ]; then
    echo "reusing $VENV (requirements unchanged)"
else
    rm -rf "$VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check --no-input -r "$REQ"
    echo "$want" >"$STAMP"
fi
PY="$VENV/bin/python"
export PATH="$VENV/bin:$PATH"
stage_end

# ---------------------------------------------------------------- 3. package the FMUs
stage_start "hydroarm package"
rm -rf "$HYDROARM_DIST"
cargo run --release --bin hydroarm -- package --out "$HYDROARM_DIST"
ls -l "$HYDROARM_DIST"/*.fmu
stage_end

# ---------------------------------------------------------------- 4. Rust tests
stage_start "cargo test"
cargo test --workspace --release
stage_end

# ---------------------------------------------------------------- 5. Python harness
stage_start "pytest"
set +e
"$PY" -m pytest -c "$ROOT/tests/pytest.ini" --rootdir "$ROOT/tests" -p no:cacheprovider
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
    echo "pytest collected no test: that is a failure" >&2
    exit 1
fi
[ "$rc" -eq 0 ] || exit "$rc"
stage_end
