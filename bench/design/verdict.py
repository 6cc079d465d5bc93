"""The design's verdict: every check of the integrated design, in one place.

A design passes when every stage ran and every check below passed, at full scale
(the house rule: a result is never scaled, clipped or relaxed to make a check pass).
The checks, each with its value and limit, are read from the typed results
(:class:`bench.design.results.DesignResults`), one function per group of checks in
:data:`CHECKS` (to add a check, add a function there that returns
:class:`bench.design.results.Check` records):

``stage.<name>``
    the stage ran ("computed" or "cached"); "failed" and "not available" fail.
``verification.<flight>.<check>``
    each check of each MuJoCo verification run (:func:`bench.verify.verify_trajectory`):
    legs within the stroke, leg velocities and forces within the actuator ratings,
    leg tracking, loop closure, specific-force correlation at the head ≥ 0.95,
    no MuJoCo warning, no NaN.
``trajectory_scale``
    the bench was driven with the washout's own command (scale 1): a trajectory
    scaled after the washout to fit a base that cannot hold it is not what the
    washout commands, so the design fails.
``bench.scale_to_workspace``
    the diagnostic post-washout scaling is off (it is not a washout's command).
``faults.guarded_pass`` and ``faults.unguarded_flagged``
    every fault scenario with the safety system passes (100 %), and every one
    without it exceeds a physical limit (100 %: the campaign shows what the safety
    system prevents).
``loads.<member>`` and ``loads.envelope_scale``
    the envelope sweep (:func:`bench.envelope_sweep.sweep_envelope`): every member's peak
    load within its design load, over the whole envelope (scale 1; a base that reaches
    only k < 1 of it is swept over that part, and the scale check fails).
``faults.phase_flights``
    the fault onsets are drawn from at least 2 different flights (when there are
    at least 2).
``codesign.feasible``
    the final washout's trajectories are feasible on the final base (real IK,
    stroke margin, leg velocity, joint angles).
``baseline_fit.lower_j`` and ``baseline_fit.lower_perception``
    the co-designed set has a lower J than CW2 fitted to the same base in every
    axis × task cell, and a lower total perception error. A cell whose real-flight
    pilot does not use the motion channel (W_SCC = 0, e.g. the c172p's maneuver
    cells) has a J that no washout changes: it is listed as flat (its two J equal,
    which is checked) and the limit is the other cells, at least one.
``hexapod.objective``
    the optimised base holds the whole motion envelope: k ≥ 1 (paper Fig. 13;
    k < 1 means the envelope is scaled by k to fit).
``hexapod.fills``
    the envelope fills the base: k in the base's usable workspace (its stroke less the
    reserve the trajectories keep at each end,
    :func:`models.trajectory_feasibility.usable_objective`) ≤ 1 + ``codesign.k_slack``
    (a base much larger than the envelope is oversized for the cues it gives).
``hexapod.natural_frequency``
    the final base's lowest natural frequency over the envelope is at least
    ``hexapod.min_natural_frequency_hz`` (:mod:`models.base_dynamics`).
``cueing.error_reduction``, ``cueing.correlation`` and ``cueing.fallbacks``
    with ``washout.algorithm = "mpc"`` (:func:`models.codesign.cueing_comparison.compare_cueing`,
    the MPC against the co-designed washout on the same base and flights): a total
    perception error at least 20 % lower, a perceived-cue correlation at least the
    classical washout's in every axis (value: the smallest MPC − classical difference),
    and no solver fallback.
``feedback.holds``
    Fig. 1's feedback step: the pilot's behaviour holds with the motion system
    measured on the bench (:mod:`bench.design.feedback`).

Examples
--------
>>> from cuebench.bench.design.results import SCHEMA_VERSION, DesignResults, StageRow
>>> results = DesignResults(SCHEMA_VERSION, "t", "wright_flyer", (StageRow("pilot", "computed"),))
>>> verdict = design_verdict(results)
>>> verdict.passed, verdict.failed
(True, ())
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from cuebench.bench.design.results import (
    Check,
    CueingComparison,
    DesignResults,
    FaultRow,
    LoadsResult,
    Verdict,
    VerificationRun,
)

__all__ = [
    "CHECKS",
    "MPC_ERROR_REDUCTION",
    "RAN",
    "describe",
    "design_checks",
    "design_verdict",
    "format_value",
]

#: Stage statuses that count as having run.
RAN = ("computed", "cached")

#: How each verification check compares its value with its limit.
_VERIFY_RELATION = {
    "forces_within_rating": "≤",
    "legs_within_stroke": "within",
    "leg_velocity_within_rating": "≤",
    "leg_tracking": "≤",
    "constraint_violation": "≤",
    "specific_force_correlation": "≥",
    "no_warnings": "none",
    "finite": "=",
}

#: The least relative reduction of the total perception error the MPC must reach.
MPC_ERROR_REDUCTION = 0.20


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if math.isfinite(value) else None


def _runs(results: DesignResults) -> tuple[VerificationRun, ...]:
    return results.verification.runs if results.verification else ()


def _scenarios(results: DesignResults) -> tuple[FaultRow, ...]:
    return results.faults.scenarios if results.faults else ()


def _fraction_check(name: str, rows: Sequence[FaultRow]) -> Check:
    done = sum(1 for row in rows if row.passed)
    return Check(name, "faults", done / len(rows), "=", 1.0, "1", done == len(rows))


def _stage_checks(results: DesignResults) -> list[Check]:
    return [Check(f"stage.{stage.name}", stage.name, stage.status, "=", " or ".join(RAN), "",
                  stage.status in RAN) for stage in results.stages]


def _hexapod_checks(results: DesignResults) -> list[Check]:
    if results.hexapod is None:
        return []
    hexapod = results.hexapod
    k = _number(hexapod.optimised_objective)
    checks = [Check("hexapod.objective", "hexapod", k, "≥", 1.0, "1", k is not None and k >= 1.0)]
    if results.codesign is not None and results.codesign.ended:
        top = 1.0 + results.codesign.k_slack
        usable = _number(hexapod.usable_objective)
        checks.append(Check("hexapod.fills", "hexapod", usable, "≤", top, "1",
                            usable is not None and usable <= top))
    optimised = hexapod.dynamics.get("optimised")
    if optimised is not None and hexapod.min_natural_frequency_hz is not None:
        lowest = _number(optimised.lowest_over_envelope_hz)
        checks.append(Check("hexapod.natural_frequency", "hexapod", lowest, "≥",
                            hexapod.min_natural_frequency_hz, "Hz",
                            lowest is not None and lowest >= hexapod.min_natural_frequency_hz))
    return checks


def _codesign_checks(results: DesignResults) -> list[Check]:
    if results.codesign is None:
        return []
    margin = _number(results.codesign.final_margin)
    return [Check("codesign.feasible", "codesign", margin, "≥", 0.0, "1",
                  margin is not None and margin >= 0.0)]


def _baseline_fit_checks(results: DesignResults) -> list[Check]:
    fit = results.baseline_fit
    if fit is None:
        return []
    lower, flat = len(fit.lower_j_cells), len(fit.flat_j_cells)
    return [
        Check("baseline_fit.lower_j", "baseline_fit", lower, "=", fit.cells_total - flat,
              "cells", lower >= 1 and lower == fit.cells_total - flat),
        Check("baseline_fit.lower_perception", "baseline_fit",
              _number(fit.tuned.perception_error), "≤",
              _number(fit.cw2_fitted.perception_error), "1", fit.lower_perception),
    ]


def _scaling_checks(results: DesignResults) -> list[Check]:
    if results.config is None:
        return []
    used = results.config.bench.scale_to_workspace
    return [Check("bench.scale_to_workspace", "verification", used, "=", False, "", not used)]


def _verification_checks(results: DesignResults) -> list[Check]:
    return [Check(f"verification.{run.flight}.{key}", "verification", check.value,
                  _VERIFY_RELATION.get(key, "="), check.limit, check.unit, check.passed)
            for run in _runs(results) for key, check in run.checks.items()]


def _trajectory_scale_checks(results: DesignResults) -> list[Check]:
    scales = [_number(row.trajectory_scale) for row in (*_runs(results), *_scenarios(results))]
    if not scales:
        return []
    scale = min((s for s in scales if s is not None), default=None)
    return [Check("trajectory_scale", "verification", scale, "=", 1.0, "1",
                  scale == 1.0 and None not in scales)]


def _fault_checks(results: DesignResults) -> list[Check]:
    faults = _scenarios(results)
    guarded = [row for row in faults if row.safety_enabled]
    unguarded = [row for row in faults if not row.safety_enabled]
    checks = []
    if guarded:
        checks.append(_fraction_check("faults.guarded_pass", guarded))
    if unguarded:
        checks.append(_fraction_check("faults.unguarded_flagged", unguarded))
    return checks


def _loads_checks(results: DesignResults) -> list[Check]:
    loads: LoadsResult | None = results.loads
    if loads is None:
        return []
    checks = []
    for member in loads.members:
        peak, design = _number(member.peak_n), _number(member.design_load_n)
        checks.append(Check(f"loads.{member.member}", "loads", peak, "≤", design, "N",
                            peak is not None and design is not None and peak <= design))
    scale = _number(loads.scale)
    checks.append(Check("loads.envelope_scale", "loads", scale, "=", 1.0, "1",
                        scale is not None and scale >= 1.0))
    return checks


def _cueing_checks(results: DesignResults) -> list[Check]:
    comparison: CueingComparison | None = (results.trajectories.cueing_comparison
                                           if results.trajectories else None)
    if comparison is None:
        return []
    reduction = _number(comparison.total_error_reduction)
    classical = comparison.algorithms["classical"].correlation
    mpc = comparison.algorithms["mpc"]
    differences = [(mpc.correlation[axis] or 0.0) - (classical[axis] or 0.0)
                   for axis in classical]
    at_least = comparison.correlation_at_least_classical
    return [
        Check("cueing.error_reduction", "trajectories", reduction, "≥", MPC_ERROR_REDUCTION,
              "1", reduction is not None and reduction >= MPC_ERROR_REDUCTION),
        Check("cueing.correlation", "trajectories", min(differences, default=None), "≥", 0.0,
              "1", bool(at_least) and all(at_least.values())),
        Check("cueing.fallbacks", "trajectories", mpc.fallbacks, "=", 0, "",
              mpc.fallbacks == 0),
    ]


def _phase_flight_checks(results: DesignResults) -> list[Check]:
    faults = _scenarios(results)
    flights = results.flights.flights if results.flights else ()
    if not faults or len(flights) < 2:
        return []
    phase_flights = {row.trajectory for row in faults if row.trajectory}
    return [Check("faults.phase_flights", "faults", len(phase_flights), "≥", 2, "flights",
                  len(phase_flights) >= 2)]


def _feedback_checks(results: DesignResults) -> list[Check]:
    feedback = results.feedback
    if feedback is None:
        return []
    return [Check("feedback.holds", "feedback", feedback.verdict, "=",
                  "the pilot's behaviour holds", "", feedback.holds)]


#: Every group of checks, in stage order: each reads the results and returns its checks.
CHECKS: tuple[Callable[[DesignResults], list[Check]], ...] = (
    _stage_checks, _hexapod_checks, _codesign_checks, _baseline_fit_checks, _scaling_checks,
    _verification_checks, _trajectory_scale_checks, _fault_checks, _loads_checks,
    _cueing_checks, _phase_flight_checks, _feedback_checks,
)


def design_checks(results: DesignResults) -> list[Check]:
    """Every check of the design in ``results`` (see the module docstring), in stage order."""
    return [check for group in CHECKS for check in group(results)]


def design_verdict(results: DesignResults) -> Verdict:
    """The verdict of the design in ``results``: ``passed`` (every check passed),
    ``failed`` (the names of the failing checks, in stage order) and ``checks``."""
    checks = design_checks(results)
    failed = tuple(check.name for check in checks if not check.passed)
    return Verdict(passed=not failed, failed=failed, checks=tuple(checks))


def format_value(value: Any, unit: str = "") -> str:
    """A check's value or limit as text: numbers to 4 significant digits, pairs as [a, b]."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float):
        text = f"{value:.4g}"
    elif isinstance(value, list | tuple):
        text = "[" + ", ".join(format_value(v) for v in value) + "]"
    elif isinstance(value, Mapping):
        text = ", ".join(f"{k}: {v}" for k, v in value.items()) or "none"
    else:
        return str(value)
    return f"{text} {unit}" if unit and unit != "1" else text


def describe(check: Check) -> str:
    """One line for a check: ``name: value (limit ≥ limit)``."""
    limit = "none" if check.relation == "none" else (
        f"{check.relation} {format_value(check.limit)}")
    return f"{check.name}: {format_value(check.value, check.unit)} (limit {limit})"
