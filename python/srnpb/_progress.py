"""A small text progress bar for training (numpy is the only runtime dependency, so no tqdm)."""

from __future__ import annotations

import sys
import time
from typing import Optional, TextIO, Tuple


class ProgressBar:
    """Draws ``desc  42% |#####     | 420/1000 epochs  loss 1.230e-03  3.1 s, ~4 s left`` on one line.

    Redraws at most every ``interval`` seconds so printing never slows training down; on a
    stream that is not a terminal it writes a plain line per redraw instead of overwriting.
    """

    def __init__(
        self,
        total: int,
        desc: str = "",
        file: Optional[TextIO] = None,
        width: int = 24,
        interval: float = 0.2,
    ) -> None:
        self.total = max(int(total), 0)
        self.desc = desc
        self.file = file if file is not None else sys.stderr
        self.width = width
        self.interval = interval
        self.start = time.monotonic()
        self._drawn = -float("inf")
        self._tty = bool(getattr(self.file, "isatty", lambda: False)())
        self.epoch = 0
        self.loss = float("nan")
        self.note: Optional[str] = None

    def render(self) -> str:
        """The bar's text for the current epoch and loss (or the closing note, if one was given)."""
        if self.note is not None:
            head = f"{self.desc}  " if self.desc else ""
            return f"{head}{self.note}  {time.monotonic() - self.start:.1f} s"
        frac = min(self.epoch / self.total, 1.0) if self.total else 1.0
        filled = int(round(frac * self.width))
        bar = "#" * filled + " " * (self.width - filled)
        elapsed = time.monotonic() - self.start
        head = f"{self.desc}  " if self.desc else ""
        left = ""
        if 0 < self.epoch < self.total:
            left = f", ~{elapsed / self.epoch * (self.total - self.epoch):.0f} s left"
        return (
            f"{head}{frac * 100:3.0f}% |{bar}| {self.epoch}/{self.total} epochs"
            f"  loss {self.loss:.3e}  {elapsed:.1f} s{left}"
        )

    def update(self, epoch: int, loss: float, total: Optional[int] = None, desc: Optional[str] = None) -> None:
        """Record the latest epoch and loss (and the run's epochs and stage, which training may
        settle only once it runs); redraw if the last drawing is old enough."""
        self.epoch, self.loss = int(epoch), float(loss)
        if total is not None:
            self.total = max(int(total), 0)
        if desc is not None:
            self.desc = desc
        now = time.monotonic()
        # A log file gets a line per redraw, so it gets far fewer than a terminal does.
        interval = self.interval if self._tty else max(self.interval, 5.0)
        if now - self._drawn >= interval:
            self._drawn = now
            self._draw(final=False)

    def close(
        self,
        final: Optional[Tuple[int, float]] = None,
        total: Optional[int] = None,
        desc: Optional[str] = None,
        note: Optional[str] = None,
    ) -> None:
        """Draw the final state and end the line: ``(epoch, loss)`` and the run's ``total`` epochs
        and ``desc`` if given, or ``note`` instead of the bar (when no epoch ran, a bar of
        ``0/300 epochs  loss nan`` would say nothing true)."""
        if final is not None:
            self.epoch, self.loss = int(final[0]), float(final[1])
        if total is not None:
            self.total = max(int(total), 0)
        if desc is not None:
            self.desc = desc
        self.note = note
        self._draw(final=True)

    def _draw(self, final: bool) -> None:
        text = self.render()
        if self._tty:
            self.file.write("\r" + text + ("\n" if final else ""))
        else:
            self.file.write(text + "\n")
        self.file.flush()
