"""The classical washout as the pilot–simulated-aircraft loop sees it (Figs 5, 6).

Implements :class:`pilot.loop.MotionCueing`: a lumped simulation delay and the
simulator attitude / aircraft attitude response of the washout, with the
motion system assumed perfect (gain one, paper "Motion Wash-Out Parameter
Adjustment").

- Pitch (Fig. 6): the high-frequency part of θ passes the rotational
  high-pass, kω·HP(s); the low-frequency part reaches the tilt coordination
  through the gravity component f_x = g sin θ ≈ g θ of the specific force,
  kf,x·LP(s). So θ_sim/θ = kω·HP(s) + kf,x·LP(s).
- Roll: in a coordinated maneuver the lateral specific force is zero, so the
  simulator roll angle comes from the high-pass rotation filter alone,
  φ_sim/φ = kω·HP(s) (paper, same section): the default. With
  ``roll_tilt_coordination=True`` (uncoordinated roll, e.g. a gust upset in the
  disturbance task, where f_y = −g sin φ reaches the tilt coordination; the
  paper's Fig. 11 maps the roll disturbance task over ω_n(Lp)) the response is
  kω·HP(s) + kf,y·LP(s).

The command smoothing, when the set has one, multiplies the tilt path by its
tilt low-pass and the rotational path by its rotation low-pass.
The tilt-rate limiter, the arcsin and the Euler-rate transformation are
nonlinear and left out: small-signal analysis, as in the paper.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import control
import numpy as np
from cuebench.pilot.validation import require_range
from cuebench.washout.classical_washout import (
    command_smoothing_transfer_function,
    rotational_transfer_functions,
    tilt_transfer_function,
)
from cuebench.washout.washout_parameters import WashoutParameterError, WashoutParameters

__all__ = ["DEFAULT_SIMULATION_DELAY_S", "WashoutCueing"]

#: Lumped simulation time delay of the paper's washout optimisation [s].
DEFAULT_SIMULATION_DELAY_S = 0.070


@dataclass(frozen=True)
class WashoutCueing:
    """Linear washout cueing of pitch and roll for the pilot loop.

    Parameters
    ----------
    params : WashoutParameters
    simulation_delay_s : float
        Lumped simulation delay [s], in [0, 1]; default 0.070 s (paper).
    roll_tilt_coordination : bool
        False: coordinated roll, high-pass only; True: the roll tilt path acts too.
    """

    params: WashoutParameters
    simulation_delay_s: float = DEFAULT_SIMULATION_DELAY_S
    roll_tilt_coordination: bool = False

    def __post_init__(self) -> None:
        require_range("simulation_delay_s", self.simulation_delay_s, 0.0, 1.0,
                      error=WashoutParameterError)

    def attitude_response(self, axis: str, omega_rad_s: np.ndarray) -> np.ndarray:
        """Complex simulator attitude / aircraft attitude at ``omega_rad_s`` [rad/s].

        Parameters
        ----------
        axis : {'pitch', 'roll'}
        """
        if axis not in ("pitch", "roll"):
            raise WashoutParameterError(f"axis must be 'pitch' or 'roll' (got {axis!r})")
        tilt = axis == "roll" and self.roll_tilt_coordination
        return _attitude_transfer_function(self.params, axis, tilt)(
            1j * np.asarray(omega_rad_s, dtype=float))


@functools.lru_cache(maxsize=256)
def _attitude_transfer_function(params: WashoutParameters, axis: str,
                                tilt: bool) -> control.TransferFunction:
    """θ_sim/θ or φ_sim/φ of ``params`` (module docstring), the roll's with its tilt path
    when ``tilt``: once per set and axis (a tuning evaluates each set's loops in both
    tasks, and python-control's algebra costs milliseconds)."""
    p, smoothing = params, params.command_smoothing
    rotation = rotational_transfer_functions(getattr(p, axis))[1]
    if smoothing is not None:
        rotation = rotation * command_smoothing_transfer_function(
            smoothing, smoothing.rotation_omega_rad_s)
    response = getattr(p, axis).gain * rotation
    if axis == "roll" and not tilt:
        return response
    coordination = tilt_transfer_function(p.tilt_pitch if axis == "pitch" else p.tilt_roll)
    if smoothing is not None:
        coordination = coordination * command_smoothing_transfer_function(
            smoothing, smoothing.tilt_omega_rad_s)
    return response + (p.surge if axis == "pitch" else p.sway).gain * coordination
