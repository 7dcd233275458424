"""Recordings from one long table (pandas or polars; neither is a dependency of srnpb)."""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import numpy as np
from numpy.typing import NDArray

from ._srnpb import DataError, ParameterError, _to_seconds

__all__ = ["Recordings", "from_frame"]


class Recordings(Dict[str, Any]):
    """What ``from_frame`` returns: the recordings, as a dict, and their times in seconds.

    ``t`` holds the times laid out as the dict (``{label: [times, ...]}`` or ``{id: times}``),
    or None when the table had no time column; ``srnpb.train`` reads it itself, so a model
    trained on a frame records its sample period as ``srnpb train --id`` does.
    """

    t: Optional[Dict[str, Any]] = None


def _column(df: Any, name: str) -> NDArray[Any]:
    """One column of a pandas or polars frame as a numpy array; DataError names a missing one."""
    columns = [str(c) for c in df.columns]
    if name not in columns:
        raise DataError(f"frame: no column {name!r}; columns: {columns}")
    return np.asarray(df[name].to_numpy())


def from_frame(
    df: Any,
    *,
    id: str,
    x: str = "x",
    y: str = "y",
    t: Optional[str] = None,
    label: Optional[str] = None,
    time_unit: Optional[str] = None,
) -> Recordings:
    """The recordings of a long table (one row per sample) in the form ``srnpb.train`` takes.

    ``df``: a pandas or polars DataFrame (anything with ``columns`` and ``df[name].to_numpy()``).
    Rows with the same ``id`` are one recording, in the table's order (they need not be
    contiguous); with ``t``, its times must increase, as ``srnpb train --id`` requires, and
    come back in seconds as the result's ``.t``: ``time_unit`` ("s" or "ms") if given, else the
    column's name says (``t_ms`` milliseconds, the command line's rule), else seconds.
    With ``label`` (one value per recording): ``{label: [recording, ...]}``, recordings of a label
    sharing its PB; without: ``{str(id): recording}``. Each recording is a (T, 2) float64 array of
    the ``x`` and ``y`` columns, in the table's units. Labels and ids keep the order they first
    appear in. Raises DataError for a missing column, non-numeric or non-finite positions, a
    recording with two labels, or an empty table, or times that do not increase; ParameterError
    for a ``time_unit`` the column's name contradicts.
    """
    ids = _column(df, id)
    if len(ids) == 0:
        raise DataError("frame: no rows")
    try:
        xy = np.column_stack([_column(df, x), _column(df, y)]).astype(np.float64)
    except (TypeError, ValueError) as e:
        raise DataError(f"frame: columns {x!r}, {y!r} must be numbers ({e})") from None
    bad = np.flatnonzero(~np.isfinite(xy).all(axis=1))
    if len(bad):
        raise DataError(f"frame: row {bad[0]} has a missing or non-finite {x!r} or {y!r}")
    if time_unit is not None and t is None:
        raise ParameterError("frame: time_unit is the unit of the t column, but no t was given")
    times = _to_seconds(_column(df, t).astype(np.float64), t, time_unit) if t is not None else None
    labels = _column(df, label) if label is not None else None
    groups: Dict[Any, List[int]] = {}
    for row, key in enumerate(ids.tolist()):
        groups.setdefault(key, []).append(row)
    out = Recordings()
    out_t: Dict[str, Any] = {}
    for key, rows_list in groups.items():
        rows = np.asarray(rows_list)
        if times is not None:
            back = np.flatnonzero(np.diff(times[rows]) <= 0)
            if len(back) or not np.isfinite(times[rows]).all():
                at = rows[back[0] + 1] if len(back) else rows[0]
                raise DataError(f"frame: recording {key!r}: time does not increase at row {at}")
        rec = xy[rows]
        if labels is None:
            name = str(key)
            if name in out:
                raise DataError(f"frame: ids {key!r} and another share the name {name!r}")
            out[name] = rec
            if times is not None:
                out_t[name] = times[rows]
            continue
        values = {str(v) for v in labels[rows].tolist()}
        if len(values) != 1:
            raise DataError(f"frame: recording {key!r} has {len(values)} labels: {sorted(values)}")
        name = values.pop()
        out.setdefault(name, []).append(rec)
        if times is not None:
            out_t.setdefault(name, []).append(times[rows])
    out.t = out_t if times is not None else None
    return out
