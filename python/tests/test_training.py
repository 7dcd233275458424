"""Training: keywords reach the config, callbacks and progress, early stop, Ctrl-C, threads."""

from __future__ import annotations

import io
import os
import signal
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Dict, List, Optional, Tuple

import numpy as np
import pytest

import srnpb
from srnpb._progress import ProgressBar


def test_keywords_replace_config_fields(trained: Dict[str, np.ndarray]) -> None:
    adam = {"kind": "adam", "beta1": 0.8, "beta2": 0.99, "eps": 1e-7}
    m = srnpb.train(trained, config="paper", hidden=5, pb=2, encoding="displacement", optimizer=adam,
                    epochs=3, eta_bp=0.002, eta_pb=0.02, seed=4)
    c = m.config
    assert (c["hidden"], c["pb"], c["encoding"], c["epochs"], c["eta_bp"], c["eta_pb"], c["seed"]) == (
        5, 2, "displacement", 3, 0.002, 0.02, 4)
    assert c["optimizer"] == adam
    # Untouched fields keep the paper's values.
    assert (c["window"], c["eta_r"]) == (30, 0.5)
    assert m.meta["epochs"] == 3 and len(m.meta["loss_history"]) == 3
    assert all(len(v) == 2 for v in m.pb.values())


def test_optimizer_name_of_the_configs_kind_keeps_its_parameters(trained: Dict[str, np.ndarray]) -> None:
    default = srnpb.train(trained, epochs=1).config["optimizer"]
    assert srnpb.train(trained, epochs=1, optimizer=default["kind"]).config["optimizer"] == default
    assert srnpb.train(trained, epochs=1, optimizer="sgd").config["optimizer"] == {"kind": "sgd"}


@pytest.mark.parametrize("name", ["momentum", "adam"])
def test_optimizer_by_name_on_the_paper_config(trained: Dict[str, np.ndarray], name: str) -> None:
    assert srnpb.train(trained, config="paper", epochs=1, optimizer=name).config["optimizer"]["kind"] == name


def test_paper_config_is_the_printed_one(trained: Dict[str, np.ndarray]) -> None:
    c = srnpb.train(trained, config="paper", epochs=1).config
    assert (c["hidden"], c["pb"], c["eta_bp"], c["eta_pb"], c["window"], c["eta_r"]) == (10, 3, 0.01, 0.01, 30, 0.5)
    assert c["optimizer"] == {"kind": "sgd"}


def test_config_dict_and_optimizer_dict(trained: Dict[str, np.ndarray]) -> None:
    m = srnpb.train(trained, config={"hidden": 4, "epochs": 2}, optimizer={"kind": "momentum", "beta": 0.5})
    assert m.config["hidden"] == 4 and m.config["optimizer"] == {"kind": "momentum", "beta": 0.5}


def test_closed_loop_training_through_the_config_dict(trained: Dict[str, np.ndarray]) -> None:
    m = srnpb.train(trained, config={"closed_loop": 0.5, "epochs": 2})
    assert m.config["closed_loop"] == 0.5 and srnpb.train(trained, epochs=1).config["closed_loop"] == 0.0
    with pytest.raises(srnpb.ParameterError, match="closed_loop"):
        srnpb.train(trained, config={"closed_loop": 1.5, "epochs": 1})


def test_loss_decreases(trained: Dict[str, np.ndarray]) -> None:
    m = srnpb.train(trained, epochs=200, seed=0)
    hist = np.array(m.meta["loss_history"])
    assert hist.shape == (200,) and np.isfinite(hist).all()
    # The untrained default is constant velocity, so the first loss is already CV's (0.53 after 200).
    assert hist[-1] < 0.6 * hist[0]
    assert m.meta["final_loss"] == hist[-1]
    assert m.meta["stopped_early"] is False


def test_callback_every_n_and_early_stop(trained: Dict[str, np.ndarray]) -> None:
    seen: List[Tuple[int, float]] = []

    def cb(epoch: int, loss: float) -> Optional[bool]:
        seen.append((epoch, loss))
        return None

    m = srnpb.train(trained, epochs=25, callback=cb, every=10)
    assert [e for e, _ in seen] == [10, 20, 25]
    hist = m.meta["loss_history"]
    assert [loss for _, loss in seen] == [hist[9], hist[19], hist[24]]

    stops: List[int] = []

    def stop_at_7(epoch: int, loss: float) -> bool:
        stops.append(epoch)
        return epoch < 7

    m = srnpb.train(trained, epochs=1000, callback=stop_at_7)
    assert stops == list(range(1, 8))
    assert m.meta["stopped_early"] is True and m.meta["epochs"] == 7
    assert len(m.meta["loss_history"]) == 7


def test_callback_exception_propagates(trained: Dict[str, np.ndarray]) -> None:
    def boom(epoch: int, loss: float) -> None:
        raise RuntimeError(f"stop at {epoch}")

    with pytest.raises(RuntimeError, match="stop at 2"):
        srnpb.train(trained, epochs=50, callback=boom, every=2)


def test_progress_bar(trained: Dict[str, np.ndarray], capsys: pytest.CaptureFixture[str]) -> None:
    srnpb.train(trained, epochs=30, progress=True)
    err = capsys.readouterr().err
    assert "30/30 epochs" in err and "loss" in err


def test_progress_bar_text() -> None:
    out = io.StringIO()
    bar = ProgressBar(200, desc="train", file=out)
    bar.update(50, 0.125)
    bar.close((200, 0.0625))
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("train   25% |######")
    assert "50/200 epochs  loss 1.250e-01" in lines[0] and "s left" in lines[0]
    assert "100% |" + "#" * 24 + "| 200/200 epochs  loss 6.250e-02" in lines[-1]
    assert "left" not in lines[-1]


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_stops_training_within_a_second(trained: Dict[str, np.ndarray], sigint: None) -> None:
    sent: List[float] = []

    def interrupt() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        srnpb.train(trained, epochs=10**7)
    latency = time.monotonic() - sent[0]
    timer.join()
    assert latency < 1.0, latency


def test_two_threads_train_at_once(trained: Dict[str, np.ndarray]) -> None:
    """The GIL is released: two trainings in threads advance side by side, not one after the other."""
    stamps: Dict[int, List[float]] = {0: [], 1: []}

    def run(i: int) -> srnpb.Model:
        def cb(epoch: int, loss: float) -> None:
            stamps[i].append(time.monotonic())

        # Long enough (seconds each) that thread start-up order cannot decide the result.
        return srnpb.train(trained, epochs=1000, seed=i, callback=cb, every=100)

    with ThreadPoolExecutor(2) as pool:
        models = list(pool.map(run, [0, 1]))
    assert all(len(s) == 10 for s in stamps.values())
    # If either held the GIL for its whole run, one run's callbacks would all precede the other's.
    a, b = stamps[0], stamps[1]
    overlap = min(a[-1], b[-1]) - max(a[0], b[0])
    assert overlap > 0.5 * min(a[-1] - a[0], b[-1] - b[0]), (a[0], a[-1], b[0], b[-1])
    # Threads do not disturb the result.
    assert models[0].to_json() == srnpb.train(trained, epochs=1000, seed=0).to_json()


def test_main_thread_runs_while_simulating() -> None:
    done = threading.Event()
    result: List[np.ndarray] = []

    def work() -> None:
        for name in ("sine", "circle"):
            result.append(srnpb.simulate(name, seed=1))
        done.set()

    t = threading.Thread(target=work)
    spins = 0
    t.start()
    while not done.is_set():
        spins += 1
    t.join()
    # Had the simulator held the GIL, this loop would hardly have run at all.
    assert spins > 10_000, spins
    assert len(result) == 2


def test_recordings_of_one_label_share_its_pb(trained: Dict[str, np.ndarray]) -> None:
    line, circle = trained["line"], trained["circle"]
    shifted = line + np.array([0.3, -0.2])
    for recordings in ([line, shifted], (line, shifted), [line.tolist(), shifted.tolist()]):
        model = srnpb.train({"line": recordings, "circle": circle}, epochs=3)
        assert model.labels == ["line", "circle"]
        assert sorted(model.pb) == ["circle", "line"]
    # A (T, 2) nested list is still one recording.
    assert srnpb.train({"line": line.tolist()}, epochs=2).labels == ["line"]


def test_every_cli_train_option_is_a_keyword(trained: Dict[str, np.ndarray]) -> None:
    m = srnpb.train(trained, epochs=3, hidden=4, window=11, eta_r=0.3, train_noise=0.001,
                    closed_loop=0.25, loss_target=1e-9, seed=2)
    c = m.config
    assert (c["window"], c["eta_r"], c["train_noise"], c["closed_loop"], c["loss_target"]) == (
        11, 0.3, 0.001, 0.25, 1e-9)
    # None keeps the config's value; a bad one is a ParameterError naming the field.
    assert srnpb.train(trained, epochs=1, hidden=4, window=None).config["window"] == srnpb.train(
        trained, epochs=1, hidden=4).config["window"]
    with pytest.raises(srnpb.ParameterError, match="closed_loop"):
        srnpb.train(trained, epochs=1, closed_loop=2.0)
    assert srnpb.train(trained, epochs=50, hidden=4, loss_target=1e9).meta["epochs"] == 1


def test_a_list_of_recordings_trains_one_pb_each() -> None:
    t = np.arange(30.0)[:, None]
    walks = [np.hstack([0.4 * t * np.cos(a), 0.4 * t * np.sin(a) + 0.1 * np.sin(0.5 * t)]) for a in (0.0, 1.0, 2.0)]
    model = srnpb.train(walks, epochs=5)
    assert model.labels == ["0", "1", "2"]
    assert set(model.pb) == {"0", "1", "2"}
    # An untrained default (0 epochs is refused, so 1) forecasts constant velocity from 8 rows.
    straight = np.hstack([1.5 * t, -0.5 * t])[:8]
    ahead = srnpb.train(walks, epochs=1).forecast(straight, horizon=12)
    assert ahead.shape == (12, 2)
    cv = straight[-1] + (straight[-1] - straight[-2]) * np.arange(1, 13)[:, None]
    assert np.max(np.abs(ahead - cv)) < 0.05 * 1.58 * 12
    with pytest.raises(ValueError, match="empty list"):
        srnpb.train([])
