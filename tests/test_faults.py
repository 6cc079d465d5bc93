"""Tests of bench.faults: declarations, validation, files, and the injected commands."""

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bench.faults import (
    FAULT_TYPES,
    Fault,
    FaultError,
    faulted_velocity_commands,
    load_faults,
    parse_fault_types,
    parse_legs,
)
from pilot.parameter_files import ParameterFileError, save_parameters
from pilot.validation import InputError


@given(
    type_=st.sampled_from(FAULT_TYPES),
    leg=st.integers(0, 5),
    time_s=st.floats(0.0, 100.0),
    direction=st.sampled_from([-1, 1]),
)
def test_valid_faults_are_accepted(type_, leg, time_s, direction):
    fault = Fault(type_, leg, time_s, direction)
    assert fault.check_within(time_s + 1.0) is fault
    assert fault.name.startswith(f"{type_}-leg{leg}")


@given(leg=st.integers().filter(lambda n: not 0 <= n <= 5))
def test_leg_outside_0_5_is_rejected(leg):
    with pytest.raises(FaultError, match=r"leg must be in \[0, 5\]"):
        Fault("runaway", leg, 1.0)


@given(name=st.text().filter(lambda s: s not in FAULT_TYPES))
def test_unknown_type_is_rejected(name):
    with pytest.raises(FaultError, match="fault type must be one of runaway, valve-0"):
        Fault(name, 0, 1.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"time_s": -0.1}, "time_s must be >= 0"),
        ({"time_s": float("nan")}, "time_s must be finite"),
        ({"direction": 0}, "direction must be"),
        ({"direction": True}, "direction must be"),
        ({"leg": 1.0}, "leg must be an integer"),
        ({"creep_velocity_m_s": 0.2}, "creep_velocity_m_s must be in"),
        ({"residual_force_fraction": 1.0}, "residual_force_fraction must be in"),
    ],
)
def test_bad_fields_are_rejected(kwargs, match):
    fields = {"type": "valve-0", "leg": 2, "time_s": 1.0} | kwargs
    with pytest.raises(FaultError, match=match):
        Fault(**fields)


@given(duration=st.floats(0.0, 10.0), excess=st.floats(0.0, 5.0))
def test_fault_time_outside_the_run_is_rejected(duration, excess):
    with pytest.raises(FaultError, match=r"inside the run"):
        Fault("runaway", 0, duration + excess).check_within(duration)


def test_fault_error_is_an_input_error():
    assert issubclass(FaultError, InputError)


@pytest.mark.parametrize("suffix", [".json", ".toml"])
def test_fault_files_round_trip(tmp_path, suffix):
    from bench.faults import FaultList

    faults = (Fault("runaway", 3, 1.5, -1), Fault("loss-of-pressure", 0, 0.2))
    path = tmp_path / f"faults{suffix}"
    save_parameters(FaultList(faults), path)
    assert load_faults(path) == faults


def test_fault_file_with_bad_leg_names_the_file_and_key(tmp_path):
    path = tmp_path / "faults.json"
    path.write_text(json.dumps({"faults": [{"type": "runaway", "leg": 7, "time_s": 1.0}]}))
    with pytest.raises(ParameterFileError, match=r"faults.json: .*leg must be in \[0, 5\]"):
        load_faults(path)


def test_runaway_drives_at_the_rating_from_onset():
    fault = Fault("runaway", 4, 1.0, direction=-1)
    commands = np.linspace(-0.1, 0.1, 6)
    np.testing.assert_array_equal(faulted_velocity_commands(fault, 0.999, commands, 0.3), commands)
    out = faulted_velocity_commands(fault, 1.0, commands, 0.3)
    expected = commands.copy()
    expected[4] = -0.3
    np.testing.assert_array_equal(out, expected)
    assert commands[4] != -0.3  # the input is not modified


def test_valve_0_creeps_and_loss_of_pressure_leaves_the_command():
    commands = np.full(6, 0.05)
    out = faulted_velocity_commands(Fault("valve-0", 1, 0.0, 1, 0.002), 0.5, commands, 0.3)
    np.testing.assert_array_equal(out, [0.05, 0.002, 0.05, 0.05, 0.05, 0.05])
    out = faulted_velocity_commands(Fault("loss-of-pressure", 1, 0.0), 0.5, commands, 0.3)
    np.testing.assert_array_equal(out, commands)


def test_parse_lists():
    assert parse_fault_types("runaway, valve-0") == ("runaway", "valve-0")
    assert parse_legs("0,3,3,5") == (0, 3, 5)
    with pytest.raises(FaultError, match="unknown fault type 'stuck'"):
        parse_fault_types("runaway,stuck")
    with pytest.raises(FaultError, match=r"leg index must be in \[0, 5\] \(got 6\)"):
        parse_legs("1,6")
    with pytest.raises(FaultError, match="must be an integer"):
        parse_legs("a")
