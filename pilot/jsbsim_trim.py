"""Steady-flight trim of a JSBSim aircraft, with its engines at their real steady state.

The trim (:func:`trim`) finds the steady straight flight of a :class:`JsbsimFdm`
at a given airspeed (the throttle solved for) or a given throttle (the airspeed
solved for): level flight, or, for an aircraft without an air-breathing engine
(a glider, a rocket plane, the Shuttle), the power-off glide (the flight-path
angle solved for). It solves, in JSBSim's own pairing of states and controls
(FGTrim, ``tFull``):

- **inner**: angle of attack, elevator, aileron, rudder and bank so that
  ẇ = q̇ = ṗ = ṙ = v̇ = 0, with ``scipy.optimize.least_squares`` (bounded: the
  aerodynamic model's α limits, commands in [−1, 1], |φ| ≤ 0.1 rad) on the
  accelerations of the held airframe, with JSBSim's trim status on (actuators and
  filters pass their input through, as in JSBSim's own trim): α by a wind, the
  attitude and bank by their share of gravity (:meth:`_Problem.inner_residual`),
  then checked from a restart at the solution;
- **outer**: the throttle (or the airspeed, or the flight-path angle) so that
  u̇ = 0, bracketed from the guess outwards and solved with ``scipy.optimize.brentq``.
  Before each outer evaluation the engines, propellers and control systems run to
  their steady state by time stepping with the airframe held at the condition
  (:meth:`JsbsimFdm.frozen`).

The solve aims at JSBSim's own tolerances (FGTrim): 1e-3 ft/s² on u̇, v̇, ẇ (3e-4 m/s²)
and 1e-4 rad/s² on ṗ, q̇, ṙ. A trim is accepted within 1e-3 m/s² and 1e-3 rad/s²
(:data:`ACCEPTED_LINEAR_M_S2`, :data:`ACCEPTED_ANGULAR_RAD_S2`): some engines' governors
never settle to FGTrim's figures (a turboprop's N1 and propeller creep by ~1e-6 rad/s²
per step), and a residual that small is steady flight for a simulator's pilot, 50 times
below the otoliths' threshold of specific force (about 0.05 m/s²) and 9 times below the
semicircular canals' of angular acceleration (about 0.5 °/s², 8.7e-3 rad/s²; Benson
et al. 1986), and the pilot model flies the aircraft from the trim in any case.

**Why not JSBSim's FGTrim.** It brings the engines to their steady state with
FGPropulsion::GetSteadyState, which marches each engine alone with a 0.5 s step.
For some engines that step lands far from the engine's real steady state, and
the trim then fails at every speed (measured here at 75 m/s: the B-17's four
engines give −8 kN at 20 % throttle by GetSteadyState and settle at +8.5 kN at
70 % by time stepping; at 48 m/s the PA-28's engine turns at 1650 rpm by
GetSteadyState, 2520 rpm by time stepping), or, not converging, takes 6000
iterations per engine and call (35 s per failed trim of the c310). A turboprop
(FGTurboProp) delivers no power at all while JSBSim trims (its trim phase), and
its N1 drops to idle at the first step after every ``run_ic``: so the inner solve
keeps the airframe held instead of restarting it.

When there is no trim, :class:`TrimFailure` names the state that did not
converge, the control that trims it, the control's value (at its limit when
that is the reason) and the residual.

Examples
--------
>>> fdm, level = trim("c172p", altitude_m=300.0, airspeed_m_s=55.0)  # doctest: +SKIP
>>> round(level.throttle_norm, 2)  # doctest: +SKIP
0.62
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from cuebench.pilot.jsbsim_fdm import Condition, JsbsimFdm, JsbsimModelError
from cuebench.pilot.units import GRAVITY_M_S2, M_PER_FT
from cuebench.pilot.validation import require_range
from scipy import optimize

__all__ = [
    "ACCEPTED_ANGULAR_RAD_S2",
    "ACCEPTED_LINEAR_M_S2",
    "GLIDING_ENGINES",
    "Trim",
    "TrimFailure",
    "TrimState",
    "engines_settle",
    "excess_acceleration_m_s2",
    "fly_trim",
    "stall_speed_m_s",
    "trim",
]

#: Engine types that do not sustain level flight (rocket burns last minutes): with only
#: these, or none, the aircraft is trimmed in its power-off glide.
GLIDING_ENGINES = ("rocket",)
#: Converged: |u̇|, |v̇|, |ẇ| ≤ 3.048e-4 m/s² and |ṗ|, |q̇|, |ṙ| ≤ 1e-4 rad/s² (FGTrim's).
_LINEAR_TOLERANCE_M_S2 = 1e-3 * M_PER_FT
_ANGULAR_TOLERANCE_RAD_S2 = 1e-4
#: Accepted residuals of a trim (module docstring) [m/s², rad/s²].
ACCEPTED_LINEAR_M_S2 = 1e-3
ACCEPTED_ANGULAR_RAD_S2 = 1e-3
#: Settled: every acceleration changes by less than a tenth of its tolerance over 0.25 s.
_SETTLE_WINDOW_S = 0.25
_SETTLE_LIMIT_S = 40.0
#: The mean of a governor's limit cycle is taken over this [s] (:func:`engines_settle`).
_CYCLE_WINDOW_S = 1.0
#: Settling after a restart of the inner solve [s]: the restart moves a governor by one step.
_RESETTLE_S = 2.0
_MAX_BANK_RAD = 0.1
#: Passes of the inner solve: held airframe, then restarted at its solution.
_INNER_PASSES = 4
#: The inner unknowns and the residual each one trims (FGTrim's pairing).
_INNER = ("alpha_rad", "pitch_command_norm", "roll_command_norm", "yaw_command_norm", "phi_rad")
_INNER_STATES = ("wdot", "qdot", "pdot", "rdot", "vdot")
_CONTROL_NAMES = {"alpha_rad": "angle of attack", "pitch_command_norm": "elevator",
                  "roll_command_norm": "aileron", "yaw_command_norm": "rudder",
                  "phi_rad": "bank", "throttle_norm": "throttle",
                  "airspeed_m_s": "airspeed", "gamma_rad": "flight-path angle"}
#: Index of each state in :meth:`JsbsimFdm.accelerations`.
_STATE_INDEX = {"udot": 0, "vdot": 1, "wdot": 2, "pdot": 3, "qdot": 4, "rdot": 5}


@dataclass(frozen=True)
class Trim:
    """A steady straight flight of a JSBSim aircraft.

    Parameters
    ----------
    model : str
        JSBSim aircraft name.
    airspeed_m_s, altitude_m : float
        True airspeed [m/s] and CG height above ground [m].
    throttle_norm : float
        Every engine's throttle [0, 1] (0 in a glide).
    alpha_rad, theta_rad, phi_rad, gamma_rad : float
        Angle of attack, pitch attitude, bank and flight-path angle [rad]
        (γ = 0: level flight; γ < 0: a power-off glide).
    pitch_command_norm, roll_command_norm, yaw_command_norm : float
        Elevator, aileron and rudder commands at trim [−1, 1].
    lateral_trimmed : bool
        Whether ṗ, ṙ and v̇ are trimmed too; False: the lateral controls could not null
        them, and are neutral (the pilot model holds the wings level).
    mass_kg : float
        The aircraft's mass as JSBSim loads it (fuel and payload of its files) [kg].
    """

    model: str
    airspeed_m_s: float
    altitude_m: float
    throttle_norm: float
    alpha_rad: float
    theta_rad: float
    pitch_command_norm: float
    roll_command_norm: float
    yaw_command_norm: float = 0.0
    phi_rad: float = 0.0
    gamma_rad: float = 0.0
    lateral_trimmed: bool = True
    mass_kg: float = 0.0

    @property
    def condition(self) -> Condition:
        """The JSBSim condition that flies this trim."""
        return Condition(self.altitude_m, self.airspeed_m_s, self.alpha_rad, self.gamma_rad,
                         self.phi_rad, self.pitch_command_norm, self.roll_command_norm,
                         self.yaw_command_norm, self.throttle_norm)

    @property
    def gliding(self) -> bool:
        return self.gamma_rad < 0.0


@dataclass(frozen=True)
class TrimState:
    """A state the trim did not null: its residual and the control that trims it."""

    state: str
    residual: float
    control: str
    control_value: float
    at_limit: bool

    def describe(self) -> str:
        """e.g. ``udot −0.41 m/s² with the throttle at its limit 1``."""
        unit = "m/s²" if self.state in ("udot", "vdot", "wdot") else "rad/s²"
        where = "at its limit" if self.at_limit else "at"
        return (f"{self.state} {self.residual:+.3g} {unit} with the {self.control} "
                f"{where} {self.control_value:.3g}")


class TrimFailure(JsbsimModelError):
    """No trim: ``states`` are the states that did not converge, the primary one first."""

    def __init__(self, message: str, states: tuple[TrimState, ...] = ()) -> None:
        super().__init__(message)
        self.states = states


def _tolerances(accepted: bool = False) -> np.ndarray:
    """|u̇ v̇ ẇ ṗ q̇ ṙ| of a converged trim: FGTrim's, or the accepted ones."""
    linear, angular = ((ACCEPTED_LINEAR_M_S2, ACCEPTED_ANGULAR_RAD_S2) if accepted else
                       (_LINEAR_TOLERANCE_M_S2, _ANGULAR_TOLERANCE_RAD_S2))
    return np.array([linear, linear, linear, angular, angular, angular])


@dataclass(frozen=True)
class _Settling:
    """How the engines and systems ran at a held condition (:func:`engines_settle`)."""

    steps: int | None  # to the steady state; None: not within the limit
    accelerations: np.ndarray  # at the last step (u̇ v̇ ẇ ṗ q̇ ṙ)
    ripple: np.ndarray  # peak to peak over the last window

    def unsettled(self) -> str:
        """The state that moves most against its tolerance, as words (no colon: the
        caller's message keeps its own)."""
        if not np.all(np.isfinite(self.accelerations)):
            return "JSBSim's accelerations became NaN, its engine model failed"
        tolerance = 0.1 * _tolerances()
        worst = int(np.argmax(self.ripple / tolerance))
        unit = "m/s²" if worst < 3 else "rad/s²"
        state = list(_STATE_INDEX)[worst].replace("dot", "̇")
        return (f"{state} ripples {self.ripple[worst]:.2g} {unit} peak to peak in "
                f"{_SETTLE_WINDOW_S:g} s (steady ≤ {tolerance[worst]:.2g}), "
                f"a hunting governor")


def engines_settle(fdm: JsbsimFdm, limit_s: float = _SETTLE_LIMIT_S) -> _Settling:
    """Run the engines and systems to their steady state at the condition set last.

    The airframe is held (:meth:`JsbsimFdm.frozen`). Steady: every acceleration changes
    by less than a tenth of its tolerance over :data:`_SETTLE_WINDOW_S`; or, not so by
    ``limit_s``, for a governor that hunts in a limit cycle (of a period well below
    :data:`_CYCLE_WINDOW_S`), the mean of each acceleration over the last
    :data:`_CYCLE_WINDOW_S` changed by less than a tenth of its tolerance in the last
    :data:`_SETTLE_WINDOW_S` while its ripple stays within the accepted residual (module
    docstring): steady in the mean, and the accelerations are those means. An engine that
    settles sample by sample within the limit is never judged by its mean.
    """
    dt = fdm.dt_s
    window = deque(maxlen=max(round(_SETTLE_WINDOW_S / dt), 8))
    cycle = deque(maxlen=max(round(_CYCLE_WINDOW_S / dt), 32))
    tolerance, accepted = 0.1 * _tolerances(), _tolerances(True)
    steps = round(limit_s / dt)
    means = deque(maxlen=window.maxlen + 1)  # of the cycle window, over the last steps
    with fdm.frozen():
        for step in range(steps):
            window.append(fdm.accelerations())
            cycle.append(window[-1])
            if step >= steps - means.maxlen and len(cycle) == cycle.maxlen:
                means.append(np.mean(cycle, axis=0))
            if len(window) == window.maxlen and np.all(np.ptp(window, axis=0) <= tolerance):
                return _Settling(step + 1, window[-1], np.ptp(window, axis=0))
    # not steady sample by sample within the limit: a limit cycle, steady in its mean?
    if len(means) == means.maxlen and np.all(np.abs(means[-1] - means[0]) <= tolerance) \
            and np.all(np.ptp(cycle, axis=0) <= accepted):
        return _Settling(steps, means[-1], np.ptp(window, axis=0))
    return _Settling(None, window[-1], np.ptp(window, axis=0))


class _Problem:
    """One trim: the aircraft, what is held fixed, the current estimate."""

    def __init__(self, fdm: JsbsimFdm, condition: Condition, outer: str,
                 lateral: bool = True) -> None:
        self.fdm = fdm
        self.condition = condition
        self.outer = outer
        self.lateral = lateral
        low, high = fdm.alpha_limits_rad
        bounds = {"alpha_rad": (max(low, -0.25), min(high, 0.45)),
                  "pitch_command_norm": (-1.0, 1.0), "roll_command_norm": (-1.0, 1.0),
                  "yaw_command_norm": (-1.0, 1.0), "phi_rad": (-_MAX_BANK_RAD, _MAX_BANK_RAD)}
        self.inner = [name for name in _INNER[:2 + 3 * lateral]
                      if name != "yaw_command_norm" or fdm.has_yaw_command]
        self.bounds = [bounds[name] for name in self.inner]
        self.states = [_INNER_STATES[_INNER.index(name)] for name in self.inner]
        self.scale = np.array([_tolerances()[_STATE_INDEX[s]] for s in self.states])
        self.steady_state_helps = True
        self.held_theta_rad = 0.0
        self.outer_bounds = _OUTER_BOUNDS.get(outer, (-math.inf, math.inf))  # _solve's

    def with_inner(self, x: np.ndarray) -> Condition:
        return dataclasses.replace(self.condition, **dict(zip(self.inner, map(float, x),
                                                              strict=True)))

    def inner_residual(self, x: np.ndarray) -> np.ndarray:
        """The inner states at ``x``, scaled by their tolerances, on the held airframe.

        α by a wind (:meth:`JsbsimFdm.held_accelerations`), the attitude θ = α + γ and the
        bank φ by their share of gravity (no rates, so gravity is all they change):
        u̇ −g sin θ, v̇ g cos θ sin φ, ẇ g cos θ cos φ, against the held state's θ₀, φ₀ = 0.
        """
        condition = self.with_inner(x)
        accelerations = self.fdm.held_accelerations(
            condition.alpha_rad, condition.pitch_command_norm, condition.roll_command_norm,
            condition.yaw_command_norm)
        theta, phi = condition.alpha_rad + condition.gamma_rad, condition.phi_rad
        theta0 = self.held_theta_rad
        accelerations[0] -= GRAVITY_M_S2 * (math.sin(theta) - math.sin(theta0))
        accelerations[1] += GRAVITY_M_S2 * math.cos(theta) * math.sin(phi)
        accelerations[2] += GRAVITY_M_S2 * (math.cos(theta) * math.cos(phi) - math.cos(theta0))
        return np.array([accelerations[_STATE_INDEX[s]] for s in self.states]) / self.scale

    def inner_jacobian(self, x: np.ndarray) -> np.ndarray:
        """Forward differences of :meth:`inner_residual` with absolute steps (scipy's
        relative steps vanish at a zero command, and JSBSim's tables are piecewise
        linear, so a step of 1e-4 rad or 1e-3 of a command sees their slope)."""
        base = self.inner_residual(x)
        columns = []
        for i, name in enumerate(self.inner):
            step = 1e-4 if name in ("alpha_rad", "phi_rad") else 1e-3
            if x[i] + step > self.bounds[i][1]:
                step = -step
            shifted = x.copy()
            shifted[i] += step
            columns.append((self.inner_residual(shifted) - base) / step)
        return np.column_stack(columns)

    def solve_inner(self) -> np.ndarray:
        """Null ẇ, q̇, ṗ, ṙ, v̇ (module docstring); update the condition; the accelerations.

        Least squares on the held airframe (:meth:`inner_residual`), then a restart at the
        solution with the engines settled; repeated (at most :data:`_INNER_PASSES` times)
        until the restarted state holds the solution within tolerance. The held airframe
        differs from the restarted one (in the second order of the change of α, and by the
        engines' settling: a propeller's slipstream and torque). Where those passes do not
        converge (the PC-7's), up to :data:`_INNER_PASSES` more settle the engines after
        each restart, before the held solve, and solve the held residual plus that
        difference at the last estimate (a defect correction), so they converge on the
        restarted state's trim, not the held one's. (Every aircraft that the plain passes
        trim keeps its trim to the last digit: the shipped designs' flights.)
        """
        defect, settled = np.zeros(len(self.states)), None
        low, high = np.array(self.bounds).T
        for attempt in range(2 * _INNER_PASSES):
            corrected = attempt >= _INNER_PASSES
            self.fdm.restart(dataclasses.replace(self.condition, phi_rad=0.0))
            if corrected:
                engines_settle(self.fdm, _RESETTLE_S)  # a restart moves a turboprop's governor
            self.held_theta_rad = self.fdm.read().attitude_rad[1]
            x0 = np.clip([getattr(self.condition, name) for name in self.inner], low, high)
            with self.fdm.frozen():
                if corrected:
                    defect = settled - self.inner_residual(x0)
                result = optimize.least_squares(
                    lambda x, d=defect: self.inner_residual(x) + d, x0,
                    jac=self.inner_jacobian, bounds=(low, high), method="trf", x_scale="jac",
                    xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=50)
                self.fdm.calm()
            self.condition = self.with_inner(result.x)
            accelerations = self.settled_accelerations()
            settled = np.array([accelerations[_STATE_INDEX[s]] for s in self.states]) / self.scale
            if np.all(np.abs(settled) <= 1.0):
                break
        return accelerations

    def evaluate(self, value: float) -> float:
        """u̇ [m/s²] with the outer unknown at ``value``, the engines settled, the rest trimmed."""
        self.condition = dataclasses.replace(self.condition, **{self.outer: float(value)})
        self.fdm.restart(self.condition)
        if self.steady_state_helps:
            self.fdm.steady_engines()
        settled = engines_settle(self.fdm)
        if settled.steps is None:
            thrust = self.fdm.thrust_n
            if self.fdm.engine_count and abs(thrust) < 1e-3 * self.fdm.weight_n:
                raise TrimFailure(f"{self.fdm.model}: its engines do not run in JSBSim "
                                  f"(thrust {thrust:.3g} N at {_CONTROL_NAMES[self.outer]} "
                                  f"{value:.3g})")
            raise TrimFailure(
                f"{self.fdm.model}: the engines do not settle in {_SETTLE_LIMIT_S:g} s at "
                f"{_CONTROL_NAMES[self.outer]} {value:.3g} ({settled.unsettled()})")
        # GetSteadyState first saves the time march where it lands on the steady state;
        # where the march still takes more than a second, it is not used again.
        self.steady_state_helps &= settled.steps * self.fdm.dt_s < 1.0
        return float(self.solve_inner()[0])

    def settled_accelerations(self) -> np.ndarray:
        """The accelerations at the current estimate, the engines settled again.

        Each ``run_ic`` of the inner solve leaves a turboprop one step at idle power
        (:meth:`JsbsimFdm.restart`); the time march with the airframe held puts its
        propeller back at speed before u̇ is read.
        """
        self.fdm.restart(self.condition)
        settled = engines_settle(self.fdm)
        if settled.steps is None:
            raise TrimFailure(f"{self.fdm.model}: the engines do not settle again at "
                              f"{_CONTROL_NAMES[self.outer]} "
                              f"{getattr(self.condition, self.outer):.3g} "
                              f"({settled.unsettled()})")
        return settled.accelerations

    def converged(self) -> bool:
        """Whether u̇ and the inner states are within the accepted residuals now."""
        accelerations, tolerance = np.abs(self.settled_accelerations()), _tolerances(True)
        return all(accelerations[_STATE_INDEX[s]] <= tolerance[_STATE_INDEX[s]]
                   for s in ("udot", *self.states))

    def failure(self, where: str) -> TrimFailure:
        """The states that did not converge at the current estimate, as a one-line error."""
        accelerations = self.settled_accelerations()
        tolerance = _tolerances(True)
        rows = []
        for state in ("udot", *self.states):
            residual = accelerations[_STATE_INDEX[state]]
            if abs(residual) <= tolerance[_STATE_INDEX[state]]:
                continue
            name = self.outer if state == "udot" else self.inner[self.states.index(state)]
            value = getattr(self.condition, name)
            bounds = (self.outer_bounds if name == self.outer
                      else self.bounds[self.inner.index(name)])
            at_limit = bool(np.isclose(value, bounds, atol=1e-6).any())
            rows.append(TrimState(state, residual, _CONTROL_NAMES[name], value, at_limit))
        rows.sort(key=lambda row: not row.at_limit)
        what = "; ".join(row.describe() for row in rows) or "no state left"
        return TrimFailure(f"{self.fdm.model}: no steady flight {where}: {what}", tuple(rows))


#: Bounds of the outer unknowns (the airspeed's are the caller's).
_OUTER_BOUNDS = {"throttle_norm": (0.0, 1.0), "gamma_rad": (-0.6, 0.0)}
#: Sign of ∂u̇/∂(outer unknown): more throttle accelerates; more airspeed or a shallower
#: glide decelerates.
_OUTER_SLOPE = {"throttle_norm": 1.0, "airspeed_m_s": -1.0, "gamma_rad": -1.0}


def _bracket(residual, start: float, step: float, bounds: tuple[float, float],
             slope: float) -> tuple[float, float] | None:
    """An interval around the root of ``residual`` from ``start`` outwards (``slope``: the
    sign of its derivative), or None when a bound is reached first."""
    low, high = bounds
    value = start
    current = residual(value)
    if current == 0.0:
        return value, value
    direction = -math.copysign(1.0, current * slope)
    while True:
        nxt = min(max(value + direction * step, low), high)
        if nxt == value:
            return None
        following = residual(nxt)
        if following == 0.0 or math.copysign(1.0, following) != math.copysign(1.0, current):
            return (value, nxt) if value < nxt else (nxt, value)
        value, current, step = nxt, following, 2.0 * step


def trim(
    model: str,
    altitude_m: float,
    *,
    airspeed_m_s: float | None = None,
    throttle_norm: float | None = None,
    guess: Condition | None = None,
    airspeed_bounds_m_s: tuple[float, float] = (1.0, 1000.0),
    dt_s: float = 1.0 / 120.0,
    pitch_command: str = "fcs/elevator-cmd-norm",
    roll_command: str = "fcs/aileron-cmd-norm",
) -> tuple[JsbsimFdm, Trim]:
    """Trim ``model`` in steady straight flight at ``altitude_m`` [m] above ground.

    Give ``airspeed_m_s`` (the throttle, or in a glide the flight-path angle, is
    solved for) or ``throttle_norm`` (the airspeed is solved for, from
    ``guess.airspeed_m_s`` within ``airspeed_bounds_m_s``). An aircraft that glides
    (:data:`GLIDING_ENGINES`) glides power off at ``airspeed_m_s``, or at the guess's
    airspeed.

    Returns
    -------
    fdm : JsbsimFdm
        The aircraft at the trim, its engines settled, ready to fly.
    trim : Trim

    Raises
    ------
    TrimFailure
        No steady flight: the message names the state left and its control.
    """
    if (airspeed_m_s is None) == (throttle_norm is None):
        raise ValueError("give airspeed_m_s or throttle_norm")
    require_range("altitude_m", altitude_m, 1.0, 20000.0, error=JsbsimModelError)
    fdm = JsbsimFdm(model, dt_s, pitch_command=pitch_command, roll_command=roll_command)
    gliding = all(kind in GLIDING_ENGINES for kind in fdm.engine_types)
    start = guess or Condition(altitude_m, airspeed_m_s or 50.0, alpha_rad=0.03)
    if airspeed_m_s is not None or gliding:
        airspeed_m_s = start.airspeed_m_s if airspeed_m_s is None else airspeed_m_s
        require_range("airspeed_m_s", airspeed_m_s, 1.0, 1000.0, error=JsbsimModelError)
        outer, first, step = ("gamma_rad", -0.05, 0.03) if gliding else ("throttle_norm",
                                                                        0.5, 0.1)
        if guess is not None and not gliding and guess.throttle_norm is not None:
            first = guess.throttle_norm
        start = dataclasses.replace(start, airspeed_m_s=airspeed_m_s)
        bounds = _OUTER_BOUNDS[outer]
        where = f"at {airspeed_m_s:.4g} m/s, {altitude_m:g} m"
    else:
        require_range("throttle_norm", throttle_norm, 0.0, 1.0, error=JsbsimModelError)
        outer, first, step = "airspeed_m_s", start.airspeed_m_s, 0.05 * start.airspeed_m_s
        bounds = airspeed_bounds_m_s
        where = f"at throttle {throttle_norm:g}, {altitude_m:g} m"
    start = dataclasses.replace(
        start, altitude_m=altitude_m, gamma_rad=0.0 if outer != "gamma_rad" else first,
        throttle_norm=0.0 if gliding else (throttle_norm if throttle_norm is not None
                                           else first))
    fdm.initialise(start)
    fdm.set_trim_status(True)
    try:
        problem = _solve(_Problem(fdm, start, outer), first, step, bounds, where)
    except TrimFailure as err:
        if not any(row.state in ("pdot", "rdot", "vdot") for row in err.states):
            raise
        # Lateral controls that cannot null ṗ, ṙ, v̇ (the Wright Flyer's rudder follows its
        # warp): trimmed longitudinally, the lateral controls neutral, the pilot holds
        # the wings level.
        problem = _solve(_Problem(fdm, start, outer, lateral=False), first, step, bounds,
                         where)
    fdm.set_trim_status(False)
    fdm.restart(problem.condition)
    return fdm, _trim_of(fdm, problem)


def _solve(problem: _Problem, first: float, step: float, bounds: tuple[float, float],
           where: str) -> _Problem:
    """Bracket and solve the outer unknown (module docstring); ``problem`` at the trim.

    Each value is evaluated once: the engines' state carries from one evaluation to the
    next, so a second evaluation of a bracket's end could differ in its last digits.
    """
    values: dict[float, float] = {}
    problem.outer_bounds = bounds

    def residual(value: float) -> float:
        if value not in values:
            values[value] = problem.evaluate(value)
        return values[value]

    interval = _bracket(residual, first, step, bounds, _OUTER_SLOPE[problem.outer])
    if interval is None:
        raise problem.failure(where)
    if interval[0] != interval[1]:
        root = optimize.brentq(residual, *interval, xtol=1e-6 * max(1.0, abs(interval[1])),
                               rtol=1e-10)
        if getattr(problem.condition, problem.outer) != root:
            problem.evaluate(root)
    if not problem.converged():
        raise problem.failure(where)
    return problem


def _trim_of(fdm: JsbsimFdm, problem: _Problem) -> Trim:
    condition, state = problem.condition, fdm.read()
    return Trim(
        model=fdm.model, airspeed_m_s=condition.airspeed_m_s, altitude_m=condition.altitude_m,
        throttle_norm=float(condition.throttle_norm or 0.0), alpha_rad=condition.alpha_rad,
        theta_rad=float(state.attitude_rad[1]), pitch_command_norm=condition.pitch_command_norm,
        roll_command_norm=condition.roll_command_norm,
        yaw_command_norm=condition.yaw_command_norm, phi_rad=condition.phi_rad,
        gamma_rad=condition.gamma_rad, lateral_trimmed=problem.lateral,
        mass_kg=fdm.weight_n / GRAVITY_M_S2,
    )


def fly_trim(trim_: Trim, dt_s: float = 1.0 / 120.0, *,
             pitch_command: str = "fcs/elevator-cmd-norm",
             roll_command: str = "fcs/aileron-cmd-norm",
             atmosphere: Mapping[str, float] | None = None) -> JsbsimFdm:
    """A fresh instance flying ``trim_``: set up, its engines and systems settled.

    A trim is solved once (:func:`trim`); each flight, linearisation or probe from it
    starts here, at the cost of one settling run. ``atmosphere`` (the keywords of
    :meth:`pilot.jsbsim_fdm.JsbsimFdm.atmosphere`: seed, turbulence) is set after the
    settling run and before the two ``run_ic`` of the start, as a flight's start
    always had them: JSBSim's turbulence draws from its random generator in each
    ``run_ic``, so a seed gives the same turbulence as before the engines were
    settled by time stepping. Its ``turbulence_heading_rad`` (default 0) orients the
    turbulence (:meth:`pilot.jsbsim_fdm.JsbsimFdm.turbulence_heading`).
    """
    fdm = JsbsimFdm(trim_.model, dt_s, pitch_command=pitch_command, roll_command=roll_command)
    fdm.initialise(trim_.condition)
    fdm.set_trim_status(True)
    fdm.steady_engines()
    settled = engines_settle(fdm)
    if settled.steps is None:
        raise TrimFailure(f"{trim_.model}: the engines do not settle at the trim again "
                          f"({settled.unsettled()})")
    fdm.set_trim_status(False)
    heading = None
    if atmosphere is not None:
        atmosphere = dict(atmosphere)
        heading = atmosphere.pop("turbulence_heading_rad", 0.0)
        fdm.atmosphere(**atmosphere)
        fdm.run_ic()
    fdm.restart(trim_.condition)
    if heading is not None:  # after the last run_ic, which takes it from the IC's wind
        fdm.turbulence_heading(heading)
    return fdm


def excess_acceleration_m_s2(trim_: Trim, throttle_norm: float) -> float:
    """u̇ [m/s²] at ``trim_``'s airspeed and attitude with every throttle at ``throttle_norm``,
    the engines settled: the excess thrust over drag per unit mass (climb performance:
    the rate of climb is V·u̇/g)."""
    fdm = fly_trim(trim_)
    fdm.set_trim_status(True)
    condition = dataclasses.replace(trim_.condition, throttle_norm=throttle_norm)
    fdm.restart(condition)
    fdm.steady_engines()
    settled = engines_settle(fdm)
    if settled.steps is None:
        raise TrimFailure(f"{trim_.model}: the engines do not settle at throttle "
                          f"{throttle_norm:g} ({settled.unsettled()})")
    return float(settled.accelerations[0])


def stall_speed_m_s(model: str, altitude_m: float) -> tuple[float, float]:
    """The 1-g stall speed, clean, √(2W / (ρ S C_L,max)), and the speed of sound [m/s].

    C_L,max is the largest lift coefficient of the aerodynamic model over its
    angle-of-attack range (25 points, at 50 m/s with the controls neutral).
    """
    fdm = JsbsimFdm(model)
    probe = Condition(altitude_m, 50.0)
    fdm.initialise(probe)
    fdm.set_trim_status(True)
    low, high = fdm.alpha_limits_rad
    best = 0.0
    for alpha in np.linspace(max(low, 0.0), high, 25):
        fdm.restart(dataclasses.replace(probe, alpha_rad=float(alpha)))
        fdm.accelerations()
        lift = fdm.aerodynamic_lift_n()
        if not math.isfinite(lift):
            raise JsbsimModelError(f"{model}: JSBSim's state became NaN in the stall-speed "
                                   f"probe (at 50 m/s, alpha {alpha:.3g} rad)")
        best = max(best, lift)
    rho, area = fdm.air_density_kg_m3, fdm.wing_area_m2
    if best <= 0.0 or area <= 0.0:
        raise JsbsimModelError(f"{model}: its aerodynamic model gives no lift "
                               f"(wing area {area:.3g} m²)")
    cl_max = best / (0.5 * rho * 50.0**2 * area)
    return math.sqrt(2.0 * fdm.weight_n / (rho * area * cl_max)), fdm.speed_of_sound_m_s
