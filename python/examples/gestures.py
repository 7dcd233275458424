"""Whole-recording classification of real pen gestures (protocol G1) against a 1-NN baseline.

Reads the $1 unistroke logs (``unistroke_gestures.csv.gz``: seq_id, subject, speed, label,
t_ms, x, y; screen pixels), trains with the library defaults on subjects s01-s05 (medium speed,
the first three recordings of each shape), labels every recording of s06-s11 (all speeds) with
``model.classify`` and, beside it, with a 1-nearest-neighbour template match (no network).
Writes a confusion matrix of ``classify`` to ``--out``.

    python python/examples/gestures.py --data ../shared/data/unistroke_gestures.csv.gz --quick
"""

from __future__ import annotations

import argparse
import csv
import gzip
import time
from collections import defaultdict
from pathlib import Path
from typing import Dict, List, Tuple

import numpy as np
from numpy.typing import NDArray

import matplotlib

matplotlib.use("Agg")  # files only; CI has no display

import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)

import srnpb  # noqa: E402
from srnpb import plot  # noqa: E402

POINTS = 64  # the $1 recognizer's resolution, for the baseline
QUICK_EPOCHS = 300  # caps both networks' epochs: seconds instead of minutes
QUICK_EVERY = 12  # score every 12th test recording (240 of 2880)

Recording = Tuple[str, str, str, NDArray[np.float64]]  # subject, speed, label, (T, 2) pixels


def read(path: Path) -> List[Recording]:
    """Every recording of the file in seq_id order, rows in file order."""
    rows: Dict[int, List[Tuple[float, float]]] = defaultdict(list)
    meta: Dict[int, Tuple[str, str, str]] = {}
    with gzip.open(path, "rt", newline="") as f:
        for r in csv.DictReader(f):
            k = int(r["seq_id"])
            meta[k] = (r["subject"].split()[0], r["speed"], r["label"])
            rows[k].append((float(r["x"]), float(r["y"])))
    return [(*meta[k], np.array(rows[k], dtype=np.float64)) for k in sorted(rows)]


def g1(recs: List[Recording]) -> Tuple[List[Recording], List[Recording]]:
    """Protocol G1: train on s01-s05 medium, repetitions 1-3; test on every recording of s06-s11."""
    seen: Dict[Tuple[str, str], int] = defaultdict(int)
    train, test = [], []
    for rec in recs:
        subject, speed, label, _ = rec
        n = int(subject[1:])
        if n <= 5 and speed == "medium":
            seen[(subject, label)] += 1
            if seen[(subject, label)] <= 3:
                train.append(rec)
        elif n >= 6:
            test.append(rec)
    return train, test


def normalise(xy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Resampled to 64 points by arc length, centred, divided by the larger bounding-box side."""
    step = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(step)])
    at = np.linspace(0.0, s[-1], POINTS)
    pts = np.stack([np.interp(at, s, xy[:, 0]), np.interp(at, s, xy[:, 1])], axis=1)
    pts -= pts.mean(axis=0)
    return pts / float(np.ptp(pts, axis=0).max())


def nearest_neighbour(train: List[Recording], xy: NDArray[np.float64], share: float = 1.0) -> str:
    """The label of the training recording whose normalised points are closest on average; with
    ``share`` < 1 the templates are the training recordings' first ``share`` (1-NN is told how far
    the stroke has got)."""
    templates = np.stack([normalise(prefix(r[3], share)) for r in train])
    d = np.linalg.norm(templates - normalise(xy)[None], axis=2).mean(axis=1)
    return train[int(np.argmin(d))][2]


def prefix(xy: NDArray[np.float64], share: float) -> NDArray[np.float64]:
    """The first ``share`` of a recording's rows (at least two)."""
    rows = min(max(int(np.ceil(share * len(xy))), 2), len(xy))
    return xy[:rows]


def confusion_figure(labels: List[str], truth: List[str], said: List[str], title: str, path: Path) -> None:
    """Rows: true label, columns: the label classify gave; shares of each row."""
    idx = {name: i for i, name in enumerate(labels)}
    m = np.zeros((len(labels), len(labels)))
    for t, s in zip(truth, said):
        m[idx[t], idx[s]] += 1
    m /= np.maximum(m.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(8, 7))
    im = ax.imshow(m, cmap="Blues", vmin=0, vmax=1)
    ax.set_xticks(range(len(labels)), labels, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    for i in range(len(labels)):
        for j in range(len(labels)):
            if m[i, j] >= 0.005:
                ax.text(j, i, f"{m[i, j]:.2f}", ha="center", va="center", fontsize=6,
                        color="white" if m[i, j] > 0.5 else "black")
    ax.set_xlabel("label from model.classify")
    ax.set_ylabel("true label")
    ax.set_title(title)
    fig.colorbar(im, ax=ax, fraction=0.046)
    fig.tight_layout()
    plot.save(fig, path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True, help="unistroke_gestures.csv.gz")
    parser.add_argument("--quick", action="store_true", help="short training, a share of the test set (CI)")
    parser.add_argument("--out", type=Path, default=Path("results/python/gestures"), help="folder for the figure")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    train, test = g1(read(args.data))
    if args.quick:
        test = test[::QUICK_EVERY]
    data: Dict[str, List[NDArray[np.float64]]] = defaultdict(list)
    for _, _, label, xy in train:
        data[label].append(xy)
    t0 = time.perf_counter()
    # Classification only: no course networks for generating gestures.
    model = srnpb.train(dict(data), config={"course_networks": 0}, epochs=QUICK_EPOCHS if args.quick else None,
                        progress=True)
    print(f"trained on {len(train)} recordings in {time.perf_counter() - t0:.0f} s")

    t0 = time.perf_counter()
    said = [model.classify(xy).label for _, _, _, xy in test]
    rate = len(test) / (time.perf_counter() - t0)
    truth = [r[2] for r in test]
    nn = [nearest_neighbour(train, xy) for _, _, _, xy in test]
    right = np.array([s == t for s, t in zip(said, truth)])
    print(f"G1 on {len(test)} test recordings: classify {right.mean():.3f} ({rate:.0f} recordings/s), "
          f"1-NN {np.mean([s == t for s, t in zip(nn, truth)]):.3f}")
    for speed in ("slow", "medium", "fast"):
        at = np.array([r[1] == speed for r in test])
        print(f"  {speed}: classify {right[at].mean():.3f}")
    # The same recordings scaled, moved and at half the sampling rate must keep their labels.
    moved = [model.classify(3.7 * xy + np.array([250.0, -80.0])).label for _, _, _, xy in test]
    halved = [model.classify(xy[::2]).label for _, _, _, xy in test]
    same = np.mean([a == b == c for a, b, c in zip(said, moved, halved)])
    print(f"  same label scaled x3.7 and moved, and at half the rate: {same:.3f}")
    # Early recognition: the first 25 / 50 / 75 % of each test recording, labelled by the online
    # recogniser's label at the prefix's end and by classify, beside 1-NN on prefixes of the same
    # share.
    print("early recognition (share of each test recording seen):")
    for share in (0.25, 0.5, 0.75, 1.0):
        parts = [prefix(xy, share) for _, _, _, xy in test]
        online = np.mean([model.recognise(p).label == t for p, t in zip(parts, truth)])
        whole = np.mean([model.classify(p).label == t for p, t in zip(parts, truth)])
        nn_share = np.mean([nearest_neighbour(train, p, share) == t for p, t in zip(parts, truth)])
        print(f"  first {share:.0%}: recognise {online:.3f}, classify {whole:.3f}, "
              f"1-NN on prefixes {nn_share:.3f}")
    path = args.out / "gestures_confusion.png"
    confusion_figure(list(model.labels), truth, said,
                     f"G1, model.classify: {right.mean():.3f} of {len(test)} (1-NN {np.mean(np.array(nn) == np.array(truth)):.3f})",
                     path)
    print(f"confusion matrix -> {path}")


if __name__ == "__main__":
    main()
