"""A run from Python is the CLI's run: the same trajectory and the same summary.

The CLI writes every value with Rust's shortest round-trip formatting, so its CSV holds the
exact doubles and the comparison can be exact; measured: identical (0.0 difference) for the
paper's three cases, the case-2 variant and the sampled-data run. The tolerance 1e-12 is the
one the project promises.
"""

import math

import numpy as np
import pytest

import aiauv
from conftest import cli_run

TOL = 1e-12
# Wall-clock fields (at any depth) differ between any two runs.
VOLATILE = {"wall_time_s"}


def assert_same_values(a, b, path="summary"):
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), path
        for k in a:
            if k not in VOLATILE:
                assert_same_values(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same_values(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert a is not None and b is not None, path
        if math.isnan(a):
            assert math.isnan(b), path
        else:
            assert abs(a - b) <= TOL * max(1.0, abs(a)), f"{path}: {a} vs {b}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


def compare(cli, scenario, tmp_path):
    r = aiauv.run(scenario)
    header, values, summary = cli_run(cli, scenario, tmp_path)
    assert r.columns == header
    assert r.array.shape == values.shape
    both_nan = np.isnan(r.array) & np.isnan(values)
    diff = np.where(both_nan, 0.0, np.abs(r.array - values))
    worst = float(diff.max())
    assert worst <= TOL, f"largest difference {worst:e}"
    assert_same_values(r.summary, summary)
    return r, worst


@pytest.mark.parametrize("case", ["paper-case1", "paper-case2", "paper-case3"])
def test_paper_cases_equal_the_cli(cli, tmp_path, case):
    r, worst = compare(cli, case, tmp_path)
    assert r.stop_reason == "completed" and r.completed
    print(f"{case}: {len(r)} samples x {len(r.columns)} columns, largest difference {worst:e}")


def test_a_scenario_changed_from_python_runs_as_its_toml_in_the_cli(cli, tmp_path):
    s = aiauv.Scenario.builtin("paper-case2")
    s.set("plant.inertia_estimate", 0.7)
    s.set("simulation.t_end", 8.0)
    r, _ = compare(cli, s, tmp_path)
    assert r.summary["t_final"] == 8.0
    # The change took effect: the trajectory differs from case 2's.
    base = aiauv.run("paper-case2")
    n = len(r)
    assert np.abs(r["q2"] - base["q2"][:n]).max() > 1e-6


def test_the_sampled_data_run_equals_the_cli(cli, tmp_path):
    s = aiauv.Scenario.builtin("paper-case2")
    s.set("simulation.controller_rate", 500.0)
    s.set("simulation.t_end", 5.0)
    r, _ = compare(cli, s, tmp_path)
    assert r.summary["controller_calls"] == 2500


def test_trajectory_views_and_pandas():
    s = aiauv.Scenario.builtin("paper-case1")
    s.set("simulation.t_end", 1.0)
    r = aiauv.run(s)
    traj = r.trajectory
    assert list(traj) == r.columns
    # Columns are views into the one array: no copies.
    assert traj["q1"].base is not None
    assert np.shares_memory(traj["q1"], r.array)
    np.testing.assert_array_equal(traj["t"], r.array[:, 0])
    df = r.to_pandas()
    assert list(df.columns) == r.columns and len(df) == len(r) == 101
    np.testing.assert_array_equal(df["q3"].to_numpy(), r["q3"])
