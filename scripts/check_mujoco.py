#!/usr/bin/env python3
"""The MJCF export in MuJoCo: it loads, carries the scenario's masses, joint limits and torque
limits, and its joint-space mass matrix equals ours in the rigid limit.

Usage: check_mujoco.py PATH/TO/aiauv [SCENARIO]

MuJoCo's free joint has the base's linear velocity in the world frame and its angular velocity in
the body frame; ours (as Pinocchio's free flyer) has both in the body frame: ζ = T ν with
T = diag(Rᵀ, I, I), so M_mujoco = Tᵀ M_ours T. Checked at 100 pseudo-random states (never skips).
"""
import json
import subprocess
import sys

import mujoco
import numpy as np

# Measured 2.1e-15 relative on paper-case1 and four-link (the same sums in double precision).
TOL = 1e-13


def quat_to_matrix(w, x, y, z):
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def main() -> int:
    exe = sys.argv[1]
    scenario = sys.argv[2] if len(sys.argv) > 2 else "paper-case1"
    xml = subprocess.check_output([exe, "export", "mjcf", scenario]).decode()
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    toml = subprocess.check_output([exe, "show", scenario]).decode()
    import tomllib
    spec = tomllib.loads(toml)
    failures = []

    masses = spec["vehicle"]["link_masses"]
    if not np.allclose(model.body_mass[1:], masses, rtol=0, atol=1e-12):
        failures.append(f"body masses {model.body_mass[1:]} != {masses}")
    n = model.njnt - 1
    limit = spec["barriers"].get("physical_limit", np.pi / 2)
    limits = np.broadcast_to(np.asarray(limit, dtype=float), (n,))
    for j in range(n):
        lo, hi = model.jnt_range[j + 1]
        if not (model.jnt_limited[j + 1] and abs(lo + limits[j]) < 1e-12 and abs(hi - limits[j]) < 1e-12):
            failures.append(f"joint {j + 1} range [{lo}, {hi}], scenario ±{limits[j]}")
    torque = spec.get("plant", {}).get("torque_limit")
    if torque is not None:
        torque = np.broadcast_to(np.asarray(torque, dtype=float), (n,))
        for j in range(n):
            lo, hi = model.actuator_ctrlrange[j]
            if not (abs(lo + torque[j]) < 1e-12 and abs(hi - torque[j]) < 1e-12):
                failures.append(f"joint {j + 1} torque range [{lo}, {hi}], scenario ±{torque[j]}")
    if model.nsite != len(spec["vehicle"].get("thrusters", [])):
        failures.append(f"{model.nsite} thruster sites")

    raw = subprocess.check_output(
        [exe, "export", "dynamics-samples", scenario, "--count", "100", "--seed", "11", "--rigid"]
    )
    samples = json.loads(raw)
    dof = model.nv
    worst = 0.0
    for k, s in enumerate(samples):
        w, x, y, z = s["quat"]
        data.qpos[:] = np.concatenate([s["p"], [w, x, y, z], s["q"]])
        mujoco.mj_forward(model, data)
        m = np.zeros((dof, dof))
        mujoco.mj_fullM(model, data, m)
        r = quat_to_matrix(w, x, y, z)
        t = np.eye(dof)
        t[:3, :3] = r.T
        ours = np.array(s["mass_matrix"]).reshape(dof, dof)
        expected = t.T @ ours @ t
        rel = np.abs(m - expected).max() / np.abs(expected).max()
        worst = max(worst, rel)
        if rel > TOL:
            failures.append(f"state {k}: mass matrix relative error {rel:.3e}")
    print(f"mujoco {mujoco.__version__} ({scenario}): {len(samples)} states, worst relative error "
          f"of M(q) {worst:.2e}; masses, joint limits, "
          f"{'torque limits, ' if torque is not None else ''}{model.nsite} thruster sites checked")
    for f in failures[:10]:
        print("FAIL:", f)
    return 0 if not failures and len(samples) == 100 else 1


if __name__ == "__main__":
    sys.exit(main())
