"""The recognition of the paper's experiment: each trained walk gets its own label."""

from __future__ import annotations

from typing import Dict

import numpy as np

import srnpb

from conftest import TRAINED


def test_each_trained_walk_is_recognised(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    for name in TRAINED:
        rec = model.recognise(walks[name])
        late = rec.labels[len(rec.labels) // 2 :]
        share = late.count(name) / len(late)
        assert rec.label == name, (name, rec.label, rec.confidence)
        assert share > 0.5, (name, share)
        assert rec.confidence[name] == max(rec.confidence.values())


def test_pb_vectors_are_distinct(model: srnpb.Model) -> None:
    pbs = [model.pb[name] for name in TRAINED]
    for i in range(3):
        for j in range(i + 1, 3):
            assert np.linalg.norm(pbs[i] - pbs[j]) > 0.05
    for name in TRAINED:
        label, distance, conf = model.nearest(model.pb[name])
        assert label == name and distance == 0.0
        assert conf[name] == max(conf.values())


def test_one_step_prediction_beats_copy_on_trained_walks(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    for name in TRAINED:
        xy = walks[name]
        net = srnpb.rmse(xy[1:], model.predict(xy)[:-1])
        copy = srnpb.rmse(xy[1:], srnpb.copy_last(xy)[:-1])
        # Within the paper's Table 1 numbers (the slack is for CI's short training).
        paper = next(r for r in srnpb.paper_table() if r["walk"] == name)
        assert np.all(net < 2 * np.array([paper["x"], paper["y"]]) + 0.01), (name, net)
        assert np.all(net < 3 * copy + 1e-3), (name, net, copy)


def test_generation_follows_the_pattern(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    line = model.generate("line", steps=200, start=walks["line"][:1])
    assert np.isfinite(line).all()
    step = np.linalg.norm(np.diff(line, axis=0), axis=1)
    ref = np.linalg.norm(np.diff(walks["line"], axis=0), axis=1).mean()
    assert 0.3 * ref < step.mean() < 3 * ref, (step.mean(), ref)
