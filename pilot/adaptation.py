"""Adaptation of the pilot model's weights to an aircraft (paper Eq. 1, Table 1).

The sensory weights W_i are the only free parameters of the descriptive model.
They are chosen to minimise J = σ_e² + Q σ_u² + R σ_u̇² over the bounded box
0 ≤ W_i ≤ ``WEIGHT_BOUND``, subject to a stable closed loop (Nyquist count with
exact delays) and to an error-sensitivity peak max|1/(1 + L)| on a dense grid
(``pilot.loop.SENSITIVITY_OMEGA_RAD_S``) of at most the pilot's
``sensitivity_peak_bound`` (default 10). The paper (text after Eq. 6) asks for
such "additional constraints" so that the optimum stays in the pilot's normal
operation area: J sees the loop only at the multisine lines, and without the
bound the optimiser can place a nearly unstable resonance between two lines
(it did so in the re-adapted pitch-maneuver simulator loops, |S| ≈ 1000 at
7.55 rad/s). J comes from the multisine spectrum (``pilot.loop``), so one
evaluation costs microseconds: a coarse vectorised grid picks the start points
(the cheapest admissible ones), then bounded Nelder–Mead
(``scipy.optimize.minimize``) refines the best ones; inadmissible points
(unstable, or peak above the bound) cost a constant wall, so the result is
always admissible.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from cuebench.pilot.aircraft import Aircraft, require_axis, require_task
from cuebench.pilot.loop import (
    NYQUIST_OMEGA_RAD_S,
    SENSITIVITY_OMEGA_RAD_S,
    LoopMetrics,
    LoopResponse,
    MotionCueing,
    evaluate_loop,
    loop_variances,
    nyquist_stable,
    sensitivity_peak,
)
from cuebench.pilot.pilot_model import WEIGHT_BOUND, PilotModel, PilotParameterError, PilotWeights
from scipy import optimize

__all__ = ["FEEDBACK_CONDITIONS", "Adaptation", "adapt_weights"]

#: Real-flight feedback conditions: visual only, visual and motion.
FEEDBACK_CONDITIONS = ("visual", "visual-motion")
_GRID = np.array([0.0, 0.05, 0.15, 0.3, 0.5, 0.8, 1.2, 1.8, 2.7, 4.0, 6.0, 9.0])
_STARTS = 2
_CHUNK = 64
_INADMISSIBLE_COST = 1e6


@dataclass(frozen=True)
class Adaptation:
    """Adapted weights and the metrics of the loop they give."""

    axis: str
    task: str
    feedback: str
    weights: PilotWeights
    metrics: LoopMetrics

    def to_dict(self) -> dict[str, object]:
        """Row mapping: axis, task, feedback, the metrics keys and weights."""
        return {"axis": self.axis, "task": self.task, "feedback": self.feedback,
                **self.metrics.to_dict(), "weights": self.weights.to_dict()}


def require_feedback(feedback: str) -> str:
    """Return ``feedback`` if it is a real-flight condition, else raise naming it."""
    if feedback not in FEEDBACK_CONDITIONS:
        raise PilotParameterError(
            f"feedback must be one of {', '.join(FEEDBACK_CONDITIONS)} (got {feedback!r})"
        )
    return feedback


def adapt_weights(
    aircraft: Aircraft,
    axis: str,
    task: str,
    feedback: str,
    *,
    pilot: PilotModel | None = None,
    cueing: MotionCueing | None = None,
) -> Adaptation:
    """Weights minimising J for ``axis`` × ``task`` × ``feedback``.

    Subject to 0 ≤ W_i ≤ ``WEIGHT_BOUND``, a stable closed loop and
    ``metrics.sensitivity_peak`` ≤ ``pilot.sensitivity_peak_bound``.

    Parameters
    ----------
    feedback : {'visual', 'visual-motion'}
        'visual' fixes W_SCC = 0 (unless ``cueing`` is given: then all three
        weights are free, for the simulator rows).
    cueing : MotionCueing, optional
        Simulator cueing; None is real flight.
    pilot : PilotModel, optional
        Defaults to ``aircraft.pilot``; its ``sensitivity_peak_bound`` is the
        robustness bound.

    The result is memoised for hashable arguments (a design adapts the real-flight
    pilot and the CW2 simulator pilot again in every stage that reports them).
    """
    try:
        hash((aircraft, pilot, cueing))
    except TypeError:  # e.g. a measured cueing holding arrays: adapted each time
        return _adapt(aircraft, axis, task, feedback, pilot, cueing)
    return _memoised_adapt(aircraft, axis, task, feedback, pilot, cueing)


def _adapt(aircraft: Aircraft, axis: str, task: str, feedback: str, pilot: PilotModel | None,
           cueing: MotionCueing | None) -> Adaptation:
    """:func:`adapt_weights`."""
    require_axis(axis)
    require_task(task)
    require_feedback(feedback)
    free = np.array([True, True, feedback == "visual-motion" or cueing is not None])
    settings = aircraft.task_settings(axis, task)
    signal = LoopResponse(aircraft, axis, pilot, cueing, settings.signal.omega_rad_s)
    nyquist = LoopResponse(aircraft, axis, pilot, cueing, NYQUIST_OMEGA_RAD_S)
    dense = LoopResponse(aircraft, axis, pilot, cueing, SENSITIVITY_OMEGA_RAD_S)
    peak_bound = (aircraft.pilot if pilot is None else pilot).sensitivity_peak_bound
    unstable_poles = aircraft.unstable_pole_count(axis)
    amplitudes = settings.signal.amplitudes_rad

    def cost(weights: np.ndarray) -> np.ndarray:
        var_e, var_u, var_du = loop_variances(signal, weights, task, amplitudes)
        return var_e + settings.Q * var_u + settings.R * var_du

    def full(x: np.ndarray) -> np.ndarray:
        weights = np.zeros((*x.shape[:-1], 3))
        weights[..., free] = x
        return weights

    def admissible(weights: np.ndarray) -> np.ndarray:
        return (nyquist_stable(nyquist, weights, unstable_poles)
                & (sensitivity_peak(dense, weights, task) <= peak_bound))

    def objective(x: np.ndarray) -> float:
        weights = full(np.clip(x, 0.0, WEIGHT_BOUND))
        if not admissible(weights):
            return _INADMISSIBLE_COST
        return float(cost(weights))

    grid = np.stack(np.meshgrid(*[_GRID] * int(free.sum()), indexing="ij"), -1)
    grid = grid.reshape(-1, int(free.sum()))
    ranked = grid[np.argsort(cost(full(grid)))]
    starts = []
    for chunk in range(0, len(ranked), _CHUNK):
        candidates = ranked[chunk:chunk + _CHUNK]
        starts.extend(candidates[admissible(full(candidates))])
        if len(starts) >= _STARTS:
            starts = starts[:_STARTS]
            break
    if not starts:
        raise PilotParameterError(
            f"no stabilising weights with sensitivity peak <= {peak_bound:g} found for "
            f"{axis}/{task}/{feedback} in [0, {WEIGHT_BOUND}]"
        )
    best = None
    bounds = [(0.0, WEIGHT_BOUND)] * int(free.sum())
    for start in starts:
        result = optimize.minimize(
            objective, start, method="Nelder-Mead", bounds=bounds,
            options={"xatol": 1e-3, "fatol": 1e-12, "maxiter": 1000},
        )
        if best is None or result.fun < best.fun:
            best = result
    weights = PilotWeights(*full(np.clip(best.x, 0.0, WEIGHT_BOUND)))
    metrics = evaluate_loop(aircraft, axis, task, weights, pilot=pilot, cueing=cueing)
    return Adaptation(axis, task, feedback, weights, metrics)


_memoised_adapt = functools.lru_cache(maxsize=256)(_adapt)
