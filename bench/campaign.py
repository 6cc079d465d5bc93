"""Fault campaigns: the settings, the scenario matrix, its runs on the MuJoCo bench and verdicts.

Over 600 lines: the campaign's settings, scenario matrix and runner share their
dataclasses and are one job (hooks, park pose and loads live in their owners).

A fault scenario is a short bench run (a few seconds) on a segment of a simulator
trajectory: the legs follow the washout's poses, a fault (:class:`bench.faults.FaultHook`:
of one leg, of a leg's length transducer, of the supply to all legs, or two at once) sets
in part-way, and the safety system (:class:`bench.safety.SafetyHook`), when enabled,
detects it and parks the platform (after a supply loss: locks every leg and lets the base
down onto its cushions). Every run records the loads in all members as peaks
(:class:`bench.loads.MemberLoads`; the paper: "the loads in all members are checked"):

- the leg axial servo forces and the end-stop cushion forces;
- the joint reaction forces at the base (force sensors) and at the platform (the loop
  closures' constraint forces), from MuJoCo;
- the acceleration of the cab at the pilot's head.

A scenario passes (:class:`ScenarioLimits`) when the fault is detected within the latency
bound, no leg departs from its command by more than the uncommanded-motion limit, the servo
forces stay within the rating and the cushion and joint loads within their design loads, the
head acceleration stays below its limit, no leg goes beyond its mechanical stop, nothing is
NaN and MuJoCo raised no warning, and the platform ends parked. The same scenario without the safety
system shows what the fault does unchecked.

:func:`run_campaign` runs a list of scenarios in parallel (local processes by default, a
Dask cluster with ``scheduler``); a scenario that fails is reported and the others go on.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import signal

from bench.bench_log import BenchLog, BenchRecorder
from bench.faults import (
    FAULT_TYPES,
    SENSOR_MODES,
    Fault,
    FaultError,
    FaultHook,
    components,
    sample_double_faults,
)
from bench.loads import MemberLoads, head_acceleration
from bench.parallel import INTERRUPTED, Interrupted, TaskOutcome, run_parallel
from bench.physics import BenchPhysics, worker_bench
from bench.rerun_log import RrdRecorder
from bench.safety import (
    SafetyHook,
    SafetyParameters,
    followable,
    park_pose_lengths,
    park_profile,
)
from bench.scenario import Hook, Scenario
from bench.task_cache import TaskCache
from bench.trajectory_driver import TrajectoryDriver, interpolate_poses
from models import names
from models.geometry import HexapodGeometry
from models.kinematics import (
    GRAVITY_M_S2,
    inverse_kinematics,
    leg_velocities,
)
from models.mjcf_model import MjcfSettings
from pilot.atomic_write import discard_partial
from pilot.validation import InputError, require_positive, require_range
from washout.simulator_trajectory import SimulatorTrajectory

__all__ = [
    "CHECKS",
    "LIMIT_CHECKS",
    "CampaignError",
    "CampaignSettings",
    "FaultScenario",
    "ScenarioLimits",
    "ScenarioResult",
    "TrajectoryPhase",
    "run_campaign",
    "run_scenario",
    "scenario_matrix",
    "select_phases",
    "select_system_phases",
]

#: The checks of a scenario's verdict, in report order.
CHECKS: tuple[str, ...] = (
    "detected", "tracking", "servo_force", "cushion_load", "joint_load", "head_acceleration",
    "stops", "finite", "parked",
)
#: The checks that are physical limits (loads, acceleration, stops): what an unchecked
#: fault exceeds.
LIMIT_CHECKS: tuple[str, ...] = (
    "tracking", "servo_force", "cushion_load", "joint_load", "head_acceleration", "stops",
    "finite",
)


#: Gravity in aviation axes (z down) [m/s²].
_GRAVITY = np.array([0.0, 0.0, GRAVITY_M_S2])


class CampaignError(InputError):
    """A campaign that cannot run as asked (phases, durations, limits)."""


@dataclass(frozen=True)
class ScenarioLimits:
    """The limits a fault scenario is judged against (SI units).

    Parameters
    ----------
    detection_latency_bound_s : float
        A runaway must be detected within this time of its onset [s]: the active fault,
        driving at full speed (7.5 cm in 0.15 s at 0.5 m/s).
    passive_latency_bound_s : float
        A valve-0, a loss of pressure or a failed length transducer must be detected
        within this time of showing [s]. These passive faults move the leg only as far as
        the command or the load pushes it (a lightly loaded leg that loses pressure sags
        slowly), so they are slower to harm; the harm is bounded by
        ``uncommanded_motion_m``. A loss of pressure shows at its onset (the actuator's
        pressure transducers see it); a valve-0 or a frozen reading when it has moved its
        leg off the command by a motion monitor's threshold (:class:`ScenarioResult`).
    uncommanded_motion_m : float
        Largest departure of a leg from what it is commanded [m]: the washout's length
        before a trip, the park profile after it. 12 mm of one leg tilts the platform by
        about 1.5–2°, a false specific force of ≈ 0.3 m/s², some three times the
        perception threshold of specific force (≈ 0.1 m/s²): an uncommanded motion the
        pilot feels. It leaves room for the tracking monitor's 5 mm plus what the leg
        moves while the trip is confirmed and the leg locked.
    cushion_load_factor : float
        Cushion design load as a multiple of the actuator force rating. 2: the cushion
        holds the full actuator force (a servo driving into its stop at relief pressure)
        with the dynamic factor of 2 of a suddenly applied load.
    joint_load_factor : float
        Design load of the base and platform joints as a multiple of the force rating
        (the joints carry what the cushion can put through the leg).
    head_acceleration_limit_m_s2 : float
        Limit of the cab acceleration at the pilot's head, magnitude, after the low-pass
        [m/s²]. 1 g: 1.4 times the most the base is built to give in normal use (Moog
        6DOF2000E data sheet: heave +0.7 g, surge and sway ±0.6 g), so a fault
        response jolts the pilot no harder than the motion he is strapped in for, and
        well below the few g that amusement-ride standards allow for short events.
    head_acceleration_filter_hz : float
        Corner of the 4-pole Butterworth low-pass applied before the limit [Hz]. 5 Hz,
        as ride standards do (ASTM F2291), so that the limit is on the motion a body
        feels, not on the millisecond ringing of a stiff structure.
    cushion_travel_m : float
        Travel of the end-stop cushion beyond the end of the stroke [m]; a leg further
        out than that has bottomed the cushion on the mechanical stop. 10 mm: the bench
        models the cushion as MuJoCo's soft joint limit, which compresses by about 10 mm
        at the 8 kN design load (2 × 4 kN), so the travel and the design load agree.
    park_tolerance_m : float
        At the end of the run every leg is within this of its park length [m].
    park_speed_m_s : float
        At the end of the run every leg moves slower than this [m/s].
    """

    detection_latency_bound_s: float = 0.15
    passive_latency_bound_s: float = 0.5
    uncommanded_motion_m: float = 0.012
    cushion_load_factor: float = 2.0
    joint_load_factor: float = 2.0
    head_acceleration_limit_m_s2: float = GRAVITY_M_S2
    head_acceleration_filter_hz: float = 5.0
    cushion_travel_m: float = 0.01
    park_tolerance_m: float = 0.002
    park_speed_m_s: float = 0.005

    def latency_bound_s(self, fault_type: str) -> float:
        """The detection latency bound of a fault type [s].

        A runaway and a supply loss (the platform drops at once) are active faults; a
        position-sensor fault drives the leg only as fast as its reading's error grows,
        and counts as passive.
        """
        if fault_type in ("runaway", "supply-loss"):
            return self.detection_latency_bound_s
        return self.passive_latency_bound_s

    def fault_latency_bound_s(self, fault: Fault) -> float:
        """The detection latency bound of ``fault`` [s]: a double's tightest component's."""
        return min(self.latency_bound_s(part.type) for part in components(fault))

    def __post_init__(self) -> None:
        for name in ("detection_latency_bound_s", "passive_latency_bound_s"):
            require_range(name, getattr(self, name), 0.0, 5.0, open_low=True,
                          error=CampaignError)
        require_range("uncommanded_motion_m", self.uncommanded_motion_m, 0.0, 0.2,
                      open_low=True, error=CampaignError)
        for name in ("cushion_load_factor", "joint_load_factor"):
            require_range(name, getattr(self, name), 1.0, 100.0, error=CampaignError)
        require_positive("head_acceleration_limit_m_s2", self.head_acceleration_limit_m_s2,
                         CampaignError)
        require_range("head_acceleration_filter_hz", self.head_acceleration_filter_hz, 0.0,
                      200.0, open_low=True, error=CampaignError)
        require_range("cushion_travel_m", self.cushion_travel_m, 0.0, 0.05, error=CampaignError)
        require_range("park_tolerance_m", self.park_tolerance_m, 0.0, 0.05, open_low=True,
                      error=CampaignError)
        require_range("park_speed_m_s", self.park_speed_m_s, 0.0, 0.5, open_low=True,
                      error=CampaignError)


@dataclass(frozen=True)
class CampaignSettings:
    """How each fault scenario runs and is judged.

    Parameters
    ----------
    lead_s : float
        Healthy running from the start of the segment to the fault's onset [s].
    duration_s : float
        Length of each run with the safety system [s]: lead, detection, the park and
        its settling.
    unguarded_duration_s : float
        Length of each run without it [s] (as far as the trajectory goes, at least
        ``duration_s``): the fault left alone for the rest of a stretch of flight, long
        enough for a locked leg to be left behind by a gentle flight.
    control_period_s : float
        Period of the servo commands and of the safety monitors [s]: 1 kHz, the rate of
        a motion base's servo loop and safety checks.
    park_settle_s : float
        A run with the safety system lasts at least this long past the end of the
        slowest response that can follow its fault [s]: 0.2 s, some twenty servo lags
        (kv / kp ≈ 9 ms), for the legs to come to rest on their park lengths (or settle
        on their cushions) before the parked check.
    safety : SafetyParameters
        The safety system's thresholds and response.
    limits : ScenarioLimits
        The verdict's limits.
    """

    lead_s: float = 0.4
    duration_s: float = 3.0
    unguarded_duration_s: float = 6.0
    control_period_s: float = 0.001
    park_settle_s: float = 0.2
    safety: SafetyParameters = field(default_factory=SafetyParameters)
    limits: ScenarioLimits = field(default_factory=ScenarioLimits)

    def __post_init__(self) -> None:
        require_range("duration_s", self.duration_s, 0.0, 60.0, open_low=True,
                      error=CampaignError)
        require_range("lead_s", self.lead_s, 0.0, self.duration_s, open_high=True,
                      error=CampaignError)
        require_range("unguarded_duration_s", self.unguarded_duration_s, self.duration_s,
                      120.0, error=CampaignError)
        require_range("control_period_s", self.control_period_s, 0.0, 0.05, open_low=True,
                      error=CampaignError)
        require_range("park_settle_s", self.park_settle_s, 0.0, 5.0, error=CampaignError)


@dataclass(frozen=True)
class TrajectoryPhase:
    """A moment at which faults set in: its ``name``, the trajectory time [s], and which
    trajectory (a key of the campaign's trajectories; ``""`` for a single one)."""

    name: str
    time_s: float
    trajectory: str = ""


Trajectories = SimulatorTrajectory | Mapping[str, SimulatorTrajectory]


def _as_mapping(trajectories: Trajectories) -> Mapping[str, SimulatorTrajectory]:
    if isinstance(trajectories, SimulatorTrajectory):
        return {"": trajectories}
    if not trajectories:
        raise CampaignError("no trajectories to run the campaign on")
    return trajectories


@dataclass(frozen=True)
class FaultScenario:
    """One run of the matrix.

    Attributes
    ----------
    fault : Fault
        The fault, its onset on the run's clock.
    phase : TrajectoryPhase
        Where in the trajectory the fault sets in; the run starts ``fault.time_s`` before.
    safety_enabled : bool
        Whether the safety system runs.
    """

    fault: Fault
    phase: TrajectoryPhase
    safety_enabled: bool = True

    @property
    def start_s(self) -> float:
        """Trajectory time at the start of the run [s]."""
        return self.phase.time_s - self.fault.time_s

    @property
    def name(self) -> str:
        """Unique label of fault, leg, direction, phase, safety: ``runaway-leg3+-fast-safe``."""
        guard = "safe" if self.safety_enabled else "unguarded"
        return f"{self.fault.label}-{self.phase.name}-{guard}"


@dataclass(frozen=True)
class ScenarioResult:
    """What one scenario gave: detection, peak loads, verdict (times on the run's clock).

    Forces in N, accelerations in m/s², lengths in m, times in s. ``manifest_s`` is when
    the fault showed: its onset, except for a valve-0 or a frozen reading, which show
    when they have moved the leg off its command by a motion monitor's threshold
    (:func:`_shown_s`); ``detection_latency_s`` is the time from then to the trip (0 for
    a trip before it showed). ``checks`` maps each of :data:`CHECKS` to pass (True) or
    fail; ``error`` is set when the run raised.
    """

    name: str
    fault: Fault
    phase: str
    safety_enabled: bool
    trajectory: str = ""
    manifest_s: float | None = None
    detected_s: float | None = None
    detection_latency_s: float | None = None
    monitor: str | None = None
    isolated_leg: int | None = None
    peak_servo_force_n: float = math.nan
    peak_cushion_force_n: float = math.nan
    peak_base_reaction_n: float = math.nan
    peak_platform_reaction_n: float = math.nan
    peak_head_acceleration_m_s2: float = math.nan
    peak_uncommanded_motion_m: float = math.nan
    min_leg_length_m: float = math.nan
    max_leg_length_m: float = math.nan
    checks: tuple[tuple[str, bool], ...] = ()
    error: str | None = None
    rrd_path: str | None = None

    @property
    def passed(self) -> bool:
        """True when the run finished and every check passed."""
        return self.error is None and bool(self.checks) and all(ok for _, ok in self.checks)

    @property
    def exceeded(self) -> tuple[str, ...]:
        """The physical limits (:data:`LIMIT_CHECKS`) this run exceeded."""
        return tuple(name for name, ok in self.checks if not ok and name in LIMIT_CHECKS)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready mapping (NaN as None)."""
        out: dict[str, Any] = {}
        for item in dataclasses.fields(self):
            value = getattr(self, item.name)
            if item.name == "fault":
                value = dataclasses.asdict(value)
            elif item.name == "checks":
                value = dict(value)
            elif isinstance(value, float) and not math.isfinite(value):
                value = None
            out[item.name] = value
        out["passed"] = self.passed
        out["exceeded"] = list(self.exceeded)
        return out


# ---------------------------------------------------------------------------------------
# The matrix


def select_phases(
    geometry: HexapodGeometry,
    trajectories: Trajectories,
    leg: int,
    settings: CampaignSettings | None = None,
    fault: Fault | None = None,
) -> tuple[TrajectoryPhase, TrajectoryPhase]:
    """The two most demanding moments of the trajectories for a fault on ``leg``.

    ``fast``: where the fault departs the leg furthest from its command within one
    unguarded run from the onset. For most faults that is where the leg travels furthest
    (a collapse departs most from the command there, and a runaway has the most command
    to fight). A valve-0 (``fault``) locks the leg where it is, creeping at its null-bias
    speed in its direction: its departure is the command's travel less that creep, so the
    moment depends on the creep's direction (:func:`_travel`). ``far``: where the leg is
    furthest from its neutral length, at the end of a stroke (closest to a stop, about to
    reverse). For a valve-0 only moments where the lock matters count for ``far``: the
    command leaves the locked leg by more than the uncommanded-motion limit (plus the most
    the locked oil column yields, the force rating over the servo stiffness) within one
    unguarded run. A lock held where the flight then holds the leg too does no harm and
    tests no monitor; where no moment qualifies, the plain ``far`` stands (and the
    scenario's verdict shows that the fault did not matter). Only trajectories that the
    healthy base can follow count (:func:`bench.safety.followable`), and only moments
    with ``lead_s`` before and the rest of the run after them inside their trajectory;
    ``far`` is taken at least one run length away from ``fast`` when the trajectory
    allows.
    """
    settings = settings or CampaignSettings()
    lock = fault is not None and fault.type == "valve-0"
    creep = fault.direction * fault.creep_velocity_m_s if lock else 0.0
    harm = settings.limits.uncommanded_motion_m + _lock_yield_m(geometry)
    window = settings.unguarded_duration_s - settings.lead_s
    # Each candidate: (whether the fault matters there, its measure, trajectory, time).
    candidates: dict[str, list[tuple[bool, float, str, float]]] = {"fast": [], "far": []}
    for name, t, lengths, _speeds, valid in _followed(geometry, trajectories, settings):
        travel = _travel(lengths[:, leg], t, window, creep)
        excursion = np.abs(lengths[:, leg] - geometry.neutral_leg_lengths_m[leg])
        fast = int(np.argmax(np.where(valid, travel, -np.inf)))
        apart = valid & (np.abs(t - t[fast]) >= settings.duration_s)
        if lock and np.any(apart & (travel > harm)):
            apart &= travel > harm
        elif lock and np.any(valid & (travel > harm)):
            apart = valid & (travel > harm)
        far = int(np.argmax(np.where(apart if np.any(apart) else valid, excursion, -np.inf)))
        matters = not lock or bool(travel[far] > harm)
        candidates["fast"].append((True, float(travel[fast]), name, float(t[fast])))
        candidates["far"].append((matters, float(excursion[far]), name, float(t[far])))
    if not candidates["fast"]:
        raise CampaignError(
            f"no trajectory is both longer than one fault run ({settings.duration_s:g} s) "
            "and followable by the base inside its stroke, velocity and safety margins"
        )
    best = {phase: max(found, key=lambda item: item[:2]) for phase, found in candidates.items()}
    return tuple(  # type: ignore[return-value]
        TrajectoryPhase(phase, best[phase][3], best[phase][2]) for phase in ("fast", "far")
    )


def _travel(lengths_m: np.ndarray, t_s: np.ndarray, window_s: float,
            creep_m_s: float = 0.0) -> np.ndarray:
    """For each sample, the furthest the leg's command gets within ``window_s`` after it
    from a leg held at its length there and moving at ``creep_m_s`` [m] (0: the leg's
    travel; the window is cut at the trajectory's end)."""
    dt = float(np.median(np.diff(t_s)))
    steps = max(1, round(window_s / dt))
    padded = np.concatenate([lengths_m, np.full(steps, np.nan)])
    ahead = np.lib.stride_tricks.sliding_window_view(padded, steps + 1)[: len(lengths_m)]
    held = lengths_m[:, None] + creep_m_s * dt * np.arange(steps + 1)
    return np.nanmax(np.abs(ahead - held), axis=1)


def _followed(geometry: HexapodGeometry, trajectories: Trajectories,
              settings: CampaignSettings):
    """Each trajectory the healthy base can follow: name, times, leg lengths and speeds,
    and where a run may start its fault (``lead_s`` before, the rest of the run after)."""
    for name, trajectory in _as_mapping(trajectories).items():
        t = trajectory.t_s
        lengths = inverse_kinematics(geometry, trajectory.pose)
        speeds = leg_velocities(geometry, trajectory.pose, trajectory.velocity)
        valid = (t >= t[0] + settings.lead_s) & (
            t <= t[-1] - (settings.duration_s - settings.lead_s)
        )
        if np.any(valid) and followable(lengths, speeds, geometry, settings.safety):
            yield name, t, lengths, speeds, valid


def select_system_phases(
    geometry: HexapodGeometry,
    trajectories: Trajectories,
    settings: CampaignSettings | None = None,
) -> tuple[TrajectoryPhase, ...]:
    """The worst moments of each followable trajectory for a fault of the whole base.

    Per trajectory that the healthy base can follow (:func:`bench.safety.followable`), two
    phases: ``fast-<name>``, where the fastest leg moves fastest (the most motion to stop), and
    ``high-<name>``, where the platform is highest (the longest mean leg length: the most
    height to lose), at least one run length apart when the trajectory allows; each with
    ``lead_s`` before it and the rest of the run after it inside the trajectory.
    """
    settings = settings or CampaignSettings()
    phases = []
    for name, t, lengths, speeds, valid in _followed(geometry, trajectories, settings):
        fast = int(np.argmax(np.where(valid, np.max(np.abs(speeds), axis=1), -np.inf)))
        apart = valid & (np.abs(t - t[fast]) >= settings.duration_s)
        height = np.where(apart if np.any(apart) else valid, lengths.mean(axis=1), -np.inf)
        high = int(np.argmax(height))
        phases += [TrajectoryPhase(f"fast-{name}" if name else "fast", float(t[fast]), name),
                   TrajectoryPhase(f"high-{name}" if name else "high", float(t[high]), name)]
    if not phases:
        raise CampaignError(
            f"no trajectory is both longer than one fault run ({settings.duration_s:g} s) "
            "and followable by the base inside its stroke, velocity and safety margins"
        )
    return tuple(phases)


def scenario_matrix(
    geometry: HexapodGeometry,
    trajectories: Trajectories,
    types: Sequence[str] = FAULT_TYPES,
    legs: Sequence[int] = tuple(range(names.LEG_COUNT)),
    settings: CampaignSettings | None = None,
    safety: Sequence[bool] = (True, False),
    faults: Sequence[Fault] | None = None,
    seed: int = 0,
) -> list[FaultScenario]:
    """Every fault × two phases (:func:`select_phases`), with and without the safety system.

    By default the faults are every type × every leg, set in ``lead_s`` into the run,
    extending in the ``fast`` phase and retracting in the ``far`` one so both directions
    are covered on every leg (a valve-0's phases are chosen for its creep's direction,
    :func:`select_phases` with the fault); a position-sensor fault freezes on legs 0 and
    3, drifts on 1 and 4 and jumps on 2 and 5. A ``supply-loss`` is one fault of the whole base, run
    at the phases of :func:`select_system_phases` (two per followable trajectory); a
    ``double`` is a set of pairs that covers every leg in ``legs``
    (:func:`bench.faults.sample_double_faults` with ``seed``), run at both phases of the
    first leg. ``faults`` runs declared faults instead (their own onset, direction and
    parameters) at both phases of their leg.
    """
    settings = settings or CampaignSettings()
    declared = faults is not None
    if faults is None:
        faults = []
        for type_ in types:
            if type_ == "supply-loss":
                faults.append(Fault(type_, 0, settings.lead_s))
            elif type_ == "double":
                faults.extend(sample_double_faults(settings.lead_s, seed, legs))
            else:
                faults.extend(Fault(type_, leg, settings.lead_s,
                                    sensor_mode=SENSOR_MODES[leg % len(SENSOR_MODES)])
                              for leg in legs)
    for fault in faults:
        fault.check_within(settings.duration_s)
    per_leg = [f for f in faults if f.type != "supply-loss"]
    system = [f for f in faults if f.type == "supply-loss"]
    found: dict[tuple, tuple[TrajectoryPhase, TrajectoryPhase]] = {}

    def phases(fault: Fault) -> tuple[TrajectoryPhase, TrajectoryPhase]:
        lock = fault if fault.type == "valve-0" else None
        key = (fault.leg, None if lock is None else lock.direction * lock.creep_velocity_m_s)
        if key not in found:
            found[key] = select_phases(geometry, trajectories, fault.leg, settings, lock)
        return found[key]

    system_phases = select_system_phases(geometry, trajectories, settings) if system else ()
    scenarios = []
    for enabled in safety:
        for index in range(2):
            for fault in per_leg:
                if not declared and fault.type != "double":
                    fault = dataclasses.replace(fault, direction=1 if index == 0 else -1)
                scenarios.append(FaultScenario(fault, phases(fault)[index], enabled))
        scenarios += [FaultScenario(fault, phase, enabled)
                      for fault in system for phase in system_phases]
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        duplicate = next(name for name in names if names.count(name) > 1)
        raise FaultError(f"two faults give the same scenario {duplicate!r} "
                         "(same type, leg and direction)")
    return scenarios


# ---------------------------------------------------------------------------------------
# The park position


def _low_pass(series: np.ndarray, corner_hz: float, period_s: float) -> np.ndarray:
    """A causal 4-pole Butterworth low-pass, started at rest on the first sample."""
    if series.size == 0:
        return series
    sos = signal.butter(4, corner_hz, fs=1.0 / period_s, output="sos")
    return signal.sosfilt(sos, series, zi=signal.sosfilt_zi(sos) * series[0])[0]


# ---------------------------------------------------------------------------------------
# One scenario

@dataclass(frozen=True, eq=False)
class _ScenarioTask:
    """Everything a worker needs for one scenario (small: the trajectory segment only)."""

    scenario: FaultScenario
    geometry: HexapodGeometry
    settings: CampaignSettings
    t_s: np.ndarray
    poses: np.ndarray
    rrd_path: str | None
    duration_s: float


def _segment(trajectory: SimulatorTrajectory, start_s: float, times_s: np.ndarray,
              lead_s: float) -> np.ndarray:
    """Poses at ``times_s`` for a run that starts at rest at ``start_s``.

    The trajectory's rate at the start, v₀, is faded out of the command:
    q(t) = q_traj(t) − v₀ φ(t) with φ(τ) = τ (1 − S(τ/T))², S the smoothstep and
    T = 0.75 · ``lead_s``, so q̇(0) = 0 and q = q_traj from T on (before the fault). The
    command departs from the trajectory by at most 0.18 · v₀ T.
    """
    poses = interpolate_poses(trajectory.t_s, trajectory.pose, times_s)
    rate = interpolate_poses(trajectory.t_s, trajectory.velocity, np.array([start_s]))[0]
    fade = 0.75 * lead_s
    tau = np.clip(times_s - start_s, 0.0, None)
    x = np.clip(tau / fade, 0.0, 1.0)
    phi = tau * (1.0 - (3.0 * x**2 - 2.0 * x**3)) ** 2
    return poses - phi[:, None] * rate


def _task(
    scenario: FaultScenario,
    geometry: HexapodGeometry,
    trajectories: Trajectories,
    settings: CampaignSettings,
    rrd_dir: str | Path | None,
) -> _ScenarioTask:
    """Cut the scenario's segment out of its trajectory (run time 0 = its start).

    Without the safety system the run lasts ``unguarded_duration_s`` (as far as the
    trajectory goes) after the fault is expected to show (:func:`_manifest_time`; a
    valve-0 may lie hidden until its command moves on), at most twice that. With it, the
    run lasts ``duration_s`` and at least until the response has had its time: the
    expected showing, the latency bound, the slowest park that can follow
    (:func:`_response_end_s`) and ``park_settle_s``; it never goes past the trajectory's end
    (a park cut short fails the verdict).
    """
    fault = scenario.fault.check_within(settings.duration_s)
    mapping = _as_mapping(trajectories)
    key = scenario.phase.trajectory
    if key not in mapping:
        raise CampaignError(f"{scenario.name}: no trajectory {key!r} "
                            f"(have: {', '.join(map(repr, mapping))})")
    trajectory = mapping[key]
    t = trajectory.t_s
    start, end = scenario.start_s, scenario.start_s + settings.duration_s
    if start < t[0] - 1e-9 or end > t[-1] + 1e-9:
        raise CampaignError(
            f"{scenario.name}: run [{start:g}, {end:g}] s lies outside the trajectory "
            f"[{t[0]:g}, {t[-1]:g}] s"
        )
    period = settings.control_period_s
    unguarded = max(min(settings.unguarded_duration_s, t[-1] - start), settings.duration_s)
    longest = min(2.0 * unguarded, t[-1] - start)
    instants = start + period * np.arange(1, math.floor(longest / period + 1e-9) + 1)
    lengths = inverse_kinematics(geometry, _segment(trajectory, start, instants,
                                                    settings.lead_s))
    manifest = _manifest_time(fault, lengths, settings, _lock_yield_m(geometry))
    if not scenario.safety_enabled:
        duration = unguarded if manifest is None else unguarded + manifest - fault.time_s
    else:
        shown = fault.time_s if manifest is None else manifest
        trip = shown + settings.limits.fault_latency_bound_s(fault)
        duration = max(settings.duration_s, _response_end_s(
            fault, lengths, shown, trip, geometry, settings) + settings.park_settle_s)
    duration = min(duration, longest)
    end = start + duration
    times = np.concatenate([[start], t[(t > start) & (t < end)], [end]])
    rrd = None if rrd_dir is None else str(Path(rrd_dir) / f"{scenario.name}.rrd")
    return _ScenarioTask(scenario, geometry, settings, times,
                         _segment(trajectory, start, times, settings.lead_s), rrd,
                         duration)


def _response_end_s(fault: Fault, lengths_m: np.ndarray, first_s: float, last_s: float,
                    geometry: HexapodGeometry, settings: CampaignSettings) -> float:
    """The latest the safety system's response ends [s, run clock] after a trip between
    ``first_s`` and ``last_s``: the park profile (:func:`bench.safety.park_profile`) from
    the commanded legs at the trip (``lengths_m`` (M, 6) at the end of each control
    period) to the park lengths, or after a supply loss the metered descent to the
    stroke's minimum; plus the time to travel the uncommanded-motion limit at that speed
    (the legs at the trip may be that far from their commands)."""
    safety, period = settings.safety, settings.control_period_s
    if fault.type == "supply-loss":
        target = np.full(names.LEG_COUNT, geometry.leg_min_length_m)
        speed = safety.descent_velocity_m_s
    else:
        target, speed = park_pose_lengths(geometry, safety), safety.park_velocity_m_s
    rates = np.gradient(lengths_m, period, axis=0)
    first = min(max(round(first_s / period) - 1, 0), len(lengths_m) - 1)
    last = min(max(round(last_s / period) - 1, first), len(lengths_m) - 1)
    latest = 0.0
    for k in [*range(first, last, max(1, round(0.01 / period))), last]:
        start_rates = np.zeros(names.LEG_COUNT) if fault.type == "supply-loss" else rates[k]
        profile = park_profile(lengths_m[k], start_rates, target, speed,
                               safety.park_acceleration_m_s2)
        latest = max(latest, (k + 1) * period + profile.duration_s)
    return latest + settings.limits.uncommanded_motion_m / speed


def _judge(
    task: _ScenarioTask,
    log: BenchLog,
    loads: MemberLoads,
    safety: SafetyHook | None,
    physics: BenchPhysics,
    driver: TrajectoryDriver,
) -> dict[str, Any]:
    settings, limits = task.settings, task.settings.limits
    rating = physics.force_rating_n
    low, high = physics.stroke_limits_m()
    trip = None if safety is None else safety.trip
    manifest = _shown_s(task.scenario.fault, log, driver, task.geometry, physics.timestep_s,
                        None if trip is None else trip.time_s, settings)
    latency = None if trip is None else max(trip.time_s - (
        trip.time_s if manifest is None else manifest), 0.0)
    head = _low_pass(head_acceleration(log), limits.head_acceleration_filter_hz,
                     settings.control_period_s)
    n = loads.count
    departure = np.abs(log.leg_lengths_m - _commanded(log, safety, driver, physics.timestep_s))
    peaks = {
        "peak_servo_force_n": float(np.max(np.abs(log.leg_forces_n))),
        "peak_cushion_force_n": float(np.max(loads.cushion_n[:n])),
        "peak_base_reaction_n": float(np.max(loads.base_n[:n])),
        "peak_platform_reaction_n": float(np.max(loads.platform_n[:n])),
        "peak_head_acceleration_m_s2": float(np.max(head)),
        "peak_uncommanded_motion_m": float(np.nanmax(departure)),
        "min_leg_length_m": float(np.min(log.leg_lengths_m)),
        "max_leg_length_m": float(np.max(log.leg_lengths_m)),
    }
    checks = {
        "detected": latency is not None and latency <= limits.fault_latency_bound_s(
            task.scenario.fault),
        "tracking": peaks["peak_uncommanded_motion_m"] <= limits.uncommanded_motion_m,
        "servo_force": peaks["peak_servo_force_n"] <= rating * (1.0 + 1e-6),
        "cushion_load": peaks["peak_cushion_force_n"] <= limits.cushion_load_factor * rating,
        "joint_load": max(peaks["peak_base_reaction_n"], peaks["peak_platform_reaction_n"])
        <= limits.joint_load_factor * rating,
        "head_acceleration": peaks["peak_head_acceleration_m_s2"]
        <= limits.head_acceleration_limit_m_s2,
        "stops": low - limits.cushion_travel_m <= peaks["min_leg_length_m"]
        and peaks["max_leg_length_m"] <= high + limits.cushion_travel_m,
        "finite": log.finite and not log.warnings
        and bool(np.all(np.isfinite(log.leg_lengths_m))),
        "parked": safety is not None and _parked(log, safety, physics, limits),
    }
    return {
        **peaks,
        "manifest_s": manifest,
        "detected_s": None if trip is None else trip.time_s,
        "detection_latency_s": latency,
        "monitor": None if trip is None else trip.monitor,
        "isolated_leg": None if trip is None else trip.leg,
        "checks": tuple((name, bool(checks[name])) for name in CHECKS),
    }


def _hidden(fault: Fault) -> bool:
    """A valve-0 holds its leg where it is asked to be, a frozen length reading leaves it
    where its load holds it: both hide until the command or the load moves on."""
    return fault.type == "valve-0" or (fault.type == "position-sensor"
                                       and fault.sensor_mode == "freeze")


def _lock_yield_m(geometry: HexapodGeometry) -> float:
    """The most a leg locked by its oil column yields to the others [m]: the force rating
    over the bench servo's stiffness (:class:`models.mjcf_model.MjcfSettings`)."""
    return geometry.actuator_force_rating_n / MjcfSettings().servo_stiffness_n_m


def _visible(departure_m: np.ndarray, velocity_m_s: np.ndarray,
             settings: CampaignSettings, slack_m: float = 0.0) -> np.ndarray:
    """Where a leg's departure from its command is visible to the motion monitors.

    ``departure_m`` and ``velocity_m_s`` (M,) are its length and velocity off the command.
    Visible: off by more than the smaller of the servo and platform tracking thresholds
    (plus ``slack_m``), or by more than the velocity-tracking threshold, on as many
    consecutive control periods as a monitor needs to confirm a trip
    (``confirmation_time_s`` plus the first period); the flag is set on the first.
    """
    safety = settings.safety
    position = min(safety.tracking_error_limit_m, safety.platform_tracking_limit_m) + slack_m
    over = (np.abs(departure_m) > position) | (
        np.abs(velocity_m_s) > safety.velocity_tracking_limit_m_s)
    need = round(safety.confirmation_time_s / settings.control_period_s) + 1
    if need <= 1 or over.size == 0:
        return over
    padded = np.concatenate([over, np.ones(need - 1, dtype=bool)])  # cut by the run's end
    return np.lib.stride_tricks.sliding_window_view(padded, need).all(axis=1)


def _manifest_time(fault: Fault, lengths_m: np.ndarray, settings: CampaignSettings,
                   yield_m: float = 0.0) -> float | None:
    """When the fault is expected to show [s, run clock]: the run's length is set by it.

    A runaway, a loss of pressure, a supply loss and a drifting or jumping reading act
    at once: their onset. A valve-0 holds its leg at its length at the onset, creeping at
    ``direction · creep_velocity_m_s``; it shows once the command has left that
    (:func:`_visible`) by the position threshold plus ``yield_m``, what the locked leg
    may yield to the others (the latest it can show, so the run is long enough). None if
    it never does. A frozen length reading shows when the
    leg's load changes, which the commands do not tell: its onset. A double fault shows
    when its first component does.

    ``lengths_m`` (M, 6) are the commanded leg lengths at the end of each control period.
    """
    if fault.type == "double":
        shown = [_manifest_time(part, lengths_m, settings, yield_m)
                 for part in fault.components]
        return min((t for t in shown if t is not None), default=None)
    if fault.type != "valve-0":
        return fault.time_s
    period = settings.control_period_s
    lengths = lengths_m[:, fault.leg]
    onset = min(max(round(fault.time_s / period) - 1, 0), len(lengths) - 1)
    creep = fault.direction * fault.creep_velocity_m_s
    held = lengths[onset] + creep * period * (np.arange(len(lengths)) - onset)
    rate = np.diff(lengths, prepend=lengths[0]) / period
    shown = _visible(lengths - held, rate - creep, settings, yield_m)
    shown[:onset] = False
    index = np.flatnonzero(shown)
    return None if index.size == 0 else max(float((index[0] + 1) * period), fault.time_s)


def _shown_s(fault: Fault, log: BenchLog, driver: TrajectoryDriver,
             geometry: HexapodGeometry, timestep_s: float, trip_s: float | None,
             settings: CampaignSettings) -> float | None:
    """When the fault showed on the run [s, run clock], the instant its detection
    latency counts from.

    An active fault (a runaway, a loss of pressure, a supply loss, a drifting or jumping
    reading) shows at its onset. A hidden one (a valve-0, a frozen reading) shows when it
    has moved its leg off the command far enough for a motion monitor to see it
    (:func:`_visible`, on the leg's length, the larger of its true length's and its
    length in the measured platform pose's departures, and its velocity, against its
    command), before the trip: until then the leg does what a healthy servo would within the
    monitors' thresholds, and the fault has done no harm (the harm after it is bounded by
    the uncommanded-motion limit). None if it never showed before the trip (or the end).
    A double fault shows when its first component does.
    """
    if fault.type == "double":
        shown = [_shown_s(part, log, driver, geometry, timestep_s, trip_s, settings)
                 for part in fault.components]
        return min((t for t in shown if t is not None), default=None)
    if not _hidden(fault):
        return fault.time_s
    ends = log.time_s + timestep_s  # the instant each row's readings were taken
    count = ends.size
    commanded = driver.period_end_lengths_m[:count, fault.leg]
    pose = inverse_kinematics(geometry, log.platform_pose)[:, fault.leg]
    departure = np.maximum(np.abs(log.leg_lengths_m[:, fault.leg] - commanded),
                           np.abs(pose - commanded))
    velocity = (log.leg_velocities_m_s[:, fault.leg]
                - driver.period_end_rates_m_s[:count, fault.leg])
    before = (ends >= fault.time_s - 1e-9) & (
        ends <= (np.inf if trip_s is None else trip_s) + 1e-9)
    shown = np.flatnonzero(_visible(departure, velocity, settings) & before)
    return None if shown.size == 0 else float(ends[shown[0]])


def _commanded(log: BenchLog, safety: SafetyHook | None, driver: TrajectoryDriver,
               timestep_s: float) -> np.ndarray:
    """What each leg was commanded at each log sample: the trajectory's lengths, then
    after a trip the park profile."""
    # Row k holds the readings after period k, whose commanded end is row k of the driver.
    count = log.time_s.size
    commanded = driver.period_end_lengths_m[:count].copy()
    trip = None if safety is None else safety.trip
    if safety is not None and trip is not None:  # the plan in force at each instant
        ends = log.time_s + timestep_s
        after = np.flatnonzero(ends > trip.time_s + 1e-9)
        for k in after:
            commanded[k] = safety.response.setpoints_m(float(ends[k]))
    return commanded


def _parked(log: BenchLog, safety: SafetyHook, physics: BenchPhysics,
            limits: ScenarioLimits) -> bool:
    """At the end: the park profile done, every leg at its park length and at rest."""
    response = safety.response
    if response.trip is None or response.profile is None:
        return False
    if physics.time_s < response.trip.time_s + response.profile.duration_s:
        return False
    lengths, speeds = log.leg_lengths_m[-1], np.abs(log.leg_velocities_m_s[-1])
    return bool(np.all(np.abs(lengths - response.park_lengths_m) <= limits.park_tolerance_m)
                and np.all(speeds <= limits.park_speed_m_s))


def _run_task(task: _ScenarioTask, extra_hooks: Sequence[Hook] = ()) -> ScenarioResult:
    scenario, settings = task.scenario, task.settings
    result = ScenarioResult(scenario.name, scenario.fault, scenario.phase.name,
                            scenario.safety_enabled, scenario.phase.trajectory,
                            rrd_path=task.rrd_path)
    physics = worker_bench(task.geometry)
    period = settings.control_period_s
    driver = TrajectoryDriver(task.geometry, task.t_s, task.poses, period)
    physics.reset(driver.initial_pose)
    run = Scenario(physics, [], task.duration_s, period)
    loads = MemberLoads(physics, run.control_count)
    recorder = (BenchRecorder(physics, run.control_count) if task.rrd_path is None
                else RrdRecorder(physics, run.control_count, task.rrd_path))
    isolated: set[int] = set()
    fault_hook = FaultHook(scenario.fault, isolated)
    safety = (SafetyHook(settings.safety, physics, driver, period, isolated, fault_hook)
              if scenario.safety_enabled else None)
    run.hooks = [driver, *([safety] if safety else []), fault_hook, loads, *extra_hooks,
                 recorder]
    try:
        run.run()
    except Exception as err:  # the recorder has written what there was; report it
        return dataclasses.replace(result, error=f"{type(err).__name__}: {err}")
    assert recorder.log is not None
    return dataclasses.replace(result, **_judge(task, recorder.log, loads, safety, physics, driver))


def run_scenario(
    scenario: FaultScenario,
    geometry: HexapodGeometry,
    trajectories: Trajectories,
    settings: CampaignSettings | None = None,
    rrd_dir: str | Path | None = None,
    extra_hooks: Sequence[Hook] = (),
) -> ScenarioResult:
    """Run one fault scenario on the bench, in this process.

    Parameters
    ----------
    scenario : FaultScenario
    geometry : models.HexapodGeometry
    trajectories : washout.SimulatorTrajectory or mapping of name to it
        The whole trajectories; the run uses the segment of ``scenario.phase.trajectory``
        from ``scenario.start_s``.
    settings : CampaignSettings, optional
    rrd_dir : path, optional
        Write ``<scenario name>.rrd`` here (complete even when the run raises).
    extra_hooks : sequence of bench.scenario.Hook
        More hooks, called after the fault and load hooks (instrumentation, tests).

    Returns
    -------
    ScenarioResult
        With ``error`` set, instead of raising, when the run failed mid-way.
    """
    task = _task(scenario, geometry, trajectories, settings or CampaignSettings(), rrd_dir)
    return _run_task(task, extra_hooks)


def _run_or_report(task: _ScenarioTask | ScenarioResult) -> ScenarioResult:
    return task if isinstance(task, ScenarioResult) else _run_task(task)


def run_campaign(
    geometry: HexapodGeometry,
    trajectories: Trajectories,
    scenarios: Sequence[FaultScenario],
    settings: CampaignSettings | None = None,
    *,
    rrd_dir: str | Path | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    progress: bool = False,
    cache: TaskCache | None = None,
) -> list[ScenarioResult]:
    """Run fault scenarios in parallel; a failed scenario is reported, the rest go on.

    On Ctrl-C it raises :class:`bench.parallel.Interrupted` whose ``results`` are the
    scenarios' results, the unfinished ones with ``error == "interrupted"`` (their
    recordings, partial or not, removed); the finished ones are in ``cache``, so a rerun resumes.

    Parameters
    ----------
    geometry : models.HexapodGeometry
    trajectories : washout.SimulatorTrajectory or mapping of name to it
        The trajectories the scenarios' phases refer to.
    scenarios : sequence of FaultScenario
        For example :func:`scenario_matrix` of :func:`select_phases`.
    settings : CampaignSettings, optional
        Run length, safety parameters and limits.
    rrd_dir : path, optional
        Write one ``.rrd`` per scenario here.
    scheduler : str or dask Client or cluster, optional
        Run on a Dask distributed cluster; default: local processes.
    workers : int, optional
        Local worker processes (default: all cores; 1 runs serially here).
    progress : bool
        Show the progress on stderr.
    cache : bench.task_cache.TaskCache, optional
        Reuse the results of scenarios finished before (same inputs); store new ones.

    Returns
    -------
    list of ScenarioResult
        In the order of ``scenarios``; failures carry ``error``.
    """
    settings = settings or CampaignSettings()
    tasks: list[_ScenarioTask | ScenarioResult] = []
    for scenario in scenarios:
        try:
            tasks.append(_task(scenario, geometry, trajectories, settings, rrd_dir))
        except InputError as err:  # e.g. a fault time outside the run: reported, not run
            tasks.append(ScenarioResult(scenario.name, scenario.fault, scenario.phase.name,
                                        scenario.safety_enabled, scenario.phase.trajectory,
                                        error=str(err)))
    try:
        outcomes = run_parallel(_run_or_report, tasks, workers=workers, scheduler=scheduler,
                                progress=progress, label="faults", cache=cache)
    except Interrupted as stop:
        stop.results = _results(scenarios, stop.outcomes)
        for task, outcome in zip(tasks, stop.outcomes, strict=True):
            if outcome.error == INTERRUPTED and getattr(task, "rrd_path", None):
                discard_partial(task.rrd_path)  # a recording exists only of a finished run
                Path(task.rrd_path).unlink(missing_ok=True)
        raise
    return _results(scenarios, outcomes)


def _results(scenarios: Sequence[FaultScenario], outcomes: Sequence[TaskOutcome]
             ) -> list[ScenarioResult]:
    results = []
    for scenario, outcome in zip(scenarios, outcomes, strict=True):
        if outcome.ok:
            results.append(outcome.value)
        else:
            results.append(ScenarioResult(scenario.name, scenario.fault, scenario.phase.name,
                                          scenario.safety_enabled, scenario.phase.trajectory,
                                          error=outcome.error))
    return results
