#!/usr/bin/env bash
# Every test: the Rust workspace, then the conformance of our rigid-body dynamics with Pinocchio
# (installed from PyPI here; the check fails, never skips, if it cannot run). Every Python check
# runs in the virtual environment scripts/python-env.sh makes (target/venv), never in the
# system's Python.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/python-env.sh
pip_install pin numpy
command -v g++ >/dev/null || { apt-get update -q && apt-get install -y -q g++; }  # the C ABI tests from C++ (aiauv-capi/tests/cpp.rs)
cargo test --workspace
cargo build -q -p aiauv-cli
"$PY" scripts/check_pinocchio.py target/debug/aiauv
"$PY" scripts/check_pinocchio.py target/debug/aiauv scenarios/four-link.toml
bash scripts/test-slurm.sh target/debug/aiauv
bash scripts/test-python.sh
# The HTML report in headless Chromium and the MJCF export in MuJoCo.
bash scripts/test-report.sh
