"""Overheads of the bindings, printed (run pytest with -s to see them) and bounded.

- One `Controller.update` from Python against the same calls made inside Rust, from copies of
  the same controller along the same inputs. Measured here (2 shared cores): 0.35 µs of binding
  overhead (numpy in and out) on a call that takes 3.5 µs in Rust; bounded at 20 µs.
- A full case-2 run from Python against the Rust run inside it (the summary's wall time): the
  bindings add the conversion of the trajectory and summary, measured ~1 ms; bounded at 100 ms. The CLI's time for the same run (process start, CSV and JSON writing) is printed beside.
"""

import pathlib
import subprocess
import tempfile
import time

import numpy as np

import aiauv

UPDATE_OVERHEAD_BOUND_US = 20.0
RUN_OVERHEAD_BOUND_S = 0.1


def best_of(f, repeats=5):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def test_update_call_overhead():
    s = aiauv.Scenario.builtin("paper-case2")
    s.set("simulation.controller_rate", 1000.0)
    base = aiauv.Controller(s)
    # A state along the run (after 2 s), where ξ's step is not stiff.
    r = aiauv.run(s)
    i = int(np.searchsorted(r["t"], 2.0))
    plant = aiauv.Plant(s)
    y = plant.initial_state(r.array[i, 1:9], r.array[i, 9:17])
    for k in range(2000):  # settle ξ first
        base.update(k * base.dt, y)
    # Short batches from copies of the same controller along the same inputs, the two ways
    # interleaved, the fastest batch of each kept (the machine may be shared).
    count, t0 = 200, 2000 * base.dt
    py_call = rust_call = float("inf")
    for _ in range(60):
        c = base.copy()
        dt, upd = c.dt, c.update
        start = time.perf_counter()
        for k in range(count):
            upd(t0 + k * dt, y)
        py_call = min(py_call, (time.perf_counter() - start) / count)
        rust_call = min(rust_call, base.copy()._time_updates(t0, y, count))
    overhead_us = (py_call - rust_call) * 1e6
    print(
        f"Controller.update: {py_call * 1e6:.2f} µs per call from Python, {rust_call * 1e6:.2f} µs "
        f"in Rust: binding overhead {overhead_us:.2f} µs"
    )
    assert overhead_us < UPDATE_OVERHEAD_BOUND_US


def test_full_run_overhead(cli):
    r = None

    def from_python():
        nonlocal r
        r = aiauv.run("paper-case2")

    py_run = best_of(from_python, 3)
    inner = r.summary["timing"]["wall_time_s"]
    # A build in target/debug (dev or the test profile) is slower than a release build: time it once.
    build = pathlib.Path(cli).parent.name
    with tempfile.TemporaryDirectory() as d:
        cli_run = best_of(
            lambda: subprocess.run(
                [cli, "run", "paper-case2", "--out", d, "--no-figures"],
                check=True,
                stdout=subprocess.DEVNULL,
            ),
            3 if build == "release" else 1,
        )
    print(
        f"case 2 run: {py_run:.3f} s from Python (Rust run inside: {inner:.3f} s), "
        f"{cli_run:.3f} s with the CLI (target/{build})"
    )
    assert py_run - inner < RUN_OVERHEAD_BOUND_S
