"""The MJCF Stewart platform, built from a hexapod geometry with MjSpec.

Structure (mujoco_menagerie style; every element named from :mod:`models.names`):

- ``base``: a static body carrying the six base-joint sites.
- six legs, each an instance of the ``leg`` default class and differing only in
  where they sit: a ``cylinder`` body on a universal joint (two hinges) at the
  base joint, and a ``rod`` body on the actuated prismatic ``slide``. The slide
  coordinate *is* the leg length [m] (joint ``ref`` = closed length), so the
  stroke limits, the servo setpoints and the sensors are all leg lengths.
- ``platform``: a free body with the payload's mass, inertia and centre of mass
  (cockpit and pilot), its origin at the platform reference point.
- the loops closed by one ``connect`` equality per leg between the rod end and
  the platform-joint site: the spherical joint at the platform.
- an ``intvelocity`` servo per leg: ctrl is the commanded leg velocity [m/s]
  (ctrlrange = the velocity rating), act is the position setpoint [m]
  (actrange = the stroke), force limited to the force rating [N].
- sensors: leg force (``actuatorfrc``), leg length and velocity, the base-joint
  reaction force, and an accelerometer and a gyro on ``pilot_head``.
- end-stop cushions: the slide limits are soft constraints (``solreflimit``)
  that decelerate a leg over a few millimetres instead of a rigid stop.
- a ``neutral`` keyframe: the platform at its neutral pose, legs at their
  neutral lengths, setpoints equal to them.

Coordinates follow :mod:`models.mujoco_frame` (the only aviation↔MuJoCo map).
The legs keep the geometry's realistic cylinder and rod masses; the statics
check accounts for them (:mod:`bench.statics`).
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import mujoco
import numpy as np

from models import names
from models.mujoco_frame import pose_to_mujoco, tensor_to_mujoco, vector_to_mujoco
from pilot.atomic_write import atomic_write_text
from pilot.validation import InputError, require_positive

__all__ = [
    "MjcfError",
    "MjcfSettings",
    "build_mjcf_xml",
    "build_model",
    "build_spec",
    "leg_neutral_lengths_m",
    "shipped_xml_path",
    "write_shipped_xml",
]

DATA_DIR = Path(__file__).with_name("data")


class MjcfError(InputError):
    """Bad settings for the MJCF model."""


@dataclasses.dataclass(frozen=True)
class MjcfSettings:
    """Physical and numerical settings of the bench model (not of the geometry).

    Attributes
    ----------
    timestep_s
        1 ms. Measured on a 500 kg platform (REFERENCE.md): 1 ms with
        ``implicitfast`` and connect ``solref = 0.002 1`` holds the loop
        closure; 2 ms with 0.004 went unstable.
    slide_armature_kg
        Reflected inertia of the motor and screw on the slide. It is what keeps
        the stiff servo stable: √(kp / (m_rod + armature)) · timestep ≈ 0.3 ≪ 1
        (REFERENCE.md: with bare 0.5–1 kg rods the chain went unstable). It
        adds inertia but no weight, so it does not enter the statics.
    slide_damping_n_s_m
        Viscous friction of the actuator.
    hinge_damping_n_m_s_rad
        Small joint friction at the universal joints (damps leg swing).
    servo_stiffness_n_m
        kp of the intvelocity servo [N/m]: stiff enough that the position
        error under a 1 kN load is 0.5 mm.
    servo_damping_ratio
        kv is set to this fraction of critical damping of kp against the
        leg's share of the payload mass plus the rod and armature.
    closure_time_constant_s, closure_solimp_width_m
        ``solref`` of the connect constraints: 2 × timestep, the stiffest value
        that MuJoCo does not silently raise (refsafe), damping ratio 1.
        ``solimp`` 0.95–0.99 over the width keeps the closure stiff.
    cushion_time_constant_s
        ``solreflimit`` of the end stops: a soft 20 ms cushion, critically
        damped, instead of a rigid stop.
    """

    timestep_s: float = 0.001
    slide_armature_kg: float = 20.0
    slide_damping_n_s_m: float = 200.0
    hinge_damping_n_m_s_rad: float = 1.0
    servo_stiffness_n_m: float = 2.0e6
    servo_damping_ratio: float = 0.7
    closure_time_constant_s: float = 0.002
    closure_solimp_width_m: float = 0.001
    cushion_time_constant_s: float = 0.02
    cylinder_length_fraction: float = 0.55

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            require_positive(field.name, getattr(self, field.name), error=MjcfError)
        if self.closure_time_constant_s < 2.0 * self.timestep_s:
            raise MjcfError(
                "closure_time_constant_s must be >= 2 × timestep_s "
                f"(got {self.closure_time_constant_s:g}; MuJoCo would silently raise it)"
            )
        if self.cushion_time_constant_s < 2.0 * self.timestep_s:
            raise MjcfError("cushion_time_constant_s must be >= 2 × timestep_s")
        if not 0.0 < self.cylinder_length_fraction < 1.0:
            raise MjcfError("cylinder_length_fraction must be in (0, 1)")


def _neutral_joint_positions(geometry) -> tuple[np.ndarray, np.ndarray]:
    """Base and platform joint centres at neutral, MuJoCo world frame (6, 3)."""
    base = vector_to_mujoco(geometry.base_joints)
    position, _ = pose_to_mujoco(np.zeros(6), geometry.neutral_height_m)
    platform = position + vector_to_mujoco(geometry.platform_joints)
    return base, platform


def leg_neutral_lengths_m(geometry) -> np.ndarray:
    """Leg lengths (6,) at the neutral pose [m]."""
    base, platform = _neutral_joint_positions(geometry)
    return np.linalg.norm(platform - base, axis=1)


def _quat_z_to(direction: np.ndarray) -> np.ndarray:
    """Quaternion (w first) turning +z onto ``direction``."""
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, np.asarray(direction, dtype=float))
    return quat


def _effective_leg_mass_kg(geometry, settings: MjcfSettings) -> float:
    """Mass a servo sees: its share of the payload plus rod and armature."""
    return geometry.payload_mass_kg / 6.0 + geometry.rod_mass_kg + settings.slide_armature_kg


def build_spec(geometry, settings: MjcfSettings | None = None) -> mujoco.MjSpec:
    """Build the :class:`mujoco.MjSpec` of the Stewart platform for ``geometry``."""
    settings = settings or MjcfSettings()
    lmin, lmax = float(geometry.leg_min_length_m), float(geometry.leg_max_length_m)
    neutral_lengths = leg_neutral_lengths_m(geometry)
    if np.any(neutral_lengths < lmin) or np.any(neutral_lengths > lmax):
        raise MjcfError(
            f"neutral leg lengths {np.round(neutral_lengths, 4).tolist()} m lie outside the "
            f"stroke [{lmin:g}, {lmax:g}] m"
        )
    base, platform = _neutral_joint_positions(geometry)
    radius = 0.5 * float(geometry.leg_diameter_m)
    cylinder_length = settings.cylinder_length_fraction * lmin

    spec = mujoco.MjSpec()
    spec.modelname = names.MODEL_NAME
    spec.compiler.degree = False
    option = spec.option
    option.timestep = settings.timestep_s
    # implicitfast: the servo damping kv and joint damping are integrated
    # implicitly, which the stiff servo needs at 1 ms; the cheaper Euler is not.
    option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Newton converges in a few iterations on the 18 equality rows; the
    # closure violation then reflects solref only, not solver tolerance.
    option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    option.iterations = 50
    option.tolerance = 1e-10
    # No contacts: the bench is a mechanism, legs may pass each other visually.
    option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    option.gravity = [0.0, 0.0, -9.80665]

    # Default classes: the leg and its parts.
    leg = spec.add_default(names.LEG_CLASS, spec.default)
    leg.geom.contype = 0
    leg.geom.conaffinity = 0
    leg.geom.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    leg.site.size = [0.5 * radius, 0, 0]
    hinge = spec.add_default(names.LEG_HINGE_CLASS, leg)
    hinge.joint.type = mujoco.mjtJoint.mjJNT_HINGE
    hinge.joint.damping = [settings.hinge_damping_n_m_s_rad, 0, 0]
    slide = spec.add_default(names.LEG_SLIDE_CLASS, leg)
    slide.joint.type = mujoco.mjtJoint.mjJNT_SLIDE
    slide.joint.axis = [0, 0, 1]
    slide.joint.ref = lmin
    slide.joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    slide.joint.range = [lmin, lmax]
    slide.joint.armature = settings.slide_armature_kg
    slide.joint.damping = [settings.slide_damping_n_s_m, 0, 0]
    # End-stop cushion: a critically damped soft stop with a 20 ms time constant.
    slide.joint.solref_limit = [settings.cushion_time_constant_s, 1.0]
    kp = settings.servo_stiffness_n_m
    mass = _effective_leg_mass_kg(geometry, settings)
    kv = 2.0 * settings.servo_damping_ratio * np.sqrt(kp * mass)
    slide.actuator.set_to_intvelocity(kp=kp, kv=kv)
    v_max, f_max = geometry.actuator_velocity_rating_m_s, geometry.actuator_force_rating_n
    slide.actuator.ctrlrange = [-v_max, v_max]
    slide.actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    slide.actuator.forcerange = [-f_max, f_max]
    slide.actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    slide.actuator.actrange = [lmin, lmax]
    slide.actuator.actlimited = mujoco.mjtLimited.mjLIMITED_TRUE
    cylinder = spec.add_default(names.LEG_CYLINDER_CLASS, leg)
    cylinder.geom.size = [radius, 0.5 * cylinder_length, 0]
    cylinder.geom.pos = [0, 0, 0.5 * cylinder_length]
    cylinder.geom.mass = geometry.cylinder_mass_kg
    cylinder.geom.rgba = [0.35, 0.38, 0.42, 1]
    rod = spec.add_default(names.LEG_ROD_CLASS, leg)
    rod.geom.size = [0.6 * radius, 0.5 * cylinder_length, 0]
    rod.geom.pos = [0, 0, -0.5 * cylinder_length]
    rod.geom.mass = geometry.rod_mass_kg
    rod.geom.rgba = [0.75, 0.77, 0.8, 1]

    world = spec.worldbody
    world.add_light(name=names.LIGHT, pos=[0, 0, 4.0], dir=[0, 0, -1])
    world.add_geom(
        name=names.FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.05],
        pos=[0, 0, float(np.min(base[:, 2])) - 0.05], rgba=[0.9, 0.9, 0.88, 1],
        contype=0, conaffinity=0,
    )
    base_body = world.add_body(name=names.BASE_BODY)
    base_radius = float(np.max(np.linalg.norm(base[:, :2], axis=1)))
    base_body.add_geom(
        name=names.BASE_GEOM, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[base_radius, 0.01, 0], pos=[0, 0, float(np.min(base[:, 2])) - 0.01],
        rgba=[0.3, 0.3, 0.3, 1], contype=0, conaffinity=0,
    )

    for i in range(names.LEG_COUNT):
        direction = platform[i] - base[i]
        cyl = base_body.add_body(name=names.LEG_CYLINDER_BODIES[i], pos=base[i],
                                 quat=_quat_z_to(direction), childclass=names.LEG_CLASS)
        for axis, hinge_name in zip(([1, 0, 0], [0, 1, 0]), names.LEG_BASE_HINGES[i], strict=True):
            cyl.add_joint(spec.find_default(names.LEG_HINGE_CLASS), name=hinge_name, axis=axis)
        cyl.add_geom(spec.find_default(names.LEG_CYLINDER_CLASS), name=names.LEG_CYLINDER_GEOMS[i])
        cyl.add_site(name=names.LEG_BASE_SITES[i])
        rod_body = cyl.add_body(name=names.LEG_ROD_BODIES[i], pos=[0, 0, lmin])
        rod_body.add_joint(spec.find_default(names.LEG_SLIDE_CLASS), name=names.LEG_SLIDES[i])
        rod_body.add_geom(spec.find_default(names.LEG_ROD_CLASS), name=names.LEG_ROD_GEOMS[i])
        rod_body.add_site(name=names.LEG_ROD_END_SITES[i])

    platform_pos, platform_quat = pose_to_mujoco(np.zeros(6), geometry.neutral_height_m)
    plat = world.add_body(name=names.PLATFORM_BODY, pos=platform_pos, quat=platform_quat)
    plat.add_freejoint(name=names.PLATFORM_FREEJOINT)
    plat.explicitinertial = True
    plat.mass = float(geometry.payload_mass_kg)
    plat.ipos = vector_to_mujoco(np.asarray(geometry.payload_com_m, dtype=float))
    inertia = tensor_to_mujoco(geometry.inertia_matrix)
    plat.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2],
                        inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    platform_local = vector_to_mujoco(geometry.platform_joints)
    plat_radius = float(np.max(np.linalg.norm(platform_local[:, :2], axis=1)))
    plat.add_geom(name=names.PLATFORM_GEOM, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                  size=[plat_radius, 0.01, 0], pos=[0, 0, float(np.mean(platform_local[:, 2]))],
                  rgba=[0.2, 0.4, 0.7, 0.6], contype=0, conaffinity=0, mass=0.0)
    plat.add_site(name=names.PLATFORM_REFERENCE_SITE, size=[0.02, 0, 0])
    plat.add_site(name=names.PILOT_HEAD_SITE, size=[0.05, 0, 0],
                  pos=vector_to_mujoco(np.asarray(geometry.pilot_head_m, dtype=float)),
                  rgba=[0.9, 0.6, 0.1, 1])
    for i in range(names.LEG_COUNT):
        plat.add_site(name=names.LEG_PLATFORM_SITES[i], pos=platform_local[i], size=[radius, 0, 0])

    # Loop closure: the spherical joint at the platform. solref at 2 × timestep
    # is the stiffest MuJoCo accepts (refsafe); solimp near 1 over 1 mm.
    for i in range(names.LEG_COUNT):
        spec.add_equality(
            name=names.LEG_PLATFORM_CONNECTS[i], type=mujoco.mjtEq.mjEQ_CONNECT,
            objtype=mujoco.mjtObj.mjOBJ_SITE, name1=names.LEG_ROD_END_SITES[i],
            name2=names.LEG_PLATFORM_SITES[i],
            solref=[settings.closure_time_constant_s, 1.0],
            solimp=[0.95, 0.99, settings.closure_solimp_width_m, 0.5, 2.0],
        )
    for i in range(names.LEG_COUNT):
        spec.add_actuator(spec.find_default(names.LEG_SLIDE_CLASS), name=names.LEG_ACTUATORS[i],
                          target=names.LEG_SLIDES[i], trntype=mujoco.mjtTrn.mjTRN_JOINT)
    sen, obj = mujoco.mjtSensor, mujoco.mjtObj
    leg_sensors = (
        (names.LEG_FORCE_SENSORS, sen.mjSENS_ACTUATORFRC, obj.mjOBJ_ACTUATOR, names.LEG_ACTUATORS),
        (names.LEG_LENGTH_SENSORS, sen.mjSENS_JOINTPOS, obj.mjOBJ_JOINT, names.LEG_SLIDES),
        (names.LEG_VELOCITY_SENSORS, sen.mjSENS_JOINTVEL, obj.mjOBJ_JOINT, names.LEG_SLIDES),
        (names.LEG_BASE_REACTION_SENSORS, sen.mjSENS_FORCE, obj.mjOBJ_SITE, names.LEG_BASE_SITES),
    )
    for sensor_names, sensor_type, object_type, object_names in leg_sensors:
        for sensor_name, object_name in zip(sensor_names, object_names, strict=True):
            spec.add_sensor(name=sensor_name, type=sensor_type, objtype=object_type,
                            objname=object_name)
    spec.add_sensor(name=names.PILOT_HEAD_ACCELEROMETER, type=sen.mjSENS_ACCELEROMETER,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=names.PILOT_HEAD_SITE)
    spec.add_sensor(name=names.PILOT_HEAD_GYRO, type=sen.mjSENS_GYRO,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=names.PILOT_HEAD_SITE)

    _add_neutral_keyframe(spec, neutral_lengths)
    return spec


def _add_neutral_keyframe(spec: mujoco.MjSpec, neutral_lengths: np.ndarray) -> None:
    """Add the ``neutral`` keyframe: legs at their neutral lengths, setpoints on them."""
    model = spec.compile()
    qpos = model.qpos0.copy()
    act = np.zeros(model.na)
    for i in range(names.LEG_COUNT):
        qpos[model.joint(names.LEG_SLIDES[i]).qposadr[0]] = neutral_lengths[i]
        act[model.actuator(names.LEG_ACTUATORS[i]).actadr[0]] = neutral_lengths[i]
    spec.add_key(name=names.NEUTRAL_KEYFRAME, qpos=qpos, act=act)


def build_model(geometry, settings: MjcfSettings | None = None) -> mujoco.MjModel:
    """Compile the bench model for ``geometry``."""
    return build_spec(geometry, settings).compile()


def build_mjcf_xml(geometry, settings: MjcfSettings | None = None) -> str:
    """The MJCF XML text of the bench model for ``geometry``."""
    return build_spec(geometry, settings).to_xml()


def shipped_xml_path(geometry_name: str) -> Path:
    """Where the XML of the shipped geometry ``geometry_name`` lives."""
    return DATA_DIR / f"{geometry_name}.xml"


def write_shipped_xml(
    geometry, geometry_name: str, path: str | os.PathLike[str] | None = None
) -> Path:
    """Regenerate the shipped XML of a geometry (atomically); return its path."""
    target = Path(path) if path is not None else shipped_xml_path(geometry_name)
    atomic_write_text(target, build_mjcf_xml(geometry))
    return target
