"""run() releases the GIL: another Python thread keeps running while a run is in Rust."""

import threading
import time

import aiauv


def test_other_threads_run_during_a_run():
    s = aiauv.Scenario.builtin("paper-case3")
    durations = []

    def work():
        t0 = time.perf_counter()
        aiauv.run(s)
        durations.append(time.perf_counter() - t0)

    worker = threading.Thread(target=work)
    worker.start()
    last, largest_gap = time.perf_counter(), 0.0
    while worker.is_alive():
        now = time.perf_counter()
        largest_gap = max(largest_gap, now - last)
        last = now
    worker.join()
    run_time = durations[0]
    print(f"run {run_time * 1e3:.0f} ms, longest pause of the other thread {largest_gap * 1e3:.1f} ms")
    # Held, the GIL would pause this thread for the whole run; released, only for the
    # interpreter's switch interval (5 ms) and the OS's scheduling. Measured on a loaded 2-core
    # machine: longest pauses 24-40 ms during runs of 265-340 ms.
    assert largest_gap < 0.5 * run_time
