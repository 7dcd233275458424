"""srnpb against the plain-C floor at hidden 10, each side's best of many interleaved runs.

    python scripts/bench_ratio.py [--rounds 8] [--c-source ../shared/perf/c_floor.c]

Issue 9's ratios are criterion medians over one C floor run before and one after; on a machine
whose speed swings by half between minutes those move by a third from run to run. This
alternates the two sides round by round and compares each side's best, the runs least disturbed.
srnpb's side is `examples/bench_overhead.rs` (the very work of the benches): `train` is 100 epochs
of `bptt_train/10`'s epoch, `push_paper` the 300 observations of `recognise_online/10`, three runs
of each per round; the C floor's side is its own binary at hidden 10 (built here with gcc -O3
-march=native, as `../shared/perf/c-floor` does), once per round: the best of its nine training
repeats and the median of its recognition repeats (the only figure it prints for recognition).
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Dict, List

ROOT = Path(__file__).resolve().parent.parent
EPOCHS = 100  # examples/bench_overhead.rs: TRAIN_EPOCHS


def build_c_floor(source: Path, out: Path) -> Path:
    binary = out / "c-floor-h10"
    cmd = ["gcc", "-O3", "-march=native", "-DHID=10", "-o", str(binary), str(source), "-lm"]
    subprocess.run(cmd, check=True)
    return binary


def c_floor(binary: Path) -> Dict[str, float]:
    out = subprocess.run([str(binary)], check=True, capture_output=True, text=True).stdout
    summary = json.loads(out.split("SUMMARY ", 1)[1])
    return {"train": summary["train_a_steps_per_s_max"], "recognise": summary["recog_obs_per_s_median"]}


def steps_per_epoch(walks_csv: Path) -> Dict[str, int]:
    """Training steps of one epoch and observations of one recognition, from the walks written."""
    rows: Dict[str, int] = {}
    for line in walks_csv.read_text().splitlines()[1:]:
        label = line.split(",", 1)[0]
        rows[label] = rows.get(label, 0) + 1
    counts = list(rows.values())
    # Recognition runs on the second walk (`data[1]`), as the benches do.
    return {"train": sum(n - 1 for n in counts), "recognise": counts[1]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--rounds", type=int, default=8, help="rounds of both sides (default 8)")
    parser.add_argument("--c-source", type=Path, default=ROOT.parent / "shared/perf/c_floor.c",
                        help="the C floor's source (default ../shared/perf/c_floor.c)")
    args = parser.parse_args()
    if args.rounds < 1:
        sys.exit("--rounds must be at least 1")
    if not args.c_source.is_file():
        sys.exit(f"no C floor source at {args.c_source} (give --c-source)")
    subprocess.run(["cargo", "build", "--release", "--example", "bench_overhead"], cwd=ROOT,
                   check=True)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        c_binary = build_c_floor(args.c_source, folder)
        proc = subprocess.Popen([str(ROOT / "target/release/examples/bench_overhead"), str(folder)],
                                cwd=ROOT, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        assert proc.stdin is not None and proc.stdout is not None
        if proc.stdout.readline().strip() != "ready":
            sys.exit("bench_overhead did not start")
        work = steps_per_epoch(folder / "walks.csv")
        per_call = {"train": EPOCHS * work["train"], "recognise": work["recognise"]}
        cases = {"train": "train", "recognise": "push_paper"}
        best_c = {"train": 0.0, "recognise": 0.0}
        best_rust = {"train": 0.0, "recognise": 0.0}
        for r in range(args.rounds):
            for kind, rate in c_floor(c_binary).items():
                best_c[kind] = max(best_c[kind], rate)
            for kind, case in cases.items():
                proc.stdin.write(f"{case} 3\n")
                proc.stdin.flush()
                seconds: List[float] = json.loads(proc.stdout.readline())["seconds"]
                best_rust[kind] = max(best_rust[kind], per_call[kind] / min(seconds))
            print(f"round {r + 1}/{args.rounds}: train {best_rust['train'] / best_c['train']:.2f}x, "
                  f"recognise {best_rust['recognise'] / best_c['recognise']:.2f}x so far", flush=True)
        proc.stdin.close()
        proc.wait()
    for kind, unit in (("train", "steps/s"), ("recognise", "obs/s")):
        print(f"{kind:9s} srnpb {best_rust[kind] / 1e3:9.1f} k {unit}, C floor {best_c[kind] / 1e3:9.1f} k"
              f" {unit}: {best_rust[kind] / best_c[kind]:.2f}x")


if __name__ == "__main__":
    main()
