"""The six degrees of freedom of a simulator platform pose.

A pose is (x, y, z, φ, θ, ψ): the platform reference point's displacement from
its neutral position [m] and its Euler angles, 3-2-1 (yaw ψ, then pitch θ,
then roll φ) [rad], in aviation axes (x forward, y right, z down).
"""

from __future__ import annotations

__all__ = ["LATERAL_DOFS", "POSE_DOFS", "ROTATION_DOFS", "TRANSLATION_DOFS"]

POSE_DOFS: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi")
TRANSLATION_DOFS: tuple[str, ...] = POSE_DOFS[:3]
ROTATION_DOFS: tuple[str, ...] = POSE_DOFS[3:]
#: Degrees of freedom that must be symmetric about zero (Fig. 12: no prepositioning).
LATERAL_DOFS: tuple[str, ...] = ("y", "phi", "psi")
