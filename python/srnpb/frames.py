"""Recordings from one long table (pandas or polars; neither is a dependency of srnpb)."""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import numpy as np
from numpy.typing import NDArray

from ._srnpb import DataError

__all__ = ["from_frame"]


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
) -> Dict[str, Any]:
    """The recordings of a long table (one row per sample) in the form ``srnpb.train`` takes.

    ``df``: a pandas or polars DataFrame (anything with ``columns`` and ``df[name].to_numpy()``).
    Rows with the same ``id`` are one recording, in the table's order (they need not be
    contiguous); with ``t``, its times must increase, as ``srnpb train --id`` requires.
    With ``label`` (one value per recording): ``{label: [recording, ...]}``, recordings of a label
    sharing its PB; without: ``{str(id): recording}``. Each recording is a (T, 2) float64 array of
    the ``x`` and ``y`` columns, in the table's units. Labels and ids keep the order they first
    appear in. Raises DataError for a missing column, non-numeric or non-finite positions, a
    recording with two labels, or an empty table, or times that do not increase.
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
    times = _column(df, t).astype(np.float64) if t is not None else None
    labels = _column(df, label) if label is not None else None
    groups: Dict[Any, List[int]] = {}
    for row, key in enumerate(ids.tolist()):
        groups.setdefault(key, []).append(row)
    out: Dict[str, Any] = {}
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
            continue
        values = {str(v) for v in labels[rows].tolist()}
        if len(values) != 1:
            raise DataError(f"frame: recording {key!r} has {len(values)} labels: {sorted(values)}")
        out.setdefault(values.pop(), []).append(rec)
    return out
