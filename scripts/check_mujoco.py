#!/usr/bin/env python3
"""The MJCF export in MuJoCo: it loads, carries the scenario's masses, joint limits, torque limits
and obstacles, its joint-space mass matrix equals ours in the rigid limit, and in its water
(buoyancy points, the fitted ellipsoid fluid model) it rests, restores and drags as our plant does.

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
    # Each link is its body and its buoyancy point (a welded child body).
    link_mass = [model.body(f"link{i + 1}").mass[0] + model.body(f"link{i + 1}_buoyancy").mass[0]
                 for i in range(len(masses))]
    if not np.allclose(link_mass, masses, rtol=1e-14, atol=0):
        failures.append(f"link masses {link_mass} != {masses}")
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
    obstacles = [model.geom(g).name for g in range(model.ngeom)
                 if model.geom(g).name.startswith("obstacle_")]
    if len(obstacles) != len(spec.get("obstacles", [])):
        failures.append(f"obstacle geoms {obstacles}, scenario has {len(spec.get('obstacles', []))}")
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
    failures += water(exe, scenario, spec)
    print(f"mujoco {mujoco.__version__} ({scenario}): {len(samples)} states, worst relative error "
          f"of M(q) {worst:.2e}; masses, joint limits, "
          f"{'torque limits, ' if torque is not None else ''}{model.nsite} thruster sites checked")
    for f in failures[:10]:
        print("FAIL:", f)
    return 0 if not failures and len(samples) == 100 else 1


def ours_at(exe, scenario, state):
    """Our generalised force M ζ̇ = τ − Cζ − Dζ − g at `state` (τ = 0), base part in the body frame."""
    raw = subprocess.check_output(
        [exe, "export", "dynamics-samples", scenario, "--at", json.dumps(state)])
    s = json.loads(raw)[0]
    dof = len(s["zeta"])
    return np.array(s["mass_matrix"]).reshape(dof, dof) @ np.array(s["zeta_dot"])


def with_hydro(exe, scenario, changes, tmp):
    """The scenario with some [vehicle.hydro] coefficients changed, as a file."""
    import tomllib
    text = subprocess.check_output([exe, "show", scenario, "--plain"]).decode()
    lines = []
    section = None
    for line in text.splitlines():
        if line.startswith("["):
            section = line.strip()
        key = line.split(" = ")[0]
        if section == "[vehicle.hydro]" and key in changes:
            line = f"{key} = {changes[key]}"
        lines.append(line)
    path = f"{tmp}/{'-'.join(changes)}.toml"
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    tomllib.loads(open(path).read())
    return path


# Buoyancy: measured 2.8e-14 m in 2 s on paper-case2 (weight and buoyancy equal to an ulp, so
# ~1e-15 g of imbalance: 2e-14 m); the export without buoyancy fell 19.7 m. Our plant at rest
# upright is at equilibrium (its drift is as small).
REST_DRIFT_M = 1e-11
# Restoring forces g(q) at random attitudes at rest: the same weights and buoyancies at the same
# points, summed in another order (measured ~1e-14 relative).
RESTORING_TOL = 1e-11
# Drag of a pure translation: our quadratic drag of each link acts at its centre and MuJoCo's
# ellipsoid coefficients are solved to match it, so the two agree to MuJoCo's rounding in its
# ellipsoid geometry (measured 6.2e-12 relative on paper-case2, 5.8e-12 on four-link).
DRAG_TOL = 1e-10


def water(exe, scenario, spec):
    """Buoyancy, restoring forces and steady-motion drag of the export against our plant."""
    import tempfile
    failures = []
    n = len(spec["vehicle"]["joint_axes"])
    dof = n + 6

    def model_of(path_or_name):
        xml = subprocess.check_output([exe, "export", "mjcf", path_or_name]).decode()
        m = mujoco.MjModel.from_xml_string(xml)
        return m, mujoco.MjData(m)

    # 1. At rest upright for 2 s: neither falls nor rises.
    m, d = model_of(scenario)
    mujoco.mj_resetData(m, d)
    while d.time < 2.0:
        mujoco.mj_step(m, d)
    drift = float(np.abs(d.qpos[:3]).max())
    if not drift <= REST_DRIFT_M:
        failures.append(f"at rest the base moved {drift:.3e} m in 2 s (allowed {REST_DRIFT_M})")
    rest_ours = float(np.abs(ours_at(exe, scenario, {})).max())

    # 2. Restoring forces at random attitudes and joint angles, at rest.
    rng = np.random.default_rng(5)
    worst_g = 0.0
    for _ in range(20):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        q = rng.uniform(-1.2, 1.2, size=n)
        mujoco.mj_resetData(m, d)
        d.qpos[3:7] = quat
        d.qpos[7:] = q
        mujoco.mj_forward(m, d)
        theirs = d.qfrc_passive - d.qfrc_bias
        ours = ours_at(exe, scenario, {"quat": list(quat), "q": list(q)})
        t = np.eye(dof)
        t[:3, :3] = quat_to_matrix(*quat).T
        expected = t.T @ ours
        worst_g = max(worst_g, np.abs(theirs - expected).max() / np.abs(expected).max())
    if not worst_g <= RESTORING_TOL:
        failures.append(f"restoring forces differ by {worst_g:.3e} relative")

    # 3. Drag of the straight vehicle translating at 0.5 m/s along each axis. Quadratic drag
    #    alone (C_dL = 0): every generalised force equal. With the linear drag: the total force
    #    equal across (the viscosity is fitted to it), and along the axis equal to ours with the
    #    axial factor beta = 1 (MuJoCo's Stokes drag is isotropic).
    speed = 0.5
    worst_d = 0.0
    notes = []
    with tempfile.TemporaryDirectory() as tmp:
        quad = with_hydro(exe, scenario, {"cdl": "0.0"}, tmp)
        iso = with_hydro(exe, scenario, {"beta": "1.0"}, tmp)
        for axis in range(3):
            zeta = [0.0] * dof
            zeta[axis] = speed
            cases = [(quad, True), (scenario if axis else iso, False)]
            for source, whole in cases:
                mq, dq = model_of(source)
                dq.qvel[axis] = speed
                mujoco.mj_forward(mq, dq)
                theirs = dq.qfrc_fluid.copy()
                ours = ours_at(exe, source, {"zeta": zeta})
                if whole:
                    gap = np.abs(theirs - ours).max() / np.abs(ours).max()
                else:
                    gap = abs(theirs[axis] - ours[axis]) / abs(ours[axis])
                worst_d = max(worst_d, gap)
            if axis == 0:
                mq, dq = model_of(scenario)
                dq.qvel[0] = speed
                mujoco.mj_forward(mq, dq)
                ours = ours_at(exe, scenario, {"zeta": zeta})
                notes.append(f"axial drag at {speed} m/s: MuJoCo {-dq.qfrc_fluid[0]:.4g} N, ours "
                             f"{-ours[0]:.4g} N")
    if not worst_d <= DRAG_TOL:
        failures.append(f"translational drag differs by {worst_d:.3e} relative")
    print(f"  water ({scenario}): at rest the base moved {drift:.1e} m in 2 s (ours: |M zeta_dot| "
          f"{rest_ours:.1e}); restoring forces within {worst_g:.1e}; translational drag within "
          f"{worst_d:.1e} relative; {'; '.join(notes)}")
    return failures


if __name__ == "__main__":
    sys.exit(main())
