"""Every bad input raises the right exception type with a message naming the problem."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable, Dict, List, cast

import numpy as np
import pytest

import srnpb


def test_hierarchy() -> None:
    for cls in (srnpb.DataError, srnpb.ParameterError, srnpb.DivergedError, srnpb.FormatError, srnpb.SimulationError):
        assert issubclass(cls, srnpb.SrnpbError)
    assert issubclass(srnpb.SrnpbError, ValueError)
    assert srnpb.SrnpbError.__module__ == "srnpb"


@pytest.mark.parametrize(
    "path, match",
    [
        ("zigzag", "zigzag"),
        ({"kind": "spiral"}, "spiral"),
        ({"kind": "sine", "amplitude": 0.5}, "wavenumber"),
        ({"kind": "line", "length": -1.0, "heading": 0.0}, "length"),
        ({"kind": "half_circle", "radius": 0.57, "turn": "up"}, "up"),
        ({"kind": "line", "length": float("nan"), "heading": 0.0}, "path"),
        ({"kind": "line", "length": object(), "heading": 0.0}, "path"),
        ({"kind": "composite", "segments": []}, "segment"),
        (
            {
                "kind": "composite",
                "segments": [
                    {"kind": "line", "length": 0.3},
                    {"kind": "line", "length": 0.3, "heading": 1.0},
                ],
            },
            r"segments\[1\]\.heading = 1\.0 would be ignored",
        ),
        (42, "path"),
    ],
)
def test_bad_paths(path: Any, match: str) -> None:
    with pytest.raises(srnpb.ParameterError, match=match):
        srnpb.simulate(path)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"period": 0.0}, "period"),
        ({"sample": float("nan")}, "sample"),
        ({"physics_hz": -60.0}, "physics_hz"),
        ({"sway": 5.0}, "sway"),
        ({"noise": -1.0}, "noise"),
        ({"seed": -1}, "integer"),
    ],
)
def test_bad_walker_options(kw: Dict[str, Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        srnpb.simulate("line", **kw)


def test_bad_training_data(trained: Dict[str, np.ndarray]) -> None:
    xy = trained["line"]
    cases = [
        ({}, srnpb.DataError, "sequence"),
        ("xy", srnpb.DataError, "dict"),  # a list of arrays is fine: one PB per recording
        ([xy, xy[:, 0]], srnpb.DataError, r"data\[1\].*shape"),
        ({"a": xy[:, 0]}, srnpb.DataError, "shape"),
        ({"a": xy[None]}, srnpb.DataError, "shape"),
        ({"a": xy[:1]}, srnpb.DataError, "at least 2"),
        ({"a": xy[:0]}, srnpb.DataError, "empty"),
        ({"a": xy, "b": np.zeros((50, 3))}, srnpb.DataError, "3"),
        ({"a": np.where(np.arange(len(xy))[:, None] == 7, np.nan, xy)}, srnpb.DataError, r'data\["a"\].*row 7, column 0 is not finite'),
        ({"a": [[1.0, 2.0], [3.0]]}, srnpb.DataError, "xy|data"),
        ({"a": "not numbers"}, srnpb.DataError, "data"),
        ({"a": []}, srnpb.DataError, "empty list of recordings"),
        ({"a": [xy, xy[:, 0]]}, srnpb.DataError, r'data\["a"\]\[1\].*shape'),
        ({"": xy}, srnpb.DataError, "label"),
        ({3: xy}, srnpb.DataError, "label"),
    ]
    for data, exc, match in cases:
        with pytest.raises(exc, match=match):
            srnpb.train(cast(Any, data), epochs=1)


@pytest.mark.parametrize(
    "kw, exc, match",
    [
        ({"config": "fancy"}, srnpb.ParameterError, "fancy"),
        ({"config": {"hiden": 3}}, srnpb.ParameterError, "hiden"),
        ({"config": {"eta_bp": "fast"}}, srnpb.ParameterError, "config"),
        ({"hidden": 0}, srnpb.ParameterError, "hidden"),
        ({"hidden": -2}, srnpb.ParameterError, "integer"),
        ({"pb": 10**30}, srnpb.ParameterError, "integer"),
        ({"encoding": "polar"}, srnpb.ParameterError, "polar"),
        ({"optimizer": "lbfgs"}, srnpb.ParameterError, "lbfgs"),
        ({"epochs": 0}, srnpb.ParameterError, "epochs"),
        ({"eta_bp": float("nan")}, srnpb.ParameterError, "eta_bp"),
        ({"eta_pb": -1.0}, srnpb.ParameterError, "eta_pb"),
        ({"every": 0}, srnpb.ParameterError, "every"),
        ({"callback": 3}, srnpb.ParameterError, "callable"),
    ],
)
def test_bad_training_settings(trained: Dict[str, np.ndarray], kw: Dict[str, Any], exc: type, match: str) -> None:
    with pytest.raises(exc, match=match):
        srnpb.train(trained, **kw)


def test_divergence_is_an_error(trained: Dict[str, np.ndarray]) -> None:
    # Linear outputs, no clipping and a huge rate: the loss overflows within a few epochs.
    with pytest.raises(srnpb.DivergedError, match="epoch"):
        srnpb.train(trained, config={"output_activation": "linear", "clip": None}, optimizer="sgd", eta_bp=1e6, epochs=200)
    # Adam with clipping keeps the numbers finite; the loss growing 1000-fold gives it away.
    with pytest.raises(srnpb.DivergedError, match=r"times the first epoch's.*eta_bp \(--eta-bp, now 1000000\.0\)"):
        srnpb.train(trained, eta_bp=1e6, epochs=300)
    # One update at an absurd rate left finite weights of 1e308 and a model predicting NaN (found
    # by scripts/fuzz_python.py): the weights after the last update are checked too.
    with pytest.raises(srnpb.DivergedError, match=r"at epoch 1 \(after the last update: loss or weights not finite\)"):
        srnpb.train({"line": trained["line"][:40]}, config="paper", optimizer="adam", eta_bp=1e308, epochs=1)


def test_bad_model_inputs(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["sine"][:50]
    with pytest.raises(srnpb.DataError, match="shape"):
        tiny.recognise(xy[:, 0])
    with pytest.raises(srnpb.DataError, match="3|width|2"):
        tiny.recognise(np.zeros((10, 3)))
    with pytest.raises(srnpb.DataError, match="finite"):
        tiny.recognise(np.full((10, 2), np.inf))
    with pytest.raises(srnpb.DataError, match="finite"):
        tiny.predict(np.full((10, 2), np.nan), pb="sine")
    with pytest.raises(srnpb.DataError, match="walk"):
        tiny.predict(xy, pb="walk")
    with pytest.raises(srnpb.DataError, match="pb"):
        tiny.predict(xy, pb=[0.1, 0.2])
    with pytest.raises(srnpb.DataError, match="zigzag"):
        tiny.generate("zigzag", steps=10)
    with pytest.raises(ValueError, match="integer"):
        tiny.generate("sine", steps=-1)
    with pytest.raises(srnpb.DataError, match="start"):
        tiny.generate("sine", steps=3, start=np.zeros((2, 2, 2)))
    with pytest.raises(srnpb.DataError, match="finite"):
        tiny.generate("sine", steps=3, start=(np.nan, 0.0))
    with pytest.raises(srnpb.ParameterError, match="window"):
        tiny.recognise(xy, window=0)
    with pytest.raises(srnpb.ParameterError, match="eta"):
        tiny.recognise(xy, eta=float("nan"))
    with pytest.raises(srnpb.DataError, match="start_pb"):
        tiny.recognise(xy, start_pb=[1.0])
    with pytest.raises(srnpb.DataError, match="prefix"):
        tiny.forecast(xy[0], horizon=3)
    with pytest.raises(srnpb.DataError, match="pb"):
        tiny.nearest([0.0])
    r = tiny.recogniser()
    with pytest.raises(srnpb.DataError, match="obs"):
        r.push((1.0, 2.0, 3.0))
    with pytest.raises(srnpb.DataError, match="finite"):
        r.push((np.nan, 2.0))
    with pytest.raises(srnpb.DataError, match="shape|width|length|rows"):
        srnpb.rmse(np.zeros((3, 2)), np.zeros((4, 2)))


def test_missing_and_broken_files(tiny: srnpb.Model, tmp_path: Path) -> None:
    missing = tmp_path / "nope" / "m.json"
    with pytest.raises(FileNotFoundError) as info:
        srnpb.load(missing)
    assert info.value.filename == str(missing)
    assert str(info.value) == f"[Errno 2] No such file or directory: '{missing}'"
    with pytest.raises(FileNotFoundError):
        srnpb.Trajectory.read_csv(tmp_path / "nope.csv")
    with pytest.raises(OSError):
        tiny.save(tmp_path / "nope" / "m.json")
    with pytest.raises(OSError):
        srnpb.load(tmp_path)  # a directory

    broken = tmp_path / "broken.json"
    broken.write_text(tiny.to_json()[:200])
    with pytest.raises(srnpb.FormatError):
        srnpb.load(broken)
    foreign = tmp_path / "foreign.json"
    foreign.write_text(json.dumps({"name": "not a model", "layers": [1, 2]}))
    with pytest.raises(srnpb.FormatError):
        srnpb.load(foreign)
    doc = json.loads(tiny.to_json())
    version_key = next(k for k in doc if "version" in k)
    doc[version_key] = 999
    with pytest.raises(srnpb.FormatError, match="999"):
        srnpb.Model.from_json(json.dumps(doc))
    with pytest.raises(srnpb.FormatError):
        srnpb.Model.from_json("")
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(srnpb.FormatError, match="NUL byte"):
        srnpb.load(binary)
    binary.write_bytes(b"{\xff\xfe garbage")
    with pytest.raises(srnpb.FormatError, match="UTF-8"):
        srnpb.load(binary)
    bad_csv = tmp_path / "bad.csv"
    bad_csv.write_text("x,y\n1.0,2.0\n3.0,oops\n")
    with pytest.raises(srnpb.FormatError, match="3|oops"):
        srnpb.Trajectory.read_csv(bad_csv)


def test_errors_are_not_panics(tiny: srnpb.Model) -> None:
    # Extreme but finite values must come back as numbers or as ValueErrors, never as a panic.
    big = np.full((20, 2), 1e300)
    for call in (lambda: tiny.recognise(big), lambda: tiny.predict(big, pb="sine"), lambda: tiny.forecast(big, 5)):
        try:
            call()
        except ValueError:
            pass


@pytest.mark.parametrize(
    "call",
    [
        "m.generate('line', steps=10**15)",
        "m.forecast(xy[:10], horizon=10**15)",
        "m.recognise(xy, window=2**63)",
        "m.recogniser(window=10**12)",
    ],
)
def test_huge_counts_do_not_crash(call: str) -> None:
    # In a child process: an allocation failure would abort the interpreter, not raise.
    script = (
        "import numpy as np, srnpb\n"
        "xy = srnpb.simulate('line')\n"
        "m = srnpb.train({'line': xy}, epochs=1, hidden=2)\n"
        "try:\n"
        f"    {call}\n"
        "except ValueError as e:\n"
        "    print('ValueError', e)\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith("ValueError"), done.stdout


@pytest.mark.parametrize(
    "xy, dtype",
    [
        (np.ones((40, 2), dtype=complex), "complex"),
        (np.ones((40, 2), dtype=bool), "bool"),
        (np.full((40, 2), "1.5"), "<U3"),
        ([[True, False]] * 40, "bool"),
        (np.array([[1.0, 2.0]] * 40, dtype=object), "object"),
    ],
)
# An integer ramp's steps are far from the walks' the model learned: it says so.
@pytest.mark.filterwarnings("ignore:.*times as long as the model's training steps")
def test_only_real_number_arrays_are_taken(tiny: srnpb.Model, xy: Any, dtype: str) -> None:
    """Complex, bool, string and object arrays are refused, not cast (True as 1, 1+2j as 1)."""
    with pytest.raises(srnpb.DataError, match=f"xy: expected real numbers, got an array of dtype {dtype}"):
        tiny.recognise(xy)
    with pytest.raises(srnpb.DataError, match="real numbers"):
        srnpb.train({"line": xy}, epochs=1)
    # Integers of any width and float32 are real numbers.
    for ok in (np.arange(80, dtype=np.int16).reshape(40, 2), np.ones((40, 2), dtype=np.float32)):
        assert tiny.recognise(ok).prediction.shape == (40, 2)


def test_unaligned_float64_reads_as_its_aligned_copy(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    """A float64 view at an odd byte offset of a buffer (numpy allows it) gives what its aligned
    copy gives, to the bit: read through an aligned view, it would be undefined behaviour
    (a debug build of the extension panicked)."""
    walk = np.ascontiguousarray(walks["line"], dtype=np.float64)
    raw = np.zeros(walk.nbytes + 1, dtype=np.uint8)
    raw[1:] = np.frombuffer(walk.tobytes(), dtype=np.uint8)
    odd = np.frombuffer(raw.data, dtype=np.float64, offset=1).reshape(walk.shape)
    assert not odd.flags.aligned
    strided = np.frombuffer(raw.data, dtype=np.float64, offset=1).reshape(walk.shape)[::2]
    assert not strided.flags.aligned and not strided.flags.c_contiguous
    other = raw.copy()
    other[1:] = np.frombuffer(walk.astype(">f8").tobytes(), dtype=np.uint8)
    swapped = np.frombuffer(other.data, dtype=">f8", offset=1).reshape(walk.shape)
    assert not swapped.flags.aligned
    for xy, same in ((odd, walk), (strided, walk[::2].copy()), (swapped, walk)):
        got, want = tiny.recognise(xy), tiny.recognise(same)
        assert np.array_equal(got.prediction, want.prediction)
        assert np.array_equal(got.pb, want.pb)


def test_bool_is_not_a_count(tiny: srnpb.Model, trained: Dict[str, np.ndarray]) -> None:
    with pytest.raises(TypeError, match="expected an integer, got bool"):
        tiny.recognise(trained["line"], window=cast(Any, True))
    with pytest.raises(TypeError, match="got bool"):
        tiny.generate("line", steps=cast(Any, True))


def test_real_arguments_too_large_for_a_float_or_bool_are_refused(tiny: srnpb.Model, trained: Dict[str, np.ndarray]) -> None:
    """Found by scripts/fuzz_python.py: 10**400 as a rate, period or spacing raised OverflowError
    (no documented type); True was taken as 1.0."""
    xy = trained["line"][:60]
    huge: Any = 10**400
    calls: List[Callable[[Any], object]] = [
        lambda v: tiny.recognise(xy, eta=v),
        lambda v: tiny.forecast(xy, 3, eta=v),
        lambda v: tiny.recogniser(eta=v),
        lambda v: tiny.with_sample_period(v),
        lambda v: srnpb.resample(np.arange(3.0), np.zeros((3, 2)), v),
        lambda v: srnpb.path_points("line", v),
        lambda v: srnpb.simulate("line", sway=v),
        lambda v: srnpb.imitate(tiny, xy, eta=v),
        lambda v: srnpb.train(trained, epochs=1, eta_bp=v),
        lambda v: srnpb.train(trained, epochs=1, train_noise=v),
    ]
    for call in calls:
        with pytest.raises(srnpb.ParameterError, match=r"expected a real number, got 1000000000000000000000000000000000000000\.\.\. \(401 characters\): too large for a float"):
            call(huge)
        with pytest.raises(TypeError, match="expected a real number, got bool"):
            call(True)
    # Other numbers still are numbers.
    assert tiny.recognise(xy, eta=1).prediction.shape == xy.shape
    assert tiny.with_sample_period(cast(Any, np.float32(0.04))).sample_period == pytest.approx(0.04)


# The warning that the steps are far from the model's comes first; the refusal is the point.
@pytest.mark.filterwarnings("ignore:.*times as long as the model's training steps")
def test_values_far_beyond_the_training_scale_are_refused_not_nan(tiny: srnpb.Model, trained: Dict[str, np.ndarray]) -> None:
    """Found by scripts/fuzz_python.py: one position of 1e154 m made every later prediction NaN
    (squared errors overflowed); data of 1e300 m trained a model that predicted NaN."""
    xy = trained["line"][:60].copy()
    xy[10, 0] = 1e154
    match = r"in network units.*is .*e\d+, beyond the ±1e100 a network takes .*another unit"
    with pytest.raises(srnpb.DataError, match=match):
        tiny.recognise(xy)
    r = tiny.recogniser()
    r.push(xy[9])
    with pytest.raises(srnpb.DataError, match=match):
        r.push(xy[10])
    with pytest.raises(srnpb.DataError, match=match):
        tiny.predict(trained["line"] * 1e160, pb="line")
    big = {k: v * 1e300 for k, v in trained.items()}
    model = srnpb.train(big, epochs=3, hidden=4, seed=1)
    prediction = model.recognise(big["line"]).prediction
    assert np.isfinite(prediction).all()
    same = srnpb.train(trained, epochs=3, hidden=4, seed=1).recognise(trained["line"]).prediction
    np.testing.assert_allclose(prediction / 1e300, same, rtol=0, atol=1e-12)


def test_out_of_range_pb_is_refused_alike_in_generate_and_recognise(tiny: srnpb.Model, trained: Dict[str, np.ndarray]) -> None:
    """One rule for a given PB vector: inside the open range of the squash (tanh: (-1, 1)), never clipped."""
    pb = np.array([0.0, 1.5, 0.0])
    match = r"value 1 lies outside the open range \(-1, 1\)"
    with pytest.raises(srnpb.ParameterError, match=match):
        tiny.generate(pb, steps=5)
    with pytest.raises(srnpb.ParameterError, match=match):
        tiny.recognise(trained["line"], start_pb=pb)
    inside = np.array([0.0, 0.9, 0.0])
    assert tiny.generate(inside, steps=5).shape == (5, 2)


def test_messages_name_row_and_column_and_row_counts() -> None:
    xy = np.zeros((40, 2))
    xy[20, 1] = np.nan
    with pytest.raises(srnpb.DataError, match="row 20, column 1 is not finite"):
        srnpb.train({"line": xy}, epochs=1)
    with pytest.raises(srnpb.DataError, match="expected 40 rows, got 10"):
        srnpb.one_step_rmse(np.zeros((40, 2)), np.zeros((10, 2)))


def test_a_model_file_without_checksum_loads_with_a_warning(tiny: srnpb.Model, tmp_path: Path) -> None:
    """A version 2 file has no checksum: it loads, warning that damage or an edit went unnoticed."""
    doc = json.loads(tiny.to_json())
    del doc["checksum"]
    doc["version"] = 2
    doc["weights"]["b_o"][0] += 1e-3
    text = json.dumps(doc)
    path = tmp_path / "old.json"
    path.write_text(text)
    loads: List[Callable[[], srnpb.Model]] = [lambda: srnpb.Model.from_json(text), lambda: srnpb.Model(text),
                                              lambda: srnpb.load(path), lambda: srnpb.Model.load(str(path))]
    for load in loads:
        with pytest.warns(UserWarning, match="version 2 model file, without a checksum: loaded unchecked"):
            m = load()
        assert m.labels == tiny.labels
    with pytest.warns(UserWarning, match="old.json"):
        srnpb.load(path)
    # Saved again it is sealed: no warning (warnings are errors in these tests).
    sealed = tmp_path / "sealed.json"
    with pytest.warns(UserWarning):
        srnpb.load(path).save(sealed)
    assert srnpb.load(sealed).labels == tiny.labels
    doc["weights"]["v"]["data"][0] = 1e308
    with pytest.raises(srnpb.FormatError, match="weights hold 1e308"):
        srnpb.Model.from_json(json.dumps(doc))


def test_a_walk_in_another_unit_than_the_model_warns(tiny: srnpb.Model, walks: Dict[str, np.ndarray]) -> None:
    xy = walks["circle"][:60]
    tiny.recognise(xy)  # warnings are errors in these tests: none here
    for call in (lambda a: tiny.recognise(a), lambda a: tiny.forecast(a, horizon=3), lambda a: srnpb.imitate(tiny, a)):
        with pytest.warns(UserWarning, match=r"(xy|prefix): its steps are \S+ times as long as the model's training"):
            try:
                call(xy * 1e3)
            except srnpb.SrnpbError:
                pass  # refused after the warning (beyond the network's scale): fine too
