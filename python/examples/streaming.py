"""Live recognition of a walk that switches pattern midway, with the PB trace plotted.

The robot walks a straight line and then, without stopping, a half circle. A model trained on
the paper's three walks watches it one position at a time through a `Recogniser`, predicting
the next position and naming the pattern at every step.

    python python/examples/streaming.py --quick --out /tmp/streaming
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

import srnpb
from srnpb import plot

from _common import arguments, save

HORIZON = 30  # steps of 32 ms: about a second ahead
FORECAST_EVERY = 90

LINE = 0.8  # metres of straight line before the half circle
SWITCHING = {
    "kind": "composite",
    "segments": [
        {"kind": "line", "length": LINE, "heading": np.pi / 2},
        {"kind": "half_circle", "radius": 0.57, "turn": "left"},
    ],
}


def main() -> None:
    args = arguments(__doc__.splitlines()[0], "results/python/streaming")
    trained = {n: srnpb.simulate(n, seed=args.seed) for n in ("sine", "circle", "line")}
    model = srnpb.train(trained, config=args.config, epochs=args.epochs, seed=args.seed, progress=True)

    walk = srnpb.simulate(SWITCHING, seed=args.seed)
    # Where the line ends: it heads +y from the origin, so the first row past y = LINE metres
    # (not the swaying walk's own arc length, which is longer than the path's).
    switch = int(np.argmax(walk[:, 1] >= LINE))

    r = model.recogniser()
    steps = []
    forecasts = {}
    for t, xy in enumerate(walk):
        steps.append(r.push(xy))
        if t % FORECAST_EVERY == FORECAST_EVERY - 1:
            # "Where is it heading": the next second, from what was seen up to now.
            forecasts[t] = r.forecast(HORIZON)
    labels = [s.label for s in steps]
    pb = np.array([s.pb for s in steps])
    prediction = np.array([s.prediction for s in steps])
    changes = [t for t in range(1, len(labels)) if labels[t] != labels[t - 1]]
    after = next((t for t in range(switch, len(labels)) if labels[t] == "circle"), None)
    error = srnpb.rmse(walk[1:], prediction[:-1])
    print(f"{len(walk)} steps, the path switches from line to circle at step {switch}")
    print(f"label changes at steps {changes[:10]}{' ...' if len(changes) > 10 else ''}")
    print("recognised 'circle' from step", after, "" if after is None else f"({after - switch} steps after the switch)")
    print(f"line part: {100 * labels[:switch].count('line') / switch:.0f}% 'line'; circle part: "
          f"{100 * labels[switch:].count('circle') / (len(labels) - switch):.0f}% 'circle'")
    print(f"one-step RMSE x {error[0]:.4f} m, y {error[1]:.4f} m")
    misses = [np.linalg.norm(ahead[-1] - walk[t + HORIZON]) for t, ahead in forecasts.items() if t + HORIZON < len(walk)]
    print(f"{HORIZON}-step forecasts miss by {1000 * np.mean(misses):.0f} mm on average ({len(misses)} forecasts)")

    n_pb = pb.shape[1]
    fig = plt.figure(figsize=(13, 2.4 * n_pb))
    grid = fig.add_gridspec(n_pb, 2, width_ratios=[1.1, 1])
    top = fig.add_subplot(grid[:, 0])
    runs = [(labels[0], 0)] + [(labels[t], t) for t in changes] + [("", len(labels))]
    for (label, start), (_, end) in zip(runs, runs[1:]):
        top.plot(walk[start:end + 1, 0], walk[start:end + 1, 1], color=plot.colour(label), lw=2)
    for label in model.labels:
        top.plot([], [], color=plot.colour(label), lw=2, label=f"recognised {label}")
    top.plot(prediction[:-1, 0], prediction[:-1, 1], "k:", lw=0.8, label="one-step prediction")
    for i, (t, ahead) in enumerate(forecasts.items()):
        top.plot(ahead[:, 0], ahead[:, 1], "-", color="tab:orange", lw=2.5, alpha=0.8,
                 label=f"{HORIZON}-step forecast" if i == 0 else None)
    top.plot(*walk[switch], "ko", label="pattern switches")
    top.set_aspect("equal", adjustable="box")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.grid(True, ls=":")
    top.legend(fontsize="small", loc="best")
    top.set_title("The observed walk, coloured by the label recognised at each step")
    axes = [fig.add_subplot(grid[k, 1]) for k in range(n_pb)]
    plot.pb_trace(axes, pb, [("line", 0, switch), ("circle", switch, len(walk))], switches=[switch])
    save(fig, args.out / "streaming.png")


if __name__ == "__main__":
    main()
