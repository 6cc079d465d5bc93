"""The MuJoCo bench: the Stewart-platform model with named accessors.

:class:`BenchPhysics` owns one compiled model (:func:`models.mjcf_model.build_model`)
and its data. Everything is read by element name (:mod:`models.names`), and
everything it returns is in aviation axes (x forward, y right, z down; base
frame for positions and forces, platform frame for the pilot-head cues), via
:mod:`models.mujoco_frame`.

Public API (used by the driver, the logger, and the fault stage)
----------------------------------------------------------------
Construction and stepping
    ``BenchPhysics(geometry, settings=None)``; ``reset(pose=None, settle_s=0.5)``
    (the ``neutral`` keyframe, or a pose placed exactly with legs and setpoints
    on it, then settled at rest; the clock restarts at 0); ``step(nstep=1)``
    advances ``nstep`` physics steps natively;
    ``time_s``; ``timestep_s``; ``model`` / ``data`` (raw MuJoCo objects).
Legs (arrays (6,), leg order of the geometry)
    ``leg_lengths_m()``, ``leg_velocities_m_s()``, ``leg_forces_n()`` (axial
    servo force, positive extending = compression, after the force limit),
    ``actuator_setpoints_m()`` (the intvelocity ``act`` = position setpoint),
    ``set_leg_velocity_commands(v)`` (ctrl [m/s]; MuJoCo clamps it to the
    velocity rating), ``velocity_commands_m_s()``, ``stroke_limits_m()``
    (the slide end stops, where the cushions act), ``force_rating_n``,
    ``velocity_rating_m_s``, ``servo_lag_s`` (kv / kp, the servo's lag
    behind a moving setpoint).
Actuator faults
    ``set_actuator_force_scale(leg, scale)`` scales one servo's force law and
    its force limit (0 = loss of supply pressure; 1 = nominal);
    ``set_leg_damping(leg, damping_n_s_m)`` sets the slide's passive damping
    (e.g. the orifice damping of a depressurised cylinder); ``nominal_leg_damping_n_s_m``;
    ``set_length_feedback_error(leg, error_m)`` makes one servo close its loop on a
    length reading off by ``error_m`` (a failed transducer; cleared by the force scale);
    ``set_length_feedback_errors(legs, errors_m)`` several at once.
Loads and cues
    ``joint_reaction_forces_n()`` → (base (6, 3), platform (6, 3)): the force
    the base exerts on each cylinder (force sensor at the base joint) and the
    force the platform exerts on each rod (the connect constraint force), base
    frame [N]; ``pilot_head_specific_force()`` (3,) [m/s²], at rest
    (0, 0, −9.81); ``pilot_head_angular_rate()`` (3,) [rad/s], platform axes.
Platform and health
    ``platform_pose()`` (6,) relative to neutral (x, y, z, φ, θ, ψ);
    ``joint_distances_m()`` (6,) base joint to platform joint, the leg lengths
    of the platform's pose; ``constraint_violation_m()`` (6,) distance between
    each rod end and its platform joint; ``warning_counts()`` {MuJoCo warning name: count};
    ``is_finite()``; ``events`` list of :class:`BenchEvent` and
    ``record_event(kind, message)`` (faults and monitors log here; the
    recording shows them).

Timing convention (MuJoCo's): sensor readings, poses, reaction forces and the
constraint violation are those computed in the forward pass of the last
physics step, i.e. at ``time_s − timestep_s``; ``leg_lengths_m`` is the
length sensor, so it shares that instant. ``actuator_setpoints_m`` is the
setpoint the next step will use. A command set now acts from the next step.
"""

from __future__ import annotations

import dataclasses
import threading

import mujoco
import numpy as np
from cuebench.models import names
from cuebench.models.geometry import HexapodGeometry
from cuebench.models.kinematics import leg_vectors
from cuebench.models.mjcf_model import MjcfSettings, build_model
from cuebench.models.mujoco_frame import (
    euler_from_matrix,
    pose_to_mujoco,
    rotation_to_mujoco,
    vector_to_mujoco,
)
from cuebench.pilot.validation import InputError, require_array, require_non_negative

__all__ = ["BenchEvent", "BenchPhysics", "BenchPhysicsError", "worker_bench"]


def _index(indices: np.ndarray) -> np.ndarray | slice:
    """A slice when the indices are evenly spaced, increasing (cheaper per call than fancy
    indexing; a view, not a copy)."""
    start = int(indices[0])
    step = int(indices[1]) - start if indices.size > 1 else 1
    if step > 0 and np.array_equal(indices, start + step * np.arange(indices.size)):
        return slice(start, start + step * indices.size, step)
    return indices


class BenchPhysicsError(InputError):
    """A bad argument to the bench (leg index, command shape, scale)."""


@dataclasses.dataclass(frozen=True)
class BenchEvent:
    """Something that happened during a run (a fault, a detection, a check)."""

    time_s: float
    kind: str
    message: str


class BenchPhysics:
    """The MuJoCo Stewart platform of ``geometry`` with named accessors.

    Parameters
    ----------
    geometry : models.HexapodGeometry
        The motion base.
    settings : models.mjcf_model.MjcfSettings, optional
        Timestep, servo and closure settings (defaults documented there).
    """

    def __init__(self, geometry, settings: MjcfSettings | None = None) -> None:
        self.geometry = geometry
        self.settings = settings or MjcfSettings()
        self.model = build_model(geometry, self.settings)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._slide_qpos = np.array([m.joint(n).qposadr[0] for n in names.LEG_SLIDES])
        self._slide_dof = np.array([m.joint(n).dofadr[0] for n in names.LEG_SLIDES])
        self._hinge_qpos = np.array(
            [[m.joint(n).qposadr[0] for n in pair] for pair in names.LEG_BASE_HINGES]
        )
        self._actuator_ids = np.array([m.actuator(n).id for n in names.LEG_ACTUATORS])
        self._actuators = _index(self._actuator_ids)
        self._act = _index(np.array([m.actuator(n).actadr[0] for n in names.LEG_ACTUATORS]))
        self._platform = m.body(names.PLATFORM_BODY).id
        self._platform_qpos = m.joint(names.PLATFORM_FREEJOINT).qposadr[0]
        self._rod_end_sites = np.array([m.site(n).id for n in names.LEG_ROD_END_SITES])
        self._platform_sites = np.array([m.site(n).id for n in names.LEG_PLATFORM_SITES])
        self._base_sites = np.array([m.site(n).id for n in names.LEG_BASE_SITES])
        self._cylinder_quat0 = np.array([m.body(n).quat for n in names.LEG_CYLINDER_BODIES])
        self._connects = np.array([m.equality(n).id for n in names.LEG_PLATFORM_CONNECTS])
        self._leg_of_equality = np.full(m.neq, -1)  # the leg of each connect, by id
        self._leg_of_equality[self._connects] = np.arange(names.LEG_COUNT)
        self._nominal_gain = m.actuator_gainprm[self._actuators].copy()
        self._nominal_bias = m.actuator_biasprm[self._actuators].copy()
        self._nominal_forcerange = m.actuator_forcerange[self._actuators].copy()
        self.nominal_leg_damping_n_s_m = m.dof_damping[self._slide_dof].copy()
        self.sensor_slices = {
            m.sensor(i).name: slice(m.sensor_adr[i], m.sensor_adr[i] + m.sensor_dim[i])
            for i in range(m.nsensor)
        }
        self._force_idx = self._sensor_indices(names.LEG_FORCE_SENSORS)
        self._length_idx = self._sensor_indices(names.LEG_LENGTH_SENSORS)
        self._velocity_idx = self._sensor_indices(names.LEG_VELOCITY_SENSORS)
        self._base_reactions = _index(self._sensor_indices(names.LEG_BASE_REACTION_SENSORS))
        self._base_frames = _index(self._base_sites)
        self._platform_joints = _index(self._platform_sites)
        self._accel = self.sensor_slices[names.PILOT_HEAD_ACCELEROMETER]
        self._gyro = self.sensor_slices[names.PILOT_HEAD_GYRO]
        self._neutral_key = m.key(names.NEUTRAL_KEYFRAME).id
        self.events: list[BenchEvent] = []
        self.reset()

    def _sensor_indices(self, sensor_names: tuple[str, ...]) -> np.ndarray:
        slices = [self.sensor_slices[n] for n in sensor_names]
        return np.concatenate([np.arange(s.start, s.stop) for s in slices])

    # Construction and stepping ----------------------------------------------------------
    @property
    def timestep_s(self) -> float:
        """Physics timestep [s]."""
        return float(self.model.opt.timestep)

    @property
    def time_s(self) -> float:
        """Simulation time [s]."""
        return float(self.data.time)

    @property
    def force_rating_n(self) -> float:
        """Actuator force rating [N]."""
        return float(self.geometry.actuator_force_rating_n)

    @property
    def velocity_rating_m_s(self) -> float:
        """Actuator velocity rating [m/s]."""
        return float(self.geometry.actuator_velocity_rating_m_s)

    @property
    def servo_lag_s(self) -> float:
        """Lag of the servo behind a moving setpoint, kv / kp [s] (nominal servo)."""
        gain, bias = self._nominal_gain[0], self._nominal_bias[0]
        return float(-bias[2] / gain[0])

    def reset(self, pose: np.ndarray | None = None, settle_s: float = 0.5) -> None:
        """Reset to the ``neutral`` keyframe, or to rest at ``pose`` (aviation, (6,)).

        At a pose the platform, the legs (universal-joint angles and lengths)
        and the servo setpoints are placed exactly, so the loops are closed.
        The servos start unloaded, so the bench then settles for ``settle_s``
        (the platform sinks by the servo compliance, ~0.5 mm) and the clock
        restarts at 0. Faults (force scales, damping) are cleared and the
        events emptied.
        """
        m, d = self.model, self.data
        mujoco.mj_resetDataKeyframe(m, d, self._neutral_key)
        for leg in range(names.LEG_COUNT):
            self.set_actuator_force_scale(leg, 1.0)
        m.dof_damping[self._slide_dof] = self.nominal_leg_damping_n_s_m
        self.events = []
        if pose is not None:
            pose = require_array("pose", pose, (6,), BenchPhysicsError)
            position, quaternion = pose_to_mujoco(pose, self.geometry.neutral_height_m)
            d.qpos[self._platform_qpos:self._platform_qpos + 3] = position
            d.qpos[self._platform_qpos + 3:self._platform_qpos + 7] = quaternion
            legs = vector_to_mujoco(leg_vectors(self.geometry, pose[None])[0])
            lengths = np.linalg.norm(legs, axis=1)
            for leg in range(names.LEG_COUNT):
                # Direction in the cylinder's rest frame; hinges x then y:
                # Rx(a)·Ry(b)·ez = (sin b, −sin a cos b, cos a cos b).
                rest = np.zeros(9)
                mujoco.mju_quat2Mat(rest, self._cylinder_quat0[leg])
                v = rest.reshape(3, 3).T @ (legs[leg] / lengths[leg])
                d.qpos[self._hinge_qpos[leg, 0]] = np.arctan2(-v[1], v[2])
                d.qpos[self._hinge_qpos[leg, 1]] = np.arcsin(np.clip(v[0], -1.0, 1.0))
            d.qpos[self._slide_qpos] = lengths
            d.act[self._act] = lengths
        mujoco.mj_forward(m, d)
        settle_s = require_non_negative("settle_s", settle_s, BenchPhysicsError)
        steps = round(settle_s / self.timestep_s)
        if steps:
            self.step(steps)
            d.time = 0.0

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps (one native call)."""
        mujoco.mj_step(self.model, self.data, nstep)

    # Legs -------------------------------------------------------------------------------
    def leg_lengths_m(self) -> np.ndarray:
        """Joint-to-joint leg lengths (6,) [m]."""
        return self.data.sensordata[self._length_idx]

    def leg_velocities_m_s(self) -> np.ndarray:
        """Leg extension rates (6,) [m/s]."""
        return self.data.sensordata[self._velocity_idx]

    def leg_forces_n(self) -> np.ndarray:
        """Axial servo forces (6,) [N], positive extending (compression), force-limited."""
        return self.data.sensordata[self._force_idx]

    def actuator_setpoints_m(self) -> np.ndarray:
        """Servo position setpoints (6,) [m]: the intvelocity activation."""
        return self.data.act[self._act].copy()

    def set_leg_velocity_commands(self, velocities_m_s: np.ndarray) -> None:
        """Set the six commanded leg velocities [m/s] (clamped to the rating by MuJoCo)."""
        self.data.ctrl[self._actuators] = velocities_m_s

    def velocity_commands_m_s(self) -> np.ndarray:
        """The leg velocity commands as set (6,) [m/s]; MuJoCo applies them clamped."""
        return self.data.ctrl[self._actuators].copy()

    def stroke_limits_m(self) -> tuple[float, float]:
        """Slide end stops (shortest, longest leg length) [m]; the cushions act there."""
        low, high = self.model.jnt_range[self.model.joint(names.LEG_SLIDES[0]).id]
        return float(low), float(high)

    # Actuator faults --------------------------------------------------------------------
    def _leg(self, leg: int) -> int:
        if isinstance(leg, bool) or not isinstance(leg, int | np.integer) or not 0 <= leg < 6:
            raise BenchPhysicsError(f"leg must be an integer in 0–5 (got {leg!r})")
        return int(leg)

    def set_actuator_force_scale(self, leg: int, scale: float) -> None:
        """Scale one servo's force law and force limit; 0 removes its force entirely."""
        leg = self._leg(leg)
        scale = require_non_negative("scale", scale, BenchPhysicsError)
        a = self._actuator_ids[leg]
        self.model.actuator_gainprm[a] = self._nominal_gain[leg] * scale
        self.model.actuator_biasprm[a] = self._nominal_bias[leg] * scale
        self.model.actuator_forcerange[a] = self._nominal_forcerange[leg] * scale

    def set_length_feedback_error(self, leg: int, error_m: float) -> None:
        """Let one servo read its length ``error_m`` [m] off (reading − true length).

        The force law kp (s − L) − kv L̇ becomes kp (s − L − e) − kv L̇: the bias gets
        −kp e at the current force scale. :meth:`set_actuator_force_scale` clears it.
        """
        self.set_length_feedback_errors((leg,), (float(error_m),))

    def set_length_feedback_errors(self, legs, errors_m) -> None:
        """:meth:`set_length_feedback_error` of several legs at once (sequences alike long)."""
        a = self._actuator_ids[[self._leg(leg) for leg in legs]]
        model = self.model
        model.actuator_biasprm[a, 0] = -model.actuator_gainprm[a, 0] * np.asarray(
            errors_m, dtype=np.float64)

    def set_leg_damping(self, leg: int, damping_n_s_m: float) -> None:
        """Set the passive viscous damping of one leg's slide [N s/m]."""
        leg = self._leg(leg)
        damping = require_non_negative("damping_n_s_m", damping_n_s_m, BenchPhysicsError)
        self.model.dof_damping[self._slide_dof[leg]] = damping

    # Loads and cues ---------------------------------------------------------------------
    def joint_reaction_forces_n(self, out: np.ndarray | None = None
                                ) -> tuple[np.ndarray, np.ndarray]:
        """Forces on the legs at the base joints and at the platform joints, (6, 3) each [N].

        ``base``: the force the base exerts on each cylinder; ``platform``: the
        force the platform exerts on each rod. Base frame, aviation axes. ``out``
        (2, 6, 3), if given, receives them (base, platform), without allocating a result.
        """
        d = self.data
        out = np.zeros((2, 6, 3)) if out is None else out
        local = d.sensordata[self._base_reactions].reshape(6, 3)
        frames = d.site_xmat[self._base_frames].reshape(6, 3, 3)
        # The force sensor on the cylinder's base site: the base's force on the cylinder.
        np.einsum("nij,nj->ni", frames, local, out=out[0])
        # MuJoCo puts the equality constraints' rows first (d.ne of them); each connect
        # constraint has three (x, y, z), and efc_force acts on object 1 (the rod end)
        # along +(p1 − p2).
        connects = self._leg_of_equality[d.efc_id[: d.ne : 3]]
        if connects.size != 6:
            out[1] = 0.0
        out[1, connects] = d.efc_force[: d.ne].reshape(-1, 3)
        vector_to_mujoco(out, out=out)
        return out[0], out[1]

    def pilot_head_specific_force(self) -> np.ndarray:
        """Specific force at the pilot's head (3,) [m/s²], platform axes; at rest (0, 0, −g)."""
        return vector_to_mujoco(self.data.sensordata[self._accel])

    def pilot_head_angular_rate(self) -> np.ndarray:
        """Angular rate of the platform at the pilot's head (3,) [rad/s], platform axes."""
        return vector_to_mujoco(self.data.sensordata[self._gyro])

    # Platform and health ----------------------------------------------------------------
    def platform_pose(self) -> np.ndarray:
        """Platform pose (6,) relative to neutral, aviation axes [m, rad]."""
        d = self.data
        neutral = [0.0, 0.0, -self.geometry.neutral_height_m]
        position = vector_to_mujoco(d.xpos[self._platform]) - neutral
        rotation = rotation_to_mujoco(d.xmat[self._platform].reshape(3, 3))
        return np.concatenate([position, euler_from_matrix(rotation)])

    def joint_distances_m(self) -> np.ndarray:
        """Distance from each base joint to its platform joint (6,) [m], as MuJoCo's forward
        kinematics places the platform: the leg lengths of the platform's pose."""
        sites = self.data.site_xpos
        legs = sites[self._platform_joints] - sites[self._base_frames]
        return np.sqrt(np.add.reduce(legs * legs, axis=1))  # np.linalg.norm's sum, faster

    def constraint_violation_m(self) -> np.ndarray:
        """Distance between each rod end and its platform joint (6,) [m]."""
        d = self.data
        gap = d.site_xpos[self._rod_end_sites] - d.site_xpos[self._platform_sites]
        return np.linalg.norm(gap, axis=1)

    def warning_counts(self) -> dict[str, int]:
        """MuJoCo warnings raised since the last reset, by name (only non-zero ones)."""
        numbers = self.data.warning.number
        return {mujoco.mjtWarning(i).name: int(numbers[i]) for i in np.flatnonzero(numbers)}

    def is_finite(self) -> bool:
        """Whether positions, velocities, setpoints and forces are all finite."""
        d = self.data
        return bool(
            np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
            and np.isfinite(d.act).all() and np.isfinite(d.actuator_force).all()
        )

    def record_event(self, kind: str, message: str) -> BenchEvent:
        """Record an event at the current time (shown in the recording)."""
        event = BenchEvent(self.time_s, kind, message)
        self.events.append(event)
        return event


_WORKER = threading.local()


def worker_bench(geometry: HexapodGeometry) -> BenchPhysics:
    """The bench of ``geometry`` for this worker thread, compiled once and reused.

    A worker that runs many short scenarios on one geometry (a fault campaign, the
    envelope sweep) resets it between runs instead of compiling the MJCF model again.
    """
    cached = getattr(_WORKER, "bench", None)
    if cached is None or cached.geometry != geometry:
        cached = BenchPhysics(geometry)
        _WORKER.bench = cached
    return cached
