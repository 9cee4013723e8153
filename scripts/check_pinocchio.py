#!/usr/bin/env python3
"""Conformance of aiauv's rigid-body dynamics with Pinocchio, and a timing of Pinocchio's CRBA/ABA.

Usage: check_pinocchio.py PATH/TO/aiauv [SCENARIO]

The rigid limit of our model (no added mass, drag or restoring forces) must match Pinocchio's
mass matrix (CRBA) and forward dynamics (ABA) on the exported URDF with a free-flyer root, at 100
pseudo-random states: the mass matrix to 5e-14 relative, the forward dynamics to 1e-11 (measured
with pinocchio 4.1.0: 8.0e-16 and 2.1e-13 on the paper's vehicle, 5.2e-16 and 1.9e-14 on the
four-link one; the accelerations carry the conditioning of M). Exits non-zero on any mismatch
(never skips).
"""
import json
import subprocess
import sys
import time

import numpy as np
import pinocchio as pin

TOL_M = 5e-14
TOL_A = 1e-11


def main() -> int:
    exe = sys.argv[1]
    scenario = sys.argv[2] if len(sys.argv) > 2 else "paper-case1"
    urdf = subprocess.check_output([exe, "export", "urdf", scenario]).decode()
    model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    model.gravity.setZero()
    data = model.createData()
    raw = subprocess.check_output(
        [exe, "export", "dynamics-samples", scenario, "--count", "100", "--seed", "7", "--rigid"]
    )
    samples = json.loads(raw)
    dof = model.nv
    passed = failed = 0
    worst_m = worst_a = 0.0
    for k, s in enumerate(samples):
        w, x, y, z = s["quat"]
        q = np.concatenate([s["p"], [x, y, z, w], s["q"]])
        v = np.array(s["zeta"])
        tau = np.array(s["tau"])
        m = pin.crba(model, data, q).copy()
        m = np.triu(m) + np.triu(m, 1).T
        ours_m = np.array(s["mass_matrix"]).reshape(dof, dof)
        rel_m = np.abs(m - ours_m).max() / np.abs(m).max()
        a = pin.aba(model, data, q, v, tau).copy()
        ours_a = np.array(s["zeta_dot"])
        rel_a = np.abs(a - ours_a).max() / max(1.0, np.abs(a).max())
        worst_m, worst_a = max(worst_m, rel_m), max(worst_a, rel_a)
        if rel_m < TOL_M and rel_a < TOL_A:
            passed += 1
        else:
            failed += 1
            print(f"state {k}: mass matrix rel. error {rel_m:.3e}, forward dynamics rel. error {rel_a:.3e}")
    print(f"pinocchio {pin.__version__}: worst relative error M {worst_m:.2e}, forward dynamics {worst_a:.2e}")

    # Timing of Pinocchio through its Python bindings (includes the binding overhead per call).
    s = samples[0]
    w, x, y, z = s["quat"]
    q = np.concatenate([s["p"], [x, y, z, w], s["q"]])
    v, tau = np.array(s["zeta"]), np.array(s["tau"])
    reps = 20000
    for name, f in [
        ("crba", lambda: pin.crba(model, data, q)),
        ("aba", lambda: pin.aba(model, data, q, v, tau)),
        ("binding overhead (neutral)", lambda: pin.neutral(model)),
    ]:
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(reps):
                f()
            best = min(best, (time.perf_counter() - t0) / reps)
        print(f"pinocchio {name}: {best * 1e9:.0f} ns per call (python)")
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 and passed == len(samples) == 100 else 1


if __name__ == "__main__":
    sys.exit(main())
