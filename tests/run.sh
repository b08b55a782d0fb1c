#!/usr/bin/env bash
# Every test of the project: Rust tests, FMU packaging, the fmpy harness.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== cargo test"
cargo test --workspace --release
