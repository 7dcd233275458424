"""Optional matplotlib figures of walks, predictions and PB traces (needs ``pip install matplotlib``).

Nothing here computes: the functions draw arrays that the rest of the package returns.
"""

from __future__ import annotations

import os
import tempfile
from typing import TYPE_CHECKING, Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: One colour per walk family, as in the paper's Fig. 3 (circle blue, line red, sine green).
COLOURS: Dict[str, str] = {"circle": "tab:blue", "line": "tab:red", "sine": "tab:green"}


def colour(label: str) -> Optional[str]:
    """The colour of a walk's family (``"sine2"`` -> the sine colour), or None for matplotlib's."""
    return COLOURS.get(label.rstrip("0123456789"))


def trajectories(
    ax: "Axes",
    actual: Mapping[str, ArrayLike],
    predicted: Optional[Mapping[str, ArrayLike]] = None,
    title: Optional[str] = None,
    unit: Optional[str] = None,
) -> "Axes":
    """Top-down view: each actual walk solid, its prediction (same key) dashed, equal axes; the
    axes name ``unit`` (e.g. ``"m"`` for the simulator's walks, ``model.unit``) if given."""
    for name, xy in actual.items():
        a = np.asarray(xy, dtype=float)
        c = colour(name)
        (line,) = ax.plot(a[:, 0], a[:, 1], "-", color=c, lw=1.5, label=f"{name}")
        if predicted is not None and name in predicted:
            p = np.asarray(predicted[name], dtype=float)
            ax.plot(p[:, 0], p[:, 1], "--", color=line.get_color(), lw=1.0, label=f"{name} predicted")
    ax.set_xlabel(f"x ({unit})" if unit else "x")
    ax.set_ylabel(f"y ({unit})" if unit else "y")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, ls=":")
    ax.legend(fontsize="small")
    if title:
        ax.set_title(title)
    return ax


def pb_trace(
    axes: Sequence["Axes"],
    pb: ArrayLike,
    segments: Sequence[Tuple[str, int, int]],
    switches: Sequence[int] = (),
) -> Sequence["Axes"]:
    """PB outputs over time, one axis per PB unit, coloured by the walk being fed (as Fig. 3).

    ``pb`` has shape (T, n_pb); ``segments`` are ``(label, start, end)`` row ranges; ``switches``
    are steps to mark with a vertical line (for example where the recognised label changed).
    """
    p = np.asarray(pb, dtype=float)
    for k, ax in enumerate(axes):
        for label, start, end in segments:
            t = np.arange(start, end)
            ax.plot(t, p[start:end, k], color=colour(label), lw=1.0, label=label)
        for s in switches:
            ax.axvline(s, color="0.4", ls=":", lw=0.8)
        ax.set_title(f"Output of PB unit {k + 1}", fontsize="medium")
        ax.set_xlabel("time step")
        ax.grid(True, ls=":")
    axes[0].legend(fontsize="small")
    return axes


def save(fig: "Figure", path: "os.PathLike[str] | str", **kwargs: Any) -> None:
    """Save a figure atomically: into a temporary file beside ``path``, then renamed over it."""
    target = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(target))
    os.makedirs(folder, exist_ok=True)
    suffix = os.path.splitext(target)[1]
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=suffix, dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format=suffix.lstrip(".") or "png", **kwargs)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
