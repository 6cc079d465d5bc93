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


@benchmark
def pilot_table() -> dict[str, float]:
    """The eight real-flight adaptations of ``cuebench pilot table`` (issue 2; target < 2 s)."""
    from pilot.aircraft import load_aircraft
    from pilot.loop import evaluate_loop
    from pilot.pilot_model import PilotWeights
    from pilot.table import real_flight_table

    aircraft = load_aircraft()
    weights = PilotWeights(1.049, 0.023, 0.493)
    return {
        "pilot_table_eight_adaptations_s": timed(lambda: real_flight_table(aircraft), repeat=3),
        "pilot_evaluate_loop_ms": 1e3 * timed(
            lambda: evaluate_loop(aircraft, "pitch", "disturbance", weights), repeat=20),
    }


@benchmark
def hexapod_kinematics_workspace_optimisation() -> dict[str, float]:
    """IK throughput, one objective evaluation, and a short optimisation (issue 5)."""
    import numpy as np

    from models.geometry import load_geometry
    from models.kinematics import inverse_kinematics
    from models.optimisation import optimise_geometry
    from models.workspace import default_envelope_path, workspace_objective
    from washout.envelope import load_envelope

    geometry = load_geometry()
    envelope = load_envelope(default_envelope_path())
    poses = np.random.default_rng(0).uniform(-0.05, 0.05, (1_000_000, 6))
    ik_s = timed(lambda: inverse_kinematics(geometry, poses), repeat=5)
    workspace_objective(geometry, envelope)  # compile the numba kernels
    objective_s = timed(lambda: workspace_objective(geometry, envelope), repeat=10)
    search_s = timed(lambda: workspace_objective(geometry, envelope, directions=768,
                                                 refine_iterations=1), repeat=10)
    result = optimise_geometry(geometry, envelope, max_iterations=10, population_size=10)
    return {
        "hexapod_ik_poses_per_s": len(poses) / ik_s,
        "hexapod_objective_eval_ms": 1e3 * objective_s,
        "hexapod_objective_search_eval_ms": 1e3 * search_s,
        "hexapod_optimise_10_generations_s": result.time_s,
        "hexapod_optimise_evaluations_per_s": result.evaluations / result.time_s,
    }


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
