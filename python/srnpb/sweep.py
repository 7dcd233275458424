"""Sweeps: train and score every combination of settings and seeds, on threads or on Ray."""

from __future__ import annotations

import itertools
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from ._srnpb import Model, ParameterError, one_step_rmse, train

__all__ = ["SweepResult", "sweep", "one_step_score"]

Score = Callable[[Model, Mapping[str, Any]], Union[float, Mapping[str, float]]]


def _several(value: Any) -> bool:
    return isinstance(value, (list, tuple)) and np.ndim(value[0]) == 2


def _recordings(value: Any) -> List[Any]:
    return list(value) if _several(value) else [value]


def one_step_score(model: Model, data: Mapping[str, Any]) -> float:
    """Minus the mean one-step RMSE (data units) of online recognition over every recording;
    recordings with times (a ``from_frame`` result's ``.t``) are brought to the model's sample
    period first, as training and ``srnpb recognise`` do."""
    times = getattr(data, "t", None)
    errors = []
    for label, value in data.items():
        recs = _recordings(value)
        if times is None:
            stamps: List[Any] = [None] * len(recs)
        else:
            stamps = list(times[label]) if _several(value) else [times[label]]
        for xy, t in zip(recs, stamps):
            rec = model.recognise(xy, t=t)
            errors.append(one_step_rmse(rec.xy, rec.prediction).mean())
    return -float(np.mean(errors))


@dataclass
class SweepResult:
    """What ``sweep`` found: one row per trial, and the best trial's model and settings."""

    rows: List[Dict[str, Any]]
    """Per trial: its settings, ``seed``, ``score`` (plus any other numbers the score function
    returned), ``epochs``, ``final_loss`` and ``seconds``, in the order the trials were listed."""
    best: Model
    """The model of the highest-scoring trial (the first of equals)."""
    best_params: Dict[str, Any] = field(default_factory=dict)
    """That trial's settings and seed: the luckiest seed of its settings, which another seed may
    not repeat."""
    best_settings: Dict[str, Any] = field(default_factory=dict)
    """The settings (no seed) whose mean score over the seeds is highest (the first of equals):
    what to train with next, with any seed."""
    best_mean: float = float("nan")
    """That mean score."""

    def frame(self) -> Any:
        """The rows as a pandas DataFrame (needs pandas)."""
        import pandas as pd  # type: ignore[import-untyped,unused-ignore]

        return pd.DataFrame(self.rows)


def _trial(
    data: Mapping[str, Any],
    params: Dict[str, Any],
    score: Score,
    test: Mapping[str, Any],
    stop: Optional[threading.Event] = None,
) -> Dict[str, Any]:
    """Train and score one trial (its training raises KeyboardInterrupt once ``stop`` is set);
    the row of the results table and the model's JSON."""
    start = time.perf_counter()
    model = train(data, **(params if stop is None else _stoppable(params, stop)))
    value = score(model, test)
    scores = {"score": value} if isinstance(value, (int, float)) else dict(value)
    if "score" not in scores:
        raise ParameterError(f"score returned {sorted(scores)} without a 'score' key")
    meta = model.meta
    return {
        **params,
        **{k: float(v) for k, v in scores.items()},
        "epochs": meta["epochs"],
        "final_loss": meta["final_loss"],
        "seconds": time.perf_counter() - start,
        "model": model.to_json(),
    }


def _stoppable(params: Dict[str, Any], stop: threading.Event) -> Dict[str, Any]:
    """``params`` whose training raises KeyboardInterrupt once ``stop`` is set: Python runs
    signal handlers on the main thread only, so a trial on a worker thread never sees Ctrl-C."""
    user = params.get("callback")

    def callback(epoch: int, loss: float) -> Any:
        if stop.is_set():
            raise KeyboardInterrupt("the sweep was interrupted")
        return None if user is None else user(epoch, loss)

    return {**params, "callback": callback}


def _run_threads(
    data: Mapping[str, Any], trials: List[Dict[str, Any]], score: Score, test: Mapping[str, Any], workers: int
) -> List[Dict[str, Any]]:
    stop = threading.Event()
    pool = ThreadPoolExecutor(max_workers=workers)
    try:
        rows = list(pool.map(lambda p: _trial(data, p, score, test, stop), trials))
    except BaseException:
        # Ctrl-C reaches this (main) thread: the queued trials are dropped, the running ones stop
        # at their next epoch, and the interrupt is raised now rather than after them.
        stop.set()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return rows


def _run_ray(
    data: Mapping[str, Any], trials: List[Dict[str, Any]], score: Score, test: Mapping[str, Any]
) -> List[Dict[str, Any]]:
    try:
        import ray  # type: ignore[import-untyped,unused-ignore]
    except ImportError:
        raise ImportError('backend="ray" needs Ray: pip install "srnpb[ray]"') from None
    if not ray.is_initialized():
        ray.init()
    # One CPU per trial, and training's own thread pool held to it, so trials do not oversubscribe.
    task = ray.remote(num_cpus=1, runtime_env={"env_vars": {"RAYON_NUM_THREADS": "1"}})(_trial)
    data_ref, test_ref = ray.put(data), ray.put(test)
    return list(ray.get([task.remote(data_ref, p, score, test_ref) for p in trials]))


def sweep(
    data: Mapping[str, Any],
    space: Mapping[str, Sequence[Any]],
    *,
    score: Optional[Score] = None,
    test: Optional[Mapping[str, Any]] = None,
    seeds: Iterable[int] = (0,),
    backend: str = "threads",
    workers: Optional[int] = None,
    **fixed: Any,
) -> SweepResult:
    """Train and score every combination of ``space``'s values for every seed.

    ``data``: what ``srnpb.train`` takes. ``space``: keyword of ``srnpb.train`` -> values to try,
    e.g. ``{"hidden": [10, 20], "encoding": ["position", "egocentric"]}``; ``fixed`` keywords are
    passed to every trial. ``score(model, test) -> float`` (higher is better; or a dict of numbers
    with a ``"score"`` key, all kept as columns) defaults to ``one_step_score`` (minus the mean
    one-step RMSE of online recognition); ``test`` (like ``data``) defaults to ``data``.
    ``backend="threads"`` runs ``workers`` (default: the CPU count) trials at once in this process
    (training releases the GIL); ``backend="ray"`` runs one Ray task per trial (``ray.init()`` is
    called if Ray is not initialised; call ``ray.init(address=...)`` first for a cluster). Trials
    are deterministic, so both backends give the same scores. Returns a ``SweepResult``:
    ``best_params`` is the single best trial (seed included), ``best_settings`` the settings with
    the best mean score over the seeds. Ctrl-C raises KeyboardInterrupt at once (threads: the
    running trials stop at their next epoch).
    """
    if backend not in ("threads", "ray"):
        raise ParameterError(f'backend: expected "threads" or "ray", got {backend!r}')
    clash = sorted(set(space) & (set(fixed) | {"seed", "progress", "callback"}))
    if clash:
        raise ParameterError(f"space: {clash} cannot be swept here (given twice, or use seeds=)")
    empty = [k for k, v in space.items() if len(v) == 0]
    if empty:
        raise ParameterError(f"space[{empty[0]!r}]: no values to try")
    seed_list = list(seeds)
    if not seed_list:
        raise ParameterError("seeds: no seeds")
    names = list(space)
    trials = [
        {**fixed, **dict(zip(names, values)), "seed": seed}
        for values in itertools.product(*(space[n] for n in names))
        for seed in seed_list
    ]
    score_fn = one_step_score if score is None else score
    test_data = data if test is None else test
    if backend == "ray":
        rows = _run_ray(data, trials, score_fn, test_data)
    else:
        n = workers if workers is not None else (os.cpu_count() or 1)
        if n < 1:
            raise ParameterError(f"workers: expected at least 1, got {n}")
        rows = _run_threads(data, trials, score_fn, test_data, n)
    best = max(range(len(rows)), key=lambda i: (rows[i]["score"], -i))
    model = Model.from_json(rows[best]["model"])
    for row in rows:
        del row["model"]
    # The trials list each setting's seeds one after another.
    k = len(seed_list)
    means = [float(np.mean([r["score"] for r in rows[i : i + k]])) for i in range(0, len(rows), k)]
    settled = max(range(len(means)), key=lambda i: (means[i], -i))
    settings = {key: v for key, v in trials[settled * k].items() if key != "seed"}
    return SweepResult(rows=rows, best=model, best_params=dict(trials[best]), best_settings=settings,
                       best_mean=means[settled])
