"""A small parameter study with pandas: how the inertia estimate s_M (M^ = s_M M) and γ change
case 2's convergence, clearance, torque and attenuation.

    python parameter_study.py [--csv study.csv]
"""

import argparse
import itertools

import pandas as pd

import aiauv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--csv", help="write the table to this file")
    ap.add_argument("--quick", action="store_true", help="(for tests) a 2 × 2 grid")
    args = ap.parse_args()
    estimates = [0.5, 1.0] if args.quick else [0.3, 0.5, 0.7, 1.0, 1.5]
    gammas = [1.2, 2.0] if args.quick else [1.2, 1.5, 2.0]

    base = aiauv.Scenario.builtin("paper-case2")
    rows = []
    for s_m, gamma in itertools.product(estimates, gammas):
        s = base.copy()
        s.update({"plant.inertia_estimate": s_m, "plant.drag_estimate": s_m, "controller.gamma": gamma})
        r = aiauv.run(s)
        m = r.summary
        rows.append(
            {
                "inertia_estimate": s_m,
                "gamma": gamma,
                "stop": r.stop_reason,
                "settle_1e-2_s": m["settle_time_1e-2"],
                "final_error_rad": m["final_error_norm"],
                "min_clearance_m": m["min_clearance"],
                "max_abs_tau_Nm": m["max_abs_tau"],
                "hji_held": m["hji_held"],
                "control_effort": m["control_effort"],
            }
        )
    df = pd.DataFrame(rows)
    pd.set_option("display.width", 140)
    print(df.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print()
    print("settling time (s) by inertia estimate and gamma:")
    print(df.pivot(index="inertia_estimate", columns="gamma", values="settle_1e-2_s"))
    if args.csv:
        df.to_csv(args.csv, index=False)


if __name__ == "__main__":
    main()
