"""Sample periods and resampling: a walk at another rate brought to the model's period."""

from __future__ import annotations

import pickle
from typing import Any, Dict

import numpy as np
import pytest

import srnpb


def test_resample_is_exact_on_a_line_and_keeps_row_zero() -> None:
    t = 0.5 + 0.04 * np.arange(50)
    xy = np.column_stack([1.0 + 2.0 * t, -3.0 * t])
    out = srnpb.resample(t, xy, 0.032)
    k = np.arange(out.shape[0])
    assert out.shape == (int((t[-1] - t[0]) / 0.032 + 1e-9) + 1, 2)
    want_t = t[0] + 0.032 * k
    np.testing.assert_allclose(out, np.column_stack([1.0 + 2.0 * want_t, -3.0 * want_t]), atol=1e-12)
    np.testing.assert_array_equal(out[0], xy[0])
    np.testing.assert_array_equal(srnpb.resample(t, xy, 0.04), xy)


def test_resample_interpolates() -> None:
    out = srnpb.resample([0.0, 1.0, 3.0], [[0.0, 10.0], [4.0, 30.0], [4.0, 0.0]], 0.75)
    np.testing.assert_array_equal(out, [[0, 10], [3, 25], [4, 22.5], [4, 11.25], [4, 0]])


def test_a_simulated_walk_resamples_to_the_models_period() -> None:
    traj = srnpb.simulate_walk("line", sample=0.04)
    assert srnpb.sample_period(traj.t) == pytest.approx(0.04)
    out = srnpb.resample(traj.t, traj.xy, 0.032)
    assert abs(out.shape[0] - len(traj) * 0.04 / 0.032) <= 2


def test_sample_period_is_the_median_step() -> None:
    assert srnpb.sample_period([0.0, 1.0, 2.0, 4.0, 5.0]) == 1.0
    assert srnpb.sample_period(np.array([0.0, 0.5])) == 0.5


@pytest.mark.parametrize(
    "t, error, match",
    [
        ([0.0], srnpb.DataError, "at least 2"),
        ([0.0, float("nan"), 1.0], srnpb.DataError, "not finite"),
        ([0.0, 1.0, 1.0], srnpb.ParameterError, "increasing"),
        ([[0.0, 1.0]], srnpb.DataError, "1-D"),
        ("soon", srnpb.DataError, "t"),
    ],
)
def test_sample_period_refuses_bad_times(t: Any, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        srnpb.sample_period(t)


@pytest.mark.parametrize(
    "t, xy, period, error, match",
    [
        ([0.0, 1.0], [[0, 0], [1, 1], [2, 2]], 0.5, srnpb.ParameterError, "one time per row"),
        ([0.0, 2.0, 1.0], [[0, 0], [1, 1], [2, 2]], 0.5, srnpb.ParameterError, "increasing"),
        ([0.0, 1.0], [[0, 0], [1, 1]], 0.0, srnpb.ParameterError, "period"),
        ([0.0, 1.0], [[0, 0], [1, 1]], float("inf"), srnpb.ParameterError, "period"),
        ([0.0, 1.0], [[0, 0], [1, 1]], 1e-9, srnpb.ParameterError, "at most"),
        ([0.0], [[0, 0]], 0.5, srnpb.DataError, "at least 2"),
        ([0.0, 1.0], [0, 1], 0.5, srnpb.DataError, "xy"),
    ],
)
def test_resample_refuses_bad_input(t: Any, xy: Any, period: float, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        srnpb.resample(t, xy, period)
    assert issubclass(error, ValueError)


def test_a_models_sample_period_is_kept_and_validated(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    assert tiny.sample_period is None
    period = 0.1 + 0.2
    timed = tiny.with_sample_period(period)
    assert timed.sample_period == period and tiny.sample_period is None
    assert timed.meta["sample_period"] == period
    for back in (srnpb.Model.from_json(timed.to_json()), pickle.loads(pickle.dumps(timed))):
        assert back.sample_period == period
    assert timed.with_sample_period(None).sample_period is None
    for bad in (0.0, -0.032, float("nan"), float("inf")):
        with pytest.raises(srnpb.ParameterError, match="sample_period"):
            tiny.with_sample_period(bad)
    np.testing.assert_array_equal(timed.predict(walks["line"], "line"), tiny.predict(walks["line"], "line"))
