"""Shapes, dtypes and memory layout of everything the package returns."""

from __future__ import annotations

from typing import Any, Dict, Iterable, Tuple

import numpy as np
import pytest

import srnpb


def owned_f64(a: np.ndarray, shape: Tuple[int, ...]) -> None:
    assert isinstance(a, np.ndarray)
    assert a.dtype == np.float64
    assert a.shape == shape
    assert a.flags.c_contiguous and a.flags.writeable
    assert np.isfinite(a).all()


def test_presets() -> None:
    assert srnpb.presets() == ["sine", "circle", "line", "sine2", "circle2", "line2"]


def test_simulate_is_a_walk_from_the_origin(walks: Dict[str, np.ndarray]) -> None:
    for name, xy in walks.items():
        owned_f64(xy, (len(xy), 2))
        assert len(xy) > 100, name
        assert np.abs(xy[0]).max() < 0.05, name
        # The paper's walks are about 1 to 1.2 m long.
        length = np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()
        assert 0.5 < length < 3.0, (name, length)


def test_simulate_walk_record(walks: Dict[str, np.ndarray]) -> None:
    walk = srnpb.simulate_walk("sine", seed=0)
    n = len(walk)
    owned_f64(walk.t, (n,))
    owned_f64(walk.heading, (n,))
    np.testing.assert_array_equal(walk.xy, walks["sine"])
    assert np.all(np.diff(walk.t) > 0)
    assert walk.meta["preset"] == "sine"
    assert walk.meta["options"]["seed"] == 0


def test_custom_path_dict() -> None:
    spec = {"kind": "line", "length": 0.5, "heading": 0.0}
    xy = srnpb.simulate(spec, seed=0)
    owned_f64(xy, (len(xy), 2))
    assert 0.4 < xy[-1, 0] < 0.6
    assert abs(xy[-1, 1]) < 0.05
    composite = {"kind": "composite", "segments": [spec, {"kind": "half_circle", "radius": 0.4, "turn": "left"}]}
    assert len(srnpb.simulate(composite)) > len(xy)


def test_model_outputs(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["sine"]
    t = len(xy)
    n_pb = tiny.config["pb"]
    assert tiny.labels == ["sine", "circle", "line"]
    assert tiny.dim == 2
    assert set(tiny.pb) == {"sine", "circle", "line"}
    for v in tiny.pb.values():
        owned_f64(v, (n_pb,))
    rec = tiny.recognise(xy)
    assert len(rec) == t
    owned_f64(rec.pb, (t, n_pb))
    owned_f64(rec.prediction, (t, 2))
    owned_f64(rec.distance, (t,))
    owned_f64(rec.confidences, (t, 3))
    np.testing.assert_allclose(rec.confidences.sum(axis=1), 1.0, rtol=1e-12)
    assert len(rec.labels) == t and set(rec.labels) <= set(tiny.labels)
    assert rec.label == rec.labels[-1]
    assert set(rec.confidence) == set(tiny.labels)
    assert sum(rec.confidence.values()) == pytest.approx(1.0)
    owned_f64(tiny.predict(xy), (t, 2))
    owned_f64(tiny.predict(xy, pb="line"), (t, 2))
    owned_f64(tiny.predict(xy, pb=tiny.pb["line"]), (t, 2))
    owned_f64(tiny.generate("sine", steps=50), (50, 2))
    owned_f64(tiny.generate(tiny.pb["sine"], steps=7, start=(0.1, 0.2)), (7, 2))
    owned_f64(tiny.generate("sine", steps=7, start=xy[:10]), (7, 2))
    owned_f64(tiny.forecast(xy[:60], horizon=30), (30, 2))
    owned_f64(srnpb.rmse(xy[1:], rec.prediction[:-1]), (2,))


def test_predict_without_pb_is_recognition(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["circle"]
    np.testing.assert_array_equal(tiny.predict(xy), tiny.recognise(xy).prediction)


def test_array_likes_are_accepted(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["line"][:80]
    expected = tiny.predict(xy, pb="line")
    as_list = xy.tolist()
    np.testing.assert_array_equal(tiny.predict(as_list, pb="line"), expected)
    fortran = np.asfortranarray(xy)
    np.testing.assert_array_equal(tiny.predict(fortran, pb="line"), expected)
    strided = np.repeat(xy, 2, axis=0)[::2]
    assert not strided.flags.c_contiguous or strided.base is not None
    np.testing.assert_array_equal(tiny.predict(strided, pb="line"), expected)
    wide = np.zeros((80, 4))
    wide[:, ::2] = xy
    np.testing.assert_array_equal(tiny.predict(wide[:, ::2], pb="line"), expected)
    as_f32 = xy.astype(np.float32)
    assert tiny.predict(as_f32, pb="line").dtype == np.float64
    ints = np.zeros((5, 2), dtype=np.int64)
    assert tiny.predict(ints, pb="line").shape == (5, 2)


def test_streaming_recogniser_matches_batch(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["sine"][:120]
    rec = tiny.recognise(xy)
    r = tiny.recogniser()
    assert r.labels == tiny.labels
    steps = [r.push(row) for row in xy]
    np.testing.assert_array_equal(np.array([s.prediction for s in steps]), rec.prediction)
    np.testing.assert_array_equal(np.array([s.pb for s in steps]), rec.pb)
    assert [s.label for s in steps] == rec.labels
    np.testing.assert_array_equal(r.pb, rec.pb[-1])
    owned_f64(steps[0].prediction, (2,))
    assert steps[-1].distance == pytest.approx(rec.distance[-1])
    assert r.observations == len(xy)
    ahead = r.forecast(25)
    owned_f64(ahead, (25, 2))
    np.testing.assert_array_equal(ahead[0], steps[-1].prediction)
    np.testing.assert_array_equal(r.forecast(), tiny.forecast(xy, 30))
    r.reset()
    assert r.observations == 0
    again = [r.push(tuple(row)) for row in xy[:5]]
    np.testing.assert_array_equal(again[4].pb, rec.pb[4])


def test_push_takes_an_observation_however_it_is_given(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    """Float64 arrays and tuples or lists of floats skip numpy's coercion: same steps as the rest."""
    xy = walks["sine"][:20]

    def steps(rows: Iterable[Any]) -> np.ndarray:
        r = tiny.recogniser()
        return np.array([np.concatenate([s.prediction, s.pb]) for s in (r.push(row) for row in rows)])

    expected = steps(xy)
    wide = np.zeros((20, 4))
    wide[:, ::2] = xy
    for rows in (
        [tuple(float(v) for v in row) for row in xy],  # Python floats
        [tuple(row) for row in xy],  # numpy float64 scalars
        xy.tolist(),
        wide[:, ::2],  # strided rows
        xy.astype(">f8"),  # not native byte order
        np.asfortranarray(xy),
    ):
        np.testing.assert_array_equal(steps(rows), expected)
    r = tiny.recogniser()
    assert r.push((1.5, 2)).prediction.shape == (2,)  # an int among them: numpy casts it
    with pytest.raises(srnpb.DataError, match="obs: expected real numbers, got an array of dtype bool"):
        r.push((True, False))
    with pytest.raises(srnpb.DataError, match="obs: expected 2 values, got 3"):
        r.push([1.0, 2.0, 3.0])


def test_baselines_and_paper_table(walks: Dict[str, np.ndarray]) -> None:
    xy = walks["line"]
    copy = srnpb.copy_last(xy)
    np.testing.assert_array_equal(copy, xy)
    cv = srnpb.constant_velocity(xy)
    np.testing.assert_allclose(cv[1:], 2 * xy[1:] - xy[:-1])
    table = srnpb.paper_table()
    assert [r["walk"] for r in table] == ["sine", "line", "circle", "sine2", "line2", "circle2"]
    assert table[0]["x"] == 0.0714 and table[3]["y"] == 0.1884
    assert srnpb.family("circle2") == "circle"


def test_rmse_numbers() -> None:
    a = np.zeros((4, 2))
    b = np.array([[0.0, 1.0], [0.0, -1.0], [2.0, 1.0], [0.0, -1.0]])
    np.testing.assert_allclose(srnpb.rmse(a, b), [1.0, 1.0])
