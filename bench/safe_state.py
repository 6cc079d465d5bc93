"""The safety system's response: the safe state a fault ends in, park or hold.

Once a monitor has tripped (:mod:`bench.safety`, :mod:`bench.command_monitor`), the
response is latched and the base goes to one of two safe states (:data:`SAFE_STATES`):

``park``
    Every leg is brought, from where it is, to its park length (the settled position:
    the platform level and as low as the stroke, less ``park_margin_m``, and
    ``park_force_fraction`` of the force rating allow; :func:`park_pose`) on one profile
    limited in velocity and acceleration (:func:`park_profile`): first each leg's motion
    at the trip is stopped, then all move together on one trapezoidal velocity profile, so
    the platform takes a straight path in leg space and ends level. A leg isolated by the
    safety system (:mod:`bench.safety_hook`) is let down with the others through its
    manifold's pressure-compensated flow-control valve, metered on its length
    transducer. After a supply loss every leg is locked and the flow-control valves let
    all of them down together at ``descent_velocity_m_s`` onto their cushions (the ends
    of their strokes): the park on stored energy, Moog's DISABLE.
``hold``
    Every leg is stopped where it is (the park's first phase, :func:`hold_profile`) and
    held there: the healthy legs by their servos at their last set-points, under
    pressure, an isolated leg by its blocking valves on the trapped oil.

The safety system holds when a leg cannot move (:meth:`SafetyResponse.engage` with
``hold=True``): a leg that is *stuck* (its tracking monitor tripped while it stood still
against a moving command: a valve at its null, valve-0, or a jammed rod; the safety
system cannot tell which, and a jammed leg cannot be let down), alone or inside a double
fault, or a leg whose length transducer cannot be trusted (it disagrees with the platform
pose sensor, so the leg cannot be metered down). Parking the other five legs past such a
leg would wrench the platform about it; holding needs nothing from it. A hold that
follows a park that has begun stops the legs where the park has brought them.

The rule follows the published fault reactions of motion hardware and the standards'
notion of a safe state:

- Moog's servo valves offer exactly these two fault reactions (Moog, *ACV with CANopen
  bus interface, User Manual* B99224-DV018-D-211, Rev. A, 2018, §5.2 "Device state
  machine" and §8.1.3 "Fault reaction type"): FAULT_HOLD, where the control loop stays
  active on a predefined hold set-point and the set-points from the bus no longer act,
  and FAULT_DISABLED, the hydraulic fail-safe spool position;
- IEC 60204-1 (§9.2.2) names a controlled stop with power left available to the
  actuators, stop category 2: the hold. The standards of functional safety define a safe
  state as the state in which safety is achieved, note that the way to the final safe
  state may pass through intermediate safe states, and that a safe state may exist only
  as long as it is continuously controlled (ISO/TR 12489:2013, after IEC 61508-4 and
  IEC 61511-1): a held base is such a state, kept under pressure until the crew lets it
  down by hand.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from cuebench.bench.safety import SafetyError, SafetyParameters, Trip
from cuebench.models.geometry import HexapodGeometry
from cuebench.models.kinematics import inverse_kinematics, static_leg_forces
from cuebench.pilot.validation import require_positive

__all__ = [
    "SAFE_STATES",
    "ParkProfile",
    "SafetyResponse",
    "hold_profile",
    "park_pose",
    "park_pose_lengths",
    "park_profile",
]

#: The safe states the response can end in.
SAFE_STATES: tuple[str, ...] = ("park", "hold")


@dataclass(frozen=True)
class ParkProfile:
    """A leg-space park trajectory: stop every leg, then one synchronised trapezoid.

    Built by :func:`park_profile`; evaluate with :meth:`position` and :meth:`velocity`
    at a time since the trip.
    """

    start_m: tuple[float, ...]
    start_velocity_m_s: tuple[float, ...]
    target_m: tuple[float, ...]
    stop_duration_s: float
    ramp_duration_s: float
    cruise_duration_s: float
    peak_velocity_m_s: float
    acceleration_m_s2: float

    @property
    def duration_s(self) -> float:
        """Time from the trip until every leg is at its park length [s]."""
        return self.stop_duration_s + 2.0 * self.ramp_duration_s + self.cruise_duration_s

    @functools.cached_property
    def _arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Start [m], start velocity [m/s], where the stop ends [m] and the unit direction
        of the trapezoid (its longest leg's component is ±1), computed once."""
        start, v0 = np.asarray(self.start_m), np.asarray(self.start_velocity_m_s)
        stopped = start + 0.5 * v0 * self.stop_duration_s
        span = np.asarray(self.target_m) - stopped
        length = np.max(np.abs(span))
        return start, v0, stopped, span / length if length > 0 else np.zeros_like(span)

    def _path(self, tau: float) -> tuple[float, float]:
        """Distance and speed along the trapezoid at time ``tau`` after the stop."""
        ramp, cruise = self.ramp_duration_s, self.cruise_duration_s
        peak, accel = self.peak_velocity_m_s, self.acceleration_m_s2
        total = 2.0 * ramp + cruise
        tau = min(max(tau, 0.0), total)
        if tau < ramp:
            return 0.5 * accel * tau**2, accel * tau
        if tau < ramp + cruise:
            return 0.5 * accel * ramp**2 + peak * (tau - ramp), peak
        left = total - tau
        distance = accel * ramp**2 + peak * cruise
        return distance - 0.5 * accel * left**2, accel * left

    def position(self, time_s: float) -> np.ndarray:
        """Leg lengths [m] at ``time_s`` after the trip."""
        start, v0, stopped, direction = self._arrays
        t_stop = self.stop_duration_s
        if time_s < t_stop:
            return start + v0 * (time_s - 0.5 * time_s**2 / t_stop)
        if time_s - t_stop >= 2.0 * self.ramp_duration_s + self.cruise_duration_s:
            return self._end.copy()  # at rest at the end: the same lengths from then on
        distance, _ = self._path(time_s - t_stop)
        return stopped + direction * distance

    @functools.cached_property
    def _end(self) -> np.ndarray:
        """Where the profile ends [m], as :meth:`position` gives it from then on."""
        _, _, stopped, direction = self._arrays
        distance, _ = self._path(2.0 * self.ramp_duration_s + self.cruise_duration_s)
        return stopped + direction * distance

    def velocity(self, time_s: float) -> np.ndarray:
        """Leg velocities [m/s] at ``time_s`` after the trip."""
        _, v0, _, direction = self._arrays
        t_stop = self.stop_duration_s
        if time_s < t_stop:
            return v0 * (1.0 - time_s / t_stop)
        _, speed = self._path(time_s - t_stop)
        return direction * speed


def park_profile(
    start_m: np.ndarray,
    start_velocity_m_s: np.ndarray,
    target_m: np.ndarray,
    max_velocity_m_s: float,
    max_acceleration_m_s2: float,
) -> ParkProfile:
    """Plan the park motion of the legs from their state at the trip.

    Every leg first decelerates to rest at no more than ``max_acceleration_m_s2``
    (all over the same time, set by the fastest leg); then all legs move together to
    ``target_m`` on one trapezoidal velocity profile whose leg speeds and
    accelerations stay within the limits (the leg with the longest way sets it).

    Parameters
    ----------
    start_m, start_velocity_m_s, target_m : array (6,)
        Leg set-points [m] and velocities [m/s] at the trip, and the park lengths [m].
    max_velocity_m_s, max_acceleration_m_s2 : float
        Limits of every leg's speed [m/s] and acceleration [m/s²].
    """
    v_max = require_positive("max_velocity_m_s", max_velocity_m_s, SafetyError)
    a_max = require_positive("max_acceleration_m_s2", max_acceleration_m_s2, SafetyError)
    start = np.asarray(start_m, dtype=np.float64)
    v0 = np.asarray(start_velocity_m_s, dtype=np.float64)
    target = np.asarray(target_m, dtype=np.float64)
    stop = float(np.max(np.abs(v0))) / a_max
    stopped = start + 0.5 * v0 * stop
    distance = float(np.max(np.abs(target - stopped)))
    if distance >= v_max**2 / a_max:
        ramp, peak = v_max / a_max, v_max
        cruise = (distance - v_max**2 / a_max) / v_max
    else:
        ramp = math.sqrt(distance / a_max)
        peak, cruise = a_max * ramp, 0.0
    return ParkProfile(
        tuple(start.tolist()), tuple(v0.tolist()), tuple(target.tolist()),
        stop, ramp, cruise, peak, a_max,
    )


def hold_profile(start_m: np.ndarray, start_velocity_m_s: np.ndarray,
                 max_acceleration_m_s2: float) -> ParkProfile:
    """Stop every leg from its state at the trip and hold it there: the first phase of
    :func:`park_profile` alone (all legs decelerate at no more than
    ``max_acceleration_m_s2``, over the same time, set by the fastest leg)."""
    a_max = require_positive("max_acceleration_m_s2", max_acceleration_m_s2, SafetyError)
    start = np.asarray(start_m, dtype=np.float64)
    v0 = np.asarray(start_velocity_m_s, dtype=np.float64)
    stop = float(np.max(np.abs(v0))) / a_max
    stopped = start + 0.5 * v0 * stop
    return park_profile(start, v0, stopped, 1.0, a_max)


class SafetyResponse:
    """The latched response: the safe state (park or hold) and the plan that reaches it.

    Parameters
    ----------
    params : SafetyParameters
        The response's limits.
    park_lengths_m : array (6,)
        The leg lengths of the park position [m].
    """

    def __init__(self, params: SafetyParameters, park_lengths_m: np.ndarray) -> None:
        self.params = params
        self.park_lengths_m = np.array(park_lengths_m, dtype=np.float64)
        #: Where the plan in force ends (6,) [m]: the park lengths, the cushions or the
        #: lengths held.
        self.target_lengths_m = self.park_lengths_m.copy()
        #: The safe state planned (one of :data:`SAFE_STATES`; None before a trip).
        self.state: str | None = None
        self.trip: Trip | None = None
        self.profile: ParkProfile | None = None
        #: Every plan, (trip, profile), in order: a second trip plans the response again.
        self.plans: list[tuple[Trip, ParkProfile]] = []
        #: The set-points last asked for, by time (the safety system asks for each instant
        #: twice: before a period, as its command, and after it, to check the legs).
        self._setpoints: dict[float, np.ndarray] = {}

    @property
    def first_trip(self) -> Trip | None:
        """The trip that engaged the response (None before)."""
        return self.plans[0][0] if self.plans else None

    @property
    def isolated_leg(self) -> int | None:
        """The leg cut off from its valve (None before a trip, or for a cab trip)."""
        return None if self.trip is None else self.trip.leg

    @property
    def end_s(self) -> float | None:
        """When the plan in force reaches its safe state [s, run clock] (None before)."""
        if self.trip is None or self.profile is None:
            return None
        return self.trip.time_s + self.profile.duration_s

    def engage(self, trip: Trip, setpoints_m: np.ndarray, velocities_m_s: np.ndarray,
               target_m: np.ndarray | None = None, velocity_m_s: float | None = None,
               hold: bool = False) -> None:
        """Latch the response at ``trip``, from the servos' set-points and commands.

        For an isolated leg, pass its measured length and zero velocity: the blocking
        valves lock it where it is. Engaging again (a second trip) plans the response
        anew from there; ``target_m`` and ``velocity_m_s`` replace the park lengths and
        speed (the descent onto the cushions after a supply loss). ``hold`` (or a hold
        already in force: a hold is final) stops every leg where it is instead
        (:func:`hold_profile`).
        """
        self.trip = trip
        if hold or self.state == "hold":
            self.state = "hold"
            self.profile = hold_profile(setpoints_m, velocities_m_s,
                                        self.params.park_acceleration_m_s2)
        else:
            self.state = "park"
            target = self.park_lengths_m if target_m is None else np.asarray(target_m, float)
            self.profile = park_profile(
                setpoints_m,
                velocities_m_s,
                target,
                self.params.park_velocity_m_s if velocity_m_s is None else velocity_m_s,
                self.params.park_acceleration_m_s2,
            )
        self.target_lengths_m = np.asarray(self.profile.target_m)
        self.plans.append((trip, self.profile))
        self._setpoints.clear()

    def setpoints_m(self, time_s: float) -> np.ndarray:
        """The response's set-points [m] at run time ``time_s`` (after :meth:`engage`), from
        the plan in force then; read-only."""
        if not self.plans:
            raise RuntimeError("the safety response is not engaged")
        if (known := self._setpoints.get(time_s)) is not None:
            return known
        trip, profile = self.plans[0]
        for later_trip, later_profile in self.plans[1:]:
            if later_trip.time_s < time_s - 1e-12:
                trip, profile = later_trip, later_profile
        setpoints = profile.position(time_s - trip.time_s)
        setpoints.setflags(write=False)
        if len(self._setpoints) >= 4:
            self._setpoints.clear()
        self._setpoints[time_s] = setpoints
        return setpoints


@functools.lru_cache(maxsize=8)
def park_pose(geometry: HexapodGeometry, params: SafetyParameters) -> tuple[float, ...]:
    """The park (settled) pose: the platform level, as low as the base allows it to sit.

    Lowest heave z (down, from neutral) with every leg at least ``park_margin_m`` above
    its minimum length and every static leg force within ``park_force_fraction`` of the
    rating (:func:`models.static_leg_forces`); both are monotonic in z for a base whose
    legs lean inwards, so the two bounds are found by bisection. The neutral pose if even
    it breaks the force bound.
    """
    shortest = geometry.leg_min_length_m + params.park_margin_m
    force_limit = params.park_force_fraction * geometry.actuator_force_rating_n

    def pose(z: float) -> np.ndarray:
        return np.array([[0.0, 0.0, z, 0.0, 0.0, 0.0]])

    def acceptable(z: float) -> bool:
        return bool(np.min(inverse_kinematics(geometry, pose(z))) >= shortest
                    and np.max(np.abs(static_leg_forces(geometry, pose(z)))) <= force_limit)

    if not acceptable(0.0):
        return tuple(pose(0.0)[0].tolist())
    low, high = 0.0, 0.95 * geometry.neutral_height_m
    if acceptable(high):
        return tuple(pose(high)[0].tolist())
    for _ in range(60):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if acceptable(middle) else (low, middle)
    return tuple(pose(low)[0].tolist())


def park_pose_lengths(geometry: HexapodGeometry, params: SafetyParameters) -> np.ndarray:
    """Leg lengths (6,) of :func:`park_pose` [m]."""
    return inverse_kinematics(geometry, np.array([park_pose(geometry, params)]))[0]
