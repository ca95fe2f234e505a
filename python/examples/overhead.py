"""The cost of crossing into Rust: `Controller.step` from Python, `sac.simulate` of a scenario,
and the MuJoCo closed loop's steps per second (the README's Python table).

Run:  python python/examples/overhead.py [SCENARIO]
"""

from __future__ import annotations

import sys
import time

import numpy as np

import sac


def per_call_ns(fn, calls: int = 200_000, repeats: int = 5) -> float:
    """The best of `repeats` mean times of `calls` calls of `fn` [ns]."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter_ns()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter_ns() - start) / calls)
    return best


def main(argv: list[str]) -> int:
    path = argv[1] if len(argv) > 1 else "crates/sim/scenarios/paper.toml"
    sc = sac.load_scenario(path)
    q0, q_dot, u_m = sc.start_joints(), np.zeros(sc.joints), sc.desired(0.0)
    empty = per_call_ns(lambda: None)
    print(f"empty Python call: {empty:.0f} ns")
    for name in sc.controllers:
        ctrl = sc.controller(name)
        ns = per_call_ns(lambda: ctrl.step(q0, q_dot, u_m))
        print(f"{name}.step(numpy arrays): {ns:.0f} ns per call")
        ns = per_call_ns(lambda: ctrl.step([0.1, 0.2], [0.0, 0.0], [[6.3, -6.3], [0.0, 0.0]]), 50_000)
        print(f"{name}.step(lists): {ns:.0f} ns per call")
    print(f"Scenario.desired: {per_call_ns(lambda: sc.desired(1.0)):.0f} ns per call")
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        sac.simulate(path)
        best = min(best, time.perf_counter() - start)
    print(f"sac.simulate({path}): {best * 1e3:.1f} ms (best of 5, every controller)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
