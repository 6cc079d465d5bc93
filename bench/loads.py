"""The loads in all members of a bench run, and the cab acceleration at the pilot's head.

The paper checks "the loads in all members": :class:`MemberLoads` samples, every control
period, the end-stop cushion forces (MuJoCo's joint-limit constraint forces) and the
joint reaction forces at the base and at the platform, and stops a run that diverges
(non-finite state or MuJoCo warnings). :func:`cab_acceleration` is the one place of
a = R f + g, the acceleration of the cab from the accelerometer's specific force;
:func:`head_acceleration` applies it to a bench log.
"""

from __future__ import annotations

import mujoco
import numpy as np
from cuebench.bench.bench_log import BenchLog
from cuebench.bench.physics import BenchPhysics
from cuebench.bench.scenario import Hook
from cuebench.models import names
from cuebench.models.kinematics import GRAVITY_M_S2, platform_rotation

__all__ = ["BenchDivergedError", "MemberLoads", "cab_acceleration", "head_acceleration"]

_GRAVITY = np.array([0.0, 0.0, GRAVITY_M_S2])
#: MuJoCo's constraint type of a joint limit, as a plain int (comparing an array with the
#: enum itself costs some 60 µs).
_LIMIT_JOINT = int(mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT)


def cab_acceleration(rotation: np.ndarray, specific_force_m_s2: np.ndarray) -> np.ndarray:
    """The acceleration a = R f + g of the cab in the base frame [m/s²] (aviation axes).

    An accelerometer reads the specific force f = Rᵀ(a − g) in platform axes, g = (0, 0, g)
    (z down); ``rotation`` R (..., 3, 3) turns platform into base axes. At rest, 0.
    """
    return np.einsum("...ij,...j->...i", rotation, specific_force_m_s2) + _GRAVITY


class BenchDivergedError(RuntimeError):
    """The simulation produced non-finite values or MuJoCo warnings."""


class MemberLoads(Hook):
    """Samples what the bench recorder does not: cushion and joint loads, and the health.

    The cushion force of a leg is the force of its slide's limit constraint (MuJoCo's
    ``efc_force`` rows of type joint limit); the joint reactions come from
    :meth:`BenchPhysics.joint_reaction_forces_n`.
    """

    def __init__(self, physics: BenchPhysics, capacity: int) -> None:
        m = physics.model
        self._leg_of_joint = np.full(m.njnt, -1)
        self._leg_of_joint[[m.joint(n).id for n in names.LEG_SLIDES]] = np.arange(names.LEG_COUNT)
        self.cushion_n = np.zeros((capacity, names.LEG_COUNT))
        #: The joint reaction forces of each period, at the base and at the platform
        #: (capacity, 6, 3) [N] (:meth:`BenchPhysics.joint_reaction_forces_n`).
        self._reactions = np.zeros((capacity, 2, names.LEG_COUNT, 3))
        self.base_reactions_n = self._reactions[:, 0]
        self.platform_reactions_n = self._reactions[:, 1]
        self.count = 0

    @property
    def base_n(self) -> np.ndarray:
        """Magnitude of the base joints' reaction force, each period so far (count, 6) [N]."""
        return np.linalg.norm(self.base_reactions_n[:self.count], axis=2)

    @property
    def platform_n(self) -> np.ndarray:
        """Magnitude of the platform joints' reaction force (count, 6) [N]."""
        return np.linalg.norm(self.platform_reactions_n[:self.count], axis=2)

    def after_step(self, physics: BenchPhysics) -> None:
        k = self.count
        if k < self.cushion_n.shape[0]:
            d = physics.data
            if d.nl:  # joint-limit rows exist only while a slide is at its cushion
                rows = np.flatnonzero(d.efc_type[: d.nefc] == _LIMIT_JOINT)
                legs = self._leg_of_joint[d.efc_id[rows]]
                mine = legs >= 0
                self.cushion_n[k] = np.bincount(legs[mine], np.abs(d.efc_force[rows[mine]]),
                                                minlength=names.LEG_COUNT)
            physics.joint_reaction_forces_n(out=self._reactions[k])
            self.count = k + 1
        if not physics.is_finite():
            raise BenchDivergedError(f"the simulation diverged at t = {physics.time_s:.3f} s")
        # Reading the warnings is slow (a dict over every warning kind): every 50 periods.
        if k % 50 == 0 and (warnings := physics.warning_counts()):
            raise BenchDivergedError(f"MuJoCo warnings at t = {physics.time_s:.3f} s: {warnings}")


def head_acceleration(log: BenchLog) -> np.ndarray:
    """Magnitude of the cab acceleration at the pilot's head (M,) [m/s²], from a bench log
    (:func:`cab_acceleration` of the logged attitude and specific force)."""
    rotation = platform_rotation(*log.platform_pose[:, 3:].T)
    return np.linalg.norm(cab_acceleration(rotation, log.specific_force_m_s2), axis=-1)
