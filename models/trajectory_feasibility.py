"""Feasibility of simulator trajectories on a hexapod, sample by sample, with the real IK.

The envelope objective (:mod:`models.workspace`) asks whether a hyperellipsoid
fits the workspace; a washout design is finally judged on the trajectories it
commands. :func:`trajectory_feasibility` checks every sample of every
trajectory (pose relative to the geometry's neutral pose, as the washout
commands it) against the base:

* **Stroke**, with a margin at each end: the leg length L
  (:func:`models.kinematics.inverse_kinematics`) must stay in
  [L_min + r, L_max − r], r = m·s, s = stroke, m = ``stroke_margin_fraction``
  (default 0.1: 10 % of the stroke is kept free at *each* end, so 80 % of the
  stroke is usable; the reserve is for the servo's tracking error and the
  end-stop cushions), or the geometry's ``min_stroke_reserve_m`` where that is
  more (a short stroke: the safety system's own margins). Normalised by the
  usable half stroke h = (s − 2r)/2: ``(L − L_min − r) / h`` and
  ``(L_max − r − L) / h`` (1 at the middle).
* **Leg velocity**: |L̇| (:func:`models.kinematics.leg_velocities` from the
  pose and its Euler-angle rates) within ``actuator_velocity_rating_m_s``,
  normalised ``(v_rated − |L̇|) / v_rated``.
* **Joint angles and leg interference**: the margins of
  :func:`models.workspace.workspace_margins`, divided by the joint limit and
  the leg diameter.
* **Conditioning** (optional, ``conditioning=True``): the workspace's
  condition-number margin divided by ``max_jacobian_condition − 1``. It is
  off by default: it costs four fifths of the check's time (a 6×6 eigenvalue
  problem per sample), it is a safety distance from singular poses rather
  than a hardware limit, and the forces within their rating (checked by the
  verification on the final design) grow without bound near a singularity.

Every normalised margin is 0 at its limit, positive inside and negative
beyond, and roughly of order one, so the smallest of them (the worst margin)
is a continuous, piecewise-smooth constraint for an optimiser: ≥ 0 means
feasible.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from cuebench.models.geometry import GeometryError, HexapodGeometry
from cuebench.models.kinematics import inverse_kinematics, leg_forces, leg_velocities
from cuebench.models.workspace import MARGIN_NAMES, workspace_margins, workspace_objective
from cuebench.pilot.validation import InputError, require_range
from cuebench.washout.envelope import MotionEnvelope
from cuebench.washout.simulator_trajectory import SimulatorTrajectory

__all__ = [
    "DEFAULT_STROKE_MARGIN_FRACTION",
    "ActuatorPeaks",
    "CueFidelity",
    "TrajectoryFeasibility",
    "actuator_peaks",
    "feasibility_margin",
    "trajectory_feasibility",
    "usable_base",
    "usable_objective",
]

#: Share of the stroke kept free at each end of the actuator.
DEFAULT_STROKE_MARGIN_FRACTION = 0.1
#: The workspace margins taken from :func:`models.workspace.workspace_margins`
#: (the leg-length margins are replaced by the stroke check with its margin).
_WORKSPACE_BOUNDS = ("base_joint_angle", "platform_joint_angle", "interference", "conditioning")
_WORKSPACE_COLUMNS = np.array([i for i, (bound, _) in enumerate(MARGIN_NAMES)
                               if bound in _WORKSPACE_BOUNDS])
_LEG_COLUMNS: tuple[tuple[str, str], ...] = (
    tuple(("stroke_min", str(i)) for i in range(6))
    + tuple(("stroke_max", str(i)) for i in range(6))
    + tuple(("leg_velocity", str(i)) for i in range(6))
)


def _column_names(conditioning: bool) -> tuple[tuple[str, str], ...]:
    """Bound and leg of each column of the normalised margin matrix."""
    return _LEG_COLUMNS + tuple(MARGIN_NAMES[i] for i in _WORKSPACE_COLUMNS
                                if conditioning or MARGIN_NAMES[i][0] != "conditioning")


@dataclass(frozen=True)
class TrajectoryFeasibility:
    """Result of :func:`trajectory_feasibility`.

    Attributes
    ----------
    feasible : bool
        Every normalised margin of every sample is ≥ 0.
    worst_margin : float
        Smallest normalised margin (0 at the limit, < 0 beyond it).
    flight : int
        Index of the limiting trajectory; ``name`` is its name.
    name : str
        Name of the limiting trajectory (its index when no names were given).
    bound : str
        ``stroke_min``, ``stroke_max``, ``leg_velocity``, ``base_joint_angle``,
        ``platform_joint_angle``, ``interference`` or ``conditioning``.
    leg : str
        The limiting leg ("0"–"5"), leg pair ("i-j") or "all".
    time_s : float
        Time of the limiting sample [s].
    worst_by_bound : dict
        Smallest normalised margin of each bound over all samples.
    samples : int
        Samples checked.
    """

    feasible: bool
    worst_margin: float
    flight: int
    name: str
    bound: str
    leg: str
    time_s: float
    worst_by_bound: dict[str, float]
    samples: int

    def to_dict(self) -> dict[str, object]:
        """JSON-ready mapping."""
        return {"feasible": self.feasible, "worst_margin": self.worst_margin,
                "limiting": {"flight": self.name, "bound": self.bound, "leg": self.leg,
                             "time_s": self.time_s},
                "worst_by_bound": dict(self.worst_by_bound), "samples": self.samples}


def _normalised_margins(geometry: HexapodGeometry, poses: np.ndarray, rates: np.ndarray,
                        fraction: float, conditioning: bool) -> np.ndarray:
    """(N, 45) or (N, 44) normalised margins, columns named by :func:`_column_names`."""
    stroke = geometry.stroke_m
    columns = _WORKSPACE_COLUMNS if conditioning else _WORKSPACE_COLUMNS[:-1]
    reserve = geometry.stroke_reserve_m(fraction)
    half = 0.5 * (stroke - 2.0 * reserve)
    lengths = inverse_kinematics(geometry, poses)
    speed = np.abs(leg_velocities(geometry, poses, rates))
    workspace = workspace_margins(geometry, poses, conditioning=conditioning)[:, columns]
    scale = np.concatenate([
        np.full(6, geometry.base_joint_limit_rad),
        np.full(6, geometry.platform_joint_limit_rad),
        np.full(15, geometry.leg_diameter_m),
        [geometry.max_jacobian_condition - 1.0],
    ])[:columns.size]
    rated = geometry.actuator_velocity_rating_m_s
    return np.hstack([
        (lengths - geometry.leg_min_length_m - reserve) / half,
        (geometry.leg_max_length_m - reserve - lengths) / half,
        (rated - speed) / rated,
        workspace / scale,
    ])


def trajectory_feasibility(
    geometry: HexapodGeometry,
    trajectories: Sequence[SimulatorTrajectory],
    *,
    names: Sequence[str] | None = None,
    stroke_margin_fraction: float = DEFAULT_STROKE_MARGIN_FRACTION,
    conditioning: bool = False,
) -> TrajectoryFeasibility:
    """Check every sample of the trajectories on ``geometry`` (module docstring).

    Parameters
    ----------
    geometry : HexapodGeometry
    trajectories : sequence of SimulatorTrajectory
        Poses relative to the neutral pose, with their Euler-angle rates.
    names : sequence of str, optional
        One name per trajectory (e.g. the flight file stems), for the report.
    stroke_margin_fraction : float
        Share m of the stroke kept free at each end, in [0, 0.5).
    conditioning : bool
        Check the Jacobian's conditioning too (module docstring).

    Returns
    -------
    TrajectoryFeasibility

    Examples
    --------
    >>> from cuebench.models.geometry import load_geometry
    >>> from cuebench.washout.envelope import MotionEnvelope
from cuebench.washout.simulator_trajectory import SimulatorTrajectory
    >>> import numpy as np
    >>> still = SimulatorTrajectory(np.arange(3.0), np.zeros((3, 6)), np.zeros((3, 6)),
    ...                             np.zeros((3, 6)))
    >>> trajectory_feasibility(load_geometry(), [still]).feasible
    True
    """
    require_range("stroke_margin_fraction", stroke_margin_fraction, 0.0, 0.5, open_high=True)
    if not trajectories:
        raise InputError("trajectory_feasibility needs at least one trajectory")
    if names is not None and len(names) != len(trajectories):
        raise InputError(f"names has {len(names)} entries for {len(trajectories)} trajectories")
    poses = np.concatenate([t.pose for t in trajectories])
    rates = np.concatenate([t.velocity for t in trajectories])
    if poses.shape[0] == 0:
        raise InputError("trajectory_feasibility needs at least one sample")
    margins = _normalised_margins(geometry, poses, rates, stroke_margin_fraction, conditioning)
    if not np.all(np.isfinite(margins)):
        margins = np.where(np.isfinite(margins), margins, -np.inf)
    sample, column = np.unravel_index(int(np.argmin(margins)), margins.shape)
    ends = np.cumsum([len(t) for t in trajectories])
    flight = int(np.searchsorted(ends, sample, side="right"))
    local = sample - (ends[flight - 1] if flight else 0)
    names_of_columns = _column_names(conditioning)
    bound, leg = names_of_columns[column]
    worst_by_bound: dict[str, float] = {}
    column_minimum = margins.min(axis=0)
    for (name, _), value in zip(names_of_columns, column_minimum, strict=True):
        worst_by_bound[name] = min(worst_by_bound.get(name, np.inf), float(value))
    worst = float(margins[sample, column])
    return TrajectoryFeasibility(
        feasible=worst >= 0.0, worst_margin=worst, flight=flight,
        name=str(flight) if names is None else str(names[flight]), bound=bound, leg=leg,
        time_s=float(trajectories[flight].t_s[local]), worst_by_bound=worst_by_bound,
        samples=int(poses.shape[0]),
    )


#: Builds, for a geometry, a margin of the trajectories on the base's dynamics rather than
#: its kinematics (≥ 0 feasible), e.g. :func:`washout.cue_fidelity.fidelity_margin` on
#: the base's measured response; the workspace tuning takes it beside the kinematic one.
CueFidelity = Callable[[HexapodGeometry], Callable[[Sequence[SimulatorTrajectory]], float]]


def feasibility_margin(
    geometry: HexapodGeometry,
    stroke_margin_fraction: float = DEFAULT_STROKE_MARGIN_FRACTION,
    conditioning: bool = False,
) -> Callable[[Sequence[SimulatorTrajectory]], float]:
    """The worst normalised margin on ``geometry`` as a function of the trajectories.

    The constraint that :func:`washout.workspace_tuning.tune_workspace_washout`
    takes (≥ 0: feasible), for a given base.

    Examples
    --------
    >>> from cuebench.models.geometry import load_geometry
    >>> margin = feasibility_margin(load_geometry())
    """
    require_range("stroke_margin_fraction", stroke_margin_fraction, 0.0, 0.5, open_high=True)

    def margin(trajectories: Sequence[SimulatorTrajectory]) -> float:
        return trajectory_feasibility(geometry, trajectories,
                                      stroke_margin_fraction=stroke_margin_fraction,
                                      conditioning=conditioning).worst_margin

    return margin


@dataclass(frozen=True)
class ActuatorPeaks:
    """The largest actuator force and power along trajectories on a base.

    Attributes
    ----------
    force_n : float
        Largest |leg force| (rigid body: gravity and the trajectories' accelerations,
        :func:`models.kinematics.leg_forces`) [N].
    power_w : float
        Largest |f · L̇| of one leg [W].
    force_ratio : float
        ``force_n`` over the actuator force rating.
    """

    force_n: float
    power_w: float
    force_ratio: float

    def to_dict(self) -> dict[str, float]:
        """JSON layout."""
        return {"force_n": self.force_n, "power_w": self.power_w,
                "force_ratio": self.force_ratio}


def actuator_peaks(geometry: HexapodGeometry,
                   trajectories: Sequence[SimulatorTrajectory]) -> ActuatorPeaks:
    """Peak rigid-body actuator force and power of ``trajectories`` on ``geometry``.

    Examples
    --------
    >>> from cuebench.models.geometry import load_geometry
    >>> t = np.arange(3) * 0.01
    >>> still = SimulatorTrajectory(t, np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((3, 6)))
    >>> peaks = actuator_peaks(load_geometry("baseline"), [still])
    >>> round(peaks.power_w, 6), peaks.force_n > 0  # holding the payload: force, no power
    (0.0, True)
    """
    force = power = 0.0
    for trajectory in trajectories:
        forces = leg_forces(geometry, trajectory.pose, trajectory.velocity,
                            trajectory.acceleration)
        rates = leg_velocities(geometry, trajectory.pose, trajectory.velocity)
        force = max(force, float(np.max(np.abs(forces), initial=0.0)))
        power = max(power, float(np.max(np.abs(forces * rates), initial=0.0)))
    return ActuatorPeaks(force, power, force / geometry.actuator_force_rating_n)


def usable_base(geometry: HexapodGeometry,
                stroke_margin_fraction: float = DEFAULT_STROKE_MARGIN_FRACTION) -> HexapodGeometry:
    """``geometry`` with the reserve taken off each end of its stroke: legs in
    [L_min + r, L_max − r], r = max(m·s, ``min_stroke_reserve_m``), the range that
    trajectories may use (module docstring).

    Raises :class:`models.geometry.GeometryError` when the neutral pose leaves that range.
    """
    require_range("stroke_margin_fraction", stroke_margin_fraction, 0.0, 0.5, open_high=True)
    reserve = geometry.stroke_reserve_m(stroke_margin_fraction)  # < stroke / 2, validated
    return geometry.replace(leg_min_length_m=geometry.leg_min_length_m + reserve,
                            leg_max_length_m=geometry.leg_max_length_m - reserve,
                            min_stroke_reserve_m=0.0)


def usable_objective(geometry: HexapodGeometry, envelope: MotionEnvelope,
                     stroke_margin_fraction: float = DEFAULT_STROKE_MARGIN_FRACTION) -> float:
    """Largest scale k of ``envelope`` in the base's usable workspace: the paper's workspace
    objective (:func:`models.workspace.workspace_objective`) on :func:`usable_base`, 0 when
    its neutral pose is out of that range.

    k ≥ 1 means every pose of the envelope keeps the stroke's reserve at both ends; k
    much above 1, a base larger than the cues it gives need.
    """
    try:
        base = usable_base(geometry, stroke_margin_fraction)
    except GeometryError:
        return 0.0
    return workspace_objective(base, envelope).objective
