"""The envelope sweep: trajectories to the boundary at the envelope's rates, member loads, CLI.

Geometry: the shipped optimised Wright Flyer base; envelope: the shipped Wright Flyer
envelope (``washout/data/wright_flyer_envelope.json``).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cuebench.bench.design.cli import main
from cuebench.bench.envelope_rays import ray_trajectory
from cuebench.bench.envelope_sweep import (
    MEMBER_KINDS,
    QUICK_SWEEP,
    SweepError,
    member_names,
    sweep_envelope,
    trajectory_member_peaks,
)
from cuebench.models import OPTIMISED_PATH, load_geometry
from cuebench.models.workspace import (
    PAPER_ENVELOPE_PATH,
    WRIGHT_FLYER_ENVELOPE_PATH,
    workspace_objective,
)
from cuebench.washout.envelope import load_envelope
from numpy.testing import assert_allclose

GEOMETRY = load_geometry(OPTIMISED_PATH)
ENVELOPE = load_envelope(WRIGHT_FLYER_ENVELOPE_PATH)
RATING_N = GEOMETRY.actuator_force_rating_n


@pytest.mark.parametrize("direction", [np.eye(6)[2], -np.eye(6)[1],
                                       np.array([0.3, -0.5, 0.2, 0.6, -0.4, 0.3])])
def test_ray_trajectory_reaches_the_boundary_at_the_envelope_rates(direction):
    direction = direction / np.linalg.norm(direction)
    scale = 0.2
    span = scale * ENVELOPE.semi_axes_array * direction
    t, poses, rates = ray_trajectory(ENVELOPE, span, scale, settle_s=QUICK_SWEEP.settle_s)
    radius = ENVELOPE.normalized_radius(poses)
    # It starts and ends at rest on the scaled boundary, and never leaves the ellipsoid.
    assert_allclose([radius[0], radius[-1], radius.max()], scale, rtol=1e-9)
    assert_allclose(rates[[0, -1]], 0.0, atol=1e-12)
    # The rates are the derivative of the poses (finite differences, 1 %).
    assert_allclose(np.gradient(poses, t, axis=0), rates, atol=0.01 * np.abs(rates).max())
    # Velocity and acceleration within the scaled envelope's; the limiting DOF at its maximum.
    vmax = scale * np.asarray(ENVELOPE.max_velocity)
    amax = scale * np.asarray(ENVELOPE.max_acceleration)
    acceleration = np.gradient(rates, t, axis=0)
    assert np.all(np.abs(rates).max(axis=0) <= vmax * (1 + 1e-9))
    assert np.all(np.abs(acceleration).max(axis=0) <= amax * 1.01)
    assert_allclose(np.max(np.abs(rates).max(axis=0) / vmax), 1.0, rtol=5e-3)  # sampled
    assert_allclose(np.max(np.abs(acceleration).max(axis=0) / amax), 1.0, rtol=0.02)


def test_member_peaks_at_rest_are_the_static_leg_forces():
    from cuebench.models.kinematics import static_leg_forces

    pose = np.array([0.01, 0.0, -0.02, 0.0, 0.02, 0.0])
    t = np.linspace(0.0, 0.5, 51)
    peaks = trajectory_member_peaks(GEOMETRY, t, np.tile(pose, (51, 1)))
    static = np.abs(static_leg_forces(GEOMETRY, pose[None])[0])
    # The rigid-body statics carry the payload only; the bench's legs weigh 20 kg each.
    actuator = np.array([peaks[f"leg{leg}_actuator"][0] for leg in range(6)])
    assert_allclose(actuator, static, rtol=0.15, atol=60.0)
    assert set(peaks) == {*member_names(), "_time"}


@pytest.fixture(scope="module")
def flights(wright_flyer_trajectories):
    return wright_flyer_trajectories


def _window(trajectory, start_s, length_s):
    from cuebench.washout.simulator_trajectory import SimulatorTrajectory

    keep = (trajectory.t_s >= start_s) & (trajectory.t_s <= start_s + length_s)
    return SimulatorTrajectory(trajectory.t_s[keep], trajectory.pose[keep],
                               trajectory.velocity[keep], trajectory.acceleration[keep])


@pytest.mark.long
def test_every_flight_peak_is_covered_by_the_sweep_at_the_matching_scale(flights):
    # Flights the base can follow on the bench: the whole low pass, and 12 s of
    # the pitch doublet (inside the stroke and the velocity envelope).
    followed = [flights["low_pass"], _window(flights["pitch_doublet_descent"], 6.0, 12.0)]
    # The matching scale: the largest of each flight's normalised radius and its velocity
    # and acceleration as fractions of the envelope's, so the sweep's envelope holds it.
    scale = max(max(ENVELOPE.normalized_radius(f.pose).max(),
                    np.max(np.abs(f.velocity).max(axis=0) / ENVELOPE.max_velocity),
                    np.max(np.abs(f.acceleration).max(axis=0) / ENVELOPE.max_acceleration))
                for f in followed)
    sweep = sweep_envelope(GEOMETRY, ENVELOPE, QUICK_SWEEP, scale=scale, workers=1)
    assert sweep.scale == scale
    for flight in followed:
        peaks = trajectory_member_peaks(GEOMETRY, flight.t_s, flight.pose, flight.velocity)
        for member in member_names():
            assert peaks[member][0] <= sweep.peak(member) * (1 + 1e-9) + 1e-6, member


@pytest.mark.long
def test_cli_sweeps_the_reachable_envelope_and_says_so(tmp_path, capsys):
    status = main(["loads", "--quick", "--json", "--workers", "1", "--rrd-dir", str(tmp_path)])
    out = json.loads(capsys.readouterr().out)
    k = workspace_objective(GEOMETRY, ENVELOPE).objective
    # The shipped design reaches k ≈ 0.11 of the envelope: the sweep is scaled and says so.
    assert_allclose(out["scale"], min(1.0, k), rtol=1e-12)
    assert out["full_envelope"] is False and out["clipped_rays"] == 0
    members = out["members"]
    assert [m["member"] for m in members] == list(member_names())
    assert len(members) == 6 * len(MEMBER_KINDS)
    for m in members:
        assert {"member", "peak_n", "design_load_n", "margin", "pose"} <= set(m)
        factor = 1.0 if m["member"].endswith("actuator") else 2.0
        assert_allclose(m["design_load_n"], factor * RATING_N)
        assert_allclose(m["margin"], 1.0 - m["peak_n"] / m["design_load_n"], rtol=1e-12)
    worst = min(members, key=lambda m: m["margin"])
    assert out["worst"] == worst["member"]
    # Every member within its design load on the shipped design (exit 0), the actuators
    # the most loaded (the payload hangs on them; the joints' design load is twice theirs).
    assert status == 0 and out["passed"] and worst["member"].endswith("actuator")
    assert 0.0 < worst["peak_n"] < RATING_N
    assert out["rrd_paths"] and all((tmp_path / p.split("/")[-1]).exists()
                                    for p in out["rrd_paths"])


@pytest.mark.parametrize("args, message", [
    (["--envelope", "nope.json"], "nope.json"),
    (["--geometry", "missing.json"], "missing.json"),
    (["--envelope", str(PAPER_ENVELOPE_PATH)], "max_velocity"),
])
def test_bad_input_is_one_line_and_exit_2(args, message, capsys):
    assert main(["loads", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err, err


def test_malformed_envelope_is_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_text('{"center": {"x": 0}}')
    assert main(["loads", "--envelope", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "bad.json" in err, err


def test_envelope_without_rates_is_refused():
    envelope = load_envelope(PAPER_ENVELOPE_PATH)
    with pytest.raises(SweepError, match="max_velocity"):
        sweep_envelope(GEOMETRY, envelope, QUICK_SWEEP)
