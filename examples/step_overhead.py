"""Per-call cost of stepping a controller (and the plant) from Python, in µs.

    python examples/step_overhead.py [controller] [--n 200000]

Prints the median over several repeats of `Controller.step` with a numpy state and with a
list, of `Plant.step`, and of a bare Python call for reference. What it measures is the
crossing into Rust and back (argument conversion, the info dict); the `passive` controller
itself takes well under a microsecond.
"""

import argparse
import statistics
import time

import numpy as np

import mre


def per_call_us(fn, n: int, repeats: int = 5) -> float:
    runs = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        runs.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(runs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("controller", nargs="?", default="passive")
    ap.add_argument("--n", type=int, default=200_000)
    args = ap.parse_args()

    ctl = mre.Controller(args.controller)
    plant = mre.Plant()
    state_np = np.array([1e-3, 2e-3, 3e-3, 0.01, 0.02, 0.03])
    state_list = state_np.tolist()
    ag3 = [0.1, 0.2, 0.3]

    def noop(state, ag, t=0.0):
        return 0.0, None, {}

    rows = [
        ("python no-op call (reference)", lambda: noop(state_np, 0.1, t=0.0)),
        (f"Controller.step ({args.controller}), numpy state", lambda: ctl.step(state_np, 0.1, t=0.0)),
        (f"Controller.step ({args.controller}), list state", lambda: ctl.step(state_list, 0.1, t=0.0)),
        ("Plant.step (RK4, numpy state)", lambda: plant.step(state_np, 1e-3, ag3, 1.0)),
    ]
    for label, fn in rows:
        print(f"{label:48s} {per_call_us(fn, args.n):7.3f} µs/call")


if __name__ == "__main__":
    main()
