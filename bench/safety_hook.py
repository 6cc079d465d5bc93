"""The safety system on the bench: its monitors each control period, and its response.

:class:`SafetyHook` checks the host's frames as they arrive, before the servos act on them
(:class:`bench.command_monitor.CommandMonitor`), and the base's sensors after each period
(:class:`bench.safety.SafetyMonitor`). At the first trip it latches the response
(:class:`bench.safe_state.SafetyResponse`):

- the leg that tripped (largest exceedance) is isolated from its servo valve by the
  actuator's safety manifold: its blocking valves close (pilot-operated check valves,
  which also close by themselves when the supply pressure is lost), so the oil trapped
  in the cylinder locks the leg where it is, whatever its valve does. (A bypassed, free
  leg was tried first: on a flat, low base the five remaining legs then form a mechanism
  that gravity folds, and the park fails.) A leg that tripped a tracking monitor while it
  stood still with its valve at its null (both slower than ``stuck_velocity_m_s``) is
  stuck;
- the base parks, or holds when a leg cannot move (:mod:`bench.safe_state`). In a park
  an isolated leg is let down through its flow-control valve, metered on its own length
  transducer (on the bench: its servo sees the transducer's error, as the fault hook
  gives it); in a hold it stays locked on its trapped oil and needs no transducer;
- after the trip the tracking monitors keep watching the legs that are not isolated,
  against the response's profile: a second faulty leg (a double fault) that does not
  follow it is isolated in turn, and the response is planned again from where the legs
  are (:meth:`bench.safe_state.SafetyResponse.engage` keeps every plan); the platform
  pose sensor keeps watching each isolated leg's length transducer: one that disagrees
  with it cannot meter its leg down, and the base holds; and once a park's profile has
  ended and settled, a leg that leaves its park length (by ``in_position_tolerance_m``,
  as the pose sensor measures it) is isolated in turn (a stuck one: the base holds);
- when the supply pressure is lost (any trip while the pressure monitor's condition
  holds), every leg is isolated and the base is let down onto its cushions at
  ``descent_velocity_m_s``;
- a trip of the input monitor isolates nothing (the legs are healthy): the base parks
  on its own commands and takes no more frames from the host;
- the end-stop cushions on the slide limits are the last line, for what the monitors
  miss.
"""

from __future__ import annotations

import numpy as np
from cuebench.bench.command_monitor import CommandMonitor
from cuebench.bench.faults import FaultHook
from cuebench.bench.host_commands import HostStream
from cuebench.bench.loads import cab_acceleration
from cuebench.bench.physics import BenchPhysics
from cuebench.bench.safe_state import SafetyResponse, park_pose_lengths
from cuebench.bench.safety import SafetyMonitor, SafetyParameters, Trip
from cuebench.bench.scenario import Hook
from cuebench.bench.trajectory_driver import TrajectoryDriver
from cuebench.models import names
from cuebench.models.mujoco_frame import rotation_to_mujoco

__all__ = ["SafetyHook"]

#: The monitors that say a leg does not follow its command.
_TRACKING = ("tracking", "velocity_tracking", "platform_tracking")
#: What a second trip during the response may be: a leg's fault, or the supply's.
_RESPONSE_TRIPS = (*_TRACKING, "supply_pressure", "actuator_pressure")


class SafetyHook(Hook):
    """Runs the monitors each period; once tripped, isolates the leg and parks or holds.

    ``sensors`` (the fault hook, :class:`bench.faults.FaultHook`) supplies what the legs'
    transducers and the supply pressure sensor read; without it they read true. ``host``
    is the host's stream as the base receives it (:func:`bench.host_commands.host_stream`;
    without it the input monitor is idle).
    """

    def __init__(self, params: SafetyParameters, physics: BenchPhysics,
                 driver: TrajectoryDriver, period_s: float, isolated: set[int],
                 sensors: FaultHook | None = None, host: HostStream | None = None) -> None:
        low, high = physics.stroke_limits_m()
        self._monitor_args = (params, low, high, physics.velocity_rating_m_s, period_s)
        self.monitor = SafetyMonitor(*self._monitor_args)
        self.input = (None if host is None else
                      CommandMonitor(params, host, low, high, physics.velocity_rating_m_s))
        self.sensors = sensors
        self.response = SafetyResponse(params, park_pose_lengths(physics.geometry, params))
        self.params = params
        self.commanded = driver.period_end_lengths_m
        self.rates = driver.period_end_rates_m_s
        self.period = period_s
        self.periods = 0
        self.isolated = isolated
        #: The isolated legs that cannot be moved (stuck, or an untrusted transducer).
        self.immobile: set[int] = set()
        self._disagree_s = [0.0] * names.LEG_COUNT
        self._platform = physics.model.body(names.PLATFORM_BODY).id
        self._act = np.array([physics.model.actuator(n).actadr[0] for n in names.LEG_ACTUATORS])
        self._watched: Trip | None = None
        self._astray_s = [0.0] * names.LEG_COUNT
        self._applied = np.zeros(names.LEG_COUNT)
        #: The isolated legs as a mask (the legs it was made for).
        self._locked_legs: frozenset[int] = frozenset()
        self._locked = np.zeros(names.LEG_COUNT, dtype=bool)
        #: The locked legs whose transducer errors the hold has cleared.
        self._unmetered: list[int] | None = None

    @property
    def trip(self) -> Trip | None:
        return self.response.first_trip

    def before_step(self, physics: BenchPhysics) -> None:
        if self.response.trip is None and self.input is not None:
            trip = self.input.update(physics.time_s, self.period)
            if trip is not None:
                physics.record_event("detection", f"{trip.monitor} monitor tripped on the "
                                                  f"host's command (value {trip.value:.4g})")
                physics.record_event("response", "host's commands ignored; parking all legs")
                self.response.engage(trip, physics.actuator_setpoints_m(), self._applied)
        if self.response.trip is not None:
            target = self.response.setpoints_m(physics.time_s + self.period)
            physics.set_leg_velocity_commands(
                (target - physics.actuator_setpoints_m()) / self.period
            )
            self._meter(physics)

    def _meter(self, physics: BenchPhysics) -> None:
        """Close each isolated leg's loop on its own transducer while it is let down (a
        park), on nothing while it is locked (a hold)."""
        if self.sensors is None or not self.isolated:
            return
        legs = sorted(self.isolated)
        if self.response.state != "hold":
            errors = self.sensors.length_readings(physics) - physics.leg_lengths_m()
            physics.set_length_feedback_errors(legs, errors[legs])
            self._unmetered = None
        elif self._unmetered != legs:  # a hold is final: its legs' errors cleared once
            physics.set_length_feedback_errors(legs, np.zeros(len(legs)))
            self._unmetered = legs

    def _readings(self, physics: BenchPhysics
                  ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """The legs' transducer readings, the legs of the measured platform pose, the
        supply pressure fraction and each actuator's."""
        # The legs of the measured pose: its platform joints (MuJoCo's forward kinematics of
        # the platform body) from the base joints, as the pose's inverse kinematics gives.
        platform = physics.joint_distances_m()
        if self.sensors is None:
            return physics.leg_lengths_m(), platform, 1.0, np.ones(names.LEG_COUNT)
        return (self.sensors.length_readings(physics), platform,
                self.sensors.supply_pressure(physics), self.sensors.actuator_pressures(physics))

    def _watch_response(self, physics: BenchPhysics) -> Trip | None:
        """After a trip: the legs not isolated against the response's profile (a second
        fault), and the isolated legs' transducers against the pose sensor."""
        if len(self.isolated) == names.LEG_COUNT:
            return None
        if self.response.trip is not self._watched:
            self._watched = self.response.trip
            self.monitor = SafetyMonitor(*self._monitor_args)
        now = physics.time_s
        commanded = self.response.setpoints_m(now)
        rates = (commanded - self.response.setpoints_m(now - self.period)) / self.period
        lengths, platform, pressure, actuators = self._readings(physics)
        untrusted = self._untrusted_transducer(now, lengths, platform)
        if untrusted is not None:
            return untrusted
        astray = self._out_of_position(now, platform)
        if astray is not None:
            return astray
        velocities = physics.leg_velocities_m_s()  # a copy, as lengths and platform are
        if self._locked_legs != self.isolated:
            self._locked_legs = frozenset(self.isolated)
            self._locked = np.isin(np.arange(names.LEG_COUNT), sorted(self.isolated))
        locked = self._locked
        actuators = actuators.copy()
        np.copyto(lengths, commanded, where=locked)
        np.copyto(platform, commanded, where=locked)
        np.copyto(velocities, rates, where=locked)
        actuators[locked] = 1.0  # a locked leg holds on its trapped oil
        trip = self.monitor.update(now, commanded, rates, lengths, velocities, 0.0, platform,
                                   pressure, actuators)
        if trip is not None and trip.monitor not in _RESPONSE_TRIPS:
            self.monitor = SafetyMonitor(*self._monitor_args)  # not a fault of a leg: re-arm
            return None
        return trip

    def _untrusted_transducer(self, time_s: float, lengths: np.ndarray,
                              platform: np.ndarray) -> Trip | None:
        """An isolated leg whose transducer has disagreed with the pose sensor by more than
        the platform tracking limit for the confirmation time (once per leg)."""
        params, timers = self.params, self._disagree_s
        watched = self.isolated - self.immobile
        if not watched:
            timers[:] = [0.0] * names.LEG_COUNT
            return None
        # Six legs, one or two watched: plain floats cost less than array operations.
        disagree = np.abs(lengths - platform).tolist()
        for leg in range(names.LEG_COUNT):
            over = leg in watched and not disagree[leg] <= params.platform_tracking_limit_m
            timers[leg] = timers[leg] + self.period if over else 0.0
            if timers[leg] >= params.confirmation_time_s + self.period - 1e-12:
                return Trip(float(time_s), "platform_tracking", leg, disagree[leg])
        return None

    def _out_of_position(self, time_s: float, platform: np.ndarray) -> Trip | None:
        """In a park's end position (its profile ended and settled): a leg not isolated
        that lies off its park length, by the pose sensor, by more than
        ``in_position_tolerance_m`` for the confirmation time."""
        response, params = self.response, self.params
        settled = (response.state == "park" and response.end_s is not None
                   and time_s >= response.end_s + params.in_position_time_s - 1e-9)
        timers = self._astray_s
        if not settled:
            timers[:] = [0.0] * names.LEG_COUNT
            return None
        off = np.abs(platform - response.target_lengths_m).tolist()
        for leg in range(names.LEG_COUNT):
            over = leg not in self.isolated and off[leg] > params.in_position_tolerance_m
            timers[leg] = timers[leg] + self.period if over else 0.0
        astray = [leg for leg in range(names.LEG_COUNT)
                  if timers[leg] >= params.confirmation_time_s + self.period - 1e-12]
        if not astray:
            return None
        leg = max(astray, key=off.__getitem__)  # the first of the farthest off
        return Trip(float(time_s), "tracking", leg, off[leg])

    def after_step(self, physics: BenchPhysics) -> None:
        self.periods += 1
        self._applied = physics.velocity_commands_m_s()
        if self.response.trip is not None:
            trip = self._watch_response(physics)
            if trip is not None:
                self._respond(physics, trip)
            return
        rotation = rotation_to_mujoco(physics.data.xmat[self._platform].reshape(3, 3))
        acceleration = cab_acceleration(rotation, physics.pilot_head_specific_force())
        k = min(self.periods, len(self.commanded)) - 1
        lengths, platform, pressure, actuators = self._readings(physics)
        trip = self.monitor.update(
            physics.time_s, self.commanded[k], self.rates[k], lengths,
            physics.leg_velocities_m_s(), float(np.linalg.norm(acceleration)), platform,
            pressure, actuators,
        )
        if trip is None:
            return
        self._watched = None
        self._respond(physics, trip)

    def _respond(self, physics: BenchPhysics, trip: Trip) -> None:
        """Isolate the tripped leg (every leg without supply pressure); park or hold."""
        _, platform, pressure, _ = self._readings(physics)
        if pressure < self.params.supply_pressure_limit_fraction:
            self._descend(physics, trip, pressure)
            return
        where = "" if trip.leg is None else f" on leg {trip.leg}"
        physics.record_event("detection", f"{trip.monitor} monitor tripped{where} "
                                          f"(value {trip.value:.4g})")
        setpoints, velocities = physics.actuator_setpoints_m(), physics.velocity_commands_m_s()
        if self.response.trip is not None:  # a second trip: re-plan from the response's state
            velocities = (self.response.setpoints_m(physics.time_s + self.period)
                          - self.response.setpoints_m(physics.time_s)) / self.period
        leg = trip.leg
        if leg is not None:
            if leg not in self.isolated:
                self._isolate(physics, leg)
            setpoints[leg] = physics.leg_lengths_m()[leg]
            velocities[leg] = 0.0
            self._judge_mobility(physics, trip, platform)
        self.response.engage(trip, setpoints, velocities, hold=bool(self.immobile))
        what = "holding every leg where it is" if self.response.state == "hold" else \
            "parking all legs"
        isolated = "" if leg is None else f"leg {leg} isolated and locked; "
        physics.record_event("response", isolated + what)

    def _isolate(self, physics: BenchPhysics, leg: int) -> None:
        """Close the leg's blocking valves: the trapped oil holds it where it is, at the full
        stiffness and force of a locked cylinder, whatever its valve, supply or transducer
        does."""
        self.isolated.add(leg)
        physics.data.act[self._act[leg]] = physics.leg_lengths_m()[leg]
        physics.set_actuator_force_scale(leg, 1.0)

    def _judge_mobility(self, physics: BenchPhysics, trip: Trip, platform: np.ndarray) -> None:
        """Whether the tripped (isolated) leg can still be moved: not if its transducer
        disagrees with the pose sensor, nor if it stood still against its command with its
        valve at its null (the valve's spool position, which a servo valve reports, passes
        less flow than the leg's stuck speed): the safety system cannot tell a valve at its
        null from a jammed rod, and a jammed leg cannot be let down."""
        leg, stuck = trip.leg, self.params.stuck_velocity_m_s
        speed = abs(float(physics.leg_velocities_m_s()[leg]))
        flow = abs(float(physics.velocity_commands_m_s()[leg]))  # what its valve passes
        if leg in self._disagreeing(physics, platform):
            self.immobile.add(leg)
            physics.record_event("response", f"leg {leg}'s length transducer disagrees with "
                                             "the pose sensor: it cannot be metered")
        elif trip.monitor in _TRACKING and speed <= stuck and flow <= stuck:
            self.immobile.add(leg)
            physics.record_event("response", f"leg {leg} is stuck ({speed * 1e3:.1f} mm/s, "
                                             "its valve at null): it cannot be moved")

    def _disagreeing(self, physics: BenchPhysics, platform: np.ndarray) -> set[int]:
        """The legs whose transducer reading lies off the pose sensor's by more than the
        platform tracking limit now."""
        readings = (physics.leg_lengths_m() if self.sensors is None
                    else self.sensors.length_readings(physics))
        off = np.abs(readings - platform) > self.params.platform_tracking_limit_m
        return {int(k) for k in np.flatnonzero(off)}

    def _descend(self, physics: BenchPhysics, trip: Trip, pressure: float) -> None:
        """Supply lost: every leg locked, then the metered descent onto the cushions."""
        physics.record_event("detection", f"{trip.monitor} monitor tripped; supply "
                                          f"pressure {pressure:.0%}")
        setpoints = physics.leg_lengths_m().copy()
        for leg in range(names.LEG_COUNT):
            self.isolated.add(leg)
            physics.data.act[self._act[leg]] = setpoints[leg]
            physics.set_actuator_force_scale(leg, 1.0)
        physics.record_event("response", "supply lost: every leg locked; metered "
                                          "descent onto the cushions")
        low, _ = physics.stroke_limits_m()
        self.response.engage(trip, setpoints, np.zeros(names.LEG_COUNT),
                             target_m=np.full(names.LEG_COUNT, low),
                             velocity_m_s=self.params.descent_velocity_m_s)
