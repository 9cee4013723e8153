"""The paper's case 2 (Fig. 3): the AIAUV with the estimates M^ = 0.5 M, D^ = 0.5 D.

Runs the built-in scenario, prints its summary and draws the joint angles, the smallest link
clearance and the HJI certificate into a figure.

    python case2.py [--out case2.png]
"""

import argparse

import matplotlib.pyplot as plt

import aiauv


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="case2.png", help="figure file")
    ap.add_argument("--quick", action="store_true", help="(for tests) write the figure to a temporary file")
    args = ap.parse_args()

    r = aiauv.run(aiauv.Scenario.builtin("paper-case2")).raise_for_status()
    s = r.summary
    print(f"{r}: final error {s['final_error_norm']:.2e} rad, min clearance {s['min_clearance']:.3f} m "
          f"(links {s['min_clearance_pair']}), HJI held: {s['hji_held']}")

    t = r["t"]
    fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for j in range(1, 9):
        ax[0].plot(t, r[f"q{j}"], label=f"q{j}")
    ax[0].set_ylabel("joint angle (rad)")
    ax[0].legend(ncol=4, fontsize=7)
    ax[1].plot(t, r["clearance_min"])
    ax[1].set_ylabel("smallest clearance (m)")
    ax[2].plot(t, r["hji1"], label="HJI1 (≥ 0)")
    ax[2].plot(t, r["hji2"], label="HJI2 (≤ 0)")
    ax[2].set_yscale("symlog", linthresh=1e-3)
    ax[2].set_ylabel("certificate (10), symlog")
    ax[2].set_xlabel("t (s)")
    ax[2].legend()
    fig.suptitle("Case 2: M^ = 0.5 M, D^ = 0.5 D")
    fig.tight_layout()
    out = args.out
    if args.quick:
        import tempfile

        out = tempfile.mktemp(suffix=".png")
    fig.savefig(out, dpi=120)
    print(f"figure: {out}")


if __name__ == "__main__":
    main()
