"""Parameters of the six-degree-of-freedom classical washout filter.

The classical washout (Reid & Nahon 1985, UTIAS report 307; paper Figs 5, 6)
has three channels per axis: a translational channel (gain, limiter, 2nd-order
high-pass, 1st-order high-pass, double integration), a rotational channel
(gain, 2nd-order high-pass on the Euler-angle rates) and a tilt coordination
channel (2nd-order low-pass of the longitudinal and lateral specific force,
turned into pitch and roll, with a tilt-rate limit). One frozen dataclass per
channel holds its constants, in SI units (rad/s, m/s², rad).

The shipped default ``washout/data/cw2.json`` is the TU Delft SIMONA-style
transport-aircraft set: translational ω = 0.8/1.0/1.0 rad/s, ζ = 1, heave
1st-order 0.2 rad/s; rotational ω = 1.0/0.8/1.0 rad/s (φ/θ/ψ), ζ = 1; tilt
coordination ω = 2.0 rad/s, ζ = 1, 3 °/s; gains kf = 0.6/0.6/0.5, kω = 0.6
(as collected from the SIMONA research simulator literature, e.g. Zaal, Pool,
Mulder et al., TU Delft; the paper's "CW2" classical set, ref. 17, is not
published numerically).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from pilot.parameter_files import load_parameters, save_parameters
from pilot.validation import InputError, require_positive, require_range

__all__ = [
    "CW2_PATH",
    "WRIGHT_FLYER_OPTIMAL_PATH",
    "RotationalChannel",
    "TiltCoordination",
    "TranslationalChannel",
    "WashoutParameterError",
    "WashoutParameters",
    "default_run_parameters",
    "load_washout_parameters",
    "save_washout_parameters",
]

DATA_DIR = Path(__file__).parent / "data"
#: The shipped default set (SIMONA-style transport aircraft, "CW2").
CW2_PATH = DATA_DIR / "cw2.json"
#: The set tuned for the Wright Flyer by ``cuebench washout tune --write``.
WRIGHT_FLYER_OPTIMAL_PATH = DATA_DIR / "wright_flyer_optimal.json"

_MAX_FREQUENCY_RAD_S = 1000.0
_MAX_ZETA = 10.0


class WashoutParameterError(InputError):
    """A washout parameter outside its physical range."""


def _frequency(name: str, value: float, allow_zero: bool = False) -> None:
    require_range(
        name, value, 0.0, _MAX_FREQUENCY_RAD_S, open_low=not allow_zero,
        error=WashoutParameterError,
    )


def _zeta(name: str, value: float) -> None:
    require_range(name, value, 0.0, _MAX_ZETA, open_low=True, error=WashoutParameterError)


def _gain(name: str, value: float) -> None:
    require_range(name, value, 0.0, 10.0, error=WashoutParameterError)


@dataclass(frozen=True)
class TranslationalChannel:
    """One translational axis (surge, sway or heave), in inertial axes.

    Attributes
    ----------
    gain : float
        Scale factor kf on the specific-force deviation from rest, in [0, 10].
    specific_force_limit_m_s2 : float
        Limit on the scaled deviation [m/s²], > 0.
    omega_hp_rad_s, zeta_hp : float
        Natural frequency [rad/s] (> 0) and damping (> 0) of the 2nd-order high-pass.
    omega_b_rad_s : float
        Break frequency of the 1st-order high-pass [rad/s]; 0 leaves it out.
    """

    gain: float
    specific_force_limit_m_s2: float
    omega_hp_rad_s: float
    zeta_hp: float
    omega_b_rad_s: float

    def __post_init__(self) -> None:
        _gain("gain", self.gain)
        require_positive(
            "specific_force_limit_m_s2", self.specific_force_limit_m_s2,
            error=WashoutParameterError,
        )
        _frequency("omega_hp_rad_s", self.omega_hp_rad_s)
        _zeta("zeta_hp", self.zeta_hp)
        _frequency("omega_b_rad_s", self.omega_b_rad_s, allow_zero=True)


@dataclass(frozen=True)
class RotationalChannel:
    """One rotational axis (roll, pitch or yaw): gain, then a 2nd-order high-pass.

    Attributes
    ----------
    gain : float
        Scale factor kω on the angular rate, in [0, 10].
    omega_hp_rad_s, zeta_hp : float
        Natural frequency [rad/s] (> 0) and damping (> 0) of the high-pass on
        the Euler-angle rate.
    """

    gain: float
    omega_hp_rad_s: float
    zeta_hp: float

    def __post_init__(self) -> None:
        _gain("gain", self.gain)
        _frequency("omega_hp_rad_s", self.omega_hp_rad_s)
        _zeta("zeta_hp", self.zeta_hp)


@dataclass(frozen=True)
class TiltCoordination:
    """Tilt coordination: low-pass of f_x, f_y turned into pitch and roll.

    Attributes
    ----------
    omega_lp_rad_s, zeta_lp : float
        Natural frequency [rad/s] (> 0) and damping (> 0) of the 2nd-order low-pass.
    tilt_rate_limit_rad_s : float
        Largest tilt rate [rad/s], > 0 (3 °/s = 0.05236 rad/s: below the
        canals' rotation threshold).
    tilt_limit_rad : float
        Largest tilt angle [rad], in (0, π/2).
    """

    omega_lp_rad_s: float
    zeta_lp: float
    tilt_rate_limit_rad_s: float
    tilt_limit_rad: float

    def __post_init__(self) -> None:
        _frequency("omega_lp_rad_s", self.omega_lp_rad_s)
        _zeta("zeta_lp", self.zeta_lp)
        require_positive(
            "tilt_rate_limit_rad_s", self.tilt_rate_limit_rad_s, error=WashoutParameterError
        )
        require_range(
            "tilt_limit_rad", self.tilt_limit_rad, 0.0, math.pi / 2,
            open_low=True, open_high=True, error=WashoutParameterError,
        )


@dataclass(frozen=True)
class WashoutParameters:
    """The whole classical washout: three translational, three rotational
    channels and the tilt coordination.

    Attributes
    ----------
    name, source : str
        What the set is and where its numbers come from.
    surge, sway, heave : TranslationalChannel
    roll, pitch, yaw : RotationalChannel
    tilt_pitch : TiltCoordination
        Pitch tilt from the longitudinal specific force f_x.
    tilt_roll : TiltCoordination
        Roll tilt from the lateral specific force f_y.
    """

    name: str
    source: str
    surge: TranslationalChannel
    sway: TranslationalChannel
    heave: TranslationalChannel
    roll: RotationalChannel
    pitch: RotationalChannel
    yaw: RotationalChannel
    tilt_pitch: TiltCoordination
    tilt_roll: TiltCoordination

    @property
    def translational(self) -> tuple[TranslationalChannel, ...]:
        """Surge, sway, heave channels (x, y, z order)."""
        return (self.surge, self.sway, self.heave)

    @property
    def rotational(self) -> tuple[RotationalChannel, ...]:
        """Roll, pitch, yaw channels (φ, θ, ψ order)."""
        return (self.roll, self.pitch, self.yaw)

    @property
    def tilt(self) -> tuple[TiltCoordination, TiltCoordination]:
        """Tilt coordination of pitch (from f_x) and roll (from f_y)."""
        return (self.tilt_pitch, self.tilt_roll)


def load_washout_parameters(path: str | os.PathLike[str] | None = None) -> WashoutParameters:
    """Load a washout set from JSON or TOML; ``None`` gives the shipped CW2 set."""
    return load_parameters(WashoutParameters, CW2_PATH if path is None else path)


def save_washout_parameters(params: WashoutParameters, path: str | os.PathLike[str]) -> None:
    """Save a washout set to JSON or TOML, atomically."""
    save_parameters(params, path)


def default_run_parameters() -> WashoutParameters:
    """The tuned Wright Flyer set if it has been generated, else CW2."""
    if WRIGHT_FLYER_OPTIMAL_PATH.exists():
        return load_washout_parameters(WRIGHT_FLYER_OPTIMAL_PATH)
    return load_washout_parameters()
