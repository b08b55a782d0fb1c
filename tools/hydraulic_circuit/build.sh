#!/usr/bin/env bash
# Build dist/hydraulic_circuit.fmu with pythonfmu (tests/requirements.txt pins it):
#   bash tools/hydraulic_circuit/build.sh [PYTHON] [OUT_DIR]
# PYTHON defaults to tests/.venv/bin/python, OUT_DIR to $HYDROARM_DIST or dist/. The FMU embeds
# the Python interpreter that loads it (libpython3.x.so, shared): it runs inside a Python
# process that has pythonfmu importable (fmpy, libcosimpy in tests/.venv).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
py="${1:-$root/tests/.venv/bin/python}"
out="${2:-${HYDROARM_DIST:-$root/dist}}"
mkdir -p "$out"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# pythonfmu names the archive after the model class's modelName (hydraulic_circuit).
(cd "$here" && "$py" -m pythonfmu build -f hydroarm_hydraulic_circuit.py hydroarm_hydraulics.py -d "$tmp" --no-external-tool)
mv "$tmp/hydraulic_circuit.fmu" "$out/hydraulic_circuit.fmu"
echo "$out/hydraulic_circuit.fmu"
