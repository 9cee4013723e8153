"""The controller component in a loop written in Python around the plant reproduces the Rust
simulator's sampled-data run (`simulation.controller_rate`): the controller called every
period, its command held, the plant integrated in between with classical RK4.

Measured: largest difference 6.4e-14 (rad, rad/s, N·m) over 5 s of case 2 at 500 Hz (the
simulator samples through its Hermite interpolant at the step ends, and its step times add up
in another order); the tolerance 1e-12 is ~15x above, the project's promise.
"""

import numpy as np
import pytest

import aiauv

TOL = 1e-12


def sampled_case2():
    s = aiauv.Scenario.builtin("paper-case2")
    s.update(
        {
            "simulation.controller_rate": 500.0,
            "simulation.integrator": "rk4",
            "simulation.rk4_step": 1e-3,
            "simulation.t_end": 5.0,
        }
    )
    return s


def rk4_step(plant, y, u, h):
    k1 = plant.derivative(y, u)
    k2 = plant.derivative(y + h * (0.5 * k1), u)
    k3 = plant.derivative(y + h * (0.5 * k2), u)
    k4 = plant.derivative(y + h * (1.0 * k3), u)
    return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def python_loop(s, record_every):
    """The user's own loop: returns rows of (t, state, u*, ξ, command) at the output times."""
    ctrl, plant = aiauv.Controller(s), aiauv.Plant(s)
    period, h, t_end = ctrl.dt, s.get("simulation.rk4_step"), s.get("simulation.t_end")
    y = plant.initial_state()
    rows = []
    k = 0
    while k * period < t_end - 1e-12 * max(t_end, 1.0):
        t0, t1 = k * period, min((k + 1) * period, t_end)
        command = ctrl.update(t0, y)
        if k == 0:
            rows.append((0.0, y.copy(), ctrl.u_star, ctrl.xi, command))
        t = t0
        while t < t1:
            step = min(h, t1 - t)
            y = rk4_step(plant, y, command, step)
            t = t + step
        k += 1
        if k % record_every == 0:
            rows.append((t1, y.copy(), ctrl.u_star, ctrl.xi, command))
    return rows


def test_python_loop_reproduces_the_sampled_data_run():
    s = sampled_case2()
    r = aiauv.run(s)
    assert r.completed, r.error
    rows = python_loop(s, record_every=round(s.get("simulation.dt_out") * 500.0))
    assert len(rows) == len(r)
    n = 8
    worst = 0.0
    for i, (t, y, u, xi, command) in enumerate(rows):
        row = r.array[i]
        get = lambda name: row[r.columns.index(name)]
        assert abs(get("t") - t) <= 1e-12
        ours = np.concatenate([y[7:15], y[21:29], y[:3], y[3:7], u, xi, command])
        names = (
            [f"q{j + 1}" for j in range(n)]
            + [f"qdot{j + 1}" for j in range(n)]
            + ["base_x", "base_y", "base_z", "quat_w", "quat_x", "quat_y", "quat_z"]
            + [f"u{j + 1}" for j in range(n)]
            + [f"xi{j + 1}" for j in range(2 * n)]
            + [f"tau{j + 1}" for j in range(n)]
        )
        theirs = np.array([get(c) for c in names])
        worst = max(worst, float(np.abs(ours - theirs).max()))
    print(f"python loop vs sampled-data run: largest difference {worst:e} over {len(rows)} samples")
    assert worst <= TOL
    # The loop did real work: the joints moved towards q_d.
    assert abs(rows[-1][1][8] - rows[0][1][8]) > 0.5


def test_controller_telemetry():
    s = sampled_case2()
    ctrl = aiauv.Controller(s)
    assert ctrl.n == 8 and ctrl.drives_torques and abs(ctrl.dt - 0.002) < 1e-15
    y = ctrl.initial_state()
    xi0 = ctrl.xi.copy()
    np.testing.assert_array_equal(xi0, ctrl.xi0)
    tau = ctrl.update(0.0, y)
    np.testing.assert_array_equal(tau, ctrl.command)
    # No thrust in case 2, and no filter to steer it: one zero per thruster.
    np.testing.assert_array_equal(ctrl.thrust, np.zeros(7))
    # A plant takes the thrust a filter chose: saturated at max_force (50 N), kept, and felt.
    plant = aiauv.Plant(s)
    np.testing.assert_array_equal(plant.applied_thrust, np.zeros(7))
    bare = plant.derivative(y, tau)
    pushed = plant.derivative(y, tau, thrust=[80.0, 0, 0, 0, 0, 0, -10.0])
    np.testing.assert_array_equal(plant.applied_thrust, [50.0, 0, 0, 0, 0, 0, -10.0])
    assert np.abs(pushed - bare).max() > 1e-3
    np.testing.assert_array_equal(plant.derivative(y, tau), pushed)
    with pytest.raises(aiauv.ModelError):
        plant.derivative(y, tau, thrust=[1.0])
    # ξ advanced over dt from where it was evaluated.
    np.testing.assert_array_equal(ctrl.xi_evaluated, xi0)
    assert np.abs(ctrl.xi - xi0).max() > 0
    cert = ctrl.certificate()
    assert cert["hji1"] >= 0.0 and cert["hji2"] <= 0.0
    # The error state is q - q_d with q̇ = 0 at the start.
    q_d = np.array(s.get("goal.q_desired"))
    np.testing.assert_allclose(ctrl.error_state[:8], ctrl.q_initial - q_d, rtol=0, atol=1e-15)
    # The same measurement passed quantity by quantity gives the same command.
    other = aiauv.Controller(s, xi0=xi0)
    tau2 = other.update_measured(0.0, y[7:15], y[21:29], base_orientation=y[3:7])
    np.testing.assert_array_equal(tau, tau2)
    # The game controller of the component evaluates the same strategy at (x, ξ).
    game = other.game()
    np.testing.assert_allclose(game.u_star(other.error_state, xi0), other.u_star, rtol=0, atol=1e-12)
    m = ctrl.margins()
    assert len(m["pair_clearance"]) == 6 and m["pair_clearance"].min() > 0
    # A copy is independent.
    c2 = ctrl.copy()
    c2.update(0.002, y)
    assert np.abs(c2.xi - ctrl.xi).max() > 0
