"""Simulator classes: the cab, the pilot's head, the actuators and the start base of a class
of flight simulator, one shipped data file each (``models/data/simulators/*.toml``).

A motion system is built for its class of aircraft and training. A class fixes what
the design does not choose (the paper's own sizes are the Wright Flyer class's):

- the **payload** on the platform: cab, seats, displays and crew, its mass [kg],
  principal inertia [kg·m²] and centre of mass, and the cab's size;
- the **pilot's head** (the vestibular system, where the cues are judged);
- the **actuator** class: stroke, force and velocity ratings, leg diameter and the
  masses of cylinder and rod;
- the **start base**: the joint layout the co-design starts from (Fig. 7's
  double-concentric layout, :func:`models.geometry.concentric_joints`), at the
  neutral height that puts every leg at mid-stroke, or a given one;
- the **strokes of the trade-off** around the class's own stroke.

:func:`simulator_class` reads a class by name (or a path), :meth:`SimulatorClass.start_geometry`
builds its :class:`models.geometry.HexapodGeometry`. Each file cites the data sheets its
figures come from and says which figures are engineering choices.

Examples
--------
>>> sim = simulator_class("transport")
>>> sim.actuator.stroke_m > 1.0
True
>>> round(sim.start_geometry().stroke_m, 3) == round(sim.actuator.stroke_m, 3)
True
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from cuebench.models.actuator import ACTUATOR_KINDS, ActuatorStiffness
from cuebench.models.geometry import HexapodGeometry, concentric_joints
from cuebench.pilot.parameter_files import (
    holds_dataclass,
    load_parameters,
    resolve_shipped,
    shipped_names,
)
from cuebench.pilot.validation import InputError, require_positive, require_range

__all__ = [
    "SIMULATOR_DIR",
    "Actuator",
    "Cab",
    "Layout",
    "SimulatorClass",
    "SimulatorClassError",
    "resolve_simulator_class_path",
    "simulator_class",
    "simulator_class_names",
]

SIMULATOR_DIR = Path(__file__).parent / "data" / "simulators"


class SimulatorClassError(InputError):
    """A simulator class that is not valid or not known (the message names the field)."""


Vector3 = tuple[float, float, float]


@dataclass(frozen=True)
class Cab:
    """The moving payload: cab, seats, displays and crew.

    Parameters
    ----------
    mass_kg : float
        Everything the legs carry above the platform joints [kg].
    inertia_kg_m2 : (Ixx, Iyy, Izz)
        Principal inertia about the centre of mass, platform axes [kg·m²].
    com_m : (x, y, z)
        Centre of mass in the platform frame (z down) [m].
    size_m : (length, width, height)
        The cab's outer size [m].
    pilot_head_m : (x, y, z)
        The pilot's head (vestibular system) in the platform frame [m].
    """

    mass_kg: float
    inertia_kg_m2: Vector3
    com_m: Vector3
    size_m: Vector3
    pilot_head_m: Vector3

    def __post_init__(self) -> None:
        require_positive("cab.mass_kg", self.mass_kg, SimulatorClassError)
        for name in ("inertia_kg_m2", "size_m"):
            for i, value in enumerate(getattr(self, name)):
                require_positive(f"cab.{name}[{i}]", value, SimulatorClassError)
        ixx, iyy, izz = self.inertia_kg_m2
        if not (ixx + iyy >= izz and iyy + izz >= ixx and izz + ixx >= iyy):
            raise SimulatorClassError(
                f"cab.inertia_kg_m2 {self.inertia_kg_m2} breaks the triangle inequality of a "
                "rigid body's principal inertia")


@dataclass(frozen=True)
class Actuator:
    """One leg's actuator: its stroke, ratings and masses.

    Parameters
    ----------
    kind : {"electric", "hydraulic"}
    stroke_m : float
        Usable stroke, joint to joint [m].
    retracted_length_m : float
        Joint-to-joint length fully retracted [m].
    force_rating_n, velocity_rating_m_s : float
        Largest allowed force [N] and extension rate [m/s].
    diameter_m : float
        Outer diameter; legs keep this far apart [m].
    cylinder_mass_kg, rod_mass_kg : float
        Mass of the cylinder (base side) and of the rod (platform side) [kg].
    stiffness : ActuatorStiffness
        The leg's axial stiffness and the drive's reflected inertia, of the same kind
        (:mod:`models.actuator`): from the class's actuator data, cited in its file.
    """

    kind: str
    stroke_m: float
    retracted_length_m: float
    force_rating_n: float
    velocity_rating_m_s: float
    diameter_m: float
    cylinder_mass_kg: float
    rod_mass_kg: float
    stiffness: ActuatorStiffness = field(default_factory=ActuatorStiffness)

    def __post_init__(self) -> None:
        if self.kind not in ACTUATOR_KINDS:
            raise SimulatorClassError(f"actuator.kind must be one of "
                                      f"{', '.join(map(repr, ACTUATOR_KINDS))} "
                                      f"(got {self.kind!r})")
        for name in ("stroke_m", "retracted_length_m", "force_rating_n", "velocity_rating_m_s",
                     "diameter_m", "cylinder_mass_kg", "rod_mass_kg"):
            require_positive(f"actuator.{name}", getattr(self, name), SimulatorClassError)
        if self.stiffness.kind != self.kind:
            raise SimulatorClassError(f"actuator.stiffness.kind must be the actuator's kind "
                                      f"{self.kind!r} (got {self.stiffness.kind!r})")


@dataclass(frozen=True)
class Layout:
    """The start base's joints (:func:`models.geometry.concentric_joints`, conventional:
    fore and aft pairs alike).

    Parameters
    ----------
    base_radius_m, platform_radius_m : float
        Radius of the lower and upper joint circles [m].
    base_pair_spacing_m, platform_pair_spacing_m : float
        Distance between the two joints of a pair (a chord) [m].
    neutral_height_m : float
        Height of the platform above the base at neutral [m]; 0: the height that puts
        every leg at mid-stroke.
    joint_limit_deg : float
        Largest angle of a leg from its joint's neutral axis [deg].
    max_jacobian_condition : float
        Bound of the length-scaled Jacobian's condition number (``models.kinematics``).
    """

    base_radius_m: float
    platform_radius_m: float
    base_pair_spacing_m: float
    platform_pair_spacing_m: float
    neutral_height_m: float = 0.0
    joint_limit_deg: float = 40.0
    max_jacobian_condition: float = 20.0

    def __post_init__(self) -> None:
        for name in ("base_radius_m", "platform_radius_m"):
            require_positive(f"layout.{name}", getattr(self, name), SimulatorClassError)
        for name, radius in (("base_pair_spacing_m", self.base_radius_m),
                             ("platform_pair_spacing_m", self.platform_radius_m)):
            require_range(f"layout.{name}", getattr(self, name), 0.0, 2.0 * radius,
                          open_low=True, open_high=True, error=SimulatorClassError)
        require_range("layout.neutral_height_m", self.neutral_height_m, 0.0, 50.0,
                      error=SimulatorClassError)
        require_range("layout.joint_limit_deg", self.joint_limit_deg, 0.0, 90.0,
                      open_low=True, error=SimulatorClassError)


@dataclass(frozen=True)
class SimulatorClass:
    """A class of flight simulator (module docstring).

    Parameters
    ----------
    name : str
        Short name, as the file's stem (``"transport"``).
    description : str
        What the class is, for whom.
    categories : tuple of str
        The aircraft categories it serves (:data:`pilot.jsbsim_aircraft.CATEGORIES`).
    sources : tuple of str
        Where the figures come from; the engineering choices say so.
    cab : Cab
    actuator : Actuator
    layout : Layout
    tradeoff_strokes_m : tuple of float
        Strokes of the design's stroke trade-off [m], ascending, the class's own among them.
    """

    name: str
    description: str
    categories: tuple[str, ...]
    sources: tuple[str, ...]
    cab: Cab
    actuator: Actuator
    layout: Layout
    tradeoff_strokes_m: tuple[float, ...]

    def __post_init__(self) -> None:
        strokes = self.tradeoff_strokes_m
        if not strokes or list(strokes) != sorted(set(strokes)):
            raise SimulatorClassError(f"tradeoff_strokes_m must be ascending and distinct "
                                      f"(got {list(strokes)})")
        if not any(math.isclose(s, self.actuator.stroke_m, rel_tol=1e-9) for s in strokes):
            raise SimulatorClassError(f"tradeoff_strokes_m {list(strokes)} must hold the "
                                      f"actuator's stroke {self.actuator.stroke_m:g} m")
        for i, stroke in enumerate(strokes):
            require_range(f"tradeoff_strokes_m[{i}]", stroke, 0.0, 2.0, open_low=True,
                          error=SimulatorClassError)
        self.start_geometry()  # a class whose start base is not valid fails when read

    def start_geometry(self) -> HexapodGeometry:
        """The start base: the layout's joints, the actuator, the cab (module docstring)."""
        layout, actuator, cab = self.layout, self.actuator, self.cab
        base, platform = concentric_joints(
            (layout.base_radius_m,) * 2, (layout.platform_radius_m,) * 2,
            (2.0 * math.asin(0.5 * layout.base_pair_spacing_m / layout.base_radius_m),) * 2,
            (2.0 * math.asin(0.5 * layout.platform_pair_spacing_m / layout.platform_radius_m),)
            * 2)
        height = layout.neutral_height_m
        if height == 0.0:
            reach = float(np.linalg.norm(np.subtract(platform[0], base[0])[:2]))
            middle = actuator.retracted_length_m + 0.5 * actuator.stroke_m
            if middle <= reach:
                raise SimulatorClassError(
                    f"{self.name}: a leg at mid-stroke ({middle:.3g} m) cannot reach from the "
                    f"base to the platform joint ({reach:.3g} m apart in plan)")
            height = math.sqrt(middle**2 - reach**2)
        limit = math.radians(layout.joint_limit_deg)
        return HexapodGeometry(
            base_joints_m=base, platform_joints_m=platform, neutral_height_m=height,
            leg_min_length_m=actuator.retracted_length_m,
            leg_max_length_m=actuator.retracted_length_m + actuator.stroke_m,
            base_joint_limit_rad=limit, platform_joint_limit_rad=limit,
            leg_diameter_m=actuator.diameter_m, payload_mass_kg=cab.mass_kg,
            payload_inertia_kg_m2=cab.inertia_kg_m2, payload_com_m=cab.com_m,
            pilot_head_m=cab.pilot_head_m, actuator_force_rating_n=actuator.force_rating_n,
            actuator_velocity_rating_m_s=actuator.velocity_rating_m_s,
            cylinder_mass_kg=actuator.cylinder_mass_kg, rod_mass_kg=actuator.rod_mass_kg,
            actuator_stiffness=actuator.stiffness,
            max_jacobian_condition=layout.max_jacobian_condition, symmetric_xz=True,
            description=f"start base of the {self.name} simulator class "
                        f"(models/data/simulators/{self.name}.toml): {self.description}",
        )


def simulator_class_names() -> list[str]:
    """The shipped simulator classes."""
    return sorted(shipped_names(SIMULATOR_DIR, holds_dataclass(SimulatorClass)))


def resolve_simulator_class_path(name_or_path: str | os.PathLike[str]) -> Path:
    """The file of a shipped simulator class by name, or a class file by path."""
    return resolve_shipped(name_or_path, "simulator class", SIMULATOR_DIR,
                           holds_dataclass(SimulatorClass), SimulatorClassError)


def simulator_class(name_or_path: str | os.PathLike[str]) -> SimulatorClass:
    """A shipped simulator class by name, or a class file (``.toml``/``.json``) by path."""
    return load_parameters(SimulatorClass, resolve_simulator_class_path(name_or_path))
