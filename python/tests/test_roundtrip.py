"""Pickle, JSON and files give back a model that predicts bit for bit the same."""

from __future__ import annotations

import copy
import json
import os
import pickle
from pathlib import Path
from typing import Dict

import numpy as np

import srnpb


def same_model(a: srnpb.Model, b: srnpb.Model, xy: np.ndarray) -> None:
    assert a.labels == b.labels
    assert a.config == b.config
    assert a.meta == b.meta
    for label in a.labels:
        np.testing.assert_array_equal(a.pb[label], b.pb[label])
    np.testing.assert_array_equal(a.recognise(xy).prediction, b.recognise(xy).prediction)
    np.testing.assert_array_equal(a.recognise(xy).pb, b.recognise(xy).pb)
    np.testing.assert_array_equal(a.predict(xy, pb="circle"), b.predict(xy, pb="circle"))
    np.testing.assert_array_equal(a.generate("line", steps=40), b.generate("line", steps=40))
    np.testing.assert_array_equal(a.forecast(xy[:30], 20), b.forecast(xy[:30], 20))


def test_pickle(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(tiny, protocol=protocol))
        assert isinstance(back, srnpb.Model)
        same_model(tiny, back, walks["sine2"])
    assert pickle.loads(pickle.dumps(tiny)).to_json() == tiny.to_json()


def test_copy_and_state(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    same_model(tiny, copy.deepcopy(tiny), walks["line2"])
    same_model(tiny, copy.copy(tiny), walks["line2"])
    other = srnpb.Model(tiny.to_json())
    other.__setstate__(tiny.__getstate__())
    same_model(tiny, other, walks["line2"])


def test_json(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    text = tiny.to_json()
    doc = json.loads(text)
    assert isinstance(doc, dict)
    back = srnpb.Model.from_json(text)
    same_model(tiny, back, walks["circle2"])
    assert back.to_json() == text
    same_model(tiny, srnpb.Model(text), walks["circle2"])


def test_save_load(tiny: srnpb.Model, walks: Dict[str, np.ndarray], tmp_path: Path) -> None:
    path = tmp_path / "m.json"
    tiny.save(path)
    assert os.listdir(tmp_path) == ["m.json"]  # the temporary file is gone
    same_model(tiny, srnpb.load(path), walks["sine"])
    same_model(tiny, srnpb.Model.load(str(path)), walks["sine"])
    assert path.read_text() == tiny.to_json() or json.loads(path.read_text()) == json.loads(tiny.to_json())
    tiny.save(path)  # overwriting is fine
    same_model(tiny, srnpb.load(path), walks["sine"])


def test_trajectory_csv(tmp_path: Path) -> None:
    walk = srnpb.simulate_walk("circle", seed=3)
    path = tmp_path / "walk.csv"
    walk.to_csv(path)
    back = srnpb.read_csv(path)
    np.testing.assert_array_equal(back.xy, walk.xy)
    np.testing.assert_array_equal(back.t, walk.t)
    np.testing.assert_array_equal(back.heading, walk.heading)
    assert back.meta["preset"] == "circle"
    again = pickle.loads(pickle.dumps(walk))
    np.testing.assert_array_equal(again.xy, walk.xy)
    plain = tmp_path / "plain.csv"
    plain.write_text("x,y\n0.0,0.0\n0.5,0.25\n1,0.5\n")
    np.testing.assert_array_equal(srnpb.read_csv(plain).xy, [[0.0, 0.0], [0.5, 0.25], [1.0, 0.5]])
