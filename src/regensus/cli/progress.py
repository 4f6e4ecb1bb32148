"""A small progress bar on stderr that appears only for runs longer than a moment."""

from __future__ import annotations

import sys
import time

__all__ = ["ProgressBar"]


class ProgressBar:
    """``[#####.....] 45/100 label, 12 s elapsed, ~15 s left`` on stderr.

    Nothing is shown until `delay_s` has passed, so short runs stay quiet; `enabled=False`
    (``--json``/``--quiet``) silences it. On a terminal the line is redrawn in place;
    elsewhere (a log file, CI) a line is printed at most every `log_every_s` seconds.

    Parameters
    ----------
    total : int
        Units of work in the run (at least 1 is assumed).
    label : str, optional
        What is counted, shown after the count; default none.
    enabled : bool, optional
        False shows nothing; default True.
    delay_s : float, optional
        Quiet time before the first line [s]; default 2.
    stream : file-like, optional
        Where the bar is written; default ``sys.stderr``.
    width : int, optional
        Characters of the bar; default 30.
    log_every_s : float, optional
        Least time between lines when `stream` is not a terminal [s]; default 10.
    """

    def __init__(self, total: int, label: str = "", enabled: bool = True, delay_s: float = 2.0,
                 stream=None, width: int = 30, log_every_s: float = 10.0) -> None:
        self.total = max(1, int(total))
        self.label = label
        self.enabled = enabled
        self.delay_s = delay_s
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.log_every_s = log_every_s
        self.start = time.monotonic()
        self._shown = False
        self._last_log = -float("inf")
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def update(self, done: int, total: int | None = None) -> None:
        """Report `done` of `total`; ``done == 0`` (the work starts now) restarts the clock.

        Parameters
        ----------
        done : int
            Units finished so far.
        total : int, optional
            A new total (the work turned out larger or smaller); default unchanged.
        """
        if total is not None:
            self.total = max(1, int(total))
        if done == 0:
            self.start = time.monotonic()
            return
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.start
        if elapsed < self.delay_s and done < self.total:
            return
        if not self._tty and done < self.total and elapsed - self._last_log < self.log_every_s:
            return
        if not self._shown and done >= self.total and elapsed < self.delay_s:
            return
        self._last_log = elapsed
        fraction = min(1.0, done / self.total)
        filled = int(round(fraction * self.width))
        left = elapsed / fraction - elapsed if fraction > 0 else float("nan")
        text = (f"[{'#' * filled}{'.' * (self.width - filled)}] {done}/{self.total} {self.label}, "
                f"{elapsed:.0f} s elapsed" + (f", ~{left:.0f} s left" if done < self.total else ""))
        end = "\n" if (done >= self.total or not self._tty) else ""
        prefix = "\r" if self._tty else ""
        self.stream.write(prefix + text + end)
        self.stream.flush()
        self._shown = done < self.total

    def close(self) -> None:
        """Finish the line if one is open."""
        if self._shown and self._tty:
            self.stream.write("\n")
            self.stream.flush()
            self._shown = False
