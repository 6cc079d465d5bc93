import json
import math

import numpy as np
import pytest
from cuebench.models.geometry import (
    BASELINE_PATH,
    GeometryError,
    HexapodGeometry,
    concentric_joints,
    load_geometry,
    save_geometry,
)
from cuebench.models.trajectory_feasibility import usable_base
from cuebench.pilot.parameter_files import ParameterFileError
from hypothesis import given
from hypothesis import strategies as st


@pytest.fixture(scope="module")
def baseline():
    return load_geometry(BASELINE_PATH)


def test_baseline_is_a_20cm_stroke_base_at_mid_stroke(baseline):
    assert baseline.stroke_m == pytest.approx(0.20, abs=1e-9)
    mid = 0.5 * (baseline.leg_min_length_m + baseline.leg_max_length_m)
    np.testing.assert_allclose(baseline.neutral_leg_lengths_m, mid, atol=1e-4)
    # Conventional layout: all lower joints on one circle, all upper joints on another.
    np.testing.assert_allclose(np.hypot(*baseline.base_joints[:, :2].T), 0.75, atol=1e-5)
    np.testing.assert_allclose(np.hypot(*baseline.platform_joints[:, :2].T), 0.50, atol=1e-5)


def test_round_trip_json(tmp_path, baseline):
    save_geometry(baseline, tmp_path / "g.json")
    assert load_geometry(tmp_path / "g.json") == baseline


def test_leg_pairing_each_base_joint_to_nearest_joint_of_neighbouring_pair(baseline):
    # Leg 5 − i mirrors leg i, and every upper joint is the nearest one of the
    # neighbouring (not the opposite) platform pair: azimuth gap < 60° + half a pair.
    assert list(baseline.mirror_legs()) == [5, 4, 3, 2, 1, 0]
    base_az = np.degrees(np.arctan2(baseline.base_joints[:, 1], baseline.base_joints[:, 0]))
    top_az = np.degrees(np.arctan2(baseline.platform_joints[:, 1], baseline.platform_joints[:, 0]))
    gap = np.abs((base_az - top_az + 180) % 360 - 180)
    assert np.all(gap < 60)
    # Legs of one base pair go to different platform pairs.
    for i in (0, 2, 4):
        assert abs(top_az[i] - top_az[i + 1]) > 60


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda g: {"base_joints_m": (g.base_joints_m[0],) * 2 + g.base_joints_m[2:]},
         r"base_joints_m\[0\] and base_joints_m\[1\] coincide"),
        (lambda g: {"neutral_height_m": 1.0}, "neutral pose unreachable: leg 0"),
        (lambda g: {"leg_min_length_m": 0.9, "leg_max_length_m": 0.9},
         r"leg_min_length_m \(0.9 m\) must be < leg_max_length_m"),
        (lambda g: {"platform_joints_m": ((0.5, 0.05, 0.0), *g.platform_joints_m[1:])},
         "not symmetric about the X–Z plane"),
        (lambda g: {"base_joint_limit_rad": 2.0}, r"base_joint_limit_rad must be in \(0, 1.5708\]"),
        (lambda g: {"payload_mass_kg": -1.0}, "payload_mass_kg must be > 0"),
    ],
)
def test_bad_geometry_names_the_field(baseline, change, message):
    with pytest.raises(GeometryError, match=message):
        baseline.replace(**change(baseline))


def test_asymmetric_layout_allowed_when_symmetry_not_asked(baseline):
    joints = ((0.5, 0.05, 0.0), *baseline.platform_joints_m[1:])
    geometry = baseline.replace(platform_joints_m=joints, symmetric_xz=False)
    assert geometry.mirror_legs() is None


def test_bad_file_names_file_and_field(tmp_path, baseline):
    save_geometry(baseline, tmp_path / "g.json")
    data = json.loads((tmp_path / "g.json").read_text())
    data["leg_max_length_m"] = 0.5
    (tmp_path / "bad.json").write_text(json.dumps(data))
    with pytest.raises(ParameterFileError, match=r"bad.json: leg_min_length_m .* must be <"):
        load_geometry(tmp_path / "bad.json")


@given(
    st.floats(0.4, 1.2), st.floats(0.3, 0.8), st.floats(0.4, 1.2), st.floats(0.3, 0.8),
    st.floats(0.1, 0.5), st.floats(0.1, 0.5), st.floats(-0.2, 0.2),
)
def test_concentric_layouts_are_symmetric_and_round_trip(rbf, rpf, rba, rpa, sb, sp, dz):
    base, platform = concentric_joints((rbf, rba), (rpf, rpa), (sb, sb * 1.5), (sp, sp), (dz, 0.0))
    neutral_height = 0.7
    legs = np.asarray(platform) + np.array([0, 0, -neutral_height]) - np.asarray(base)
    lengths = np.linalg.norm(legs, axis=1)
    geometry = HexapodGeometry(
        base, platform, neutral_height, lengths.min() - 0.1, lengths.max() + 0.1,
        math.radians(40), math.radians(40), 0.09, 400.0, (100.0, 100.0, 100.0),
        (0.0, 0.0, -0.3), (0.4, 0.0, -0.6), 4000.0, 0.5,
    )
    assert list(geometry.mirror_legs()) == [5, 4, 3, 2, 1, 0]
    np.testing.assert_allclose(np.hypot(*geometry.base_joints[[0, 1, 4, 5], :2].T), rbf)
    np.testing.assert_allclose(geometry.base_joints[[0, 1, 4, 5], 2], -dz)


@given(st.floats(0.02, 0.6))
def test_another_stroke_keeps_the_joints_and_the_neutral_poses_place_in_it(baseline, stroke):
    """with_stroke: the same joints and neutral height, the given stroke exactly (1e-12 m),
    and the mean neutral leg length at the same fraction of the stroke (1e-9)."""
    other = baseline.with_stroke(stroke)
    np.testing.assert_array_equal(other.base_joints_m, baseline.base_joints_m)
    np.testing.assert_array_equal(other.platform_joints_m, baseline.platform_joints_m)
    assert other.neutral_height_m == baseline.neutral_height_m
    assert other.stroke_m == pytest.approx(stroke, abs=1e-12)

    def place(geometry):
        return (np.mean(geometry.neutral_leg_lengths_m) - geometry.leg_min_length_m) \
            / geometry.stroke_m

    assert place(other) == pytest.approx(place(baseline), abs=1e-9)


def test_a_stroke_too_short_for_the_neutral_pose_is_refused(baseline):
    """The baseline's six neutral legs differ by 0.74 µm, so 10 nm of stroke cannot hold
    them all; and a stroke must be positive."""
    with pytest.raises(GeometryError, match="neutral pose unreachable: leg"):
        baseline.with_stroke(1e-8)
    with pytest.raises(GeometryError, match="stroke_m"):
        baseline.with_stroke(0.0)


def test_the_reserve_is_its_share_of_the_stroke_or_the_least_room_whichever_is_more(baseline):
    """10 % of 0.2 m is 20 mm, more than a 12 mm least reserve; of 0.1 m, 10 mm is less, so
    12 mm it is, and the usable legs lose 12 mm at each end (1e-12 m). A stroke that the
    least reserve would use up at both ends is refused, naming the field."""
    geometry = baseline.replace(min_stroke_reserve_m=0.012)
    assert geometry.stroke_reserve_m(0.1) == pytest.approx(0.02, abs=1e-12)
    short = geometry.with_stroke(0.1)
    assert short.stroke_reserve_m(0.1) == 0.012
    usable = usable_base(short, 0.1)
    assert usable.leg_min_length_m == pytest.approx(short.leg_min_length_m + 0.012, abs=1e-12)
    assert usable.leg_max_length_m == pytest.approx(short.leg_max_length_m - 0.012, abs=1e-12)
    assert usable.min_stroke_reserve_m == 0.0
    with pytest.raises(GeometryError, match=r"min_stroke_reserve_m .*0\.012"):
        geometry.with_stroke(0.02)
