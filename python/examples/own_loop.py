"""The controller component in a simulator loop of your own.

The controller of case 2 is called at 500 Hz with the plant's state; its torques are held over
each period while a classical RK4 integrates the plant (this is the loop the Rust simulator
runs for `simulation.controller_rate`, and this script's samples equal its run). Replace
`plant.derivative` with your own simulator to try the controller on another model.

    python own_loop.py [--t-end 10]
"""

import argparse

import numpy as np

import aiauv


def rk4(f, y, h):
    k1 = f(y)
    k2 = f(y + h * (0.5 * k1))
    k3 = f(y + h * (0.5 * k2))
    k4 = f(y + h * (1.0 * k3))
    return y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--t-end", type=float, default=10.0)
    ap.add_argument("--quick", action="store_true", help="(for tests) 1 s only")
    args = ap.parse_args()
    t_end = 1.0 if args.quick else args.t_end

    s = aiauv.Scenario.builtin("paper-case2")
    s.set("simulation.controller_rate", 500.0)
    controller = aiauv.Controller(s)  # searches ξ(0) as a run would
    plant = aiauv.Plant(s)
    q_d = np.array(s.get("goal.q_desired"))

    y = plant.initial_state()
    dt, h = controller.dt, 1e-3
    steps = round(t_end / dt)
    for k in range(steps):
        tau = controller.update(k * dt, y)
        t, t1 = k * dt, (k + 1) * dt
        while t < t1:
            step = min(h, t1 - t)
            y = rk4(lambda x: plant.derivative(x, tau), y, step)
            t += step
        if k % round(1.0 / dt) == 0:
            cert = controller.certificate()
            err = np.linalg.norm(y[7:15] - q_d)
            print(f"t = {k * dt:5.2f} s  |q - q_d| = {err:.4f} rad  HJI1 = {cert['hji1']:.3e}  "
                  f"max |tau| = {np.abs(tau).max():.2f} N m")
    print(f"t = {t_end:5.2f} s  |q - q_d| = {np.linalg.norm(y[7:15] - q_d):.4f} rad")


if __name__ == "__main__":
    main()
