"""Shared fixtures: the Rust CLI to compare against, and a helper that runs it."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    """The `aiauv` binary (AIAUV_CLI, else the workspace's debug build)."""
    exe = os.environ.get("AIAUV_CLI") or str(ROOT / "target" / "debug" / "aiauv")
    assert os.path.exists(exe), f"the CLI is not built: {exe} (cargo build -p aiauv-cli)"
    return exe


def cli_run(cli: str, scenario, out: pathlib.Path):
    """Runs `aiauv run` on a built-in name or a Scenario (written to a file); returns the CSV
    header, the CSV values and the summary."""
    if not isinstance(scenario, str):
        path = out / "scenario.toml"
        path.write_text(scenario.to_toml())
        scenario = str(path)
    # The CLI writes only into a new directory (or one of its own runs of the same scenario).
    out = out / "run"
    subprocess.run(
        [cli, "run", scenario, "--out", str(out), "--no-figures"],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    with open(out / "trajectory.csv") as f:
        header = f.readline().strip().split(",")
    values = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1, ndmin=2)
    summary = json.loads((out / "summary.json").read_text())
    return header, values, summary
