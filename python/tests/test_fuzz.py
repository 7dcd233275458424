"""The Python entry-point fuzzer, scripts/fuzz_python.py: a short run of every target (its long
run's numbers are in docs/measurements.md), and its verdicts, so that a fuzzer which
passes everything fails here."""

from __future__ import annotations

import importlib.util
import random
import subprocess
import sys
import time
from pathlib import Path
from types import ModuleType
from typing import Any, Iterator, List

import numpy as np
import pytest

import srnpb

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "fuzz_python.py"


@pytest.fixture(scope="module")
def fuzz() -> Iterator[ModuleType]:
    spec = importlib.util.spec_from_file_location("fuzz_python", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["fuzz_python"] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules["fuzz_python"]


def run(*args: str) -> "subprocess.CompletedProcess[str]":
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("targets, execs", [("model,csv,arrays,train", 300), ("path,imitate", 30)])
def test_a_short_fuzz_run_finds_nothing(tmp_path: Path, targets: str, execs: int) -> None:
    out = run("--target", targets, "--execs", str(execs), "--seed", "0", "--out", str(tmp_path))
    saved = "".join(f.read_text() for f in sorted(tmp_path.glob("*.txt")))
    assert out.returncode == 0, out.stdout + out.stderr + saved
    for target in targets.split(","):
        assert f"{target}: {execs} executions in " in out.stdout, out.stdout
    assert "0 failures, 0 over 3 s" in out.stdout


def raises(exc: BaseException) -> Any:
    def call() -> bool:
        raise exc

    return call


class PanicLike(BaseException):
    """What pyo3 raises for a Rust panic: a BaseException, not an Exception."""


def test_only_documented_exceptions_are_answers(fuzz: ModuleType) -> None:
    judge, documented, files = fuzz.judge, fuzz.DOCUMENTED, fuzz.WITH_FILES
    assert judge(lambda: True, documented).kind == "value"
    assert judge(raises(srnpb.DataError("bad")), documented).kind == "error"
    assert judge(raises(TypeError("bad")), documented).kind == "error"
    assert judge(raises(FileNotFoundError(2, "missing")), files).kind == "error"
    for exc in (FileNotFoundError(2, "missing"), RuntimeError("boom"), PanicLike("panicked"),
                OverflowError("too big"), KeyError("k"), AssertionError()):
        outcome = judge(raises(exc), documented)
        assert outcome.kind == "exception", exc
        assert type(exc).__name__ in outcome.detail
    assert judge(raises(fuzz.Invariant("NaN")), documented).kind == "invariant"

    def warns() -> bool:
        np.array([1.0]) / 0.0
        return True

    assert judge(warns, documented).kind == "exception", "a warning is a failure too"
    with pytest.raises(KeyboardInterrupt):
        judge(raises(KeyboardInterrupt()), documented)


def test_non_finite_results_from_finite_inputs_break_the_oracle(fuzz: ModuleType) -> None:
    finite = fuzz.Case("arrays", "copy_last", {"a": np.zeros((3, 2))})
    fuzz.finite(finite, "out", np.zeros(3))
    with pytest.raises(fuzz.Invariant, match="non-finite"):
        fuzz.finite(finite, "out", np.array([0.0, np.nan]))
    # With a NaN among the inputs a NaN out is no surprise (the call should refuse it, though),
    # and near the float limit a position plus a step can overflow.
    for given in (np.array([[np.nan, 0.0]]), np.array([[1e308, 0.0]]), [[0.0, 10**400]]):
        fuzz.finite(fuzz.Case("arrays", "copy_last", {"a": given}), "out", np.array([np.inf]))
    within = fuzz.Case("arrays", "copy_last", {"a": np.array([[1e300, 0.0]])})
    with pytest.raises(fuzz.Invariant):
        fuzz.finite(within, "out", np.array([np.inf]))


def test_tree_mutations_of_any_json_value_never_fail(fuzz: ModuleType) -> None:
    # Found in the long runs: a mutation put a string where a later one of the same round
    # expected a container; a huge integer was scaled as a float. Mutants of mutants, as the
    # corpus makes them, nest no deeper than MAX_DEPTH.
    rng = random.Random(0)
    value: Any = {"kind": "waypoints", "points": [[0, 0], [1, "x"]], "segments": ["line", {"a": [10**400]}]}
    for seed in range(3000):
        value = fuzz.mutate_tree(rng, value if seed % 10 else fuzz.random_value(rng, 3, True), python=seed % 2 == 0)
    deepest: List[int] = []

    def depth(v: Any, d: int) -> None:
        deepest.append(d)
        for item in v if isinstance(v, list) else v.values() if isinstance(v, dict) else []:
            depth(item, d + 1)

    depth(value, 0)
    assert max(deepest) <= fuzz.MAX_DEPTH + 3


def test_a_case_is_slow_only_if_three_runs_are(fuzz: ModuleType, monkeypatch: pytest.MonkeyPatch) -> None:
    naps: List[float] = []

    def nap(ctx: Any, case: Any) -> bool:
        time.sleep(naps.pop(0))
        return True

    monkeypatch.setattr(fuzz, "HANG", 0.05)
    monkeypatch.setitem(fuzz.BY_NAME, "nap", fuzz.Call("nap", nap, {}))
    case = fuzz.Case("test", "nap", {})
    naps[:] = [0.06, 0.06, 0.06]
    assert fuzz.verdict(None, case)[1]
    naps[:] = [0.06, 0.0, 0.06]
    assert not fuzz.verdict(None, case)[1], "one slow run is the scheduler"


def test_saved_cases_replay(fuzz: ModuleType, tmp_path: Path) -> None:
    case = fuzz.Case("arrays", "copy_last", {"a": np.zeros((3, 3, 3))})
    stem = fuzz.save(tmp_path, case, "exception", "the detail")
    text = stem.with_suffix(".txt").read_text()
    assert "call copy_last" in text and "shape=(3, 3, 3)" in text and "the detail" in text
    out = run("--replay", str(stem.with_suffix(".pickle")))
    assert out.returncode == 0, out.stderr
    assert "error" in out.stdout and "DataError" in out.stdout
