"""Imitation: recognise an observed walk, then generate the trajectory that follows it.

The model watches a walk of each trained pattern by a slightly different walker (more sway
than in training), recognises it (a PB vector), fits its course networks' PBs to the walk
(`Model.fit_course`; the recognised PB vector for a model without them, e.g. `--config paper`)
and generates the pattern itself in closed loop after the same first steps. Both are plotted, with the trained pattern's own generation for comparison,
and walker B (`srnpb.imitate`) walks the recognised pattern from its own start pose, 1 m away.

    python python/examples/imitate.py --quick --out /tmp/imitate
    python python/examples/imitate.py --config paper   # the paper's settings (about a minute)
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

import srnpb
from srnpb import plot

from _common import arguments, save

PRIMER = 20


def main() -> None:
    args = arguments(__doc__.splitlines()[0], "results/python/imitate")
    trained = {n: srnpb.simulate(n, seed=args.seed) for n in ("sine", "circle", "line")}
    model = srnpb.train(trained, config=args.config, epochs=args.epochs, seed=args.seed, progress=True)

    fig, axes = plt.subplots(1, 3, figsize=(14, 4.6))
    for ax, name in zip(axes, ("sine", "circle", "line")):
        observed = srnpb.simulate(name, seed=args.seed, sway=0.025)
        rec = model.recognise(observed)
        pb = rec.pb[-1]
        # The first rows prime the context: one position alone gives no heading to walk on.
        primer = observed[:PRIMER]
        if model.config["course_networks"] > 0:
            # The course networks' PBs fitted to the whole observed walk.
            fitted = model.fit_course(observed, primer=PRIMER).pbs
            imitation = model.generate(fitted, steps=len(observed) - PRIMER, start=primer)
        else:
            imitation = model.generate(pb, steps=len(observed) - PRIMER, start=primer)
        own = model.generate(name, steps=len(observed) - PRIMER, start=primer)
        gap = np.linalg.norm(imitation - observed[PRIMER:], axis=1)
        print(f"{name:6}: recognised as {rec.label} (confidence {rec.confidence[rec.label]:.2f}), "
              f"PB {np.array2string(pb, precision=3)}; imitation is {gap.mean():.3f} m from the "
              f"observed walk on average, {gap[-1]:.3f} m at the end")
        # The whole loop: walker B recognises the walk, plans it from its own pose and walks it.
        done = srnpb.imitate(model, observed, seed=args.seed + 1, sway=0.015)
        print(f"{name:6}: walker B recognised {done.label} and walked it {done.mean_dist:.3f} m from the "
              f"observed walk on average (end {done.end_error:.3f} m, length ratio {done.length_ratio:.2f})")
        plot.trajectories(ax, {f"{name} observed": observed}, unit="m")
        ax.plot(imitation[:, 0], imitation[:, 1], "--", color="k", lw=1.2, label="generated to follow the observed walk")
        ax.plot(own[:, 0], own[:, 1], ":", color="0.5", lw=1.2, label=f"generated from the trained '{name}' PB")
        ax.plot(done.plan[:, 0], done.plan[:, 1], "--", color="C3", lw=1.0, label="walker B's plan")
        ax.plot(done.walked[:, 0], done.walked[:, 1], color="C2", lw=1.0, label="walker B walked")
        ax.legend(fontsize="small")
        ax.set_title(f"{name}: recognised as {rec.label}")
    fig.suptitle("Imitation: observe, recognise (PB), then generate closed-loop after the same first steps")
    save(fig, args.out / "imitate.png")


if __name__ == "__main__":
    main()
