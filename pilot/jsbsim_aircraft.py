"""The three files of a JSBSim aircraft for the integrated design: aircraft, maneuvers, design.

:func:`aircraft_from_jsbsim` trims and linearises a JSBSim aircraft
(:mod:`pilot.jsbsim_model`), chooses the pilot's cost weights from a target
crossover band (:mod:`pilot.pilot_setup`) and scales the five maneuver kinds to
it (:mod:`pilot.maneuver_scaling`); :func:`write_aircraft_files` writes
``MODEL.toml`` (format of ``pilot/data/wright_flyer.toml``), ``MODEL_maneuvers.toml``
(format of ``pilot/data/maneuvers.toml``) and ``MODEL_design.toml`` (a
``cuebench design --config`` file), each commented, all or none.

Examples
--------
>>> result = aircraft_from_jsbsim("c172p", airspeed_m_s=55.0)  # doctest: +SKIP
>>> write_aircraft_files(result, "out/c172p")  # doctest: +SKIP
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import tomli_w
from cuebench.pilot.adaptation import adapt_weights
from cuebench.pilot.aircraft import Aircraft
from cuebench.pilot.atomic_write import atomic_write_text
from cuebench.pilot.flight_generation import fly_maneuver
from cuebench.pilot.jsbsim_fdm import aircraft_folder, aircraft_names
from cuebench.pilot.jsbsim_model import (
    LinearModel,
    airspeed_for_throttle,
    linearise,
    stability_warnings,
    trim_level_flight,
)
from cuebench.pilot.jsbsim_trim import Trim
from cuebench.pilot.maneuver_scaling import (
    Performance,
    control_ranges,
    performance,
    scaled_maneuvers,
)
from cuebench.pilot.maneuvers import FlightDeparture, ManeuverSet
from cuebench.pilot.multisine import Multisine, TaskSettings
from cuebench.pilot.parameter_files import parameters_from_mapping, parameters_to_mapping
from cuebench.pilot.pilot_model import PilotModel
from cuebench.pilot.pilot_setup import (
    DEFAULT_CROSSOVER_BAND_RAD_S,
    CostWeightTuning,
    tune_cost_weights,
)
from cuebench.pilot.tasks import AXES, TASKS
from cuebench.pilot.validation import InputError

__all__ = [
    "CATEGORIES",
    "DEFAULT_ALTITUDE_M",
    "DEFAULT_THROTTLE",
    "MODE_ABSOLUTE_TOLERANCE_RAD_S",
    "MODE_RELATIVE_TOLERANCE",
    "NOT_FIXED_WING",
    "RESCALES",
    "JsbsimAircraft",
    "aircraft_category",
    "aircraft_from_jsbsim",
    "fixed_wing_aircraft",
    "isa_density_ratio",
    "mode_table",
    "piloted_maneuvers",
    "write_aircraft_files",
]

DEFAULT_ALTITUDE_M = 300.0
#: Throttle of the default trim (cruise power), clipped to the aircraft's level-flight range.
DEFAULT_THROTTLE = 0.75
#: A reduced mode matches JSBSim's full linearisation within 1 % of the eigenvalue, or
#: 1e-3 rad/s for the slow modes near the origin (the spiral: its rpm coupling is dropped).
MODE_RELATIVE_TOLERANCE = 0.01
MODE_ABSOLUTE_TOLERANCE_RAD_S = 1e-3
#: Hosman's generic pilot: one lumped 0.2 s delay, no separate neuromotor filter.
_GENERIC_PILOT = PilotModel(delay_s=0.2, neuromotor=False)
#: The multisine of each axis × task (rms 0.05 rad, 2 rad/s low-pass; the c172p's).
_SIGNAL = Multisine(81.92, (3, 5, 8, 13, 21, 34, 55, 89, 144, 233), 0.05, 2.0)


#: JSBSim's shipped models that are not fixed-wing aircraft, and what each is instead.
NOT_FIXED_WING = {
    "F450": "a quadcopter", "J246": "a launch vehicle (DIRECT Jupiter-246)",
    "Pterosaur": "a pterosaur (an animal's flight model)", "Submarine_Scout": "an airship",
    "ZLT-NT": "an airship", "ah1s": "a helicopter", "ball": "a test ball",
    "ballx": "a test ball", "blank": "an empty template", "mk82": "a bomb",
    "paraglider": "a paraglider (a flexible wing)", "weather-balloon": "a balloon",
}


def fixed_wing_aircraft() -> list[str]:
    """JSBSim's shipped fixed-wing aircraft: its library less :data:`NOT_FIXED_WING`."""
    return [name for name in aircraft_names() if name not in NOT_FIXED_WING]


#: Aircraft categories, by mass as JSBSim loads the aircraft: up to 750 kg a light
#: (or historic) aeroplane (EASA CS-VLA's very light aeroplanes); up to 5,700 kg general
#: aviation (CS-23 / FAR 23: 12,500 lb); heavier, a transport (CS-25 / FAR 25 large
#: aeroplanes). Each names the simulator class it gets by default.
CATEGORIES = ("light", "general_aviation", "transport")
_CATEGORY_MASS_KG = (750.0, 5700.0)
#: The longest of the scaled maneuvers [s] (:mod:`pilot.maneuver_scaling`).
_LONGEST_MANEUVER_S = 45.0
#: Scales of a maneuver that departs in the piloted check, tried in turn.
RESCALES = (0.5, 0.25)
#: The seed of the piloted check: the design's default flight seed.
CHECK_SEED = 1


def isa_density_ratio(height_m: float) -> float:
    """ρ/ρ₀ of the ICAO standard atmosphere's troposphere at ``height_m`` [m] (< 11 km):
    (1 − 2.25577e-5 h)^4.2559 (ICAO Doc 7488; its table gives 0.8217 at 2 km).

    Examples
    --------
    >>> round(isa_density_ratio(0.0), 6), round(isa_density_ratio(2000.0), 4)
    (1.0, 0.8216)
    """
    return (1.0 - 2.25577e-5 * height_m) ** 4.2559


def aircraft_category(mass_kg: float) -> str:
    """The category of an aircraft of ``mass_kg`` (:data:`CATEGORIES`).

    Examples
    --------
    >>> aircraft_category(1100.0), aircraft_category(60000.0)
    ('general_aviation', 'transport')
    """
    light, general = _CATEGORY_MASS_KG
    return "light" if mass_kg <= light else "general_aviation" if mass_kg <= general \
        else "transport"


@dataclass(frozen=True)
class JsbsimAircraft:
    """Everything derived from one JSBSim aircraft (see :func:`aircraft_from_jsbsim`).

    ``simulator`` names the simulator class of the design (by default its category's);
    ``notes`` say which maneuvers the piloted check rescaled.
    """

    linear: LinearModel
    tuning: CostWeightTuning
    maneuvers: ManeuverSet
    ranges: dict[str, float]
    stability: tuple[str, ...] = ()
    category: str = "general_aviation"
    simulator: str = "general_aviation"
    notes: tuple[str, ...] = ()

    @property
    def trim(self) -> Trim:
        return self.linear.trim


def aircraft_from_jsbsim(
    model: str,
    *,
    airspeed_m_s: float | None = None,
    altitude_m: float | None = None,
    throttle_norm: float | None = None,
    band_rad_s: tuple[float, float] = DEFAULT_CROSSOVER_BAND_RAD_S,
    cost_weights: tuple[float, float] | None = None,
    simulator: str | None = None,
    check: bool = True,
) -> JsbsimAircraft:
    """Trim, linearise, set up the pilot and scale the maneuvers of JSBSim's ``model``.

    Parameters
    ----------
    airspeed_m_s, throttle_norm : float, optional
        Trim at this airspeed [m/s] (throttle solved for), or at this throttle
        (airspeed solved for); neither: throttle 0.75 clipped to the aircraft's
        level-flight range.
    altitude_m : float, optional
        Trim height above ground [m]; default :data:`DEFAULT_ALTITUDE_M`, or for an
        aircraft that glides twice the height it sinks in the longest maneuver (there at
        the equivalent airspeed of its glide at the default height).
    band_rad_s : (low, high)
        Target crossover band of the adapted pilot [rad/s].
    cost_weights : (Q, R), optional
        Use these for every axis × task instead of tuning them.
    simulator : str, optional
        The simulator class of the design; default: the category's (:data:`CATEGORIES`).
    check : bool
        Fly each maneuver once with the adapted pilot model (:func:`piloted_maneuvers`).

    Raises
    ------
    pilot.maneuvers.FlightDeparture
        A maneuver departs in the piloted check even at the smallest of :data:`RESCALES`.
    """
    if airspeed_m_s is not None and throttle_norm is not None:
        raise InputError("give --airspeed or --throttle, not both")
    aircraft_folder(model)  # unknown model: fail before any work
    altitude_default = altitude_m is None
    altitude_m = DEFAULT_ALTITUDE_M if altitude_m is None else altitude_m
    if airspeed_m_s is None:
        airspeed_m_s = airspeed_for_throttle(
            model, DEFAULT_THROTTLE if throttle_norm is None else throttle_norm, altitude_m,
            clip=throttle_norm is None,
        )
    level = trim_level_flight(model, airspeed_m_s, altitude_m)
    if level.gliding and altitude_default:
        # A glider starts high enough to glide through the longest maneuver twice over.
        sink = -level.airspeed_m_s * math.sin(level.gamma_rad)
        needed = round(2.0 * sink * _LONGEST_MANEUVER_S, -1)
        if needed > altitude_m:  # the same glide (equivalent airspeed) in thinner air
            level = trim_level_flight(model, round(level.airspeed_m_s * math.sqrt(
                isa_density_ratio(altitude_m) / isa_density_ratio(needed)), 3), needed)
    linear = linearise(level)
    stability = tuple(stability_warnings(linear))
    tuning = _pilot(linear, band_rad_s, cost_weights)
    category = aircraft_category(linear.trim.mass_kg)
    ranges = control_ranges(linear.trim)
    limits = performance(linear.trim, category)
    maneuvers, notes = piloted_maneuvers(linear, tuning, ranges, limits, f"{model}.toml",
                                         check=check)
    return JsbsimAircraft(linear, tuning, maneuvers, ranges, stability, category,
                          simulator or category, notes)


def _pilot(linear: LinearModel, band_rad_s: tuple[float, float],
           cost_weights: tuple[float, float] | None) -> CostWeightTuning:
    """The linear aircraft with Hosman's generic pilot and its tuned (or given) Q, R."""
    settings = TaskSettings(*(cost_weights or (0.1, 0.01)), _SIGNAL)
    aircraft = Aircraft(
        name=linear.trim.model,
        pitch_numerator=tuple(linear.pitch.num[0][0]),
        pitch_denominator=tuple(linear.pitch.den[0][0]),
        roll_numerator=tuple(linear.roll.num[0][0]),
        roll_denominator=tuple(linear.roll.den[0][0]),
        pilot=_GENERIC_PILOT,
        pitch_disturbance=settings, pitch_maneuver=settings,
        roll_disturbance=settings, roll_maneuver=settings,
    )
    if cost_weights is None:
        return tune_cost_weights(aircraft, band_rad_s)
    return _untuned(aircraft)


def piloted_maneuvers(
    linear: LinearModel, tuning: CostWeightTuning, ranges: dict[str, float],
    limits: Performance, aircraft_file: str, *, check: bool = True,
) -> tuple[ManeuverSet, tuple[str, ...]]:
    """The scaled maneuvers, each flown once by the adapted pilot model in JSBSim.

    A maneuver that departs (:class:`pilot.maneuvers.FlightDeparture`) is scaled down
    (:data:`RESCALES`, every amplitude) until it holds; the notes name each rescaled one.

    Raises
    ------
    pilot.maneuvers.FlightDeparture
        Still departing at the smallest scale: its name, the time and the state.
    """
    full = scaled_maneuvers(linear, ranges, aircraft_file, limits)
    if not check:
        return full, ()
    weights = {(a.axis, a.task): a.weights for a in tuning.adaptations}
    flown, notes = [], []
    for index, maneuver in enumerate(full.maneuvers):
        for scale in (1.0, *RESCALES):
            candidate = maneuver if scale == 1.0 else scaled_maneuvers(
                linear, ranges, aircraft_file, limits, scale).maneuvers[index]
            try:
                fly_maneuver(candidate, full.setup, CHECK_SEED, index, aircraft=tuning.aircraft,
                             weights=weights)
            except FlightDeparture as err:
                departure = err
                continue
            if scale != 1.0:
                notes.append(f"{maneuver.name}: scaled to {scale:.0%} of its size "
                             f"(at full size it {departure.what} at t = {departure.time_s:.1f} s)")
            flown.append(candidate)
            break
        else:
            raise FlightDeparture(departure.maneuver, departure.time_s,
                                  f"{departure.what} (even at {RESCALES[-1]:.0%} of its size)")
    return ManeuverSet(full.setup, tuple(flown)), tuple(notes)


def _untuned(aircraft: Aircraft) -> CostWeightTuning:
    return CostWeightTuning(aircraft, tuple(
        adapt_weights(aircraft, axis, task, "visual-motion")
        for axis in AXES for task in TASKS), ())


def mode_table(result: JsbsimAircraft) -> list[dict[str, float | str | bool]]:
    """Each pole of θ/δe and φ/δa next to the nearest eigenvalue of JSBSim's full system.

    ``matches``: within :data:`MODE_RELATIVE_TOLERANCE` of the eigenvalue, or
    :data:`MODE_ABSOLUTE_TOLERANCE_RAD_S` for the slow modes near the origin.
    """
    rows = []
    eig = result.linear.eigenvalues
    for axis in ("pitch", "roll"):
        tf = getattr(result.linear, axis)
        for pole in sorted(tf.poles(), key=lambda p: (p.real, p.imag)):
            if pole.imag < 0.0:
                continue
            nearest = eig[np.argmin(np.abs(eig - pole))]
            omega = float(abs(pole))
            rows.append({
                "axis": axis, "pole_real": float(pole.real), "pole_imag": float(pole.imag),
                "omega_rad_s": omega, "damping": float(-pole.real / omega) if omega else 1.0,
                "jsbsim_real": float(nearest.real), "jsbsim_imag": float(abs(nearest.imag)),
                "relative_difference": float(abs(nearest - pole) / max(abs(nearest), 1e-12)),
                "matches": bool(abs(nearest - pole) <= max(MODE_RELATIVE_TOLERANCE * abs(nearest),
                                                           MODE_ABSOLUTE_TOLERANCE_RAD_S)),
            })
    return rows


def _comment(text: str) -> str:
    return "".join(f"# {line}".rstrip() + "\n" for line in text.strip().splitlines())


def _aircraft_text(result: JsbsimAircraft) -> str:
    trim, linear = result.trim, result.linear
    mapping = parameters_to_mapping(result.tuning.aircraft)
    crossovers = ", ".join(
        f"{a.axis}/{a.task} {a.metrics.crossover_rad_s:.2f} rad/s "
        f"({a.metrics.phase_margin_deg:.0f} deg margin)"
        for a in result.tuning.adaptations
    )
    header = _comment(f"""
{trim.model}: linear attitude dynamics from JSBSim (written by cuebench aircraft from-jsbsim).
Trim: level flight at {trim.airspeed_m_s:.3f} m/s true airspeed, {trim.altitude_m:g} m above ground,
throttle {trim.throttle_norm:.4f} (pilot.jsbsim_trim), alpha {trim.alpha_rad:.4f} rad,
pitch command {trim.pitch_command_norm:.4f}. Linearised by central differences of JSBSim's
state derivatives (pilot.jsbsim_linear); states (Vt, alpha, theta, q) and (beta, phi, p, r),
the engines as settled at the trim; reduced with
control.ss2tf + minreal. Controls: the normalised JSBSim commands times the sign that gives
nose up / right roll (pitch {linear.pitch_nose_up_sign:+g} x fcs/elevator-cmd-norm, roll
{linear.roll_right_sign:+g} x fcs/aileron-cmd-norm). Attitudes in rad.
""")
    body = tomli_w.dumps(mapping)
    body = body.replace("[pilot]\n", _comment("""
Hosman's generic pilot: one lumped 0.2 s delay, no separate neuromotor filter.""") + "[pilot]\n")
    body = body.replace("[pitch_disturbance]\n", _comment(f"""
Q, R chosen so the adapted visual-and-motion crossovers lie in the target band
(pilot.pilot_setup): {crossovers}. Edit them to override.""") + "[pitch_disturbance]\n", 1)
    return header + body


def _maneuver_text(result: JsbsimAircraft) -> str:
    trim = result.trim
    rescaled = "; " + "; ".join(result.notes) if result.notes else ""
    header = _comment(f"""
Maneuvers of JSBSim's {trim.model}, the five kinds of pilot/data/maneuvers.toml scaled to its trim
speed ({trim.airspeed_m_s:.1f} m/s) and control power (pilot.maneuver_scaling). Flown by the pilot
model adapted to setup.linear_aircraft (a path relative to this file; cuebench design replaces it
with the design's aircraft). Heights of the CG above ground [m]; profiles piecewise-linear
[time s, value]; turbulence MIL-F-8785C. Control ranges measured by a JSBSim probe (surface at
full command); signs from the linearisation. trim_guess = (airspeed m/s, alpha rad, pitch
command) starts the flight trim at this throttle. Bounds from the aircraft: climb_rate_limits_m_s
its power-off descent and full-power climb at the trim speed; load_factor_limits its category's
({result.category}). Each maneuver was flown once by the adapted pilot model before this file was
written{rescaled}.
""")
    return header + tomli_w.dumps(parameters_to_mapping(result.maneuvers))


_DESIGN_TEMPLATE = """\
# The integrated design of a {model} simulator (written by cuebench aircraft from-jsbsim).
# Run it with
#     cuebench design --config {config} -o out/{model}
# A layer on the shipped Wright Flyer design (bench/data/wright_flyer_design.toml): it
# holds only what differs, every other key (washout, bench, faults, feedback) is the
# base's. Paths are relative to this file.
base = "wright_flyer"
name = "{model} simulator"
aircraft = "{model}.toml"
# The simulator class (cuebench's models/data/simulators/{simulator}.toml): cab, pilot's
# head, actuators and start base; it sets hexapod.baseline, hexapod.stroke_m and
# codesign.strokes_m. The class of the aircraft's category ({category}); override with
# from-jsbsim --simulator.
simulator = "{simulator}"

[flights]
maneuver_file = "{model}_maneuvers.toml"

[codesign]
# A new aircraft has no stroke of its own: the design runs Fig. 1's loop at the
# stroke its trade-off chooses (the smallest within stroke_cost_tolerance of the best).
choose_stroke = true
"""


def write_aircraft_files(result: JsbsimAircraft, out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write ``MODEL.toml``, ``MODEL_maneuvers.toml`` and ``MODEL_design.toml`` into ``out_dir``.

    Each text is read back through its parser before anything is written.
    """
    model = result.trim.model
    out = Path(out_dir)
    texts = {
        out / f"{model}.toml": _aircraft_text(result),
        out / f"{model}_maneuvers.toml": _maneuver_text(result),
        out / f"{model}_design.toml": _DESIGN_TEMPLATE.format(
            model=model, config=out / f"{model}_design.toml", simulator=result.simulator,
            category=result.category),
    }
    parsed = [tomllib.loads(text) for text in texts.values()]
    parameters_from_mapping(Aircraft, parsed[0], source=f"{model}.toml")
    parameters_from_mapping(ManeuverSet, parsed[1], source=f"{model}_maneuvers.toml")
    for path, text in texts.items():
        atomic_write_text(path, text)
    return list(texts)

