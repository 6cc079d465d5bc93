"""Linear aircraft attitude dynamics (paper Eq. 7) as data files.

An aircraft is a TOML or JSON file under ``pilot/data/`` (the Wright Flyer ships
as ``wright_flyer.toml``): the pitch θ/δ and roll φ/δ transfer-function
coefficients, the pilot-model parameters suited to it, and the cost weights and
signals of each axis × task. Another aircraft is another file, not code.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from pathlib import Path

import control
import numpy as np
from cuebench.pilot.multisine import TaskSettings
from cuebench.pilot.parameter_files import holds_dataclass, load_parameters, resolve_shipped
from cuebench.pilot.pilot_model import PilotModel, PilotParameterError
from cuebench.pilot.tasks import AXES, TASKS
from cuebench.pilot.validation import InputError

__all__ = [
    "DATA_DIR",
    "Aircraft",
    "AircraftError",
    "load_aircraft",
    "require_axis",
    "require_task",
    "resolve_aircraft_path",
]

#: Folder of the shipped data files.
DATA_DIR = Path(__file__).parent / "data"


class AircraftError(InputError):
    """An aircraft file or transfer function that cannot be used."""


def require_axis(axis: str) -> str:
    """Return ``axis`` if it is 'pitch' or 'roll', else raise naming it."""
    if axis not in AXES:
        raise PilotParameterError(f"axis must be one of {', '.join(AXES)} (got {axis!r})")
    return axis


def require_task(task: str) -> str:
    """Return ``task`` if it is 'disturbance' or 'maneuver', else raise naming it."""
    if task not in TASKS:
        raise PilotParameterError(f"task must be one of {', '.join(TASKS)} (got {task!r})")
    return task


def _check_coefficients(name: str, values: tuple[float, ...]) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.size == 0:
        raise AircraftError(f"{name} must not be empty")
    if not np.all(np.isfinite(array)):
        raise AircraftError(f"{name} must be finite (got {values})")
    if array[0] == 0.0:
        raise AircraftError(f"{name}: leading coefficient must not be 0 (got {values})")
    return array


@dataclass(frozen=True)
class Aircraft:
    """An aircraft's linear attitude dynamics, its pilot and its tasks.

    Coefficients are in descending powers of s; attitude in rad, control in the
    aircraft's control units (rad of canard δc and of warp-plus-rudder wr for
    the Wright Flyer, Eq. 7).

    Parameters
    ----------
    name : str
        Aircraft name.
    pitch_numerator, pitch_denominator : tuple of float
        θ/δ_pitch(s) coefficients.
    roll_numerator, roll_denominator : tuple of float
        φ/δ_roll(s) coefficients.
    pilot : PilotModel
        Delay, neuromotor and sensory parameters of the pilot flying it.
    pitch_disturbance, pitch_maneuver, roll_disturbance, roll_maneuver : TaskSettings
        Q, R and the multisine of each axis × task.
    """

    name: str
    pitch_numerator: tuple[float, ...]
    pitch_denominator: tuple[float, ...]
    roll_numerator: tuple[float, ...]
    roll_denominator: tuple[float, ...]
    pilot: PilotModel
    pitch_disturbance: TaskSettings
    pitch_maneuver: TaskSettings
    roll_disturbance: TaskSettings
    roll_maneuver: TaskSettings

    def __post_init__(self) -> None:
        for axis in AXES:
            num = _check_coefficients(f"{axis}_numerator", getattr(self, f"{axis}_numerator"))
            den = _check_coefficients(
                f"{axis}_denominator", getattr(self, f"{axis}_denominator")
            )
            if num.size > den.size:
                raise AircraftError(
                    f"{axis}_numerator: improper transfer function (degree {num.size - 1} > "
                    f"degree {den.size - 1} of {axis}_denominator)"
                )

    def transfer_function(self, axis: str) -> control.TransferFunction:
        """The attitude/control transfer function H_c(s) of ``axis`` (Eq. 7)."""
        require_axis(axis)
        return control.tf(
            list(getattr(self, f"{axis}_numerator")), list(getattr(self, f"{axis}_denominator"))
        )

    def task_settings(self, axis: str, task: str) -> TaskSettings:
        """Q, R and signal of ``axis`` × ``task``."""
        return getattr(self, f"{require_axis(axis)}_{require_task(task)}")

    def unstable_pole_count(self, axis: str) -> int:
        """Number of poles of H_c in the closed right half-plane."""
        require_axis(axis)
        return _unstable_pole_count(getattr(self, f"{axis}_numerator"),
                                    getattr(self, f"{axis}_denominator"))

    def modes(self, axis: str) -> list[dict[str, float | bool]]:
        """The poles of ``axis`` as modes, one per real pole or complex pair.

        Each mode: ``pole_real``, ``pole_imag`` (≥ 0), ``omega_rad_s`` (|pole|),
        ``damping`` (−Re/|pole|), ``unstable`` and ``time_to_double_s``
        (ln 2 / Re for unstable modes, else 0).
        """
        modes = []
        for pole in sorted(self.transfer_function(axis).poles(), key=lambda p: p.real):
            if pole.imag < 0.0:
                continue
            omega = float(abs(pole))
            unstable = bool(pole.real > 0.0)
            modes.append({
                "pole_real": float(pole.real),
                "pole_imag": float(pole.imag),
                "omega_rad_s": omega,
                "damping": float(-pole.real / omega) if omega > 0.0 else 1.0,
                "unstable": unstable,
                "time_to_double_s": float(np.log(2.0) / pole.real) if unstable else 0.0,
            })
        return modes

    def frequency_response(self, axis: str, omega_rad_s: np.ndarray) -> np.ndarray:
        """Complex H_c(jω) of ``axis`` at ``omega_rad_s`` (Fig. 9)."""
        return np.asarray(self.transfer_function(axis)(1j * np.asarray(omega_rad_s, float)))


@functools.lru_cache(maxsize=64)
def _unstable_pole_count(numerator: tuple[float, ...], denominator: tuple[float, ...]) -> int:
    """Poles of num/den in the closed right half-plane (once per polynomial: every loop
    evaluation asks)."""
    poles = control.tf(list(numerator), list(denominator)).poles()
    return int(np.sum(np.real(poles) >= 0.0))


def load_aircraft(path_or_name: str | os.PathLike[str] | None = None) -> Aircraft:
    """Load an aircraft file, or a shipped one by name (None → ``wright_flyer``).

    Raises
    ------
    InputError
        Unreadable file, missing/unknown/mistyped key, improper transfer function.
    """
    return load_parameters(Aircraft, resolve_aircraft_path(path_or_name))


def resolve_aircraft_path(path_or_name: str | os.PathLike[str] | None = None) -> Path:
    """The aircraft file named by ``--aircraft``: a path, or a shipped aircraft's name.

    ``None`` gives the shipped ``wright_flyer``. Unknown names raise
    :class:`AircraftError` listing the shipped aircraft.
    """
    value = "wright_flyer" if path_or_name is None else path_or_name
    return resolve_shipped(value, "aircraft", DATA_DIR, holds_dataclass(Aircraft), AircraftError)
