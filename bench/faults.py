"""Actuator faults of a hydraulic motion base, declared as data and injected into bench runs.

The paper (Advani, Hosman et al., §"Hexapod optimisation") asks that the dynamics
verification "include failure modes, such as runaway conditions and valve-0
conditions". A fault here is a frozen dataclass (type, leg, onset time, direction,
parameters), loadable from JSON or TOML. Each fault type is modelled on the bench's
servo, a MuJoCo ``intvelocity`` actuator whose control is the leg's velocity command
and whose activation is the position set-point (clamped by the stroke):

``runaway``
    The servo goes hard-over (a wrong coil current or lost feedback, Moog fault
    ACT_RUNAWAY). The valve is driven fully open, so the actuator runs at its rated
    velocity in ``direction`` until the stroke ends: the velocity command of the leg
    is held at ``direction · v_rating`` whatever the controller asks.
``valve-0``
    The servo valve gets zero current. The spool sits at its mechanical null, both
    cylinder ports are closed, and the oil column locks the actuator: it holds its
    length, or creeps at the valve's null-bias flow, while the other legs carry on.
    The velocity command of the leg is held at ``direction · creep_velocity_m_s``;
    the servo's stiffness and force limit stand for the locked oil column and the
    relief valve.
``loss-of-pressure``
    The supply pressure of the actuator is lost: it can no longer push. Its force is
    scaled to ``residual_force_fraction`` of what the servo asks, and the platform comes
    down on that leg against the slide's damping, until the safety system's blocking
    valves trap the oil and lock it (:mod:`bench.safety`).

``position-sensor``
    One leg's length transducer fails (Moog fault list: feedback failure): its reading
    freezes at its value at the onset (``sensor_mode = "freeze"``), drifts at
    ``direction · sensor_drift_m_s`` (``"drift"``) or jumps by ``direction · sensor_jump_m``
    (``"jump"``). The servo closes its loop on the wrong reading, so it drives the leg
    until the reading agrees with the command: the real leg departs by minus the error
    (a frozen reading opens the loop: the servo pushes with a force set by the command
    alone). On the bench the servo's force law kp (s − L) − kv L̇ gets the bias −kp e of
    the reading's error e = reading − L (:func:`sensor_error_m`); the safety system sees
    the wrong reading too (:func:`sensor_readings`), and catches the fault from the
    platform's motion (:mod:`bench.safety`, the ``platform_tracking`` monitor).
``supply-loss``
    The hydraulic supply (or the electrical power of the pump and the servo amplifiers)
    fails for all legs at once: the emergency-stop case. Every servo's force falls to
    ``residual_force_fraction`` at the onset and the supply pressure to the same
    fraction (:func:`supply_pressure_fraction`, read by the safety system's pressure
    monitor). The ``leg`` field is not used (0).
``double``
    Two simultaneous single-leg faults on two different legs, declared in
    ``components`` (each a runaway, valve-0, loss-of-pressure or position-sensor fault
    with the double's onset); ``leg`` is the first component's leg.
    :func:`sample_double_faults` draws pairs.

The host's command faults (:data:`COMMAND_FAULT_TYPES`: ``command-loss``, ``command-spike``,
``command-nan``, ``command-range``) corrupt the stream of frames the simulator's host sends
the base, not an actuator: :mod:`bench.host_commands` models them. Their ``leg`` is not used
(0).

Once the safety system has isolated a faulted leg, the fault no longer acts on it: the
blocking valves cut the faulty valve (or the lost supply) off from the cylinder, and the
locked cylinder no longer needs the transducer. A failed transducer still reads wrong
(:meth:`FaultHook.length_readings`): the safety system sees it disagree with the platform
pose sensor.

References: Moog 6DOF2000E fault list (ACT_RUNAWAY, ENVELOPE, TORQUE_MON); Merritt,
*Hydraulic Control Systems* (1967), ch. 5, for the null and the null-bias flow of a
servo valve.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Collection
from dataclasses import dataclass

import numpy as np
from cuebench.bench.physics import BenchPhysics
from cuebench.bench.scenario import Hook
from cuebench.models.names import LEG_COUNT
from cuebench.pilot.parameter_files import load_parameters
from cuebench.pilot.validation import (
    InputError,
    require_finite,
    require_non_negative,
    require_range,
)

__all__ = [
    "COMMAND_FAULT_TYPES",
    "COMMAND_VALUES",
    "FAULT_TYPES",
    "LEG_FAULT_TYPES",
    "SENSOR_MODES",
    "SYSTEM_FAULT_TYPES",
    "Fault",
    "FaultError",
    "FaultHook",
    "FaultList",
    "actuator_pressure_fractions",
    "components",
    "faulted_legs",
    "faulted_velocity_commands",
    "force_scales",
    "load_faults",
    "parse_fault_types",
    "parse_legs",
    "sample_double_faults",
    "sensor_error_m",
    "sensor_readings",
    "supply_pressure_fraction",
]

#: The faults of one leg (and the components of a ``double``).
LEG_FAULT_TYPES: tuple[str, ...] = ("runaway", "valve-0", "loss-of-pressure", "position-sensor")
#: The faults of the host's command stream (:mod:`bench.host_commands`).
COMMAND_FAULT_TYPES: tuple[str, ...] = ("command-loss", "command-spike", "command-nan",
                                        "command-range")
#: The fault types the bench can inject.
FAULT_TYPES: tuple[str, ...] = (*LEG_FAULT_TYPES[:3], "position-sensor", "supply-loss", "double",
                                *COMMAND_FAULT_TYPES)
#: The faults of the whole base, with no leg of their own.
SYSTEM_FAULT_TYPES: tuple[str, ...] = ("supply-loss", *COMMAND_FAULT_TYPES)
#: How a failed length transducer reads.
SENSOR_MODES: tuple[str, ...] = ("freeze", "drift", "jump")
#: The value of a ``command-nan`` frame.
COMMAND_VALUES: tuple[str, ...] = ("nan", "inf", "-inf")


class FaultError(InputError):
    """A fault declaration that is not allowed: unknown type, bad leg, bad time."""


@dataclass(frozen=True)
class Fault:
    """One actuator fault, from its onset to the end of the run.

    Parameters
    ----------
    type : str
        One of :data:`FAULT_TYPES`.
    leg : int
        Index of the faulted leg, 0–5.
    time_s : float
        Onset time [s], on the run's clock (0 is the start of the run).
    direction : int
        +1 extends the leg, −1 retracts it (runaway drive, valve-0 creep).
    creep_velocity_m_s : float
        Valve-0 null-bias creep speed [m/s]; 0 is a perfect lock. The default of
        1 mm/s is a null bias of about 1 % of a 0.1 m/s-per-full-current valve.
    residual_force_fraction : float
        Loss of pressure and supply loss: the fraction of the servo force (and of the
        supply pressure) that remains, in [0, 1).
    sensor_mode : str
        Position-sensor fault: one of :data:`SENSOR_MODES`.
    sensor_drift_m_s : float
        Drift rate of a drifting reading [m/s]: 0.05 m/s, a failing wiper or a lost
        reference that walks a tenth of the rated velocity.
    sensor_jump_m : float
        Step of a jumping reading [m]: 20 mm, a tenth of the stroke (a lost count, a
        broken wire).
    command_jump_m : float
        Command spike: the step of the host's heave command in one frame [m], up for
        ``direction`` +1. 30 mm: six times what a leg can travel in a 10 ms frame at its
        0.5 m/s rating, and beyond the 12 mm uncommanded-motion limit.
    command_excess_m : float
        Command range: how far beyond the end of its stroke the out-of-range command puts
        a leg [m] (+1: beyond the top, −1: below the bottom). 20 mm, twice the cushion's
        travel.
    command_value : str
        Command NaN: the value of the bad frame, one of :data:`COMMAND_VALUES`.
    components : tuple of Fault
        The two single-leg faults of a ``double``; empty otherwise.
    """

    type: str
    leg: int
    time_s: float
    direction: int = 1
    creep_velocity_m_s: float = 0.001
    residual_force_fraction: float = 0.0
    sensor_mode: str = "drift"
    sensor_drift_m_s: float = 0.05
    sensor_jump_m: float = 0.02
    command_jump_m: float = 0.03
    command_excess_m: float = 0.02
    command_value: str = "nan"
    components: tuple[Fault, ...] = ()

    def __post_init__(self) -> None:
        if self.type not in FAULT_TYPES:
            raise FaultError(
                f"fault type must be one of {', '.join(FAULT_TYPES)} (got {self.type!r})"
            )
        if isinstance(self.leg, bool) or not isinstance(self.leg, int | np.integer):
            raise FaultError(f"leg must be an integer in [0, 5] (got {self.leg!r})")
        if not 0 <= self.leg < LEG_COUNT:
            raise FaultError(f"leg must be in [0, 5] (got {self.leg})")
        require_non_negative("time_s", self.time_s, FaultError)
        if self.direction not in (-1, 1) or isinstance(self.direction, bool):
            raise FaultError(f"direction must be +1 or -1 (got {self.direction!r})")
        require_range("creep_velocity_m_s", self.creep_velocity_m_s, 0.0, 0.05, error=FaultError)
        require_range(
            "residual_force_fraction",
            self.residual_force_fraction,
            0.0,
            1.0,
            open_high=True,
            error=FaultError,
        )
        if self.sensor_mode not in SENSOR_MODES:
            raise FaultError(f"sensor_mode must be one of {', '.join(SENSOR_MODES)} "
                             f"(got {self.sensor_mode!r})")
        require_range("sensor_drift_m_s", self.sensor_drift_m_s, 0.0, 1.0, open_low=True,
                      error=FaultError)
        require_range("sensor_jump_m", self.sensor_jump_m, 0.0, 0.2, open_low=True,
                      error=FaultError)
        require_range("command_jump_m", self.command_jump_m, 0.0, 0.5, open_low=True,
                      error=FaultError)
        require_range("command_excess_m", self.command_excess_m, 0.0, 0.5, open_low=True,
                      error=FaultError)
        if self.command_value not in COMMAND_VALUES:
            raise FaultError(f"command_value must be one of {', '.join(COMMAND_VALUES)} "
                             f"(got {self.command_value!r})")
        self._check_components()

    def _check_components(self) -> None:
        if self.type != "double":
            if self.components:
                raise FaultError(f"components are for a double fault (type {self.type!r})")
            return
        parts = self.components
        if len(parts) != 2 or not all(isinstance(part, Fault) for part in parts):
            raise FaultError(f"a double fault has exactly 2 components (got {len(parts)})")
        for part in parts:
            if part.type not in LEG_FAULT_TYPES:
                raise FaultError(f"a double fault's components must be of type "
                                 f"{', '.join(LEG_FAULT_TYPES)} (got {part.type!r})")
            if part.time_s != self.time_s:
                raise FaultError(f"a double fault's components set in with it: time_s "
                                 f"{part.time_s:g} s must be {self.time_s:g} s")
        if parts[0].leg == parts[1].leg:
            raise FaultError(f"a double fault's components must be on two legs "
                             f"(both on leg {parts[0].leg})")
        if self.leg != parts[0].leg:
            raise FaultError(f"a double fault's leg is its first component's "
                             f"({parts[0].leg}, got {self.leg})")

    @property
    def label(self) -> str:
        """Type, legs and directions: ``runaway-leg3+``, ``double-runaway-leg0+-valve-0-leg3-``,
        ``command-spike+``."""
        if self.type in ("supply-loss", "command-loss"):
            return f"{self.type}-all"
        if self.type == "command-nan":
            return f"command-{self.command_value}"
        if self.type in COMMAND_FAULT_TYPES:
            return f"{self.type}{'+' if self.direction > 0 else '-'}"
        if self.type == "double":
            return "double-" + "-".join(part.label for part in self.components)
        sign = "+" if self.direction > 0 else "-"
        mode = f"-{self.sensor_mode}" if self.type == "position-sensor" else ""
        return f"{self.type}-leg{self.leg}{sign}{mode}"

    @property
    def name(self) -> str:
        """A short unique label, e.g. ``runaway-leg3+@1.50s``."""
        return f"{self.label}@{self.time_s:.2f}s"

    def check_within(self, duration_s: float) -> Fault:
        """Return the fault if its onset lies inside a run of ``duration_s``, else raise."""
        duration_s = require_finite("run duration", duration_s, FaultError)
        if not self.time_s < duration_s:
            raise FaultError(
                f"fault time_s must be in [0, {duration_s:g}) s, inside the run "
                f"(got {self.time_s:g})"
            )
        return self

    def at(self, time_s: float) -> Fault:
        """The same fault with its onset moved to ``time_s``."""
        parts = tuple(part.at(time_s) for part in self.components)
        return dataclasses.replace(self, time_s=time_s, components=parts)

    def is_active(self, time_s: float) -> bool:
        """True once the fault has set in."""
        return time_s >= self.time_s


@dataclass(frozen=True)
class FaultList:
    """A file of faults: ``faults = [{type = "runaway", leg = 0, time_s = 1.0}, …]``."""

    faults: tuple[Fault, ...]


def load_faults(path: str | os.PathLike[str]) -> tuple[Fault, ...]:
    """Read a :class:`FaultList` from a JSON or TOML file; return its faults."""
    return load_parameters(FaultList, path).faults


def components(fault: Fault) -> tuple[Fault, ...]:
    """The single faults that make up ``fault``: its components for a double, else itself."""
    return fault.components if fault.type == "double" else (fault,)


def faulted_legs(fault: Fault) -> tuple[int, ...]:
    """The legs the fault acts on: all six for a supply loss, none for a command fault."""
    if fault.type == "supply-loss":
        return tuple(range(LEG_COUNT))
    if fault.type in COMMAND_FAULT_TYPES:
        return ()
    return tuple(part.leg for part in components(fault))


def force_scales(fault: Fault) -> dict[int, float]:
    """The servo force scale of each leg that loses pressure at the onset: leg → fraction."""
    if fault.type == "supply-loss":
        return dict.fromkeys(range(LEG_COUNT), fault.residual_force_fraction)
    return {part.leg: part.residual_force_fraction for part in components(fault)
            if part.type == "loss-of-pressure"}


def supply_pressure_fraction(fault: Fault, time_s: float) -> float:
    """The supply pressure as a fraction of nominal at ``time_s`` (1 unless a supply loss)."""
    if fault.type == "supply-loss" and fault.is_active(time_s):
        return fault.residual_force_fraction
    return 1.0


def actuator_pressure_fractions(fault: Fault, time_s: float) -> np.ndarray:
    """The supply pressure at each actuator (6,), as a fraction of nominal, at ``time_s``.

    1 except, once the fault is active, at a leg that loses pressure (and at every leg
    after a supply loss): ``residual_force_fraction`` there. What the actuators' own
    pressure transducers read (a hydraulic motion base measures each actuator's chamber
    pressures, for its pressure-feedback loop and its load monitoring).
    """
    out = np.ones(LEG_COUNT)
    if fault.is_active(time_s):
        for leg, scale in force_scales(fault).items():
            out[leg] = scale
    return out


def sensor_error_m(fault: Fault, time_s: float, length_m: float, frozen_m: float) -> float:
    """Error of a failed length transducer, reading − true length [m] (0 before the onset).

    ``length_m`` is the leg's true length now, ``frozen_m`` its length at the onset (what a
    frozen reading shows).
    """
    if fault.type != "position-sensor" or not fault.is_active(time_s):
        return 0.0
    if fault.sensor_mode == "freeze":
        return frozen_m - length_m
    if fault.sensor_mode == "drift":
        return fault.direction * fault.sensor_drift_m_s * (time_s - fault.time_s)
    return fault.direction * fault.sensor_jump_m


def sensor_readings(fault: Fault, time_s: float, lengths_m: np.ndarray,
                    frozen_m: np.ndarray) -> np.ndarray:
    """The leg lengths the controller reads (6,) [m]: true ones, but a failed transducer's.

    ``frozen_m`` (6,) are the legs' lengths at the onset. A failed transducer reads wrong
    whether or not its leg is isolated: the blocking valves do not mend it.
    """
    out = np.array(lengths_m, dtype=np.float64, copy=True)
    for part in components(fault):
        out[part.leg] += sensor_error_m(part, time_s, out[part.leg], frozen_m[part.leg])
    return out


def sample_double_faults(time_s: float, seed: int = 0,
                         legs: Collection[int] = tuple(range(LEG_COUNT)),
                         types: Collection[str] = LEG_FAULT_TYPES) -> tuple[Fault, ...]:
    """Double faults that cover every leg in ``legs``: a random pairing, random types.

    The legs are shuffled and paired (an odd one out is paired with a random other), each
    pair gets two component types drawn from ``types`` and random directions and sensor
    modes. Same seed, same faults.
    """
    rng = np.random.default_rng(seed)
    order = [int(leg) for leg in rng.permutation(sorted(legs))]
    if len(order) < 2:
        raise FaultError("a double fault needs at least two legs")
    if len(order) % 2:
        order.append(int(rng.choice([leg for leg in order[:-1]])))
    faults = []
    for first, second in zip(order[::2], order[1::2], strict=True):
        parts = tuple(
            Fault(str(rng.choice(sorted(types))), leg, time_s,
                  direction=int(rng.choice([-1, 1])),
                  sensor_mode=str(rng.choice(SENSOR_MODES)))
            for leg in (first, second))
        faults.append(Fault("double", first, time_s, components=parts))
    return tuple(faults)


def faulted_velocity_commands(
    fault: Fault, time_s: float, commands_m_s: np.ndarray, velocity_rating_m_s: float,
    isolated: Collection[int] = (),
) -> np.ndarray:
    """The leg velocity commands the servos actually obey under ``fault``.

    Parameters
    ----------
    fault : Fault
        The fault.
    time_s : float
        Run time [s].
    commands_m_s : array (6,)
        What the controller commands [m/s].
    velocity_rating_m_s : float
        The actuator's rated (maximum) velocity [m/s]: the runaway speed.

    isolated : collection of int
        Legs whose blocking valves have closed: their faults no longer act.

    Returns
    -------
    array (6,)
        A copy of ``commands_m_s`` with the faulted legs (each component of a double)
        overridden once the fault is active: ``±v_rating`` for a runaway, ``±creep`` for
        a valve-0. Loss of pressure, supply loss and a position-sensor fault leave the
        command alone (they act on the force).
    """
    out = np.array(commands_m_s, dtype=np.float64, copy=True)
    for part in components(fault):
        if not part.is_active(time_s) or part.leg in isolated:
            continue
        if part.type == "runaway":
            out[part.leg] = part.direction * velocity_rating_m_s
        elif part.type == "valve-0":
            out[part.leg] = part.direction * part.creep_velocity_m_s
    return out


def parse_fault_types(text: str) -> tuple[str, ...]:
    """Parse a comma-separated list of fault types (command line)."""
    types = tuple(item.strip() for item in text.split(",") if item.strip())
    if not types:
        raise FaultError("--types must name at least one fault type")
    for item in types:
        if item not in FAULT_TYPES:
            raise FaultError(
                f"unknown fault type {item!r} (allowed: {', '.join(FAULT_TYPES)})"
            )
    return types


def parse_legs(text: str) -> tuple[int, ...]:
    """Parse a comma-separated list of leg indices 0–5 (command line)."""
    legs = []
    for item in (part.strip() for part in text.split(",")):
        if not item:
            continue
        try:
            leg = int(item)
        except ValueError:
            raise FaultError(f"leg index must be an integer in [0, 5] (got {item!r})") from None
        if not 0 <= leg < LEG_COUNT:
            raise FaultError(f"leg index must be in [0, 5] (got {leg})")
        legs.append(leg)
    if not legs:
        raise FaultError("--legs must name at least one leg")
    return tuple(dict.fromkeys(legs))


class FaultHook(Hook):
    """Injects the fault after the controller has set the commands (see bench.faults).

    Once the safety system has isolated a faulted leg (``isolated`` holds it), the faulty
    valve, supply or transducer is cut off from the cylinder and the fault no longer acts
    on it. :meth:`length_readings`, :meth:`supply_pressure` and :meth:`actuator_pressures`
    are what the safety system's sensors read.
    """

    def __init__(self, fault: Fault, isolated: set[int]) -> None:
        self.fault = fault
        self.isolated = isolated
        self.onset_logged = False
        self.frozen_m = np.zeros(LEG_COUNT)
        # What the sensors read depends on the time alone (and the lengths and frozen
        # readings, which change only with it): kept, as the safety system reads them twice
        # a period.
        self._readings: tuple[float, np.ndarray] | None = None
        self._pressures = (np.ones(LEG_COUNT), actuator_pressure_fractions(fault, fault.time_s))
        for pressures in self._pressures:
            pressures.setflags(write=False)

    def before_step(self, physics: BenchPhysics) -> None:
        fault, now = self.fault, physics.time_s + 1e-9
        if not fault.is_active(now) or set(faulted_legs(fault)) <= self.isolated:
            return
        if not self.onset_logged:
            self.onset_logged = True
            physics.record_event("fault", f"{fault.name} sets in")
            self.frozen_m = physics.leg_lengths_m().copy()
            self._readings = None
            for leg, scale in force_scales(fault).items():
                physics.set_actuator_force_scale(leg, scale)
        for part in components(fault):
            if part.type == "position-sensor" and part.leg not in self.isolated:
                length = float(physics.leg_lengths_m()[part.leg])
                physics.set_length_feedback_error(
                    part.leg, sensor_error_m(part, now, length, self.frozen_m[part.leg]))
        commands = faulted_velocity_commands(
            fault, now, physics.velocity_commands_m_s(), physics.velocity_rating_m_s,
            self.isolated,
        )
        physics.set_leg_velocity_commands(commands)

    def length_readings(self, physics: BenchPhysics) -> np.ndarray:
        """The leg lengths the controller's transducers read now (6,) [m]: a failed
        transducer reads wrong, isolated or not."""
        now = physics.time_s
        if self._readings is None or self._readings[0] != now:
            self._readings = (now, sensor_readings(self.fault, now - physics.timestep_s + 1e-9,
                                                   physics.leg_lengths_m(), self.frozen_m))
        return self._readings[1].copy()

    def supply_pressure(self, physics: BenchPhysics) -> float:
        """The supply pressure over its nominal value."""
        return supply_pressure_fraction(self.fault, physics.time_s - physics.timestep_s + 1e-9)

    def actuator_pressures(self, physics: BenchPhysics) -> np.ndarray:
        """The supply pressure at each actuator over its nominal value (6,), read-only."""
        return self._pressures[self.fault.is_active(physics.time_s - physics.timestep_s + 1e-9)]
