"""Ctrl-C in long calls: KeyboardInterrupt within 0.1 s, never a PanicException."""

from __future__ import annotations

import os
import signal
import threading
import time
from typing import Callable, Dict

import numpy as np
import pytest

import srnpb


def _interrupted_after(call: Callable[[], object], delay: float) -> float:
    """Seconds from a SIGINT sent `delay` s into `call` until its KeyboardInterrupt."""
    sent: Dict[str, float] = {}

    def fire() -> None:
        sent["t"] = time.monotonic()
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, fire)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    return time.monotonic() - sent["t"]


def test_generate_and_recognise_stop_on_ctrl_c(tiny: srnpb.Model, sigint: None) -> None:
    long = np.cumsum(np.full((400_000, 2), 1e-3), axis=0)
    calls: Dict[str, Callable[[], object]] = {
        "generate": lambda: tiny.generate("line", steps=10_000_000),
        "recognise": lambda: tiny.recognise(long),
        "forecast": lambda: tiny.forecast(long[:10], horizon=10_000_000),
        "fit_course": lambda: tiny.fit_course(long[:200_000]),
        "imitate": lambda: srnpb.imitate(tiny, long[:200_000]),
    }
    for name, call in calls.items():
        lag = _interrupted_after(call, 0.2)
        assert lag < 0.1, f"{name} took {lag:.3f} s to raise KeyboardInterrupt"
    # The model still works afterwards.
    assert tiny.generate("line", steps=3).shape == (3, 2)


def test_classify_stops_on_ctrl_c(tiny: srnpb.Model, sigint: None) -> None:
    """classify checks before each label: a long recording's Ctrl-C is a KeyboardInterrupt, not a result."""
    angle = np.linspace(0.0, 2.0 * np.pi, 3_000_000)
    circle = np.column_stack([np.cos(angle), np.sin(angle)])
    lag = _interrupted_after(lambda: tiny.classify(circle), 0.01)
    assert lag < 0.5, f"classify took {lag:.3f} s to raise KeyboardInterrupt"
    assert tiny.classify(circle[::1000]).label in tiny.labels
