"""Sample periods, time units and position units: Python does what `srnpb train` / `recognise` /
`forecast` do, bit for bit (the rule lives in srnpb-core, `conform_training` and `Timed::conform`)."""

from __future__ import annotations

import csv
import io
import os
import pickle
import subprocess
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import pytest
from numpy.typing import NDArray

import srnpb

F64 = NDArray[np.float64]
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def walks() -> Dict[str, srnpb.Trajectory]:
    """A line and a circle at 32 ms, the line again at 40 ms (the sim's walks, metres)."""
    return {
        "line": srnpb.simulate_walk("line", seed=0),
        "circle": srnpb.simulate_walk("circle", seed=0),
        "slow": srnpb.simulate_walk("line", seed=1, sample=0.04),
    }


def test_train_records_the_first_period_and_resamples_the_others(walks: Dict[str, srnpb.Trajectory]) -> None:
    line, slow = walks["line"], walks["slow"]
    model = srnpb.train({"line": line.xy, "slow": slow.xy}, t={"line": line.t, "slow": slow.t}, epochs=5)
    assert model.sample_period == srnpb.sample_period(line.t)
    assert model.sample_period == pytest.approx(0.032)
    # The same as resampling by hand and recording the period: what the core rule does.
    by_hand = srnpb.train(
        {"line": line.xy, "slow": srnpb.resample(slow.t, slow.xy, model.sample_period)}, epochs=5
    ).with_sample_period(model.sample_period)
    assert model.to_json() == by_hand.to_json()
    # Lists of recordings take lists of times; without times there is no period.
    many = srnpb.train({"line": [line.xy, slow.xy]}, t={"line": [line.t, slow.t]}, epochs=2)
    assert many.sample_period == model.sample_period
    assert srnpb.train({"line": line.xy}, epochs=2).sample_period is None
    listed = srnpb.train([slow.xy, line.xy], t=[slow.t, line.t], epochs=2)
    assert listed.sample_period == srnpb.sample_period(slow.t)


def test_recognise_forecast_generate_resample_to_the_models_period(
    walks: Dict[str, srnpb.Trajectory],
) -> None:
    line, circle, slow = walks["line"], walks["circle"], walks["slow"]
    model = srnpb.train({"line": line.xy, "circle": circle.xy}, t={"line": line.t, "circle": circle.t}, epochs=5)
    p = model.sample_period
    assert p is not None
    rec = model.recognise(slow.xy, t=slow.t)
    same = srnpb.resample(slow.t, slow.xy, p)
    np.testing.assert_array_equal(rec.xy, same)
    np.testing.assert_array_equal(rec.prediction, model.recognise(same).prediction)
    assert rec.t is not None and len(rec.t) == len(rec) == len(same)
    np.testing.assert_allclose(np.diff(rec.t), p, rtol=1e-9)
    assert rec.t[0] == slow.t[0]
    back = pickle.loads(pickle.dumps(rec))
    assert back.t is not None
    np.testing.assert_array_equal(back.t, rec.t)
    np.testing.assert_array_equal(back.xy, rec.xy)
    # Within 1 % of the period the walk is used as it is, like the command line.
    near = model.recognise(line.xy, t=line.t * 1.005)
    np.testing.assert_array_equal(near.xy, line.xy)
    np.testing.assert_array_equal(near.prediction, model.recognise(line.xy).prediction)
    # Without times: no resampling, and rec.t is None.
    assert model.recognise(slow.xy).t is None and len(model.recognise(slow.xy)) == len(slow)
    np.testing.assert_array_equal(model.forecast(slow.xy[:60], t=slow.t[:60]), model.forecast(srnpb.resample(slow.t[:60], slow.xy[:60], p)))
    np.testing.assert_array_equal(
        model.generate("line", 5, start=slow.xy[:20], t=slow.t[:20]),
        model.generate("line", 5, start=srnpb.resample(slow.t[:20], slow.xy[:20], p)),
    )
    done = srnpb.imitate(model, slow.xy, t=slow.t, seed=3)
    np.testing.assert_array_equal(done.recognition.xy, same)


def test_times_in_milliseconds(walks: Dict[str, srnpb.Trajectory]) -> None:
    line, circle = walks["line"], walks["circle"]
    # A mouse log: t = 0, 10, 20 ms. Read as seconds it would be resampled 1000x.
    t_ms = 10.0 * np.arange(len(line))
    model = srnpb.train({"line": line.xy, "circle": circle.xy[: len(line)]}, t={"line": t_ms, "circle": t_ms},
                        time_unit="ms", epochs=3)
    assert model.sample_period == pytest.approx(0.01)
    rec = model.recognise(line.xy, t=t_ms, time_unit="ms")
    np.testing.assert_array_equal(rec.xy, line.xy)
    np.testing.assert_array_equal(rec.prediction, model.recognise(line.xy, t=t_ms / 1000.0).prediction)
    with pytest.raises(srnpb.ParameterError, match='"s" or "ms"'):
        model.recognise(line.xy, t=t_ms, time_unit="sec")
    with pytest.raises(srnpb.ParameterError, match="no t was given"):
        model.recognise(line.xy, time_unit="ms")
    with pytest.raises(srnpb.ParameterError, match="no t was given"):
        srnpb.train({"line": line.xy}, time_unit="ms", epochs=1)
    with pytest.raises(srnpb.ParameterError, match="no start was given"):
        model.generate("line", 5, t=t_ms[:3])
    # Bad times name the recording they belong to.
    with pytest.raises(srnpb.ParameterError, match=r't of data\["line"\]\[1\]: .*strictly increasing'):
        srnpb.train({"line": [line.xy, line.xy]}, t={"line": [t_ms, t_ms[::-1]]}, epochs=1)
    with pytest.raises(srnpb.ParameterError, match=r"t of xy: .*one time per row"):
        model.recognise(line.xy, t=t_ms[:-1])
    with pytest.raises(srnpb.DataError, match=r't: no times for data\["circle"\]'):
        srnpb.train({"line": line.xy, "circle": circle.xy}, t={"line": t_ms}, epochs=1)


@pytest.mark.parametrize("column, unit, period", [("t_ms", None, 0.01), ("t", "ms", 0.01), ("t", None, 10.0),
                                                  ("t_s", None, 10.0), ("t_ms", "ms", 0.01)])
def test_from_frame_reads_the_time_unit_and_train_records_the_period(
    walks: Dict[str, srnpb.Trajectory], column: str, unit: Optional[str], period: float
) -> None:
    pd = pytest.importorskip("pandas")
    rows = [(i, 10.0 * k, x, y, name) for i, name in enumerate(("line", "circle"))
            for k, (x, y) in enumerate(walks[name].xy[:120])]
    df = pd.DataFrame(rows, columns=["seq_id", column, "x", "y", "label"])
    data = srnpb.from_frame(df, id="seq_id", t=column, label="label", time_unit=unit)
    assert data.t is not None and list(data.t) == ["line", "circle"]
    np.testing.assert_array_equal(data.t["line"][0][:3], np.array([0.0, 10.0, 20.0]) * (period / 10.0))
    model = srnpb.train(data, epochs=2)
    assert model.sample_period == pytest.approx(period)
    assert srnpb.from_frame(df, id="seq_id", label="label").t is None


def test_from_frame_refuses_a_unit_the_column_contradicts() -> None:
    pd = pytest.importorskip("pandas")
    df = pd.DataFrame({"id": [0, 0, 0], "t_ms": [0.0, 10.0, 20.0], "x": [0.0, 1.0, 2.0], "y": [0.0, 0.0, 0.0]})
    with pytest.raises(srnpb.ParameterError, match="contradicts the time column `t_ms`"):
        srnpb.from_frame(df, id="id", t="t_ms", time_unit="s")
    with pytest.raises(srnpb.ParameterError, match="no t was given"):
        srnpb.from_frame(df, id="id", time_unit="ms")
    with pytest.raises(srnpb.ParameterError, match="seconds already"):
        srnpb.train(srnpb.from_frame(df, id="id", t="t_ms"), time_unit="ms", epochs=1)


def test_sweep_scores_a_frame_at_the_models_period(walks: Dict[str, srnpb.Trajectory]) -> None:
    pd = pytest.importorskip("pandas")
    parts = [("line", walks["line"]), ("line", walks["slow"]), ("circle", walks["circle"])]
    rows = [(i, t, x, y, name) for i, (name, w) in enumerate(parts) for t, (x, y) in zip(w.t, w.xy)]
    data = srnpb.from_frame(pd.DataFrame(rows, columns=["id", "t", "x", "y", "label"]), id="id", t="t", label="label")
    model = srnpb.train(data, epochs=3)
    assert model.sample_period == srnpb.sample_period(walks["line"].t)
    # The 40 ms recording is scored resampled, as it was trained; without times it is not.
    p = model.sample_period
    want = [srnpb.one_step_rmse(r.xy, r.prediction).mean()
            for r in (model.recognise(w.xy, t=w.t) for _, w in parts)]
    assert len(model.recognise(walks["slow"].xy, t=walks["slow"].t)) == len(srnpb.resample(walks["slow"].t, walks["slow"].xy, p))
    assert srnpb.one_step_score(model, data) == -float(np.mean(want))
    plain = {k: v for k, v in data.items()}
    assert srnpb.one_step_score(model, plain) != srnpb.one_step_score(model, data)
    result = srnpb.sweep(data, {"hidden": [4]}, seeds=[0], epochs=3)
    assert result.rows[0]["score"] == srnpb.one_step_score(srnpb.train(data, hidden=4, epochs=3, seed=0), data)


def test_the_unit_is_recorded_and_named(walks: Dict[str, srnpb.Trajectory], tmp_path: Path) -> None:
    line = walks["line"]
    px = srnpb.train({"line": 500 * line.xy}, unit="px", epochs=2)
    assert px.unit == "px" and 'unit="px"' in repr(px)
    px.save(tmp_path / "m.json")
    assert srnpb.load(tmp_path / "m.json").unit == "px"
    assert pickle.loads(pickle.dumps(px)).unit == "px"
    bare = srnpb.train({"line": line.xy}, epochs=2)
    assert bare.unit is None and 'unit="data units"' in repr(bare)
    for bad in ("", " px", "a,b", "x" * 33):
        with pytest.raises(srnpb.ParameterError, match="unit"):
            srnpb.train({"line": line.xy}, unit=bad, epochs=1)


def test_the_bar_says_so_when_the_held_out_recordings_choose_no_epochs(capsys: pytest.CaptureFixture[str]) -> None:
    k = np.arange(40.0)[:, None]
    # 50 straight walks: with the skip path constant velocity is exact, so no epoch beats epoch 0.
    straight = [np.hstack([0.01 * k * np.cos(a), 0.01 * k * np.sin(a)]) for a in np.linspace(0.0, 3.0, 50)]
    model = srnpb.train(straight, epochs=30, progress=True)
    assert model.meta["epochs"] == 0
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1].split("\r")[-1]
    assert last.startswith("train  0 epochs: no epoch beat the untrained model"), last
    assert "nan" not in last
    # A normal run ends on the time network's own count, not the shape network's.
    srnpb.train(straight[:3], epochs=7, progress=True)
    last = capsys.readouterr().err.strip().splitlines()[-1].split("\r")[-1]
    assert last.startswith("train  100% |") and "7/7 epochs" in last, last


def cli() -> Optional[Path]:
    """The newest `srnpb` binary cargo built in this checkout, if any."""
    found = [p for p in (ROOT / "target" / "release" / "srnpb", ROOT / "target" / "debug" / "srnpb") if p.exists()]
    return max(found, key=lambda p: p.stat().st_mtime) if found else None


def run(*args: str) -> str:
    exe = cli()
    assert exe is not None
    done = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=600,
                          env={**os.environ, "RAYON_NUM_THREADS": os.environ.get("RAYON_NUM_THREADS", "2")})
    assert done.returncode == 0, done.stderr
    return done.stdout


def columns(path: Path) -> Tuple[List[str], F64]:
    """Header and float rows of a CSV the command wrote (non-numeric columns as NaN)."""
    rows = list(csv.reader(io.StringIO(path.read_text())))
    def num(v: str) -> float:
        try:
            return float(v)
        except ValueError:
            return float("nan")
    return rows[0], np.array([[num(v) for v in r] for r in rows[1:]])


@pytest.mark.skipif(cli() is None, reason="no srnpb binary built here (cargo build --release)")
def test_the_command_line_and_python_agree_bit_for_bit(walks: Dict[str, srnpb.Trajectory], tmp_path: Path) -> None:
    files = {}
    for name, traj in walks.items():
        files[name] = tmp_path / f"{name}.csv"
        traj.to_csv(files[name])
    # A mouse-style log of the circle: t in milliseconds, under a t_ms header.
    circle = walks["circle"]
    ms = tmp_path / "circle_ms.csv"
    ms.write_text("t_ms,x,y\n" + "".join(f"{1000 * t!r},{x!r},{y!r}\n" for t, (x, y) in zip(circle.t.tolist(), circle.xy.tolist())))
    model_file = tmp_path / "m.json"
    run("train", str(files["line"]), str(files["slow"]), str(ms), "--label", "line,line,circle", "--epochs", "20",
        "--unit", "m", "-o", str(model_file), "-q")
    read = {name: srnpb.read_csv(path) for name, path in files.items()}
    circle_t = np.array([1000 * t for t in circle.t.tolist()]) / 1000.0  # what reading t_ms gives
    model = srnpb.train({"line": [read["line"].xy, read["slow"].xy], "circle": read["circle"].xy},
                        t={"line": [read["line"].t, read["slow"].t], "circle": circle_t}, epochs=20, unit="m")
    assert srnpb.load(model_file).to_json() == model.to_json()
    assert model.sample_period == srnpb.sample_period(read["line"].t)

    trace = tmp_path / "trace.csv"
    out = run("recognise", str(model_file), str(files["slow"]), "-o", str(trace))
    assert "resampled" in out and "one-step RMSE" in out and " m)" in out, out
    header, rows = columns(trace)
    rec = model.recognise(read["slow"].xy, t=read["slow"].t)
    assert rec.t is not None
    np.testing.assert_array_equal(rows[:, header.index("t")], rec.t)
    np.testing.assert_array_equal(rows[:, [header.index("x"), header.index("y")]], rec.xy)
    np.testing.assert_array_equal(rows[:, [header.index("pred_x"), header.index("pred_y")]], rec.prediction)
    np.testing.assert_array_equal(rows[:, [header.index(f"pb{k + 1}") for k in range(rec.pb.shape[1])]], rec.pb)

    ahead = tmp_path / "ahead.csv"
    run("forecast", str(model_file), str(files["slow"]), "--at", "80", "--horizon", "12", "-o", str(ahead), "-q")
    header, rows = columns(ahead)
    prefix = rec.xy[:80]
    np.testing.assert_array_equal(rows[:, [header.index("x"), header.index("y")]], model.forecast(prefix, 12))
    # Times in ms through --time-unit and time_unit: the same recognition.
    plain_ms = tmp_path / "slow_ms.csv"
    slow = read["slow"]
    plain_ms.write_text("t,x,y\n" + "".join(f"{1000 * t!r},{x!r},{y!r}\n" for t, (x, y) in zip(slow.t.tolist(), slow.xy.tolist())))
    run("recognise", str(model_file), str(plain_ms), "--time-unit", "ms", "-o", str(trace), "-q")
    header, rows = columns(trace)
    rec_ms = model.recognise(slow.xy, t=np.array([1000 * t for t in slow.t.tolist()]), time_unit="ms")
    np.testing.assert_array_equal(rows[:, [header.index("pred_x"), header.index("pred_y")]], rec_ms.prediction)


def test_read_csv_takes_the_time_unit(tmp_path: Path) -> None:
    text = "t,x,y\n0,0,0\n40,0.01,0\n80,0.02,0\n"
    path = tmp_path / "walk.csv"
    path.write_text(text)
    ms = srnpb.Trajectory.read_csv(path, time_unit="ms")
    np.testing.assert_array_equal(ms.t, np.array([0.0, 40.0, 80.0]) / 1000.0)
    np.testing.assert_array_equal(srnpb.Trajectory.from_csv_string(text, time_unit="ms").t, ms.t)
    np.testing.assert_array_equal(srnpb.read_csv(path).t, [0.0, 40.0, 80.0])  # seconds by default
    named = text.replace("t,", "t_ms,", 1)
    np.testing.assert_array_equal(srnpb.Trajectory.from_csv_string(named).t, ms.t)
    with pytest.raises(srnpb.ParameterError, match='"s" or "ms"'):
        srnpb.Trajectory.read_csv(path, time_unit="h")
    with pytest.raises(srnpb.SrnpbError, match="contradicts the time column `t_ms`"):
        srnpb.Trajectory.from_csv_string(named, time_unit="s")
