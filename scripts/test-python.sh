#!/usr/bin/env bash
# The Python package: builds and installs it with pip (as a user would: `pip install ./python`,
# here into the virtual environment of scripts/python-env.sh),
# then runs its tests with pytest: agreement with the CLI, with Pinocchio, errors, the controller
# in a Python loop, benchmarks. Installs what it needs; fails, never skips, if something is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/python-env.sh
pip_install "maturin>=1.16,<2" pytest numpy pandas matplotlib pin
cargo fmt --manifest-path python/Cargo.toml -- --check
# Share the workspace's target directory, so that the crates' dependencies build once.
start=$SECONDS
CARGO_TARGET_DIR="$PWD/target" PATH="$AIAUV_VENV/bin:$PATH" pip_install --force-reinstall --no-deps ./python
echo "test-python.sh: the package built and installed in $((SECONDS - start)) s"
# The CLI the tests compare against (the optimised test profile, as `cargo test` builds it).
cargo build -q -p aiauv-cli --profile test
AIAUV_CLI="${AIAUV_CLI:-$PWD/target/debug/aiauv}" "$PY" -m pytest -q -s -p no:cacheprovider python/tests
# The examples run (without a display).
for ex in python/examples/*.py; do
  MPLBACKEND=Agg "$PY" "$ex" --quick
done
