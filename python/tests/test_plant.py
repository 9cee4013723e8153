"""The plant from Python: its feedback linearisation (41), its state layout and derivative."""

import numpy as np
import pytest

import aiauv


def test_feedback_torques_give_the_virtual_input_as_joint_accelerations():
    """With the exact model, (41) then the forward dynamics return v (measured worst 5e-13 over
    50 random states of the full model with added mass, drag and buoyancy; tolerance 1e-10)."""
    plant = aiauv.Plant(aiauv.Scenario.builtin("paper-case2"))
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(50):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        q = rng.uniform(-1.5, 1.5, size=8)
        zeta = rng.normal(size=14)
        v = rng.normal(size=8)
        tau_q = plant.feedback_torques(v, q, zeta, orientation=quat)
        tau = np.concatenate([np.zeros(6), tau_q])
        acc = plant.forward_dynamics(q, zeta, tau, orientation=quat)
        worst = max(worst, np.abs(acc[6:] - v).max())
    assert worst < 1e-10, worst


def test_an_estimate_does_not_linearise_exactly():
    plant = aiauv.Plant(aiauv.Scenario.builtin("paper-case2"))
    q, zeta, v = np.full(8, 0.2), np.full(14, 0.1), np.ones(8)
    tau = np.concatenate([np.zeros(6), plant.feedback_torques(v, q, zeta, inertia_estimate=0.5, drag_estimate=0.5)])
    acc = plant.forward_dynamics(q, zeta, tau)
    assert np.abs(acc[6:] - v).max() > 0.1


def test_mass_matrix_is_symmetric_positive_definite():
    plant = aiauv.Plant("paper-case2")
    m = plant.mass_matrix(np.linspace(-1.0, 1.0, 8))
    assert m.shape == (14, 14)
    np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-12)
    assert np.linalg.eigvalsh(m).min() > 0


def test_state_layout_and_derivative():
    plant = aiauv.Plant("paper-case2")
    assert plant.model == "aiauv" and plant.state_dim == 13 + 16
    names = plant.state_names
    assert names[:3] == ["base x", "base y", "base z"] and names[7] == "q1"
    y = plant.initial_state()
    assert y[3] == 1.0 and np.allclose(y[7:15], aiauv.Scenario.builtin("paper-case2").get("goal.q_initial"))
    dy = plant.derivative(y, np.zeros(8))
    # At rest the joint angles do not move yet; the applied torques are the command.
    np.testing.assert_array_equal(dy[7:15], np.zeros(8))
    np.testing.assert_array_equal(plant.applied_torques, np.zeros(8))
    di = aiauv.Plant("paper-case1")
    assert di.model == "double-integrator" and di.state_dim == 16
    a = np.arange(8.0)
    np.testing.assert_array_equal(di.derivative(di.initial_state(), a)[8:], a)
