"""Progress of long runs on stderr, the same for every command.

A tqdm bar when stderr is a terminal and tqdm is installed (the ``progress``
extra), plain lines otherwise (a log, a pipe, a notebook).  Nothing at all for
a run that ends within ``DELAY`` seconds: a fast command stays silent.  Plain
lines come at most once per ``INTERVAL`` seconds, so a run of 10,000 quick
steps writes a handful of lines, not 10,000.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

DELAY = 2.0
"""Seconds before anything is shown."""

INTERVAL = 1.0
"""Least seconds between two plain lines."""


class Progress:
    """``update(done, status)`` after each step; ``close()`` at the end."""

    def __init__(self, description: str, total: int | None = None, unit: str = "it",
                 stream: TextIO | None = None, quiet: bool = False, delay: float = DELAY,
                 interval: float = INTERVAL):
        self.description, self.total = description, total
        self.stream = stream or sys.stderr
        self.quiet, self.delay, self.interval = quiet, delay, interval
        self._started = time.monotonic()
        self._last_line = -interval
        self._bar = None if quiet else _tqdm_bar(description, total, unit, self.stream, delay)

    def update(self, done: int, status: str = "") -> None:
        if self.quiet:
            return
        if self._bar is not None:
            self._bar.n = done
            self._bar.set_postfix_str(status)
            return
        now = time.monotonic() - self._started
        last = self.total is not None and done >= self.total
        if now >= self.delay and (now - self._last_line >= self.interval or last):
            self._last_line = now
            count = f"{done}/{self.total}" if self.total is not None else f"{done}"
            print(f"{self.description} {count}" + (f": {status}" if status else ""),
                  file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _tqdm_bar(description: str, total: int | None, unit: str, stream: TextIO, delay: float):
    if not stream.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc=description, unit=unit, file=stream, delay=delay)
