"""The pilot–aircraft loop: pilot response, margins, stability and cost J.

The loop of paper Fig. 2 (real flight) and Fig. 5 (simulator). The pilot's
output is u = H_i·[H_vis(e) − W_SCC·H_SCC(α)] with H_i = e^(−jωτ)·H_nm,
H_vis = W_C,att·H_C,att + W_C,rate·H_C,rate·jω and α the felt angular
acceleration. With a motion-cueing system the lumped simulation delay D acts on
what the pilot sees and feels, so the displayed attitude is y_d = D·H_c·u and
the felt acceleration is (jω)²·A(jω)·y_d, with A the cueing system's attitude
response (Fig. 6). Real flight is A = 1, D = 1. Then

* disturbance task (e = −y_d): H_p = H_i·[H_vis + W_SCC·H_SCC·(jω)²·A]   (Eq. 6)
* maneuver task (e = i − y_d): H_p = H_i·H_vis / (1 + W_SCC·H_SCC·(jω)²·A·H_i·D·H_c)   (Eq. 5)

and the open loop used for the margins is L = H_p·D·H_c. Delays are exact
(e^(−jωτ)); margins are read off the exact response on a dense grid. When |L|
crosses one several times (in the maneuver task a lightly damped canal inner
loop, Eq. 5's denominator, can poke a resonance above |L| = 1 well beyond the
crossover region), ω_c is the lowest frequency at which |L| falls through one:
the crossover that ends the band where the pilot's loop gain exceeds one and so
sets the closed-loop bandwidth (McRuer's crossover region; the handling-qualities
convention and Table 1's ω_c). python-control's ``stability_margins`` instead
reports the crossing with the least phase margin, a robustness figure. Both
tasks share the characteristic equation 1 + H_i·D·H_c·[H_vis + W_SCC·H_SCC·(jω)²·A]
= 0, whose right-half-plane roots are counted with the Nyquist criterion (the
aircraft's unstable poles are known; A is assumed stable).

Cost (Eq. 1), per sample, so proportional to the paper's sum:
J = σ_e² + Q·σ_u² + R·σ_u̇², computed from the multisine spectrum:
σ_e² = Σ A_k²/2·|S_k|², σ_u² = Σ A_k²/2·|H_p,k S_k|², σ_u̇² = Σ A_k²/2·ω_k²|H_p,k S_k|²,
S = 1/(1 + L). In the disturbance task the attitude disturbance has the
multisine's amplitudes (w at the control input scaled by 1/|H_c|); in the
maneuver task the forcing function does. e is the attitude error the pilot sees.

Robustness: J only sees the loop at the multisine lines, so a lightly damped
closed-loop resonance between two lines is invisible to it. The error
sensitivity peak max|S(jω)| = 1/min|1 + L(jω)| (the inverse of the smallest
distance of the Nyquist curve to −1) is therefore evaluated on a dense log grid
(``SENSITIVITY_OMEGA_RAD_S``, 0.05–50 rad/s: from below the lowest line,
2π/T_m = 0.077 rad/s, to well beyond the neuromotor bandwidth; exact delays)
and reported with the metrics; ``pilot.adaptation`` bounds it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from cuebench.pilot.aircraft import Aircraft, require_axis, require_task
from cuebench.pilot.pilot_model import PilotModel, PilotParameterError, PilotWeights
from cuebench.pilot.validation import require_range

__all__ = [
    "LoopMetrics",
    "LoopResponse",
    "MotionCueing",
    "evaluate_loop",
    "loop_variances",
    "nyquist_stable",
    "pilot_response",
    "sensitivity_peak",
]

#: Frequency grid of the margins [rad/s].
MARGIN_OMEGA_RAD_S = np.logspace(-2.0, 2.5, 2000)
#: Frequency grid of the Nyquist count [rad/s] (0 and a dense log grid).
NYQUIST_OMEGA_RAD_S = np.concatenate(([0.0], np.logspace(-2.0, 2.5, 400)))
#: Frequency grid of the error-sensitivity peak [rad/s] (0.05–50 rad/s, 600 points, 1.2 % spacing).
SENSITIVITY_OMEGA_RAD_S = np.logspace(math.log10(0.05), math.log10(50.0), 600)


@runtime_checkable
class MotionCueing(Protocol):
    """A simulator's motion cueing as the pilot loop sees it (paper Fig. 5–6).

    Attributes
    ----------
    simulation_delay_s : float
        Lumped simulation time delay [s], in series with the aircraft for what
        the pilot sees and feels.
    """

    simulation_delay_s: float

    def attitude_response(self, axis: str, omega_rad_s: np.ndarray) -> np.ndarray:
        """Complex simulator attitude / aircraft attitude as felt by the canals."""
        ...


@dataclass(frozen=True)
class LoopMetrics:
    """Metrics of one closed pilot–aircraft loop (paper Table 1).

    Attributes
    ----------
    crossover_rad_s : float
        Crossover frequency ω_c [rad/s]: the lowest frequency where |L| falls
        through 1 (the bandwidth-setting crossover; NaN: |L| never crosses 1).
    phase_margin_deg : float
        Phase margin φ_m at ω_c [deg].
    std_error_deg : float
        Standard deviation of the attitude error [deg] (inf if unstable).
    std_control : float
        Standard deviation of the pilot's control output [control unit].
    cost : float
        J = σ_e² + Q σ_u² + R σ_u̇² [rad²] (inf if unstable).
    closed_loop_stable : bool
        Nyquist count of the closed loop with exact delays.
    sensitivity_peak : float
        max|S(jω)| = max|1/(1 + L(jω))| over ``SENSITIVITY_OMEGA_RAD_S``
        (0.05–50 rad/s), exact delays [-] (inf if unstable); 1/peak is the
        smallest distance of L to −1. Large values mean a nearly unstable
        resonance (the adaptation bounds it, ``PilotModel.sensitivity_peak_bound``).
    """

    crossover_rad_s: float
    phase_margin_deg: float
    std_error_deg: float
    std_control: float
    cost: float
    closed_loop_stable: bool
    sensitivity_peak: float

    def to_dict(self) -> dict[str, float | bool | None]:
        """JSON-ready mapping; non-finite numbers become None."""
        out: dict[str, float | bool | None] = {}
        for key in ("crossover_rad_s", "phase_margin_deg", "std_error_deg", "std_control",
                    "cost"):
            value = float(getattr(self, key))
            out[key] = value if math.isfinite(value) else None
        out["closed_loop_stable"] = bool(self.closed_loop_stable)
        peak = float(self.sensitivity_peak)
        out["sensitivity_peak"] = peak if math.isfinite(peak) else None
        return out


class LoopResponse:
    """Frequency responses of one aircraft axis, pilot and cueing on a grid.

    Vectorised over weights: :meth:`pilot` and :meth:`characteristic` take
    weights of shape (..., 3) (W_C_att, W_C_rate, W_SCC).
    """

    def __init__(self, aircraft: Aircraft, axis: str, pilot: PilotModel | None,
                 cueing: MotionCueing | None, omega: np.ndarray) -> None:
        pilot = aircraft.pilot if pilot is None else pilot
        self.omega = np.asarray(omega, dtype=float)
        s = 1j * self.omega
        self.hc, ch = _fixed_responses(aircraft, axis, pilot, self.omega.tobytes())
        if cueing is None:
            self.delay = np.ones_like(s)
            self.felt = np.ones_like(s)
        else:
            delay_s = require_range("cueing.simulation_delay_s", cueing.simulation_delay_s,
                                    0.0, 1.0, error=PilotParameterError)
            self.delay = np.exp(-s * delay_s)
            self.felt = np.asarray(cueing.attitude_response(axis, self.omega), dtype=complex)
            if self.felt.shape != self.omega.shape or not np.all(np.isfinite(self.felt)):
                raise PilotParameterError(
                    f"cueing.attitude_response must give {self.omega.size} finite values "
                    f"(got shape {self.felt.shape})"
                )
        # Channels from the displayed attitude: visual att, visual rate, canals (felt).
        self.channels = np.stack([ch["att"], ch["rate"], ch["scc"] * self.felt], axis=-1)
        self.hi = ch["Hi"]
        self.plant = self.delay * self.hc  # displayed attitude per unit control
        self._loop_channels = (self.hi * self.plant)[:, None] * self.channels

    def pilot(self, weights: np.ndarray, task: str) -> np.ndarray:
        """H_p(jω) for weights of shape (..., 3); result (..., n_omega)."""
        w = np.asarray(weights, dtype=float)[..., None, :]
        if task == "disturbance":
            return self.hi * np.sum(w * self.channels, axis=-1)
        vis = np.sum(w[..., :2] * self.channels[:, :2], axis=-1)
        inner = w[..., 2] * self.channels[:, 2] * self.hi * self.plant
        return self.hi * vis / (1.0 + inner)

    def characteristic(self, weights: np.ndarray) -> np.ndarray:
        """1 + H_i·D·H_c·Σ W_i·channel_i (both tasks), shape (..., n_omega)."""
        w = np.asarray(weights, dtype=float)[..., None, :]
        return 1.0 + np.sum(w * self._loop_channels, axis=-1)


@functools.lru_cache(maxsize=64)
def _fixed_responses(aircraft: Aircraft, axis: str, pilot: PilotModel, omega: bytes
                     ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """H_c(jω) of ``axis`` and the pilot's channel responses on the grid ``omega`` (the
    float64 bytes of ω): the parts of a loop that no cueing changes, computed once per
    aircraft, pilot and grid (a tuning evaluates thousands of loops on the same four
    grids). The arrays are read-only."""
    grid = np.frombuffer(omega, dtype=float)
    hc = aircraft.frequency_response(axis, grid)
    channels = pilot.channel_responses(grid)
    for array in (hc, *channels.values()):
        array.flags.writeable = False
    return hc, channels


def _encirclements(values: np.ndarray) -> np.ndarray:
    """Counter-clockwise encirclements of 0 by a conjugate-symmetric curve on ω ≥ 0."""
    phase = np.unwrap(np.angle(values), axis=-1)
    return np.rint((phase[..., -1] - phase[..., 0]) / np.pi).astype(int)


def nyquist_stable(nyquist: LoopResponse, weights: np.ndarray,
                   unstable_poles: int) -> np.ndarray:
    """Closed-loop stability by the Nyquist count, for weights of shape (..., 3).

    ``nyquist`` must be built on a grid from 0 to where |L| ≪ 1
    (``NYQUIST_OMEGA_RAD_S``); ``unstable_poles`` is the aircraft's count.
    """
    # Z = P − N: closed-loop RHP roots = open-loop RHP poles − CCW encirclements.
    return unstable_poles - _encirclements(nyquist.characteristic(weights)) == 0


def loop_variances(loop: LoopResponse, weights: np.ndarray, task: str,
                   amplitudes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """σ_e², σ_u², σ_u̇² for weights (..., 3) from multisine ``amplitudes`` on ``loop.omega``."""
    hp = loop.pilot(weights, task)
    sens = 1.0 / (1.0 + hp * loop.plant)
    power = amplitudes**2 / 2.0
    var_e = np.sum(power * np.abs(sens) ** 2, axis=-1)
    var_u = np.sum(power * np.abs(hp * sens) ** 2, axis=-1)
    var_du = np.sum(power * loop.omega**2 * np.abs(hp * sens) ** 2, axis=-1)
    return var_e, var_u, var_du


def sensitivity_peak(loop: LoopResponse, weights: np.ndarray, task: str) -> np.ndarray:
    """Error-sensitivity peak max_ω |1/(1 + L(jω))| on ``loop.omega``, for weights (..., 3).

    L = H_p·D·H_c as in :func:`loop_variances` (exact delays). The peak is
    1/(smallest distance of the Nyquist curve 1 + L to 0), with the curve taken
    as the polyline through the grid values: a resonance that passes close to
    −1 between two grid points still shows (the error is second order in the
    spacing, not first order as with the grid values alone, which an optimiser
    can slip a resonance between). Build ``loop`` on ``SENSITIVITY_OMEGA_RAD_S``;
    the result has the weights' leading shape.
    """
    z = 1.0 + loop.pilot(weights, task) * loop.plant
    start, step = z[..., :-1], np.diff(z, axis=-1)
    t = -np.real(start * np.conj(step)) / np.maximum(np.abs(step) ** 2, np.finfo(float).tiny)
    return 1.0 / np.min(np.abs(start + np.clip(t, 0.0, 1.0) * step), axis=-1)


def _margins(loop: LoopResponse, weights: np.ndarray, task: str) -> tuple[float, float]:
    """Bandwidth-setting gain crossover of L on the grid and its phase margin [rad/s, deg].

    The crossover is the lowest frequency at which |L| falls through one (from
    above): the end of the band where the loop gain exceeds one, which sets the
    closed-loop bandwidth (handling-qualities convention, McRuer's crossover
    region; Table 1). Higher crossings, e.g. a canal inner-loop resonance
    poking above |L| = 1, and upward crossings (|L(0)| < 1) are not the
    crossover. If |L| only rises through one on the grid, the lowest crossing is
    taken. The crossing is interpolated linearly in log|L| versus log ω between
    grid points, and the phase (exact, delays included) at that frequency
    likewise; φ_m is wrapped to [−180°, 180°). The tests hold it against
    ``control.stability_margins`` on an FRD (which reports every crossing).
    """
    open_loop = loop.pilot(weights, task) * loop.plant
    log_mag = np.log(np.abs(open_loop))
    crossings = np.flatnonzero(np.sign(log_mag[:-1]) != np.sign(log_mag[1:]))
    if crossings.size == 0:
        return math.nan, math.nan
    falling = crossings[log_mag[crossings] > 0.0]
    i = int(falling[0] if falling.size else crossings[0])
    frac = log_mag[i] / (log_mag[i] - log_mag[i + 1])
    log_omega = np.log(loop.omega[i : i + 2])
    crossover = float(np.exp(log_omega[0] + frac * (log_omega[1] - log_omega[0])))
    phase = np.unwrap(np.angle(open_loop[i : i + 2]))
    margin = math.degrees(phase[0] + frac * (phase[1] - phase[0])) + 180.0
    return crossover, float((margin + 180.0) % 360.0 - 180.0)


def _weights_array(weights: PilotWeights) -> np.ndarray:
    if not isinstance(weights, PilotWeights):
        raise TypeError(f"weights must be PilotWeights, got {type(weights).__name__}")
    return weights.array


def evaluate_loop(
    aircraft: Aircraft,
    axis: str,
    task: str,
    weights: PilotWeights,
    *,
    pilot: PilotModel | None = None,
    cueing: MotionCueing | None = None,
) -> LoopMetrics:
    """Metrics of the pilot–aircraft loop with the given weights.

    Parameters
    ----------
    aircraft : Aircraft
    axis : {'pitch', 'roll'}
    task : {'disturbance', 'maneuver'}
    weights : PilotWeights
    pilot : PilotModel, optional
        Defaults to ``aircraft.pilot``.
    cueing : MotionCueing, optional
        None is real flight (no cueing, no simulation delay).
    """
    require_axis(axis)
    require_task(task)
    w = _weights_array(weights)
    settings = aircraft.task_settings(axis, task)
    signal = LoopResponse(aircraft, axis, pilot, cueing, settings.signal.omega_rad_s)
    nyquist = LoopResponse(aircraft, axis, pilot, cueing, NYQUIST_OMEGA_RAD_S)
    stable = bool(nyquist_stable(nyquist, w, aircraft.unstable_pole_count(axis)))
    crossover, margin = _margins(LoopResponse(aircraft, axis, pilot, cueing, MARGIN_OMEGA_RAD_S), w,
                                 task)
    if stable:
        peak = float(sensitivity_peak(
            LoopResponse(aircraft, axis, pilot, cueing, SENSITIVITY_OMEGA_RAD_S), w, task))
        var_e, var_u, var_du = loop_variances(signal, w, task, settings.signal.amplitudes_rad)
        cost = float(var_e + settings.Q * var_u + settings.R * var_du)
        std_e, std_u = math.degrees(math.sqrt(var_e)), math.sqrt(var_u)
    else:
        cost = std_e = std_u = peak = math.inf
    return LoopMetrics(crossover, margin, std_e, std_u, cost, stable, peak)


def pilot_response(
    aircraft: Aircraft,
    axis: str,
    task: str,
    weights: PilotWeights,
    omega_rad_s: np.ndarray,
    *,
    pilot: PilotModel | None = None,
    cueing: MotionCueing | None = None,
) -> np.ndarray:
    """Complex pilot describing function H_p(jω) = U/E (Eq. 5 or 6; Fig. 10).

    E is the attitude error the pilot sees; with ``cueing`` the canals feel
    (jω)²·A(jω)·(delayed attitude).
    """
    require_axis(axis)
    require_task(task)
    loop = LoopResponse(aircraft, axis, pilot, cueing, np.atleast_1d(omega_rad_s))
    return loop.pilot(_weights_array(weights), task)
