import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pilot.validation import (
    InputError,
    require_array,
    require_finite,
    require_positive,
    require_range,
)


def test_input_error_is_a_value_error():
    assert issubclass(InputError, ValueError)


@pytest.mark.parametrize("bad", [math.nan, math.inf, "1", None, True])
def test_require_finite_rejects(bad):
    with pytest.raises(InputError, match="omega_rad_s must be"):
        require_finite("omega_rad_s", bad)


def test_require_positive_names_value():
    with pytest.raises(InputError, match=r"zeta must be > 0 \(got -0.5\)"):
        require_positive("zeta", -0.5)


def test_require_range_states_interval():
    with pytest.raises(InputError, match=r"k must be in \(0, 1\] \(got 0\)"):
        require_range("k", 0.0, 0.0, 1.0, open_low=True)
    assert require_range("k", 1.0, 0.0, 1.0, open_low=True) == 1.0


def test_require_array_shape_and_finite():
    assert require_array("poses", np.zeros((4, 6)), (None, 6)).shape == (4, 6)
    with pytest.raises(InputError, match=r"poses must have shape \(N, 6\)"):
        require_array("poses", np.zeros((4, 5)), (None, 6))
    bad = np.zeros((3, 6))
    bad[2, 1] = np.nan
    with pytest.raises(InputError, match=r"index \(2, 1\)"):
        require_array("poses", bad, (None, 6))


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_require_positive_never_returns_nonpositive_or_nonfinite(value):
    try:
        out = require_positive("x", value)
    except InputError:
        return
    assert math.isfinite(out) and out > 0
