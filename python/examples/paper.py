"""The paper's experiment (Zhong, Weber & Wermter, ICANN 2011) from Python.

Simulates the six walks, trains on sine, circle and line, recognises all six online and prints
Table 1 (one-step-ahead RMSE, metres) beside the paper's numbers and two baselines, then saves
figures like the paper's: Fig. 2 (trained walks and their predictions), Fig. 3 (PB outputs while
the three trained walks are fed one after another) and Fig. 4 (the untrained walks).

    python python/examples/paper.py --out results/python/paper        # full run
    python python/examples/paper.py --quick --out /tmp/paper           # CI: seconds
"""

from __future__ import annotations

import time
from collections import Counter
from typing import Dict, List

import matplotlib.pyplot as plt
import numpy as np

import srnpb
from srnpb import plot

from _common import arguments, chain, save

TRAINED = ["sine", "circle", "line"]


def main() -> None:
    args = arguments(__doc__.splitlines()[0], "results/python/paper")
    walks = {name: srnpb.simulate(name, seed=args.seed) for name in srnpb.presets()}
    t0 = time.monotonic()
    model = srnpb.train({n: walks[n] for n in TRAINED}, config=args.config, epochs=args.epochs,
                        seed=args.seed, progress=True)
    print(f"trained {model.meta['epochs']} epochs in {time.monotonic() - t0:.1f} s, "
          f"final loss {model.meta['final_loss']:.3e}")
    model.save(args.out / "model.json")

    predicted: Dict[str, np.ndarray] = {}
    print(f"\n{'walk':8} {'srnpb x':>8} {'y':>7} {'paper x':>8} {'y':>7} {'copy x':>7} {'y':>7} "
          f"{'c.vel x':>7} {'y':>7}  recognised (late half)")
    for row in srnpb.paper_table():
        name = row["walk"]
        xy = walks[name]
        rec = model.recognise(xy)
        predicted[name] = rec.prediction[:-1]
        ours = srnpb.rmse(xy[1:], rec.prediction[:-1])
        copy = srnpb.rmse(xy[1:], srnpb.copy_last(xy)[:-1])
        cv = srnpb.rmse(xy[2:], srnpb.constant_velocity(xy)[1:-1])
        late: List[str] = rec.labels[len(rec.labels) // 2:]
        label, count = Counter(late).most_common(1)[0]
        print(f"{name:8} {ours[0]:8.4f} {ours[1]:7.4f} {row['x']:8.4f} {row['y']:7.4f} {copy[0]:7.4f} "
              f"{copy[1]:7.4f} {cv[0]:7.4f} {cv[1]:7.4f}  {label} {100 * count / len(late):.0f}%"
              f"{'' if row['trained'] else '  (untrained)'}")

    shifted = {n: walks[n][1:] for n in walks}
    for fig_no, names in ((2, TRAINED), (4, [n + "2" for n in TRAINED])):
        fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), gridspec_kw={"height_ratios": [2, 1]})
        for ax, err_ax, name in zip(axes[0], axes[1], names):
            plot.trajectories(ax, {name: shifted[name]}, {name: predicted[name]}, title=name, unit="m")
            # The predictions lie within millimetres of the walk, so the error gets its own axis.
            xy = walks[name]
            err_ax.plot(1000 * np.linalg.norm(predicted[name] - xy[1:], axis=1), color=plot.colour(name),
                        lw=0.8, label="srnpb")
            err_ax.plot(1000 * np.linalg.norm(xy[:-1] - xy[1:], axis=1), color="0.6", lw=0.8,
                        label="copy last position")
            err_ax.set_xlabel("time step")
            err_ax.set_ylabel("one-step error (mm)")
            err_ax.grid(True, ls=":")
            err_ax.legend(fontsize="small")
        fig.suptitle(f"Fig. {fig_no}: {'trained' if fig_no == 2 else 'untrained'} walks (solid) and "
                     "one-step-ahead predictions (dashed)")
        save(fig, args.out / f"fig{fig_no}.png")

    # Fig. 3 feeds circle, line, sine in this order, each continuing where the last ended.
    seq, segments = chain([(n, walks[n]) for n in ("circle", "line", "sine")])
    rec = model.recognise(seq)
    n_pb = rec.pb.shape[1]
    fig, axes = plt.subplots(1, n_pb, figsize=(4.3 * n_pb, 3.6), squeeze=False)
    plot.pb_trace(list(axes[0]), rec.pb, segments)
    fig.suptitle("Fig. 3: PB outputs while the three trained walks are fed one after another")
    save(fig, args.out / "fig3.png")
    for label, start, end in segments:
        part = rec.labels[start:end]
        print(f"fed {label:6}: recognised as {label} in {100 * part.count(label) / len(part):.0f}% of steps")
    print(f"\nfigures and model in {args.out}")


if __name__ == "__main__":
    main()
