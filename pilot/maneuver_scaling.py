"""A maneuver set scaled to a trimmed JSBSim aircraft: the five kinds of the shipped set.

The kinds are those of ``pilot/data/maneuvers.toml`` (the paper's "five
representative maneuvers"): straight flight in turbulence, a pitch doublet
with a descent, a bank and turn, a gust upset and recovery, and a low pass.
Their amplitudes follow from the aircraft's trim speed V, its control power and
its performance (:class:`Performance`: the climb and descent rates it can fly at V,
the limit load factor of its category), with a ``scale`` in (0, 1] that
:mod:`pilot.jsbsim_aircraft` lowers when the piloted check departs:

- **bank**: the bank angle of a standard-rate turn (3 °/s), φ = atan(V ω / g),
  clipped to 10–30°, and to the bank whose load factor 1/cos φ uses at most a
  tenth of the margin to the limit load factor; rolled in and out in 3 s;
- **pitch doublet**: ±Δθ with Δθ = ¼ of the attitude the linear model gives at
  1.5 rad/s (the doublet's frequency) for the nose-up command left above the
  trim, clipped to 1–4°, and to the Δθ whose pull-up Δn = V ω Δθ / g uses at most a
  quarter of the margin to the limit load factor;
- **flight path**: descents at 2–3° flight-path angle, Δh = V sin γ · t, at most
  half the power-off descent rate the aircraft has at V (a steeper glide would
  need speed brakes the pilot model does not fly), and ending at least 30 m, or
  the height's half, above the ground;
- **turbulence**: MIL-F-8785C W20 = 0.1 V (straight flight) and 0.05 V (the
  others), at most 7.7 m/s (15 kt, "light");
- **gust**: a 1 − cos gust of 0.1 V up and from the left, at most 5 m/s;
- **sample rate**: 100 Hz, doubled until the fastest pole spans two steps
  (:func:`sample_rate_hz`);
- **guidance**: the altitude-hold loop as a second-order loop of
  ω_h = 0.5 rad/s, ζ = 0.7 through ḣ ≈ V θ: k_h = ω_h² / V, k_ḣ = 2 ζ ω_h / V.

The setup's bounds come from the aircraft: the climb-rate limits of the altitude
profiles are its power-off descent and full-power climb at V (relative to the
trim's glide path for a glider, which cannot climb: +0.1 m/s); the load-factor
limits are its category's limit load factors (FAR 25.337 for a transport,
−1 to +2.5; FAR 23.337 normal category otherwise, −1.52 to +3.8). A generated
set therefore passes the maneuver file's own validation.

The setup's control ranges are measured by a short JSBSim probe (the surface
position at full command each way, the smaller of the two stops), the signs
come from the linearisation (:class:`pilot.jsbsim_model.LinearModel`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from cuebench.pilot.jsbsim_fdm import Condition, JsbsimFdm, JsbsimModelError
from cuebench.pilot.jsbsim_model import LinearModel
from cuebench.pilot.jsbsim_trim import Trim, excess_acceleration_m_s2
from cuebench.pilot.maneuvers import FlightSetup, Gust, Maneuver, ManeuverSet
from cuebench.pilot.units import GRAVITY_M_S2 as _G

__all__ = ["LOAD_FACTOR_LIMITS", "Performance", "control_ranges", "performance",
           "sample_rate_hz", "scaled_maneuvers"]

_STANDARD_RATE_RAD_S = math.radians(3.0)
_LIGHT_W20_M_S = 7.7
_COMMANDS = {"pitch": "fcs/elevator-cmd-norm", "roll": "fcs/aileron-cmd-norm"}
#: The flights' sample rate (JSBSim's step) is 100 Hz, doubled until the fastest pole of
#: the reduced models spans at least two steps (|λ| dt ≤ 0.5): JSBSim's integrators are
#: explicit, and the Camel's pitch subsidence (−67.8/s, |λ| dt = 0.68 at 100 Hz) diverged
#: in a two-step oscillation at 100 Hz (f_x beyond 100 m/s² in 2.2 s of light
#: turbulence) and flies at 200 Hz (measured here).
_BASE_SAMPLE_RATE_HZ = 100.0
_MAX_POLE_TIMES_STEP = 0.5


def sample_rate_hz(linear: LinearModel) -> float:
    """The flights' sample rate [Hz] for ``linear``'s aircraft (:data:`_MAX_POLE_TIMES_STEP`)."""
    fastest = max(abs(p) for p in np.concatenate([linear.pitch.poles(), linear.roll.poles()]))
    rate = _BASE_SAMPLE_RATE_HZ
    while fastest / rate > _MAX_POLE_TIMES_STEP:
        rate *= 2.0
    return rate


def control_ranges(trim: Trim, probe_s: float = 1.0) -> dict[str, float]:
    """Surface deflection at full command [rad] of pitch and roll, by a JSBSim probe.

    The command is held at +1 and then at −1 for ``probe_s`` each (long enough for
    the actuators); the range is the smaller of the two stops. For an aircraft whose FCS
    writes no surface angle (the T-38) the range is of the normalised position
    (:func:`pilot.jsbsim_fdm.surface_properties`).
    """
    fdm = JsbsimFdm(trim.model)
    fdm.initialise(Condition(trim.altitude_m, trim.airspeed_m_s))
    stops = {axis: [] for axis in fdm.surfaces}
    for command in (1.0, -1.0):
        fdm.command(command, command)
        for _ in range(round(probe_s / fdm.dt_s)):
            fdm.step()
        for axis, surface in fdm.surfaces.items():
            if not fdm.has(surface):
                raise JsbsimModelError(f"{trim.model}: no {axis} surface property {surface}")
            stops[axis].append(abs(fdm.get(surface)))
    ranges = {axis: min(values) for axis, values in stops.items()}
    for axis, value in ranges.items():
        if value <= 0.0:
            raise JsbsimModelError(f"{trim.model}: the {axis} surface does not move ({value})")
    return ranges


@dataclass(frozen=True)
class Performance:
    """What the aircraft can fly at its trim speed, the bounds of its maneuvers.

    Parameters
    ----------
    descent_rate_m_s, climb_rate_m_s : float
        Power-off descent (< 0) and full-power climb (> 0) at the trim speed, relative
        to the trim's flight path [m/s].
    load_factor_limits : (low, high)
        Limit load factors of the aircraft's category [1].
    """

    descent_rate_m_s: float
    climb_rate_m_s: float
    load_factor_limits: tuple[float, float]


#: Limit load factors (FAR 25.337 transport; FAR 23.337 normal category, −0.4 × 3.8).
LOAD_FACTOR_LIMITS = {"transport": (-1.0, 2.5), "general_aviation": (-1.52, 3.8),
                      "light": (-1.52, 3.8)}
#: A glider's climb relative to its glide path, and its steepest extra descent (a dive).
_GLIDER_CLIMB_M_S = 0.1
_GLIDER_DIVE_DEG = 5.0


def performance(trim: Trim, category: str) -> Performance:
    """The climb and descent rates at ``trim``'s speed (by JSBSim) and the category's limits."""
    v = trim.airspeed_m_s
    if trim.gliding:
        descent, climb = -v * math.sin(math.radians(_GLIDER_DIVE_DEG)), _GLIDER_CLIMB_M_S
    else:
        descent = v * excess_acceleration_m_s2(trim, 0.0) / _G
        climb = v * excess_acceleration_m_s2(trim, 1.0) / _G
    if not descent < 0.0 < climb:
        raise JsbsimModelError(
            f"{trim.model}: at {v:.3g} m/s it can neither climb nor descend steadily "
            f"(power-off {descent:+.3g} m/s, full power {climb:+.3g} m/s)")
    return Performance(descent, climb, LOAD_FACTOR_LIMITS[category])


def _amplitudes(linear: LinearModel, performance: Performance, scale: float) -> dict:
    """The maneuvers' amplitudes (module rules), each times ``scale``."""
    trim = linear.trim
    v, h = trim.airspeed_m_s, trim.altitude_m
    n_max = performance.load_factor_limits[1]
    bank_limit = math.degrees(math.acos(1.0 / (1.0 + 0.1 * (n_max - 1.0))))
    bank = min(float(np.clip(math.degrees(math.atan(v * _STANDARD_RATE_RAD_S / _G)), 10.0,
                             30.0)), bank_limit)
    headroom = 1.0 - linear.pitch_nose_up_sign * trim.pitch_command_norm
    gain = float(abs(linear.pitch(1.5j)))
    doublet = float(np.clip(math.degrees(0.25 * max(headroom, 0.0) * gain), 1.0, 4.0))
    doublet = min(doublet, math.degrees(0.25 * (n_max - 1.0) * _G / (v * 1.5)))
    rate = 0.5 * abs(performance.descent_rate_m_s)
    floor = max(30.0, 0.5 * h)
    descent = min(min(v * math.sin(math.radians(2.0)), rate) * 10.0, 0.3 * h)
    low_pass = min(min(v * math.sin(math.radians(3.0)), rate) * 15.0, h - floor)
    return {"bank_deg": scale * bank, "doublet_deg": scale * doublet,
            "descent_m": scale * max(descent, 0.0), "low_pass_m": scale * max(low_pass, 0.0),
            "w20_m_s": scale * min(0.1 * v, _LIGHT_W20_M_S),
            "w20_light_m_s": scale * min(0.05 * v, _LIGHT_W20_M_S),
            "gust_m_s": scale * min(0.1 * v, 5.0)}


def _setup(linear: LinearModel, ranges: dict[str, float], aircraft_file: str,
           performance: Performance, low_pass_m: float) -> FlightSetup:
    trim = linear.trim
    v, h = trim.airspeed_m_s, trim.altitude_m
    omega_h, zeta_h = 0.5, 0.7
    return FlightSetup(
        jsbsim_model=trim.model,
        linear_aircraft=aircraft_file,
        throttle_cmd_norm=round(trim.throttle_norm, 4),
        pitch_command=_COMMANDS["pitch"],
        roll_command=_COMMANDS["roll"],
        pitch_surface_range_rad=round(ranges["pitch"], 4),
        roll_surface_range_rad=round(ranges["roll"], 4),
        pitch_nose_up_sign=linear.pitch_nose_up_sign,
        roll_right_sign=linear.roll_right_sign,
        trim_guess=(round(v, 3), round(trim.alpha_rad, 4), round(trim.pitch_command_norm, 4)),
        altitude_gain_rad_per_m=round(omega_h**2 / v, 5),
        climb_rate_gain_rad_per_m_s=round(2.0 * zeta_h * omega_h / v, 5),
        pitch_guidance_limit_rad=0.1,
        min_height_m=round(min(10.0, 0.3 * (h - low_pass_m)), 2),
        load_factor_limits=performance.load_factor_limits,
        climb_rate_limits_m_s=(math.floor(100.0 * performance.descent_rate_m_s) / 100.0,
                               math.ceil(100.0 * performance.climb_rate_m_s) / 100.0),
        sample_rate_hz=sample_rate_hz(linear),
    )


def scaled_maneuvers(
    linear: LinearModel, ranges: dict[str, float], aircraft_file: str,
    performance: Performance, scale: float = 1.0,
) -> ManeuverSet:
    """The five maneuver kinds scaled to ``linear``'s aircraft (module rules).

    Parameters
    ----------
    linear : LinearModel
        The trimmed, linearised aircraft.
    ranges : dict
        ``control_ranges`` of the aircraft [rad].
    aircraft_file : str
        ``setup.linear_aircraft``: the aircraft file, relative to the maneuver file.
    performance : Performance
    scale : float
        Every amplitude times this, in (0, 1].
    """
    h = linear.trim.altitude_m
    # Rounded down (angles to 0.01 deg, heights to 0.1 m, speeds to 0.01 m/s): never a
    # larger maneuver than the rules allow.
    a = {key: math.floor(100.0 * value) / 100.0
         for key, value in _amplitudes(linear, performance, scale).items()}
    d, bank = a["doublet_deg"], math.floor(10.0 * a["bank_deg"]) / 10.0
    descent, low_pass = (math.floor(10.0 * a[key]) / 10.0 for key in ("descent_m", "low_pass_m"))
    setup = _setup(linear, ranges, aircraft_file, performance, low_pass)
    light = a["w20_light_m_s"]
    maneuvers = (
        Maneuver(
            name="straight_turbulence",
            description=f"Straight and level at {h:g} m in turbulence (W20 {a['w20_m_s']:.1f} "
                        "m/s).",
            task="disturbance", duration_s=40.0, altitude_m=h, turbulence_w20_m_s=a["w20_m_s"],
        ),
        Maneuver(
            name="pitch_doublet_descent",
            description=f"A {d:g} deg pitch doublet, then a {descent:.0f} m descent at 2 deg.",
            task="maneuver", duration_s=40.0, altitude_m=h,
            pitch_profile_deg=((3.0, 0.0), (3.5, d), (5.5, d), (6.0, -d), (8.0, -d), (8.5, 0.0)),
            altitude_profile_m=((15.0, 0.0), (25.0, -descent)),
            turbulence_w20_m_s=light,
        ),
        Maneuver(
            name="bank_and_turn",
            description=f"A {bank:.0f} deg standard-rate right turn, reversed into a left "
                        "turn, rolled out.",
            task="maneuver", duration_s=40.0, altitude_m=h,
            roll_profile_deg=((2.0, 0.0), (5.0, bank), (14.0, bank), (20.0, -bank),
                              (29.0, -bank), (32.0, 0.0)),
            turbulence_w20_m_s=light,
        ),
        Maneuver(
            name="gust_upset_recovery",
            description=f"A 1-cos gust ({a['gust_m_s']:.1f} m/s up and from the left) upsets "
                        "level flight; the pilot recovers.",
            task="disturbance", duration_s=40.0, altitude_m=h, turbulence_w20_m_s=light,
            gust=Gust(8.0, 0.7, 0.6, 0.7, (0.0, a["gust_m_s"], -a["gust_m_s"])),
        ),
        Maneuver(
            name="low_pass",
            description=f"A {low_pass:.0f} m descent at 3 deg to a low pass, held.",
            task="maneuver", duration_s=45.0, altitude_m=h,
            altitude_profile_m=((5.0, 0.0), (20.0, -low_pass)),
            turbulence_w20_m_s=light,
        ),
    )
    return ManeuverSet(setup=setup, maneuvers=maneuvers)
