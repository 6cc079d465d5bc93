"""The 6-D hyperellipsoid motion envelope (paper: Fig. 12, Table 2).

The envelope is an axis-aligned hyperellipsoid in pose space,
Σ_i ((q_i − c_i) / a_i)² ≤ 1 over the six DOFs of :data:`washout.pose.POSE_DOFS`,
with centre c (prepositioning, non-zero in x and z only) and semi-axes a.
It also records the peak velocity and acceleration per DOF that the
trajectories require.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pilot.atomic_write import atomic_write_text
from pilot.parameter_files import read_mapping
from pilot.validation import InputError, require_finite, require_positive
from washout.pose import LATERAL_DOFS, POSE_DOFS

__all__ = ["EnvelopeError", "MotionEnvelope", "load_envelope"]

DATA_DIR = Path(__file__).parent / "data"


class EnvelopeError(InputError):
    """An envelope file or value that is not valid."""


@dataclass(frozen=True)
class MotionEnvelope:
    """Axis-aligned 6-D hyperellipsoid with the required rates.

    All arrays are in :data:`POSE_DOFS` order, SI units (m, rad, m/s, rad/s,
    m/s², rad/s²).

    Attributes
    ----------
    center : tuple of 6 float
        Centre offsets; only x and z may be non-zero (prepositioning).
    semi_axes : tuple of 6 float
        Semi-axis lengths, all > 0.
    max_velocity, max_acceleration : tuple of 6 float
        Peak |rate| and |acceleration| per DOF over the trajectories.
    """

    center: tuple[float, float, float, float, float, float]
    semi_axes: tuple[float, float, float, float, float, float]
    max_velocity: tuple[float, float, float, float, float, float] = (0.0,) * 6
    max_acceleration: tuple[float, float, float, float, float, float] = (0.0,) * 6

    def __post_init__(self) -> None:
        for name in ("center", "semi_axes", "max_velocity", "max_acceleration"):
            values = getattr(self, name)
            if len(values) != len(POSE_DOFS):
                raise EnvelopeError(f"{name} must have {len(POSE_DOFS)} entries")
            for dof, value in zip(POSE_DOFS, values, strict=True):
                require_finite(f"{name}.{dof}", value, EnvelopeError)
        for dof, value in zip(POSE_DOFS, self.semi_axes, strict=True):
            require_positive(f"semi_axes.{dof}", value, EnvelopeError)
        for dof in LATERAL_DOFS:
            if self.center[POSE_DOFS.index(dof)] != 0.0:
                raise EnvelopeError(f"center.{dof} must be 0 (lateral DOFs are symmetric)")

    @property
    def center_array(self) -> np.ndarray:
        """Centre as a (6,) array."""
        return np.asarray(self.center, dtype=float)

    @property
    def semi_axes_array(self) -> np.ndarray:
        """Semi-axes as a (6,) array."""
        return np.asarray(self.semi_axes, dtype=float)

    def normalized_radius(self, poses: np.ndarray) -> np.ndarray:
        """Return √Σ((q − c)/a)² for poses of shape (N, 6); ≤ 1 means inside."""
        scaled = (np.asarray(poses, dtype=float) - self.center_array) / self.semi_axes_array
        return np.sqrt(np.sum(scaled**2, axis=-1))

    def to_mapping(self) -> dict[str, dict[str, float]]:
        """Return the JSON layout: each field keyed by DOF name."""
        return {
            name: dict(zip(POSE_DOFS, getattr(self, name), strict=True))
            for name in ("center", "semi_axes", "max_velocity", "max_acceleration")
        }

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the envelope as JSON, atomically."""
        atomic_write_text(path, json.dumps(self.to_mapping(), indent=2) + "\n")


def load_envelope(path: str | os.PathLike[str]) -> MotionEnvelope:
    """Read an envelope JSON file (fields keyed by DOF name, SI units)."""
    data = read_mapping(path)
    fields = {}
    for name in ("center", "semi_axes", "max_velocity", "max_acceleration"):
        if name not in data:
            if name in ("center", "semi_axes"):
                raise EnvelopeError(f"{path}: missing key '{name}'")
            continue
        table = data[name]
        if not isinstance(table, dict) or set(table) != set(POSE_DOFS):
            keys = ", ".join(POSE_DOFS)
            raise EnvelopeError(f"{path}: '{name}' must have exactly the keys {keys}")
        values = []
        for dof in POSE_DOFS:
            value = table[dof]
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise EnvelopeError(f"{path}: '{name}.{dof}' must be a number (got {value!r})")
            values.append(float(value))
        fields[name] = tuple(values)
    unknown = set(data) - {"center", "semi_axes", "max_velocity", "max_acceleration"}
    if unknown:
        raise EnvelopeError(f"{path}: unknown key '{sorted(unknown)[0]}'")
    try:
        return MotionEnvelope(**fields)
    except EnvelopeError as err:
        raise EnvelopeError(f"{path}: {err}") from None
