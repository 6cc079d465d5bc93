"""The one conversion between aviation axes and MuJoCo's z-up world.

cuebench works in aviation axes: x forward, y right, z down, in the base frame
(origin at the base centre) and in the platform frame (origin at the platform
reference point). MuJoCo's world is z-up; the bench model uses x forward,
y left, z up, so both frames are related by a half turn about x:
``C = diag(1, -1, -1)`` (its own inverse). The platform body's axes in MuJoCo
are the aviation platform axes turned by the same ``C``.

Consequences used by the bench:

- positions and vectors: ``v_mujoco = C v_aviation``;
- rotation matrices: ``R_mujoco = C R_aviation C``;
- inertia tensors: ``I_mujoco = C I_aviation C``;
- the MuJoCo accelerometer reads the specific force ``a − g`` in its site
  frame (at rest +9.81 m/s² along +z, up); turned by ``C`` this is the
  aviation specific force, at rest ``(0, 0, −9.81)`` (pointing up, z down).

Euler angles are 3-2-1, ``R = Rz(ψ) Ry(θ) Rx(φ)`` (platform → base), as in
:mod:`washout.pose` and :func:`models.kinematics.platform_rotation`.
"""

from __future__ import annotations

import numpy as np
from cuebench.models.kinematics import platform_rotation
from scipy.spatial.transform import Rotation

__all__ = [
    "AVIATION_TO_MUJOCO",
    "euler_from_matrix",
    "pose_from_mujoco",
    "pose_to_mujoco",
    "rotation_to_mujoco",
    "tensor_to_mujoco",
    "vector_to_mujoco",
]

#: Aviation axes (x fwd, y right, z down) → MuJoCo axes (x fwd, y left, z up).
AVIATION_TO_MUJOCO = np.diag([1.0, -1.0, -1.0])
_FLIP = np.array([1.0, -1.0, -1.0])


def vector_to_mujoco(vectors: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Turn vectors (..., 3) between the frames (the map is its own inverse); into
    ``out`` (same shape) if given."""
    return np.multiply(np.asarray(vectors, dtype=float), _FLIP, out=out)


def rotation_to_mujoco(matrices: np.ndarray) -> np.ndarray:
    """Turn rotation matrices (..., 3, 3) between the frames (its own inverse)."""
    matrices = np.asarray(matrices, dtype=float)
    return matrices * _FLIP[:, None] * _FLIP[None, :]


def tensor_to_mujoco(tensor: np.ndarray) -> np.ndarray:
    """Turn a second-order tensor (an inertia, 3 × 3) between the frames."""
    return rotation_to_mujoco(tensor)


def euler_from_matrix(matrices: np.ndarray) -> np.ndarray:
    """Euler 3-2-1 angles (..., 3) = (φ, θ, ψ) of rotation matrices (..., 3, 3)."""
    matrices = np.asarray(matrices, dtype=float)
    zyx = Rotation.from_matrix(matrices.reshape(-1, 3, 3)).as_euler("ZYX")
    return zyx[:, ::-1].reshape((*matrices.shape[:-2], 3))


def pose_to_mujoco(poses: np.ndarray, neutral_height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """World position (..., 3) and quaternion (..., 4, w first) of the platform body.

    ``poses`` (..., 6) are aviation poses relative to neutral; the platform
    reference point at neutral is ``neutral_height_m`` above the base origin.
    """
    poses = np.asarray(poses, dtype=float)
    position = vector_to_mujoco(poses[..., :3] + [0.0, 0.0, -neutral_height_m])
    rotation = rotation_to_mujoco(platform_rotation(poses[..., 3], poses[..., 4], poses[..., 5]))
    xyzw = Rotation.from_matrix(rotation.reshape(-1, 3, 3)).as_quat()
    quaternion = np.roll(xyzw, 1, axis=-1).reshape((*poses.shape[:-1], 4))
    return position, quaternion


def pose_from_mujoco(
    positions: np.ndarray, matrices: np.ndarray, neutral_height_m: float
) -> np.ndarray:
    """Aviation poses (..., 6) from platform world positions (..., 3) and xmat (..., 9)."""
    positions = np.asarray(positions, dtype=float)
    translation = vector_to_mujoco(positions) - [0.0, 0.0, -neutral_height_m]
    matrices = np.asarray(matrices, dtype=float).reshape((*positions.shape[:-1], 3, 3))
    rotation = rotation_to_mujoco(matrices)
    return np.concatenate([translation, euler_from_matrix(rotation)], axis=-1)
