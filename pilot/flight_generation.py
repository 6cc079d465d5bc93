"""Flight files from JSBSim flown by the adapted pilot model (paper: "Realizing the
Motion-Base Requirements"; the paper's files came from a piloted Liverpool simulation).

The aircraft is JSBSim's ``wrightFlyer1903`` (UIUC data after Culick & Jex 1985),
flown in the time domain with JSBSim's turbulence on. Each maneuver of
``pilot/data/maneuvers.toml`` is flown as follows.

1. **Trim.** JSBSim's own trim fails on the Flyer, so the start condition is
   found with ``scipy.optimize.least_squares``: airspeed, angle of attack and
   canard command such that u̇ = ẇ = q̇ = 0 in level flight (γ = 0) at full
   throttle and the start altitude. The loop is closed from t = 0 (the
   unpiloted Flyer hits the ground within about 3 s).
2. **Inner loops: the pilot model.** Two :class:`pilot.PilotController` (the
   descriptive model with its delay and neuromotor lag) close pitch on the
   canard and roll on wing warp with the rudder interlink. Their weights are
   ``pilot.adapt_weights(aircraft, axis, task, "visual-motion")``: real flight
   (passed in, as the integrated design adapts them once, or adapted here),
   visual and motion, for each axis's task in the maneuver (tracking: the
   maneuver task; regulation: the disturbance task). The pilot
   sees e = θ_c − θ, ė = θ̇_c − θ̇ (Euler rates) and feels the body angular
   acceleration q̇ (ṗ for roll).
3. **Outer loop: the pilot's guidance.** A slow altitude-hold loop, well below
   the attitude crossover, sets the pitch command
   θ_c = θ_trim + θ_profile(t) + clip(k_h (h_c − h) − k_ḣ ḣ, ±θ_max) so that
   long files neither climb away nor sink into the ground; the roll command is
   the maneuver's bank profile.

**Control mapping.** The pilot model's output u is in the units and sign of the
linear model it was adapted to (paper Eq. 7, rad of canard δc and of warp plus
rudder wr; positive u gives positive attitude at high frequency). JSBSim's
Flyer has different control power: the pitch (roll) angular acceleration per
radian of surface, measured by central differences on JSBSim at the trim point,
differs from Eq. 7's high-frequency gain b₀ (leading numerator coefficient,
15.09 rad/s² per rad of canard and 2.87 rad/s² per rad of warp). So the
command sent to JSBSim is scaled so that the pilot feels the control power it
was adapted to::

    surface_rad = k · u,  k = b₀(Eq. 7) / (∂ω̇/∂surface)(JSBSim, trim)
    fcs/elevator-cmd-norm = trim − k_θ·u / 0.35    (negative command = nose up)
    fcs/aileron-cmd-norm  =        k_φ·u / 0.148   (positive = right wing down)

where 0.35 rad and 0.148 rad are the Flyer's canard and warp ranges (JSBSim
maps ±1 onto them; the rudder follows the warp, −0.25·command). The signs are
those of JSBSim (measured here with a step on each command); the gains are
recorded in each file's metadata.

**What JSBSim's Flyer can fly.** Found while building the maneuver set (see
the notes in ``maneuvers.toml``): it holds its 15 m/s trim speed at 0.9
throttle with no excess power (no climbs); its single lumped propeller (the
real two counter-rotated) couples yaw rate into pitch, ∂q̇/∂r ≈ −8 s⁻¹, so a
right turn pitches the nose down; and trimmed at −0.21 rad of the canard's
−0.35 rad nose-up stop, with canard stall before the stop, it has little
nose-up authority beyond trim. The maneuver-task pitch weights sit at a gain
margin of about 1.1–1.3 and fly a sustained 1.8 Hz pitch limit cycle, so the
shipped maneuvers fly pitch with the disturbance-task weights (``pitch_task``).

**Departure.** A run that touches the ground (any gear or structure contact
force, or CG height below ``min_height_m``), exceeds the attitude limits or
leaves the airspeed band raises :class:`FlightGenerationError`; no file is
written. Generation is deterministic for a seed: JSBSim's random generator is
seeded with a value derived from (seed, maneuver index).
"""

from __future__ import annotations

import dataclasses
import functools
import io
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from cuebench.pilot.adaptation import adapt_weights
from cuebench.pilot.aircraft import Aircraft, load_aircraft
from cuebench.pilot.atomic_write import atomic_write_text
from cuebench.pilot.controller import PilotController
from cuebench.pilot.flight_file import (
    MAX_ANGULAR_RATE_RAD_S,
    MAX_SPECIFIC_FORCE_M_S2,
    FlightRecord,
    write_flight_file,
)
from cuebench.pilot.jsbsim_fdm import Condition, FlightState, JsbsimFdm, jsbsim_log
from cuebench.pilot.jsbsim_trim import Trim, TrimFailure, fly_trim, trim
from cuebench.pilot.maneuvers import (
    FlightDeparture,
    FlightGenerationError,
    FlightSetup,
    Maneuver,
    ManeuverSet,
    load_maneuvers,
    profile_value,
)
from cuebench.pilot.pilot_model import PilotWeights
from cuebench.pilot.progress import Progress
from cuebench.pilot.tasks import AXES

#: Adapted pilot weights by (axis, task), as :func:`fly_maneuver` takes them.
Weights = Mapping[tuple[str, str], PilotWeights]

__all__ = ["fly_maneuver", "generate_flights"]

#: The columns of a flight's samples; the first ten are the record's, the rest ``extra``.
_COLUMNS = ("t", "f_x", "f_y", "f_z", "p", "q", "r", "phi", "theta", "psi", "h", "airspeed",
            "alpha", "pitch_surface", "roll_surface", "theta_command", "phi_command")
_EXTRA_UNITS = {"h": "m", "airspeed": "m/s", "alpha": "rad", "pitch_surface": "rad",
                "roll_surface": "rad", "theta_command": "rad", "phi_command": "rad"}


def _fdm_options(setup: FlightSetup) -> dict:
    return {"dt_s": setup.dt_s, "pitch_command": setup.pitch_command,
            "roll_command": setup.roll_command}


@functools.lru_cache(maxsize=64)
def _trim(setup: FlightSetup, altitude_m: float) -> Trim:
    """Steady flight at the setup's throttle, the airspeed solved from ``trim_guess``
    (:func:`pilot.jsbsim_trim.trim`; an aircraft that glides glides at the guess's speed)."""
    airspeed, alpha, pitch = setup.trim_guess
    guess = Condition(altitude_m, airspeed, alpha, pitch_command_norm=pitch,
                      throttle_norm=setup.throttle_cmd_norm)
    try:
        return trim(setup.jsbsim_model, altitude_m, throttle_norm=setup.throttle_cmd_norm,
                    guess=guess, airspeed_bounds_m_s=(0.5 * airspeed, 2.0 * airspeed),
                    **_fdm_options(setup))[1]
    except TrimFailure as err:
        raise FlightGenerationError(f"{setup.jsbsim_model}: no level-flight trim at "
                                    f"{altitude_m:g} m ({err})") from None


@functools.lru_cache(maxsize=64)
def _control_power(setup: FlightSetup, altitude_m: float) -> tuple[float, float]:
    """∂q̇/∂(nose-up surface) and ∂ṗ/∂(right roll surface) at trim [rad/s² per rad].

    Central differences of the angular accelerations of one step from the trim over
    ±0.02 of the normalised commands, with JSBSim's trim status on (the surfaces at
    their commanded position). (JSBSim's ``FGLinearization`` input matrix reads
    8–10 % more on the Flyer; the test suite cross-checks the two.)
    """
    level = _trim(setup, altitude_m)
    fdm = fly_trim(level, **_fdm_options(setup))
    fdm.set_trim_status(True)
    step = 0.02
    accelerations = []
    for sign in (1.0, -1.0):
        fdm.restart(dataclasses.replace(
            level.condition,
            pitch_command_norm=level.pitch_command_norm + sign * setup.pitch_nose_up_sign * step,
            roll_command_norm=level.roll_command_norm + sign * setup.roll_right_sign * step))
        accelerations.append(fdm.accelerations())
    up, down = accelerations
    power = {
        "pitch": (up[4] - down[4]) / (2 * step * setup.pitch_surface_range_rad),
        "roll": (up[3] - down[3]) / (2 * step * setup.roll_surface_range_rad),
    }
    for axis, value in power.items():
        if value <= 0.0:
            raise FlightGenerationError(
                f"{setup.jsbsim_model}: the {axis} command has the wrong sign or no effect "
                f"(∂ω̇/∂δ = {value:.3g} rad/s² per rad); check the {axis} sign in the setup"
            )
    return float(power["pitch"]), float(power["roll"])


def _euler_rates(p: float, q: float, r: float, phi: float, theta: float) -> tuple[float, float]:
    """φ̇ and θ̇ from body rates (3-2-1 Euler kinematics)."""
    sin_phi, cos_phi = math.sin(phi), math.cos(phi)
    phi_dot = p + math.tan(theta) * (q * sin_phi + r * cos_phi)
    theta_dot = q * cos_phi - r * sin_phi
    return phi_dot, theta_dot


def _jsbsim_seed(seed: int, index: int) -> int:
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0] % (2**31 - 1)) + 1


@functools.lru_cache(maxsize=32)
def _adapted_weights(aircraft: Aircraft, axis: str, task: str) -> PilotWeights:
    """Real-flight visual-and-motion weights (paper Table 1 rows), adapted once per process."""
    return adapt_weights(aircraft, axis, task, "visual-motion").weights


def _pilots(aircraft: Aircraft, setup: FlightSetup, maneuver: Maneuver,
            weights: Weights | None) -> dict[str, PilotController]:
    """Fresh pitch and roll PilotControllers with the adapted weights of each axis's task."""
    def adapted(axis: str) -> PilotWeights:
        task = maneuver.axis_task(axis)
        return weights[axis, task] if weights is not None else _adapted_weights(aircraft, axis,
                                                                                 task)

    return {axis: PilotController(aircraft.pilot, adapted(axis), setup.dt_s) for axis in AXES}


@dataclass
class _Flight:
    """One maneuver ready to fly: the aircraft at its trim, the pilots, the control gains."""

    maneuver: Maneuver
    setup: FlightSetup
    fdm: JsbsimFdm
    trim: Trim
    pilots: dict[str, PilotController]
    gains: tuple[float, float]
    jsbsim_seed: int
    theta_trim_rad: float
    gust_started: bool = False


def _set_up(maneuver: Maneuver, setup: FlightSetup, seed: int, index: int,
            aircraft: Aircraft, weights: Weights | None) -> _Flight:
    """Set-up: the pilots, the trim, the control gains k and the atmosphere (module steps 1–3)."""
    pilots = _pilots(aircraft, setup, maneuver, weights)
    level = _trim(setup, maneuver.altitude_m)
    pitch_power, roll_power = _control_power(setup, maneuver.altitude_m)
    gains = (aircraft.pitch_numerator[0] / aircraft.pitch_denominator[0] / pitch_power,
             aircraft.roll_numerator[0] / aircraft.roll_denominator[0] / roll_power)
    jsbsim_seed = _jsbsim_seed(seed, index)
    fdm = fly_trim(level, **_fdm_options(setup), atmosphere={
        "seed": jsbsim_seed, "turbulence_w20_m_s": maneuver.turbulence_w20_m_s,
        "turbulence_severity": maneuver.turbulence_severity,
        "turbulence_heading_rad": math.radians(maneuver.turbulence_heading_deg)})
    return _Flight(maneuver, setup, fdm, level, pilots, gains, jsbsim_seed,
                   fdm.read().attitude_rad[1])


def _check_flight(flight: _Flight, t: float, state: FlightState) -> None:
    """Raise :class:`FlightDeparture` if ``state`` is outside the setup's bounds."""
    setup, name = flight.setup, flight.maneuver.name
    phi, theta, _ = state.attitude_rad
    if state.ground_contact or state.height_m < setup.min_height_m:
        raise FlightDeparture(name, t, f"ground contact (CG height {state.height_m:.2f} m)")
    if abs(phi) > setup.max_bank_rad or abs(theta) > setup.max_pitch_rad:
        raise FlightDeparture(name, t, f"attitude φ = {math.degrees(phi):.1f}°, "
                                       f"θ = {math.degrees(theta):.1f}°")
    ratio = state.airspeed_m_s / flight.trim.airspeed_m_s
    low, high = setup.airspeed_band
    if not low <= ratio <= high:
        raise FlightDeparture(name, t, f"airspeed {ratio:.2f} × trim")
    low, high = setup.load_factor_limits
    if not low <= state.load_factor <= high:
        raise FlightDeparture(name, t, f"load factor {state.load_factor:.2f} outside "
                                       f"[{low:g}, {high:g}]")
    # what no flight record holds (the pilot's station, not only the CG's n_z): the pilot
    # model lost the aircraft, and the record must not blame the units
    for axes, values, limit, unit in (
            ("f_x f_y f_z", state.pilot_specific_force_m_s2, MAX_SPECIFIC_FORCE_M_S2, "m/s²"),
            ("p q r", state.rate_rad_s, MAX_ANGULAR_RATE_RAD_S, "rad/s")):
        for axis, value in zip(axes.split(), values, strict=True):
            if not abs(value) <= limit:
                raise FlightDeparture(name, t, f"{axis} = {value:.1f} {unit}, beyond the "
                                               f"±{limit:g} {unit} of a flight record")


def _commands(flight: _Flight, t: float, state: FlightState) -> tuple[float, float, float, float]:
    """The pilot's guidance (altitude hold plus the profiles) and the two control commands.

    Returns θ_c, φ_c [rad] and the normalised pitch and roll commands.
    """
    maneuver, setup, level = flight.maneuver, flight.setup, flight.trim
    phi, theta, _ = state.attitude_rad
    glide = level.airspeed_m_s * math.sin(level.gamma_rad)  # the trim's climb rate
    dh, dh_rate = profile_value(maneuver.altitude_profile_m, t)
    guidance = setup.altitude_gain_rad_per_m * (maneuver.altitude_m + glide * t + dh
                                                - state.height_m)
    guidance += setup.climb_rate_gain_rad_per_m_s * (glide + dh_rate - state.climb_rate_m_s)
    limit = setup.pitch_guidance_limit_rad
    pitch_offset, pitch_slope = profile_value(maneuver.pitch_profile_deg, t)
    theta_c = flight.theta_trim_rad + math.radians(pitch_offset) + min(max(guidance, -limit),
                                                                      limit)
    phi_c_deg, phi_slope = profile_value(maneuver.roll_profile_deg, t)
    phi_c = math.radians(phi_c_deg)
    phi_dot, theta_dot = _euler_rates(*state.rate_rad_s, phi, theta)
    p_dot, q_dot, _ = state.angular_acceleration_rad_s2
    u_pitch = flight.pilots["pitch"].step(theta_c - theta, math.radians(pitch_slope) - theta_dot,
                                          q_dot)
    u_roll = flight.pilots["roll"].step(phi_c - phi, math.radians(phi_slope) - phi_dot, p_dot)
    k_pitch, k_roll = flight.gains
    pitch_cmd = level.pitch_command_norm + (
        setup.pitch_nose_up_sign * k_pitch * u_pitch / setup.pitch_surface_range_rad)
    roll_cmd = level.roll_command_norm + (
        setup.roll_right_sign * k_roll * u_roll / setup.roll_surface_range_rad)
    return theta_c, phi_c, pitch_cmd, roll_cmd


def _fly(flight: _Flight) -> np.ndarray:
    """Fly: the lead-in, then the maneuver; one row of :data:`_COLUMNS` per sample."""
    maneuver, setup, fdm = flight.maneuver, flight.setup, flight.fdm
    n = round(maneuver.duration_s * setup.sample_rate_hz) + 1
    out = np.empty((n, len(_COLUMNS)))
    lead = round(setup.lead_in_s * setup.sample_rate_hz)
    for step in range(lead + n):
        i = step - lead
        t = i * setup.dt_s
        state = fdm.read()
        _check_flight(flight, t, state)
        theta_c, phi_c, pitch_cmd, roll_cmd = _commands(flight, t, state)
        if i >= 0:  # a step's values describe the aircraft as the pilot sees it now
            out[i] = (t, *state.pilot_specific_force_m_s2, *state.rate_rad_s,
                      *state.attitude_rad, state.height_m, state.airspeed_m_s, state.alpha_rad,
                      state.pitch_surface_rad, state.roll_surface_rad, theta_c, phi_c)
        fdm.command(pitch_cmd, roll_cmd)
        gust = maneuver.gust
        if gust is not None and not flight.gust_started and t >= gust.start_s:
            fdm.start_gust(gust.rise_s, gust.steady_s, gust.decay_s, gust.velocity_body_m_s)
            flight.gust_started = True
        fdm.step()
    # JSBSim's ψ is in [0, 2π): wrap to (−π, π] about the initial north, then unwrap.
    out[:, 9] = np.unwrap(np.angle(np.exp(1j * out[:, 9])))
    return out


def _record(flight: _Flight, seed: int, out: np.ndarray) -> FlightRecord:
    """Record: the samples as a :class:`FlightRecord` with the flight's metadata."""
    maneuver, setup, level, pilots = flight.maneuver, flight.setup, flight.trim, flight.pilots
    columns = dict(zip(_COLUMNS, out.T, strict=True))
    pitch_range, roll_range = setup.pitch_surface_range_rad, setup.roll_surface_range_rad
    return FlightRecord(
        t_s=columns["t"],
        specific_force_body=out[:, 1:4],
        angular_rate_body=out[:, 4:7],
        attitude=out[:, 7:10],
        metadata={
            "aircraft": setup.jsbsim_model,
            "maneuver": maneuver.name,
            "description": maneuver.description,
            "seed": seed,
            "jsbsim_seed": flight.jsbsim_seed,
            "generator": "cuebench.pilot.flight_generation (JSBSim + adapted pilot model)",
            "pilot_task": {axis: maneuver.axis_task(axis) for axis in pilots},
            "pilot_weights": {axis: pilots[axis].weights.to_dict() for axis in pilots},
            "control_gain_pitch": flight.gains[0],
            "control_gain_roll": flight.gains[1],
            "trim": {
                "airspeed_m_s": level.airspeed_m_s,
                "alpha_rad": level.alpha_rad,
                "pitch_command_norm": level.pitch_command_norm,
                "roll_command_norm": level.roll_command_norm,
                "yaw_command_norm": level.yaw_command_norm,
                "flight_path_rad": level.gamma_rad,
            },
            "turbulence_w20_m_s": maneuver.turbulence_w20_m_s,
            "turbulence_heading_deg": maneuver.turbulence_heading_deg,
            "pitch_saturated_fraction": float(np.mean(np.abs(out[:, 13]) >= 0.999 * pitch_range)),
            "roll_saturated_fraction": float(np.mean(np.abs(out[:, 14]) >= 0.999 * roll_range)),
            "units": dict(_EXTRA_UNITS),
        },
        extra={name: columns[name] for name in _COLUMNS[10:]},
    )


def fly_maneuver(
    maneuver: Maneuver,
    setup: FlightSetup | None = None,
    seed: int = 0,
    index: int = 0,
    *,
    aircraft: Aircraft | None = None,
    weights: Weights | None = None,
) -> FlightRecord:
    """Fly one maneuver in JSBSim with the pilot model; return its flight record.

    Set-up (:func:`_set_up`), fly (:func:`_fly`) and record (:func:`_record`).

    Parameters
    ----------
    maneuver : Maneuver
    setup : FlightSetup, optional
        Defaults to the shipped setup.
    seed : int
        Turbulence seed.
    index : int
        The maneuver's place in its set; with ``seed`` it seeds JSBSim's
        random generator, so the maneuvers of one set get different turbulence.
    aircraft : Aircraft, optional
        The linear model the pilot is adapted to (its control power sets the gains);
        default: ``load_aircraft(setup.linear_aircraft)``.
    weights : mapping (axis, task) → PilotWeights, optional
        The adapted pilot weights (real flight, visual and motion); default: adapted
        here, once per process and aircraft.

    Raises
    ------
    FlightDeparture
        Ground contact, or an attitude, airspeed or load factor out of the setup's bounds,
        or a specific force at the pilot's station or a rate that no flight record holds.
    FlightGenerationError
        No trim, or a control without effect.
    """
    setup = setup or FlightSetup()
    aircraft = aircraft if aircraft is not None else load_aircraft(setup.linear_aircraft)
    flight = _set_up(maneuver, setup, seed, index, aircraft, weights)
    return _record(flight, seed, _fly(flight))


def generate_flights(
    out_dir: str | os.PathLike[str],
    seed: int = 0,
    *,
    maneuvers: Sequence[str] | None = None,
    maneuver_file: str | os.PathLike[str] | None = None,
    maneuver_set: ManeuverSet | None = None,
    setup: FlightSetup | None = None,
    aircraft: Aircraft | None = None,
    weights: Weights | None = None,
    progress: bool = True,
) -> list[Path]:
    """Fly the maneuvers and write one flight file each into ``out_dir``.

    Every maneuver is flown before any file is written, so a departure leaves
    ``out_dir`` untouched. JSBSim's console goes to ``out_dir/jsbsim.log``.

    Parameters
    ----------
    out_dir : path-like
        Folder of the ``<maneuver>.csv`` (+ ``.json``) files.
    seed : int
        Turbulence seed; the same seed gives the same files.
    maneuvers : sequence of str, optional
        Names to fly (default: all of the file).
    maneuver_file : path-like, optional
        Maneuver set (default: ``pilot/data/maneuvers.toml``).
    maneuver_set : ManeuverSet, optional
        The maneuver set itself, in place of ``maneuver_file``.
    setup : FlightSetup, optional
        Overrides the set's setup (e.g. another JSBSim aircraft).
    aircraft, weights : optional
        The linear aircraft and the adapted weights (see :func:`fly_maneuver`).

    Returns
    -------
    list of Path
        The CSV files, in maneuver order.
    """
    if maneuver_set is None:
        maneuver_set = load_maneuvers(maneuver_file)
    elif maneuver_file is not None:
        raise FlightGenerationError("give a maneuver set or a maneuver file, not both")
    setup = setup or maneuver_set.setup
    selected = maneuver_set.select(maneuvers)
    indices = {m.name: i for i, m in enumerate(maneuver_set.maneuvers)}
    bar = Progress("flights generate", len(selected), enabled=progress)
    records = []
    with jsbsim_log(io.StringIO()) as console:
        for maneuver in selected:
            record = fly_maneuver(maneuver, setup, seed, indices[maneuver.name],
                                  aircraft=aircraft, weights=weights)
            records.append(record)
            bar.advance(f"{maneuver.name} ({maneuver.duration_s:g} s)")
    out_dir = Path(out_dir)
    paths = [write_flight_file(out_dir / f"{m.name}.csv", r)
             for m, r in zip(selected, records, strict=True)]
    atomic_write_text(out_dir / "jsbsim.log", console.getvalue())
    return paths
