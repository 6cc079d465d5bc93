"""The one JSBSim wrapper: set-up, trim, linearisation and flight, quiet and in SI units.

Every use of JSBSim in cuebench goes through :class:`JsbsimFdm` (``import
jsbsim`` appears nowhere else): :mod:`pilot.jsbsim_trim` trims with it,
:mod:`pilot.jsbsim_model` linearises with it, :mod:`pilot.maneuver_scaling` probes
the controls with it and :mod:`pilot.flight_generation` flies it. Inside, JSBSim's
units (ft, slug, lbf); outside, SI (:mod:`pilot.units`).

**Set-up** (:meth:`JsbsimFdm.initialise`), as JSBSim's own scripts do it
(``scripts/*.xml`` of the JSBSim package) and its FGPiston, FGTurbine and
FGTurboProp engine models need it:

1. the initial condition: height above ground, true airspeed, angle of attack,
   flight-path angle 0, wings level, heading north, no rates;
2. the configuration for the flight condition, airborne and clean: a
   retractable gear up, flaps up; fuel frozen (``propulsion/fuel_freeze``) so
   the weight and balance of the trim hold through a flight;
3. each engine started the way its type needs: a piston with the mixture full
   rich and both magnetos on, a turbine or turboprop with the fuel cut-off
   open, every engine with the starter on and ``propulsion/set-running``;
4. ``run_ic()`` a second time with the engines running: trimming straight after
   starting them leaves their state wrong, and the trim then lands on one
   airspeed whatever the throttle.

Also, with a constant-speed propeller, its rpm lever full forward (``fcs/advance-cmd-norm``
1, as for climb and maneuvering), and FlightGear's throttle properties
(``/controls/engines/engine[i]/throttle``), where the aircraft's systems read them,
follow cuebench's throttle.

**Quiet.** JSBSim's console (its log records: banners, trim reports, XML
warnings) never reaches the terminal: a :class:`jsbsim.FGLogger` of this module
writes it to the file of :func:`jsbsim_log`, or drops it; the last records are
kept to explain a failure. The aircraft's input sockets (``<input port=…>``, the
737's) are disabled: cuebench is JSBSim's only input; so are its output files
(``<output>``, the B-17's and c172x's CSV in the working folder). Some aircraft systems
read FlightGear's own properties (the Fokker 100 reads
``/sim/model/pushback/position-norm``); a property that JSBSim finds missing is
created at 0 (the aircraft at rest on FlightGear's side) and named in
:attr:`JsbsimFdm.created_properties`, except FlightGear's copies of JSBSim's own engine
outputs (``/engines/engine[i]/mp-inhg``, ``rpm``, ``n1``…, :data:`_FLIGHTGEAR_ENGINE_OUTPUTS`),
which FlightGear's JSBSim interface writes after every step: an aircraft's systems that
read them get JSBSim's value, copied before each step (the P-51D's Merlin boost regulator
reads the manifold pressure so; at a constant 0 it opens the throttle to 81 inHg at idle).

**Holding the airframe** (:meth:`JsbsimFdm.frozen`): JSBSim's integrators set to
none hold the aircraft's state while its forces, engines and control systems run on;
:mod:`pilot.jsbsim_trim` settles the engines so and trims on the held airframe
(:meth:`JsbsimFdm.held_accelerations`). Measured here on the DHC-6 at 53 m/s: the
airspeed and height held to 1e-12 over 2 s while its turboprops spooled from idle
(60 % N1) to 94 %.

**Linearisation** (:meth:`JsbsimFdm.linear_system`): ``jsbsim.FGLinearization``
at the current (trimmed) state.

Examples
--------
>>> fdm = JsbsimFdm("c172p")  # doctest: +SKIP
>>> fdm.initialise(Condition(300.0, 55.0, throttle_norm=0.6))  # doctest: +SKIP
>>> fdm.read().airspeed_m_s  # doctest: +SKIP
55.0
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import re
import tempfile
import threading
import xml.etree.ElementTree as ET
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import jsbsim
import numpy as np
from cuebench.pilot.units import KG_PER_SLUG, M_PER_FT, N_PER_LBF
from cuebench.pilot.validation import InputError

__all__ = [
    "ENGINE_TYPES",
    "JSBSIM_VERSION",
    "Condition",
    "FlightState",
    "JsbsimFdm",
    "JsbsimModelError",
    "LinearSystem",
    "aircraft_folder",
    "aircraft_names",
    "engine_types",
    "jsbsim_log",
    "surface_properties",
]

JSBSIM_VERSION: str = jsbsim.__version__
#: Engine types of JSBSim (the root element of an engine file, less ``_engine``).
ENGINE_TYPES = ("piston", "turbine", "turboprop", "rocket", "electric")
_MISSING_PROPERTY = re.compile(r"[Pp]roperty (\S+) does not exist")


class JsbsimModelError(InputError):
    """A JSBSim model that does not exist, will not trim, or departs from its trim."""


# --------------------------------------------------------------------------------------
# JSBSim's console
# --------------------------------------------------------------------------------------


class _Console(jsbsim.FGLogger):
    """JSBSim's log records: to the stream of :func:`jsbsim_log`, and the last ones kept."""

    def __init__(self) -> None:
        super().__init__()
        self.stream: TextIO | None = None
        self.recent: deque[str] = deque(maxlen=400)
        self._parts: list[str] = []

    def set_level(self, level) -> None:
        self._parts = []

    def file_location(self, filename: str, line: int) -> None:
        self._parts.append(f"{filename}:{line}: ")

    def message(self, message: str) -> None:
        self._parts.append(message)

    def format(self, format) -> None:
        pass

    def flush(self) -> None:
        text = "".join(self._parts)
        self._parts = []
        if not text:
            return
        self.recent.extend(text.splitlines())
        if self.stream is not None:
            self.stream.write(text if text.endswith("\n") else text + "\n")


_THREAD = threading.local()


def _console() -> _Console:
    """This thread's console, installed as JSBSim's logger (JSBSim's logger is per thread)."""
    console = getattr(_THREAD, "console", None)
    if console is None:
        console = _THREAD.console = _Console()
        jsbsim.set_logger(console)
    return console


@contextlib.contextmanager
def jsbsim_log(target: str | os.PathLike[str] | TextIO | None) -> Iterator[TextIO | None]:
    """Send JSBSim's console, in this thread, to ``target`` for the block.

    ``target``: a file path (appended to; its folder is created), an open text stream
    (e.g. an ``io.StringIO`` that the caller writes out with its results), or None
    (dropped, the default outside any block).
    """
    console = _console()
    saved = console.stream
    with contextlib.ExitStack() as stack:
        if target is None or hasattr(target, "write"):
            stream = target
        else:
            path = Path(target)
            path.parent.mkdir(parents=True, exist_ok=True)
            stream = stack.enter_context(path.open("a", encoding="utf-8"))
        console.stream = stream
        try:
            yield stream
        finally:
            console.stream = saved


# --------------------------------------------------------------------------------------
# The library
# --------------------------------------------------------------------------------------


def _root() -> Path:
    return Path(jsbsim.get_default_root_dir())


def aircraft_names() -> list[str]:
    """The aircraft of the installed JSBSim package's ``aircraft/`` folder."""
    folder = _root() / "aircraft"
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.xml").exists())


def aircraft_folder(model: str) -> Path:
    """The folder of JSBSim's ``model``; :class:`JsbsimModelError` if there is none."""
    if model not in aircraft_names():
        raise JsbsimModelError(
            f"unknown JSBSim model {model!r} (JSBSim's aircraft are the folders of "
            f"{_root() / 'aircraft'})"
        )
    return _root() / "aircraft" / model


def engine_types(model: str) -> tuple[str, ...]:
    """The type of each engine of ``model`` (:data:`ENGINE_TYPES`), in JSBSim's order.

    Read from the aircraft's ``<propulsion>`` and each engine file's root element,
    found as JSBSim finds it: the aircraft's ``Engines/`` folder, then ``engine/``.
    """
    folder = aircraft_folder(model)
    root = ET.parse(folder / f"{model}.xml").getroot()
    types = []
    for engine in root.iter("engine"):
        name = engine.get("file")
        if name is None:
            continue
        for candidate in (folder / "Engines" / f"{name}.xml", _root() / "engine" / f"{name}.xml"):
            if candidate.exists():
                tag = ET.parse(candidate).getroot().tag
                types.append(tag.removesuffix("_engine"))
                break
        else:
            raise JsbsimModelError(f"{model}: engine file {name!r} not found")
    return tuple(types)


def _flightgear_source(name: str) -> str | None:
    """JSBSim's property that FlightGear copies into ``name``, or None.

    Examples
    --------
    >>> _flightgear_source("/engines/engine/mp-inhg")
    'propulsion/engine[0]/map-inhg'
    >>> _flightgear_source("/engines/engine[1]/thruster/rpm")
    'propulsion/engine[1]/propeller-rpm'
    >>> _flightgear_source("/sim/model/pushback/position-norm") is None
    True
    """
    match = _FLIGHTGEAR_ENGINE.match(name)
    if match is None:
        return None
    source = dict(_FLIGHTGEAR_ENGINE_OUTPUTS).get(match.group(2))
    return None if source is None else f"propulsion/engine[{match.group(1) or 0}]/{source}"


#: Each axis's surface position: its angle [rad], or its normalised position [1].
_SURFACES = {"pitch": ("fcs/elevator-pos-rad", "fcs/elevator-pos-norm"),
             "roll": ("fcs/left-aileron-pos-rad", "fcs/left-aileron-pos-norm")}


@functools.lru_cache(maxsize=64)
def surface_properties(model: str) -> dict[str, str]:
    """The property of each axis's surface position (pitch, roll) that ``model``'s FCS writes.

    The angle (``fcs/elevator-pos-rad``, ``fcs/left-aileron-pos-rad``), unless no
    ``<output>`` of the aircraft's files writes it and one writes the normalised position:
    the T-38's FCS writes only ``fcs/*-pos-norm`` (its aerodynamics read those), and its
    angle properties stay 0. The pilot's commands do not depend on the unit (the control
    power is measured per unit of the same range: :mod:`pilot.flight_generation`).
    """
    outputs: set[str] = set()
    for path in aircraft_folder(model).rglob("*.xml"):
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError:
            continue
        outputs.update(element.text.strip() for element in root.iter("output") if element.text)
    return {axis: norm if angle not in outputs and norm in outputs else angle
            for axis, (angle, norm) in _SURFACES.items()}


# --------------------------------------------------------------------------------------
# One instance
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FlightState:
    """What the pilot and the flight record see of the aircraft at one instant (SI, body axes).

    Parameters
    ----------
    t_s : float
        Simulation time [s].
    height_m : float
        CG height above ground [m].
    climb_rate_m_s, airspeed_m_s : float
        Rate of climb and true airspeed [m/s].
    alpha_rad : float
        Angle of attack [rad].
    attitude_rad : (φ, θ, ψ)
        Euler angles 3-2-1 [rad]; ψ in [0, 2π) as JSBSim gives it.
    rate_rad_s : (p, q, r)
        Body angular rates [rad/s].
    angular_acceleration_rad_s2 : (ṗ, q̇, ṙ)
        Body angular accelerations [rad/s²].
    pilot_specific_force_m_s2 : (f_x, f_y, f_z)
        Specific force at the pilot's station (JSBSim ``accelerations/a-pilot-*``) [m/s²].
    load_factor : float
        Normal load factor n_z (1 in level flight) [1].
    pitch_surface_rad, roll_surface_rad : float
        Elevator and left-aileron positions [rad]; the normalised positions [1] for an
        aircraft whose FCS writes no angle (:func:`surface_properties`: the T-38).
    ground_contact : bool
        Weight on wheels, or any force from the gear or structure contacts.
    """

    t_s: float
    height_m: float
    climb_rate_m_s: float
    airspeed_m_s: float
    alpha_rad: float
    attitude_rad: tuple[float, float, float]
    rate_rad_s: tuple[float, float, float]
    angular_acceleration_rad_s2: tuple[float, float, float]
    pilot_specific_force_m_s2: tuple[float, float, float]
    load_factor: float
    pitch_surface_rad: float
    roll_surface_rad: float
    ground_contact: bool


@dataclass(frozen=True)
class Condition:
    """A steady flight condition: the initial condition and the commands that hold it.

    Parameters
    ----------
    altitude_m : float
        CG height above ground [m].
    airspeed_m_s : float
        True airspeed [m/s].
    alpha_rad, gamma_rad, phi_rad : float
        Angle of attack, flight-path angle (0: level; < 0: descending) and bank [rad];
        heading north, no sideslip, no rates.
    pitch_command_norm, roll_command_norm, yaw_command_norm : float
        Normalised elevator, aileron and rudder commands [−1, 1].
    throttle_norm : float, optional
        Every engine's throttle [0, 1]; None: leave the throttles as they are.
    """

    altitude_m: float
    airspeed_m_s: float
    alpha_rad: float = 0.0
    gamma_rad: float = 0.0
    phi_rad: float = 0.0
    pitch_command_norm: float = 0.0
    roll_command_norm: float = 0.0
    yaw_command_norm: float = 0.0
    throttle_norm: float | None = None


@dataclass(frozen=True)
class LinearSystem:
    """JSBSim's linearisation ẋ = A x + B u at the current state (JSBSim's units).

    ``states`` and ``inputs`` are JSBSim's names (``Vt``, ``Alpha``, …; ``DeCmd``, …).
    """

    a: np.ndarray
    b: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]


#: JSBSim's integrators of the airframe's state (0: none, the state held).
_INTEGRATORS = tuple(f"simulation/integrator/{kind}/{frame}" for kind in ("rate", "position")
                     for frame in ("rotational", "translational"))
#: JSBSim's normalised rudder command.
_YAW_COMMAND = "fcs/rudder-cmd-norm"
#: Configuration for airborne flight: (property, value), each set where it exists.
_CLEAN = (("gear/gear-cmd-norm", 0.0), ("gear/gear-pos-norm", 0.0),
          ("fcs/flap-cmd-norm", 0.0), ("fcs/flap-pos-norm", 0.0))
#: FlightGear's copies of each engine's outputs (``/engines/engine[i]/NAME``, written by
#: FlightGear's JSBSim interface after each step) and JSBSim's property of each.
_FLIGHTGEAR_ENGINE_OUTPUTS = (("mp-inhg", "map-inhg"), ("rpm", "engine-rpm"), ("n1", "n1"),
                              ("n2", "n2"), ("thruster/rpm", "propeller-rpm"),
                              ("oil-temperature-degf", "oil-temperature-degF"),
                              ("cht-degf", "cht-degF"), ("egt-degf", "egt-degF"))
_FLIGHTGEAR_ENGINE = re.compile(r"^/engines/engine(?:\[(\d+)\])?/(.+)$")
#: What each engine type needs to run (JSBSim's FGPiston, FGTurbine, FGTurboProp).
_ENGINE_START = {
    "piston": (("propulsion/magneto_cmd", 3.0), ("propulsion/starter_cmd", 1.0)),
    "turbine": (("propulsion/cutoff_cmd", 0.0), ("propulsion/starter_cmd", 1.0)),
    "turboprop": (("propulsion/cutoff_cmd", 0.0), ("propulsion/starter_cmd", 1.0)),
}


class JsbsimFdm:
    """One quiet JSBSim instance of ``model`` (:mod:`pilot.jsbsim_fdm`), SI in and out.

    A fresh instance for each trim: ``run_ic`` does not reset the engines' state, so
    a reused instance keeps the previous trim's engine.

    Parameters
    ----------
    model : str
        JSBSim aircraft name (a folder of JSBSim's ``aircraft/``).
    dt_s : float
        Integration time step [s] (JSBSim's default 1/120 s).
    pitch_command, roll_command : str
        JSBSim properties of the normalised pitch and roll commands.
    """

    def __init__(self, model: str, dt_s: float = 1.0 / 120.0, *,
                 pitch_command: str = "fcs/elevator-cmd-norm",
                 roll_command: str = "fcs/aileron-cmd-norm") -> None:
        aircraft_folder(model)  # unknown model: one line
        self.console = _console()
        jsbsim.FGJSBBase().debug_lvl = 0  # no start-up banner
        self.model = model
        self.pitch_command = pitch_command
        self.roll_command = roll_command
        self.created_properties: list[str] = []
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        # The aircraft's own <output> files (the B-17's JSBoutB17.csv) open as it loads,
        # with their header: in a scratch folder, not the working one; then disabled.
        with tempfile.TemporaryDirectory(prefix="cuebench-jsbsim-") as scratch:
            fdm.set_output_path(scratch)
            try:
                loaded = fdm.load_model(model)
            except jsbsim.BaseError as err:
                raise JsbsimModelError(f"{model}: JSBSim cannot load it ({err})") from None
            if not loaded:
                raise JsbsimModelError(f"{model}: JSBSim cannot load it "
                                       f"({self._last_record()})")
            fdm.disable_input()
            fdm.disable_output()
        fdm.set_dt(dt_s)
        self._dt_s = dt_s
        self.fdm = fdm
        self.engine_types = engine_types(model)
        self.surfaces = surface_properties(model)
        self._manager = fdm.get_property_manager()
        # FlightGear's copies that the aircraft's systems declare (the P-51D's)
        self._mirrors = [(copy, source) for engine in range(self.engine_count)
                         for name, _ in _FLIGHTGEAR_ENGINE_OUTPUTS
                         if self.has(copy := f"/engines/engine[{engine}]/{name}")
                         and self.has(source := _flightgear_source(copy))]

    # -- properties ------------------------------------------------------------------

    def has(self, name: str) -> bool:
        """Whether the property ``name`` exists."""
        return bool(self._manager.hasNode(name))

    def get(self, name: str, default: float = 0.0) -> float:
        """The property ``name`` (JSBSim's units), or ``default`` if it does not exist."""
        return float(self.fdm[name]) if self.has(name) else default

    def set(self, name: str, value: float) -> None:
        """Set the property ``name`` (JSBSim's units)."""
        self.fdm[name] = float(value)

    def _set_existing(self, settings) -> None:
        for name, value in settings:
            if self.has(name):
                self.fdm[name] = value

    def _last_record(self) -> str:
        return self.console.recent[-1].strip() if self.console.recent else "no message"

    # -- set-up ----------------------------------------------------------------------

    @property
    def dt_s(self) -> float:
        """Integration time step [s]."""
        return self._dt_s

    @property
    def engine_count(self) -> int:
        return len(self.engine_types)

    def run_ic(self) -> None:
        """``run_ic()``; properties that the aircraft's systems miss are created at 0."""
        for _ in range(16):
            try:
                if not self.fdm.run_ic():
                    raise JsbsimModelError(f"{self.model}: JSBSim cannot initialise the flight "
                                           f"({self._last_record()})")
                return
            except jsbsim.BaseError as err:
                self.fdm.set_dt(self._dt_s)  # run_ic stopped with the integration suspended
                missing = _MISSING_PROPERTY.search(str(err))
                if missing is None:
                    raise JsbsimModelError(f"{self.model}: JSBSim cannot initialise the flight "
                                           f"({str(err).strip()})") from None
                self._create(missing.group(1))
        raise JsbsimModelError(f"{self.model}: JSBSim cannot initialise the flight (its systems "
                               f"miss the properties {', '.join(self.created_properties)})")

    def _create(self, name: str) -> None:
        """Create the missing property ``name``: at 0, or as a mirror of JSBSim's own
        engine output where it is FlightGear's copy of one (module docstring)."""
        source = _flightgear_source(name)
        if source is not None and self.has(source):
            self._mirrors.append((name, source))
            self.fdm[name] = self.fdm[source]
        else:
            self.fdm[name] = 0.0
        self.created_properties.append(name)

    def _run(self) -> None:
        """One JSBSim step, FlightGear's copies of the engine outputs updated first."""
        for copy, source in self._mirrors:
            self.fdm[copy] = self.fdm[source]
        self.fdm.run()

    def set_throttle(self, throttle_norm: float) -> None:
        """Every engine's throttle, and FlightGear's throttle where the aircraft reads it."""
        for engine in range(self.engine_count):
            self.fdm[f"fcs/throttle-cmd-norm[{engine}]"] = throttle_norm
            self._set_existing(((f"/controls/engines/engine[{engine}]/throttle", throttle_norm),))

    def set_condition(self, condition: Condition, beta_rad: float = 0.0,
                      rates_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        """Set ``condition`` as JSBSim's initial condition and commands (no ``run_ic``);
        ``beta_rad`` and the body rates (p, q, r) [rad/s] away from steady flight (a
        linearisation's steps)."""
        fdm = self.fdm
        fdm["ic/h-agl-ft"] = condition.altitude_m / M_PER_FT
        fdm["ic/vt-fps"] = condition.airspeed_m_s / M_PER_FT
        fdm["ic/alpha-rad"] = condition.alpha_rad
        fdm["ic/gamma-rad"] = condition.gamma_rad
        fdm["ic/phi-rad"] = condition.phi_rad
        fdm["ic/beta-rad"] = beta_rad
        fdm["ic/psi-true-rad"] = 0.0
        for rate, value in zip("pqr", rates_rad_s, strict=True):
            fdm[f"ic/{rate}-rad_sec"] = value
        fdm[self.pitch_command] = condition.pitch_command_norm
        fdm[self.roll_command] = condition.roll_command_norm
        self._set_existing(((_YAW_COMMAND, condition.yaw_command_norm),))
        if condition.throttle_norm is not None:
            self.set_throttle(condition.throttle_norm)

    def initialise(self, condition: Condition) -> None:
        """Set up ``condition``: clean, engines running (the module's set-up steps 1–4)."""
        self._set_existing(_CLEAN)
        self._set_existing((("propulsion/fuel_freeze", 1.0),) if self.engine_count else ())
        for engine, kind in enumerate(self.engine_types):
            self._set_existing(_ENGINE_START.get(kind, ()))
            if kind in ("piston", "turboprop"):  # a turboprop's condition lever
                self._set_existing(((f"fcs/mixture-cmd-norm[{engine}]", 1.0),))
            # a constant-speed propeller at its highest rpm, as for climb and maneuvering
            self._set_existing(((f"fcs/advance-cmd-norm[{engine}]", 1.0),))
        self.set_condition(condition)
        self.run_ic()
        if self.engine_count:
            self.fdm["propulsion/set-running"] = -1
            self.run_ic()  # again, with the engines running (module docstring, step 4)

    def restart(self, condition: Condition, **steps: float) -> None:
        """``condition`` again (``run_ic``); engines and control systems keep their state.

        ``steps``: ``beta_rad``, ``rates_rad_s`` of :meth:`set_condition`.

        ``run_ic`` keeps the state of JSBSim's piston and turbine engines, but sets each
        turboprop's N1 back to idle at the next step (FGTurboProp ends its trim phase
        so). Their N1 is put back after that step, taken with the airframe frozen.
        """
        self.set_condition(condition, **steps)
        turboprops = [i for i, kind in enumerate(self.engine_types) if kind == "turboprop"]
        spool = [self.fdm[f"propulsion/engine[{i}]/n1"] for i in turboprops]
        self.run_ic()
        if turboprops:
            with self.frozen():
                self._run()
            for engine, n1 in zip(turboprops, spool, strict=True):
                self.fdm[f"propulsion/engine[{engine}]/n1"] = n1

    @contextlib.contextmanager
    def frozen(self) -> Iterator[None]:
        """Hold the airframe still for the block: JSBSim's integrators off (type none), while
        the forces and accelerations, engines and control systems run on."""
        saved = [self.fdm[name] for name in _INTEGRATORS]
        for name in _INTEGRATORS:
            self.fdm[name] = 0
        try:
            yield
        finally:
            for name, value in zip(_INTEGRATORS, saved, strict=True):
                self.fdm[name] = value

    def steady_engines(self) -> None:
        """JSBSim's engine steady state (FGPropulsion::GetSteadyState) at the current state.

        It marches each engine alone with a 0.5 s step; for some engines (the B-17's,
        the c310's) that step is too long and lands far from the engine's real steady
        state, so :mod:`pilot.jsbsim_trim` checks it by time stepping.
        """
        if self.engine_count:
            self.fdm.get_propulsion().get_steady_state()

    def held_accelerations(self, alpha_rad: float, pitch_norm: float, roll_norm: float,
                           yaw_norm: float) -> np.ndarray:
        """Accelerations (as :meth:`accelerations`) of the held airframe (inside
        :meth:`frozen`) with the aerodynamic angle of attack ``alpha_rad`` and the commands.

        The airframe is not moved: a wind makes the air meet it at ``alpha_rad`` with the
        same airspeed (wings level, no sideslip); its attitude, and so gravity's share of
        the accelerations, stays that of the held state (the caller corrects for it).
        Two steps: the first sees the jump of α (JSBSim's α̇), the second a steady α.
        """
        fdm = self.fdm
        theta = fdm["attitude/theta-rad"]
        u, w = fdm["velocities/u-fps"], fdm["velocities/w-fps"]
        speed = math.hypot(u, w)
        wind_x, wind_z = u - speed * math.cos(alpha_rad), w - speed * math.sin(alpha_rad)
        fdm["atmosphere/wind-north-fps"] = math.cos(theta) * wind_x + math.sin(theta) * wind_z
        fdm["atmosphere/wind-down-fps"] = -math.sin(theta) * wind_x + math.cos(theta) * wind_z
        fdm[self.pitch_command] = pitch_norm
        fdm[self.roll_command] = roll_norm
        self._set_existing(((_YAW_COMMAND, yaw_norm),))
        self._run()
        return self.accelerations()

    def calm(self) -> None:
        """No wind (after :meth:`held_accelerations`)."""
        self.fdm["atmosphere/wind-north-fps"] = 0.0
        self.fdm["atmosphere/wind-down-fps"] = 0.0

    def set_trim_status(self, trimming: bool) -> None:
        """JSBSim's trim status: while True, actuators and filters pass their input through."""
        self.fdm.set_trim_status(trimming)

    # -- flight ----------------------------------------------------------------------

    def command(self, pitch_norm: float, roll_norm: float) -> None:
        """Set the normalised pitch and roll commands, each clipped to [−1, 1]."""
        self.fdm[self.pitch_command] = min(max(pitch_norm, -1.0), 1.0)
        self.fdm[self.roll_command] = min(max(roll_norm, -1.0), 1.0)

    def step(self) -> None:
        """One time step."""
        self._run()

    def read(self) -> FlightState:
        """The aircraft now (:class:`FlightState`, SI)."""
        fdm = self.fdm
        return FlightState(
            t_s=float(fdm["simulation/sim-time-sec"]),
            height_m=fdm["position/h-agl-ft"] * M_PER_FT,
            climb_rate_m_s=-fdm["velocities/v-down-fps"] * M_PER_FT,
            airspeed_m_s=fdm["velocities/vt-fps"] * M_PER_FT,
            alpha_rad=fdm["aero/alpha-rad"],
            attitude_rad=tuple(fdm[f"attitude/{k}-rad"] for k in ("phi", "theta", "psi")),
            rate_rad_s=tuple(fdm[f"velocities/{k}-rad_sec"] for k in "pqr"),
            angular_acceleration_rad_s2=tuple(fdm[f"accelerations/{k}dot-rad_sec2"]
                                              for k in "pqr"),
            pilot_specific_force_m_s2=tuple(fdm[f"accelerations/a-pilot-{k}-ft_sec2"] * M_PER_FT
                                            for k in "xyz"),
            load_factor=fdm["accelerations/Nz"],
            pitch_surface_rad=self.get(self.surfaces["pitch"]),
            roll_surface_rad=self.get(self.surfaces["roll"]),
            ground_contact=bool(fdm["gear/wow"]) or abs(fdm["forces/fbz-gear-lbs"]) > 0.0,
        )

    def accelerations(self) -> np.ndarray:
        """Run one step; u̇, v̇, ẇ [m/s²], ṗ, q̇, ṙ [rad/s²] of it (body axes)."""
        self._run()
        fdm = self.fdm
        return np.array([fdm["accelerations/udot-ft_sec2"] * M_PER_FT,
                         fdm["accelerations/vdot-ft_sec2"] * M_PER_FT,
                         fdm["accelerations/wdot-ft_sec2"] * M_PER_FT,
                         fdm["accelerations/pdot-rad_sec2"],
                         fdm["accelerations/qdot-rad_sec2"],
                         fdm["accelerations/rdot-rad_sec2"]])

    def aerodynamic_lift_n(self) -> float:
        """Aerodynamic lift now (JSBSim's wind-axis ``forces/fwz-aero-lbs``, lift up) [N]."""
        return self.fdm["forces/fwz-aero-lbs"] * N_PER_LBF

    @property
    def weight_n(self) -> float:
        """Weight [N]."""
        return self.fdm["inertia/weight-lbs"] * N_PER_LBF

    @property
    def air_density_kg_m3(self) -> float:
        """Air density at the aircraft [kg/m³]."""
        return self.fdm["atmosphere/rho-slugs_ft3"] * KG_PER_SLUG / M_PER_FT**3

    @property
    def speed_of_sound_m_s(self) -> float:
        """Speed of sound at the aircraft [m/s]."""
        return self.fdm["atmosphere/a-fps"] * M_PER_FT

    @property
    def wing_area_m2(self) -> float:
        """Reference wing area [m²]."""
        return self.fdm["metrics/Sw-sqft"] * M_PER_FT**2

    @property
    def alpha_limits_rad(self) -> tuple[float, float]:
        """The aerodynamic model's angle-of-attack limits [rad] (its ``<alphalimits>``).

        An aircraft without them (JSBSim then reads 0, 0) gets (−0.2, 0.35).
        """
        low, high = self.get("aero/alpha-min-rad"), self.get("aero/alpha-max-rad")
        return (low, high) if low < high else (-0.2, 0.35)

    @property
    def has_yaw_command(self) -> bool:
        return self.has(_YAW_COMMAND)

    @property
    def throttle_norm(self) -> float:
        """The first engine's throttle command [0, 1]."""
        return self.get("fcs/throttle-cmd-norm")

    @property
    def thrust_n(self) -> float:
        """Total thrust of the engines [N]."""
        return sum(self.get(f"propulsion/engine[{i}]/thrust-lbs")
                   for i in range(self.engine_count)) * N_PER_LBF

    def atmosphere(self, *, seed: int, turbulence_w20_m_s: float = 0.0,
                   turbulence_severity: int = 3) -> None:
        """Seed JSBSim's random generator; MIL-F-8785C turbulence (W20 [m/s]), or calm."""
        fdm = self.fdm
        fdm["simulation/randomseed"] = seed
        if turbulence_w20_m_s > 0.0:
            fdm["atmosphere/turb-type"] = 3
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = (
                turbulence_w20_m_s / M_PER_FT)
            fdm["atmosphere/turbulence/milspec/severity"] = turbulence_severity
        else:
            fdm["atmosphere/turb-type"] = 0

    def turbulence_heading(self, heading_rad: float) -> None:
        """Orient the turbulence's horizontal axes: JSBSim's wind direction ``psiw``.

        JSBSim's MIL-F-8785C turbulence turns its u and v gusts by the mean wind's
        direction; with no mean wind, each ``run_ic`` sets that direction from the
        initial condition's wind, a ~1e-14 ft/s residual: 0 or π by the residual's sign.
        Set after the last ``run_ic``. JSBSim keeps a direction only for a wind that is
        not zero (it turns a zero wind to the north), so a zero wind becomes 1e-12 ft/s.
        """
        fdm = self.fdm
        if fdm["atmosphere/psiw-rad"] == heading_rad:
            return
        if fdm["atmosphere/wind-mag-fps"] == 0.0:
            fdm["atmosphere/wind-mag-fps"] = 1e-12
        fdm["atmosphere/psiw-rad"] = heading_rad

    def start_gust(self, rise_s: float, steady_s: float, decay_s: float,
                   velocity_body_m_s: tuple[float, float, float]) -> None:
        """A JSBSim 1 − cos gust in body axes, starting now."""
        fdm = self.fdm
        fdm["atmosphere/cosine-gust/startup-duration-sec"] = rise_s
        fdm["atmosphere/cosine-gust/steady-duration-sec"] = steady_s
        fdm["atmosphere/cosine-gust/end-duration-sec"] = decay_s
        fdm["atmosphere/cosine-gust/magnitude-ft_sec"] = (
            float(np.linalg.norm(velocity_body_m_s)) / M_PER_FT)
        fdm["atmosphere/cosine-gust/frame"] = 1  # body axes
        for axis, value in zip("XYZ", velocity_body_m_s, strict=True):
            fdm[f"atmosphere/cosine-gust/{axis}-velocity-ft_sec"] = value / M_PER_FT
        fdm["atmosphere/cosine-gust/start"] = 1

    def linear_system(self) -> LinearSystem:
        """``jsbsim.FGLinearization`` at the current state."""
        lin = jsbsim.FGLinearization(self.fdm)
        return LinearSystem(np.asarray(lin.system_matrix), np.asarray(lin.input_matrix),
                            tuple(lin.x_names), tuple(lin.u_names))

    def finite(self) -> bool:
        """Whether the airspeed is a finite number (JSBSim has not blown up)."""
        return math.isfinite(self.fdm["velocities/vt-fps"])
