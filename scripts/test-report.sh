#!/usr/bin/env bash
# The HTML report in a real browser and the MJCF export in MuJoCo: installs Debian's chromium and
# the PyPI packages (playwright, mujoco, numpy), builds the CLI, runs `paper-case2`,
# `obstacle-pipe` and `tip-beside-pipe`, opens each report.html in headless Chromium
# (scripts/check_report.py), and compares MuJoCo's mass matrix of the exported MJCF with ours
# (scripts/check_mujoco.py). Every check fails, never skips, when a tool is missing. The Python
# packages go into the virtual environment of scripts/python-env.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/python-env.sh
start=$SECONDS
if ! command -v chromium >/dev/null; then
    if [ "$(id -u)" = 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    else
        sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    fi
fi
pip_install playwright mujoco numpy
# The optimised test profile shares its build with `cargo test` (the ξ(0) search of
# obstacle-pipe takes minutes unoptimised).
cargo build -q -p aiauv-cli --profile test
bin=target/debug/aiauv
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for case in paper-case2 obstacle-pipe tip-beside-pipe; do
    "$bin" run "$case" --out "$out/$case" >/dev/null
    "$PY" scripts/check_report.py "$out/$case"
done
# A run that stops on a contact still gets its report (exit code 1 expected).
rc=0; "$bin" run scenarios/obstacle-pipe-unsearched.toml --out "$out/stopped" >/dev/null 2>&1 || rc=$?
[ "$rc" = 1 ] || { echo "obstacle-pipe-unsearched: exit code $rc, expected 1"; exit 1; }
"$PY" scripts/check_report.py --stopped "$out/stopped"
"$PY" scripts/check_mujoco.py "$bin"
"$PY" scripts/check_mujoco.py "$bin" scenarios/four-link.toml
"$PY" scripts/check_mujoco.py "$bin" obstacle-pipe-filter
echo "test-report.sh: $((SECONDS - start)) s"
