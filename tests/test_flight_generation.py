import dataclasses
import math
import shutil
import types

import numpy as np
import pytest
from cuebench.pilot.flight_file import read_flight_file
from cuebench.pilot.flight_generation import _check_flight, fly_maneuver, generate_flights
from cuebench.pilot.jsbsim_fdm import FlightState
from cuebench.pilot.maneuvers import (
    FlightDeparture,
    FlightGenerationError,
    Maneuver,
    load_maneuvers,
)
from cuebench.pilot.parameter_files import ParameterFileError

G = 9.80665
SHIPPED = load_maneuvers()


@pytest.fixture(scope="session")
def flight_dir(tmp_path_factory):
    """The five shipped Wright Flyer flights, seed 0 (about 5 s of CPU)."""
    out = tmp_path_factory.mktemp("flights")
    return out, generate_flights(out, seed=0, progress=False)


@pytest.fixture(scope="module")
def short_level():
    base = SHIPPED.maneuvers[0]
    return dataclasses.replace(base, name="short", duration_s=4.0)


def test_five_shipped_flights_stay_airborne(flight_dir):
    _, paths = flight_dir
    assert [p.stem for p in paths] == [m.name for m in SHIPPED.maneuvers]
    assert len(paths) == 5
    for path, maneuver in zip(paths, SHIPPED.maneuvers, strict=True):
        record = read_flight_file(path)
        assert record.duration_s == pytest.approx(maneuver.duration_s, abs=1e-6)
        assert record.sample_rate_hz == pytest.approx(100.0, rel=1e-9)
        assert record.extra["h"].min() > SHIPPED.setup.min_height_m
        assert abs(record.attitude[0, 2]) < 0.05  # heading starts north, unwrapped about 0
        assert record.metadata["aircraft"] == "wrightFlyer1903"
        assert record.metadata["maneuver"] == maneuver.name and record.metadata["seed"] == 0


def test_level_flight_specific_force_is_one_g_up(flight_dir):
    # Straight and level: the mean specific force is gravity's reaction in body axes,
    # (g sin θ, 0, −g cos θ) at the mean pitch attitude (to 2 % of g), and the mean
    # pitch attitude equals the flight-path-free trim (|θ| < 3°).
    record = read_flight_file(flight_dir[1][0])
    mean = record.specific_force_body.mean(axis=0)
    theta = record.attitude[:, 1].mean()
    np.testing.assert_allclose(mean, [G * math.sin(theta), 0.0, -G * math.cos(theta)],
                               atol=0.02 * G)
    assert abs(math.degrees(record.attitude[:, 1].mean())) < 3.0


def test_recorded_attitude_integrates_from_recorded_rates(flight_dir):
    # Independent check of the file's consistency: integrate the Euler-angle
    # kinematics from p, q, r (trapezoid) and compare with φ, θ, ψ over 20 s.
    record = read_flight_file(flight_dir[1][2])  # bank_and_turn
    n = 2001
    p, q, r = record.angular_rate_body[:n].T
    phi, theta, _ = record.attitude[:n].T
    phi_dot = p + np.tan(theta) * (q * np.sin(phi) + r * np.cos(phi))
    theta_dot = q * np.cos(phi) - r * np.sin(phi)
    psi_dot = (q * np.sin(phi) + r * np.cos(phi)) / np.cos(theta)
    dt = np.diff(record.t_s[:n])
    for k, rate in enumerate((phi_dot, theta_dot, psi_dot)):
        integral = record.attitude[0, k] + np.concatenate(
            ([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * dt))
        )
        np.testing.assert_allclose(integral, record.attitude[:n, k], atol=math.radians(0.3))
    # the turn is flown: about 10° of left bank and heading turning left
    assert math.degrees(record.attitude[:n, 0].min()) < -8.0
    assert record.attitude[n - 1, 2] < math.radians(-20.0)


def test_same_seed_same_flight_other_seed_other_turbulence(short_level):
    a = fly_maneuver(short_level, SHIPPED.setup, seed=3)
    b = fly_maneuver(short_level, SHIPPED.setup, seed=3)
    c = fly_maneuver(short_level, SHIPPED.setup, seed=4)
    np.testing.assert_array_equal(a.specific_force_body, b.specific_force_body)
    assert np.abs(a.specific_force_body - c.specific_force_body).max() > 0.1


def test_control_mapping_matches_eq7_control_power(short_level):
    # k = b0(Eq. 7) / JSBSim's control power. Independent check: the control
    # power from JSBSim's own linearisation (FGLinearization input matrix) at
    # the same trim, times k, gives back Eq. 7's b0 (15.09, 2.87) within 15 %
    # (the linearisation reads 8–10 % more than the ±0.02 central differences).
    from cuebench.pilot.flight_generation import _trim
    from cuebench.pilot.jsbsim_trim import fly_trim

    record = fly_maneuver(short_level, SHIPPED.setup)
    trim = _trim(SHIPPED.setup, short_level.altitude_m)
    assert record.metadata["trim"]["airspeed_m_s"] == trim.airspeed_m_s
    system = fly_trim(trim, SHIPPED.setup.dt_s).linear_system()
    b = system.b
    states, inputs = list(system.states), list(system.inputs)
    pitch_power = -b[states.index("Q"), inputs.index("DeCmd")] / 0.35
    roll_power = b[states.index("P"), inputs.index("DaCmd")] / 0.148
    assert record.metadata["control_gain_pitch"] * pitch_power == pytest.approx(15.0941, rel=0.15)
    assert record.metadata["control_gain_roll"] * roll_power == pytest.approx(2.8655, rel=0.15)
    assert record.metadata["pilot_task"] == {"pitch": "disturbance", "roll": "disturbance"}


def test_calm_straight_flight_settles_without_a_limit_cycle(short_level):
    # The shipped pitch weights give a damped loop: in calm air the start-up
    # transient dies out (a marginal loop keeps oscillating at about 1.8 Hz).
    calm = dataclasses.replace(short_level, duration_s=12.0, turbulence_w20_m_s=0.0)
    record = fly_maneuver(calm, SHIPPED.setup)
    late = record.t_s > 8.0
    assert math.degrees(np.std(record.angular_rate_body[late, 1])) < 0.02
    assert math.degrees(np.ptp(record.extra["pitch_surface"][late])) < 0.1


def test_departure_is_an_error_and_writes_nothing(tmp_path):
    toml = tmp_path / "m.toml"
    toml.write_text(
        '[[maneuvers]]\nname = "dive"\ndescription = "into the ground"\ntask = "maneuver"\n'
        "duration_s = 20.0\naltitude_m = 4.0\naltitude_profile_m = [[1.0, 0.0], [4.0, -3.9]]\n"
    )
    out = tmp_path / "out"
    with pytest.raises(FlightDeparture, match="'dive' departed at t = .*ground contact"):
        generate_flights(out, maneuver_file=toml, progress=False)
    assert not out.exists() or list(out.iterdir()) == []


@pytest.mark.parametrize("field, value, message", [
    ("pilot_specific_force_m_s2", (111.8, 0.0, -9.8),
     r"f_x = 111.8 m/s², beyond the ±100 m/s² of a flight record"),
    ("rate_rad_s", (0.0, 0.0, -12.5), r"r = -12.5 rad/s, beyond the ±10 rad/s"),
])
def test_a_lost_aircraft_is_a_departure_not_a_unit_error(field, value, message):
    # A WWI biplane lost by the pilot model pulled 11 g along x at the pilot's station with
    # the CG's n_z in bounds: the record then blamed the units. Now the flight departs.
    setup = SHIPPED.setup
    level = FlightState(0.0, 100.0, 0.0, 20.0, 0.05, (0.0, 0.05, 0.0), (0.0, 0.0, 0.0),
                        (0.0, 0.0, 0.0), (0.0, 0.0, -G), 1.0, 0.0, 0.0, False)
    flight = types.SimpleNamespace(setup=setup, maneuver=SHIPPED.maneuvers[0],
                                   trim=types.SimpleNamespace(airspeed_m_s=20.0))
    _check_flight(flight, 3.0, level)  # in bounds
    with pytest.raises(FlightDeparture, match=f"departed at t = 3.*{message}"):
        _check_flight(flight, 3.0, dataclasses.replace(level, **{field: value}))


def test_steep_right_turn_departs(short_level):
    # JSBSim's lumped propeller couples right yaw into nose-down pitch (documented).
    turn = dataclasses.replace(
        short_level, name="right", duration_s=20.0, roll_profile_deg=((1.0, 0.0), (3.0, 20.0))
    )
    with pytest.raises(FlightDeparture, match="departed"):
        fly_maneuver(turn, SHIPPED.setup)


@pytest.mark.parametrize(
    ("text", "error", "message"),
    [
        ("[[maneuvers]]\nname = 'x'\n", ParameterFileError, "missing key 'maneuvers"),
        (
            "[[maneuvers]]\nname='x'\ndescription=''\ntask='maneuver'\nduration_s=5.0\n"
            "altitude_m=5.0\nroll_profile_deg=[[2.0, 1.0], [1.0, 2.0]]\n",
            ParameterFileError,
            "times must increase",
        ),
        (
            "[[maneuvers]]\nname='x'\ndescription=''\ntask='loop'\nduration_s=5.0\n"
            "altitude_m=5.0\n",
            ParameterFileError,
            "task must be 'maneuver' or 'disturbance'",
        ),
        ("[setup]\nsample_rate_hz = 5.0\n", ParameterFileError, "sample_rate_hz must be in"),
    ],
)
def test_bad_maneuver_file(tmp_path, text, error, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(error, match=message):
        load_maneuvers(path)


def test_unknown_maneuver_name():
    with pytest.raises(FlightGenerationError, match="unknown maneuver 'loop'"):
        SHIPPED.select(["loop"])


def test_maneuver_validation():
    with pytest.raises(FlightGenerationError, match="name must be an identifier"):
        Maneuver(name="a b", description="", task="maneuver", duration_s=5, altitude_m=5)


def test_a_departure_in_a_design_fails_the_design_not_the_input(quick_design, tmp_path, capsys):
    # A piloted departure is not bad input: `cuebench design` ends with exit status 1
    # and a verdict that names the maneuver and the time (not exit 2, not a unit error).
    # On a copy of the quick design: its pilot stage (the same aircraft) is cached.
    from cuebench.bench.design.cli import main

    (tmp_path / "m.toml").write_text(
        '[[maneuvers]]\nname = "dive"\ndescription = "into the ground"\ntask = "maneuver"\n'
        "duration_s = 20.0\naltitude_m = 4.0\naltitude_profile_m = [[1.0, 0.0], [4.0, -3.9]]\n")
    config = tmp_path / "d.toml"
    config.write_text('base = "wright_flyer"\n[washout]\ntune = false\n'
                      '[flights]\nmaneuver_file = "m.toml"\n')
    shutil.copytree(quick_design.out, tmp_path / "out")
    assert main(["design", "--config", str(config), "-o", str(tmp_path / "out"),
                 "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "stage flights: FlightDeparture: maneuver 'dive' departed at t = " in err
    assert "ground contact" in err and "m/s^2 are expected" not in err
