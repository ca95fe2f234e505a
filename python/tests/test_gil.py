"""`sac.simulate` releases the GIL while it computes."""

from __future__ import annotations

import threading
import time
from concurrent.futures import ThreadPoolExecutor

import sac
from conftest import PAPER, SCENARIOS


def test_python_runs_while_a_simulation_computes():
    # With the GIL held for the whole call, this thread could not run a single iteration
    # between the worker's start and end.
    span = {}

    def work():
        span["start"] = time.perf_counter()
        sac.simulate(str(PAPER))
        span["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    inside = [t for t in ticks if span["start"] < t < span["end"]]
    assert len(inside) > 1000, (len(inside), span["end"] - span["start"])


def test_simulations_in_threads_give_the_results_of_one_thread():
    files = [str(PAPER), str(SCENARIOS / "faults.toml"), str(PAPER)]
    alone = [sac.simulate(f) for f in files]
    with ThreadPoolExecutor(max_workers=3) as pool:
        threaded = list(pool.map(sac.simulate, files))
    for a, b in zip(alone, threaded):
        assert {k: r.metrics for k, r in a.items()} == {k: r.metrics for k, r in b.items()}
