"""The optional matplotlib helpers draw what they are given and save atomically."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Dict

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from srnpb import plot  # noqa: E402


def test_trajectories_and_pb_trace(walks: Dict[str, np.ndarray], tmp_path: Path) -> None:
    fig, (ax, *pb_axes) = plt.subplots(1, 4)
    plot.trajectories(ax, {"sine": walks["sine"]}, {"sine": walks["sine"] + 0.01}, title="t")
    assert len(ax.lines) == 2 and ax.lines[1].get_linestyle() == "--"
    np.testing.assert_array_equal(ax.lines[0].get_xydata(), walks["sine"])
    # No unit given, none claimed; the simulator's walks are metres.
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x", "y")
    other = plt.figure()
    px = other.add_subplot()
    plot.trajectories(px, {"sine": walks["sine"]}, unit="px")
    assert (px.get_xlabel(), px.get_ylabel()) == ("x (px)", "y (px)")
    plt.close(other)
    pb = np.linspace(-1, 1, 30).reshape(10, 3)
    plot.pb_trace(pb_axes, pb, [("line", 0, 4), ("circle", 4, 10)], switches=[4])
    np.testing.assert_array_equal(pb_axes[2].lines[1].get_ydata(), pb[4:, 2])
    assert pb_axes[0].lines[0].get_color() == "tab:red"
    assert plot.colour("sine2") == plot.COLOURS["sine"] and plot.colour("zigzag") is None
    target = tmp_path / "f.png"
    plot.save(fig, target)
    plt.close(fig)
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert os.listdir(tmp_path) == ["f.png"]
