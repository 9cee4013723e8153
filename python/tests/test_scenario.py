"""Scenarios from Python: built-ins, TOML in and out, fields by dotted path."""

import copy

import numpy as np

import aiauv


def test_builtins_and_round_trips(tmp_path):
    names = aiauv.Scenario.builtins()
    assert "paper-case2" in names and len(names) >= 9
    for name in names:
        s = aiauv.Scenario.builtin(name)
        assert s.name == name and s.description
        assert aiauv.Scenario.from_toml(s.to_toml()) == s
    path = tmp_path / "case2.toml"
    path.write_text(aiauv.Scenario.builtin("paper-case2").to_toml())
    assert aiauv.Scenario.from_file(path) == aiauv.Scenario.builtin("paper-case2")
    assert aiauv.Scenario.from_file(str(path)).name == "paper-case2"


def test_get_and_set_by_path():
    s = aiauv.Scenario.builtin("paper-case2")
    assert s.get("controller.gamma") == 1.2
    assert s.get("vehicle.thrusters[0].max_force") == 50.0
    assert s.get("controller.r1") == [[1.1, -1.0], [-1.0, 1.1]]
    s.set("plant.inertia_estimate", 0.7)
    s.set("goal.q_initial[1]", 0.25)
    s.set("vehicle.thrusters[2].max_force", 80)  # an int where a float is expected
    s.set("controller.r2", np.array([[1.3, -1.0], [-1.0, 1.3]]))
    assert s.get("plant.inertia_estimate") == 0.7
    assert s.get("goal.q_initial")[1] == 0.25
    assert s.get("vehicle.thrusters[2].max_force") == 80.0
    assert s.get("controller.r2")[0][0] == 1.3
    s.validate()
    # An optional field: set, read, unset.
    s.set("simulation.controller_rate", 200.0)
    assert s.get("simulation.controller_rate") == 200.0
    s.set("simulation.controller_rate", None)
    assert s.get("simulation.controller_rate", "unset") == "unset"
    # The changes are in the TOML the CLI would run.
    t = aiauv.Scenario.from_toml(s.to_toml())
    assert t == s and t.get("plant.inertia_estimate") == 0.7
    d = s.to_dict()
    assert d["plant"]["inertia_estimate"] == 0.7 and d["goal"]["q_initial"][1] == 0.25


def test_copies_are_independent():
    s = aiauv.Scenario.builtin("paper-case1")
    for c in (s.copy(), copy.copy(s), copy.deepcopy(s)):
        c.set("controller.gamma", 1.5)
        assert s.get("controller.gamma") == 1.2 and c != s
    b = s.baseline()
    assert b.get("weights.beta_l") == 0.0 and s.get("weights.beta_l") == 0.1
    s.update({"controller.gamma": 1.4, "controller.kappa": 2.0})
    assert (s.get("controller.gamma"), s.get("controller.kappa")) == (1.4, 2.0)
