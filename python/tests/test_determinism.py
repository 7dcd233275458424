"""Same seed, same bits; a different seed, a different model."""

from __future__ import annotations

import hashlib
import subprocess
import sys
from typing import Dict

import numpy as np

import srnpb


def test_simulation_is_deterministic() -> None:
    a = srnpb.simulate("circle", seed=5, noise=0.002)
    b = srnpb.simulate("circle", seed=5, noise=0.002)
    c = srnpb.simulate("circle", seed=6, noise=0.002)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def test_training_is_deterministic(trained: Dict[str, np.ndarray]) -> None:
    a = srnpb.train(trained, epochs=20, hidden=6, seed=7)
    b = srnpb.train(trained, epochs=20, hidden=6, seed=7)
    c = srnpb.train(trained, epochs=20, hidden=6, seed=8)
    assert a.to_json() == b.to_json()
    xy = trained["sine"]
    np.testing.assert_array_equal(a.recognise(xy).prediction, b.recognise(xy).prediction)
    assert a.to_json() != c.to_json()
    assert a.meta["seed"] == 7 and a.config["seed"] == 7


def test_training_order_is_the_dict_order(trained: Dict[str, np.ndarray]) -> None:
    flipped = dict(reversed(list(trained.items())))
    m = srnpb.train(flipped, epochs=2, hidden=3)
    assert m.labels == list(flipped)


def test_training_is_deterministic_across_processes(trained: Dict[str, np.ndarray]) -> None:
    script = (
        "import hashlib, srnpb\n"
        "walks = {n: srnpb.simulate(n, seed=0) for n in ('sine', 'circle', 'line')}\n"
        "m = srnpb.train(walks, epochs=30, hidden=6, seed=9)\n"
        "print(hashlib.sha256(m.to_json().encode()).hexdigest())\n"
    )
    child = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=True)
    here = srnpb.train(trained, epochs=30, hidden=6, seed=9).to_json()
    assert child.stdout.strip() == hashlib.sha256(here.encode()).hexdigest()
