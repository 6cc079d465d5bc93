"""Progress lines for long work, written to stderr."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


class Progress:
    """Counts finished steps of one job and reports each one on one line.

    Parameters
    ----------
    label : str
        Name of the job, e.g. ``"pilot table"``.
    total : int
        Number of steps expected.
    stream : file, optional
        Where to write; stderr by default so stdout stays machine-readable.
    enabled : bool
        False silences it (library use, tests).
    """

    def __init__(
        self, label: str, total: int, stream: TextIO | None = None, enabled: bool = True
    ) -> None:
        self.label = label
        self.total = total
        self.done = 0
        self._stream = stream if stream is not None else sys.stderr
        self._enabled = enabled
        self._start = time.perf_counter()

    def advance(self, detail: str = "", steps: int = 1) -> None:
        """Mark ``steps`` more steps as done and print a line."""
        self.done += steps
        if self._enabled:
            elapsed = time.perf_counter() - self._start
            suffix = f" {detail}" if detail else ""
            print(
                f"[{self.label}] {self.done}/{self.total}{suffix} ({elapsed:.1f} s)",
                file=self._stream,
                flush=True,
            )
