"""Co-design of the washout and the hexapod: paper Fig. 1's loop, closed on a real base.

One pass (:func:`codesign_pass`, Advani, Hosman et al., Fig. 1: washout → envelope →
geometry):

1. tune the whole washout on the current base
   (:func:`washout.workspace_tuning.tune_workspace_washout`: the paper's J of the
   rotational loops plus the perception error, every flight's trajectory from the
   full nonlinear washout feasible on the base with the real IK, within the *room*
   the pass gives it, see below);
2. the flights through that washout at scale 1.0 (never scaled afterwards) and their
   envelope (:func:`washout.envelope.fit_envelope`, Table 2);
3. the attachment points optimised to that envelope, stroke fixed
   (:func:`models.optimisation.optimise_geometry`, which maximises k), warm-started
   from the current base, under its dynamic constraints: the lowest natural frequency
   and the conditioning over the envelope, and, when a ``cue_fidelity`` is given, the
   predicted cue correlation of the trajectories on each candidate's modelled
   response (:class:`models.cue_prediction.CuePredictor`: a base with flatter legs
   holds more of the envelope but may be too soft to follow the washout). Of its
   :data:`GEOMETRY_CANDIDATES` distinct best bases, the best one that holds more of the
   envelope than the current base and on which the injected ``cue_fidelity`` holds
   too (e.g. the prediction from the bench's measured response: a check of the
   model's), else the current base.

The loop (:func:`co_design`) repeats passes, each from the previous pass's washout on
its optimised base, and ends only when the final envelope fills the base:

* **filled**: 1 ≤ k ≤ 1 + ``k_slack`` (:data:`DEFAULT_K_SLACK`, 0.15): the base holds
  the washout's envelope and is not much larger than it. This band is on k in the base's
  *usable* workspace (:func:`models.trajectory_feasibility.usable_objective`: the stroke
  less the reserve its trajectories keep at each end, 10 % or the base's
  ``min_stroke_reserve_m`` where that is more), the room the washout may
  use; the geometry step maximises the paper's k on the whole stroke, which is reported
  too (with a 10 % reserve, a base whose trajectories use all of their room has a
  paper's k of about 1.25–1.3);
* while k > 1 + slack, the base has room the washout does not use: the washout is
  re-tuned with the room it has (the optimised base). If that re-tune lowers the cost
  by less than ``tolerance`` (1 %), more room does not buy better cues: the loop ends
  on the **smaller stroke** of the trade-off (its design at the next smaller stroke,
  :mod:`models.codesign.stroke_tradeoff`) instead;
* while k < 1, the optimised base cannot hold the envelope: the next tune gets less
  room, its usable stroke scaled by k (the stroke margin kept free at each end grows:
  :func:`room_margin`), so that its envelope shrinks towards what the base holds;
* after ``max_iterations`` passes without either, it ends on the last pass
  (**iterations**), whose k is reported as it is (the design's verdict checks it).

Whatever ended it, a final base still larger than its envelope (k > 1 + slack) gets the
**fitted stroke** (:func:`fit_stroke`): its joints, or the start base's where they need
less, on shorter actuators, the stroke solved for k in the band, if that base passes
every constraint the passes' bases pass.
More stroke than the washout uses is a base that costs more, moves more mass and
shifts the bench's limits away from the cues it gives.

The room of a pass is the share of the base's usable stroke its tune may use
(:func:`next_room`): 1 at first, then min(1, room·k) after each pass whose k is outside
the band, so a shortfall takes room away and a surplus gives it back up to the whole
base; once one pass's room gave k < 1 and another's k > 1 + slack, the next room is the
geometric mean of the nearest two such rooms (a bisection: the envelope does not shrink
in proportion to the room, and room·k alone overshoots, e.g. 0.77 → k = 3.2 in the
quick design).

Why k needs its own condition: the tune's constraint is trajectory feasibility (IK
on the samples), which does not imply k ≥ 1, as the min-volume ellipsoid around the
samples contains poses the trajectories never reach. The final pair (washout of the
last pass, base optimised to its envelope) has exactly the k reported, never relaxed.
The final washout's feasibility on the final base is reported too (``final_margin``),
as the tune saw the previous base.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from cuebench.models.base_dynamics import REQUIRED_CORRELATION, EnvelopeDynamics, envelope_dynamics
from cuebench.models.cue_prediction import CuePredictor
from cuebench.models.geometry import GeometryError, HexapodGeometry
from cuebench.models.optimisation import (
    DynamicConstraints,
    SearchBox,
    assess_geometry,
    optimise_geometry,
    scaled_stroke,
    search_box_around,
)
from cuebench.models.trajectory_feasibility import (
    DEFAULT_STROKE_MARGIN_FRACTION,
    ActuatorPeaks,
    CueFidelity,
    actuator_peaks,
    feasibility_margin,
    usable_objective,
)
from cuebench.models.workspace import workspace_objective
from cuebench.pilot.flight_file import FlightRecord
from cuebench.pilot.progress import Progress
from cuebench.pilot.validation import InputError, require_range
from cuebench.washout.envelope import MotionEnvelope, fit_envelope, trajectories_from_records
from cuebench.washout.simulator_trajectory import SimulatorTrajectory
from cuebench.washout.washout_parameters import WashoutParameters
from cuebench.washout.workspace_tuning import (
    PERCEPTION_WEIGHT,
    WorkspaceObjective,
    WorkspaceTuning,
    flight_perception,
    tune_workspace_washout,
)
from scipy.optimize import brentq

__all__ = ["CODESIGN_TOLERANCE", "DEFAULT_K_SLACK", "ENDINGS", "GEOMETRY_CANDIDATES",
           "CoDesign", "CoDesignIteration", "PassSettings", "co_design", "codesign_ending",
           "codesign_pass", "fit_stroke", "next_room", "room_margin"]

#: Relative cost change below which more room has not improved the washout.
CODESIGN_TOLERANCE = 0.01
#: How much larger than the envelope a base may be when the loop ends: k ≤ 1 + slack.
DEFAULT_K_SLACK = 0.15
#: Why the loop ended (:attr:`CoDesign.ended`), module docstring; ``"no gain"``: more
#: room did not lower the cost and the trade-off has no smaller stroke to end on;
#: ``"fitted stroke"``: after any other ending, the stroke was fitted (:func:`fit_stroke`).
ENDINGS = ("filled", "fitted stroke", "smaller stroke", "no gain", "iterations")
#: Distinct optimised bases the geometry step considers, best k first.
GEOMETRY_CANDIDATES = 3


def room_margin(stroke_margin_fraction: float, room: float) -> float:
    """The stroke margin at each end that leaves ``room`` of the usable stroke.

    The usable half stroke is (1 − 2m)·s/2 with margin m; a room r scales it:
    1 − 2m' = r(1 − 2m).

    Examples
    --------
    >>> room_margin(0.1, 1.0), round(room_margin(0.1, 0.5), 6)
    (0.1, 0.3)
    """
    require_range("room", room, 0.0, 1.0, open_low=True)
    if room == 1.0:
        return stroke_margin_fraction  # exactly: the whole room is the tune's own margin
    return 0.5 - room * (0.5 - stroke_margin_fraction)


@dataclass(frozen=True)
class PassSettings:
    """The budgets and settings of one pass (:func:`codesign_pass`), the same in the
    stroke trade-off and the co-design so that a pass computed in one is the other's.

    Attributes
    ----------
    budget : str
        Budget of the tune (:data:`washout.workspace_tuning.BUDGETS`).
    optimiser_iterations, population, seed : int
        Differential evolution of the geometry step.
    perception_weight : float
        w_p of the tune.
    stroke_margin_fraction : float
        Stroke kept free at each end with the whole room.
    constraints : DynamicConstraints
        The geometry search's dynamic constraints.
    box : SearchBox, optional
        The geometry search's box (:mod:`models.search_box`), around the loop's start
        layout; by default around the loop's start base.
    """

    budget: str = "full"
    optimiser_iterations: int = 25
    population: int = 8
    seed: int = 0
    perception_weight: float = PERCEPTION_WEIGHT
    stroke_margin_fraction: float = DEFAULT_STROKE_MARGIN_FRACTION
    constraints: DynamicConstraints = field(default_factory=DynamicConstraints)
    box: SearchBox | None = None


@dataclass(frozen=True)
class CoDesignIteration:
    """One pass: the washout tuned on ``tuned_on``, and the base optimised after.

    Attributes
    ----------
    tuning : WorkspaceTuning
        The washout tuned on the base the pass started from.
    tuned_on : HexapodGeometry
        That base.
    envelope : MotionEnvelope
        The envelope of its trajectories.
    trajectories : list of SimulatorTrajectory
        The flights through the tuned washout, scale 1.0.
    geometry : HexapodGeometry
        The base optimised to that envelope (or ``tuned_on`` if none did better).
    k_before, k : float
        Workspace objective of the starting and the optimised base on the envelope.
    margin_after : float
        Worst feasibility margin of the trajectories on the optimised base (≥ 0 feasible).
    room : float
        Share of the usable stroke the tune was given (module docstring).
    dynamics : EnvelopeDynamics
        The optimised base's lowest natural frequency and conditioning over the envelope.
    margins : dict
        The optimised base's constraint margins in the search (empty when no optimised
        base was taken), and ``binding``, the one that binds (None: the workspace).
    peaks : ActuatorPeaks
        Peak rigid-body actuator force and power of the trajectories on the optimised base.
    cpu_s : float
    rejected_geometries : int
        Optimised bases the search's prediction admitted but the injected
        ``cue_fidelity`` (the bench's measurement) then refused.
    fitted_stroke : bool
        Not a pass but :func:`fit_stroke`: the previous pass's washout and envelope on
        its base with a shorter stroke.
    k_usable : float
        k of the envelope in the optimised base's usable workspace, its stroke less the
        reserve at each end (:func:`models.trajectory_feasibility.usable_objective`): the
        loop's band is on it.
    """

    tuning: WorkspaceTuning
    tuned_on: HexapodGeometry
    envelope: MotionEnvelope
    trajectories: list[SimulatorTrajectory]
    geometry: HexapodGeometry
    k_before: float
    k: float
    margin_after: float
    room: float
    dynamics: EnvelopeDynamics
    margins: dict[str, float]
    binding: str | None
    peaks: ActuatorPeaks
    cpu_s: float
    rejected_geometries: int = 0
    fitted_stroke: bool = False
    k_usable: float = math.nan

    def to_dict(self) -> dict[str, object]:
        """Cost, J̄, perception error, k, feasibility margins, dynamics (JSON-ready)."""
        t = self.tuning
        return {"cost": t.cost, "cost_j": t.cost_j, "perception_error": t.perception,
                "cells": t.to_dict()["cells"], "margin_tuned_base": t.margin,
                "feasible_tuned_base": t.feasible, "k_before": self.k_before, "k": self.k,
                "margin_optimised_base": self.margin_after, "evaluations": t.evaluations,
                "rejected_geometries": self.rejected_geometries, "room": self.room,
                "natural_frequency_hz": self.dynamics.lowest_hz,
                "natural_frequency_neutral_hz": self.dynamics.neutral_hz,
                "max_condition": self.dynamics.max_condition,
                "constraint_margins": self.margins, "binding": self.binding,
                "peak_force_n": self.peaks.force_n, "peak_power_w": self.peaks.power_w,
                "cpu_s": self.cpu_s, "stroke_m": self.geometry.stroke_m,
                "fitted_stroke": self.fitted_stroke, "k_usable": self.k_usable}


@dataclass(frozen=True)
class CoDesign:
    """Result of :func:`co_design`: the final washout and base, and every pass.

    ``ended`` is one of :data:`ENDINGS`; ``layout_stroke_m`` the stroke of the base the
    final washout was tuned on (the trade-off's smaller one when the loop ended there);
    the final base's own stroke is shorter when it was fitted (:func:`fit_stroke`).
    """

    params: WashoutParameters
    geometry: HexapodGeometry
    envelope: MotionEnvelope
    trajectories: list[SimulatorTrajectory]
    iterations: list[CoDesignIteration]
    ended: str
    k: float
    k_slack: float
    final_margin: float
    layout_stroke_m: float
    k_usable: float

    @property
    def converged(self) -> bool:
        """Whether the envelope fills the final base (ended ``filled`` or ``fitted stroke``)."""
        return self.ended in ("filled", "fitted stroke")

    def to_dict(self) -> dict[str, object]:
        """JSON-ready summary (``iterations``, ``ended``, ``k``, ``final_margin``, …)."""
        return {"iterations": [i.to_dict() for i in self.iterations],
                "converged": self.converged, "ended": self.ended, "k": self.k,
                "k_usable": self.k_usable,
                "k_slack": self.k_slack, "final_margin": self.final_margin,
                "stroke_m": self.geometry.stroke_m,
                "layout_stroke_m": self.layout_stroke_m,
                "washout": self.params.name,
                "final_tuning": self.iterations[-1].tuning.to_dict()}


def _bench_fidelities(cue_fidelity: CueFidelity | None):
    """Geometry → ``cue_fidelity``'s margin on it (or None), built once per geometry (a
    build measures the base's response on the bench)."""
    built: dict[HexapodGeometry, object] = {}

    def of(geometry: HexapodGeometry):
        if cue_fidelity is None:
            return None
        if geometry not in built:
            built[geometry] = cue_fidelity(geometry)
        return built[geometry]

    return of


def codesign_pass(aircraft, params: WashoutParameters, flights: Sequence[FlightRecord],
                  base: HexapodGeometry, settings: PassSettings, *, room: float = 1.0,
                  cue_fidelity: CueFidelity | None = None,
                  start_base: HexapodGeometry | None = None, fidelity_of=None) -> CoDesignIteration:
    """One pass of Fig. 1's loop from ``params`` on ``base`` (module docstring).

    ``start_base``: the loop's start base, which the geometry step ranks with its search
    (a pass from an optimised base would not visit it again, and the new envelope may
    suit it better). ``fidelity_of`` (internal) shares the bench measurements of one
    loop's bases.
    """
    cpu = time.process_time()
    fidelity_of = fidelity_of or _bench_fidelities(cue_fidelity)
    feasibility = feasibility_margin(base, room_margin(settings.stroke_margin_fraction, room))
    objective = WorkspaceObjective(aircraft, flights, feasibility,
                                   flight_perception(flights, base.pilot_head_m),
                                   settings.perception_weight, fidelity_of(base))
    tuning = tune_workspace_washout(aircraft, params, flights, feasibility,
                                    budget=settings.budget, objective=objective)
    trajectories = trajectories_from_records(flights, tuning.params)
    envelope = fit_envelope(trajectories)
    k_before = workspace_objective(base, envelope).objective
    predictor = None if cue_fidelity is None else CuePredictor(
        trajectories, base.pilot_head_m, REQUIRED_CORRELATION)
    candidates = optimise_geometry(base, envelope, stroke_m=base.stroke_m,
                                   max_iterations=settings.optimiser_iterations,
                                   population_size=settings.population, seed=settings.seed,
                                   designs=GEOMETRY_CANDIDATES,
                                   constraints=settings.constraints,
                                   cue_fidelity=predictor,
                                   box=settings.box or search_box_around(start_base or base),
                                   also=() if start_base is None or start_base == base
                                   else (start_base,)).designs
    chosen, rejected = None, 0
    for candidate in candidates:  # best k first
        if candidate.objective.objective <= k_before:
            break  # keep the current base: the optimiser's seed need not survive
        fidelity = fidelity_of(candidate.geometry)
        if fidelity is None or fidelity(trajectories) >= 0.0:
            chosen = candidate
            break
        rejected += 1
    geometry = base if chosen is None else chosen.geometry
    k = k_before if chosen is None else chosen.objective.objective
    margin_after = feasibility_margin(geometry, settings.stroke_margin_fraction)(trajectories)
    fidelity = fidelity_of(geometry)
    if fidelity is not None:
        margin_after = min(margin_after, fidelity(trajectories))
    dynamics = chosen.dynamics if chosen is not None else envelope_dynamics(
        geometry, envelope, min(k, 1.0))
    return CoDesignIteration(
        tuning, base, envelope, trajectories, geometry, k_before, k, margin_after, room,
        dynamics, {} if chosen is None else dict(chosen.margins),
        None if chosen is None else chosen.binding, actuator_peaks(geometry, trajectories),
        time.process_time() - cpu, rejected,
        k_usable=usable_objective(geometry, envelope, settings.stroke_margin_fraction))


def _fitted_strokes(joints: HexapodGeometry, envelope: MotionEnvelope, fraction: float,
                    targets: Sequence[float]) -> list[tuple[float, float]]:
    """(stroke, usable k) of ``joints`` on actuators whose stroke gives each of the usable
    ``targets`` k (Brent's method on k of the stroke at full resolution), shortest first."""
    @functools.cache
    def k_of(stroke_m: float) -> float:
        try:
            return usable_objective(joints.with_stroke(stroke_m), envelope, fraction)
        except GeometryError:  # the neutral pose is out of reach, or no stroke is left
            return 0.0

    high = joints.stroke_m
    if not k_of(high) > max(targets):
        return []
    low = high
    while k_of(low) >= 1.0 and low > 1e-3:
        low *= 0.5
    strokes = [low if k_of(low) >= target else
               brentq(lambda s, k=target: k_of(s) - k, low, high, xtol=1e-5)
               for target in targets]
    return [(stroke, k_of(stroke)) for stroke in sorted(strokes)]


def fit_stroke(last: CoDesignIteration, settings: PassSettings, *,
               k_slack: float = DEFAULT_K_SLACK, cue_fidelity: CueFidelity | None = None,
               fidelity_of=None, also: Sequence[HexapodGeometry] = ()
               ) -> CoDesignIteration | None:
    """The last pass's base on the shortest actuators whose stroke its envelope fills.

    When more room no longer buys better cues and the usable k (the envelope in the
    stroke less its reserve, :func:`models.trajectory_feasibility.usable_objective`) is
    above 1 + ``k_slack``, the base is oversized for its washout. Its joints and neutral
    pose are kept (:meth:`HexapodGeometry.with_stroke`), or those of a base in ``also``
    (e.g. the loop's start base: the geometry step ranked the joints at the longer
    stroke) where they need less stroke, and the stroke is solved for a usable k =
    1 + ``k_slack``/2, the middle of the band, or its top (:func:`_fitted_strokes`). The
    shortest of these that passes what the pass's bases pass is taken: every
    constraint of the geometry search (:func:`models.optimisation.assess_geometry`,
    with the predicted cue correlation), the bench's cue fidelity, and the trajectories'
    feasibility with the stroke margin. The washout is the pass's own: on a smaller
    stroke it still runs each flight at scale 1.0.

    The reserve at each end is a share of the stroke (``settings.stroke_margin_fraction``)
    or the base's ``min_stroke_reserve_m`` (inside a design, the safety system's own
    margins) where that is more: on a short stroke the absolute reserve binds.

    Returns None (the pass stands, and its k is reported as it is) when k is not above
    the band or no fitted stroke passes.
    """
    if not last.k_usable > 1.0 + k_slack:
        return None
    cpu = time.process_time()
    envelope, fraction = last.envelope, settings.stroke_margin_fraction
    fidelity_of = fidelity_of or _bench_fidelities(cue_fidelity)
    targets = (1.0 + 0.5 * k_slack, 1.0 + 0.99 * k_slack)
    options = sorted(
        ((stroke, k_usable, n, joints) for n, joints in enumerate((last.geometry, *also))
         for stroke, k_usable in _fitted_strokes(joints, envelope, fraction, targets)),
        key=lambda option: option[:3])
    predictor = None if cue_fidelity is None else CuePredictor(
        last.trajectories, last.geometry.pilot_head_m, REQUIRED_CORRELATION)
    for stroke, k_usable, _, joints in options:
        fitted = joints.with_stroke(stroke)
        design = assess_geometry(fitted, envelope, settings.constraints, predictor)
        if not 1.0 <= k_usable <= 1.0 + k_slack or min(design.margins.values()) < 0.0:
            continue
        margin = feasibility_margin(fitted, fraction)(last.trajectories)
        fidelity = fidelity_of(fitted)
        if fidelity is not None:
            margin = min(margin, fidelity(last.trajectories))
        if margin >= 0.0:
            return replace(
                last, geometry=fitted, k_before=last.k,
                k=design.objective.objective, margin_after=margin, dynamics=design.dynamics,
                margins=dict(design.margins), binding=design.binding,
                peaks=actuator_peaks(fitted, last.trajectories),
                cpu_s=time.process_time() - cpu, rejected_geometries=0, fitted_stroke=True,
                k_usable=k_usable)
    return None


def next_room(iterations: Sequence[CoDesignIteration], k_slack: float = DEFAULT_K_SLACK
              ) -> float:
    """The room of the pass after ``iterations`` (module docstring).

    Examples
    --------
    >>> from types import SimpleNamespace as Pass
    >>> next_room([Pass(room=1.0, k_usable=0.8)])
    0.8
    >>> passes = [Pass(room=1.0, k_usable=0.8), Pass(room=0.8, k_usable=3.2)]
    >>> round(next_room(passes), 6)  # bisect 0.8 … 1
    0.894427
    >>> next_room([Pass(room=1.0, k_usable=2.0)])  # the whole base already
    1.0
    """
    last = iterations[-1]
    too_much = [p.room for p in iterations if p.k_usable < 1.0]  # NaN: neither
    too_little = [p.room for p in iterations if p.k_usable > 1.0 + k_slack]
    if too_much and too_little and min(too_much) > max(too_little):
        return math.sqrt(min(too_much) * max(too_little))
    if not last.k_usable > 0.0 or not math.isfinite(last.k_usable):
        return last.room
    return min(1.0, last.room * last.k_usable)


def codesign_ending(iterations: Sequence[CoDesignIteration], k_slack: float = DEFAULT_K_SLACK,
                    tolerance: float = CODESIGN_TOLERANCE) -> str | None:
    """Why the loop ends after the last of ``iterations``, or None to go on.

    ``"filled"`` when 1 ≤ k ≤ 1 + ``k_slack``; ``"smaller stroke"`` when the last pass
    was given more room (the one before ended with k > 1 + slack) and lowered the
    cost by less than ``tolerance`` while k is still above the band. Reaching
    ``max_iterations`` is the caller's (``"iterations"``).

    Examples
    --------
    >>> from types import SimpleNamespace as Pass
    >>> done = lambda k, cost: Pass(k_usable=k, tuning=Pass(cost=cost))
    >>> codesign_ending([done(1.1, 2.0)])
    'filled'
    >>> codesign_ending([done(2.3, 2.0), done(2.2, 1.995)])
    'smaller stroke'
    >>> codesign_ending([done(2.3, 2.0), done(1.6, 1.8)]) is None  # the room helped
    True
    """
    last = iterations[-1]
    if 1.0 <= last.k_usable <= 1.0 + k_slack:
        return "filled"
    if len(iterations) >= 2 and last.k_usable > 1.0 + k_slack \
            and iterations[-2].k_usable > 1.0 + k_slack:
        previous, current = iterations[-2].tuning.cost, last.tuning.cost
        if not current < previous * (1.0 - tolerance):  # NaN: no gain either
            return "smaller stroke"
    return None


def co_design(
    aircraft,
    params: WashoutParameters,
    flights: Sequence[FlightRecord],
    base: HexapodGeometry,
    *,
    stroke_m: float | None = None,
    max_iterations: int = 3,
    tolerance: float = CODESIGN_TOLERANCE,
    k_slack: float = DEFAULT_K_SLACK,
    settings: PassSettings | None = None,
    cue_fidelity: CueFidelity | None = None,
    first_pass: CoDesignIteration | None = None,
    smaller: CoDesignIteration | None = None,
    progress: bool = False,
) -> CoDesign:
    """Run Fig. 1's loop from ``params`` on ``base`` (module docstring).

    Parameters
    ----------
    aircraft : pilot.Aircraft
    params : WashoutParameters
        Start washout (e.g. the pilot-tuned set); each pass starts from the previous one.
    flights : sequence of FlightRecord
    base : HexapodGeometry
        Start base (a layout of :mod:`models.optimisation`); ``stroke_m`` rescales it.
    stroke_m : float, optional
        Stroke kept fixed [m]; None keeps the base's.
    max_iterations : int
        At most this many passes.
    tolerance : float
        Relative cost gain that more room must bring (:func:`codesign_ending`).
    k_slack : float
        The loop ends when 1 ≤ k ≤ 1 + ``k_slack``.
    settings : PassSettings, optional
        Budgets of each pass.
    cue_fidelity : callable, optional
        Geometry → a margin on the base's dynamics (the predicted cue correlation from
        the bench's measured response), a constraint of each tune beside the kinematic
        feasibility and a check of each optimised base.
    first_pass : CoDesignIteration, optional
        The first pass, computed already with the same inputs (the stroke trade-off's
        at this stroke): used as it is.
    smaller : CoDesignIteration, optional
        The stroke trade-off's pass at the next smaller stroke, where the loop ends when
        more room does not lower the cost.

    Returns
    -------
    CoDesign

    Examples
    --------
    >>> result = co_design(aircraft, params, flights, load_geometry())  # doctest: +SKIP
    >>> result.ended, result.k  # doctest: +SKIP
    """
    if max_iterations < 1:
        raise InputError(f"codesign max_iterations must be >= 1 (got {max_iterations})")
    require_range("k_slack", k_slack, 0.0, 10.0, error=InputError)
    settings = settings or PassSettings()
    geometry = base if stroke_m is None else scaled_stroke(base, stroke_m)
    fidelity_of = _bench_fidelities(cue_fidelity)
    bar = Progress("co-design", max_iterations, enabled=progress)
    iterations = [first_pass if first_pass is not None else codesign_pass(
        aircraft, params, flights, geometry, settings, cue_fidelity=cue_fidelity,
        fidelity_of=fidelity_of)]
    bar.advance(f"cost {iterations[0].tuning.cost:.4g}, k {iterations[0].k:.3f}")
    ended = codesign_ending(iterations, k_slack, tolerance)
    while ended is None and len(iterations) < max_iterations:
        last = iterations[-1]
        start = last.tuning.params if last.tuning.feasible else params
        room = next_room(iterations, k_slack)
        iterations.append(codesign_pass(aircraft, start, flights, last.geometry, settings,
                                        room=room, cue_fidelity=cue_fidelity,
                                        start_base=geometry,
                                        fidelity_of=fidelity_of))
        bar.advance(f"cost {iterations[-1].tuning.cost:.4g}, k {iterations[-1].k:.3f}")
        ended = codesign_ending(iterations, k_slack, tolerance)
    final = iterations[-1]
    if ended is None:
        ended = "iterations"
    elif ended == "smaller stroke":
        if smaller is None:
            ended = "no gain"
        else:
            final = smaller
    fitted = fit_stroke(final, settings, k_slack=k_slack, cue_fidelity=cue_fidelity,
                        fidelity_of=fidelity_of,
                        also=() if final.geometry == geometry else (geometry,))
    if fitted is not None:
        iterations.append(fitted)
        final, ended = fitted, "fitted stroke"
    return CoDesign(params=final.tuning.params, geometry=final.geometry,
                    envelope=final.envelope, trajectories=final.trajectories,
                    iterations=iterations, ended=ended, k=final.k, k_slack=k_slack,
                    final_margin=final.margin_after, layout_stroke_m=final.tuned_on.stroke_m,
                    k_usable=final.k_usable)
