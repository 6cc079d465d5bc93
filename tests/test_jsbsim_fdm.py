"""The one JSBSim wrapper: quiet (nothing on the terminal), the only importer of jsbsim,
units defined once, and its set-up and read-out checked against JSBSim's own numbers."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest
from cuebench.pilot.jsbsim_fdm import (
    Condition,
    JsbsimFdm,
    JsbsimModelError,
    engine_types,
    jsbsim_log,
)
from cuebench.pilot.units import GRAVITY_M_S2, KG_M2_PER_SLUG_FT2, M_PER_FT, N_PER_LBF
from numpy.testing import assert_allclose

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("pilot", "washout", "models", "bench")


def _modules():
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            yield path, ast.parse(path.read_text("utf-8"))


def test_jsbsim_is_imported_by_its_wrapper_only():
    importers = set()
    for path, tree in _modules():
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
            if any(name == "jsbsim" or name.startswith("jsbsim.") for name in names):
                importers.add(path.relative_to(ROOT).as_posix())
    assert importers == {"pilot/jsbsim_fdm.py"}


@pytest.mark.parametrize("value", [0.3048, 9.80665, 4.4482216152605])
def test_unit_constants_are_defined_once(value):
    # Every number literal equal to a unit constant lives in pilot/units.py (docstrings
    # and comments are not code).
    found = {path.relative_to(ROOT).as_posix() for path, tree in _modules()
             for node in ast.walk(tree)
             if isinstance(node, ast.Constant) and isinstance(node.value, float)
             and math.isclose(node.value, value, rel_tol=1e-12)}
    assert found <= {"pilot/units.py"}


def test_unit_conversions_match_their_definitions():
    # NIST SP 811 (2008) appendix B: 1 ft = 0.3048 m, 1 lbf = 4.448 222 N,
    # 1 slug·ft² = 1.355 818 kg·m².
    assert M_PER_FT == 0.3048 and GRAVITY_M_S2 == 9.80665
    assert_allclose(N_PER_LBF, 4.448222, rtol=1e-6)
    assert_allclose(KG_M2_PER_SLUG_FT2, 1.355818, rtol=1e-6)


def test_jsbsim_console_goes_to_the_log_not_the_terminal(tmp_path, capfd, monkeypatch):
    # The Camel's systems warn while they load; the 737 opens input sockets (disabled);
    # the B-17 writes an output file (JSBoutB17.csv) as it loads.
    log = tmp_path / "jsbsim.log"
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    with jsbsim_log(log):
        for model in ("Camel", "737", "B17"):
            fdm = JsbsimFdm(model)
            fdm.initialise(Condition(300.0, 60.0, throttle_norm=0.5))
            for _ in range(10):
                fdm.step()
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    text = log.read_text("utf-8")
    assert "automixture.xml" in text  # the Camel's warning, in the log
    assert "socket" not in text.lower()
    assert list(work.iterdir()) == []  # no file of JSBSim's in the working folder


def test_read_state_is_si_and_level_at_the_initial_condition():
    fdm = JsbsimFdm("c172p")
    fdm.initialise(Condition(300.0, 55.0, alpha_rad=0.02, throttle_norm=0.6))
    state = fdm.read()
    assert_allclose([state.height_m, state.airspeed_m_s, state.alpha_rad],
                    [300.0, 55.0, 0.02], rtol=1e-6)
    assert_allclose(state.attitude_rad[1], 0.02, atol=1e-6)  # γ = 0: θ = α
    # At the initial condition the pilot feels about 1 g up (the untrimmed lift).
    assert -2.0 * GRAVITY_M_S2 < state.pilot_specific_force_m_s2[2] < -0.2 * GRAVITY_M_S2
    assert not state.ground_contact


def test_engine_types_and_a_frozen_airframe_that_keeps_its_state():
    assert engine_types("737") == ("turbine", "turbine")
    assert engine_types("DHC6") == ("turboprop", "turboprop")
    assert engine_types("SGS") == ()
    fdm = JsbsimFdm("DHC6")
    fdm.initialise(Condition(300.0, 53.0, alpha_rad=0.05, throttle_norm=1.0))
    start = fdm.read()
    with fdm.frozen():
        for _ in range(240):  # 2 s: the turboprops spool up, the airframe stays
            fdm.step()
    held = fdm.read()
    assert_allclose([held.height_m, held.airspeed_m_s], [start.height_m, start.airspeed_m_s],
                    rtol=1e-12)
    assert fdm.get("propulsion/engine/n1") > 80.0  # from idle (60 %) towards full power


def test_unknown_model_and_missing_properties():
    with pytest.raises(JsbsimModelError, match="unknown JSBSim model 'concorde2'"):
        JsbsimFdm("concorde2")
    fdm = JsbsimFdm("fokker100")  # its systems read FlightGear's pushback properties
    fdm.initialise(Condition(300.0, 100.0))
    assert "/sim/model/pushback/position-norm" in fdm.created_properties


def test_flightgear_copies_of_engine_outputs_follow_jsbsim():
    # The P-51D's Merlin boost regulator reads FlightGear's /engines/engine/mp-inhg; as a
    # constant 0 it opened the throttle to 81 inHg at a zero command. Mirrored, the
    # regulator closes the butterfly at idle: 11.5 inHg after 10 s (its target is
    # 10.95 inHg, Systems/propulsion.xml; closed, the regulator stops).
    fdm = JsbsimFdm("p51d")
    fdm.initialise(Condition(300.0, 70.0, alpha_rad=0.05, throttle_norm=0.0))
    for _ in range(1200):
        fdm.step()
    assert ("/engines/engine[0]/mp-inhg", "propulsion/engine[0]/map-inhg") in fdm._mirrors
    assert 10.95 <= fdm.get("propulsion/engine/map-inhg") <= 12.0
    assert fdm.get("/engines/engine/mp-inhg") == pytest.approx(
        fdm.get("propulsion/engine/map-inhg"), rel=1e-3)


def _turbulence(heading_rad: float):
    fdm = JsbsimFdm("c172p")
    fdm.atmosphere(seed=7, turbulence_w20_m_s=5.0)
    fdm.initialise(Condition(300.0, 55.0, alpha_rad=0.02, throttle_norm=0.6))
    fdm.turbulence_heading(heading_rad)
    out = []
    for _ in range(20):
        fdm.step()
        out.append([fdm.get(f"atmosphere/turb-{axis}-fps") for axis in ("north", "east", "down")])
    return np.array(out)


def test_turbulence_heading_turns_the_horizontal_gusts_only():
    # The same seed with the axes turned by 180 deg: the same gusts with north and east
    # negated (MIL-F-8785C's u, v turned by the wind direction), the vertical unchanged;
    # within 1e-4 relative over 20 steps, as the gusts' filters see the airspeed and
    # height, which the turned gusts change a little.
    north, south = _turbulence(0.0), _turbulence(math.pi)
    assert np.abs(north).max() > 0.01  # there is turbulence
    assert_allclose(south[:, :2], -north[:, :2], rtol=1e-4, atol=1e-6)
    assert_allclose(south[:, 2], north[:, 2], rtol=1e-4, atol=1e-6)


def test_surface_positions_are_read_where_the_fcs_writes_them():
    # The T-38's FCS writes only normalised surface positions (its angle properties stay
    # 0: "the pitch surface does not move"); every other surveyed aircraft writes angles.
    from cuebench.pilot.jsbsim_fdm import surface_properties

    assert surface_properties("T38") == {"pitch": "fcs/elevator-pos-norm",
                                         "roll": "fcs/left-aileron-pos-norm"}
    assert surface_properties("c172p") == {"pitch": "fcs/elevator-pos-rad",
                                           "roll": "fcs/left-aileron-pos-rad"}
    fdm = JsbsimFdm("T38")
    fdm.initialise(Condition(300.0, 150.0))
    fdm.command(1.0, 1.0)
    for _ in range(120):
        fdm.step()
    assert fdm.read().pitch_surface_rad > 0.5 and fdm.read().roll_surface_rad > 0.5
