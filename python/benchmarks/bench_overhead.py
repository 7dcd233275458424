"""Python overhead: ``srnpb.train`` and ``Model.recognise`` against the Rust calls they wrap.

    python python/benchmarks/bench_overhead.py [--rounds 3] [--blocks 5] [--repeat 10] [--cpu last] [--quick]

Runs the example ``bench_overhead`` (the Rust side, examples/bench_overhead.rs:
the BPTT benches' walks and configs), which writes the walks, the training config and two
trained models to a temporary folder; Python reads the same files, so both sides work on the
same floats with the same seeds, and the first Python result of every case must equal Rust's
bit for bit (the same work was done). Cases:

- ``train``: ``bptt_train/10``'s setup (3 walks x 300 steps, 10 hidden units, update after each
  walk) for 100 epochs, no shape networks; Python's time includes converting the dict of arrays
  and the config;
- ``recognise_paper`` / ``recognise_default``: ``model.recognise(walk)`` of the second walk
  (300 rows) with the models of ``recognise_online/10`` (eq. 3) and
  ``recognise_online_default/20``; Python's time includes making ``rec.pb`` and
  ``rec.prediction``;
- ``push_paper`` / ``push_default``: a fresh ``model.recogniser()`` fed the walk one row at a time
  (the ``recognise_online`` benches' loop), one Python call per row.

Both sides run on one CPU (``--cpu``) and take four copies of each model apart in memory in
turn (how fast a model recognises depends on where it lands: one Python process gave 3.1 to
3.6 ms for copies of the same model). Each round starts a fresh Rust process and loads the
models afresh in Python; in it, every case runs ``--blocks`` times on each side in turn (which
side goes first alternates), ``--repeat`` calls back to back. Prints per case the minimum and median seconds of a call on each side and
the ratio of the minimums (Python over Rust). The garbage collector is off while Python calls
are timed, as ``timeit`` has it. ``--quick`` trains a few epochs and runs each case twice: a
check that the script works, not a measurement, on the test build that ``cargo test --workspace``
makes (``target/debug``; the kernels compute the same bits in every build), so it adds no release
build of the workspace to a CI run.
"""

from __future__ import annotations

import argparse
import gc
import itertools
import json
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path
from typing import IO, Callable, Dict, List, Tuple

import numpy as np
from numpy.typing import NDArray

import srnpb

ROOT = Path(__file__).resolve().parents[2]
CASES = ("train", "recognise_paper", "recognise_default", "push_paper", "push_default")
BAR = 1.05
COPIES = 4  # of each recognition model, as examples/bench_overhead.rs has

Call = Callable[[], object]


class Rust:
    """The Rust side: a running ``bench_overhead`` example that times a case on request."""

    def __init__(self, binary: Path, folder: Path, quick: bool) -> None:
        cmd = [str(binary), str(folder)]
        self.proc = subprocess.Popen(cmd + ["--quick"] * quick, cwd=ROOT, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True)
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.stdin: IO[str] = self.proc.stdin
        self.stdout: IO[str] = self.proc.stdout
        line = self.stdout.readline().strip()
        if line != "ready":
            raise SystemExit(f"bench_overhead did not start (said {line!r}, exit {self.proc.wait()})")

    def time(self, case: str, runs: int) -> List[float]:
        """Seconds of each of `runs` calls of `case`, back to back."""
        self.stdin.write(f"{case} {runs}\n")
        self.stdin.flush()
        answer = json.loads(self.stdout.readline())
        assert answer["case"] == case, answer
        return [float(s) for s in answer["seconds"]]

    def close(self) -> None:
        self.stdin.close()
        if self.proc.wait() != 0:
            raise SystemExit(f"bench_overhead failed (exit {self.proc.returncode})")


def read_walks(path: Path) -> Dict[str, NDArray[np.float64]]:
    """label,x,y rows as a dict label -> (T, 2) array, in file order. Rust wrote every float as
    the shortest text that parses back to it, so these are its walks bit for bit."""
    rows: Dict[str, List[Tuple[float, float]]] = {}
    with path.open() as f:
        next(f)
        for line in f:
            label, x, y = line.rstrip("\n").split(",")
            rows.setdefault(label, []).append((float(x), float(y)))
    return {label: np.array(r, dtype=np.float64) for label, r in rows.items()}


def python_cases(folder: Path) -> Dict[str, Tuple[Call, List[str]]]:
    """Each case as a Python call on the files the Rust side wrote, with its model's labels."""
    walks = read_walks(folder / "walks.csv")
    walk = list(walks.values())[1]
    config = json.loads((folder / "train_config.json").read_text())
    # Copies apart in memory, one call each in turn, as on the Rust side.
    pads: List[bytearray] = []  # shift where the next copy lands; the copies stay where they are
    models: Dict[str, List[srnpb.Model]] = {}
    for name in ("paper", "default"):
        text = (folder / f"{name}.json").read_text()
        models[name] = []
        for k in range(COPIES):
            pads.append(bytearray(1024 + 16 * k))
            models[name].append(srnpb.Model.from_json(text))

    def train() -> object:
        # seed= too: train's own seed keyword (default 0) replaces the config's.
        return srnpb.train(walks, config=config, seed=config["seed"])

    def recognise(copies: List[srnpb.Model]) -> Call:
        turn = itertools.cycle(copies)

        def run() -> object:
            rec = next(turn).recognise(walk)
            return rec, rec.pb, rec.prediction
        return run

    def push(copies: List[srnpb.Model]) -> Call:
        turn = itertools.cycle(copies)

        def run() -> object:
            r = next(turn).recogniser()
            return [r.push(row) for row in walk]
        return run

    cases: Dict[str, Tuple[Call, List[str]]] = {"train": (train, list(walks))}
    for name, copies in models.items():
        cases[f"recognise_{name}"] = (recognise(copies), copies[0].labels)
        cases[f"push_{name}"] = (push(copies), copies[0].labels)
    return cases


def check(case: str, result: object, folder: Path, labels: List[str]) -> None:
    """Raises unless `result` is the Rust result of `case` bit for bit (`labels`: the model's,
    which Rust's label indices point into)."""
    want = json.loads((folder / f"{case}.out.json").read_text())
    if case == "train":
        assert isinstance(result, srnpb.Model)
        if result.to_json() != want:
            raise AssertionError("train: the Python model differs from Rust's")
        return
    if case.startswith("recognise"):
        assert isinstance(result, tuple)
        rec, pb, prediction = result
        got = {"pb": pb, "prediction": prediction, "distance": rec.distance, "confidence": rec.confidences,
               "labels": [labels.index(name) for name in rec.labels]}
    else:
        assert isinstance(result, list)
        got = {"pb": [s.pb for s in result], "prediction": [s.prediction for s in result]}
    for key, value in want.items():
        a, b = np.asarray(got[key]).ravel(), np.asarray(value).ravel()
        if a.shape != b.shape or a.tobytes() != b.astype(a.dtype).tobytes():
            raise AssertionError(f"{case}: {key} differs from Rust's")


def timed(call: Call, runs: int) -> Tuple[List[float], object]:
    """Seconds of each of `runs` calls, back to back, and the first call's result."""
    seconds, first = [], None
    gc.disable()
    try:
        for i in range(runs):
            start = time.perf_counter()
            result = call()
            seconds.append(time.perf_counter() - start)
            if i == 0:
                first = result
            del result
    finally:
        gc.enable()
    return seconds, first


def build(quick: bool) -> Path:
    """Builds the Rust side (the test build with `quick`, else release) and returns its path."""
    # `--workspace` builds with the features `cargo test --workspace` unifies, so the test build
    # is reused; `cargo build --example` alone would rebuild every dependency for the root's.
    args, profile = (["--workspace", "--examples"], "debug") if quick else (
        ["--release", "--example", "bench_overhead"], "release")
    subprocess.run(["cargo", "build", *args], cwd=ROOT, check=True)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    return target / profile / "examples" / "bench_overhead"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=3, help="fresh Rust process and Python models each (default 3)")
    p.add_argument("--blocks", type=int, default=5, help="turns of each side per case and round (default 5)")
    p.add_argument("--repeat", type=int, default=10, help="calls back to back per turn (default 10)")
    p.add_argument("--quick", action="store_true", help="a few epochs, each case twice: checks the script only")
    p.add_argument("--cpu", default="last", help="CPU both sides run on: a number, 'last' (default: the highest "
                   "this process may use) or 'any' (wherever the scheduler puts them)")
    a = p.parse_args()
    rounds, blocks, repeat = (1, 1, 2) if a.quick else (a.rounds, a.blocks, a.repeat)
    # Built first, on every core; then both sides share one, so neither has a core of its own
    # (on a shared machine, two cores differ more than the bindings cost).
    binary = build(a.quick)
    if a.cpu != "any" and hasattr(os, "sched_setaffinity"):
        cpu = max(os.sched_getaffinity(0)) if a.cpu == "last" else int(a.cpu)
        os.sched_setaffinity(0, {cpu})
        print(f"on CPU {cpu}")
    print(f"load average before: {os.getloadavg()}")
    seconds: Dict[Tuple[str, str], List[float]] = {}
    for _ in range(rounds):
        with tempfile.TemporaryDirectory(prefix="srnpb-overhead-") as tmp:
            folder = Path(tmp)
            rust = Rust(binary, folder, a.quick)
            cases = python_cases(folder)
            for block in range(blocks):
                for case in CASES:
                    for side in (("rust", "python") if block % 2 == 0 else ("python", "rust")):
                        if side == "rust":
                            secs = rust.time(case, repeat)
                        else:
                            call, labels = cases[case]
                            secs, result = timed(call, repeat)
                            check(case, result, folder, labels)
                        seconds.setdefault((case, side), []).extend(secs)
            rust.close()
    print(f"load average after: {os.getloadavg()}")
    calls = rounds * blocks * repeat
    print(f"{'case':<18} {'rust min':>9} {'python min':>11} {'ratio':>7}   {'rust median':>11} {'python median':>13}")
    worst = 0.0
    for case in CASES:
        r, py = seconds[(case, "rust")], seconds[(case, "python")]
        ratio = min(py) / min(r)
        if not case.startswith("push"):
            worst = max(worst, ratio)
        print(f"{case:<18} {1e3 * min(r):7.3f}ms {1e3 * min(py):9.3f}ms {ratio:6.3f}x"
              f"   {1e3 * statistics.median(r):9.3f}ms {1e3 * statistics.median(py):11.3f}ms")
    verdict = (f"train and recognise {'within' if worst <= BAR else 'OVER'} the {BAR}x bar (worst {worst:.3f}x)"
               if not a.quick else "--quick: the times mean nothing")
    print(f"{calls} calls of each case on each side, Python's results bit-identical to Rust's; {verdict}")


if __name__ == "__main__":
    main()
