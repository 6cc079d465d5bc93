"""The leg model of a hexapod for the model-predictive cueing (:mod:`washout.mpc_cueing`).

The MPC constrains the legs, but the washout layer does not know the
geometry: it takes a callable that returns the leg lengths and the leg
Jacobian ∂L/∂q at a set of poses (:func:`models.kinematics.inverse_kinematics`,
:func:`models.kinematics.jacobian`) and the usable leg range. The range keeps
the same share of the stroke free at each end as the trajectory-feasibility
check (:data:`models.trajectory_feasibility.DEFAULT_STROKE_MARGIN_FRACTION`,
10 %), and the speed limit is the actuator's velocity rating.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from cuebench.models.geometry import HexapodGeometry
from cuebench.models.kinematics import inverse_kinematics, jacobian
from cuebench.models.trajectory_feasibility import DEFAULT_STROKE_MARGIN_FRACTION
from cuebench.pilot.validation import require_range
from cuebench.washout.envelope import MotionEnvelope
from cuebench.washout.mpc_cueing import LegLimits, MpcCueing
from cuebench.washout.mpc_parameters import MpcParameters, load_mpc_parameters
from cuebench.washout.washout_parameters import WashoutParameters

__all__ = ["HexapodLegs", "leg_limits", "mpc_cueing"]


@dataclass(frozen=True, eq=False)
class HexapodLegs:
    """Leg lengths and Jacobian of a geometry, as the MPC's ``legs`` callable.

    Examples
    --------
    >>> from cuebench.models.geometry import load_geometry
    >>> lengths, jac = HexapodLegs(load_geometry())(np.zeros((2, 6)))
    >>> lengths.shape, jac.shape
    ((2, 6), (2, 6, 6))
    """

    geometry: HexapodGeometry

    def __call__(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return inverse_kinematics(self.geometry, poses), jacobian(self.geometry, poses)


def leg_limits(geometry: HexapodGeometry,
               stroke_margin_fraction: float = DEFAULT_STROKE_MARGIN_FRACTION) -> LegLimits:
    """Usable leg range [L_min + r, L_max − r], r = max(m·s, ``min_stroke_reserve_m``)
    (:meth:`models.geometry.HexapodGeometry.stroke_reserve_m`), and the rated leg speed of
    ``geometry``."""
    m = require_range("stroke_margin_fraction", stroke_margin_fraction, 0.0, 0.5,
                      open_high=True)
    reserve = geometry.stroke_reserve_m(m)
    return LegLimits(geometry.leg_min_length_m + reserve, geometry.leg_max_length_m - reserve,
                     geometry.actuator_velocity_rating_m_s)


def mpc_cueing(geometry: HexapodGeometry, params: MpcParameters | None = None,
               dt_s: float = 0.01, *,
               stroke_margin_fraction: float = DEFAULT_STROKE_MARGIN_FRACTION,
               enforce_deadline: bool = False,
               feedforward: WashoutParameters | None = None,
               envelope: MotionEnvelope | None = None) -> MpcCueing:
    """The MPC cueing of ``geometry``: its legs, its limits, matched at the pilot's head.

    Parameters
    ----------
    geometry : HexapodGeometry
    params : MpcParameters, optional
        Default: the shipped set (:func:`washout.mpc_parameters.load_mpc_parameters`).
    dt_s : float
        Output sample time [s].
    feedforward : WashoutParameters, optional
        The classical set whose rotational channel a set with
        ``rotation_feedforward`` feeds forward (:class:`washout.mpc_cueing.MpcCueing`).
    envelope : MotionEnvelope, optional
        A hyperellipsoid the pose must also stay in (:class:`washout.mpc_cueing.MpcCueing`).

    Examples
    --------
    >>> from cuebench.models.geometry import load_geometry
    >>> mpc = mpc_cueing(load_geometry(), dt_s=0.01)
    >>> mpc.params.horizon_s
    1.0
    """
    return MpcCueing(params if params is not None else load_mpc_parameters(), dt_s,
                     HexapodLegs(geometry), leg_limits(geometry, stroke_margin_fraction),
                     head_offset_m=geometry.pilot_head_m, enforce_deadline=enforce_deadline,
                     feedforward=feedforward, envelope=envelope)
