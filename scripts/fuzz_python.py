#!/usr/bin/env python3
"""Fuzzes srnpb's Python entry points, the side examples/fuzz.rs cannot reach: the binding's
conversions of Python objects (numpy arrays of every dtype and layout, lists, odd keywords) and the
calls behind them.

Targets, each fed generated inputs and mutants of valid ones (a case that returns a value joins
the target's corpus, 256 at most, and is mutated further by redrawing one to three of its
arguments):

- model: mutated model files (byte and JSON tree mutations of small trained models, sealed and
  version 2) through Model(text), Model.from_json, srnpb.load and Model.load (str or Path, the
  bytes written to a file), Model.__setstate__; a model that loads is used (recognise, generate,
  forecast, nearest, classify) and must serialise back to the same JSON, and it warns that it is
  unchecked exactly when its text is version 2 (no checksum).
- csv: mutated CSV text through Trajectory.from_csv_string, Trajectory.read_csv, srnpb.read_csv
  with every time_unit; a trajectory that reads must survive to_csv_string and pickling unchanged.
- path: mutated path specs (dicts, JSON text, preset names, non-JSON Python values) through
  path_points with odd spacings, and simulate / simulate_walk with odd walker options for the
  specs at most 2 m long (a walk of 100 m is valid and takes a minute).
- arrays: a small trained model's recognise, predict, generate, forecast, classify, nearest,
  recogniser (push, forecast, pickling), with_sample_period, and rmse, one_step_rmse, copy_last,
  constant_velocity, resample, sample_period, fed positions, times and PB vectors of odd dtypes
  (ints, float16, longdouble, bool, complex, str, datetime, object, structured, big-endian),
  shapes and layouts (empty, 0-d, 1-d, 3-d, transposed, strided, Fortran, read-only, masked,
  lists, ragged lists, objects whose __array__ raises), NaN, infinities, huge and tiny values,
  and keywords of every wrong type, sign and size.
- train: srnpb.train with odd data layouts, labels and times, and bad keyword hyperparameters
  and config dicts (epochs always small: a valid long training is slow by design).
- imitate: srnpb.imitate with odd walks, start poses, recogniser and walker options.

Every case must return a value or raise one of the exception types the API documents: ValueError
(SrnpbError and its subclasses; UnicodeError for text that is not UTF-8), TypeError (an argument of
the wrong Python type), OSError (file calls only). Anything else (a pyo3 PanicException, which is a
BaseException, any other exception, a warning other than that of a walk's steps far from the
model's), a broken invariant (a non-finite result from finite inputs within ±1e300, a round trip
that changes values, a version 2 model text loading without its warning) or a case slower than
1 s in three runs (one slow run on a loaded machine can be the scheduler) is a failure: saved
under --out (a .txt
with the case and traceback, and a .pickle for --replay) and the run exits 1. The fuzzing runs in
a worker process; should the worker die (a Rust abort, a segfault) or stop making progress for
60 s, it is run again to save the case it stopped on.

    python scripts/fuzz_python.py [--target all|model,csv,...] [--execs N] [--seed S] [--out DIR]
    python scripts/fuzz_python.py --replay FILE.pickle ...

prints, per target, executions, seconds, values returned, documented errors, failures and the
slowest execution. Deterministic from --seed (each target has its own stream). No coverage
feedback. python/tests/test_fuzz.py runs a short fuzz; the long run's numbers are in
docs/measurements.md.
"""

from __future__ import annotations

import argparse
import array
import copy
import functools
import io
import json
import math
import mmap
import os
import pickle
import random
import re
import struct
import subprocess
import sys
import tempfile
import time
import traceback
import warnings
from dataclasses import dataclass, field
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Type

import numpy as np
from numpy.typing import NDArray

import srnpb

F64 = NDArray[np.float64]

#: A case slower than this in three runs is a hang: above what a valid `train` costs by design
#: (the evidence readout alone trains for about a second on two cores, 1.3-1.5 s on a slow one).
HANG = 3.0
#: Most valid cases kept per target besides its seeds.
CORPUS = 256
#: Longest text input made, bytes.
MAX_LEN = 1 << 16
#: Deepest nesting a tree mutation makes.
MAX_DEPTH = 200
#: A worker whose case count has not moved for this long is stuck.
STUCK = 60.0
#: The worker's exit code when the fuzzer's own code fails (not a case of the API's).
HARNESS_FAILED = 3
#: Longest walk simulated, metres (the walker covers about 0.1 m/s; 100 m paths are valid).
MAX_SIM_LENGTH = 2.0
#: The core's limits, to probe both sides of them.
MAX_STEPS = 10_000_000
MAX_WINDOW = 100_000
MAX_UNITS = 1024

DOCUMENTED: Tuple[Type[BaseException], ...] = (ValueError, TypeError)
WITH_FILES: Tuple[Type[BaseException], ...] = (ValueError, TypeError, OSError)


class Invariant(Exception):
    """A call returned, but with a wrong value."""


class CallbackRaised(Exception):
    """Raised by a training callback on purpose: train must pass it through unchanged."""


# ---------------------------------------------------------------------------------------------
# Interesting values


INTERESTING = [
    "0", "-0", "1", "-1", "1e308", "-1e308", "1e309", "5e-324", "1e-320", "NaN", "inf", "-inf",
    "18446744073709551616", "4294967296", "9007199254740993", "0.1", "1e12", '""', "null", "true",
    "[]", "{}", "\ufeff", "\r\n",
]
TOKENS = ["{", "}", "[", "]", '"', ",", ":", "\n", "#", ";", "\t", "\0"]
NUMBER = re.compile(rb"[0-9][0-9.eE+-]*")


class Raising:
    """An array-like whose conversion fails with an exception numpy does not expect."""

    def __array__(self, dtype: Any = None, copy: Any = None) -> Any:
        raise RuntimeError("__array__ failed")


class NotAnArray:
    """An array-like whose __array__ returns something that is not an array."""

    def __array__(self, dtype: Any = None, copy: Any = None) -> Any:
        return [[1.0, 2.0]]


class Floaty:
    """A number-like: __float__ works, it is not a float."""

    def __float__(self) -> float:
        return 0.5


def counts(*edges: int) -> List[Any]:
    """Values for a count keyword: valid small ones, `edges` (a limit and one past it; a valid
    limit only where it is cheap: 10**7 generated steps take seconds by design), wrong types."""
    out: List[Any] = [0, 1, 2, 3, 5, 10, 30, 31, 100, -1, -(2**63), 2**63, 2**64, 10**30]
    return out + [True, False, 1.0, 2.5, "3", np.int64(3), np.uint8(2), float("nan"), [3], None, *edges]


REALS: List[Any] = [
    0.0, -0.0, 5e-324, 1e-300, 0.01, 0.1, 0.5, 1.0, 2.0, -1.0, 1e300, 1e308, math.inf, -math.inf,
    math.nan, 10**400, -(10**400), True, 3, "0.5", 1j, np.float32(0.5), np.float64("nan"),
    np.int64(2), Decimal("0.5"), Fraction(1, 3), Floaty(), [0.5], None,
]
TIME_UNITS: List[Any] = [None, None, "s", "ms", "", "S", "sec", "us", "ms\0", 0, b"ms"]
LABELS: List[Any] = ["sine", "circle", "", "nope", "sine\0", "é", 3, None, b"sine"]


def pick(rng: random.Random, values: Sequence[Any]) -> Any:
    return values[rng.randrange(len(values))]


#: Inputs beyond this magnitude leave the finiteness oracle out: a prediction adds a step to a
#: position, and near the float limit (1.8e308) the true next position can exceed it, where inf
#: is IEEE's answer.
ORACLE_RANGE = 1e300


def out_of_range(v: Any, depth: int = 0) -> bool:
    """Whether `v` holds NaN, an infinity or a number beyond ORACLE_RANGE (no oracle then)."""
    if depth > 20:
        return False
    if isinstance(v, bool):
        return False
    if isinstance(v, (int, np.integer)):
        return abs(int(v)) > ORACLE_RANGE
    if isinstance(v, (float, np.floating)):
        return not abs(float(v)) <= ORACLE_RANGE  # NaN too
    if isinstance(v, (complex, np.complexfloating)):
        z = complex(v)
        return not (abs(z.real) <= ORACLE_RANGE and abs(z.imag) <= ORACLE_RANGE)
    if isinstance(v, np.ndarray):
        if v.dtype.kind in "fciu":
            with np.errstate(all="ignore"):
                return not bool((np.abs(v) <= ORACLE_RANGE).all())
        if v.dtype.kind == "O":
            return any(out_of_range(x, depth + 1) for x in v.ravel()[:10000])
        return False
    if isinstance(v, (list, tuple)):
        return any(out_of_range(x, depth + 1) for x in v)
    if isinstance(v, dict):
        return any(out_of_range(x, depth + 1) for x in v.values())
    return False


# ---------------------------------------------------------------------------------------------
# Mutations of text and JSON (the Rust fuzzer's, in Python)


def mutate_bytes(rng: random.Random, data: bytes, other: bytes) -> bytes:
    out = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        n = len(out)
        at = rng.randint(0, n)
        op = rng.randrange(9)
        if op == 0 and n:
            out[min(at, n - 1)] ^= 1 << rng.randrange(8)
        elif op == 1:
            out.insert(at, rng.randrange(256))
        elif op == 2 and n:
            del out[at : at + rng.randint(1, 16)]
        elif op == 3 and n:
            start = rng.randrange(n)
            out[at:at] = out[start : start + rng.randint(1, 64)]
        elif op == 4 and other:
            start = rng.randrange(len(other))
            cut = min(at + rng.randint(0, 64), n)
            out[at:cut] = other[start : start + rng.randint(1, 256)]
        elif op == 5:
            # A number of the input replaced by an interesting one.
            word = pick(rng, INTERESTING).encode()
            m = NUMBER.search(out, at) or NUMBER.search(out)
            if m:
                out[m.start() : m.end()] = word
            else:
                out[at:at] = word
        elif op == 6:
            out[at:at] = pick(rng, TOKENS).encode()
        elif op == 7 and n:
            del out[at:]
        else:
            # A run of one byte: long fields, deep nesting.
            out[at:at] = bytes([pick(rng, b'9[{",a')]) * (1 << rng.randrange(14))
    return bytes(out[:MAX_LEN])


def random_value(rng: random.Random, depth: int, python: bool = False) -> Any:
    """A random JSON value; with `python`, also values json.dumps refuses or changes."""
    n = 9 if python else 7
    k = rng.randrange(5 if depth == 0 else n)
    if k == 0:
        return None
    if k == 1:
        return rng.random() < 0.5
    if k == 2:
        return rng.randrange(-3, 300)
    if k == 3:
        try:
            return json.loads(pick(rng, INTERESTING))
        except ValueError:
            return rng.random()
    if k == 4:
        return pick(rng, ["", "a", "line", "sine", "left", "right", "half_circle", "waypoints"])
    if k == 5:
        return [random_value(rng, depth - 1, python) for _ in range(rng.randrange(4))]
    if k == 6:
        return {"kind": random_value(rng, 0), "x": random_value(rng, depth - 1, python)}
    if k == 7:
        return pick(rng, [math.nan, math.inf, 10**400, (1.0, 2.0), b"line", np.float64(0.5)])
    return pick(rng, [{1, 2}, object(), np.zeros((2, 2)), Decimal("1.5"), "x" * 100_000])


def json_paths(v: Any, at: Tuple[Any, ...], out: List[Tuple[Any, ...]]) -> None:
    if isinstance(v, list):
        for i, item in enumerate(v):
            json_paths(item, at + (i,), out)
    elif isinstance(v, dict):
        for k, item in v.items():
            json_paths(item, at + (k,), out)
    out.append(at)


def mutate_tree(rng: random.Random, value: Any, python: bool = False) -> Any:
    """A tree mutant of a JSON value (mutated in place): a node replaced, removed, duplicated,
    its number scaled or made a huge integer. Nesting grows by at most one level a mutation and
    stops at MAX_DEPTH (serde_json refuses 128 levels, Python recursion ends near 1,000)."""
    root = [value]
    nodes: List[Tuple[Any, ...]] = []
    json_paths(value, (0,), nodes)
    for _ in range(rng.randint(1, 3)):
        where = pick(rng, nodes)
        parent: Any = root
        try:
            for key in where[:-1]:
                parent = parent[key]
            key = where[-1]
            node = parent[key]
        except (KeyError, IndexError, TypeError):
            continue
        if not isinstance(parent, (list, dict)):
            continue  # an earlier mutation of this round put a string where a container was
        op = rng.randrange(5)
        if op == 0:
            parent[key] = random_value(rng, 2, python)
        elif op == 1:
            if isinstance(node, list) and node:
                del node[rng.randrange(len(node))]
            elif isinstance(node, dict) and node:
                del node[pick(rng, list(node))]
            else:
                parent[key] = None
        elif op == 2:
            if isinstance(node, list) and node:
                i = rng.randrange(len(node))
                node.insert(i, copy.deepcopy(node[i]))
            elif len(where) < MAX_DEPTH:
                parent[key] = [node, copy.deepcopy(node)]
        elif op == 3 and isinstance(node, (int, float)) and not isinstance(node, bool) and abs(node) < 1e308:
            parent[key] = float(node) * pick(rng, [-1.0, 0.0, 1e-300, 1e300, 2.0, 0.5, 1e6])
        elif op == 4 and isinstance(node, int) and not isinstance(node, bool):
            parent[key] = pick(rng, [0, 1, 2, 2**64 - 1, 2**32, 2**40, node + 1])
    return root[0]


# ---------------------------------------------------------------------------------------------
# Odd arrays


def odd_values(rng: random.Random, a: F64) -> F64:
    """`a` with odd numbers: NaN or infinities here and there, huge, tiny or constant values."""
    a = a.copy()
    r = rng.random()
    flat = a.reshape(-1)
    with np.errstate(all="ignore"):
        if r < 0.12 and flat.size:
            for _ in range(rng.randint(1, 3)):
                flat[rng.randrange(flat.size)] = pick(rng, [math.nan, math.inf, -math.inf])
        elif r < 0.28:
            a *= 10.0 ** pick(rng, [-300, -30, -8, 3, 30, 150, 300, 306, 308])
        elif r < 0.36:
            a += pick(rng, [1e6, 1e15, -1e300, 1e308])
        elif r < 0.44 and flat.size:
            for _ in range(rng.randint(1, 3)):
                flat[rng.randrange(flat.size)] = pick(rng, [1e308, -1e308, 5e-324, -0.0, 1e154])
        elif r < 0.50 and len(a):
            a[:] = a[0] if rng.random() < 0.5 else a[rng.randrange(len(a))]
        elif r < 0.54 and len(a) > 2:
            a[1::2] = a[0:-1:2]
    return a


def odd_layout(rng: random.Random, a: F64) -> Any:
    """`a` as the caller might hand it over: another dtype, shape, layout or container."""
    if rng.random() < 0.45:
        return a
    k = rng.randrange(40)
    with np.errstate(all="ignore"):
        try:
            if k < 12:
                dtype = pick(rng, [
                    np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint64, np.float16,
                    np.float32, np.longdouble, np.complex128, np.bool_, object,
                ])
                return a.astype(dtype)
            if k == 12:
                return a.astype(">f8")
            if k == 13:
                return a.astype("U32")
            if k == 14:
                return a.astype("S32")
            if k == 15:
                return np.nan_to_num(a).astype(np.int64).astype("datetime64[s]")
            if k == 16:
                return np.nan_to_num(a).astype(np.int64).astype("timedelta64[ms]")
            if k == 17 and a.ndim == 2 and a.shape[1] == 2:
                return np.ascontiguousarray(a).view([("x", "f8"), ("y", "f8")]).reshape(-1)
            if k == 18:
                return np.asfortranarray(a)
            if k == 19:
                return a[::-1]
            if k == 20:
                return a[::2]
            if k == 21:
                return a[:, ::-1] if a.ndim == 2 else a
            if k == 22:
                return a.T
            if k == 23:
                return a.reshape(-1)
            if k == 24:
                return a[None]
            if k == 25:
                return a[..., None]
            if k == 26:
                return np.float64(a.reshape(-1)[0]) if a.size else np.float64(1.0)
            if k == 27:
                return np.broadcast_to(a[:1], a.shape) if len(a) else a
            if k == 28:
                ro = a.copy()
                ro.flags.writeable = False
                return ro
            if k == 29:
                return np.ma.masked_array(a, mask=np.zeros(a.shape, bool))
            if k == 30:
                return a.tolist()
            if k == 31:
                return tuple(tuple(r) for r in a.tolist()) if a.ndim == 2 else a.tolist()
            if k == 32:
                rows = a.tolist()
                if rows and isinstance(rows[0], list) and rows[0]:
                    rows[rng.randrange(len(rows))] = rows[0][:-1]
                return rows
            if k == 33:
                rows = a.tolist()
                if rows:
                    rows[rng.randrange(len(rows))] = None
                return rows
            if k == 34:
                return pick(rng, ["xy", b"xy", {"x": 1}, {1, 2}, 3, 2.5, None, Raising(), NotAnArray()])
            if k == 35:
                return array.array("d", a.reshape(-1).tolist())
            if k == 36:
                return np.zeros((0, 2)) if rng.random() < 0.5 else np.zeros((2, 0))
            if k == 37:
                return np.zeros((len(a), pick(rng, [1, 3, 4])))
            if k == 38:
                return [Decimal(str(v)) for v in a.reshape(-1)[:4].tolist()]
            return a.astype(np.float32).astype(np.float64)
        except (ValueError, TypeError, OverflowError):
            return a


def walk(rng: random.Random, ctx: Context, lengths: Sequence[int] = (0, 1, 2, 3, 5, 30, 31, 60, 100)) -> Any:
    """Positions (T, 2) of a simulated walk, with odd values and an odd layout."""
    base = pick(rng, ctx.walks)[0]
    n = pick(rng, list(lengths))
    start = rng.randrange(max(1, len(base) - n))
    return odd_layout(rng, odd_values(rng, base[start : start + n]))


def times(rng: random.Random, ctx: Context, rows: int, unit: Any) -> Any:
    """Times for `rows` rows in `unit` (None: seconds): near the models' period, or odd."""
    period = ctx.period * pick(rng, [1.0, 1.0, 0.5, 2.0, 1.005, 1.02, 10.0, 0.1])
    t0 = pick(rng, [0.0, 5.0, -3.0, 1e9, 1.7e9])
    t = t0 + period * np.arange(rows, dtype=float)
    if unit == "ms":
        t = t * 1000.0
    r = rng.random()
    with np.errstate(all="ignore"):
        if r < 0.08:
            t = t[::-1].copy()
        elif r < 0.16 and rows > 2:
            t[rows // 2] = t[rows // 2 - 1]
        elif r < 0.22 and rows:
            t[rng.randrange(rows)] = pick(rng, [math.nan, math.inf, -math.inf])
        elif r < 0.3:
            t = t[: max(0, rows + pick(rng, [-1, 1, 5]))] if rows else np.arange(3.0)
        elif r < 0.34:
            t = t[:, None]
        elif r < 0.4 and unit == "ms":
            t = np.round(t).astype(np.int64)
        elif r < 0.44:
            t = np.full(rows, t0)
        elif r < 0.52 and rows > 1:
            t = t0 + np.cumsum(np.abs(np.sin(np.arange(rows, dtype=float))) * period + 1e-9)
        elif r < 0.56 and rows > 1:
            t[-1] = pick(rng, [1e12, 1e300, 1e308])
    return odd_layout(rng, t) if rng.random() < 0.2 else t


def pb_value(rng: random.Random, ctx: Context, model: srnpb.Model) -> Any:
    """A PB: a label, a vector in range, or an odd one."""
    if rng.random() < 0.4:
        return pick(rng, model.labels + LABELS)
    n = len(next(iter(model.pb.values())))
    v = np.array([rng.uniform(0.05, 0.95) for _ in range(n)])
    r = rng.random()
    if r < 0.3:
        v = np.array(pick(rng, [[], [0.5] * (n + 1), [0.5] * max(0, n - 1)]), dtype=float)
    elif r < 0.5 and n:
        v[rng.randrange(n)] = pick(rng, [0.0, 1.0, -1.0, 1e-320, 1 - 1e-16, 2.0, math.nan, 1e308])
    return odd_layout(rng, v)


# ---------------------------------------------------------------------------------------------
# The cases, the targets and their calls


@dataclass
class Case:
    """One execution: a call and its arguments (plain, picklable values)."""

    target: str
    call: str
    kw: Dict[str, Any]

    @functools.cached_property
    def finite(self) -> bool:
        """Whether every argument is finite and within ORACLE_RANGE (the oracle applies)."""
        return not any(out_of_range(v) for v in self.kw.values())

    def __getstate__(self) -> Dict[str, Any]:
        """The call and its arguments: a replay judges them afresh."""
        return {k: v for k, v in self.__dict__.items() if k != "finite"}


@dataclass
class Context:
    """What every case may use: walks, small trained models, a directory for files."""

    walks: List[Tuple[F64, F64]]
    models: Dict[str, srnpb.Model]
    period: float
    model_texts: List[bytes]
    csv_texts: List[bytes]
    paths: List[Any]
    tmp: Path


#: An argument generator: (rng, context, the current value or None) -> a new value.
ArgGen = Callable[[random.Random, Context, Any], Any]


@dataclass
class Call:
    name: str
    invoke: Callable[[Context, Case], bool]
    required: Dict[str, ArgGen]
    optional: Dict[str, ArgGen] = field(default_factory=dict)
    allowed: Tuple[Type[BaseException], ...] = DOCUMENTED
    weight: int = 1


def choice(values: Sequence[Any]) -> ArgGen:
    return lambda rng, ctx, old: pick(rng, values)


def quiet(fn: Callable[[], Any]) -> Any:
    """Runs a follow-up call, for which a documented error is a fine answer too."""
    try:
        return fn()
    except DOCUMENTED:
        return None


def finite(case: Case, what: str, values: Any) -> None:
    """The oracle: finite inputs (within ORACLE_RANGE) give finite results, or an error, never
    NaN or inf silently."""
    a = np.asarray(values, dtype=float)
    if case.finite and not np.isfinite(a).all():
        bad = np.argwhere(~np.isfinite(a))[:3].tolist()
        raise Invariant(f"{what}: non-finite values from finite inputs, at {bad}")


def same(what: str, a: Any, b: Any) -> None:
    if not np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True):
        raise Invariant(f"{what}: changed in a round trip")


def model_of(ctx: Context, kw: Dict[str, Any]) -> srnpb.Model:
    return ctx.models[kw.get("model", "default")]


def with_model(ctx: Context, case: Case) -> Tuple[srnpb.Model, Dict[str, Any]]:
    """The case's model and its other arguments (a copy, to pop the positional ones from)."""
    kw = dict(case.kw)
    return ctx.models[kw.pop("model", "default")], kw


# -- model files


def model_text(rng: random.Random, ctx: Context, old: Any) -> Any:
    pool = ctx.model_texts
    base = old if isinstance(old, bytes) else pick(rng, pool)
    if rng.random() < 0.5:
        try:
            value = json.loads(base)
            return json.dumps(mutate_tree(rng, value), allow_nan=True).encode()
        except (ValueError, RecursionError):
            pass
    return mutate_bytes(rng, base, pick(rng, pool))


def decoded(kw: Dict[str, Any]) -> str:
    data: bytes = kw["text"]
    return data.decode("utf-8", kw.get("errors", "replace"))


def exercise_model(ctx: Context, m: srnpb.Model) -> None:
    """Uses a model that loaded: every property, the modes, and its JSON round trip."""
    _ = (m.labels, m.pb, m.dim, m.config, m.meta, m.sample_period, m.unit, repr(m))
    text = m.to_json()
    if srnpb.Model.from_json(text).to_json() != text:
        raise Invariant("model JSON: changed in a round trip")
    xy = np.tile(ctx.walks[0][0][:40], (1, max(1, m.dim)))[:, : m.dim]
    quiet(lambda: m.recognise(xy).prediction)
    if m.labels:
        quiet(lambda: m.generate(m.labels[0], 10))
        quiet(lambda: m.nearest(m.pb[m.labels[0]]))
    quiet(lambda: m.forecast(xy, 5))
    if len(m.labels) > 1:
        quiet(lambda: m.classify(xy))


def invoke_model(ctx: Context, case: Case) -> bool:
    """Loads the case's text; a model from a version 2 text (no checksum) comes with a
    UserWarning that it is unchecked, one from a sealed text with no warning."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m = loaded_model(ctx, case.kw)
    unchecked = [w for w in caught if issubclass(w.category, UserWarning) and "unchecked" in str(w.message)]
    if len(unchecked) != len(caught):
        raise Invariant(f"model: unexpected warnings {[str(w.message) for w in caught]}")
    text = case.kw["text"] if case.kw["how"] in ("load", "Model.load") else decoded(case.kw)
    version = json.loads(text)["version"]
    if bool(unchecked) != (version == 2):
        raise Invariant(f"model: version {version} loaded with {len(unchecked)} 'unchecked' warnings")
    exercise_model(ctx, m)
    return True


def loaded_model(ctx: Context, kw: Dict[str, Any]) -> srnpb.Model:
    how = kw["how"]
    if how in ("load", "Model.load"):
        path = ctx.tmp / "model.json"
        path.write_bytes(kw["text"])
        # bytes are not a path the API takes (TypeError), the others are.
        where: Any = {"str": str(path), "Path": path, "missing": ctx.tmp / "none" / "m.json", "dir": ctx.tmp,
                      "bytes": os.fsencode(path), "nul": str(path) + "\0"}[kw["path"]]
        return srnpb.load(where) if how == "load" else srnpb.Model.load(where)
    if how == "setstate":
        m = copy.copy(ctx.models["one"])
        m.__setstate__(decoded(kw))
        return m
    if how == "from_json":
        return srnpb.Model.from_json(decoded(kw))
    return srnpb.Model(decoded(kw))


# -- CSV


def csv_text(rng: random.Random, ctx: Context, old: Any) -> Any:
    pool = ctx.csv_texts
    base = old if isinstance(old, bytes) else pick(rng, pool)
    return mutate_bytes(rng, base, pick(rng, pool))


def invoke_csv(ctx: Context, case: Case) -> bool:
    kw = case.kw
    unit = kw.get("time_unit")
    how = kw["how"]
    if how == "from_csv_string":
        traj = srnpb.Trajectory.from_csv_string(decoded(kw), time_unit=unit)
    else:
        path = ctx.tmp / "walk.csv"
        path.write_bytes(kw["text"])
        read = srnpb.read_csv if how == "srnpb.read_csv" else srnpb.Trajectory.read_csv
        traj = read(path if kw.get("as_path") else str(path), time_unit=unit)
    _ = (traj.meta, len(traj), repr(traj))
    t, xy, heading = traj.t, traj.xy, traj.heading
    finite(case, "t", t)
    finite(case, "xy", xy)
    for back in (srnpb.Trajectory.from_csv_string(traj.to_csv_string()), pickle.loads(pickle.dumps(traj))):
        same("t", back.t, t)
        same("xy", back.xy, xy)
        same("heading", back.heading, heading)
    return True


# -- path specs


def path_spec(rng: random.Random, ctx: Context, old: Any) -> Any:
    seeds = ctx.paths
    base = copy.deepcopy(old if old is not None else pick(rng, seeds))
    r = rng.random()
    if isinstance(base, str) and r < 0.5:
        return mutate_bytes(rng, base.encode(), b"sine2circle").decode("utf-8", "replace")
    if r < 0.6:
        return mutate_tree(rng, base, python=rng.random() < 0.2)
    try:
        text = json.dumps(base).encode()
    except (TypeError, ValueError, RecursionError):
        return pick(rng, seeds)
    mutant = mutate_bytes(rng, text, json.dumps(pick(rng, seeds)).encode())
    try:
        return json.loads(mutant)
    except (ValueError, RecursionError):
        return mutant.decode("utf-8", "replace")


WALKER: Dict[str, ArgGen] = {
    "seed": choice([0, 1, 3, 2**64 - 1, 2**64, -1, True, 1.5, None]),
    "sway": choice([0.0, 0.01, 0.02, 0.03, 0.031, -0.01, math.nan, 1e308, 10**400, "0.02", None]),
    "period": choice([0.4, 0.8, 1.2, 0.39, 4.01, 0.0, -1.0, math.inf, math.nan, True, None]),
    "sample": choice([0.016, 0.032, 0.1, 0.5, 0.0, 1.01, -0.032, 5e-324, math.nan, None]),
    "physics_hz": choice([30.0, 60.0, 120.0, 29.9, 2000.1, 0.0, -60.0, math.inf, math.nan, 60, None]),
    "noise": choice([0.0, 0.001, 0.05, 0.051, -0.001, math.nan, math.inf, None]),
}


def invoke_path(ctx: Context, case: Case) -> bool:
    kw = case.kw
    spec = kw["path"]
    pts = srnpb.path_points(spec, kw["spacing"]) if "spacing" in kw else srnpb.path_points(spec)
    finite(case, "path_points", pts)
    if kw["call"] == "path_points":
        return True
    if len(pts) > 1 and float(np.hypot(*np.diff(pts, axis=0).T).sum()) > MAX_SIM_LENGTH:
        return True
    opts = {k: kw[k] for k in WALKER if k in kw}
    if kw["call"] == "simulate":
        finite(case, "simulate", srnpb.simulate(spec, **opts))
    else:
        traj = srnpb.simulate_walk(spec, **opts)
        finite(case, "simulate_walk", traj.xy)
        _ = (traj.t, traj.heading, traj.meta)
    return True


# -- the model's numeric entry points


def arg_model(rng: random.Random, ctx: Context, old: Any) -> Any:
    return pick(rng, ["default", "default", "paper", "one"])


def arg_walk(rng: random.Random, ctx: Context, old: Any) -> Any:
    return walk(rng, ctx)


def arg_count(*edges: int) -> ArgGen:
    values = counts(*edges)
    return lambda rng, ctx, old: pick(rng, values)


def arg_real(rng: random.Random, ctx: Context, old: Any) -> Any:
    return pick(rng, REALS)


def arg_unit(rng: random.Random, ctx: Context, old: Any) -> Any:
    return pick(rng, TIME_UNITS)


def arg_times(rng: random.Random, ctx: Context, old: Any) -> Any:
    return times(rng, ctx, pick(rng, [0, 1, 2, 3, 5, 30, 31, 60, 100]), pick(rng, TIME_UNITS))


def arg_pb_vector(rng: random.Random, ctx: Context, old: Any) -> Any:
    v = pb_value(rng, ctx, ctx.models["default"])
    return v if not isinstance(v, str) else [0.5, 0.5]


def arg_pb(rng: random.Random, ctx: Context, old: Any) -> Any:
    return pb_value(rng, ctx, pick(rng, list(ctx.models.values())))


def as_floats(x: Any) -> Optional[F64]:
    """`x` as a float array if numpy can make one (the harness's own conversion, quietly)."""
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            a: F64 = np.asarray(x, dtype=float)
            return a
    except Exception:
        return None


def rows_of(x: Any) -> int:
    a = as_floats(x)
    return len(a) if a is not None and a.ndim else 3


def resampled_rows(t: Any, unit: Any, period: float) -> float:
    """Rows that times `t` (in `unit`) resample to at `period` s (0 for times that are refused)."""
    a = as_floats(t)
    if a is None or a.size < 2 or not (np.isfinite(a).all() and period > 0):
        return 0.0
    return float(a.max() - a.min()) * (1e-3 if unit == "ms" else 1.0) / period


def affordable(rows: Sequence[float], budget: float) -> bool:
    """Whether recordings resampling to `rows` rows take well under a second: at most `budget` in
    all, or one so long that the core refuses it (over 10**7). A walk of 10**6 rows is valid and
    takes seconds by design."""
    return sum(rows) <= budget or max(rows) > 2 * MAX_STEPS


def walk_length(xy: Any) -> float:
    """The path length of positions `xy` (0 if they are not finite (T, 2) numbers)."""
    a = as_floats(xy)
    if a is None or a.ndim != 2 or a.shape[1] != 2 or not np.isfinite(a).all():
        return 0.0
    with np.errstate(all="ignore"):
        return float(np.hypot(*np.diff(a, axis=0).T).sum())


def median_step(t: Any, unit: Any) -> float:
    a = as_floats(t)
    if a is None or a.ndim != 1 or a.size < 2:
        return 0.0
    return float(np.median(np.diff(a))) * (1e-3 if unit == "ms" else 1.0)


def recognition_checks(case: Case, rec: Any) -> None:
    finite(case, "prediction", rec.prediction)
    finite(case, "pb", rec.pb)
    finite(case, "distance", rec.distance)
    finite(case, "confidences", rec.confidences)
    _ = (rec.xy, rec.t, rec.labels, rec.label, rec.confidence, len(rec), repr(rec))
    back = pickle.loads(pickle.dumps(rec))
    same("prediction", back.prediction, rec.prediction)
    same("pb", back.pb, rec.pb)


def invoke_recognise(ctx: Context, case: Case) -> bool:
    m, kw = with_model(ctx, case)
    recognition_checks(case, m.recognise(kw.pop("xy"), **kw))
    return True


def invoke_predict(ctx: Context, case: Case) -> bool:
    kw = case.kw
    m = model_of(ctx, kw)
    out = m.predict(kw["xy"], kw["pb"]) if "pb" in kw else m.predict(kw["xy"])
    finite(case, "predict", out)
    return True


def invoke_generate(ctx: Context, case: Case) -> bool:
    m, kw = with_model(ctx, case)
    finite(case, "generate", m.generate(kw.pop("pb"), kw.pop("steps", 30), kw.pop("start", None), **kw))
    return True


def invoke_forecast(ctx: Context, case: Case) -> bool:
    m, kw = with_model(ctx, case)
    finite(case, "forecast", m.forecast(kw.pop("prefix"), kw.pop("horizon", 30), **kw))
    return True


def invoke_classify(ctx: Context, case: Case) -> bool:
    c = model_of(ctx, case.kw).classify(case.kw["xy"])
    finite(case, "classify pb", c.pb)
    finite(case, "classify error", c.error)
    finite(case, "classify confidence", list(c.confidence.values()))
    _ = (c.label, repr(c))
    return True


def invoke_nearest(ctx: Context, case: Case) -> bool:
    label, distance, confidence = model_of(ctx, case.kw).nearest(case.kw["pb"])
    finite(case, "nearest", [distance, *confidence.values()])
    return True


def invoke_recogniser(ctx: Context, case: Case) -> bool:
    m, kw = with_model(ctx, case)
    rows, horizon = kw.pop("rows"), kw.pop("horizon", 30)
    r = m.recogniser(**kw)
    a = as_floats(rows)
    obs: List[Any] = list(a)[:40] if a is not None and a.ndim else [rows]
    for row in obs:
        step = r.push(row)
        finite(case, "push prediction", step.prediction)
        finite(case, "push pb", step.pb)
        _ = (step.label, step.distance, step.confidence, repr(step))
    finite(case, "recogniser forecast", r.forecast(horizon))
    back = pickle.loads(pickle.dumps(r))
    same("recogniser pb", back.pb, r.pb)
    _ = (r.observations, r.labels, repr(r))
    r.reset()
    return True


def invoke_metric(name: str) -> Callable[[Context, Case], bool]:
    fn = getattr(srnpb, name)

    def invoke(ctx: Context, case: Case) -> bool:
        kw = case.kw
        out = fn(kw["a"], kw["b"]) if "b" in kw else fn(kw["a"])
        np.asarray(out, dtype=float)
        return True

    return invoke


def invoke_resample(ctx: Context, case: Case) -> bool:
    kw = case.kw
    finite(case, "resample", srnpb.resample(kw["t"], kw["xy"], kw["period"]))
    return True


def invoke_sample_period(ctx: Context, case: Case) -> bool:
    finite(case, "sample_period", srnpb.sample_period(case.kw["t"]))
    return True


def invoke_with_period(ctx: Context, case: Case) -> bool:
    m = model_of(ctx, case.kw).with_sample_period(case.kw["period"])
    if m.sample_period is not None:
        finite(case, "sample_period", m.sample_period)
    return True


def invoke_to_seconds(ctx: Context, case: Case) -> bool:
    kw = case.kw
    srnpb._srnpb._to_seconds(kw["t"], kw["column"], kw.get("time_unit"))
    return True


# -- training


def stop_at_once(epoch: int, loss: float) -> bool:
    return False


def keep_going(epoch: int, loss: float) -> None:
    return None


def raise_from_callback(epoch: int, loss: float) -> None:
    raise CallbackRaised(f"epoch {epoch}")


CONFIG_FIELDS: Dict[str, List[Any]] = {
    "hidden": [1, 2, 4, 0, MAX_UNITS + 1, -1, 2.0],
    "pb": [1, 2, 0, MAX_UNITS + 1],
    "epochs": [1, 2, 0, -1],
    "chunk": [0, 5, 30, MAX_WINDOW + 1],
    "burn_in": [0, 5, 30, MAX_WINDOW + 1],
    "window": [1, 5, 30, 0, MAX_WINDOW + 1],
    "heading_span": [0, 5, 25, MAX_WINDOW + 1],
    "shape_networks": [0, 1, 2, 64, 65],
    "step_budget": [0, 100, 10**9],
    "holdout": [0.0, 0.1, 0.5, 0.6, -0.1],
    "residual": [True, False, "yes"],
    "output_activation": ["linear", "tanh", "logistic", "relu"],
    "hidden_activation": ["linear", "tanh", "logistic", ""],
    "pb_squash": ["linear", "tanh", "logistic"],
    "schedule": ["batch", "sequential", "random"],
    "recognition": ["paper", "gauss_newton", "newton"],
    "damping": [0.0, 0.1, -1.0, 1e300],
    "heading_smoothing": [0.0, 0.2, 1.0, 1.5, -0.1],
    "clip": [None, 1.0, 0.0, -1.0, 1e300],
    "pb_init": [0.0, 0.1, -1.0, 1e300],
    "init_scale": [1.0, 0.0, 1e-300, 1e300],
    "closed_loop": [0.0, 0.5, 1.0, 1.5],
    "train_noise": [0.0, 0.06, 1.0, -1.0, 1e300],
    "architecture": [{"kind": "srnpb"}, {"kind": "rnnpb", "context": 3}, {"kind": "rnnpb", "context": 0},
                     {"kind": "rnnpb"}, "srnpb"],
    "encoding": ["position", "displacement", "egocentric", "polar"],
    "optimizer": [{"kind": "sgd"}, {"kind": "adam", "beta1": 0.9, "beta2": 0.999, "eps": 1e-8},
                  {"kind": "momentum", "beta": 1.5}, {"kind": "adam"}, "adam"],
    "eta_bp": [0.01, 1e-300, 1e6, 0.0, -1.0],
    "eta_pb": [0.01, 1e300, 0.0],
    "eta_r": [0.5, 1e300, -0.5],
    "loss_target": [None, 0.0, 1.0, -1.0],
    "seed": [0, 1, 2**64 - 1, -1],
    "hiden": [3],
}


def arg_config(rng: random.Random, ctx: Context, old: Any) -> Any:
    if rng.random() < 0.4:
        return pick(rng, ["default", "paper", "fancy", "", 3, None])
    cfg = dict(old) if isinstance(old, dict) else {}
    for _ in range(rng.randint(1, 4)):
        key = pick(rng, list(CONFIG_FIELDS))
        cfg[key] = pick(rng, CONFIG_FIELDS[key] + [pick(rng, REALS)] * (rng.random() < 0.1))
    return cfg


def arg_data(rng: random.Random, ctx: Context, old: Any) -> Any:
    """Training data: label -> walk, label -> list of walks, a list of walks, or odd."""
    r = rng.random()
    short = (0, 1, 2, 3, 20, 40, 60)
    if r < 0.55:
        labels = rng.sample(["a", "b", "sine", "circle", "", "é", "x" * 300, "a\0b"], rng.randint(1, 3))
        return {label: walk(rng, ctx, short) for label in labels}
    if r < 0.7:
        return {"a": [walk(rng, ctx, short) for _ in range(rng.randint(0, 3))], "b": walk(rng, ctx, short)}
    if r < 0.85:
        many = rng.random() < 0.3
        return [walk(rng, ctx, (20,) if many else short) for _ in range(55 if many else rng.randint(0, 4))]
    return pick(rng, [{}, [], "xy", 3, {3: ctx.walks[0][0][:20]}, {"a": []}, {"a": "xy"}, ctx.walks[0][0][:20],
                      {"a": ctx.walks[0][0][:20], "b": np.zeros((20, 3))}])


def train_times(rng: random.Random, ctx: Context, data: Any, unit: Any) -> Any:
    """Times laid out as `data` (or not quite), in `unit`."""

    def one(x: Any) -> Any:
        return times(rng, ctx, rows_of(x), unit)

    if isinstance(data, dict):
        out = {k: [one(x) for x in v] if isinstance(v, list) else one(v) for k, v in data.items()}
        if out and rng.random() < 0.1:
            del out[pick(rng, list(out))]
        return out
    if isinstance(data, list):
        return [one(x) for x in data][: len(data) - (rng.random() < 0.1)]
    return pick(rng, [[0.0, 1.0], {"a": [0.0]}, 3])


def all_times(t: Any) -> List[Any]:
    """The time arrays of a train(t=...) argument, first recording first."""
    items = list(t.values()) if isinstance(t, dict) else list(t) if isinstance(t, list) else []
    return [x for i in items for x in (i if isinstance(i, list) else [i])]


def invoke_train(ctx: Context, case: Case) -> bool:
    kw = dict(case.kw)
    data = kw.pop("data")
    saved, sys.stderr = sys.stderr, io.StringIO()  # where progress=True draws its bar
    try:
        m = srnpb.train(data, **kw)
    except CallbackRaised:
        if kw.get("callback") is raise_from_callback:
            return False
        raise
    finally:
        sys.stderr = saved
    finite(case, "final_loss", m.meta["final_loss"])
    exercise_model(ctx, m)
    first = next(iter(data.values())) if isinstance(data, dict) else data[0]
    if not isinstance(first, list):
        rec = quiet(lambda: m.recognise(first))
        if rec is not None:
            finite(case, "recognise after training", rec.prediction)
    return True


# -- imitation


def arg_start_pose(rng: random.Random, ctx: Context, old: Any) -> Any:
    return odd_layout(rng, np.array(pick(rng, [
        [1.0, 0.0, 1.5708], [0.0, 0.0, 0.0], [-2.0, 3.0, -3.0], [1e308, 0.0, 0.0], [0.0, 0.0, 1e300],
        [1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [math.nan, 0.0, 0.0], [0.0, math.inf, 0.0],
    ])))


def invoke_imitate(ctx: Context, case: Case) -> bool:
    m, kw = with_model(ctx, case)
    done = srnpb.imitate(m, kw.pop("xy"), **kw)
    finite(case, "plan", done.plan)
    finite(case, "walked", done.walked)
    finite(case, "imitation pb", done.pb)
    finite(case, "scores", [done.mean_dist, done.end_error])
    recognition_checks(case, done.recognition)
    _ = (done.label, done.start, done.length_ratio, repr(done))
    return True


RECOGNITION: Dict[str, ArgGen] = {
    "window": arg_count(MAX_WINDOW, MAX_WINDOW + 1),
    "eta": arg_real,
    "start_pb": arg_pb_vector,
}


def times_for(key: str) -> ArgGen:
    """A marker the case maker replaces with times fitting the walk `key`."""
    return lambda rng, ctx, old: ("times for", key)


CALLS: List[Call] = [
    Call("model", invoke_model, {
        "text": model_text,
        "how": choice(["Model", "from_json", "load", "Model.load", "setstate"]),
        "path": choice(["str", "str", "str", "Path", "missing", "dir", "bytes", "nul"]),
        "errors": choice(["replace"] * 9 + ["surrogateescape"]),
    }, allowed=WITH_FILES),
    Call("csv", invoke_csv, {
        "text": csv_text,
        "how": choice(["from_csv_string", "from_csv_string", "read_csv", "srnpb.read_csv"]),
        "errors": choice(["replace"] * 9 + ["surrogateescape"]),
    }, {"time_unit": arg_unit, "as_path": choice([True, False])}, allowed=WITH_FILES),
    Call("path", invoke_path, {
        "path": path_spec,
        "call": choice(["path_points", "path_points", "simulate", "simulate_walk"]),
    }, {"spacing": choice([0.01, 0.05, 1e-4, 9.9e-5, 0.0, -0.01, 1e300, math.nan, math.inf, 10**400, "0.01", True]),
        **WALKER}),
    Call("recognise", invoke_recognise, {"xy": arg_walk},
         {"model": arg_model, "t": times_for("xy"), "time_unit": arg_unit, **RECOGNITION}, weight=3),
    Call("predict", invoke_predict, {"xy": arg_walk}, {"model": arg_model, "pb": arg_pb}, weight=2),
    Call("generate", invoke_generate, {"pb": arg_pb}, {
        "model": arg_model, "steps": arg_count(MAX_STEPS + 1), "start": arg_walk, "t": times_for("start"),
        "time_unit": arg_unit}, weight=2),
    Call("forecast", invoke_forecast, {"prefix": arg_walk}, {
        "model": arg_model, "horizon": arg_count(MAX_STEPS + 1), "t": times_for("prefix"),
        "time_unit": arg_unit, **RECOGNITION}, weight=2),
    Call("classify", invoke_classify, {"xy": arg_walk}, {"model": arg_model}),
    Call("nearest", invoke_nearest, {"pb": arg_pb}, {"model": arg_model}),
    Call("recogniser", invoke_recogniser, {"rows": arg_walk},
         {"model": arg_model, "horizon": arg_count(MAX_STEPS + 1), **RECOGNITION}, weight=2),
    Call("rmse", invoke_metric("rmse"), {"a": arg_walk, "b": arg_walk}),
    Call("one_step_rmse", invoke_metric("one_step_rmse"), {"a": arg_walk, "b": arg_walk}),
    Call("copy_last", invoke_metric("copy_last"), {"a": arg_walk}),
    Call("constant_velocity", invoke_metric("constant_velocity"), {"a": arg_walk}),
    Call("resample", invoke_resample, {"xy": arg_walk, "period": arg_real, "t": times_for("xy")}),
    Call("sample_period", invoke_sample_period, {"t": arg_times}),
    Call("with_sample_period", invoke_with_period, {"period": arg_real}, {"model": arg_model}),
    Call("_to_seconds", invoke_to_seconds, {"t": arg_times, "column": choice(["t", "t_ms", "time", "T_MS", ""])},
         {"time_unit": arg_unit}),
    Call("train", invoke_train, {"data": arg_data, "epochs": choice([1, 2, 3] * 6 + [0, -1, 2**64, True, 1.5, "2"])}, {
        "t": choice([("times for", "data")] * 3 + [[0.0, 1.0], 3]), "time_unit": arg_unit,
        "unit": choice(["m", "px", "", " m", "x" * 33, 3, None]),
        "config": arg_config, "hidden": choice([1, 2, 3, 8, 0, -1, MAX_UNITS + 1, 10**30, True, 2.0]),
        "pb": choice([1, 2, 3, 0, MAX_UNITS + 1, -1]),
        "encoding": choice(["position", "displacement", "egocentric", "polar", "", 3]),
        "optimizer": choice(["sgd", "momentum", "adam", "lbfgs",
                             {"kind": "adam", "beta1": 0.9, "beta2": 0.999, "eps": 1e-8},
                             {"kind": "momentum", "beta": 1.5}, {"kind": "adam"}, 3]),
        "eta_bp": arg_real, "eta_pb": arg_real, "eta_r": arg_real,
        "loss_target": choice([None, 0.0, 1e-3, 1.0, -1.0, math.nan, math.inf]),
        "closed_loop": choice([0.0, 0.5, 1.0, 1.5, -0.1, math.nan]),
        "window": choice([1, 5, 30, 0, MAX_WINDOW + 1, -1]),
        "train_noise": choice([0.0, 0.06, 1.0, -1.0, math.nan, 1e300]),
        "seed": choice([0, 1, 2**64 - 1, 2**64, -1, True]),
        "progress": choice([False] * 9 + [True]),
        "callback": choice([None, stop_at_once, keep_going, raise_from_callback, 3]),
        "every": choice([1, 2, 0, -1, True]),
    }),
    Call("imitate", invoke_imitate, {"xy": lambda rng, ctx, old: walk(rng, ctx, (0, 1, 2, 5, 30, 60, 100))}, {
        "model": arg_model, "t": times_for("xy"), "time_unit": arg_unit, "start": arg_start_pose,
        "window": arg_count(MAX_WINDOW, MAX_WINDOW + 1), "eta": arg_real, **WALKER}),
]
BY_NAME = {c.name: c for c in CALLS}
TARGETS: Dict[str, List[str]] = {
    "model": ["model"],
    "csv": ["csv"],
    "path": ["path"],
    "arrays": [c.name for c in CALLS if c.name not in ("model", "csv", "path", "train", "imitate")],
    "train": ["train"],
    "imitate": ["imitate"],
}


#: The walk each call's times `t` belong to.
TIMED = {"recognise": "xy", "forecast": "prefix", "generate": "start", "imitate": "xy", "resample": "xy",
         "train": "data"}


def fill(rng: random.Random, ctx: Context, call: Call, kw: Dict[str, Any]) -> Case:
    """The case of `kw`: times drawn for its walk (odd at times), and replaced by plain ones
    where they would make a legitimately long call (a walk sampled at 320 s resampled to 32 ms)."""
    if call.name == "imitate" and walk_length(kw["xy"]) > MAX_SIM_LENGTH:
        # Walker B walks what it recognised: 25 m (a walk in mm read as m) takes seconds.
        kw["xy"] = ctx.walks[0][0][:60]
    walk_key = TIMED.get(call.name)
    t = kw.get("t")
    if isinstance(t, tuple) and len(t) == 2 and t[0] == "times for":
        if walk_key not in kw:
            del kw["t"]
        elif walk_key == "data":
            kw["t"] = train_times(rng, ctx, kw["data"], kw.get("time_unit"))
        else:
            kw["t"] = times(rng, ctx, rows_of(kw[walk_key]), kw.get("time_unit"))
    if walk_key is None or walk_key not in kw or "t" not in kw:
        return Case(call.name, call.name, kw)
    unit = kw.get("time_unit")
    if walk_key == "data":
        ts = all_times(kw["t"])
        first = median_step(ts[0], unit) if ts else 0.0
        rows = [resampled_rows(t, unit, first) for t in ts[1:]]
    elif call.name == "resample":
        rows = [resampled_rows(kw["t"], unit, kw["period"] if isinstance(kw["period"], float) else 0.0)]
    else:
        rows = [resampled_rows(kw["t"], unit, ctx.period)]
    # An imitation walks what it recognised: 300 rows at 32 ms are 10 s of walking.
    if not affordable(rows or [0.0], 300 if call.name == "imitate" else 20_000):
        kw.pop("time_unit", None)
        kw["t"] = plain_times(ctx, kw[walk_key], walk_key == "data")
    return Case(call.name, call.name, kw)


def plain_times(ctx: Context, walks: Any, training: bool) -> Any:
    """Times at the models' period for a walk, or for training data (laid out as it is)."""

    def one(x: Any) -> F64:
        return ctx.period * np.arange(rows_of(x), dtype=float)

    if training and isinstance(walks, dict):
        return {k: [one(x) for x in v] if isinstance(v, list) else one(v) for k, v in walks.items()}
    if training and isinstance(walks, list):
        return [one(x) for x in walks]
    return one(walks)


def fresh(rng: random.Random, ctx: Context, target: str) -> Case:
    call = BY_NAME[pick(rng, [n for n in TARGETS[target] for _ in range(BY_NAME[n].weight)])]
    kw = {k: gen(rng, ctx, None) for k, gen in call.required.items()}
    for k, gen in call.optional.items():
        if rng.random() < 0.35:
            kw[k] = gen(rng, ctx, None)
    case = fill(rng, ctx, call, kw)
    case.target = target
    return case


def mutate(rng: random.Random, ctx: Context, base: Case) -> Case:
    """`base` with one to three arguments redrawn (an optional one may go instead)."""
    call = BY_NAME[base.call]
    kw = dict(base.kw)
    gens = {**call.required, **call.optional}
    for _ in range(rng.randint(1, 3)):
        key = pick(rng, list(gens))
        if key in call.optional and key in kw and rng.random() < 0.2:
            del kw[key]
        else:
            kw[key] = gens[key](rng, ctx, kw.get(key))
    case = fill(rng, ctx, call, kw)
    case.target = base.target
    return case


def seeds(ctx: Context, target: str) -> List[Case]:
    """Valid cases to start from."""
    xy = ctx.walks[0][0][:60]
    if target == "model":
        return [Case(target, "model", {"text": t, "how": "from_json", "path": "str"}) for t in ctx.model_texts]
    if target == "csv":
        return [Case(target, "csv", {"text": t, "how": "from_csv_string"}) for t in ctx.csv_texts]
    if target == "path":
        return [Case(target, "path", {"path": p, "call": "path_points"}) for p in ctx.paths]
    if target == "train":
        return [Case(target, "train", {"data": {"a": xy, "b": ctx.walks[1][0][:60]}, "epochs": 2, "hidden": 2})]
    if target == "imitate":
        return [Case(target, "imitate", {"xy": xy})]
    plain: Dict[str, Dict[str, Any]] = {
        "recognise": {"xy": xy}, "predict": {"xy": xy}, "generate": {"pb": "sine", "steps": 20},
        "forecast": {"prefix": xy, "horizon": 10}, "classify": {"xy": xy}, "nearest": {"pb": [0.5, 0.5]},
        "recogniser": {"rows": xy[:20]}, "rmse": {"a": xy, "b": xy}, "one_step_rmse": {"a": xy, "b": xy},
        "copy_last": {"a": xy}, "constant_velocity": {"a": xy},
        "resample": {"t": ctx.walks[0][1][:60], "xy": xy, "period": 0.016},
        "sample_period": {"t": ctx.walks[0][1][:60]}, "with_sample_period": {"period": 0.04},
        "_to_seconds": {"t": ctx.walks[0][1][:60], "column": "t_ms"},
    }
    return [Case(target, name, kw) for name, kw in plain.items()]


# ---------------------------------------------------------------------------------------------
# Executing and judging cases


@dataclass
class Outcome:
    kind: str  # "value", "error" (documented), "exception", "invariant"
    seconds: float
    detail: str = ""


def judge(fn: Callable[[], bool], allowed: Tuple[Type[BaseException], ...]) -> Outcome:
    """Runs `fn` (warnings are errors) and says what came of it. Ctrl-C stops the fuzzer."""
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            # The one warning finite inputs may rightly give: steps far from the model's.
            warnings.filterwarnings("ignore", message=".*times as long as the model's training steps")
            ok = fn()
        kind, detail = ("value" if ok else "error"), ""
    except KeyboardInterrupt:
        raise
    except Invariant:
        kind, detail = "invariant", traceback.format_exc()
    except allowed as e:
        kind, detail = "error", f"{type(e).__name__}: {e}"[:300]
    except BaseException:  # a PanicException is a BaseException: what a fuzzer looks for
        kind, detail = "exception", traceback.format_exc()
    return Outcome(kind, time.perf_counter() - start, detail)


def execute(ctx: Context, case: Case) -> Outcome:
    call = BY_NAME[case.call]
    return judge(lambda: call.invoke(ctx, case), call.allowed)


def verdict(ctx: Context, case: Case) -> Tuple[Outcome, bool]:
    """The outcome of `case`, and whether it is slow: over HANG in its run and two more."""
    outcome = execute(ctx, case)
    slow = outcome.seconds > HANG and all(execute(ctx, case).seconds > HANG for _ in range(2))
    return outcome, slow


def summary(case: Case) -> str:
    def short(v: Any) -> str:
        if isinstance(v, np.ndarray):
            return f"array(shape={v.shape}, dtype={v.dtype}) {np.array2string(v.reshape(-1)[:6], threshold=6)}"
        text = repr(v)
        return text if len(text) < 400 else text[:400] + f"... ({len(text)} characters)"

    lines = [f"target {case.target}, call {case.call}"]
    lines += [f"  {k} = {short(v)}" for k, v in case.kw.items()]
    return "\n".join(lines)


def save(out: Path, case: Case, what: str, detail: str) -> Path:
    """Keeps a failing case: <target>-<what>-<hex>.txt (readable) and .pickle (for --replay)."""
    out.mkdir(parents=True, exist_ok=True)
    stem = out / f"{case.target}-{what}-{os.urandom(8).hex()}"
    stem.with_suffix(".txt").write_text(f"{summary(case)}\n\n{detail}\n")
    try:
        stem.with_suffix(".pickle").write_bytes(pickle.dumps(case))
    except (pickle.PicklingError, TypeError, AttributeError) as e:
        stem.with_suffix(".txt").write_text(f"{summary(case)}\n\n{detail}\n(not picklable: {e})\n")
    return stem


@dataclass
class Report:
    execs: int = 0
    values: int = 0
    errors: int = 0
    failures: int = 0
    hangs: int = 0
    slowest: float = 0.0
    slowest_call: str = ""
    seconds: float = 0.0


class Progress:
    """Where the worker is (target number, case number), in a file the supervisor reads."""

    def __init__(self, path: Optional[Path]) -> None:
        self.map: Optional[mmap.mmap] = None
        if path is not None:
            path.write_bytes(b"\0" * 16)
            with open(path, "r+b") as f:
                self.map = mmap.mmap(f.fileno(), 16)

    def at(self, target: int, case: int) -> None:
        if self.map is not None:
            struct.pack_into("<QQ", self.map, 0, target, case + 1)


def fuzz(ctx: Context, target: str, execs: int, seed: int, out: Path, progress: Progress, number: int,
         save_case: Optional[int] = None) -> Report:
    rng = random.Random(f"{seed}:{target}")
    start_cases = seeds(ctx, target)
    corpus: List[Case] = []
    report = Report()
    start = time.perf_counter()
    for i in range(execs):
        if i < len(start_cases):
            case = start_cases[i]
        else:
            pool = start_cases + corpus
            base = pool[rng.randrange(len(pool))]
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                case = fresh(rng, ctx, target) if rng.random() < 0.3 else mutate(rng, ctx, base)
        progress.at(number, i)
        if save_case == i:
            print(f"{target}: case {i} saved as {save(out, case, 'died', 'the worker died running it')}")
        outcome, slow = verdict(ctx, case)
        report.execs += 1
        if outcome.seconds > report.slowest:
            report.slowest, report.slowest_call = outcome.seconds, case.call
        if slow:
            report.hangs += 1
            save(out, case, "slow", f"over {HANG} s in three runs (first {outcome.seconds:.3f} s)")
        if outcome.kind in ("exception", "invariant"):
            report.failures += 1
            save(out, case, outcome.kind, outcome.detail)
        elif outcome.kind == "value":
            report.values += 1
            if len(corpus) < CORPUS:
                corpus.append(case)
            else:
                corpus[rng.randrange(CORPUS)] = case
        else:
            report.errors += 1
        if (i + 1) % 100_000 == 0:
            print(f"{target}: {i + 1} executions, {time.perf_counter() - start:.0f} s", file=sys.stderr)
    report.seconds = time.perf_counter() - start
    return report


# ---------------------------------------------------------------------------------------------
# The context: small trained models, walks, seed files


def context(tmp: Path) -> Context:
    walks = [(t.xy, t.t) for t in (srnpb.simulate_walk(p, seed=0) for p in ("sine", "circle", "line"))]
    (sine, sine_t), (circle, circle_t) = walks[0], walks[1]
    data = {"sine": sine[:150], "circle": circle[:150]}
    t = {"sine": sine_t[:150], "circle": circle_t[:150]}
    models = {
        "default": srnpb.train(data, t=t, epochs=3, hidden=3, pb=2, seed=0),
        "paper": srnpb.train(data, t=t, config="paper", epochs=3, hidden=3, seed=0),
        "one": srnpb.train({"sine": sine[:60]}, epochs=2, hidden=2, pb=1, seed=0),
    }
    period = models["default"].sample_period
    assert period is not None
    model_texts = []
    for m in (models["one"], models["default"]):
        text = m.to_json()
        unsealed = json.loads(text)
        del unsealed["checksum"]
        unsealed["version"] = 2
        model_texts += [json.dumps(unsealed).encode(), text.encode()]
    short = srnpb.simulate_walk("circle2", seed=0).to_csv_string().encode()
    lines = short.split(b"\n")
    csv_texts = [
        b"\n".join(lines[: next(i for i, l in enumerate(lines) if not l.startswith(b"#")) + 13]) + b"\n",
        b"step, Time ,X,Z,Y\n1,0.0,0.5,9,1.0\n2,0.02,0.5,9,1.5\n\n3,0.04,0.0,9,1.5\n",
        b"t_ms,x,y\n0,1,2\n10,3,4\n20,5,7\n",
        b"\xef\xbb\xbfx\ty\r\n1\t2\r\n3\t4\r\n",
        b"# c\nx,y,heading\n1,2,0.5\n3,4,0.7\n",
    ]
    path_objects: List[Any] = [srnpb.simulate_walk(p).meta["path"] for p in ("sine", "circle", "line")]
    path_objects += [
        "sine",
        {"kind": "composite", "segments": [{"kind": "line", "length": 0.5, "heading": 1.0},
                                           {"kind": "half_circle", "radius": 0.4, "turn": "right"},
                                           {"kind": "sine", "amplitude": 0.1, "wavenumber": 3.0, "length": 0.6}]},
        {"kind": "waypoints", "points": [[0, 0], [0.5, 0], [0.5, 0.5], [1.0, 0.6]]},
        {"kind": "waypoints", "points": [[0, 0], [0.5, 0.95], [0, 0.6]]},
    ]
    return Context(walks, models, period, model_texts, csv_texts, path_objects, tmp)


# ---------------------------------------------------------------------------------------------
# Command line: supervisor, worker, replay


def work(args: argparse.Namespace) -> int:
    """The fuzzing itself (in the worker process)."""
    out = Path(args.out)
    progress = Progress(Path(args.progress) if args.progress else None)
    failed = False
    with tempfile.TemporaryDirectory(prefix="srnpb-fuzz-") as tmp:
        ctx = context(Path(tmp))
        for number, target in enumerate(args.targets):
            r = fuzz(ctx, target, args.execs, args.seed, out, progress, number,
                     args.save_case if target == args.save_target else None)
            print(
                f"{target}: {r.execs} executions in {r.seconds:.1f} s ({r.execs / max(r.seconds, 1e-9):.0f}/s), "
                f"{r.values} values, {r.errors} documented errors, {r.failures} failures, {r.hangs} over {HANG:g} s, "
                f"slowest {1e3 * r.slowest:.1f} ms ({r.slowest_call})",
                flush=True,
            )
            failed |= r.failures > 0 or r.hangs > 0
    if failed:
        print(f"fuzz: failures saved under {out}/", file=sys.stderr)
    return 1 if failed else 0


def supervise(args: argparse.Namespace, argv: Sequence[str]) -> int:
    """Runs the worker; if it dies or gets stuck, runs it again to save the case it was on."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    progress = out / f".progress-{os.getpid()}"
    cmd = [sys.executable, os.path.abspath(__file__), *argv, "--worker", "--progress", str(progress)]
    try:
        rc, where = watch(cmd, progress)
        if rc in (0, 1):
            return rc
        if rc == HARNESS_FAILED:
            print("fuzz: the fuzzer itself failed (traceback above)", file=sys.stderr)
            return rc
        number, case = where
        if case == 0:
            print(f"fuzz: the worker exited with {rc} before its first case", file=sys.stderr)
            return 1
        target = args.targets[number]
        what = "got stuck" if rc is None else f"died (exit {rc})"
        print(f"fuzz: the worker {what} on {target} case {case - 1}; running it again to save that case",
              file=sys.stderr)
        again = [*cmd, "--target", target, "--execs", str(case), "--save-target", target, "--save-case", str(case - 1)]
        watch(again, progress)
        return 1
    finally:
        progress.unlink(missing_ok=True)


def watch(cmd: List[str], progress: Path) -> Tuple[Optional[int], Tuple[int, int]]:
    """Runs `cmd` until it exits (its code) or makes no progress for STUCK seconds (None)."""
    proc = subprocess.Popen(cmd)
    last, since = (0, 0), time.monotonic()
    while True:
        try:
            rc = proc.wait(timeout=1.0)
            break
        except subprocess.TimeoutExpired:
            pass
        try:
            now = struct.unpack("<QQ", progress.read_bytes()[:16])
        except (OSError, struct.error):
            continue
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since > STUCK:
            proc.kill()
            proc.wait()
            return None, last
    try:
        last = struct.unpack("<QQ", progress.read_bytes()[:16])
    except (OSError, struct.error):
        pass
    return rc, last


def replay(files: Sequence[str]) -> int:
    """Runs saved cases again: each one's outcome and time."""
    with tempfile.TemporaryDirectory(prefix="srnpb-fuzz-") as tmp:
        ctx = context(Path(tmp))
        failed = False
        for name in files:
            case: Case = pickle.loads(Path(name).read_bytes())
            o = execute(ctx, case)
            print(f"{name}: {o.kind}, {1e3 * o.seconds:.1f} ms\n{o.detail}".rstrip())
            failed |= o.kind in ("exception", "invariant") or o.seconds > HANG
    return 1 if failed else 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] if __doc__ else None)
    p.add_argument("--target", default="all", help="all, or a comma-separated list of " + ", ".join(TARGETS))
    p.add_argument("--execs", type=int, default=10_000, help="executions per target")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="fuzz-failures/python", help="where failures are saved")
    p.add_argument("--replay", nargs="+", metavar="FILE", help="run saved .pickle cases again")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--progress", help=argparse.SUPPRESS)
    p.add_argument("--save-target", help=argparse.SUPPRESS)
    p.add_argument("--save-case", type=int, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.replay:
        return replay(args.replay)
    args.targets = list(TARGETS) if args.target == "all" else args.target.split(",")
    unknown = [t for t in args.targets if t not in TARGETS]
    if unknown:
        p.error(f"unknown target {unknown[0]!r}; known: {', '.join(TARGETS)}")
    if not args.worker:
        return supervise(args, argv)
    try:
        return work(args)
    except Exception:
        traceback.print_exc()
        return HARNESS_FAILED


if __name__ == "__main__":
    sys.exit(main())
