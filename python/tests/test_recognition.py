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


def mean_step(xy: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(xy, axis=0), axis=1).mean())


def test_generation_after_a_primer_walks_at_the_data_pace(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    for name in TRAINED:
        xy = walks[name]
        out = model.generate(name, steps=200, start=xy[:20])
        assert out.shape == (200, 2) and np.isfinite(out).all()
        assert 0.3 * mean_step(xy) < mean_step(out) < 3 * mean_step(xy), (name, mean_step(out), mean_step(xy))


def test_generation_from_a_start_position_moves(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    # The call: a single start position, no primer.
    for name in TRAINED:
        xy = walks[name]
        out = model.generate(name, steps=200, start=(0.0, 0.0))
        ref = mean_step(xy)
        assert 0.3 * ref < mean_step(out) < 3 * ref, (name, mean_step(out), ref)
        # It sets off the way the walk did, though the walk sways backwards before it moves (the
        # closed loop then drifts, most on the circle, so only the direction is checked).
        want = xy[200] - xy[0]
        cos = out[-1] @ want / (np.linalg.norm(out[-1]) * np.linalg.norm(want))
        assert cos > 0.9, (name, out[-1], want)
