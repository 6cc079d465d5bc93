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

The tilt-rate limiter, the arcsin and the Euler-rate transformation are
nonlinear and left out: small-signal analysis, as in the paper.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import control
import numpy as np

from pilot.validation import require_range
from washout.classical_washout import rotational_transfer_functions, tilt_transfer_function
from washout.washout_parameters import WashoutParameterError, WashoutParameters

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

    @cached_property
    def _transfer_functions(self) -> dict[str, control.TransferFunction]:
        p = self.params
        pitch = (p.pitch.gain * rotational_transfer_functions(p.pitch)[1]
                 + p.surge.gain * tilt_transfer_function(p.tilt_pitch))
        roll = p.roll.gain * rotational_transfer_functions(p.roll)[1]
        if self.roll_tilt_coordination:
            roll = roll + p.sway.gain * tilt_transfer_function(p.tilt_roll)
        return {"pitch": pitch, "roll": roll}

    def attitude_response(self, axis: str, omega_rad_s: np.ndarray) -> np.ndarray:
        """Complex simulator attitude / aircraft attitude at ``omega_rad_s`` [rad/s].

        Parameters
        ----------
        axis : {'pitch', 'roll'}
        """
        if axis in ("pitch", "roll"):
            return self._transfer_functions[axis](1j * np.asarray(omega_rad_s, dtype=float))
        raise WashoutParameterError(f"axis must be 'pitch' or 'roll' (got {axis!r})")
