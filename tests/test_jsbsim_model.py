"""JSBSim trim with the throttle solved, linearisation, the path rule and the errors."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest
from cuebench.bench.design.cli import main
from cuebench.bench.design.config import load_design_config
from cuebench.pilot.aircraft import AircraftError, load_aircraft
from cuebench.pilot.flight_generation import _trim
from cuebench.pilot.jsbsim_aircraft import (
    _DESIGN_TEMPLATE,
    MODE_ABSOLUTE_TOLERANCE_RAD_S,
    MODE_RELATIVE_TOLERANCE,
)
from cuebench.pilot.jsbsim_fdm import JsbsimModelError
from cuebench.pilot.jsbsim_model import linearise, trim_level_flight, unpiloted_departure
from cuebench.pilot.maneuvers import FlightSetup, ManeuverSet, load_maneuvers
from cuebench.pilot.parameter_files import ParameterFileError, save_parameters
from numpy.testing import assert_allclose


@pytest.fixture(scope="module")
def c172p_trim():
    return trim_level_flight("c172p", 55.0, 300.0)


def test_trim_solves_the_throttle_and_holds_its_airspeed(c172p_trim):
    slower = trim_level_flight("c172p", 50.0, 300.0)
    assert_allclose(c172p_trim.airspeed_m_s, 55.0, rtol=1e-3)
    assert c172p_trim.throttle_norm > slower.throttle_norm + 0.02  # faster needs more power
    # 30 s unpiloted: the airspeed within 2 %, bank and pitch within 10 deg, no height lost
    assert unpiloted_departure(c172p_trim) is None


def test_flight_trim_at_the_solved_throttle_flies_the_trim_airspeed(c172p_trim):
    # The flight generation's own trim (fixed throttle, airspeed solved) must land on
    # JSBSim's trim speed: before the engine re-initialisation it gave 68 m/s at any throttle.
    setup = FlightSetup(
        jsbsim_model="c172p", linear_aircraft="unused", throttle_cmd_norm=c172p_trim.throttle_norm,
        trim_guess=(55.0, 0.0, c172p_trim.pitch_command_norm),
    )
    assert_allclose(_trim(setup, 300.0).airspeed_m_s, 55.0, rtol=0.01)
    slower = dataclasses.replace(setup, throttle_cmd_norm=c172p_trim.throttle_norm - 0.05)
    assert _trim(slower, 300.0).airspeed_m_s < 54.0


@pytest.mark.long
@pytest.mark.parametrize(("model", "airspeed_m_s"), [("c172p", 55.0), pytest.param(
    "pa28", 48.0, marks=pytest.mark.xfail(strict=True, reason=(
        "at the settled-engine trim (throttle 0.688; FGTrim's 0.897 had the engine unsettled) "
        "the reduced lateral model's spiral is -0.07937 rad/s against JSBSim's -0.08046: "
        "1.09e-3 rad/s (1.4 %) over the 1e-3 tolerance; the reduced model drops the "
        "rpm/longitudinal coupling")))])
def test_linear_modes_match_jsbsim_eigenvalues(model, airspeed_m_s):
    linear = linearise(trim_level_flight(model, airspeed_m_s, 300.0))
    assert (linear.pitch_nose_up_sign, linear.roll_right_sign) == (-1.0, 1.0)  # their FCS
    poles = np.concatenate([linear.pitch.poles(), linear.roll.poles()])
    assert len(poles) == 8
    for pole in poles:
        nearest = linear.eigenvalues[np.argmin(np.abs(linear.eigenvalues - pole))]
        assert abs(nearest - pole) <= max(MODE_RELATIVE_TOLERANCE * abs(nearest),
                                          MODE_ABSOLUTE_TOLERANCE_RAD_S), (pole, nearest)
    # Nose-up elevator gives a positive pitch attitude at high frequency.
    assert linear.pitch.num[0][0][0] > 0.0 and linear.roll.num[0][0][0] > 0.0


def test_aircraft_that_will_not_trim_is_one_line_exit_2(tmp_path, capsys):
    # 150 m/s is far beyond what the c172p's engine can hold level: the trim names the
    # state left (u̇) and its control at the limit (the throttle at 1).
    out = tmp_path / "out"
    argv = ["aircraft", "from-jsbsim", "c172p", "-o", str(out), "--airspeed", "150"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert "no steady flight at 150 m/s, 300 m: udot -" in err
    assert "with the throttle at its limit 1" in err
    assert not out.exists()


def test_unknown_jsbsim_model_is_one_line_exit_2(tmp_path, capsys):
    assert main(["aircraft", "from-jsbsim", "concorde2", "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "unknown JSBSim model 'concorde2'" in err
    with pytest.raises(JsbsimModelError, match="airspeed_m_s"):
        trim_level_flight("c172p", -3.0, 300.0)


def test_linear_aircraft_path_resolves_against_the_maneuver_file(tmp_path, monkeypatch):
    folder = tmp_path / "set"
    folder.mkdir()
    save_parameters(load_aircraft("wright_flyer"), folder / "plane.toml")
    shipped = load_maneuvers()
    relative = dataclasses.replace(shipped.setup, linear_aircraft="plane.toml")
    save_parameters(ManeuverSet(relative, shipped.maneuvers), folder / "m.toml")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    loaded = load_maneuvers(folder / "m.toml")
    assert loaded.setup.linear_aircraft == str((folder / "plane.toml").resolve())
    assert load_aircraft(loaded.setup.linear_aircraft).name == "wright_flyer"
    (folder / "plane.toml").unlink()
    with pytest.raises(ParameterFileError, match=r"tried .*set/plane.toml, relative to the file"):
        load_maneuvers(folder / "m.toml")


def test_unknown_aircraft_lists_only_aircraft_and_accepts_a_path():
    with pytest.raises(AircraftError) as err:
        load_aircraft("maneuvers")
    assert str(err.value) == ("unknown aircraft 'maneuvers' (shipped: wright_flyer; "
                              "or the path of a .json/.toml file)")


def test_shipped_c172p_flies_at_the_speed_it_was_linearised_at():
    # The shipped c172p was once linearised at 51 m/s but flown from 68 m/s.
    data = Path(__file__).parents[1] / "bench" / "data"
    config = load_design_config(data / "c172p_design.toml")
    maneuvers = load_maneuvers(config.flights.maneuver_file)
    assert maneuvers.setup.linear_aircraft == str((data / "c172p.toml").resolve())
    assert load_aircraft(maneuvers.setup.linear_aircraft) == config.aircraft
    linearised_at = maneuvers.setup.trim_guess[0]  # the trim airspeed of the aircraft file
    altitude = maneuvers.maneuvers[0].altitude_m
    assert_allclose(_trim(maneuvers.setup, altitude).airspeed_m_s, linearised_at, rtol=0.01)


def test_a_generated_design_runs_at_the_stroke_its_trade_off_chooses():
    data = Path(__file__).parents[1] / "bench" / "data"
    generated = tomllib.loads(_DESIGN_TEMPLATE.format(
        model="pa28", config="pa28_design.toml", simulator="general_aviation",
        category="general_aviation"))
    assert generated["codesign"] == {"choose_stroke": True}
    assert generated["simulator"] == "general_aviation"
    assert load_design_config(data / "c172p_design.toml").codesign.choose_stroke is True
    assert load_design_config(data / "wright_flyer_design.toml").codesign.choose_stroke is False


def test_held_linearisation_matches_fglinearization_and_linearises_a_glider():
    # c172p at 55 m/s: the central differences on the held airframe against JSBSim's own
    # FGLinearization. The lateral block and the inputs agree to 1e-3 of their size, the
    # short period to 0.1 %; the Vt row differs (FGLinearization keeps the rpm a state).
    from cuebench.pilot.jsbsim_linear import INPUTS, STATES, held_linear_system
    from cuebench.pilot.jsbsim_trim import fly_trim

    level = trim_level_flight("c172p", 55.0, 300.0)
    reference = fly_trim(level).linear_system()
    held = held_linear_system(fly_trim(level), level.condition)
    rows = [reference.states.index(name) for name in STATES]
    a = reference.a[np.ix_(rows, rows)]
    b = reference.b[np.ix_(rows, [reference.inputs.index(name) for name in INPUTS])]
    lateral = np.ix_(range(4, 8), range(4, 8))
    assert np.max(np.abs(held.a[lateral] - a[lateral])) <= 1e-3 * np.max(np.abs(a[lateral]))
    assert np.max(np.abs(held.b - b)) <= 1e-3 * np.max(np.abs(b))
    short_period = max(np.linalg.eigvals(a[:4, :4]), key=abs)
    assert np.min(np.abs(np.linalg.eigvals(held.a[:4, :4]) - short_period)) \
        <= 1e-3 * abs(short_period)
    # a glider (no engine: FGLinearization would crash the process) is linearised
    glider = linearise(trim_level_flight("SGS", 21.6, 300.0))
    assert glider.trim.gliding and len(glider.pitch.poles()) == 4


class _Hunting:
    """A held airframe whose u̇ rides a governor's limit cycle: 1e-2 m/s² mean, ± amplitude
    [m/s²] at 8 Hz (±2e-4: no 0.25 s window is steady to FGTrim's 3e-5 m/s²), and a drift."""

    dt_s = 1.0 / 120.0

    def __init__(self, amplitude: float, drift_m_s3: float = 0.0) -> None:
        self.amplitude, self.drift, self.t = amplitude, drift_m_s3, 0.0

    def frozen(self):
        import contextlib

        return contextlib.nullcontext()

    def accelerations(self):
        self.t += self.dt_s
        udot = 1e-2 + self.drift * self.t + self.amplitude * np.sin(2 * np.pi * 8.0 * self.t)
        return np.array([udot, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_a_hunting_governor_is_steady_in_the_mean_and_a_drift_is_not():
    from cuebench.pilot.jsbsim_trim import engines_settle

    settled = engines_settle(_Hunting(2e-4), limit_s=10.0)
    assert settled.steps == 1200  # judged by its mean only at the limit
    assert abs(settled.accelerations[0] - 1e-2) <= 3e-5  # the cycle's mean, within FGTrim's
    # a ripple beyond the accepted 1e-3 m/s² peak to peak is not steady flight
    assert engines_settle(_Hunting(6e-4), limit_s=10.0).steps is None
    # nor is a mean that drifts by 1e-3 m/s² per second
    assert engines_settle(_Hunting(2e-4, drift_m_s3=1e-3), limit_s=10.0).steps is None


def test_a_fixed_throttle_trim_that_fails_names_the_airspeed_at_its_limit():
    # Full throttle flies the c172p level below 90 m/s: searched within 90–95 m/s, the
    # trim stops at the bound and says so (this message once raised ValueError instead).
    from cuebench.pilot.jsbsim_fdm import Condition
    from cuebench.pilot.jsbsim_trim import TrimFailure, trim

    with pytest.raises(TrimFailure, match="with the airspeed at its limit 90"):
        trim("c172p", 300.0, throttle_norm=1.0, guess=Condition(300.0, 92.0, 0.0),
             airspeed_bounds_m_s=(90.0, 95.0))
