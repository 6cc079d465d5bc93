"""Simulator classes: the shipped files, their start bases, and a design that names one."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import tomli_w
from cuebench.bench.design.config import baseline_geometry, load_design_config, search_box
from cuebench.bench.design.settings import DesignConfigError
from cuebench.models.base_dynamics import base_modes, required_natural_frequency_hz
from cuebench.models.geometry import load_geometry
from cuebench.models.kinematics import static_leg_forces
from cuebench.models.optimisation import DESIGN_VARIABLES, layout_variables
from cuebench.models.simulator_class import (
    SimulatorClassError,
    simulator_class,
    simulator_class_names,
)
from cuebench.pilot.jsbsim_aircraft import CATEGORIES
from cuebench.pilot.parameter_files import parameters_to_mapping
from cuebench.pilot.validation import InputError
from numpy.testing import assert_allclose

NAMES = simulator_class_names()


def test_the_shipped_classes_cover_every_aircraft_category():
    assert set(NAMES) == {"wright_flyer", "light", "general_aviation", "transport"}
    for category in CATEGORIES:  # the category's default class serves it
        assert category in simulator_class(category).categories


def test_the_wright_flyer_class_builds_the_shipped_baseline():
    # The Wright Flyer design is unchanged: its class's start base is baseline.json
    # (6 decimals in the file).
    built, shipped = simulator_class("wright_flyer").start_geometry(), load_geometry("baseline")
    for name in ("base_joints_m", "platform_joints_m"):
        assert_allclose(getattr(built, name), getattr(shipped, name), atol=1e-6)
    for name in ("neutral_height_m", "leg_min_length_m", "leg_max_length_m", "payload_mass_kg",
                 "actuator_force_rating_n", "actuator_velocity_rating_m_s", "leg_diameter_m",
                 "base_joint_limit_rad", "cylinder_mass_kg", "rod_mass_kg",
                 "actuator_stiffness"):
        assert getattr(built, name) == pytest.approx(getattr(shipped, name), abs=1e-9), name
    for name in ("payload_inertia_kg_m2", "payload_com_m", "pilot_head_m"):
        assert_allclose(getattr(built, name), getattr(shipped, name))


@pytest.mark.parametrize("name", NAMES)
def test_each_start_base_carries_its_class_and_holds_its_cab(name):
    sim = simulator_class(name)
    geometry = sim.start_geometry()
    assert geometry.stroke_m == pytest.approx(sim.actuator.stroke_m, rel=1e-12)
    assert geometry.payload_mass_kg == sim.cab.mass_kg
    assert geometry.pilot_head_m == sim.cab.pilot_head_m
    if sim.layout.neutral_height_m == 0.0:  # at mid-stroke, every leg
        middle = sim.actuator.retracted_length_m + 0.5 * sim.actuator.stroke_m
        assert_allclose(geometry.neutral_leg_lengths_m, middle, rtol=1e-12)
    # The cab at rest at neutral: each leg carries about m g / (6 sin(elevation)),
    # well within its rating (an independent check of the class's figures).
    legs = geometry.neutral_legs
    elevation = np.arcsin(-legs[:, 2] / np.linalg.norm(legs, axis=1))
    expected = sim.cab.mass_kg * 9.80665 / (6.0 * np.sin(elevation))
    forces = static_leg_forces(geometry, np.zeros((1, 6)))[0]
    assert_allclose(forces, expected, rtol=0.05)
    assert np.all(forces < 0.5 * sim.actuator.force_rating_n)
    # The box inertia of the cab's mass and size (the files say so).
    length, width, height = sim.cab.size_m
    box = sim.cab.mass_kg / 12.0 * np.array([width**2 + height**2, length**2 + height**2,
                                             length**2 + width**2])
    assert_allclose(sim.cab.inertia_kg_m2, box, rtol=0.01)


def test_a_class_whose_strokes_miss_its_own_is_named(tmp_path):
    mapping = parameters_to_mapping(simulator_class("light"))
    mapping["tradeoff_strokes_m"] = [0.2, 0.45]
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(mapping))
    with pytest.raises(InputError, match=r"bad.toml: tradeoff_strokes_m .* must hold the "
                                         r"actuator's stroke 0.3 m"):
        simulator_class(path)
    with pytest.raises(SimulatorClassError, match="unknown simulator class 'airliner'"):
        simulator_class("airliner")


def test_a_design_that_names_a_class_runs_on_its_start_base(tmp_path):
    design = tmp_path / "d.toml"
    design.write_text('base = "wright_flyer"\nsimulator = "transport"\n')
    config = load_design_config(design)
    transport = simulator_class("transport")
    assert config.simulator == transport
    assert config.hexapod.baseline == "simulator"
    assert config.hexapod.stroke_m == transport.actuator.stroke_m
    assert config.codesign.strokes_m == transport.tradeoff_strokes_m
    assert baseline_geometry(config) == transport.start_geometry().replace(
        min_stroke_reserve_m=config.faults.safety.stroke_reserve_m)
    # The file's own keys win over the class's.
    design.write_text('base = "wright_flyer"\nsimulator = "transport"\n[hexapod]\nstroke_m = 1.2\n')
    assert load_design_config(design).hexapod.stroke_m == 1.2
    design.write_text('base = "wright_flyer"\nsimulator = "airliner"\n')
    with pytest.raises(DesignConfigError, match=r"'simulator'.*unknown simulator class"):
        load_design_config(design)


def test_the_shipped_designs_name_the_wright_flyer_class_and_keep_its_baseline():
    for name in ("wright_flyer_design.toml", "c172p_design.toml"):
        config = load_design_config(f"bench/data/{name}")
        assert config.simulator.name == "wright_flyer"
        assert config.hexapod.baseline == "baseline" and config.hexapod.stroke_m == 0.2
        assert baseline_geometry(config) == load_geometry("baseline").replace(
            min_stroke_reserve_m=config.faults.safety.stroke_reserve_m)
    assert dataclasses.replace(load_design_config()).codesign.strokes_m == (0.2, 0.3, 0.45, 0.6)


@pytest.mark.parametrize("name", NAMES)
def test_each_class_sizes_its_leg_stiffness_to_its_payload(name):
    # Electric legs: the servo loop (1e7 N/m per 400 kg of cab, the baseline's loop
    # bandwidth) in series with the ball-screw drive train, which softens it; the
    # start base gets the class's stiffness and reflected inertia.
    sim = simulator_class(name)
    stiffness = sim.actuator.stiffness
    assert stiffness.kind == sim.actuator.kind
    assert sim.start_geometry().actuator_stiffness == stiffness
    servo = 1e7 * sim.cab.mass_kg / 400.0
    k = stiffness.axial_stiffness_n_m(sim.actuator.stroke_m)
    assert 0.5 * servo <= k <= servo  # the 80 mm screw of the transport class halves it
    assert stiffness.reflected_mass_kg > 0.0


def test_the_transport_start_base_meets_the_bandwidth_requirement_at_neutral():
    # With its ball-screw legs (1.6e8 N/m, 2.6 t reflected each) the 12 t cab's lowest
    # rigid-body mode at neutral is 13.4 Hz, above the 10.3 Hz that the cue band and the
    # correlation ask of every base; the 1e7 N/m servo of the small classes gave 3.6 Hz.
    geometry = simulator_class("transport").start_geometry()
    lowest = base_modes(geometry).lowest_hz
    assert lowest == pytest.approx(13.42, abs=0.05)
    assert lowest > required_natural_frequency_hz()
    soft = geometry.replace(actuator_stiffness=geometry.actuator_stiffness.replace(
        servo_stiffness_n_m=1e7, reflected_mass_kg=40.0))
    assert base_modes(soft).lowest_hz == pytest.approx(3.57, abs=0.05)


def test_a_stiffness_of_another_kind_is_named(tmp_path):
    mapping = parameters_to_mapping(simulator_class("light"))
    mapping["actuator"]["stiffness"] = {"kind": "hydraulic", "piston_area_m2": 1e-3}
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(mapping))
    with pytest.raises(InputError, match="actuator.stiffness.kind must be the actuator's kind "
                                         "'electric' \\(got 'hydraulic'\\)"):
        simulator_class(path)


@pytest.mark.parametrize("name", NAMES)
def test_the_search_box_is_the_same_around_every_class_start(name, tmp_path):
    # The box spans the same multiples of each class's start radii and height as the
    # paper's Wright Flyer box of its baseline: the start lies at the same place in it.
    design = tmp_path / "d.toml"
    design.write_text(f'base = "wright_flyer"\nsimulator = "{name}"\n')
    config = load_design_config(design)
    low, high = np.array(search_box(config).bounds()).T
    start = layout_variables(baseline_geometry(config))
    where = (start - low) / (high - low)
    wright = np.array(list(DESIGN_VARIABLES.values())).T
    baseline = (layout_variables(load_geometry("baseline")) - wright[0]) / (wright[1] - wright[0])
    sized = [i for i, n in enumerate(DESIGN_VARIABLES) if "radius" in n or "neutral_h" in n]
    assert_allclose(where[sized], baseline[sized], atol=1e-6)
    assert np.all((where > 0.0) & (where < 1.0))

