"""The motion base's safety system: its parameters, its monitors and their trips.

It is built the way motion bases have it (Moog 6DOF2000E: latched faults ACT_RUNAWAY,
ENVELOPE, TORQUE_MON, WATCHDOG, command range and invalid frame; responses PARK and
DISABLE). This module holds the monitors of the base's own sensors; the host's command
stream is checked at the input by :mod:`bench.command_monitor`, the response (the safe
state: park or hold) is :mod:`bench.safe_state`, and :mod:`bench.safety_hook` runs them
all on the bench.

Monitors (:class:`SafetyMonitor`), evaluated every control step on the sensors a
real controller has:

- servo tracking error: commanded − measured leg length, and commanded − measured leg
  velocity (the velocity error sees a valve that stops obeying as soon as the command
  moves, long before the position error has built up);
- leg envelope: each leg inside ``[l_min + margin, l_max − margin]`` and its speed
  below a fraction of the rated velocity;
- acceleration: the low-passed magnitude of the cab acceleration at the pilot's head;
- platform tracking, the redundant measurement of the legs: commanded leg lengths against
  the leg lengths of the measured platform pose (inverse kinematics of a 6-DOF platform
  pose sensor: an optical tracker or an IMU-aided pose estimate; on the bench MuJoCo's
  platform pose, noise-free). It does not use the legs' transducers, so a transducer that
  fails (and the servo that follows it) disagrees with it as soon as the platform moves
  other than commanded; the servo tracking monitors, fed by the failed transducer, may
  see nothing (a drift or a jump that the servo follows);
- supply pressure, the pressure monitor: the hydraulic supply pressure (or the power of
  the pump and servo amplifiers) as a fraction of nominal, below
  ``supply_pressure_limit_fraction``;
- actuator pressure: the supply pressure at each actuator, from the actuator's own
  pressure transducers, below the same fraction. It sees a leg that loses its pressure at
  once, whatever that leg carries: the motion monitors see it only once the leg has sagged
  (a leg that carries little of the cab sags slowly, while the other five hold the cab).

A monitor trips when its condition has held for ``confirmation_time_s`` (a debounce
that keeps single noisy samples from latching a fault). The detection latency of a
fault is the time from its onset to the trip. :func:`followable` tells whether a healthy
base follows a trajectory without a trip.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from cuebench.models.geometry import HexapodGeometry
from cuebench.models.kinematics import GRAVITY_M_S2, inverse_kinematics, leg_velocities
from cuebench.pilot.validation import InputError, require_positive, require_range
from cuebench.washout.simulator_trajectory import SimulatorTrajectory

__all__ = [
    "BASE_MONITORS",
    "COMMAND_MONITORS",
    "MONITORS",
    "SENSOR_MONITORS",
    "SafetyError",
    "SafetyMonitor",
    "SafetyParameters",
    "Trip",
    "followable",
    "followable_scale",
]

#: The monitors of the base's sensors, in the order they are evaluated.
SENSOR_MONITORS: tuple[str, ...] = (
    "tracking", "velocity_tracking", "leg_position", "leg_velocity", "acceleration",
    "platform_tracking", "supply_pressure", "actuator_pressure",
)
#: The monitors of the host's command stream, checked at the input before a frame reaches
#: the servos (:mod:`bench.command_monitor`), in the order they are evaluated.
COMMAND_MONITORS: tuple[str, ...] = (
    "command_finite", "command_range", "command_rate", "command_watchdog",
)
#: Every monitor of the safety system: the input's, then the sensors'.
MONITORS: tuple[str, ...] = COMMAND_MONITORS + SENSOR_MONITORS
#: The monitors of the whole base (no leg to blame).
BASE_MONITORS: tuple[str, ...] = ("acceleration", "supply_pressure", *COMMAND_MONITORS)


class SafetyError(InputError):
    """A safety-system parameter outside its allowed range."""


@dataclass(frozen=True)
class SafetyParameters:
    """Thresholds, detection and response of the safety system (SI units).

    Parameters
    ----------
    tracking_error_limit_m : float
        Trip when |commanded − measured leg length| exceeds this [m]. 5 mm: three times
        or more the healthy servo's largest tracking error on the Wright Flyer flights that
        the optimised base can follow (1.3–1.7 mm on the optimised bases shipped so far).
    velocity_tracking_limit_m_s : float
        Trip when |commanded − measured leg velocity| exceeds this [m/s]. 0.04 m/s:
        over three times the healthy servo's largest velocity error on those flights
        (0.009–0.011 m/s).
    leg_length_margin_m : float
        Trip when a leg comes closer than this to either end of its stroke [m].
    leg_velocity_fraction : float
        Trip when a leg's speed exceeds this fraction of the rated velocity.
    acceleration_limit_m_s2 : float
        Trip when the low-passed cab acceleration at the pilot's head exceeds this
        [m/s²]. 0.8 g is above the base's own performance (Moog 6DOF2000E: heave
        −0.5/+0.7 g, surge and sway ±0.6 g), so a healthy run never trips it.
    acceleration_filter_hz : float
        Corner of the first-order low-pass on the acceleration monitor [Hz].
    confirmation_time_s : float
        A condition must hold this long before the monitor trips [s].
    park_velocity_m_s : float
        Leg speed limit of the park profile [m/s]: 0.1 m/s parks from the top of a
        20 cm stroke in 2 s, a fifth of the base's heave speed (Moog 6DOF2000E: 0.3 m/s).
    park_acceleration_m_s2 : float
        Leg acceleration limit of the park profile [m/s²]: 1 m/s², about 0.1 g, well
        inside the base's 0.5–0.7 g.
    park_margin_m : float
        The park position keeps every leg this far above its minimum length [m] (clear
        of the lower cushions).
    park_force_fraction : float
        The park position keeps every static leg force within this fraction of the
        rating (a low, flat base cannot sit at the bottom of its stroke).
    platform_tracking_limit_m : float
        Trip when |commanded leg length − leg length of the measured platform pose|
        exceeds this [m]. 5 mm, as the servo tracking limit: the healthy servo's error is
        the same whichever way the length is measured.
    supply_pressure_limit_fraction : float
        Trip when the supply pressure, or the pressure at one actuator, falls below this
        fraction of nominal. 0.6: below it the servos can no longer hold the full load at
        the rated force (force ∝ pressure), and far below the normal ripple of a
        pressure-compensated pump.
    descent_velocity_m_s : float
        Leg speed of the metered descent after a supply loss [m/s]: 0.05 m/s, half the
        park speed (flow-control valves sized for a gentle settle, 2 s from mid-stroke).
    stuck_velocity_m_s : float
        A leg whose tracking monitor trips while it moves slower than this [m/s], with its
        servo valve's spool (which the valve reports) passing no more flow than that, is
        *stuck*: its valve sits at its null against the command (or its rod is jammed; the
        safety system cannot tell which), so it cannot be moved and the base holds
        (:mod:`bench.safe_state`). 0.01 m/s: ten times a valve's 1 mm/s null-bias creep, a
        quarter of the velocity-tracking limit, and far below a runaway valve's flow.
    in_position_tolerance_m : float
        Once a park's profile has ended and ``in_position_time_s`` has passed, every leg
        must stay within this of its park length, as the pose sensor measures it [m] (a
        base checks that it is at home, and stays there); one that does not for the
        confirmation time is isolated (a stuck one: the base holds; a moving one: the park
        is planned again). 1 mm: five times the servo's static error under the
        cab's weight (about 2 kN over the 1e7 N/m servo stiffness), half the verdict's
        park tolerance.
    in_position_time_s : float
        The settling allowed after a park's profile before its in-position check [s]:
        0.1 s, some ten servo lags (kv / kp ≈ 9 ms).
    command_watchdog_s : float
        Trip when no new frame of the host's command stream has come for this long [s].
        25 ms: two and a half frames of the 100 Hz stream, so one late or lost frame is
        bridged and two are not.
    command_acceleration_limit_m_s2 : float
        Trip when the host's frames ask a leg for more acceleration than this [m/s²]
        (their second difference). 1 g: above all the base is built to give (Moog
        6DOF2000E: heave −0.5/+0.7 g, surge and sway ±0.6 g), and over seven times the
        most the Wright Flyer flights ask of a leg (1.3 m/s²). The frames' leg velocity
        is held to ``leg_velocity_fraction`` of the rating, as the legs' own.
    """

    tracking_error_limit_m: float = 0.005
    velocity_tracking_limit_m_s: float = 0.04
    leg_length_margin_m: float = 0.004
    leg_velocity_fraction: float = 0.9
    acceleration_limit_m_s2: float = 0.8 * GRAVITY_M_S2
    acceleration_filter_hz: float = 20.0
    confirmation_time_s: float = 0.004
    park_velocity_m_s: float = 0.1
    park_acceleration_m_s2: float = 1.0
    park_margin_m: float = 0.01
    park_force_fraction: float = 0.5
    platform_tracking_limit_m: float = 0.005
    supply_pressure_limit_fraction: float = 0.6
    descent_velocity_m_s: float = 0.05
    stuck_velocity_m_s: float = 0.01
    in_position_tolerance_m: float = 0.001
    in_position_time_s: float = 0.1
    command_watchdog_s: float = 0.025
    command_acceleration_limit_m_s2: float = GRAVITY_M_S2

    @property
    def stroke_reserve_m(self) -> float:
        """Room a healthy run needs at each end of the stroke [m]: the length margin plus
        the tracking threshold (:func:`followable`)."""
        return self.leg_length_margin_m + self.tracking_error_limit_m

    def __post_init__(self) -> None:
        require_range("tracking_error_limit_m", self.tracking_error_limit_m, 0.0, 0.1,
                      open_low=True, error=SafetyError)
        require_range("velocity_tracking_limit_m_s", self.velocity_tracking_limit_m_s, 0.0,
                      1.0, open_low=True, error=SafetyError)
        require_range("leg_length_margin_m", self.leg_length_margin_m, 0.0, 0.05,
                      error=SafetyError)
        require_range("leg_velocity_fraction", self.leg_velocity_fraction, 0.0, 1.5,
                      open_low=True, error=SafetyError)
        require_positive("acceleration_limit_m_s2", self.acceleration_limit_m_s2, SafetyError)
        require_range("acceleration_filter_hz", self.acceleration_filter_hz, 0.0, 500.0,
                      open_low=True, error=SafetyError)
        require_range("confirmation_time_s", self.confirmation_time_s, 0.0, 1.0,
                      error=SafetyError)
        require_range("park_velocity_m_s", self.park_velocity_m_s, 0.0, 1.0,
                      open_low=True, error=SafetyError)
        require_range("park_acceleration_m_s2", self.park_acceleration_m_s2, 0.0, 50.0,
                      open_low=True, error=SafetyError)
        require_range("park_margin_m", self.park_margin_m, 0.0, 0.1, error=SafetyError)
        require_range("park_force_fraction", self.park_force_fraction, 0.0, 1.0,
                      open_low=True, error=SafetyError)
        require_range("platform_tracking_limit_m", self.platform_tracking_limit_m, 0.0, 0.1,
                      open_low=True, error=SafetyError)
        require_range("supply_pressure_limit_fraction", self.supply_pressure_limit_fraction,
                      0.0, 1.0, open_low=True, open_high=True, error=SafetyError)
        require_range("descent_velocity_m_s", self.descent_velocity_m_s, 0.0, 1.0,
                      open_low=True, error=SafetyError)
        require_range("stuck_velocity_m_s", self.stuck_velocity_m_s, 0.0, 1.0, open_low=True,
                      error=SafetyError)
        require_range("in_position_tolerance_m", self.in_position_tolerance_m, 0.0, 0.05,
                      open_low=True, error=SafetyError)
        require_range("in_position_time_s", self.in_position_time_s, 0.0, 5.0,
                      error=SafetyError)
        require_range("command_watchdog_s", self.command_watchdog_s, 0.0, 1.0, open_low=True,
                      error=SafetyError)
        require_positive("command_acceleration_limit_m_s2",
                         self.command_acceleration_limit_m_s2, SafetyError)


@dataclass(frozen=True)
class Trip:
    """A latched fault detection.

    Attributes
    ----------
    time_s : float
        When the monitor tripped [s].
    monitor : str
        Which monitor (one of :data:`MONITORS`).
    leg : int or None
        The leg with the largest exceedance; None for the acceleration monitor.
    value : float
        The monitored value at the trip (m, m/s or m/s²).
    """

    time_s: float
    monitor: str
    leg: int | None
    value: float


class SafetyMonitor:
    """Evaluates the monitors each step and latches the first trip.

    Parameters
    ----------
    params : SafetyParameters
        Thresholds.
    leg_min_m, leg_max_m : float
        The stroke's ends (the mechanical stops) [m].
    velocity_rating_m_s : float
        The actuator's rated velocity [m/s].
    timestep_s : float
        The control period [s] (for the filter and the confirmation time).
    """

    def __init__(
        self,
        params: SafetyParameters,
        leg_min_m: float,
        leg_max_m: float,
        velocity_rating_m_s: float,
        timestep_s: float,
    ) -> None:
        self.params = params
        self._low = leg_min_m + params.leg_length_margin_m
        self._high = leg_max_m - params.leg_length_margin_m
        self._velocity_limit = params.leg_velocity_fraction * velocity_rating_m_s
        self._dt = require_positive("timestep_s", timestep_s, SafetyError)
        self._alpha = 1.0 - math.exp(-2.0 * math.pi * params.acceleration_filter_hz * timestep_s)
        #: Each monitor's limit (rows in the order of SENSOR_MONITORS).
        self._limits = np.array([
            params.tracking_error_limit_m, params.velocity_tracking_limit_m_s, 0.0,
            self._velocity_limit, params.acceleration_limit_m_s2,
            params.platform_tracking_limit_m, 1.0 - params.supply_pressure_limit_fraction,
            1.0 - params.supply_pressure_limit_fraction,
        ])[:, None]
        self._base = np.array([name in BASE_MONITORS for name in SENSOR_MONITORS])
        #: How long each monitor's condition has held, per leg (a base monitor's on all).
        self._held_s = np.zeros((len(SENSOR_MONITORS), 6))
        self._values = np.zeros((len(SENSOR_MONITORS), 6))
        self._scalar_limits = self._limits[:, 0].tolist()
        self._confirmed_s = params.confirmation_time_s + self._dt - 1e-12
        self._filtered_acceleration: float | None = None
        self.trip: Trip | None = None

    @property
    def filtered_acceleration_m_s2(self) -> float:
        """The acceleration monitor's current low-passed value [m/s²]."""
        return 0.0 if self._filtered_acceleration is None else self._filtered_acceleration

    def update(
        self,
        time_s: float,
        commanded_lengths_m: np.ndarray,
        commanded_velocities_m_s: np.ndarray,
        lengths_m: np.ndarray,
        velocities_m_s: np.ndarray,
        head_acceleration_m_s2: float,
        platform_lengths_m: np.ndarray | None = None,
        supply_pressure_fraction: float = 1.0,
        actuator_pressure_fractions: np.ndarray | None = None,
    ) -> Trip | None:
        """Feed one step of sensor data; return the trip once latched (else None).

        ``platform_lengths_m`` (6,) are the leg lengths of the measured platform pose
        (None: no pose sensor, the platform tracking monitor is idle);
        ``supply_pressure_fraction`` the supply pressure over its nominal value;
        ``actuator_pressure_fractions`` (6,) each actuator's (None: all nominal).
        """
        if self._filtered_acceleration is None:
            self._filtered_acceleration = float(head_acceleration_m_s2)
        else:
            self._filtered_acceleration += self._alpha * (
                head_acceleration_m_s2 - self._filtered_acceleration
            )
        if self.trip is not None:
            return self.trip
        if self._all_clear(commanded_lengths_m, commanded_velocities_m_s, lengths_m,
                           velocities_m_s, platform_lengths_m, supply_pressure_fraction,
                           actuator_pressure_fractions):
            self._held_s.fill(0.0)  # the common case: no condition holds, no timer runs
            return None
        lengths = np.asarray(lengths_m, dtype=np.float64)
        velocities = np.asarray(velocities_m_s, dtype=np.float64)
        commanded = np.asarray(commanded_lengths_m, dtype=np.float64)
        values = self._values  # rows in the order of SENSOR_MONITORS
        np.abs(commanded - lengths, out=values[0])
        np.abs(np.asarray(commanded_velocities_m_s) - velocities, out=values[1])
        np.maximum(self._low - lengths, lengths - self._high, out=values[2])
        np.abs(velocities, out=values[3])
        values[4] = self._filtered_acceleration
        values[5] = 0.0 if platform_lengths_m is None else np.abs(
            commanded - np.asarray(platform_lengths_m))
        values[6] = 1.0 - supply_pressure_fraction
        values[7] = 0.0 if actuator_pressure_fractions is None else (
            1.0 - np.asarray(actuator_pressure_fractions, dtype=np.float64))
        exceeded = ~(values <= self._limits)  # NaN counts as exceeded
        held = self._held_s
        # The first exceeding sample counts as held for one period.
        held[:] = np.where(exceeded, held + self._dt, 0.0)
        tripped = (held >= self._confirmed_s).any(axis=1)
        if not tripped.any():
            return None
        row = int(np.argmax(tripped))  # the first monitor, in order, that trips
        excess = np.nan_to_num(values[row] - self._limits[row], nan=np.inf)
        index = int(np.argmax(np.where(exceeded[row], excess, -np.inf)))
        leg = None if self._base[row] else index
        self.trip = Trip(float(time_s), SENSOR_MONITORS[row], leg, float(values[row, index]))
        return self.trip


    def _all_clear(self, commanded, commanded_velocities, lengths, velocities, platform,
                   supply: float, actuators) -> bool:
        """Whether no monitor's condition holds this step: the conditions of :meth:`update`
        (each value within its limit; NaN is not), on plain floats, which cost far less
        than array operations for six legs."""
        (tracking, velocity_tracking, _, velocity, acceleration, platform_tracking,
         supply_limit, actuator_limit) = self._scalar_limits
        if not (self._filtered_acceleration <= acceleration and 1.0 - supply <= supply_limit):
            return False
        low, high = self._low, self._high
        def floats(values) -> list[float]:
            return np.asarray(values, dtype=np.float64).tolist()

        rows = zip(floats(commanded), floats(commanded_velocities), floats(lengths),
                   floats(velocities), floats(commanded if platform is None else platform),
                   [1.0] * 6 if actuators is None else floats(actuators), strict=True)
        return all(
            abs(c - length) <= tracking and abs(cv - v) <= velocity_tracking
            and low - length <= 0.0 and length - high <= 0.0 and abs(v) <= velocity
            and abs(c - p) <= platform_tracking and 1.0 - a <= actuator_limit
            for c, cv, length, v, p, a in rows)


def followable(lengths: np.ndarray, speeds: np.ndarray, geometry: HexapodGeometry,
               safety: SafetyParameters) -> bool:
    """Whether a healthy base can follow the whole trajectory without a trip: every
    commanded leg inside the stroke less the safety margin and the tracking threshold,
    and slower than the velocity envelope less the velocity-tracking threshold.

    A flight that the base cannot follow (the washout asks more than the base has)
    says nothing about faults: its healthy run already trips or saturates.

    Parameters
    ----------
    lengths, speeds : ndarray
        Commanded leg lengths [m] and leg velocities [m/s], any shape.
    """
    margin = safety.stroke_reserve_m
    fastest = (safety.leg_velocity_fraction * geometry.actuator_velocity_rating_m_s
               - safety.velocity_tracking_limit_m_s)
    return bool(np.all(lengths >= geometry.leg_min_length_m + margin)
                and np.all(lengths <= geometry.leg_max_length_m - margin)
                and np.all(np.abs(speeds) <= fastest))


def followable_scale(geometry: HexapodGeometry, trajectories: Iterable[SimulatorTrajectory],
                     safety: SafetyParameters, bisections: int = 30) -> float:
    """The largest factor ≤ 1 by which every trajectory, scaled about the neutral pose,
    is :func:`followable` by a healthy base (1.0 if they are as they are).

    Found by bisection on [0, 1] (``bisections`` halvings, so to 2⁻³⁰ by default).
    """
    trajectories = list(trajectories)
    poses = np.vstack([t.pose for t in trajectories])
    rates = np.vstack([t.velocity for t in trajectories])

    def inside(scale: float) -> bool:
        lengths = inverse_kinematics(geometry, scale * poses)
        speeds = leg_velocities(geometry, scale * poses, scale * rates)
        return followable(lengths, speeds, geometry, safety)

    low, high = 0.0, 1.0
    if inside(high):
        return 1.0
    for _ in range(bisections):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if inside(middle) else (low, middle)
    return low

