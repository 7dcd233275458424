"""Whole-recording classification: labels of shapes drawn anyhow, invariance, bad inputs."""

from __future__ import annotations

import pickle
from typing import Dict, List

import numpy as np
import pytest

import srnpb


def draw(kind: str, n: int, scale: float, shift: float, warp: float) -> np.ndarray:
    """A circle, a line or a zig-zag of n rows, with an uneven drawing speed set by warp."""
    u = np.linspace(0.0, 1.0, n)
    u = u + warp * u * (1.0 - u)
    if kind == "circle":
        xy = np.stack([np.cos(2 * np.pi * u), np.sin(2 * np.pi * u)], axis=1)
    elif kind == "line":
        xy = np.stack([u, 0.5 * u], axis=1)
    else:
        z = (4.0 * u) % 1.0
        up = (np.floor(4.0 * u) % 2) == 0
        xy = np.stack([u, np.where(up, z, 1.0 - z)], axis=1)
    out: np.ndarray = scale * xy + shift
    return out


KINDS = ("circle", "line", "zigzag")


@pytest.fixture(scope="module")
def shapes() -> srnpb.Model:
    data: Dict[str, List[np.ndarray]] = {
        k: [draw(k, 40, 1.0, 0.0, 0.0), draw(k, 90, 3.0, 2.0, 0.3), draw(k, 60, 0.5, -1.0, -0.3)]
        for k in KINDS
    }
    return srnpb.train(data, epochs=600)


def test_shapes_drawn_at_other_scales_and_rates_are_labelled_right(shapes: srnpb.Model) -> None:
    for k in KINDS:
        for n, scale, shift, warp in ((25, 0.01, 5.0, 0.0), (300, 1000.0, -3e3, -0.5), (70, 7.0, 0.0, 0.6)):
            c = shapes.classify(draw(k, n, scale, shift, warp))
            assert c.label == k, (k, n, scale, c.confidence)
            assert abs(sum(c.confidence.values()) - 1.0) < 1e-12
            assert c.confidence[k] > 0.5
            assert c.pb.shape == (6,)
            assert np.isfinite(c.error) and c.error >= 0.0


def test_label_and_confidence_do_not_depend_on_scale_or_place(shapes: srnpb.Model) -> None:
    for k in KINDS:
        xy = draw(k, 80, 2.0, 1.0, 0.2)
        c = shapes.classify(xy)
        exact = shapes.classify(4.0 * xy)  # a power of two: bit-identical
        assert (exact.label, exact.confidence, exact.error) == (c.label, c.confidence, c.error)
        moved = shapes.classify(37.3 * xy + np.array([1234.5, -77.0]))
        assert moved.label == c.label
        for name in shapes.labels:
            assert abs(moved.confidence[name] - c.confidence[name]) < 1e-9


def test_bad_recordings_raise_value_errors(shapes: srnpb.Model) -> None:
    for bad, why in (
        (np.zeros((0, 2)), "empty"),
        (np.zeros((1, 2)), "at least 2"),
        (np.ones((10, 2)), "must move"),
        (np.array([[0.0, 1.0], [np.nan, 2.0]]), "not finite"),
        (np.zeros((5, 3)), "width"),
    ):
        with pytest.raises(ValueError, match=why):
            shapes.classify(bad)


def test_a_one_label_model_says_it_cannot_classify() -> None:
    model = srnpb.train({"a": draw("line", 30, 1.0, 0.0, 0.0)}, epochs=5)
    with pytest.raises(ValueError, match="no shape network"):
        model.classify(draw("line", 30, 1.0, 0.0, 0.0))


def test_saved_models_classify_bit_identically(shapes: srnpb.Model) -> None:
    back = pickle.loads(pickle.dumps(shapes))
    for k in KINDS:
        xy = draw(k, 50, 3.0, 0.5, 0.1)
        a, b = shapes.classify(xy), back.classify(xy)
        assert (a.label, a.confidence, a.error) == (b.label, b.confidence, b.error)
        assert np.array_equal(a.pb, b.pb)
