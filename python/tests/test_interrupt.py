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


class _StageTrigger:
    """Stands in for the progress bar: sends SIGINT `delay` s after stage `stage` first reports,
    noting when (`sent`)."""

    stage = ""
    delay = 0.2
    sent: Dict[str, float] = {}

    def __init__(self, total: int, desc: str = "") -> None:
        pass

    def update(self, epoch: int, loss: float, epochs: int, stage: str) -> None:
        cls = type(self)
        if stage == cls.stage and "timer" not in cls.sent:
            cls.sent["timer"] = 0.0

            def fire() -> None:
                cls.sent["t"] = time.monotonic()
                os.kill(os.getpid(), signal.SIGINT)

            threading.Timer(cls.delay, fire).start()

    def close(self, last: object, total: int = 0, desc: str = "", note: object = None) -> None:
        pass


@pytest.mark.parametrize(
    "stage", ["train", "train the shape networks (classify)", "train the course networks (generate)"]
)
def test_train_stops_on_ctrl_c_in_every_stage(
    trained: Dict[str, np.ndarray], sigint: None, monkeypatch: pytest.MonkeyPatch, stage: str
) -> None:
    """The default config trains the time network, then the shape and the course networks (after
    the bar of the time network is full): a Ctrl-C in any of them is a KeyboardInterrupt within
    2 s, not at the end."""
    import srnpb._progress

    monkeypatch.setattr(srnpb._progress, "ProgressBar", _StageTrigger)
    monkeypatch.setattr(_StageTrigger, "stage", stage)
    monkeypatch.setattr(_StageTrigger, "sent", {})
    with pytest.raises(KeyboardInterrupt):
        srnpb.train(trained, seed=0, progress=True)
    lag = time.monotonic() - _StageTrigger.sent["t"]
    assert lag < 2.0, f"train took {lag:.2f} s to stop in stage {stage!r}"

def test_sweep_stops_on_ctrl_c(trained: Dict[str, np.ndarray], sigint: None) -> None:
    """Trials train on worker threads, which never see a signal: the sweep stops them itself."""
    lag = _interrupted_after(lambda: srnpb.sweep(trained, {"hidden": [8, 10]}, seeds=[0, 1], workers=2), 1.0)
    assert lag < 2.0, f"sweep took {lag:.2f} s to raise KeyboardInterrupt"
