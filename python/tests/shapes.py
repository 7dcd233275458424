"""Small synthetic recordings for the ecosystem tests: lines, arcs and zigzags of varying length."""

from __future__ import annotations

from typing import List, Tuple

import numpy as np
from numpy.typing import NDArray

KINDS = ("line", "arc", "zigzag")


def shape(kind: str, steps: int, rng: np.random.Generator) -> NDArray[np.float64]:
    """One recording of ``kind``: ``steps`` rows at about 1 cm per step, with a random start,
    heading and 0.5 mm of position noise."""
    k = np.arange(steps, dtype=np.float64)
    if kind == "line":
        local = np.column_stack([0.01 * k, np.zeros(steps)])
    elif kind == "arc":
        a = 0.01 * k / 0.15
        local = np.column_stack([0.15 * np.sin(a), 0.15 * (1.0 - np.cos(a))])
    else:
        local = np.column_stack([0.01 * k, 0.03 * np.sin(2 * np.pi * k / 20.0)])
    h = rng.uniform(-np.pi, np.pi)
    rot = np.array([[np.cos(h), -np.sin(h)], [np.sin(h), np.cos(h)]])
    return np.asarray(local @ rot.T + rng.uniform(-1, 1, 2) + rng.normal(0, 5e-4, local.shape))


def recordings(per_kind: int, seed: int = 0) -> Tuple[List[NDArray[np.float64]], List[str]]:
    """``per_kind`` recordings of each kind (40-60 rows), interleaved, and their labels."""
    rng = np.random.default_rng(seed)
    xs, ys = [], []
    for _ in range(per_kind):
        for kind in KINDS:
            xs.append(shape(kind, int(rng.integers(40, 61)), rng))
            ys.append(kind)
    return xs, ys
