"""Shared fixtures: the paper's walks and models trained on them once per session."""

from __future__ import annotations

import signal
from typing import Dict, Iterator

import numpy as np
import pytest

import srnpb

TRAINED = ("sine", "circle", "line")


@pytest.fixture
def sigint() -> Iterator[None]:
    """Python's own SIGINT handler (KeyboardInterrupt) for a test that sends itself SIGINT: a
    shell starts background jobs with SIGINT ignored, and Python then installs none."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, before)



@pytest.fixture(scope="session")
def walks() -> Dict[str, np.ndarray]:
    """The six preset walks, seed 0, shape (T, 2) metres."""
    return {name: srnpb.simulate(name, seed=0) for name in srnpb.presets()}


@pytest.fixture(scope="session")
def trained(walks: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
    """The three trained walks."""
    return {name: walks[name] for name in TRAINED}


@pytest.fixture(scope="session")
def model(trained: Dict[str, np.ndarray]) -> srnpb.Model:
    """A model trained with the library's default config (all its epochs) on the three walks."""
    return srnpb.train(trained, seed=0)


@pytest.fixture(scope="session")
def tiny(trained: Dict[str, np.ndarray]) -> srnpb.Model:
    """A barely trained model: fast to make, for shape and round-trip tests."""
    return srnpb.train(trained, epochs=5, hidden=4, seed=1)
