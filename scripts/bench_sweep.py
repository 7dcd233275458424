"""Sweep throughput: the same 16 small trials serially (workers=1) and on a thread pool.

    python scripts/bench_sweep.py [--workers 2] [--epochs 400] [--repeat 3]

Prints trials/s of each and the speed-up, with the load average before and after (the machine
may be shared: a speed-up below the core count on a busy machine says little).
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Dict, List

import numpy as np
from numpy.typing import NDArray

import srnpb


def walks() -> Dict[str, List[NDArray[np.float64]]]:
    """Two short recordings of each of three simulated walks (T = 120)."""
    return {name: [srnpb.simulate(name, seed=s)[:120] for s in (0, 1)] for name in ("sine", "circle", "line")}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--epochs", type=int, default=400)
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    data = walks()
    space: Dict[str, List[object]] = {"hidden": [8, 12], "encoding": ["displacement", "egocentric"]}
    seeds = [0, 1, 2, 3]  # 2 x 2 x 4 = 16 trials
    print(f"load average before: {os.getloadavg()}")
    best: Dict[int, float] = {}
    for _ in range(a.repeat):
        for workers in (1, a.workers):
            start = time.perf_counter()
            result = srnpb.sweep(data, space, seeds=seeds, epochs=a.epochs, workers=workers)
            elapsed = time.perf_counter() - start
            assert len(result.rows) == 16
            best[workers] = min(best.get(workers, float("inf")), elapsed)
    for workers, secs in best.items():
        print(f"workers={workers}: 16 trials in {secs:.2f} s ({16 / secs:.2f} trials/s, best of {a.repeat})")
    print(f"speed-up {best[1] / best[a.workers]:.2f}x with {a.workers} workers")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
