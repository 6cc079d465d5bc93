"""The motion base's own response to a pose command, measured on the MuJoCo bench.

For each pose component in turn, the bench follows a multisine of that
component alone (:func:`multisine_trajectory`: sines on integer multiples of
the fundamental 1/T, Schroeder phases for a low crest factor, amplitudes that
keep the acceleration per sine small), through the same chain as a
verification run (:func:`bench.verify.verify_trajectory`: inverse kinematics,
servo actuators, platform). After a settling time, over exactly one period T,
the Fourier coefficients of the measured platform pose over those of the
commanded pose at the excited frequencies give M(jω_k), the small-signal
response per pose component (cross-coupling between components is left out).

The result is a :class:`washout.cue_fidelity.MotionResponse`, which the
workspace tuning uses to keep the washout's command within what the base can
follow: :func:`bench_cue_fidelity` measures it for each geometry the design
tries and asks the predicted cue correlation at the head
(:func:`washout.cue_fidelity.fidelity_margin`) to reach the verification's
limit plus :data:`washout.cue_fidelity.DESIGN_CORRELATION_MARGIN`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from cuebench.bench.physics import BenchPhysics
from cuebench.bench.verify import VerifyLimits, VerifyResult, verify_trajectory
from cuebench.models.geometry import HexapodGeometry
from cuebench.washout.cue_fidelity import DESIGN_CORRELATION_MARGIN, MotionResponse, fidelity_margin
from cuebench.washout.pose import POSE_DOFS
from cuebench.washout.simulator_trajectory import SimulatorTrajectory

__all__ = ["MEASURED_FREQUENCIES_RAD_S", "BenchCueFidelity", "bench_cue_fidelity",
           "measure_motion_response",
           "multisine_runs", "multisine_trajectory", "period_window"]

#: Period of the multisine [s] (fundamental 0.125 Hz) and settling time before it [s].
PERIOD_S, SETTLE_S = 8.0, 2.0
#: Sample period of the command [s] (the washout's).
_DT_S = 0.01
#: Excited harmonics of 1/PERIOD_S: 12 frequencies from 0.25 to 16 Hz, log-spaced.
_HARMONICS = np.unique(np.round(np.geomspace(2, 128, 12)).astype(int))
#: The measured frequencies [rad/s].
MEASURED_FREQUENCIES_RAD_S = 2.0 * np.pi * _HARMONICS / PERIOD_S
#: Per sine: largest amplitude (translation [m], rotation [rad]) and acceleration
#: (translation [m/s²], rotation [rad/s²]): small against the stroke and the ratings.
_AMPLITUDE = (0.004, 0.004)
_ACCELERATION = (0.5, 0.5)


def multisine_trajectory(dof: int, duration_s: float = SETTLE_S + PERIOD_S
                         ) -> SimulatorTrajectory:
    """A multisine of pose component ``dof`` alone, exact rate and acceleration.

    Parameters
    ----------
    dof : int
        Index into :data:`washout.pose.POSE_DOFS`.
    duration_s : float
        Length [s].
    """
    t = np.arange(round(duration_s / _DT_S) + 1) * _DT_S
    omega = MEASURED_FREQUENCIES_RAD_S
    k = np.arange(1, omega.size + 1)
    phase = -np.pi * k * (k - 1) / omega.size  # Schroeder (1970)
    rotation = dof >= 3
    amplitude = np.minimum(_AMPLITUDE[rotation], _ACCELERATION[rotation] / omega**2)
    arg = np.outer(t, omega) + phase
    pose, velocity, acceleration = (np.zeros((t.size, 6)) for _ in range(3))
    pose[:, dof] = np.sin(arg) @ amplitude
    velocity[:, dof] = np.cos(arg) @ (amplitude * omega)
    acceleration[:, dof] = -np.sin(arg) @ (amplitude * omega**2)
    return SimulatorTrajectory(t, pose, velocity, acceleration)


def multisine_runs(geometry: HexapodGeometry,
                   physics: BenchPhysics | None = None) -> tuple[VerifyResult, ...]:
    """The bench runs of :func:`multisine_trajectory` for each pose component in turn.

    Without ``physics`` (a bench of ``geometry`` with the default settings) the runs are
    memoised per geometry: a design measures its final base in the co-design's cue
    fidelity, the base-dynamics check and the verification. Do not change them.
    """
    if physics is None:
        return _default_bench_runs(geometry)
    return tuple(verify_trajectory(geometry, multisine_trajectory(dof), physics=physics)
                 for dof in range(len(POSE_DOFS)))


@functools.lru_cache(maxsize=8)
def _default_bench_runs(geometry: HexapodGeometry) -> tuple[VerifyResult, ...]:
    return multisine_runs(geometry, BenchPhysics(geometry))


def period_window(time_s: np.ndarray) -> np.ndarray:
    """The samples of a multisine run's last period (bool mask of ``time_s``)."""
    return time_s > time_s[-1] - PERIOD_S + 1e-9


def measure_motion_response(geometry: HexapodGeometry, physics: BenchPhysics | None = None,
                            runs: tuple[VerifyResult, ...] | None = None) -> MotionResponse:
    """M(jω) of every pose component of ``geometry``'s bench (module docstring).

    ``runs`` (:func:`multisine_runs`) may be passed when they were run already.

    Examples
    --------
    >>> from cuebench.models.geometry import load_geometry
    >>> response = measure_motion_response(load_geometry())  # doctest: +SKIP
    >>> abs(response.response[2, 0])  # heave at 0.25 Hz: the base follows  # doctest: +SKIP
    1.0...
    """
    omega = MEASURED_FREQUENCIES_RAD_S
    rows = []
    for dof, run in enumerate(runs if runs is not None else multisine_runs(geometry, physics)):
        t = run.log.time_s
        window = period_window(t)
        basis = np.exp(-1j * np.outer(t[window], omega))
        given = run.log.platform_pose[window, dof] @ basis
        asked = run.reference.pose[window, dof] @ basis
        rows.append(given / asked)
    return MotionResponse(omega, np.array(rows),
                          source=f"multisine on the MuJoCo bench, {omega.size} frequencies, "
                                 f"{PERIOD_S:g} s period")


@dataclass(frozen=True)
class BenchCueFidelity:
    """Geometry → the predicted-cue-correlation margin on its measured bench response
    (a :data:`models.trajectory_feasibility.CueFidelity`; picklable, so that a tune in
    a worker process can take it).

    Attributes
    ----------
    required_correlation : float
        What the predicted correlation must reach.
    """

    required_correlation: float

    def __call__(self, geometry: HexapodGeometry):
        return fidelity_margin(measure_motion_response(geometry), geometry.pilot_head_m,
                               self.required_correlation)


def bench_cue_fidelity(limits: VerifyLimits | None = None) -> BenchCueFidelity:
    """The bench's cue fidelity at ``limits.min_specific_force_correlation`` (the
    verification's) plus :data:`washout.cue_fidelity.DESIGN_CORRELATION_MARGIN`."""
    return BenchCueFidelity((limits or VerifyLimits()).min_specific_force_correlation
                            + DESIGN_CORRELATION_MARGIN)
