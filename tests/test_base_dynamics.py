"""The base's rigid-body dynamics (models.base_dynamics) against hand calculations and the bench."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from cuebench.bench.base_resonance import resonance_check
from cuebench.bench.motion_response import (
    MEASURED_FREQUENCIES_RAD_S,
    measure_motion_response,
    multisine_runs,
)
from cuebench.models import names
from cuebench.models.actuator import ActuatorStiffness, ActuatorStiffnessError
from cuebench.models.base_dynamics import (
    MODEL_FREQUENCIES_RAD_S,
    REQUIRED_CORRELATION,
    base_modes,
    envelope_dynamics,
    model_motion_response,
    spatial_mass_matrix,
)
from cuebench.models.cue_prediction import CuePredictor
from cuebench.models.geometry import load_geometry
from cuebench.models.mjcf_model import build_model, servo_stiffness_n_m
from cuebench.models.optimisation import layout_geometry, layout_variables
from cuebench.washout.cue_fidelity import cue_correlation, fidelity_margin
from cuebench.washout.envelope import MotionEnvelope
from cuebench.washout.simulator_trajectory import SimulatorTrajectory
from numpy.testing import assert_allclose

GEOMETRIES = ("baseline", None)  # None: the shipped optimised Wright Flyer base (the default)


@pytest.mark.parametrize("name", GEOMETRIES)
def test_model_agrees_with_the_benchs_measured_resonances(bench_multisine, name) -> None:
    """Every mode with a resonance peak (ζ < 1/√2) is within 5 % of the frequency
    identified from the bench's measured multisine response; the lowest is resonant."""
    geometry, physics, runs = bench_multisine(name)
    check = resonance_check(geometry, physics, runs)
    assert check.resonant[0]
    assert check.worst_resonant_error < 0.05, check.to_mapping()


@pytest.mark.parametrize("name", GEOMETRIES)
def test_model_response_agrees_with_the_benchs(bench_multisine, name) -> None:
    """The model's response per pose component, up to 16 Hz, is the bench's measured one
    within 0.03 in gain and 6° in phase."""
    geometry, _, runs = bench_multisine(name)
    measured = measure_motion_response(geometry, runs=runs).response
    model = model_motion_response(geometry, MEASURED_FREQUENCIES_RAD_S).response
    assert_allclose(np.abs(model), np.abs(measured), atol=0.03)
    assert np.max(np.abs(np.degrees(np.angle(model / measured)))) < 6.0


def test_default_bench_runs_are_measured_once_and_equal_an_explicit_benchs(
        bench_multisine) -> None:
    """Without a bench given, a geometry's multisine runs are measured once (a design asks
    for its final base's three times) and are those of a fresh default bench, bit for bit."""
    geometry, _, runs = bench_multisine("baseline")
    first = multisine_runs(geometry)
    assert multisine_runs(geometry) is first
    for ours, theirs in zip(first, runs, strict=True):
        np.testing.assert_array_equal(ours.log.platform_pose, theirs.log.platform_pose)
        np.testing.assert_array_equal(ours.log.leg_forces_n, theirs.log.leg_forces_n)


def test_heave_mode_of_a_symmetric_base_is_the_hand_calculation() -> None:
    """The baseline is symmetric three ways and about X–Z: heave is a mode of its own,
    ω² = k Σu_z² / (m + Σ[(m_rod + m_drive) u_z² + I_swing/L² (1 − u_z²)])."""
    geometry = load_geometry("baseline")
    legs = geometry.neutral_legs
    length = np.linalg.norm(legs, axis=1)
    uz = legs[:, 2] / length
    part = 0.55 * geometry.leg_min_length_m  # the bench's cylinder and rod length
    radius = 0.045
    swing = (geometry.cylinder_mass_kg * ((3 * radius**2 + part**2) / 12 + part**2 / 4)
             + geometry.rod_mass_kg * ((3 * (0.6 * radius) ** 2 + part**2) / 12
                                       + (length - part / 2) ** 2))
    axial = geometry.rod_mass_kg + geometry.actuator_stiffness.reflected_mass_kg
    mass = geometry.payload_mass_kg + np.sum(axial * uz**2 + swing / length**2 * (1 - uz**2))
    expected = np.sqrt(1e7 * np.sum(uz**2) / mass) / (2 * np.pi)
    modes = base_modes(geometry)
    heave = modes.names.index("heave")
    assert modes.frequencies_hz[heave] == pytest.approx(expected, rel=1e-9)


def test_leg_inertia_is_mujocos() -> None:
    """With the payload's own mass matrix removed, what is left is the legs': compared
    with MuJoCo's joint-space inertia mapped to the platform twist at neutral (the bench
    computes it from its bodies), to rounding."""
    geometry = load_geometry("baseline")
    light = geometry.replace(payload_mass_kg=1e-6, payload_inertia_kg_m2=(1e-6,) * 3)
    model = build_model(light)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    # The equality constraints' null space: joint velocities that keep the loops closed,
    # parametrised by the platform's free-joint velocity.
    jac = data.efc_J[: data.nefc * model.nv].reshape(data.nefc, model.nv)
    start = model.joint(names.PLATFORM_FREEJOINT).dofadr[0]
    platform = np.arange(start, start + 6)
    legs = np.setdiff1d(np.arange(model.nv), platform)
    closure = np.zeros((model.nv, 6))
    closure[platform] = np.eye(6)
    closure[legs] = -np.linalg.solve(jac[:, legs], jac[:, platform])
    joint_space = closure.T @ full @ closure
    # MuJoCo's free joint: linear velocity (world, z up) then angular (body frame).
    flip = np.diag([1.0, -1.0, -1.0])
    to_twist = np.block([[flip, np.zeros((3, 3))], [np.zeros((3, 3)), flip]])
    ours = to_twist.T @ spatial_mass_matrix(light)[0] @ to_twist
    assert_allclose(ours, joint_space, rtol=1e-9, atol=1e-9 * np.max(np.abs(joint_space)))


def test_flatter_legs_soften_the_vertical_modes_and_stiffen_yaw() -> None:
    """A wider base circle at the same height tilts the legs towards the horizontal: the
    modes the legs' vertical components carry (pitch, roll, heave) go down, yaw goes up."""
    geometry = load_geometry("baseline")
    variables = layout_variables(geometry)
    wide = variables.copy()
    wide[:2] *= 1.4                                   # base radii, fore and aft
    flat = layout_geometry(geometry, wide, geometry.stroke_m)

    def frequency(g, motion: str) -> float:
        modes = base_modes(g)
        return float(min(f for f, n in zip(modes.frequencies_hz, modes.names, strict=True)
                         if n == motion))

    for motion in ("pitch", "roll", "heave"):
        assert frequency(flat, motion) < 0.9 * frequency(geometry, motion)
    assert frequency(flat, "yaw") > 1.05 * frequency(geometry, "yaw")


def test_envelope_dynamics_includes_neutral_and_the_envelope() -> None:
    geometry = load_geometry("baseline")
    envelope = MotionEnvelope(center=(0.0,) * 6, semi_axes=(0.05, 0.05, 0.04, 0.1, 0.1, 0.1),
                              max_velocity=(0.1,) * 6, max_acceleration=(1.0,) * 6)
    dynamics = envelope_dynamics(geometry, envelope)
    assert dynamics.neutral_hz == pytest.approx(base_modes(geometry).lowest_hz)
    assert dynamics.lowest_hz < dynamics.neutral_hz
    assert dynamics.max_condition > 1.0


def test_a_hydraulic_leg_is_its_oil_column_on_the_bench() -> None:
    """The bench's servo gain is 4βA²/V_t (Merritt) for a hydraulic actuator, and the
    model's frequencies scale with √k."""
    geometry = load_geometry("baseline")
    oil = ActuatorStiffness(kind="hydraulic", piston_area_m2=1.2e-3, dead_volume_m3=2e-5,
                            reflected_mass_kg=40.0)
    hydraulic = geometry.replace(actuator_stiffness=oil)
    k = 4 * 1.4e9 * 1.2e-3**2 / (1.2e-3 * geometry.stroke_m + 2e-5)
    assert servo_stiffness_n_m(hydraulic) == pytest.approx(k, rel=1e-12)
    assert build_model(hydraulic).actuator_gainprm[0, 0] == pytest.approx(k, rel=1e-12)
    ratio = base_modes(hydraulic).frequencies_hz / base_modes(geometry).frequencies_hz
    assert_allclose(ratio, np.sqrt(k / 1e7), rtol=1e-9)


@pytest.mark.parametrize("changes, message", [
    ({"kind": "pneumatic"}, "kind must be one of"),
    ({"kind": "hydraulic"}, "piston_area_m2 must be > 0 for a hydraulic actuator"),
    ({"servo_stiffness_n_m": 0.0}, "servo_stiffness_n_m"),
    ({"reflected_mass_kg": -1.0}, "reflected_mass_kg"),
])
def test_bad_actuator_stiffness_is_refused(changes, message) -> None:
    with pytest.raises(ActuatorStiffnessError, match=message):
        ActuatorStiffness(**changes)


def _command(seed: int) -> SimulatorTrajectory:
    """10 s of equal acceleration at 0.5–8 Hz in every pose component, faded in over 1 s."""
    rng = np.random.default_rng(seed)
    t = np.arange(1000) * 0.01
    omega = 2 * np.pi * np.geomspace(0.5, 8.0, 7)
    pose, rate, acc = (np.zeros((t.size, 6)) for _ in range(3))
    for dof in range(6):
        phase = rng.uniform(0, 2 * np.pi, omega.size)
        amplitude = (0.3 if dof < 3 else 0.2) / omega**2
        arg = np.outer(t, omega) + phase
        pose[:, dof] = np.sin(arg) @ amplitude
        rate[:, dof] = np.cos(arg) @ (amplitude * omega)
        acc[:, dof] = -np.sin(arg) @ (amplitude * omega**2)
    fade = np.minimum(t, 1.0)
    e = ((1 - np.cos(np.pi * fade)) / 2)[:, None]
    de = np.where(t < 1.0, np.pi / 2 * np.sin(np.pi * fade), 0.0)[:, None]
    dde = np.where(t < 1.0, np.pi**2 / 2 * np.cos(np.pi * fade), 0.0)[:, None]
    return SimulatorTrajectory(t, e * pose, de * pose + e * rate,
                               dde * pose + 2 * de * rate + e * acc)


@pytest.mark.parametrize("name", GEOMETRIES)
def test_fast_cue_prediction_is_the_full_one(name) -> None:
    """The predictor (transforms once, specific force linearised) gives the correlation of
    washout.cue_fidelity.cue_correlation on the model's response within 1e-3, and its
    margin is fidelity_margin's."""
    geometry = load_geometry(name)
    commands = [_command(7), _command(8)]
    predictor = CuePredictor(commands, geometry.pilot_head_m, REQUIRED_CORRELATION)
    response = model_motion_response(geometry, MODEL_FREQUENCIES_RAD_S)
    full = [cue_correlation(response, c, geometry.pilot_head_m) for c in commands]
    assert_allclose(predictor.correlations(geometry), full, atol=1e-3)
    margin = fidelity_margin(response, geometry.pilot_head_m, REQUIRED_CORRELATION)(commands)
    assert predictor.margin(geometry) == pytest.approx(margin, abs=1e-3 / 0.03)
    assert min(full) < 0.995  # fast enough a command for the base to matter
