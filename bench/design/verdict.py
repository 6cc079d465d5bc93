"""The design's verdict: every check of the integrated design, in one place.

A design passes when every stage ran and every check below passed, at full scale
(the house rule: a result is never scaled, clipped or relaxed to make a check pass).
The checks, each with its value and limit, are read from the results mapping
(layout: :mod:`bench.design.report`):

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
``cueing.error_reduction``, ``cueing.correlation`` and ``cueing.fallbacks``
    with ``washout.algorithm = "mpc"`` (:func:`models.cueing_comparison.compare_cueing`,
    the MPC against the co-designed washout on the same base and flights): a total
    perception error at least 20 % lower, a perceived-cue correlation at least the
    classical washout's in every axis (value: the smallest MPC − classical difference),
    and no solver fallback.
``feedback.holds``
    Fig. 1's feedback step: the pilot's behaviour holds with the motion system
    measured on the bench (:mod:`bench.design.feedback`).

Examples
--------
>>> verdict = design_verdict({"stages": [{"name": "pilot", "status": "computed"}]})
>>> verdict["passed"], verdict["failed"]
(True, [])
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

__all__ = [
    "MPC_ERROR_REDUCTION",
    "RAN",
    "Check",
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


@dataclass(frozen=True)
class Check:
    """One check of the design.

    Parameters
    ----------
    name : str
        Dotted name, e.g. ``verification.straight_turbulence.specific_force_correlation``.
    stage : str
        The stage whose result it checks (``pilot`` … ``feedback``).
    value
        The measured value (number, pair, text or None when it could not be measured).
    relation : str
        How ``value`` is compared with ``limit``: ``≥``, ``≤``, ``=``, ``within``, ``none``.
    limit
        The limit (number, [low, high] pair or text).
    unit : str
        Unit of value and limit (SI; ``1`` for a ratio).
    passed : bool
    """

    name: str
    stage: str
    value: Any
    relation: str
    limit: Any
    unit: str
    passed: bool

    def to_mapping(self) -> dict[str, Any]:
        """A JSON-ready mapping."""
        return asdict(self)


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value) if math.isfinite(value) else None


def _fraction_check(name: str, rows: Sequence[Mapping[str, Any]]) -> Check:
    done = sum(1 for row in rows if row.get("passed"))
    return Check(name, "faults", done / len(rows), "=", 1.0, "1", done == len(rows))


def _verification_checks(rows: Sequence[Mapping[str, Any]]) -> list[Check]:
    checks = []
    for row in rows:
        flight = row.get("flight", "?")
        per_check = row.get("checks")
        if not isinstance(per_check, Mapping):  # results of a bench without per-check detail
            checks.append(Check(f"verification.{flight}", "verification",
                                ", ".join(row.get("failed_checks") or []) or "all pass",
                                "=", "all pass", "", bool(row.get("passed"))))
            continue
        for key, check in per_check.items():
            checks.append(Check(f"verification.{flight}.{key}", "verification",
                                check.get("value"), _VERIFY_RELATION.get(key, "="),
                                check.get("limit"), check.get("unit", ""),
                                bool(check.get("passed"))))
    return checks


def _loads_checks(loads: Any) -> list[Check]:
    if not isinstance(loads, Mapping) or "members" not in loads:
        return []
    checks = []
    for member in loads["members"]:
        peak, design = _number(member.get("peak_n")), _number(member.get("design_load_n"))
        checks.append(Check(f"loads.{member.get('member', '?')}", "loads", peak, "≤", design,
                            "N", peak is not None and design is not None and peak <= design))
    scale = _number(loads.get("scale"))
    checks.append(Check("loads.envelope_scale", "loads", scale, "=", 1.0, "1",
                        scale is not None and scale >= 1.0))
    return checks


#: The least relative reduction of the total perception error the MPC must reach.
MPC_ERROR_REDUCTION = 0.20


def _cueing_checks(comparison: Any) -> list[Check]:
    if not isinstance(comparison, Mapping) or "algorithms" not in comparison:
        return []
    reduction = _number(comparison.get("total_error_reduction"))
    classical = comparison["algorithms"]["classical"]["correlation"]
    mpc = comparison["algorithms"]["mpc"]
    differences = [(mpc["correlation"][axis] or 0.0) - (classical[axis] or 0.0)
                   for axis in classical]
    at_least = comparison.get("correlation_at_least_classical") or {}
    fallbacks = mpc.get("fallbacks")
    return [
        Check("cueing.error_reduction", "trajectories", reduction, "≥", MPC_ERROR_REDUCTION,
              "1", reduction is not None and reduction >= MPC_ERROR_REDUCTION),
        Check("cueing.correlation", "trajectories", min(differences, default=None), "≥", 0.0,
              "1", bool(at_least) and all(at_least.values())),
        Check("cueing.fallbacks", "trajectories", fallbacks, "=", 0, "",
              fallbacks == 0),
    ]


def design_checks(results: Mapping[str, Any]) -> list[Check]:
    """Every check of the design in ``results`` (see the module docstring), in stage order."""
    checks = [
        Check(f"stage.{stage['name']}", stage["name"], stage.get("status"), "=",
              " or ".join(RAN), "", stage.get("status") in RAN)
        for stage in results.get("stages", [])
    ]
    hexapod = results.get("hexapod")
    if isinstance(hexapod, Mapping) and "optimised_objective" in hexapod:
        k = _number(hexapod["optimised_objective"])
        checks.append(Check("hexapod.objective", "hexapod", k, "≥", 1.0, "1",
                            k is not None and k >= 1.0))
    codesign = results.get("codesign")
    if isinstance(codesign, Mapping) and "final_margin" in codesign:
        margin = _number(codesign["final_margin"])
        checks.append(Check("codesign.feasible", "codesign", margin, "≥", 0.0, "1",
                            margin is not None and margin >= 0.0))
    fit = results.get("baseline_fit")
    if isinstance(fit, Mapping) and "lower_j_cells" in fit:
        lower, total = len(fit["lower_j_cells"]), fit["cells_total"]
        flat = len(fit.get("flat_j_cells", []))
        checks.append(Check("baseline_fit.lower_j", "baseline_fit", lower, "=", total - flat,
                            "cells", lower >= 1 and lower == total - flat))
        checks.append(Check("baseline_fit.lower_perception", "baseline_fit",
                            _number(fit["tuned"]["perception_error"]), "≤",
                            _number(fit["cw2_fitted"]["perception_error"]), "1",
                            bool(fit["lower_perception"])))
    config = results.get("config")
    if isinstance(config, Mapping) and "scale_to_workspace" in (config.get("bench") or {}):
        used = bool(config["bench"]["scale_to_workspace"])
        checks.append(Check("bench.scale_to_workspace", "verification", used, "=", False, "",
                            not used))
    verification = results.get("verification") or []
    checks += _verification_checks(verification)
    scales = [_number(row.get("trajectory_scale"))
              for row in [*verification, *(results.get("faults") or [])]
              if "trajectory_scale" in row]
    if scales:
        scale = min((s for s in scales if s is not None), default=None)
        checks.append(Check("trajectory_scale", "verification", scale, "=", 1.0, "1",
                            scale == 1.0 and None not in scales))
    faults = results.get("faults") or []
    guarded = [row for row in faults if row.get("safety_enabled", True)]
    unguarded = [row for row in faults if not row.get("safety_enabled", True)]
    if guarded:
        checks.append(_fraction_check("faults.guarded_pass", guarded))
    if unguarded:
        checks.append(_fraction_check("faults.unguarded_flagged", unguarded))
    checks += _loads_checks(results.get("loads"))
    checks += _cueing_checks(results.get("cueing_comparison"))
    phase_flights = {row.get("trajectory") for row in faults if row.get("trajectory")}
    if faults and len(results.get("flights") or []) >= 2:
        checks.append(Check("faults.phase_flights", "faults", len(phase_flights), "≥", 2,
                            "flights", len(phase_flights) >= 2))
    feedback = results.get("feedback")
    if isinstance(feedback, Mapping) and "holds" in feedback:
        checks.append(Check("feedback.holds", "feedback", feedback.get("verdict"), "=",
                            "the pilot's behaviour holds", "", bool(feedback["holds"])))
    return checks


def design_verdict(results: Mapping[str, Any]) -> dict[str, Any]:
    """The verdict of the design in ``results``.

    Returns
    -------
    dict
        ``passed`` (bool: every check passed), ``failed`` (names of the failing
        checks, in stage order) and ``checks`` (every :class:`Check` as a mapping).
    """
    checks = design_checks(results)
    failed = [check.name for check in checks if not check.passed]
    return {"passed": not failed, "failed": failed,
            "checks": [check.to_mapping() for check in checks]}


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


def describe(check: Mapping[str, Any]) -> str:
    """One line for a check mapping: ``name: value (limit ≥ limit)``."""
    relation = check.get("relation", "=")
    limit = "none" if relation == "none" else f"{relation} {format_value(check.get('limit'))}"
    return (f"{check['name']}: {format_value(check.get('value'), check.get('unit', ''))} "
            f"(limit {limit})")
