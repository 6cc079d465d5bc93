"""Maneuvers scaled to an aircraft always pass their own validation and keep to its bounds.

Checks without JSBSim: a property over the whole range of trims and performances
(hypothesis), the survey's aircraft from their cached scaling inputs
(``tests/data/aircraft_survey.json``, written by ``scripts/aircraft_survey.py``), and the
files that ``from-jsbsim`` wrote for each of them (``tests/data/survey/<aircraft>/``),
read back through their own validators.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import control
import numpy as np
import pytest
from cuebench.bench.design.config import load_design_config
from cuebench.pilot.jsbsim_aircraft import fixed_wing_aircraft
from cuebench.pilot.jsbsim_model import LinearModel
from cuebench.pilot.jsbsim_trim import Trim
from cuebench.pilot.maneuver_scaling import LOAD_FACTOR_LIMITS, Performance, scaled_maneuvers
from cuebench.pilot.maneuvers import ManeuverSet, load_maneuvers, profile_rates
from cuebench.pilot.parameter_files import parameters_from_mapping, parameters_to_mapping
from hypothesis import given, settings
from hypothesis import strategies as st

SURVEY = Path(__file__).parent / "data" / "aircraft_survey.json"
SURVEY_FILES = Path(__file__).parent / "data" / "survey"
G = 9.80665


def _linear(trim: Trim, numerator, denominator, pitch_sign=-1.0) -> LinearModel:
    pitch = control.tf(numerator, denominator)
    return LinearModel(trim, pitch, control.tf([1.0], [1.0, 1.0]), pitch_sign, 1.0,
                       np.zeros(0), None, None)


def _check(maneuvers: ManeuverSet, trim: Trim, limits: Performance) -> None:
    """The set reads back through its own validator and keeps to the aircraft's bounds."""
    again = parameters_from_mapping(ManeuverSet, parameters_to_mapping(maneuvers),
                                    source="generated")
    assert again == maneuvers
    setup = maneuvers.setup
    low, high = setup.climb_rate_limits_m_s
    assert low <= limits.descent_rate_m_s and limits.climb_rate_m_s <= high
    n_max = limits.load_factor_limits[1]
    for maneuver in maneuvers.maneuvers:
        assert all(low <= rate <= high for rate in profile_rates(maneuver.altitude_profile_m))
        # no descent steeper than half the power-off descent rate
        assert all(rate >= 0.5 * limits.descent_rate_m_s - 1e-6
                   for rate in profile_rates(maneuver.altitude_profile_m))
        lowest = trim.altitude_m + min((p[1] for p in maneuver.altitude_profile_m), default=0.0)
        assert lowest > setup.min_height_m and lowest >= min(30.0, 0.5 * trim.altitude_m) - 0.1
        bank = max((abs(p[1]) for p in maneuver.roll_profile_deg), default=0.0)
        assert 1.0 / math.cos(math.radians(bank)) <= 1.0 + 0.1 * (n_max - 1.0) + 1e-6
        doublet = max((abs(p[1]) for p in maneuver.pitch_profile_deg), default=0.0)
        assert trim.airspeed_m_s * 1.5 * math.radians(doublet) / G <= 0.25 * (n_max - 1) + 1e-3


@settings(max_examples=60, deadline=None)
@given(
    airspeed=st.floats(10.0, 320.0), altitude=st.floats(20.0, 5000.0),
    gain=st.floats(0.01, 100.0), command=st.floats(-1.0, 1.0),
    descent=st.floats(-40.0, -0.05), climb=st.floats(0.05, 60.0),
    category=st.sampled_from(sorted(LOAD_FACTOR_LIMITS)),
    scale=st.sampled_from((1.0, 0.5, 0.25)),
)
def test_scaled_maneuvers_pass_their_own_validation(airspeed, altitude, gain, command, descent,
                                                     climb, category, scale):
    trim = Trim("c172p", airspeed, altitude, 0.6, 0.03, 0.03, command, 0.0)
    limits = Performance(descent, climb, LOAD_FACTOR_LIMITS[category])
    linear = _linear(trim, [gain * 2.0, gain], [1.0, 2.0, 4.0, 0.1])
    maneuvers = scaled_maneuvers(linear, {"pitch": 0.3, "roll": 0.25}, "x.toml", limits, scale)
    _check(maneuvers, trim, limits)


def _survey_rows() -> list[dict]:
    if not SURVEY.exists():
        return []
    return [row for row in json.loads(SURVEY.read_text("utf-8")) if "scaling_inputs" in row]


def _trim_and_limits(row: dict) -> tuple[Trim, Performance]:
    inputs = row["scaling_inputs"]
    trim = Trim(row["aircraft"], inputs["airspeed_m_s"], inputs["altitude_m"],
                inputs["throttle_norm"], inputs["alpha_rad"], inputs["alpha_rad"],
                inputs["pitch_command_norm"], 0.0)
    return trim, Performance(*inputs["climb_rate_limits_m_s"],
                             tuple(inputs["load_factor_limits"]))


@pytest.mark.parametrize("row", _survey_rows(), ids=lambda row: row["aircraft"])
def test_every_surveyed_aircraft_gets_a_valid_maneuver_set(row):
    inputs = row["scaling_inputs"]
    trim, limits = _trim_and_limits(row)
    linear = _linear(trim, inputs["pitch_numerator"], inputs["pitch_denominator"],
                     inputs["pitch_nose_up_sign"])
    for scale in (1.0, 0.5, 0.25):
        _check(scaled_maneuvers(linear, inputs["ranges"], "x.toml", limits, scale), trim, limits)


@pytest.mark.parametrize("row", _survey_rows(), ids=lambda row: row["aircraft"])
def test_every_surveyed_aircraft_s_files_pass_their_own_validation(row):
    # What from-jsbsim wrote: the design reads (aircraft, maneuvers checked against the
    # aircraft, simulator class), and its maneuvers keep to the aircraft's bounds.
    model = row["aircraft"]
    config = load_design_config(SURVEY_FILES / model / f"{model}_design.toml")
    assert config.simulator.name == row["simulator"]
    trim, limits = _trim_and_limits(row)
    _check(load_maneuvers(SURVEY_FILES / model / f"{model}_maneuvers.toml"), trim, limits)


def test_every_surveyed_aircraft_works_or_says_why():
    # Each row is an aircraft of JSBSim's fixed-wing library; one that works (exit 0) has
    # files that pass their own validation, stored for the test above; one that does not
    # names its reason in one line.
    rows = json.loads(SURVEY.read_text("utf-8"))
    assert rows and {row["aircraft"] for row in rows} <= set(fixed_wing_aircraft())
    for row in rows:
        if row["status"] == 0:
            assert row["validation"] == "passes", row["aircraft"]
            assert (SURVEY_FILES / row["aircraft"] / f"{row['aircraft']}_design.toml").exists()
        else:
            assert row["reason"] and "\n" not in row["reason"] and len(row["reason"]) < 400


@settings(max_examples=60, deadline=None)
@given(fastest=st.floats(0.1, 2000.0), slow=st.floats(0.01, 5.0))
def test_the_sample_rate_gives_the_fastest_pole_two_steps(fastest, slow):
    # 100 Hz, doubled until |λ| dt <= 0.5 for the fastest pole: never coarser, and never
    # finer than needed (half the rate would not do); the Camel's -67.8/s gets 200 Hz.
    from cuebench.pilot.maneuver_scaling import sample_rate_hz

    trim = Trim("c172p", 50.0, 300.0, 0.6, 0.03, 0.03, 0.0, 0.0)
    linear = _linear(trim, [1.0], np.poly([-fastest, -slow]))
    rate = sample_rate_hz(linear)
    assert fastest / rate <= 0.5 and rate >= 100.0
    assert rate == 100.0 or fastest / (0.5 * rate) > 0.5
    assert sample_rate_hz(_linear(trim, [1.0], np.poly([-67.8, -2.41]))) == 200.0
