import json
import math

import numpy as np
import pytest

from washout.envelope import EnvelopeError, MotionEnvelope, load_envelope
from washout.pose import POSE_DOFS

TABLE2 = "washout/data/paper_table2_envelope.json"


def test_paper_table2_round_trip(tmp_path):
    envelope = load_envelope(TABLE2)
    # Table 2 of the paper: X ±0.370 m, Z ±0.674 m, Θ ±8.46 deg.
    np.testing.assert_allclose(envelope.semi_axes_array[[0, 2]], [0.370, 0.674], rtol=1e-12)
    assert math.degrees(envelope.semi_axes[4]) == pytest.approx(8.46, abs=1e-9)
    envelope.save(tmp_path / "e.json")
    assert load_envelope(tmp_path / "e.json") == envelope


def test_normalized_radius_on_axis_is_one():
    envelope = MotionEnvelope(center=(0.1, 0, -0.2, 0, 0, 0), semi_axes=(1, 2, 3, 4, 5, 6))
    poses = envelope.center_array + np.diag(envelope.semi_axes_array)
    np.testing.assert_allclose(envelope.normalized_radius(poses), np.ones(6), rtol=1e-12)


def test_lateral_center_rejected():
    with pytest.raises(EnvelopeError, match="center.y must be 0"):
        MotionEnvelope(center=(0, 0.1, 0, 0, 0, 0), semi_axes=(1,) * 6)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("semi_axes"), "missing key 'semi_axes'"),
        (lambda d: d["center"].pop("psi"), "'center' must have exactly the keys"),
        (lambda d: d["semi_axes"].update(x=-1), "semi_axes.x must be > 0"),
        (lambda d: d["semi_axes"].update(z="big"), "'semi_axes.z' must be a number"),
        (lambda d: d.update(extra=1), "unknown key 'extra'"),
    ],
)
def test_bad_envelope_file_names_key(tmp_path, mutate, message):
    data = json.loads(open(TABLE2).read())
    mutate(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(EnvelopeError, match=message):
        load_envelope(path)
    assert len(POSE_DOFS) == 6
