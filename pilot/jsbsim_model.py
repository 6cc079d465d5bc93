"""A JSBSim aircraft trimmed in level flight and linearised into attitude transfer functions.

The recipe (JSBSim through :mod:`pilot.jsbsim_fdm`, trimmed by :mod:`pilot.jsbsim_trim`,
reduced with python-control):

1. **Level speeds.** The speeds the aircraft can hold level at the trim height:
   from 1.2 times its clean stall speed (:func:`pilot.jsbsim_trim.stall_speed_m_s`,
   the 1-g stall margin of FAR 25.107/23.73's reference speeds) upwards in 10 %
   steps, until no trim exists (the throttle is at full power), or, given a
   throttle, until the scan has passed the minimum-power speed and reached that
   throttle (each trim of a turboprop costs seconds of CPU). Given a throttle
   instead of an airspeed, the airspeed is solved for on the front side of the
   power curve (``scipy.optimize.brentq`` between two speeds of the scan).
2. **Trim.** Level flight (γ = 0) at the requested airspeed and height, the
   throttle solved for (:func:`pilot.jsbsim_trim.trim`); an aircraft without an
   air-breathing engine glides, power off.
3. **Linearisation.** Central differences of JSBSim's state derivatives on the held
   airframe at the trim (:mod:`pilot.jsbsim_linear`; the engines as settled at the
   trim). ``jsbsim.FGLinearization`` gives the same system where it returns (the
   c172p's: lateral block and inputs within 1e-3, short period within 0.1 %), but it
   crashes without an engine (the gliders), and its engine steady state
   (FGPropulsion::GetSteadyState, the 0.5 s march that :mod:`pilot.jsbsim_trim`
   avoids) had not returned after minutes of CPU for the PC-7 and the PA-28. The longitudinal
   states (Vt, α, θ, q) and lateral states (β, φ, p, r) are kept; engine rpm,
   position and heading are dropped. The pitch input is the normalised elevator
   command and the roll input the normalised aileron command, each multiplied
   by the sign that makes a positive input pitch nose up (q̇ > 0) or roll right
   (ṗ > 0), read from the linearisation's input matrix. θ/δe and φ/δa come from
   ``control.ss2tf`` and ``control.minreal``.
4. **Stability.** Each mode of the reduced models is named (short period and
   phugoid; roll, spiral and Dutch roll; a real unstable pitch root is a pitch
   divergence) with its period, damping and time to double. An aircraft that
   departs from its trim unpiloted within :data:`HOLD_DURATION_S` (the airspeed
   leaves ±2 %, the bank or pitch attitude changes by 10°, or it loses a third of
   its height) gets a warning naming the unstable modes: many aircraft drift
   through a lightly damped phugoid or a slow spiral, and the pilot model is there
   to fly them (whether it can is :mod:`pilot.jsbsim_aircraft`'s piloted check).

Examples
--------
>>> trim = trim_level_flight("c172p", airspeed_m_s=55.0, altitude_m=300.0)  # doctest: +SKIP
>>> model = linearise(trim)  # doctest: +SKIP
>>> model.pitch.poles()  # doctest: +SKIP
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import control
import numpy as np
from cuebench.pilot.jsbsim_fdm import JsbsimModelError, aircraft_folder
from cuebench.pilot.jsbsim_linear import held_linear_system
from cuebench.pilot.jsbsim_trim import (
    Trim,
    TrimFailure,
    fly_trim,
    stall_speed_m_s,
    trim,
)
from cuebench.pilot.validation import require_range
from scipy import optimize

__all__ = [
    "HOLD_DURATION_S",
    "HOLD_TOLERANCE",
    "LevelSpeeds",
    "LinearModel",
    "Mode",
    "airspeed_for_throttle",
    "level_speeds",
    "linearise",
    "modes",
    "stability_warnings",
    "trim_level_flight",
    "unpiloted_departure",
]

#: Length of the unpiloted flight from the trim [s] and its allowed airspeed deviation.
HOLD_DURATION_S = 30.0
HOLD_TOLERANCE = 0.02
#: Unpiloted attitude change [rad] and height loss (fraction) that count as a departure.
_HOLD_ATTITUDE_RAD = math.radians(10.0)
_HOLD_HEIGHT_FRACTION = 1.0 / 3.0
_LONGITUDINAL = ("Vt", "Alpha", "Theta", "Q")
_LATERAL = ("Beta", "Phi", "P", "R")
#: Scan of the level-flight speeds: from 1.2 V_stall, 10 % steps, at most 40 of them,
#: none faster than Mach 0.95 (the models' subsonic tables); it gives up when the first
#: six (to 2.1 V_stall) do not trim.
_SCAN_START = 1.2
_SCAN_STEP = 1.1
_SCAN_POINTS = 40
_SCAN_FIRST_FAILURES = 6
_SCAN_MACH = 0.95


@dataclass(frozen=True)
class LevelSpeeds:
    """The level-flight speeds of an aircraft at one height, and their throttles.

    Parameters
    ----------
    model : str
    altitude_m : float
    stall_speed_m_s : float
        Clean 1-g stall speed [m/s].
    airspeeds_m_s, throttles_norm : tuple of float
        The scan's speeds that trim, and the throttle of each [0, 1].
    """

    model: str
    altitude_m: float
    stall_speed_m_s: float
    airspeeds_m_s: tuple[float, ...]
    throttles_norm: tuple[float, ...]

    @property
    def front_side(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """Speeds and throttles from the minimum-throttle speed up."""
        front = int(np.argmin(self.throttles_norm))
        return self.airspeeds_m_s[front:], self.throttles_norm[front:]


@functools.lru_cache(maxsize=32)
def _trim(model: str, airspeed_m_s: float, altitude_m: float) -> Trim:
    return trim(model, altitude_m, airspeed_m_s=airspeed_m_s)[1]


@functools.lru_cache(maxsize=16)
def level_speeds(model: str, altitude_m: float, up_to_throttle: float = math.inf
                 ) -> LevelSpeeds:
    """The level-flight speeds of ``model`` at ``altitude_m`` (module recipe, step 1).

    ``up_to_throttle`` [0, 1]: stop at the first speed past the minimum-power speed whose
    throttle reaches it (the default scans to full power).

    Raises
    ------
    TrimFailure
        No speed of the scan trims: the message is the first and the last speed's reason.
    """
    stall, sound = stall_speed_m_s(model, altitude_m)
    speeds, throttles, failures = [], [], []
    tried = _SCAN_START * stall * _SCAN_STEP ** np.arange(_SCAN_POINTS)
    for speed in tried:
        if speed > _SCAN_MACH * sound or len(failures) == _SCAN_FIRST_FAILURES:
            break
        try:
            level = _trim(model, round(float(speed), 3), altitude_m)
        except TrimFailure as err:
            if speeds:
                break  # past the fastest trim
            failures.append(err)
            continue
        speeds.append(level.airspeed_m_s)
        throttles.append(level.throttle_norm)
        if level.gliding:
            break  # a glider: the slowest trimmed glide is enough
        if len(throttles) > 1 and throttles[-2] < throttles[-1] and \
                throttles[-1] >= up_to_throttle:
            break  # on the front side, at the throttle asked for
    if not speeds:
        first = failures[0] if failures else TrimFailure("no speed below Mach 0.95")
        last = "" if len(failures) < 2 else (
            f"; at {tried[len(failures) - 1]:.3g} m/s: {str(failures[-1]).split(': ', 2)[-1]}")
        raise TrimFailure(f"{model}: no level flight at {altitude_m:g} m from 1.2 x its stall "
                          f"speed ({stall:.3g} m/s) to {len(failures)} speeds up; at "
                          f"{_SCAN_START * stall:.3g} m/s: {str(first).split(': ', 2)[-1]}"
                          f"{last}", first.states)
    return LevelSpeeds(model, altitude_m, stall, tuple(speeds), tuple(throttles))


def trim_level_flight(model: str, airspeed_m_s: float, altitude_m: float) -> Trim:
    """Trim ``model`` in level flight at ``airspeed_m_s`` [m/s], ``altitude_m`` [m] above ground.

    Raises
    ------
    JsbsimModelError
        Unknown model, or no trim (:class:`pilot.jsbsim_trim.TrimFailure`).
    """
    require_range("airspeed_m_s", airspeed_m_s, 1.0, 1000.0, error=JsbsimModelError)
    require_range("altitude_m", altitude_m, 1.0, 20000.0, error=JsbsimModelError)
    aircraft_folder(model)
    return _trim(model, float(airspeed_m_s), float(altitude_m))


def airspeed_for_throttle(
    model: str, throttle_norm: float, altitude_m: float, *, clip: bool = False
) -> float:
    """The level-flight airspeed [m/s] at ``throttle_norm``, on the front side of the power curve.

    ``clip``: a throttle outside the aircraft's level-flight range is replaced by
    the nearest end of the range (instead of an error). A glider's only speed is its
    slowest trimmed glide.
    """
    require_range("throttle_norm", throttle_norm, 0.0, 1.0, error=JsbsimModelError)
    scan = level_speeds(model, altitude_m, throttle_norm)
    speeds, throttles = scan.front_side
    if clip:
        throttle_norm = min(max(throttle_norm, throttles[0]), max(throttles))
        if throttle_norm >= max(throttles):
            return speeds[int(np.argmax(throttles))]
        if len(speeds) == 1:
            return speeds[0]
    for (v0, t0), (v1, t1) in zip(
        zip(speeds, throttles, strict=True), zip(speeds[1:], throttles[1:], strict=True),
        strict=False,
    ):
        if t0 <= throttle_norm <= t1:
            def excess(v: float) -> float:
                return _trim(model, float(v), altitude_m).throttle_norm - throttle_norm

            return float(optimize.brentq(excess, v0, v1, xtol=0.01))
    raise JsbsimModelError(
        f"{model}: no level flight at throttle {throttle_norm:g} and {altitude_m:g} m "
        f"(level trims from {speeds[0]:.3g} to {speeds[-1]:.3g} m/s need throttle "
        f"{min(throttles):.3g}–{max(throttles):.3g})"
    )


@dataclass(frozen=True)
class LinearModel:
    """Pitch and roll attitude transfer functions of a trimmed JSBSim aircraft.

    Parameters
    ----------
    trim : Trim
    pitch, roll : control.TransferFunction
        θ/δe and φ/δa [rad per unit normalised command], positive input nose up / right roll.
    pitch_nose_up_sign, roll_right_sign : float
        Sign of the JSBSim command that pitches nose up / rolls right.
    eigenvalues : numpy.ndarray
        Eigenvalues of JSBSim's full linearised system matrix (all states).
    longitudinal, lateral : control.StateSpace
        The reduced state-space models (Vt [ft/s], α, θ, q) and (β, φ, p, r).
    """

    trim: Trim
    pitch: control.TransferFunction
    roll: control.TransferFunction
    pitch_nose_up_sign: float
    roll_right_sign: float
    eigenvalues: np.ndarray
    longitudinal: control.StateSpace
    lateral: control.StateSpace


def _clean(coefficients: np.ndarray) -> list[float]:
    """Drop the round-off leading coefficients of ss2tf, 6 significant digits."""
    values = np.real(np.asarray(coefficients, dtype=complex)).ravel()
    values[np.abs(values) < 1e-9 * np.max(np.abs(values))] = 0.0
    values = np.trim_zeros(values, "f")
    return [float(f"{v:.6g}") for v in values]


def _reduced_tf(a, b, c) -> control.TransferFunction:
    tf = control.minreal(control.ss2tf(control.ss(a, b, c, 0.0)), verbose=False)
    num, den = tf.num[0][0], tf.den[0][0]
    num, den = np.asarray(num) / den[0], np.asarray(den) / den[0]
    return control.tf(_clean(num), _clean(den))


def linearise(trim_: Trim) -> LinearModel:
    """Linearise ``trim_``'s aircraft (module recipe, step 3)."""
    system = held_linear_system(fly_trim(trim_), trim_.condition)
    a, b = system.a, system.b
    states, inputs = list(system.states), list(system.inputs)
    models, signs = {}, {}
    for axis, kept, command, rate, attitude in (
        ("pitch", _LONGITUDINAL, "DeCmd", "Q", "Theta"),
        ("roll", _LATERAL, "DaCmd", "P", "Phi"),
    ):
        rows = [states.index(name) for name in kept]
        column = b[rows, inputs.index(command)][:, None]
        effect = column[kept.index(rate), 0]
        if effect == 0.0:
            raise JsbsimModelError(f"{trim_.model}: the {axis} command has no effect at trim")
        signs[axis] = float(np.sign(effect))
        output = np.zeros((1, len(kept)))
        output[0, kept.index(attitude)] = 1.0
        models[axis] = control.ss(a[np.ix_(rows, rows)], signs[axis] * column, output, 0.0)
    return LinearModel(
        trim=trim_,
        pitch=_reduced_tf(models["pitch"].A, models["pitch"].B, models["pitch"].C),
        roll=_reduced_tf(models["roll"].A, models["roll"].B, models["roll"].C),
        pitch_nose_up_sign=signs["pitch"],
        roll_right_sign=signs["roll"],
        eigenvalues=np.linalg.eigvals(a),
        longitudinal=models["pitch"],
        lateral=models["roll"],
    )


@dataclass(frozen=True)
class Mode:
    """A named mode of the reduced linear models: its pole (upper half-plane)."""

    name: str
    pole: complex

    @property
    def unstable(self) -> bool:
        return self.pole.real > 0.0

    @property
    def period_s(self) -> float:
        """Period of an oscillatory mode [s] (inf for a real one)."""
        return 2.0 * math.pi / self.pole.imag if self.pole.imag > 0.0 else math.inf

    @property
    def damping(self) -> float:
        omega = abs(self.pole)
        return -self.pole.real / omega if omega > 0.0 else 1.0

    @property
    def time_to_double_s(self) -> float:
        """ln 2 / σ of an unstable mode [s] (inf for a stable one)."""
        return math.log(2.0) / self.pole.real if self.unstable else math.inf

    def describe(self) -> str:
        """e.g. ``phugoid (period 41 s, damping -0.02, doubles in 230 s)``."""
        parts = [f"period {self.period_s:.3g} s"] if math.isfinite(self.period_s) else []
        parts.append(f"damping {self.damping:.2g}" if parts else f"pole {self.pole.real:+.3g}/s")
        if self.unstable:
            parts.append(f"doubles in {self.time_to_double_s:.3g} s")
        return f"{self.name} ({', '.join(parts)})"


def _named(poles: np.ndarray, axis: str) -> list[Mode]:
    upper = sorted((complex(p) for p in poles if p.imag >= 0.0), key=abs)
    complex_, real = [p for p in upper if p.imag > 1e-9], [p for p in upper if p.imag <= 1e-9]
    named = []
    if axis == "pitch":
        names = ["phugoid", "short period"] if len(complex_) == 2 else (
            ["short period"] if len(complex_) == 1 and len(real) == 2 else
            [f"pitch oscillation {i + 1}" for i in range(len(complex_))])
        named += [Mode(name, p) for name, p in zip(names, complex_, strict=True)]
        for p in real:
            named.append(Mode("pitch divergence" if p.real > 0.0 and abs(p) > 0.1 else
                              "phugoid (aperiodic)" if abs(p) <= 0.1 else "pitch subsidence", p))
    else:
        named += [Mode("Dutch roll" if i == len(complex_) - 1 else f"lateral oscillation {i + 1}",
                       p) for i, p in enumerate(complex_)]
        if real:
            named.append(Mode("spiral", real[0]))
            named += [Mode("roll", p) for p in real[1:]]
    return named


def modes(linear: LinearModel) -> list[Mode]:
    """The named modes of the reduced longitudinal and lateral models (module step 4)."""
    return (_named(np.linalg.eigvals(linear.longitudinal.A), "pitch")
            + _named(np.linalg.eigvals(linear.lateral.A), "roll"))


def unpiloted_departure(trim_: Trim, duration_s: float = HOLD_DURATION_S) -> str | None:
    """Fly ``trim_`` unpiloted for ``duration_s``; what leaves its bounds first, or None.

    The bounds (module step 4): airspeed ±2 %, bank and pitch ±10° of the trim, a third
    of the height, no ground contact.
    """
    fdm = fly_trim(trim_)
    start = fdm.read()
    for _ in range(round(duration_s / fdm.dt_s)):
        fdm.step()
        state = fdm.read()
        t = state.t_s - start.t_s
        if not fdm.finite() or state.ground_contact:
            return f"{t:.1f} s: ground contact"
        change = state.airspeed_m_s / start.airspeed_m_s - 1.0
        if abs(change) > HOLD_TOLERANCE:
            return f"{t:.1f} s: airspeed {change:+.1%}"
        for name, index in (("bank", 0), ("pitch attitude", 1)):
            delta = state.attitude_rad[index] - start.attitude_rad[index]
            if abs(delta) > _HOLD_ATTITUDE_RAD:
                return f"{t:.1f} s: {name} {math.degrees(delta):+.0f} deg"
        if state.height_m < (1.0 - _HOLD_HEIGHT_FRACTION) * start.height_m:
            return f"{t:.1f} s: height {state.height_m:.0f} m"
    return None


def stability_warnings(linear: LinearModel) -> list[str]:
    """One line if the aircraft departs from its trim unpiloted, naming its unstable modes."""
    departure = unpiloted_departure(linear.trim)
    if departure is None:
        return []
    unstable = [mode.describe() for mode in modes(linear) if mode.unstable]
    cause = ("unstable: " + "; ".join(unstable)) if unstable else \
        "no unstable mode of the reduced models: a lightly damped one, or a dropped state"
    return [f"{linear.trim.model}: unpiloted, it departs from its trim after {departure} "
            f"({cause}); the pilot model flies it"]
