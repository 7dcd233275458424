"""srnpb.sweep: every combination times every seed, the same scores on threads, serially and on Ray."""

from __future__ import annotations

from typing import Any, Dict, List

import numpy as np
import pytest
from numpy.typing import NDArray

import srnpb

from shapes import recordings


def data(seed: int) -> Dict[str, List[NDArray[np.float64]]]:
    xs, ys = recordings(2, seed=seed)
    out: Dict[str, List[NDArray[np.float64]]] = {}
    for x, y in zip(xs, ys):
        out.setdefault(y, []).append(x)
    return out


SPACE: Dict[str, List[Any]] = {"hidden": [4, 6], "encoding": ["displacement", "egocentric"]}


def scores(result: srnpb.SweepResult) -> List[Any]:
    return [(r["hidden"], r["encoding"], r["seed"], r["score"], r["final_loss"]) for r in result.rows]


def test_threads_cover_the_grid_and_match_a_serial_run() -> None:
    train, test = data(0), data(1)
    threads = srnpb.sweep(train, SPACE, test=test, seeds=[0, 1], epochs=60)
    assert len(threads.rows) == 8
    assert [(r["hidden"], r["encoding"], r["seed"]) for r in threads.rows] == [
        (h, e, s) for h in (4, 6) for e in ("displacement", "egocentric") for s in (0, 1)]
    assert all(r["epochs"] == 60 and r["score"] < 0 for r in threads.rows)
    serial = srnpb.sweep(train, SPACE, test=test, seeds=[0, 1], epochs=60, workers=1)
    assert scores(serial) == scores(threads)
    best = max(threads.rows, key=lambda r: r["score"])
    assert threads.best_params == {"epochs": 60, "hidden": best["hidden"], "encoding": best["encoding"],
                                   "seed": best["seed"]}
    assert threads.best.config["hidden"] == best["hidden"]
    assert srnpb.one_step_score(threads.best, test) == best["score"]
    # The settings of the best mean over the seeds, reported beside the single best trial.
    means = {(h, e): (a["score"] + b["score"]) / 2 for a, b, h, e in (
        (r, q, r["hidden"], r["encoding"]) for r, q in zip(threads.rows[::2], threads.rows[1::2]))}
    (h, e), mean = max(means.items(), key=lambda kv: kv[1])
    assert threads.best_settings == {"epochs": 60, "hidden": h, "encoding": e}
    assert threads.best_mean == pytest.approx(mean, rel=1e-12)


def test_score_may_return_several_numbers() -> None:
    def both(model: srnpb.Model, test: Any) -> Dict[str, float]:
        return {"score": srnpb.one_step_score(model, test), "loss": model.meta["final_loss"]}

    result = srnpb.sweep(data(0), {"hidden": [4]}, score=both, epochs=5)
    (row,) = result.rows
    assert row["loss"] == row["final_loss"]
    pandas = pytest.importorskip("pandas")
    frame = result.frame()
    assert isinstance(frame, pandas.DataFrame) and list(frame["hidden"]) == [4]


def test_bad_sweeps_are_refused() -> None:
    with pytest.raises(srnpb.ParameterError, match="backend"):
        srnpb.sweep(data(0), SPACE, backend="dask")
    with pytest.raises(srnpb.ParameterError, match="seeds"):
        srnpb.sweep(data(0), {"seed": [1]})
    with pytest.raises(srnpb.ParameterError, match="no values"):
        srnpb.sweep(data(0), {"hidden": []})
    with pytest.raises(srnpb.ParameterError, match="'score' key"):
        srnpb.sweep(data(0), {"hidden": [4]}, score=lambda m, t: {"rmse": 1.0}, epochs=2)
    with pytest.raises(srnpb.ParameterError, match="hidden"):
        srnpb.sweep(data(0), {"hidden": [0]}, epochs=2)


def test_ray_gives_the_same_scores_as_threads() -> None:
    ray = pytest.importorskip("ray")
    train, test = data(0), data(1)
    threads = srnpb.sweep(train, SPACE, test=test, seeds=[0, 1], epochs=60)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        on_ray = srnpb.sweep(train, SPACE, test=test, seeds=[0, 1], epochs=60, backend="ray")
    finally:
        ray.shutdown()
    assert scores(on_ray) == scores(threads)
    assert on_ray.best_params == threads.best_params
    assert on_ray.best.to_json() == threads.best.to_json()
