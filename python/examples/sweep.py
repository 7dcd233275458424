"""The paper's Table 1 over seeds 0-7 with srnpb.sweep, on threads or on Ray.

Trains the paper's configuration on sine, circle and line once per seed (eight trials at once on
a thread pool, or one Ray task each), recognises all six walks online and prints each walk's
one-step RMSE (mean and range over the seeds) beside the paper's number.

    python python/examples/sweep.py                       # full: 60,000 epochs per seed, minutes
    python python/examples/sweep.py --quick               # CI: 100 epochs, seconds
    python python/examples/sweep.py --quick --backend ray # the same on a local Ray instance
"""

from __future__ import annotations

import argparse
import functools
import os
import time
from pathlib import Path
from typing import Any, Dict, Mapping

import numpy as np

import srnpb

TRAINED = ("sine", "circle", "line")


def table1(walks: Mapping[str, np.ndarray], model: srnpb.Model, test: Any) -> Dict[str, float]:
    """Per walk one-step RMSE x and y of online recognition; score = minus the trained walks' mean."""
    out: Dict[str, float] = {}
    for name, xy in walks.items():
        err = srnpb.one_step_rmse(xy, model.recognise(xy).prediction)
        out[f"{name}_x"], out[f"{name}_y"] = float(err[0]), float(err[1])
    out["score"] = -float(np.mean([out[f"{n}_{c}"] for n in TRAINED for c in "xy"]))
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", default=os.environ.get("SRNPB_QUICK") == "1",
                   help="100 epochs per seed (CI; also SRNPB_QUICK=1)")
    p.add_argument("--backend", choices=["threads", "ray"], default="threads")
    p.add_argument("--seeds", type=int, default=8, help="seeds 0 .. N-1")
    p.add_argument("--out", type=Path, default=Path("results/python/sweep"), help="folder for the table")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    walks = {name: srnpb.simulate(name, seed=0) for name in srnpb.presets()}
    epochs = 100 if a.quick else None  # None: the paper's 60,000
    if a.backend == "ray":
        import ray  # type: ignore[import-untyped,unused-ignore]

        ray.init(num_cpus=os.cpu_count(), include_dashboard=False, log_to_driver=False)
    start = time.monotonic()
    result = srnpb.sweep({n: walks[n] for n in TRAINED}, {}, score=functools.partial(table1, walks),
                         seeds=range(a.seeds), backend=a.backend, config="paper", epochs=epochs)
    print(f"{len(result.rows)} seeds trained and scored in {time.monotonic() - start:.1f} s on {a.backend}")
    print(f"\n{'walk':8} {'x mean':>8} {'x range':>17} {'paper x':>8} {'y mean':>8} {'y range':>17} {'paper y':>8}")
    for row in srnpb.paper_table():
        name = row["walk"]
        cells = []
        for c in "xy":
            v = np.array([r[f"{name}_{c}"] for r in result.rows])
            cells.append(f"{v.mean():8.4f} {v.min():8.4f}-{v.max():8.4f} {row[c]:8.4f}")
        print(f"{name:8} {' '.join(cells)}")
    print(f"\nbest seed {result.best_params['seed']}, score {max(r['score'] for r in result.rows):.5f}")
    path = a.out / "table1_seeds.csv"
    keys = list(result.rows[0])
    path.write_text(",".join(keys) + "\n" + "".join(",".join(str(r[k]) for k in keys) + "\n" for r in result.rows))
    print(f"per-seed rows in {path}")
    if a.backend == "ray":
        ray.shutdown()


if __name__ == "__main__":
    main()
