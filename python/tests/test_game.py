"""The game controller alone (aiauv.h2hinf): design validation, P̄(ξ) of Lemma 1, strategies."""

import numpy as np
import pytest

import aiauv
from aiauv.h2hinf import Design, GameController


def r(d, n=1):
    return np.kron(np.array([[d, -1.0], [-1.0, d]]), np.eye(n))


def test_design_constants():
    d = Design(2, 1.2, 4.5, 1.5, 1.0, r(1.1, 2), r(1.2, 2))
    assert d.k == pytest.approx(1 + 1.44 - np.sqrt(1 + 1.2**4), abs=1e-15)
    assert d.a == pytest.approx(1 / (1 - 2 * d.k / 1.44), abs=1e-15)
    np.testing.assert_array_equal(d.r2, r(1.2, 2))
    assert aiauv.GAMMA_BOUND == pytest.approx(2 / np.sqrt(3), abs=1e-15)
    assert Design.from_scenario("paper-case1").gamma == 1.2


def test_pbar_solves_eq16_and_the_strategy_is_state_feedback_at_xi_equal_x():
    d = Design(2, 1.2, 4.5, 1.5, 1.0, r(1.1, 2), r(1.2, 2))
    q1 = np.diag([1.0, 2.0, 0.5, 0.3])
    q2 = np.diag([0.5, 0.4, 0.5, 0.5])
    g = GameController(d, q1, q2)
    x = np.array([0.3, -0.2, -0.1, 0.4])
    p = g.pbar(x)
    # Measured residuals ~1e-15; tolerance 1e-12.
    assert np.abs(p["residual_16a"]).max() < 1e-12 and np.abs(p["residual_16b"]).max() < 1e-12
    assert np.linalg.eigvalsh(p["p1"]).max() < 0 < np.linalg.eigvalsh(p["p2"]).min()
    out = g.evaluate(x, x)
    # With ξ = x: u* = -g2ᵀ P2 x (the R terms vanish), w* = -(1/γ²) g1ᵀ P1 x.
    np.testing.assert_allclose(out["u"], -(p["p2"] @ x)[2:], rtol=0, atol=1e-14)
    np.testing.assert_allclose(out["w"], -(p["p1"] @ x)[2:] / 1.44, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(g.u_star(x, x), out["u"])
    np.testing.assert_array_equal(g.xi_dot(x, x), out["xi_dot"])
    v1, v2 = g.values(x, x)
    assert v1 == pytest.approx(0.5 * x @ p["p1"] @ x, abs=1e-14)
    assert v2 == pytest.approx(0.5 * x @ p["p2"] @ x, abs=1e-14)
    cert = g.certificate(x, x)
    assert cert["v1"] == pytest.approx(v1, abs=1e-15) and cert["h1_sq"] == pytest.approx(x @ q1 @ x)


def test_barrier_weights_of_a_scenario():
    g = GameController.from_scenario("paper-case1")
    assert g.n == 8
    s = aiauv.Scenario.builtin("paper-case1")
    x = np.concatenate([np.array(s.get("goal.q_initial")) - np.array(s.get("goal.q_desired")), np.zeros(8)])
    w = g.weights_at(x)
    # Q211 = α + β^l g^l(q) + β^c g^c(q) (46): above α = 0.5 by the barriers, Q1 constant.
    np.testing.assert_array_equal(w["q1"], np.eye(16))
    assert np.diag(w["q2"])[:8].min() > 0.5 and np.all(np.diag(w["q2"])[8:] == 0.5)
    # Without the collision barrier, joint 1's weight grows as it nears its limit.
    s.set("weights.beta_c", 0.0)
    g_l = GameController.from_scenario(s)
    x_near = x.copy()
    x_near[0] += 0.5
    assert g_l.weights_at(x_near)["q2"][0, 0] > g_l.weights_at(x)["q2"][0, 0] > 0.5
    with pytest.raises(aiauv.DesignError, match="Q2 at joint 1 is not a finite positive semidefinite"):
        # ξ with a joint at its barrier's pole.
        xi = np.zeros(16)
        xi[0] = s.get("barriers.q_lim") - s.get("goal.q_desired")[0]
        g.evaluate(x, xi)
