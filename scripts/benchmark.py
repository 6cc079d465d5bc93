"""Performance figures of every cuebench capability, printed as one JSON object.

This is not a test: nothing here asserts a time. Each capability adds one
function decorated with ``@benchmark`` that returns a dict of named figures
(units in the names). ``--only NAME`` runs the functions whose name contains NAME.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable

BENCHMARKS: list[Callable[[], dict[str, float]]] = []


def benchmark(func: Callable[[], dict[str, float]]) -> Callable[[], dict[str, float]]:
    """Register a benchmark function."""
    BENCHMARKS.append(func)
    return func


def timed(func: Callable[[], object], repeat: int = 1) -> float:
    """Best wall time of ``repeat`` calls of ``func``, in seconds."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - start)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="", help="run only benchmarks whose name contains this")
    args = parser.parse_args(argv)
    figures: dict[str, float] = {}
    for func in BENCHMARKS:
        if args.only in func.__name__:
            print(f"[benchmark] {func.__name__}", file=sys.stderr, flush=True)
            figures.update(func())
    print(json.dumps(figures, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
