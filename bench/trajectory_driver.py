"""Drive the bench along a platform trajectory: washout pose → IK → servo commands.

The commanded leg lengths are the inverse kinematics
(:func:`models.kinematics.inverse_kinematics`) of the trajectory's pose,
interpolated linearly to the end of every control period. The intvelocity
servo integrates its velocity command into its position setpoint, so the
driver commands, in each period T, the velocity that brings the setpoint from
where it is to the next commanded length: ``v = (L_cmd(t + T) − setpoint) / T``.
MuJoCo clamps it to the velocity rating, which is how a real velocity-limited
servo saturates. All the interpolation and IK is done once, up front, so the
per-period work is one subtraction.
"""

from __future__ import annotations

import numpy as np

from bench.physics import BenchPhysics
from bench.scenario import Hook
from models.kinematics import inverse_kinematics
from pilot.validation import InputError, require_array, require_positive

__all__ = ["DriverError", "TrajectoryDriver", "interpolate_poses"]


class DriverError(InputError):
    """A trajectory the driver cannot follow (too short, bad shape)."""


def interpolate_poses(t_s: np.ndarray, poses: np.ndarray, times_s: np.ndarray) -> np.ndarray:
    """Poses (M, 6) at ``times_s``, linear between samples, held beyond the ends."""
    return np.column_stack([np.interp(times_s, t_s, poses[:, k]) for k in range(6)])


class TrajectoryDriver(Hook):
    """Sets the leg velocity commands that follow a pose trajectory.

    Parameters
    ----------
    geometry : models.HexapodGeometry
    t_s : array (N,)
        Trajectory times [s]; the run's time 0 is ``t_s[0]``.
    poses : array (N, 6)
        Platform poses relative to neutral (aviation axes).
    control_period_s : float
        The scenario's control period [s].
    """

    def __init__(self, geometry, t_s, poses, control_period_s: float) -> None:
        t = require_array("t_s", t_s, (None,), DriverError)
        if t.size < 2:
            raise DriverError(f"a trajectory needs at least 2 samples (got {t.size})")
        poses = require_array("poses", poses, (t.size, 6), DriverError)
        self.control_period_s = require_positive("control_period_s", control_period_s, DriverError)
        self.t_s = t - t[0]
        self.poses = poses
        self.duration_s = float(self.t_s[-1])
        count = int(np.ceil(self.duration_s / self.control_period_s - 1e-9))
        ends = self.control_period_s * np.arange(1, count + 2)
        #: Commanded leg lengths at the end of each control period, (count + 1, 6) [m].
        self.period_end_lengths_m = inverse_kinematics(geometry, interpolate_poses(
            self.t_s, poses, ends))
        self._period = 0

    @property
    def initial_pose(self) -> np.ndarray:
        """The pose the bench starts from (reset the physics there)."""
        return self.poses[0]

    def commanded_poses(self, times_s: np.ndarray) -> np.ndarray:
        """Commanded poses (M, 6) at run times ``times_s`` [s]."""
        return interpolate_poses(self.t_s, self.poses, times_s)

    def before_step(self, physics: BenchPhysics) -> None:
        k = min(self._period, self.period_end_lengths_m.shape[0] - 1)
        target = self.period_end_lengths_m[k]
        physics.set_leg_velocity_commands((target - physics.actuator_setpoints_m())
                                          / self.control_period_s)
        self._period += 1

    def finish(self, physics: BenchPhysics, error: BaseException | None) -> None:
        self._period = 0
