"""Pedestrian forecasting, protocol P1: leave one scene out, the library defaults, against CV.

Real ETH/UCY pedestrian tracks (world metres, one row every 0.4 s). For each fold (eth, hotel,
univ) a model is trained with the defaults on the tracks of the other two, one PB per track
(an unlabelled list of recordings), and scored on the left-out scene against constant velocity:
one-step RMSE with online recognition over whole tracks, and the standard 8 -> 12 forecast
(observe 8 rows, predict 12, every window; ADE and FDE in metres). A figure shows forecasts over
the left-out scene.

    python python/examples/pedestrians.py --data ../shared/data/pedestrians.csv.gz --out /tmp/ped
"""

from __future__ import annotations

import argparse
import csv
import gzip
import os
from collections import defaultdict
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np

import matplotlib

matplotlib.use("Agg")  # files only; CI has no display

import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

import srnpb  # noqa: E402
from srnpb import plot  # noqa: E402

FOLDS: Dict[str, Tuple[str, ...]] = {
    "eth": ("biwi_eth",),
    "hotel": ("biwi_hotel",),
    "univ": ("students001", "students003", "uni_examples"),
}
MIN_ROWS = 20
OBSERVE, PREDICT = 8, 12
QUICK_TRAIN, QUICK_TEST = 80, 40  # tracks per fold in --quick
QUICK_EPOCHS = 300


def read_tracks(path: Path) -> Dict[str, List[np.ndarray]]:
    """Scene -> tracks of at least MIN_ROWS rows, each (T, 2) metres in frame order."""
    rows: Dict[Tuple[str, str], List[Tuple[float, float, float]]] = defaultdict(list)
    with gzip.open(path, "rt", newline="") as f:
        for r in csv.DictReader(f):
            rows[(r["scene"], r["ped_id"])].append((float(r["frame"]), float(r["x"]), float(r["y"])))
    scenes: Dict[str, List[np.ndarray]] = defaultdict(list)
    for (scene, _), track in sorted(rows.items()):
        if len(track) >= MIN_ROWS:
            scenes[scene].append(np.array(sorted(track))[:, 1:])
    return scenes


def constant_velocity(xy: np.ndarray, horizon: int) -> np.ndarray:
    """The `horizon` rows after `xy` by constant velocity from its last step."""
    step = xy[-1] - xy[-2]
    out: np.ndarray = xy[-1] + step * np.arange(1, horizon + 1)[:, None]
    return out


def one_step(model: srnpb.Model, tracks: List[np.ndarray]) -> Tuple[np.ndarray, np.ndarray]:
    """RMSE (x, y) of the network with online recognition and of CV, pooled over every step
    from the second observation on (one row shows no velocity)."""
    net, cv = [], []
    for xy in tracks:
        pred = model.recognise(xy).prediction
        net.append(pred[1:-1] - xy[2:])
        cv.append(2 * xy[1:-1] - xy[:-2] - xy[2:])
    return (np.sqrt(np.mean(np.concatenate(net) ** 2, axis=0)),
            np.sqrt(np.mean(np.concatenate(cv) ** 2, axis=0)))


def windows(model: srnpb.Model, tracks: List[np.ndarray]) -> np.ndarray:
    """Per 8 -> 12 window: network ADE, FDE, CV ADE, FDE (metres)."""
    out = []
    for xy in tracks:
        for s in range(len(xy) - OBSERVE - PREDICT + 1):
            seen, truth = xy[s:s + OBSERVE], xy[s + OBSERVE:s + OBSERVE + PREDICT]
            row = []
            for guess in (model.forecast(seen, PREDICT), constant_velocity(seen, PREDICT)):
                d = np.linalg.norm(guess - truth, axis=1)
                row += [d.mean(), d[-1]]
            out.append(row)
    return np.array(out)


def figure(model: srnpb.Model, tracks: List[np.ndarray], fold: str, path: Path) -> None:
    """Forecasts from the middle of the longest left-out tracks over the scene."""
    fig, ax = plt.subplots(figsize=(7, 6))
    for xy in tracks:
        ax.plot(xy[:, 0], xy[:, 1], color="0.85", lw=0.6)
    for i, xy in enumerate(sorted(tracks, key=len)[-12:]):
        s = (len(xy) - OBSERVE - PREDICT) // 2
        seen, truth = xy[s:s + OBSERVE], xy[s + OBSERVE:s + OBSERVE + PREDICT]
        net, cv = model.forecast(seen, PREDICT), constant_velocity(seen, PREDICT)
        first = i == 0
        ax.plot(seen[:, 0], seen[:, 1], "k.-", lw=1, ms=3, label="observed 8" if first else None)
        ax.plot(truth[:, 0], truth[:, 1], "g.-", lw=1, ms=3, label="next 12" if first else None)
        ax.plot(*np.vstack([seen[-1:], net]).T, "r-", lw=1.2, label="network" if first else None)
        ax.plot(*np.vstack([seen[-1:], cv]).T, "b--", lw=1, label="constant velocity" if first else None)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"P1 fold {fold}: 8 -> 12 forecasts (4.8 s) on the left-out scene")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    plot.save(fig, path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path,
                        default=Path(os.environ.get("SRNPB_PEDESTRIANS", "../shared/data/pedestrians.csv.gz")),
                        help="pedestrians.csv.gz (scene,frame,ped_id,x,y); also SRNPB_PEDESTRIANS")
    parser.add_argument("--quick", action="store_true", default=os.environ.get("SRNPB_QUICK") == "1",
                        help=f"{QUICK_TRAIN} training and {QUICK_TEST} test tracks per fold, {QUICK_EPOCHS} epochs")
    parser.add_argument("--out", type=Path, default=Path("results/python/pedestrians"), help="folder for the figures")
    parser.add_argument("--seed", type=int, default=0, help="seed of training")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    scenes = read_tracks(args.data)
    rng = np.random.default_rng(args.seed)
    print("fold   tracks  one-step x / y (m)   CV x / y          ratio x / y   "
          "8->12 ADE / FDE (m)  CV ADE / FDE   ratio")
    pooled = []
    for fold, names in FOLDS.items():
        test = [t for n in names for t in scenes[n]]
        train = [t for f, ns in FOLDS.items() if f != fold for n in ns for t in scenes[n]]
        epochs = None
        if args.quick:
            train = [train[i] for i in rng.permutation(len(train))[:QUICK_TRAIN]]
            test = [test[i] for i in rng.permutation(len(test))[:QUICK_TEST]]
            epochs = QUICK_EPOCHS
        # P1 never classifies or generates whole tracks: no shape or course networks (they would only cost time).
        model = srnpb.train(train, config={"shape_networks": 0, "course_networks": 0}, epochs=epochs, seed=args.seed,
                            progress=True)
        net, cv = one_step(model, test)
        w = windows(model, test)
        pooled.append(w)
        m = w.mean(axis=0)
        print(f"{fold:6} {len(test):6}  {net[0]:.4f} / {net[1]:.4f}     {cv[0]:.4f} / {cv[1]:.4f}   "
              f"{net[0] / cv[0]:.3f} / {net[1] / cv[1]:.3f}   {m[0]:.3f} / {m[1]:.3f}        "
              f"{m[2]:.3f} / {m[3]:.3f}   {m[0] / m[2]:.3f} / {m[1] / m[3]:.3f}")
        figure(model, test, fold, args.out / f"pedestrians_{fold}.png")
    m = np.concatenate(pooled).mean(axis=0)
    print(f"pooled 8->12 over {sum(len(w) for w in pooled)} windows: ADE {m[0]:.3f} (CV {m[2]:.3f}, "
          f"{m[0] / m[2]:.3f}x), FDE {m[1]:.3f} (CV {m[3]:.3f}, {m[1] / m[3]:.3f}x)")
    print(f"figures in {args.out}")


if __name__ == "__main__":
    main()
