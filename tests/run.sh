#!/usr/bin/env bash
# Every test of the project, the one command a new user (and CI, through .ci/run) runs:
#   bash tests/run.sh
# 1. installs the Debian packages the tests need, if missing (apt-get update once, only then)
# 2. creates tests/.venv with tests/requirements.txt (reused while the requirements are unchanged)
# 3. packages the FMUs into dist/ (`hydroarm package --out dist`): linux64 portable to glibc 2.17
#    (cargo-zigbuild + ziglang from the venv) and win64 (rustup target x86_64-pc-windows-gnu,
#    installed here if missing, and Debian's mingw-w64), both required;
#    then builds the hydraulic circuit FMU with pythonfmu and the three-FMU SSP
#    (tools/hydraulic_circuit/build.sh, `hydroarm ssp`)
# 4. cargo test --workspace --release; cargo fmt --check and cargo clippy -D warnings
# 5. tests/fmi-import (its own workspace: it needs libclang): the `fmi`-crate importer on
#    dist/*.fmu and the signature checks against the standard's header (fmi-sys)
# 5b. tests/fuzz/run.sh (nightly toolchain, else skipped): the libFuzzer targets of the three FMUs
#    with AddressSanitizer, 60 s each ($HYDROARM_FUZZ_SECONDS), and the FMU libraries with ASan
# 6. pytest tests/python: fmpy + fmutool conformance, misuse matrix through the C ABI, the same
#    matrix under valgrind memcheck and under ASan, eight concurrent instances, the
#    co-simulation harness, the win64 DLLs under wine (matrix, threads, plant + controller =
#    Linux), the glibc 2.17 check,
#    hydroarm-sweep on a 2-worker Dask LocalCluster (tools/sweep)
# Works non-interactively (CI=true, no stdin). Exits non-zero if any stage fails.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export HYDROARM_DIST="$ROOT/dist"
# every platform must be packaged and tested: a missing toolchain fails instead of skipping
export HYDROARM_REQUIRE_PLATFORMS=1
exec </dev/null

T0=$(date +%s)
declare -a SUMMARY=()
NPASS=0
NFAIL=0
# run_stage NAME CMD...: runs every stage even after a failure, so that one run reports all
run_stage() {
    local name="$1"; shift
    local ts rc
    ts=$(date +%s)
    echo
    echo "=== [$name] $(date -u +%H:%M:%S)"
    ( set -e; "$@" )   # not in a conditional context: set -e holds inside the stage
    rc=$?
    if [ "$rc" -eq 0 ]; then
        NPASS=$((NPASS + 1))
        SUMMARY+=("$(printf '%-20s ok      %4ds' "$name" $(( $(date +%s) - ts )))")
    else
        NFAIL=$((NFAIL + 1))
        SUMMARY+=("$(printf '%-20s FAILED  %4ds  (exit %d)' "$name" $(( $(date +%s) - ts )) "$rc")")
    fi
    return "$rc"
}
summary() {
    echo
    echo "=== summary (total $(( $(date +%s) - T0 ))s)"
    for l in "${SUMMARY[@]}"; do echo "  $l"; done
    if [ "$NFAIL" -eq 0 ]; then echo "tests/run.sh: all stages passed"; else echo "tests/run.sh: FAILED"; fi
    echo "stages: $NPASS passed, $NFAIL failed"
}

# ---------------------------------------------------------------- 1. system packages
debian_packages() {
    local missing=()
    have_pkg() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
    command -v gcc >/dev/null || missing+=(gcc libc6-dev)
    command -v valgrind >/dev/null || missing+=(valgrind)
    # bindgen (fmi-sys, used by tests/fmi-import: the `fmi` importer and the signature checks) needs libclang
    have_pkg libclang-dev || ls /usr/lib/llvm-*/lib/libclang.so >/dev/null 2>&1 || missing+=(libclang-dev)
    command -v python3 >/dev/null || missing+=(python3)
    # the win64 DLLs: mingw-w64 links them (and the test driver), wine64 runs them
    command -v x86_64-w64-mingw32-gcc >/dev/null || missing+=(gcc-mingw-w64-x86-64)
    have_pkg wine64 || missing+=(wine64)
    # the SSP schema check (tests/python/test_ssp_schema.py)
    command -v xmllint >/dev/null || missing+=(libxml2-utils)
    python3 -c 'import venv, ensurepip' 2>/dev/null || missing+=(python3-venv)
    if [ "${#missing[@]}" -eq 0 ]; then
        echo "all present (gcc, valgrind, libclang, python3 venv, mingw-w64, wine64, xmllint)"
        return 0
    fi
    echo "installing: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo -n"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# ---------------------------------------------------------------- 2. python venv
VENV="$ROOT/tests/.venv"
python_venv() {
    local req="$ROOT/tests/requirements.txt" stamp="$VENV/.requirements.sha256" want
    local sweep="$ROOT/tools/sweep"   # hydroarm-sweep, installed editable: its metadata counts too
    want="$( (cat "$req" "$sweep/pyproject.toml"; python3 --version) | sha256sum | cut -d' ' -f1)"
    if [ -x "$VENV/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
        echo "reusing $VENV (requirements unchanged)"
        return 0
    fi
    rm -rf "$VENV"
    python3 -m venv "$VENV"
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check --no-input -r "$req"
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check --no-input --no-deps -e "$sweep"
    echo "$want" >"$stamp"
}

# ---------------------------------------------------------------- 3. package the FMUs
package_fmus() {
    local win=x86_64-pc-windows-gnu
    rustup target list --installed | grep -qx "$win" || rustup target add "$win"
    rm -rf "$HYDROARM_DIST"
    # cargo-zigbuild and zig (ziglang) come from the venv
    PATH="$VENV/bin:$PATH" cargo run --release --bin hydroarm -- package --out "$HYDROARM_DIST" \
        --linux portable --win64 yes
    ls -l "$HYDROARM_DIST"/*.fmu
}

# ---------------------------------------------------------------- 3b. the hydraulic circuit FMU
# dist/hydraulic_circuit.fmu by pythonfmu (tools/hydraulic_circuit), then the SSP systems again
# with it: dist/hydroarm_hydraulic.ssp (plant + controller + circuit).
circuit_fmu() {
    bash "$ROOT/tools/hydraulic_circuit/build.sh" "$VENV/bin/python" "$HYDROARM_DIST"
    cargo run --release --bin hydroarm -- ssp --dir "$HYDROARM_DIST"
}

# ---------------------------------------------------------------- 4. Rust tests
rust_tests() { cargo test --workspace --release --no-fail-fast; }

# ---------------------------------------------------------------- 4b. formatting and lints
# rustfmt.toml's style and clippy's lints as errors, on the workspace and on tests/fmi-import.
style() {
    cargo fmt --version >/dev/null 2>&1 || rustup component add rustfmt
    cargo clippy --version >/dev/null 2>&1 || rustup component add clippy
    cargo fmt --all --check
    (cd "$ROOT/tests/fmi-import" && cargo fmt --check)
    cargo clippy --workspace --all-targets --release -- -D warnings
    cargo clippy --release --all-targets --manifest-path "$ROOT/tests/fmi-import/Cargo.toml" \
        --target-dir "${CARGO_TARGET_DIR:-$ROOT/target}" -- -D warnings
}

# ---------------------------------------------------------------- 5. fmi-crate importer
# Outside the workspace (fmi-sys needs libclang), built in the workspace's target directory;
# it reads $HYDROARM_DIST, packaged above.
fmi_import_tests() {
    cargo test --release --no-fail-fast --manifest-path "$ROOT/tests/fmi-import/Cargo.toml" \
        --target-dir "${CARGO_TARGET_DIR:-$ROOT/target}"
}

# ---------------------------------------------------------------- 5b. fuzzing
fuzz_tests() { bash "$ROOT/tests/fuzz/run.sh"; }

# ---------------------------------------------------------------- 6. Python harness
python_tests() {
    local rc=0
    PATH="$VENV/bin:$PATH" "$VENV/bin/python" -m pytest -c "$ROOT/tests/pytest.ini" --rootdir "$ROOT/tests" \
        -p no:cacheprovider || rc=$?
    if [ "$rc" -eq 5 ]; then
        echo "pytest collected no test: that is a failure" >&2
        return 1
    fi
    return "$rc"
}

set +e
run_stage "debian packages" debian_packages
run_stage "python venv" python_venv
venv_rc=$?
run_stage "hydroarm package" package_fmus
if [ "$venv_rc" -eq 0 ]; then run_stage "circuit fmu" circuit_fmu; else NFAIL=$((NFAIL + 1)); fi
run_stage "cargo test" rust_tests
run_stage "fmt + clippy" style
run_stage "fmi-import" fmi_import_tests
run_stage "fuzz" fuzz_tests
# the FMU libraries built with ASan by the fuzz stage, for the misuse matrix under ASan
ASAN_LIBS="${CARGO_TARGET_DIR:-$ROOT/target}/fuzz/x86_64-unknown-linux-gnu/release/deps"
[ -f "$ASAN_LIBS/libhydroarm_plant.so" ] && export HYDROARM_ASAN_LIBS="$ASAN_LIBS"
if [ "$venv_rc" -eq 0 ]; then run_stage "pytest" python_tests; else NFAIL=$((NFAIL + 1)); fi
summary
[ "$NFAIL" -eq 0 ]
