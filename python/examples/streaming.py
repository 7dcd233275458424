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

SWITCHING = {
    "kind": "composite",
    "segments": [
        {"kind": "line", "length": 0.8, "heading": 1.5707963267948966},
        {"kind": "half_circle", "radius": 0.57, "turn": "left"},
    ],
}


def main() -> None:
    args = arguments(__doc__.splitlines()[0], "results/python/streaming")
    trained = {n: srnpb.simulate(n, seed=args.seed) for n in ("sine", "circle", "line")}
    model = srnpb.train(trained, config=args.config, epochs=args.epochs, seed=args.seed, progress=True)

    walk = srnpb.simulate(SWITCHING, seed=args.seed)
    # Where the line ends: the first row beyond its 0.8 m of arc length.
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(walk, axis=0), axis=1))])
    switch = int(np.searchsorted(arc, 0.8))

    r = model.recogniser()
    steps = [r.push(xy) for xy in walk]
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

    n_pb = pb.shape[1]
    fig = plt.figure(figsize=(13, 7))
    top = fig.add_subplot(2, 1, 1)
    runs = [(labels[0], 0)] + [(labels[t], t) for t in changes] + [("", len(labels))]
    for (label, start), (_, end) in zip(runs, runs[1:]):
        top.plot(walk[start:end + 1, 0], walk[start:end + 1, 1], color=plot.colour(label), lw=2)
    for label in model.labels:
        top.plot([], [], color=plot.colour(label), lw=2, label=f"recognised {label}")
    top.plot(prediction[:-1, 0], prediction[:-1, 1], "k:", lw=0.8, label="one-step prediction")
    top.plot(*walk[switch], "ko", label="pattern switches")
    top.set_aspect("equal", adjustable="box")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.grid(True, ls=":")
    top.legend(fontsize="small", loc="best")
    top.set_title("The observed walk, coloured by the label recognised at each step")
    axes = [fig.add_subplot(2, n_pb, n_pb + k + 1) for k in range(n_pb)]
    plot.pb_trace(axes, pb, [("line", 0, switch), ("circle", switch, len(walk))], switches=[switch])
    save(fig, args.out / "streaming.png")


if __name__ == "__main__":
    main()
