"""The plant's rigid limit against Pinocchio (CRBA and ABA on the URDF the plant exports, with
a free-flyer root), from Python, at seeded random states.

Measured worst relative errors over 100 states: mass matrix 6.7e-16, forward dynamics 1.7e-13
(paper vehicle); the tolerances, 1e-13 and 1e-11, are ~150x and ~60x above.
"""

import numpy as np
import pinocchio as pin
import pytest

import aiauv

TOL_M = 1e-13
TOL_A = 1e-11


def random_state(rng, n):
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    q = rng.uniform(-1.5, 1.5, size=n)
    zeta = rng.normal(size=6 + n)
    tau = 10.0 * rng.normal(size=6 + n)
    p = rng.normal(size=3)
    return p, quat, q, zeta, tau


@pytest.mark.parametrize("case", ["paper-case2", "paper-case1"])
def test_rigid_limit_matches_pinocchio(case):
    plant = aiauv.Plant(aiauv.Scenario.builtin(case), rigid=True)
    model = pin.buildModelFromXML(plant.urdf(), pin.JointModelFreeFlyer())
    model.gravity.setZero()
    data = model.createData()
    assert model.nv == plant.dof == 6 + plant.n
    rng = np.random.default_rng(7)
    worst_m = worst_a = 0.0
    for _ in range(100):
        p, quat, q, zeta, tau = random_state(rng, plant.n)
        w, x, y, z = quat
        q_pin = np.concatenate([p, [x, y, z, w], q])
        m_pin = pin.crba(model, data, q_pin).copy()
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        m = plant.mass_matrix(q)
        worst_m = max(worst_m, np.abs(m - m_pin).max() / np.abs(m_pin).max())
        a_pin = pin.aba(model, data, q_pin, zeta, tau).copy()
        a = plant.forward_dynamics(q, zeta, tau, orientation=quat)
        worst_a = max(worst_a, np.abs(a - a_pin).max() / max(1.0, np.abs(a_pin).max()))
    print(f"{case}: worst relative error M {worst_m:.1e}, forward dynamics {worst_a:.1e}")
    assert worst_m < TOL_M and worst_a < TOL_A


def test_full_model_is_not_the_rigid_limit():
    """Added mass, drag and restoring forces are on outside the rigid limit (so the check above
    is not vacuous)."""
    s = aiauv.Scenario.builtin("paper-case2")
    rigid, full = aiauv.Plant(s, rigid=True), aiauv.Plant(s)
    q = np.full(8, 0.3)
    assert np.abs(full.mass_matrix(q) - rigid.mass_matrix(q)).max() > 1.0
