"""Every exception type on bad input, with the Rust messages (field, value, valid range), and
never a Rust panic (pyo3's PanicException) whatever the input."""

import math

import numpy as np
import pytest

import aiauv
from aiauv.h2hinf import Design, GameController


def test_hierarchy():
    for e in [
        aiauv.ScenarioError,
        aiauv.SearchError,
        aiauv.DesignError,
        aiauv.ControlError,
        aiauv.ModelError,
        aiauv.SimulationError,
    ]:
        assert issubclass(e, aiauv.AiauvError) and issubclass(e, Exception)


def test_scenario_errors():
    with pytest.raises(aiauv.ScenarioError, match="built-in scenarios: paper-case1"):
        aiauv.Scenario.builtin("paper-case9")
    with pytest.raises(aiauv.ScenarioError, match="not valid"):
        aiauv.Scenario.from_toml("name = ")
    with pytest.raises(FileNotFoundError, match="no-such.toml"):
        aiauv.Scenario.from_file("/no-such.toml")
    s = aiauv.Scenario.builtin("paper-case2")
    with pytest.raises(aiauv.ScenarioError, match="unknown field `inertia_estimat`"):
        s.set("plant.inertia_estimat", 0.7)
    with pytest.raises(aiauv.ScenarioError, match="expected f64"):
        s.set("plant.inertia_estimate", "much")
    with pytest.raises(aiauv.ScenarioError, match="index 8 is out of range"):
        s.set("goal.q_initial[8]", 0.0)
    with pytest.raises(aiauv.ScenarioError, match="malformed"):
        s.get("goal..q_initial")
    with pytest.raises(aiauv.ScenarioError, match="no field simulation.controller_rate"):
        s.get("simulation.controller_rate")
    assert s.get("simulation.controller_rate", None) is None
    # A refused set leaves the scenario unchanged.
    assert s.get("plant.inertia_estimate") == 0.5
    with pytest.raises(aiauv.ScenarioError):
        s.update({"plant.inertia_estimate": 0.9, "plant.nope": 1})
    assert s.get("plant.inertia_estimate") == 0.5
    # Ranges are checked by validate() and run(), every problem listed with field and range.
    s.set("controller.gamma", 1.1)
    s.set("simulation.t_end", -1.0)
    for call in (s.validate, lambda: aiauv.run(s), lambda: aiauv.Controller(s), lambda: aiauv.Plant(s)):
        with pytest.raises(aiauv.ScenarioError) as e:
            call()
        msg = str(e.value)
        assert "controller.gamma" in msg and "1.154701" in msg and "simulation.t_end" in msg
    with pytest.raises(TypeError):
        aiauv.run(42)


def test_search_error():
    s = aiauv.Scenario.builtin("paper-case1")
    s.set("barriers.link_shape", "capsule")
    s.set(
        "obstacles",
        [
            {
                "name": "ball",
                "weight": 1.0,
                "shape": {"kind": "sphere", "centre": [0.32, 1.0, 0.0], "radius": 0.08},
                "motion": {"kind": "static"},
            }
        ],
    )
    s.set("xi.predict_horizon", 5.0)
    s.set("xi.search_max_evaluations", 1)
    with pytest.raises(aiauv.SearchError, match='obstacle "ball"'):
        aiauv.run(s)
    with pytest.raises(aiauv.SearchError):
        aiauv.Controller(s)


def test_design_errors():
    r = lambda d: np.array([[d, -1.0], [-1.0, d]])
    with pytest.raises(aiauv.DesignError, match=r"gamma = 1.1 is too small"):
        Design(1, 1.1, 4.5, 1.5, 1.0, r(1.1), r(1.2))
    with pytest.raises(aiauv.DesignError, match="kappa = -1"):
        Design(1, 1.2, 4.5, 1.5, -1.0, r(1.1), r(1.2))
    with pytest.raises(aiauv.DesignError, match="R2 - R1"):
        Design(1, 1.2, 4.5, 1.5, 1.0, r(1.2), r(1.1))
    with pytest.raises(aiauv.DesignError, match="R1 \\(rows\\) has 3 entries where 2"):
        Design(1, 1.2, 4.5, 1.5, 1.0, np.eye(3), r(1.2))
    d = Design(2, 1.2, 4.5, 1.5, 1.0, np.kron(r(1.1), np.eye(2)), np.kron(r(1.2), np.eye(2)))
    coupled = np.eye(4)
    coupled[0, 1] = coupled[1, 0] = 0.1
    with pytest.raises(aiauv.DesignError, match="couples two different joints"):
        GameController(d, coupled, np.eye(4))
    with pytest.raises(aiauv.DesignError, match="Assumption 2"):
        big = np.eye(4)
        big[0, 2] = big[2, 0] = 3.0
        GameController(d, np.eye(4), big).evaluate(np.zeros(4), np.zeros(4))
    g = GameController(d, np.eye(4), np.eye(4))
    with pytest.raises(aiauv.DesignError, match="has 3 entries where 4"):
        g.evaluate(np.zeros(3), np.zeros(4))
    with pytest.raises(aiauv.DesignError):
        g.pbar(np.zeros(5))


def test_control_errors():
    s = aiauv.Scenario.builtin("paper-case2")
    ctrl = aiauv.Controller(s)
    y = ctrl.initial_state()
    with pytest.raises(aiauv.ControlError, match="state has 3 entries where 29"):
        ctrl.update(0.0, y[:3])
    bad = y.copy()
    bad[8] = math.nan
    with pytest.raises(aiauv.ControlError, match="not a finite number"):
        ctrl.update(0.0, bad)
    zero_quat = y.copy()
    zero_quat[3:7] = 0.0
    with pytest.raises(aiauv.ControlError, match="unit quaternion"):
        ctrl.update(0.0, zero_quat)
    with pytest.raises(aiauv.ControlError, match="base_twist has 2 entries where 6"):
        ctrl.update_measured(0.0, y[7:15], y[21:29], base_twist=[0.0, 0.0])
    with pytest.raises(aiauv.ControlError, match="where 16"):
        ctrl.set_xi(np.zeros(3))
    # ξ was left unchanged by the refusals.
    np.testing.assert_array_equal(ctrl.xi, ctrl.xi0)
    with pytest.raises(aiauv.ControlError, match="xi0 has 2 entries where 16"):
        aiauv.Controller(s, xi0=[0.0, 0.0])


def test_model_errors():
    plant = aiauv.Plant("paper-case2")
    with pytest.raises(aiauv.ModelError, match="q has 7 entries where 8"):
        plant.mass_matrix(np.zeros(7))
    with pytest.raises(aiauv.ModelError, match="tau has 3 entries where 14"):
        plant.forward_dynamics(np.zeros(8), np.zeros(14), np.zeros(3))
    with pytest.raises(aiauv.ModelError, match="unit quaternion"):
        plant.forward_dynamics(np.zeros(8), np.zeros(14), np.zeros(14), orientation=[0, 0, 0, 0])
    with pytest.raises(aiauv.ModelError, match="command has 2 entries where 8"):
        plant.derivative(plant.initial_state(), np.zeros(2))
    with pytest.raises(aiauv.ModelError, match=r"zeta\[2\] = NaN is not a finite number"):
        z = np.zeros(14)
        z[2] = math.nan
        plant.feedback_torques(np.zeros(8), np.zeros(8), z)
    with pytest.raises(aiauv.ModelError, match="inertia scale = -1"):
        plant.feedback_torques(np.zeros(8), np.zeros(8), np.zeros(14), inertia_estimate=-1.0)
    with pytest.raises(aiauv.ModelError, match="thrust has 2 entries where 7"):
        plant.feedback_torques(np.zeros(8), np.zeros(8), np.zeros(14), thrust=[1.0, 2.0])


def test_time_and_overflow_are_errors_not_numbers():
    """A controller refuses t = NaN and time running backwards (a reset with set_xi allows it
    again); the plant refuses a state so large that its derivative overflows."""
    s = aiauv.Scenario.builtin("paper-case2")
    ctrl, plant = aiauv.Controller(s), aiauv.Plant(s)
    y = ctrl.initial_state()
    with pytest.raises(aiauv.ControlError, match=r"t = NaN s is invalid: a finite time"):
        ctrl.update(math.nan, y)
    ctrl.update(0.01, y)
    with pytest.raises(aiauv.ControlError, match=r"t = 0.005 s is invalid.*last update's \(0.01 s\)"):
        ctrl.update(0.005, y)
    ctrl.set_xi(ctrl.xi0)
    ctrl.update(0.0, y)
    big = plant.initial_state()
    big[7 + 8] = 1e300
    with pytest.raises(aiauv.ModelError, match=r"the derivative .* is not finite: .*v_x = 1e300"):
        plant.derivative(big, np.zeros(8))
    with pytest.raises(aiauv.ModelError, match=r"state\[3\] \(quaternion\[0\]\) = NaN is not finite"):
        bad = plant.initial_state()
        bad[3] = math.nan
        plant.derivative(bad, np.zeros(8))


def test_simulation_error_from_an_early_stop():
    """Case 1 with a controller called at 20 Hz and 50 ξ substeps a period cannot follow ξ's
    stiff start: the run stops early with a typed reason (not an exception), and
    raise_for_status() raises it."""
    s = aiauv.Scenario.builtin("paper-case1")
    s.set("simulation.controller_rate", 20.0)
    s.set("simulation.xi_substeps", 50)
    r = aiauv.run(s)
    assert not r.completed and r.stop_reason == "loop-error" and r.stop_time == 0.0
    assert "call the controller faster" in r.error
    assert len(r) >= 1
    with pytest.raises(aiauv.SimulationError, match="call the controller faster"):
        r.raise_for_status()
    assert aiauv.run("paper-case1").raise_for_status().completed


def garbage():
    yield from [None, "x", 3, [], [math.nan] * 8, [math.inf] * 29, np.zeros(0), np.zeros((2, 2)), [1e308] * 29]
    yield from [np.full(n, v) for n in (1, 4, 8, 14, 16, 29) for v in (0.0, -1e300, math.nan)]


def test_no_input_panics():
    """Every method fed wrong sizes, NaN, infinities and wrong types raises an ordinary
    exception, never PanicException (which would mean a Rust panic)."""
    s = aiauv.Scenario.builtin("paper-case2")
    ctrl, plant = aiauv.Controller(s), aiauv.Plant(s)
    game = aiauv.h2hinf.GameController.from_scenario(s)
    calls = [
        lambda a: ctrl.update(0.0, a),
        lambda a: ctrl.update_measured(0.0, a, a),
        lambda a: ctrl.update_measured(0.0, np.zeros(8), np.zeros(8), a, a, a),
        lambda a: ctrl.set_xi(a),
        lambda a: plant.mass_matrix(a),
        lambda a: plant.derivative(a, a),
        lambda a: plant.derivative(plant.initial_state(), a),
        lambda a: plant.forward_dynamics(a, a, a),
        lambda a: plant.forward_dynamics(np.zeros(8), np.zeros(14), np.zeros(14), a),
        lambda a: plant.feedback_torques(a, a, a),
        lambda a: plant.initial_state(a, a),
        lambda a: game.evaluate(a, a),
        lambda a: game.certificate(a, a),
        lambda a: game.pbar(a),
        lambda a: game.weights_at(a),
        lambda a: game.values(a, a),
        lambda a: aiauv.h2hinf.Design(1, 1.2, 4.5, 1.5, 1.0, a, a),
        lambda a: s.copy().set("goal.q_initial", a),
    ]
    raised = 0
    for call in calls:
        for a in garbage():
            try:
                call(a)
            except (aiauv.AiauvError, TypeError, ValueError):
                raised += 1
            except BaseException as e:  # PanicException derives from BaseException
                pytest.fail(f"{type(e).__name__}: {e} for input {a!r}")
    assert raised > 200
