"""Names of every element of the MJCF Stewart platform, in one place.

The builder (:mod:`models.mjcf_model`) creates elements under these names and
the bench (:mod:`bench.physics`) finds them by these names; nothing else spells
an element name. Per-leg names are tuples indexed by leg 0–5, in the order of
the geometry's joint arrays.
"""

from __future__ import annotations

__all__ = [
    "BASE_BODY",
    "BASE_GEOM",
    "FLOOR_GEOM",
    "LEG_ACTUATORS",
    "LEG_BASE_HINGES",
    "LEG_BASE_REACTION_SENSORS",
    "LEG_BASE_SITES",
    "LEG_CLASS",
    "LEG_COUNT",
    "LEG_CYLINDER_BODIES",
    "LEG_CYLINDER_CLASS",
    "LEG_CYLINDER_GEOMS",
    "LEG_FORCE_SENSORS",
    "LEG_HINGE_CLASS",
    "LEG_LENGTH_SENSORS",
    "LEG_PLATFORM_CONNECTS",
    "LEG_PLATFORM_SITES",
    "LEG_ROD_BODIES",
    "LEG_ROD_CLASS",
    "LEG_ROD_END_SITES",
    "LEG_ROD_GEOMS",
    "LEG_SLIDES",
    "LEG_SLIDE_CLASS",
    "LEG_VELOCITY_SENSORS",
    "LIGHT",
    "MODEL_NAME",
    "NEUTRAL_KEYFRAME",
    "PILOT_HEAD_ACCELEROMETER",
    "PILOT_HEAD_GYRO",
    "PILOT_HEAD_SITE",
    "PLATFORM_BODY",
    "PLATFORM_FREEJOINT",
    "PLATFORM_GEOM",
    "PLATFORM_REFERENCE_SITE",
]

LEG_COUNT = 6
MODEL_NAME = "cuebench_hexapod"
NEUTRAL_KEYFRAME = "neutral"

# Default classes: the leg and its parts.
LEG_CLASS = "leg"
LEG_HINGE_CLASS = "leg_universal"
LEG_SLIDE_CLASS = "leg_slide"
LEG_CYLINDER_CLASS = "leg_cylinder"
LEG_ROD_CLASS = "leg_rod"

# Fixed base.
FLOOR_GEOM = "floor"
LIGHT = "top_light"
BASE_BODY = "base"
BASE_GEOM = "base_frame"

# Moving platform: a free body carrying the payload (cockpit and pilot).
PLATFORM_BODY = "platform"
PLATFORM_FREEJOINT = "platform_free"
PLATFORM_GEOM = "platform_frame"
PLATFORM_REFERENCE_SITE = "platform_reference"
PILOT_HEAD_SITE = "pilot_head"
PILOT_HEAD_ACCELEROMETER = "pilot_head_accelerometer"
PILOT_HEAD_GYRO = "pilot_head_gyro"


def _per_leg(pattern: str) -> tuple[str, ...]:
    return tuple(pattern.format(leg) for leg in range(LEG_COUNT))


# Each leg: a cylinder on a universal joint at the base, a rod on the actuated slide.
LEG_BASE_SITES = _per_leg("leg{}_base_joint")
LEG_CYLINDER_BODIES = _per_leg("leg{}_cylinder")
LEG_CYLINDER_GEOMS = _per_leg("leg{}_cylinder_geom")
#: The two hinges of each universal joint (about the cylinder's x and y axes).
LEG_BASE_HINGES = tuple((f"leg{leg}_universal_x", f"leg{leg}_universal_y") for leg in range(6))
LEG_ROD_BODIES = _per_leg("leg{}_rod")
LEG_ROD_GEOMS = _per_leg("leg{}_rod_geom")
LEG_SLIDES = _per_leg("leg{}_slide")
LEG_ROD_END_SITES = _per_leg("leg{}_rod_end")
LEG_PLATFORM_SITES = _per_leg("leg{}_platform_joint")
#: Loop closures: the spherical joint at the platform (connect constraint).
LEG_PLATFORM_CONNECTS = _per_leg("leg{}_platform_spherical")
LEG_ACTUATORS = _per_leg("leg{}_servo")
LEG_FORCE_SENSORS = _per_leg("leg{}_force")
LEG_LENGTH_SENSORS = _per_leg("leg{}_length")
LEG_VELOCITY_SENSORS = _per_leg("leg{}_velocity")
#: Force sensors on the base-joint sites: the force the base exerts on the cylinder.
LEG_BASE_REACTION_SENSORS = _per_leg("leg{}_base_reaction")
