"""A sweep from Python is the CLI's sweep: the same rows (every column but the wall time), the
same aggregate; a bad study raises SweepError naming the parameter."""

import csv
import json
import math
import subprocess

import pytest

import aiauv

STUDY = """
name = "py-sweep"
base = "paper-case2"
samples = 3
seed = 4
[set]
"simulation.t_end" = 2.0
[[param]]
path = "plant.inertia_estimate"
uniform = [0.3, 1.7]
[[param]]
path = "barriers.link_shape"
choice = ["sphere", "capsule"]
[[param]]
path = "weights.beta_c"
grid = [0.01, 0.03]
"""


def test_sweep_matches_the_cli(cli, tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    r = aiauv.sweep(str(study), str(tmp_path / "py"))
    subprocess.run(
        [cli, "--quiet", "sweep", str(study), "--out", str(tmp_path / "cli")],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    with open(tmp_path / "cli" / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    table = r["table"]
    assert len(rows) == 6 and len(table["run"]) == 6
    assert list(table) == list(rows[0])
    for name, values in table.items():
        if name == "wall_time_s":
            continue
        for k, row in enumerate(rows):
            v, text = values[k], row[name]
            if isinstance(values, list):
                assert (v or "") == text, f"{name}[{k}]: {v!r} vs {text!r}"
            elif text == "":
                assert math.isnan(v), f"{name}[{k}]"
            elif text in ("true", "false"):
                assert v == (text == "true"), f"{name}[{k}]"
            else:
                # The CSV holds round-trip decimals: the values are the same doubles.
                assert v == float(text), f"{name}[{k}]: {v} vs {text}"
    cli_agg = json.loads((tmp_path / "cli" / "aggregate.json").read_text())
    assert r["aggregate"] == cli_agg
    assert table["status"] == ["completed"] * 6
    assert any(p.endswith("runs.csv") for p in r["files"])


def test_a_bad_study_raises_sweep_error(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(STUDY.replace("0.3, 1.7", "-0.3, 1.7"))
    with pytest.raises(aiauv.SweepError, match="plant.inertia_estimate"):
        aiauv.sweep(str(study), str(tmp_path / "out"))
    with pytest.raises(aiauv.SweepError, match="shard"):
        aiauv.sweep(str(study), str(tmp_path / "out"), shard="3/2")
    assert isinstance(aiauv.SweepError("x"), aiauv.AiauvError)
