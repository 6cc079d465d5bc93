"""Optimisation of the hexapod attachment points to fit the envelope (paper: Fig. 13).

The design variables are those of the double-concentric, non-coplanar layout
(:func:`models.geometry.concentric_joints`, Fig. 8): fore and aft circle radii
of the lower and upper joint pairs, the spacing angle within each pair, the
height of the fore lower joints above the aft ones, the neutral height, and
where the neutral pose sits in the stroke (the actuator cut length follows:
L_min = mean neutral leg length − fraction · stroke). The stroke is fixed
(the paper keeps 20 cm), or with ``stroke_m=None`` it is a variable too and
the smallest stroke with k ≥ 1 is sought (designed to the requirement); then
all lengths of the layout scale with the stroke, and each returned design's
stroke is finally bisected to the smallest one with k ≥ 1 at full resolution.

The search's box is relative to the start layout (:class:`models.search_box.SearchBox`:
inside a design, the simulator class's start base), so that it is the same for a
Wright Flyer and a transport cab.

The optimiser is :func:`scipy.optimize.differential_evolution` (seeded,
bounded, started from the template's own layout). The energy is −k
(:func:`models.workspace.workspace_objective`). Leg length, joint angle,
interference and the conditioning limit of the geometry are part of the
workspace itself. The search's constraints (:data:`CONSTRAINTS`, handled by
the optimiser: a candidate that violates one is never preferred to one that
does not, Lampinen's rule, and gets no energy) are:

* ``natural_frequency``: the base's lowest natural frequency over the envelope
  (:func:`models.base_dynamics.envelope_dynamics`, at neutral and at the
  envelope's 72 axis and diagonal extremes, scaled to min(k, 1): the part of
  the envelope the base holds) ≥ ``min_natural_frequency_hz``.
  Geometries that hold the most envelope flatten the legs, and flatter legs
  lower the roll and yaw modes; without this constraint the search finds bases
  too soft to give the cues;
* ``condition``: the condition number of the length-scaled Jacobian over the
  same poses ≤ ``max_condition`` (a bound of its own beside the geometry's
  ``max_jacobian_condition``, which limits the workspace);
* ``force`` and ``velocity``: the rigid-body checks of
  :func:`envelope_load_check` (actuator forces and velocities within their
  ratings at the extreme poses of the envelope, scaled to min(k, 1), under
  gravity plus the envelope's peak accelerations, one DOF at a time);
* ``cue_fidelity`` (when given, inside the co-design): a margin of the
  candidate on the design's own terms, the predicted cue correlation of the
  washout's trajectories on the candidate's modelled response
  (:class:`models.cue_prediction.CuePredictor`). It costs the most, so it is
  evaluated on the candidates that meet the other constraints (elsewhere it
  counts as met: the candidate is infeasible either way).

Each returned design reports every margin and the one that binds (the
smallest). Because the problem has many local minima (paper), the few best
designs that differ by at least ``distinct_distance`` (in bound-normalised
variables) are reported.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from cuebench.models.base_dynamics import (
    EnvelopeDynamics,
    envelope_dynamics,
    required_natural_frequency_hz,
)
from cuebench.models.geometry import GeometryError, HexapodGeometry, concentric_joints
from cuebench.models.kinematics import jacobian, leg_forces
from cuebench.models.search_box import DESIGN_VARIABLES, REFERENCE_STROKE_M, SearchBox
from cuebench.models.workspace import ObjectiveResult, workspace_objective
from cuebench.pilot.progress import Progress
from cuebench.pilot.validation import InputError, require_integer, require_range
from cuebench.pilot.worker_pool import worker_map
from cuebench.washout.envelope import MotionEnvelope
from scipy.optimize import NonlinearConstraint, differential_evolution

__all__ = [
    "BINDING_MARGIN",
    "CONSTRAINTS",
    "DEFAULT_MIN_NATURAL_FREQUENCY_HZ",
    "DESIGN_VARIABLES",
    "Design",
    "DynamicConstraints",
    "GeometryMargin",
    "OptimisationError",
    "OptimisationResult",
    "SearchBox",
    "assess_geometry",
    "envelope_load_check",
    "layout_geometry",
    "layout_variables",
    "optimise_geometry",
    "scaled_stroke",
    "search_box_around",
]

_LENGTHS = np.array([name.endswith("_m") for name in DESIGN_VARIABLES])
STROKE_BOUNDS_M = (0.1, 3.0)
#: The lowest natural frequency the search asks of a base by default [Hz]
#: (:func:`models.base_dynamics.required_natural_frequency_hz` at its defaults: the
#: bench's band and the design's required cue correlation).
DEFAULT_MIN_NATURAL_FREQUENCY_HZ = required_natural_frequency_hz()


class OptimisationError(InputError):
    """Optimisation settings out of range (the message names the setting)."""


def layout_geometry(template: HexapodGeometry, variables: np.ndarray,
                    stroke_m: float) -> HexapodGeometry:
    """The template with the layout ``variables`` (DESIGN_VARIABLES order) and stroke.

    Raises :class:`GeometryError` if the layout is not a valid geometry.
    """
    v = np.asarray(variables, dtype=float).copy()
    v[_LENGTHS] *= stroke_m / REFERENCE_STROKE_M
    base, platform = concentric_joints(
        (v[0], v[1]), (v[2], v[3]), (v[4], v[5]), (v[6], v[7]), (v[8], 0.0)
    )
    offset = np.array([0.0, 0.0, -v[9]])
    lengths = np.linalg.norm(np.asarray(platform) + offset - np.asarray(base), axis=1)
    lmin = float(np.mean(lengths) - v[10] * stroke_m)
    if lmin <= 0.0:
        raise GeometryError(f"leg_min_length_m must be > 0 (got {lmin:g})")
    return template.replace(
        base_joints_m=base, platform_joints_m=platform, neutral_height_m=float(v[9]),
        leg_min_length_m=lmin, leg_max_length_m=lmin + stroke_m, symmetric_xz=True,
    )


def _metres(variables: np.ndarray, stroke_m: float) -> dict[str, float]:
    """Normalised layout ``variables`` by name, lengths in metres at ``stroke_m``."""
    scaled = np.asarray(variables) * np.where(_LENGTHS, stroke_m / REFERENCE_STROKE_M, 1.0)
    return dict(zip(DESIGN_VARIABLES, map(float, scaled), strict=True))


def search_box_around(geometry: HexapodGeometry) -> SearchBox:
    """The search's box around a concentric layout (:meth:`SearchBox.around`)."""
    return SearchBox.around(_metres(layout_variables(geometry), geometry.stroke_m),
                            geometry.stroke_m)


def scaled_stroke(geometry: HexapodGeometry, stroke_m: float) -> HexapodGeometry:
    """``geometry`` (a concentric layout) with every length scaled to ``stroke_m``: the
    layout's :func:`layout_variables` at the new stroke (angles and ratings unchanged)."""
    if not stroke_m > 0:
        raise InputError(f"stroke must be > 0 m (got {stroke_m})")
    return layout_geometry(geometry, layout_variables(geometry), float(stroke_m))


def layout_variables(geometry: HexapodGeometry) -> np.ndarray:
    """The DESIGN_VARIABLES of a concentric-layout geometry.

    Lengths are normalised to the 0.2 m reference stroke (metres for a 20 cm
    stroke), as :func:`layout_geometry` expects. Raises :class:`GeometryError`
    if the geometry is not such a layout with the aft lower joints at z = 0.
    """
    b, p = geometry.base_joints, geometry.platform_joints
    radius = np.hypot(b[:, 0], b[:, 1])
    top_radius = np.hypot(p[:, 0], p[:, 1])
    azimuth = np.arctan2(b[:, 1], b[:, 0])
    top_azimuth = np.arctan2(p[:, 1], p[:, 0])
    stroke = geometry.stroke_m
    metres = np.array([
        radius[0], radius[2], top_radius[0], top_radius[1],
        azimuth[1] - azimuth[0], (azimuth[3] - azimuth[2]) % (2 * math.pi),
        top_azimuth[0] - top_azimuth[5], top_azimuth[2] - top_azimuth[1],
        b[2, 2] - b[0, 2], geometry.neutral_height_m,
        (np.mean(geometry.neutral_leg_lengths_m) - geometry.leg_min_length_m) / stroke,
    ])
    normalised = metres * np.where(_LENGTHS, REFERENCE_STROKE_M / stroke, 1.0)
    try:
        rebuilt = layout_geometry(geometry, normalised, stroke)
    except GeometryError:
        rebuilt = None
    if rebuilt is None or not (
        np.allclose(rebuilt.base_joints, b, atol=1e-6)
        and np.allclose(rebuilt.platform_joints, p, atol=1e-6)
    ):
        raise GeometryError(
            "base_joints_m/platform_joints_m are not a concentric layout with the aft lower "
            "joints at z = 0 (models.geometry.concentric_joints); cannot optimise from it"
        )
    return normalised


def envelope_load_check(
    geometry: HexapodGeometry, envelope: MotionEnvelope, scale: float = 1.0
) -> tuple[float, float]:
    """Largest actuator force and velocity as fractions of their ratings.

    Evaluated at the centre and the 12 axis extremes c ± scale·a_i of the
    envelope, each at rest (gravity), with each DOF's peak acceleration
    (± max_acceleration, one DOF at a time, rigid body, zero rates) and each
    DOF's peak velocity (± max_velocity, one at a time, L̇ = J·q̇).

    Returns
    -------
    force_ratio, velocity_ratio : float
        max |f| / actuator_force_rating_n and max |L̇| / actuator_velocity_rating_m_s.
    """
    centre, axes = envelope.center_array, envelope.semi_axes_array
    steps = np.vstack([np.zeros(6), np.diag(axes), -np.diag(axes)]) * scale
    poses = centre + steps
    cases = np.vstack([np.zeros(6), np.diag(envelope.max_acceleration),
                       -np.diag(envelope.max_acceleration)])
    rep_poses = np.repeat(poses, len(cases), axis=0)
    rep_acc = np.tile(cases, (len(poses), 1))
    forces = leg_forces(geometry, rep_poses, pose_accelerations=rep_acc)
    rates = np.einsum("nij,j->nij", jacobian(geometry, poses), np.asarray(envelope.max_velocity))
    return (float(np.max(np.abs(forces))) / geometry.actuator_force_rating_n,
            float(np.max(np.abs(rates))) / geometry.actuator_velocity_rating_m_s)


@dataclass(frozen=True)
class Design:
    """One optimised design.

    Attributes
    ----------
    geometry : HexapodGeometry
    objective : ObjectiveResult
        Full-resolution objective evaluation.
    force_ratio, velocity_ratio : float
        From :func:`envelope_load_check` at scale min(k, 1).
    variables : dict
        The DESIGN_VARIABLES values (lengths in metres at this stroke).
    dynamics : EnvelopeDynamics
        Its lowest natural frequency (at neutral and over the envelope) and worst
        conditioning over the envelope.
    margins : dict
        Each constraint's margin (:data:`CONSTRAINTS`), ≥ 0 met: natural frequency
        f/f_min − 1, condition 1 − κ/κ_max, force and velocity 1 − ratio, and the
        cue fidelity's own margin (absent when not asked).
    """

    geometry: HexapodGeometry
    objective: ObjectiveResult
    force_ratio: float
    velocity_ratio: float
    variables: dict[str, float]
    dynamics: EnvelopeDynamics | None = None
    margins: dict[str, float] = field(default_factory=dict)

    @property
    def binding(self) -> str | None:
        """The constraint that binds: the one with the smallest margin, when that margin is
        within :data:`BINDING_MARGIN` of its limit; None when the workspace alone limits k
        (``objective.bound`` says which of its bounds)."""
        if not self.margins:
            return None
        name = min(self.margins, key=self.margins.__getitem__)
        return name if self.margins[name] <= BINDING_MARGIN else None

    def to_mapping(self) -> dict[str, object]:
        """JSON layout of the figures (the geometry itself is saved separately)."""
        return {
            **self.objective.to_mapping(),
            "stroke_m": self.geometry.stroke_m,
            "force_ratio": self.force_ratio,
            "velocity_ratio": self.velocity_ratio,
            "variables": self.variables,
            "dynamics": None if self.dynamics is None else self.dynamics.to_mapping(),
            "margins": self.margins,
            "binding": self.binding,
        }


@dataclass(frozen=True)
class OptimisationResult:
    """Best distinct designs (best first), the candidates evaluated and the wall time."""

    designs: tuple[Design, ...]
    evaluations: int
    time_s: float


def _smallest_stroke(template: HexapodGeometry, envelope: MotionEnvelope, variables: np.ndarray,
                     stroke: float, steps: int = 14) -> float:
    """Smallest stroke near ``stroke`` at which the layout reaches k ≥ 1 (full resolution).

    The layout scales with the stroke, so k grows with it; the bracket is
    widened by 5 % steps and then bisected. Returns the bracket's upper end.
    """
    def contains(value: float) -> bool:
        try:
            geometry = layout_geometry(template, variables, value)
        except GeometryError:
            return False
        return workspace_objective(geometry, envelope).objective >= 1.0

    low = high = stroke
    for _ in range(40):
        if contains(high) or high >= STROKE_BOUNDS_M[1]:
            break
        low, high = high, min(high * 1.05, STROKE_BOUNDS_M[1])
    if low == high:
        for _ in range(40):
            low = max(low / 1.05, STROKE_BOUNDS_M[0])
            if not contains(low) or low <= STROKE_BOUNDS_M[0]:
                break
            high = low
    for _ in range(steps):
        middle = 0.5 * (low + high)
        if contains(middle):
            high = middle
        else:
            low = middle
    return high


#: A constraint whose margin is at most this binds the design (:attr:`Design.binding`).
BINDING_MARGIN = 0.05
#: Margins of the search's constraints, in the order of :attr:`Design.margins`.
CONSTRAINTS = ("natural_frequency", "condition", "force", "velocity", "cue_fidelity")


@dataclass(frozen=True)
class DynamicConstraints:
    """The constraints of the search beyond the workspace (module docstring).

    Attributes
    ----------
    min_natural_frequency_hz : float
        Least allowed lowest natural frequency over the envelope [Hz]
        (:func:`models.base_dynamics.envelope_dynamics`). The default,
        :data:`DEFAULT_MIN_NATURAL_FREQUENCY_HZ`, comes from the bench's required
        bandwidth (:func:`models.base_dynamics.required_natural_frequency_hz`).
    max_condition : float or None
        Largest allowed condition number of the length-scaled Jacobian over the
        envelope; None: the template's ``max_jacobian_condition``.
    """

    min_natural_frequency_hz: float = DEFAULT_MIN_NATURAL_FREQUENCY_HZ
    max_condition: float | None = None

    def __post_init__(self) -> None:
        require_range("min_natural_frequency_hz", self.min_natural_frequency_hz, 0.0, 1e3,
                      error=OptimisationError)
        if self.max_condition is not None:
            require_range("max_condition", self.max_condition, 1.0, math.inf, open_low=True,
                          error=OptimisationError)

    def condition_limit(self, template: HexapodGeometry) -> float:
        """The condition-number limit for ``template``'s search."""
        return template.max_jacobian_condition if self.max_condition is None \
            else self.max_condition


#: A constraint of the geometry on the design's own terms (geometry → margin, ≥ 0 met):
#: inside the co-design, the predicted cue correlation of the washout on the candidate.
GeometryMargin = Callable[[HexapodGeometry], float]


@dataclass(frozen=True)
class _Evaluation:
    geometry: HexapodGeometry | None
    k: float
    margins: tuple[float, ...]
    dynamics: EnvelopeDynamics | None


class _Search:
    """Evaluations of design vectors, each done once: k, then every constraint's margin.

    The energy is −k (stroke fixed) or stroke + shortfall (auto); the margins are the
    constraints of :func:`scipy.optimize.differential_evolution` (all ≥ 0 feasible).
    """

    def __init__(self, template, envelope, stroke_m, directions, refine_iterations,
                 constraints: DynamicConstraints, cue_fidelity: GeometryMargin | None):
        self.template = template
        self.envelope = envelope
        self.stroke_m = stroke_m
        self.directions = directions
        self.refine_iterations = refine_iterations
        self.constraints = constraints
        self.cue_fidelity = cue_fidelity
        self.max_condition = constraints.condition_limit(template)
        self.history: list[tuple[np.ndarray, float]] = []
        self.evaluations = 0
        self._cache: dict[bytes, _Evaluation] = {}

    def split(self, x: np.ndarray) -> tuple[np.ndarray, float]:
        if self.stroke_m is None:
            return x[:-1], float(x[-1])
        return x, self.stroke_m

    def evaluate(self, x: np.ndarray) -> _Evaluation:
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._cache:
            if len(self._cache) > 4096:
                self._cache.clear()
            self.evaluations += 1
            variables, stroke = self.split(np.asarray(x, dtype=float))
            try:
                geometry = layout_geometry(self.template, variables, stroke)
            except GeometryError:
                self._cache[key] = _Evaluation(None, 0.0, (-1.0,) * len(CONSTRAINTS), None)
            else:
                k = workspace_objective(geometry, self.envelope, directions=self.directions,
                                        refine_iterations=self.refine_iterations,
                                        k_max=4.0).objective
                self._cache[key] = self.judge(geometry, k)
        return self._cache[key]

    def judge(self, geometry: HexapodGeometry, k: float) -> _Evaluation:
        """Every constraint's margin of ``geometry`` whose workspace objective is ``k``."""
        scale = min(k, 1.0)  # the part of the envelope that the base holds
        dynamics = envelope_dynamics(geometry, self.envelope, scale)
        force, velocity = envelope_load_check(geometry, self.envelope, scale)
        least = self.constraints.min_natural_frequency_hz
        margins = [dynamics.lowest_hz / least - 1.0 if least > 0.0 else math.inf,
                   1.0 - dynamics.max_condition / self.max_condition,
                   1.0 - force, 1.0 - velocity]
        if self.cue_fidelity is None:
            margins.append(math.inf)
        elif min(margins) >= 0.0:
            margins.append(self.cue_fidelity(geometry))
        else:  # the costliest margin is left out where another one fails already
            margins.append(0.0)
        return _Evaluation(geometry, k, tuple(float(m) for m in margins), dynamics)

    def margins(self, x: np.ndarray) -> np.ndarray:
        """The constraint margins of ``x`` (finite: infinity stands for "not asked")."""
        return np.minimum(np.array(self.evaluate(x).margins), 1e6)

    def __call__(self, x: np.ndarray) -> float:
        found = self.evaluate(x)
        if found.geometry is None:
            energy = 10.0
        elif self.stroke_m is None:
            energy = float(x[-1]) + 10.0 * max(1.0 - found.k, 0.0)
        else:
            energy = -found.k
        self.history.append((np.array(x), energy))
        return energy


def _distinct_best(points: np.ndarray, energies: np.ndarray, low: np.ndarray,
                   high: np.ndarray, designs: int, distinct_distance: float) -> list[np.ndarray]:
    """Up to ``designs`` best feasible points (energy < 10), each at least
    ``distinct_distance`` from the others in the unit-scaled variables."""
    chosen: list[np.ndarray] = []
    for index in np.argsort(energies, kind="stable"):
        if not energies[index] < 10.0 or len(chosen) == designs:
            break
        unit = (points[index] - low) / (high - low)
        if all(np.linalg.norm(unit - (c - low) / (high - low)) >= distinct_distance
               for c in chosen):
            chosen.append(points[index])
    return chosen


def _design(search: _Search, geometry: HexapodGeometry, variables: np.ndarray) -> Design:
    """``geometry`` (of layout ``variables``) judged at full resolution by ``search``."""
    objective = workspace_objective(geometry, search.envelope)
    judged = search.judge(geometry, objective.objective)
    force, velocity = 1.0 - judged.margins[2], 1.0 - judged.margins[3]
    margins = {name: margin for name, margin in zip(CONSTRAINTS, judged.margins, strict=True)
               if math.isfinite(margin)}
    return Design(geometry, objective, force, velocity,
                  _metres(variables, geometry.stroke_m), judged.dynamics, margins)


def assess_geometry(geometry: HexapodGeometry, envelope: MotionEnvelope,
                    constraints: DynamicConstraints | None = None,
                    cue_fidelity: GeometryMargin | None = None) -> Design:
    """One base judged as :func:`optimise_geometry` judges its designs: k on ``envelope``
    at full resolution and every constraint's margin (met where ≥ 0).

    Examples
    --------
    >>> design = assess_geometry(load_geometry(), envelope)  # doctest: +SKIP
    >>> design.objective.objective, design.margins["natural_frequency"]  # doctest: +SKIP
    """
    search = _Search(geometry, envelope, geometry.stroke_m, None, 0,
                     constraints or DynamicConstraints(), cue_fidelity)
    return _design(search, geometry, layout_variables(geometry))


def optimise_geometry(
    template: HexapodGeometry,
    envelope: MotionEnvelope,
    *,
    stroke_m: float | None = REFERENCE_STROKE_M,
    max_iterations: int = 60,
    population_size: int = 10,
    seed: int = 0,
    workers: int = 1,
    designs: int = 3,
    distinct_distance: float = 0.15,
    directions: int = 768,
    refine_iterations: int = 1,
    constraints: DynamicConstraints | None = None,
    cue_fidelity: GeometryMargin | None = None,
    also: Sequence[HexapodGeometry] = (),
    box: SearchBox | None = None,
    progress: bool = False,
) -> OptimisationResult:
    """Optimise the attachment points (and optionally the stroke) for the envelope.

    Parameters
    ----------
    template : HexapodGeometry
        Supplies the actuator, payload and limits; its layout seeds the search
        (it must be a concentric layout, see :func:`layout_variables`).
    envelope : MotionEnvelope
    stroke_m : float or None
        Fixed stroke [m]; None optimises the stroke for k ≥ 1 (``--stroke auto``).
    max_iterations, population_size, seed, workers
        Passed to :func:`scipy.optimize.differential_evolution` (``maxiter``,
        ``popsize``, ``seed``, ``workers``).
    designs : int
        Number of distinct best designs to return.
    distinct_distance : float
        Smallest distance between returned designs in variables scaled to [0, 1].
    directions, refine_iterations : int
        Ray count and refinement of the objective during the search; the
        returned designs are re-evaluated at full resolution.
    constraints : DynamicConstraints, optional
        The lowest natural frequency and the conditioning over the envelope
        (default: :class:`DynamicConstraints`'s).
    cue_fidelity : callable, optional
        Geometry → a margin (≥ 0 met) that the candidate must meet too: inside the
        co-design, the predicted cue correlation of the washout on it.
    also : sequence of HexapodGeometry
        Other concentric layouts judged like the searched points after the search and
        ranked with them (inside the co-design: its start base, which a pass warm-started
        from an optimised base would not visit again).
    box : SearchBox, optional
        The search's box (:mod:`models.search_box`): inside a design, around its
        simulator class's start layout; by default around ``template``'s layout.

    Returns
    -------
    OptimisationResult
        The distinct best designs that meet every constraint (none when no evaluated
        candidate did), each with its margins and the constraint that binds.

    Raises
    ------
    InputError
        A budget < 1 (``max_iterations``, ``population_size``, ``workers``, ``designs``)
        or a seed < 0.
    """
    for name, value, low in (("max_iterations", max_iterations, 1),
                             ("population_size", population_size, 1), ("seed", seed, 0),
                             ("workers", workers, 1), ("designs", designs, 1)):
        require_integer(name, value, low)
    start_time = time.perf_counter()
    start = layout_variables(template)
    bounds = (box or search_box_around(template)).bounds()
    if stroke_m is None:
        bounds.append(STROKE_BOUNDS_M)
        start = np.append(start, min(max(template.stroke_m, STROKE_BOUNDS_M[0]),
                                     STROKE_BOUNDS_M[1]))
    low, high = np.array(bounds).T
    start = np.clip(start, low, high)
    search = _Search(template, envelope, stroke_m, directions, refine_iterations,
                     constraints or DynamicConstraints(), cue_fidelity)
    meter = Progress("hexapod optimize", max_iterations, enabled=progress)

    def report(intermediate_result) -> None:
        meter.advance(f"best energy {intermediate_result.fun:.4f}")

    with worker_map(workers) as mapper:
        result = differential_evolution(
            search, bounds, maxiter=max_iterations, popsize=population_size, seed=seed,
            x0=start, init="sobol", polish=False, tol=1e-4, mutation=(0.5, 1.0),
            recombination=0.7, workers=mapper if workers != 1 else 1,
            updating="deferred" if workers != 1 else "immediate", callback=report,
            constraints=NonlinearConstraint(search.margins, 0.0, np.inf),
        )
    if search.history:  # only candidates that met every constraint get an energy
        points = np.array([x for x, _ in search.history])
        energies = np.array([e for _, e in search.history])
    else:  # parallel workers evaluate copies of ``search``
        points, energies = result.population, result.population_energies
    if also:
        extra = [np.clip(layout_variables(g) if stroke_m is not None
                         else np.append(layout_variables(g), g.stroke_m), low, high)
                 for g in also]
        points = np.vstack([points, *extra])
        energies = np.append(energies, [search(x) for x in extra])
    found = []
    for x in _distinct_best(points, energies, low, high, designs, distinct_distance):
        variables, stroke = search.split(x)
        if stroke_m is None:
            stroke = _smallest_stroke(template, envelope, variables, stroke)
        design = _design(search, layout_geometry(template, variables, stroke), variables)
        if min(design.margins.values()) < 0.0:
            continue  # met the constraints at the search's resolution, not at full
        found.append(design)
    if stroke_m is None:
        found.sort(key=lambda d: (d.objective.objective < 1.0, d.geometry.stroke_m))
    else:
        found.sort(key=lambda d: -d.objective.objective)
    return OptimisationResult(tuple(found), search.evaluations or int(result.nfev),
                              time.perf_counter() - start_time)
