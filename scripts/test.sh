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
start=$SECONDS
cargo test --workspace
echo "test.sh: cargo test $((SECONDS - start)) s"
# The CLI of the checks below: the optimised test profile, whose build `cargo test` just made
# (a `dev` build would compile every workspace crate again, unoptimised).
cargo build -q -p aiauv-cli --profile test
"$PY" scripts/check_pinocchio.py target/debug/aiauv
"$PY" scripts/check_pinocchio.py target/debug/aiauv scenarios/four-link.toml
bash scripts/test-slurm.sh target/debug/aiauv
start=$SECONDS
bash scripts/test-python.sh
echo "test-python.sh: $((SECONDS - start)) s"
# The HTML report in headless Chromium and the MJCF export in MuJoCo.
bash scripts/test-report.sh
