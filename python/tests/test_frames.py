"""srnpb.from_frame: long pandas and polars tables in, the form srnpb.train takes out."""

from __future__ import annotations

from types import ModuleType
from typing import Any, Dict, List

import numpy as np
import pytest

import srnpb

from shapes import recordings


def long_rows() -> Dict[str, List[Any]]:
    """Three recordings (ids 7, 3, 5; labels a, b, a) as columns of one long table, the rows of
    recordings 7 and 3 interleaved."""
    xs, _ = recordings(1, seed=0)
    cols: Dict[str, List[Any]] = {"seq_id": [], "t": [], "x": [], "y": [], "label": []}
    order = [(7, "a", 0), (3, "b", 1)]
    for k in range(max(len(xs[0]), len(xs[1]))):
        for sid, lab, i in order:
            if k < len(xs[i]):
                for c, v in zip(cols, (sid, 0.01 * k, xs[i][k, 0], xs[i][k, 1], lab)):
                    cols[c].append(v)
    for k, row in enumerate(xs[2]):
        for c, v in zip(cols, (5, 0.01 * k, row[0], row[1], "a")):
            cols[c].append(v)
    return cols


@pytest.fixture(params=["pandas", "polars"])
def frames(request: pytest.FixtureRequest) -> ModuleType:
    module: ModuleType = pytest.importorskip(request.param)
    return module


def test_recordings_grouped_by_id_and_label(frames: ModuleType) -> None:
    cols = long_rows()
    df = frames.DataFrame(cols)
    xs, _ = recordings(1, seed=0)
    data = srnpb.from_frame(df, id="seq_id", t="t", label="label")
    assert list(data) == ["a", "b"]
    assert [len(v) for v in data.values()] == [2, 1]
    np.testing.assert_array_equal(data["a"][0], xs[0])
    np.testing.assert_array_equal(data["b"][0], xs[1])
    np.testing.assert_array_equal(data["a"][1], xs[2])
    by_id = srnpb.from_frame(df, id="seq_id")
    assert list(by_id) == ["7", "3", "5"] and by_id["5"].dtype == np.float64
    # What it returns trains.
    model = srnpb.train(data, epochs=2, hidden=4)
    assert model.labels == ["a", "b"]


def test_bad_tables_are_refused(frames: ModuleType) -> None:
    cols = long_rows()
    with pytest.raises(srnpb.DataError, match="no column 'id'"):
        srnpb.from_frame(frames.DataFrame(cols), id="id")
    two = dict(cols, label=["a"] + cols["label"][1:])
    two["label"][2] = "z"  # recording 7's second row
    with pytest.raises(srnpb.DataError, match="2 labels"):
        srnpb.from_frame(frames.DataFrame(two), id="seq_id", label="label")
    nan = dict(cols, x=[float("nan")] + cols["x"][1:])
    with pytest.raises(srnpb.DataError, match="row 0"):
        srnpb.from_frame(frames.DataFrame(nan), id="seq_id")
    back = dict(cols, t=[1.0] + cols["t"][1:])
    with pytest.raises(srnpb.DataError, match="does not increase"):
        srnpb.from_frame(frames.DataFrame(back), id="seq_id", t="t")
    with pytest.raises(srnpb.DataError, match="no rows"):
        srnpb.from_frame(frames.DataFrame({k: [] for k in cols}), id="seq_id")
