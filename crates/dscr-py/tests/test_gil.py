"""Batch calls loop in Rust without the GIL: another Python thread runs meanwhile."""

import threading
import time

import numpy as np


def test_a_batch_lets_other_threads_run(robot):
    rng = np.random.default_rng(9)
    P = np.column_stack([rng.uniform(-3, 3, 300_000), rng.uniform(-2, 2, 300_000), rng.uniform(-3, -1, 300_000)])
    L = robot.ik(P) + rng.normal(0, 1e-3, (300_000, 4))
    span = {}
    stamps = []

    def solve():
        span["start"] = time.perf_counter()
        robot.fk(L)
        span["end"] = time.perf_counter()

    worker = threading.Thread(target=solve)
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    during = [t for t in stamps if span["start"] < t < span["end"]]
    # Holding the GIL for the whole call would leave none (or one) inside its span.
    assert len(during) > 100, (len(during), span["end"] - span["start"])
