#!/usr/bin/env bash
# Times our rigid mass matrix / forward dynamics against Pinocchio's CRBA / ABA (C++, the library
# of the `pin` wheel) on the same rigid tree, alternating the two programs, and prints the
# medians and ratios. Needs pip packages pin and cmeel-eigen (installed here) and g++.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install --quiet pin cmeel-eigen
PREFIX=$(python3 -c "import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), 'cmeel.prefix'))")
work=$(mktemp -d)
cargo build --release -q -p aiauv-cli
cargo build --release -q -p aiauv-model --example dynamics_timing
./target/release/aiauv export urdf paper-case1 > "$work/vehicle.urdf"
python3 - "$work" <<'PY'
import sys, pinocchio as pin
work = sys.argv[1]
m = pin.buildModelFromUrdf(f"{work}/vehicle.urdf", pin.JointModelFreeFlyer())
names = {"JointModelFreeFlyer": "FF", "JointModelRY": "RY", "JointModelRZ": "RZ"}
with open(f"{work}/tree.txt", "w") as f:
    for j in range(1, m.njoints):
        p, I = m.jointPlacements[j].translation, m.inertias[j]
        c, R = I.lever, I.inertia
        vals = [p[0], p[1], p[2], I.mass, c[0], c[1], c[2], R[0, 0], R[0, 1], R[0, 2], R[1, 1], R[1, 2], R[2, 2]]
        f.write(f"{names[m.joints[j].shortname()]} {m.parents[j]} " + " ".join(repr(float(v)) for v in vals) + "\n")
PY
echo "compiling the Pinocchio benchmark (about a minute and a half)..." >&2
g++ -O3 -DNDEBUG -std=c++17 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_MPL_LIMIT_LIST_SIZE=30 \
    -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -I"$PREFIX/include" -I"$PREFIX/include/eigen3" scripts/pinocchio_bench.cpp \
    -o "$work/pinbench" -L"$PREFIX/lib" -lpinocchio_default -Wl,-rpath,"$PREFIX/lib"
for round in 1 2 3 4 5; do
    ./target/release/examples/dynamics_timing >> "$work/ours.jsonl"
    "$work/pinbench" "$work/tree.txt" >> "$work/pin.jsonl"
done
python3 - "$work" <<'PY'
import json, statistics, sys
work = sys.argv[1]
ours = [json.loads(l) for l in open(f"{work}/ours.jsonl")]
pin = [json.loads(l) for l in open(f"{work}/pin.jsonl")]
med = lambda xs: statistics.median(xs)
m, f, h = (med([o[k] for o in ours]) for k in ("mass_matrix_ns", "forward_rigid_ns", "forward_hydrodynamic_ns"))
c, a = med([p["crba_ns"] for p in pin]), med([p["aba_ns"] for p in pin])
print(f"mass matrix:      aiauv {m:8.1f} ns   pinocchio crba {c:8.1f} ns   ratio {m / c:.2f}")
print(f"forward dynamics: aiauv {f:8.1f} ns   pinocchio aba  {a:8.1f} ns   ratio {f / a:.2f}")
print(f"full hydrodynamic forward dynamics (aiauv): {h:.1f} ns")
PY
