"""What the three examples share: their command line and how walks are fed one after another."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import List, Sequence, Tuple

import numpy as np

import matplotlib

matplotlib.use("Agg")  # files only; CI has no display

import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
from matplotlib.figure import Figure  # noqa: E402

from srnpb import plot  # noqa: E402


def arguments(description: str, default_out: str) -> argparse.Namespace:
    """``--quick`` (or ``SRNPB_QUICK=1``) for a seconds-long run, ``--out DIR`` for the figures."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", default=os.environ.get("SRNPB_QUICK") == "1",
                        help="short training, for CI (also SRNPB_QUICK=1)")
    parser.add_argument("--out", type=Path, default=Path(default_out), help="folder for the figures")
    parser.add_argument("--seed", type=int, default=0, help="seed of the walks and of training")
    parser.add_argument("--epochs", type=int, default=None, help="training epochs (default: the config's)")
    parser.add_argument("--config", default="default", choices=["default", "paper"], help="named configuration")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.epochs is None and args.quick:
        args.epochs = 2000  # seconds in CI whichever config (the paper config's own count takes minutes)
    return args


def chain(walks: Sequence[Tuple[str, np.ndarray]]) -> Tuple[np.ndarray, List[Tuple[str, int, int]]]:
    """Walks one after another, each moved to start where the last ended (one continuous record).

    Returns the (T, 2) positions and the ``(label, start, end)`` rows of each walk.
    """
    parts: List[np.ndarray] = []
    segments: List[Tuple[str, int, int]] = []
    start, offset = 0, np.zeros(2)
    for label, xy in walks:
        moved = xy - xy[0] + offset
        parts.append(moved)
        segments.append((label, start, start + len(xy)))
        start += len(xy)
        # The next walk's first row is one typical step beyond this one's last.
        offset = moved[-1] + (moved[-1] - moved[-2])
    return np.concatenate(parts), segments


def save(fig: Figure, path: Path) -> None:
    """Lay out, write (atomically) and close a figure, and say where it went."""
    fig.tight_layout()
    plot.save(fig, path, dpi=110)
    plt.close(fig)
    print(f"figure in {path}")
