"""kill -9 during saves: the file is always a complete model, old or new, and the next save
leaves no temp file behind."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Dict

import numpy as np

import srnpb

# Runs in a fresh interpreter, which has no threads, so it may fork: each child saves one of
# two models over the same file without end, and is killed at a random moment within two save
# durations; after each kill the file must load as one of the two.
KILLER = """
import json, os, random, signal, sys, time
import srnpb

path, other, trials = sys.argv[1], sys.argv[2], int(sys.argv[3])
models = [srnpb.load(path), srnpb.load(other)]
texts = [m.to_json() for m in models]
start = time.monotonic()
models[0].save(path)
save = time.monotonic() - start
rng = random.Random(0)
seen = 0
for i in range(trials):
    pid = os.fork()
    if pid == 0:
        model = models[i % 2]
        while True:
            model.save(path)
    time.sleep(rng.uniform(0.0, 2.0 * save))
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    seen += sum(n.endswith(".srnpb-tmp") for n in os.listdir(os.path.dirname(path)))
    if srnpb.load(path).to_json() not in texts:
        sys.exit(f"trial {i}: the file is neither model")
print(json.dumps({"trials": trials, "temp_files_seen": seen, "save_seconds": save}))
"""


def test_kill_9_during_100_saves_leaves_a_complete_model_and_no_temp_files(
    trained: Dict[str, np.ndarray], tmp_path: Path
) -> None:
    # Wide models write a few MB, so many kills land inside a write.
    path, other = tmp_path / "m.json", tmp_path / "other.json"
    srnpb.train(trained, epochs=1, hidden=300, seed=0).save(path)
    srnpb.train(trained, epochs=1, hidden=300, seed=1).save(other)
    done = subprocess.run(
        [sys.executable, "-c", KILLER, str(path), str(other), "100"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["trials"] == 100
    # Some kills came while a temp file was being written: the test is not vacuous.
    assert report["temp_files_seen"] > 0, report
    srnpb.load(path).save(path)
    assert sorted(os.listdir(tmp_path)) == ["m.json", "other.json"]
