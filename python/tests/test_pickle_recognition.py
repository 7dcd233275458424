"""Recognition and Recogniser pickle bit for bit (so Pool.map(model.recognise, walks) works), and
so does every other object the package returns."""

from __future__ import annotations

import copy
import pickle
import multiprocessing
from typing import Any, Dict

import numpy as np
import pytest

import srnpb


def test_recognition_round_trips_bit_for_bit(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    rec = tiny.recognise(walks["sine2"][:80])
    back = pickle.loads(pickle.dumps(rec))
    assert isinstance(back, srnpb.Recognition) and len(back) == 80
    for name in ("pb", "prediction", "distance", "confidences", "xy"):
        np.testing.assert_array_equal(getattr(back, name), getattr(rec, name))
    assert rec.t is None and back.t is None
    assert (back.labels, back.label, back.confidence) == (rec.labels, rec.label, rec.confidence)
    with pytest.raises(srnpb.FormatError, match="inconsistent"):
        srnpb.Recognition._from_state((3, [0.0], 2, [0.0, 0.0], [0], [0.0], [1.0], ["a"], [0.0, 0.0], None))
    with pytest.raises(srnpb.FormatError, match="inconsistent"):
        srnpb.Recognition._from_state((1, [0.0], 2, [0.0, 0.0], [0], [0.0], [1.0], ["a"], [0.0, 0.0], [0.0, 1.0]))


def test_recogniser_resumes_where_it_was(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["circle"][:60]
    r = tiny.recogniser(window=12)
    for row in xy[:40]:
        r.push(row)
    back = pickle.loads(pickle.dumps(r))
    assert back.observations == 40
    np.testing.assert_array_equal(back.pb, r.pb)
    for row in xy[40:]:
        a, b = r.push(row), back.push(row)
        np.testing.assert_array_equal(a.prediction, b.prediction)
        np.testing.assert_array_equal(a.pb, b.pb)
    np.testing.assert_array_equal(back.forecast(5), r.forecast(5))
    r.reset()
    assert pickle.loads(pickle.dumps(r)).observations == 0
    with pytest.raises(srnpb.FormatError, match="whole rows"):
        srnpb.Recogniser._from_state((tiny.to_json(), None, None, None, None, [0.0, 1.0, 2.0]))


def test_label_rule_is_chosen_and_kept(model: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["circle"][:120]
    nearest = model.recognise(xy, label_rule="nearest_pb")
    by_error = model.recognise(xy, label_rule="window_error")
    # The PB moves alike; only the label and its confidences are read another way.
    np.testing.assert_array_equal(by_error.pb, nearest.pb)
    # The default config names the label by its evidence readout.
    by_evidence = model.recognise(xy, label_rule="evidence")
    np.testing.assert_array_equal(model.recognise(xy).confidences, by_evidence.confidences)
    np.testing.assert_array_equal(by_evidence.pb, nearest.pb)
    assert not np.array_equal(by_error.confidences, nearest.confidences)
    assert not np.array_equal(by_evidence.confidences, nearest.confidences)
    assert by_error.label == "circle"
    r = model.recogniser(label_rule="window_error")
    for row in xy[:90]:
        r.push(row)
    back = pickle.loads(pickle.dumps(r))
    for row in xy[90:]:
        a, b = r.push(row), back.push(row)
        assert a.confidence == b.confidence
    assert a.confidence == {l: by_error.confidences[-1][i] for i, l in enumerate(model.labels)}
    with pytest.raises(ValueError, match="label_rule.*nearest_pb"):
        model.recognise(xy, label_rule="nearest")  # type: ignore[arg-type]


def test_process_pool_map_over_walks(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    parts = [walks[n][:50] for n in ("sine", "circle", "line")]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        recs = pool.map(tiny.recognise, parts)
    for rec, xy in zip(recs, parts):
        np.testing.assert_array_equal(rec.prediction, tiny.recognise(xy).prediction)


def _values(obj: Any) -> Dict[str, Any]:
    """Every public property of `obj`, arrays as (shape, list) and nested results as theirs."""
    out: Dict[str, Any] = {}
    for name in dir(obj):
        value = getattr(obj, name)
        if name.startswith("_") or callable(value):
            continue
        if isinstance(value, np.ndarray):
            value = (value.shape, value.tolist())
        elif isinstance(value, srnpb.Recognition):
            value = _values(value)
        out[name] = value
    return out


def test_every_result_pickles_and_deepcopies_equal(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["circle"][:80]
    results: Dict[str, Any] = {
        "Classification": tiny.classify(xy),
        "Step": tiny.recogniser().push(xy[0]),
        "CourseFit": tiny.fit_course(xy[:60]),
        "Imitation": srnpb.imitate(tiny, xy[:60]),
        "Recognition": tiny.recognise(xy),
    }
    for name, result in results.items():
        assert type(result).__name__ == name
        want = _values(result)
        assert len(want) >= 4, (name, want)
        for back in (pickle.loads(pickle.dumps(result)), copy.deepcopy(result), copy.copy(result)):
            assert type(back) is type(result)
            assert _values(back) == want, name
    with pytest.raises(srnpb.FormatError, match="do not fit the labels"):
        srnpb.Classification._from_state(("c", [1.0], [0.0], 0.0, ["a", "b"]))
    with pytest.raises(srnpb.FormatError, match="do not fit the labels"):
        srnpb.Step._from_state(([0.0, 0.0], [0.5], 2, 0.0, [0.5, 0.5], ["a", "b"]))
