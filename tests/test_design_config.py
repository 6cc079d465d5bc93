import copy
import dataclasses
import re
from pathlib import Path

import pytest
import tomli_w
from cuebench.bench.design.cli import main
from cuebench.bench.design.config import (
    DATA_DIR,
    DEFAULT_CONFIG_PATH,
    DesignConfigError,
    design_config_from_mapping,
    load_design_config,
    merge_config,
)
from cuebench.pilot.aircraft import load_aircraft
from cuebench.pilot.maneuvers import DEFAULT_MANEUVERS
from cuebench.pilot.parameter_files import parameters_to_mapping, read_mapping
from cuebench.washout.mpc_parameters import (
    MPC_HYBRID_PATH,
    MPC_PATH,
    load_mpc_parameters,
    save_mpc_parameters,
)
from cuebench.washout.washout_parameters import load_washout_parameters
from hypothesis import given
from hypothesis import strategies as st

DEFAULT = read_mapping(DEFAULT_CONFIG_PATH)
SECTIONS = ("washout", "flights", "hexapod", "bench", "faults", "feedback")


def test_default_is_the_wright_flyer_with_the_shipped_aircraft_and_cw2():
    config = load_design_config()
    assert config.aircraft == load_aircraft("wright_flyer")
    assert config.washout.initial == load_washout_parameters()
    assert config.flights.maneuver_file == ""  # the shipped Wright Flyer maneuvers
    assert config.hexapod.stroke_m == 0.2  # the paper keeps the 20 cm stroke


def test_shipped_configs_round_trip_through_a_single_inline_file(tmp_path):
    for path in sorted(DATA_DIR.glob("*_design.toml")):
        config = load_design_config(path)
        inline = tmp_path / path.name
        inline.write_text(tomli_w.dumps(parameters_to_mapping(config)))
        assert load_design_config(inline) == config


def _error(mapping):
    with pytest.raises(DesignConfigError) as info:
        design_config_from_mapping(mapping, source="design.toml")
    message = str(info.value)
    assert message.startswith("design.toml: ") and "\n" not in message
    return message


@given(
    section=st.sampled_from(("", *SECTIONS)),
    key=st.from_regex(r"[a-z][a-z_]{0,12}", fullmatch=True),
)
def test_unknown_key_is_named(section, key):
    mapping = copy.deepcopy(DEFAULT)
    table = mapping[section] if section else mapping
    if key in table:
        return
    table[key] = 1
    dotted = f"{section}.{key}" if section else key
    assert f"unknown key '{dotted}'" in _error(mapping)


@pytest.mark.parametrize(
    ("section", "key", "value", "expected"),
    [
        ("hexapod", "stroke_m", "twenty", "must be a number"),
        ("hexapod", "max_iterations", 2.5, "must be an integer"),
        ("washout", "tune", "yes", "must be true or false"),
        ("flights", "maneuvers", "all", "must be a list"),
        ("faults", "legs", [0, "1"], "must be an integer"),
        ("bench", "omct_frequencies_rad_s", 1.0, "must be a list"),
    ],
)
def test_wrong_type_is_named(section, key, value, expected):
    mapping = copy.deepcopy(DEFAULT)
    mapping[section][key] = value
    message = _error(mapping)
    assert f"'{section}.{key}" in message and expected in message


@pytest.mark.parametrize(
    ("path", "value"),
    [
        (("hexapod", "stroke_m"), -0.2),
        (("hexapod", "stroke_m"), 5.0),
        (("hexapod", "max_iterations"), 0),
        (("flights", "duration_s"), 0.0),
        (("washout", "simulation_delay_s"), 2.0),
        (("faults", "legs"), [0, 6]),
        (("faults", "types"), ["meltdown"]),
        (("faults", "workers"), -1),
        (("faults", "safety", "park_velocity_m_s"), -1.0),
        (("bench", "omct_frequencies_rad_s"), [2.0, 1.0]),
        (("feedback", "crossover_tolerance"), 0.0),
    ],
)
def test_value_out_of_range_is_named(path, value):
    mapping = copy.deepcopy(DEFAULT)
    table = mapping
    for key in path[:-1]:
        table = table[key]
    table[path[-1]] = value
    message = _error(mapping)
    assert re.search(re.escape(".".join(path[:-1])) + r"\.", message), message
    assert path[-1] in message


def test_a_double_on_one_leg_is_refused_when_the_config_is_read():
    mapping = copy.deepcopy(DEFAULT)
    mapping["faults"]["legs"] = [3]
    assert ("design.toml: faults.legs must name 2 to 6 distinct legs for the 'double' of "
            "types (got [3]; or drop 'double' from types)") == _error(mapping)
    mapping["faults"]["types"] = [kind for kind in mapping["faults"]["types"] if kind != "double"]
    config = design_config_from_mapping(mapping, source="design.toml")
    assert config.faults.legs == (3,) and "double" not in config.faults.types


def test_aircraft_reference_errors_are_named():
    mapping = copy.deepcopy(DEFAULT)
    mapping["aircraft"] = "concorde"
    assert ("'aircraft': unknown aircraft 'concorde' (shipped: wright_flyer; or the path of a "
            ".json/.toml file)") in _error(mapping)
    mapping["aircraft"] = "missing.toml"
    assert ("'aircraft' = 'missing.toml': no such file (tried "
            f"{Path('missing.toml').resolve()}, relative to the file)") in _error(mapping)
    mapping["aircraft"] = copy.deepcopy(read_mapping(load_aircraft.__globals__["DATA_DIR"]
                                                     / "wright_flyer.toml"))
    mapping["aircraft"]["pitch_numerator"] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    assert "aircraft.pitch_numerator: improper" in _error(mapping)


def test_cli_bad_config_is_one_line_exit_2(tmp_path, capsys):
    mapping = copy.deepcopy(DEFAULT)
    mapping["hexapod"]["strok_m"] = 0.3
    bad = tmp_path / "bad.toml"
    bad.write_text(tomli_w.dumps(mapping))
    assert main(["design", "--config", str(bad), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "unknown key 'hexapod.strok_m'" in err
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------------------
# Layered configurations: only the keys a file overrides, on top of a base


def _write(path, mapping):
    path.write_text(tomli_w.dumps(mapping))
    return path


_TABLES = st.recursive(
    st.integers(-3, 3) | st.text("ab", max_size=2),
    lambda inner: st.dictionaries(st.sampled_from("pqrs"), inner, max_size=3),
    max_leaves=8,
)
_CONFIGS = st.dictionaries(st.sampled_from("pqrs"), _TABLES, max_size=4)


def _leaves(mapping, prefix=()):
    """(path, value) of every value that is not a table."""
    for key, value in mapping.items():
        if isinstance(value, dict):
            yield from _leaves(value, (*prefix, key))
        else:
            yield (*prefix, key), value


def _untouched(path, top):
    """Whether ``top`` leaves the value at ``path`` alone (no key of it, or only tables above)."""
    node = top
    for i, key in enumerate(path):
        if not isinstance(node, dict) or key not in node:
            return isinstance(node, dict)
        node = node[key]
        if i == len(path) - 1 or not isinstance(node, dict):
            return False
    return False


def _at(mapping, path):
    for key in path:
        mapping = mapping[key]
    return mapping


@given(base=_CONFIGS, top=_CONFIGS)
def test_merge_keeps_every_override_and_everything_it_does_not_touch(base, top):
    merged = merge_config(base, top)
    assert merge_config(base, {}) == base and merge_config({}, top) == top
    for path, value in _leaves(top):  # every value the override sets
        assert _at(merged, path) == value
    for path, value in _leaves(base):  # every base value the override leaves alone
        if _untouched(path, top):
            assert _at(merged, path) == value
    # A reference replaces the base's table instead of merging into it.
    assert merge_config(base, top, frozenset(top)) == {**base, **top}


_OVERRIDES = {
    ("hexapod", "stroke_m"): st.floats(0.05, 2.0),
    ("hexapod", "seed"): st.integers(0, 2**32 - 1),
    ("flights", "seed"): st.integers(0, 1000),
    ("flights", "maneuvers"): st.lists(
        st.sampled_from(["straight_turbulence", "pitch_doublet_descent", "low_pass"]),
        max_size=2, unique=True),
    ("washout", "grid_points"): st.integers(2, 50),
    # Two legs at least: the default types include the double, a pair of legs.
    ("faults", "legs"): st.lists(st.integers(0, 5), min_size=2, max_size=6, unique=True),
    ("faults", "safety", "tracking_error_limit_m"): st.floats(0.001, 0.05),
    ("feedback", "max_iterations"): st.integers(1, 10),
}


@given(
    base=st.sampled_from([None, "wright_flyer"]),
    chosen=st.dictionaries(st.sampled_from(sorted(_OVERRIDES)), st.none(), max_size=4).flatmap(
        lambda keys: st.fixed_dictionaries({key: _OVERRIDES[key] for key in keys})),
)
def test_a_file_with_a_few_keys_is_the_base_with_those_keys_replaced(tmp_path_factory, base,
                                                                        chosen):
    mapping = {} if base is None else {"base": base}
    expected = parameters_to_mapping(load_design_config())
    for path, value in chosen.items():
        table, want = mapping, expected
        for key in path[:-1]:
            table, want = table.setdefault(key, {}), want[key]
        table[path[-1]] = want[path[-1]] = value
    config = load_design_config(_write(tmp_path_factory.mktemp("layer") / "d.toml", mapping))
    assert parameters_to_mapping(config) == expected


def test_a_named_base_and_a_one_key_override(tmp_path):
    config = load_design_config(_write(tmp_path / "c.toml",
                                       {"base": "c172p", "hexapod": {"stroke_m": 0.3}}))
    c172p = load_design_config(DATA_DIR / "c172p_design.toml")
    assert config.aircraft == c172p.aircraft and config.name == c172p.name
    assert config.hexapod.stroke_m == 0.3 and config.flights == c172p.flights
    # An aircraft reference replaces the base's aircraft, a table merges into it.
    other = load_design_config(_write(tmp_path / "o.toml",
                                      {"base": "c172p", "aircraft": "wright_flyer"}))
    assert other.aircraft == load_aircraft("wright_flyer")
    pilot = {"aircraft": {"pilot": {"delay_s": 0.1}}}
    delay = load_design_config(_write(tmp_path / "p.toml", pilot))
    assert delay.aircraft.pilot.delay_s == 0.1
    assert delay.aircraft.pitch_numerator == load_aircraft("wright_flyer").pitch_numerator


def test_relative_paths_resolve_against_the_file_that_names_them(tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    (shared / "m.toml").write_text((DEFAULT_MANEUVERS).read_text())
    _write(shared / "base.toml", {"flights": {"maneuver_file": "m.toml"}})
    top = tmp_path / "project" / "design.toml"
    top.parent.mkdir()
    config = load_design_config(_write(top, {"base": "../shared/base.toml",
                                             "flights": {"maneuvers": ["low_pass"]}}))
    assert config.flights.maneuver_file == str((shared / "m.toml").resolve())


@pytest.mark.parametrize(
    ("layer", "expected"),
    [
        ({"hexapod": {"strok_m": 0.3}}, "unknown key 'hexapod.strok_m'"),
        ({"hexapod": {"stroke_m": "long"}}, "'hexapod.stroke_m' must be a number"),
        ({"hexapod": {"stroke_m": 5.0}}, "hexapod.stroke_m"),
        ({"flights": {"maneuvers": ["loop_the_loop"]}},
         "'flights.maneuvers[0]' names no maneuver 'loop_the_loop'"),
        ({"flights": {"maneuver_file": "nowhere.toml"}},
         "'flights.maneuver_file' = 'nowhere.toml': no such file (tried "),
        ({"hexapod": {"baseline": "nowhere.json"}},
         "'hexapod.baseline' = 'nowhere.json': no such file (tried "),
        ({"base": "concorde"}, "'base' names no shipped design 'concorde' (shipped: c172p,"),
        ({"base": 3}, "'base' must name a shipped design"),
        ({"base": "nowhere.toml"}, "'base' file not found"),
        ({"base": "d.toml"}, "makes a loop"),
    ],
)
def test_each_bad_key_of_a_layer_is_one_line_naming_its_file(tmp_path, layer, expected):
    path = _write(tmp_path / "d.toml", layer)
    with pytest.raises(DesignConfigError) as info:
        load_design_config(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and "\n" not in message and expected in message


def test_an_error_in_a_base_names_the_base(tmp_path):
    base = _write(tmp_path / "base.toml", {"feedback": {"max_iterations": 0}})
    top = _write(tmp_path / "top.toml", {"base": "base.toml"})
    with pytest.raises(DesignConfigError, match=rf"^{re.escape(str(base))}: .*max_iterations"):
        load_design_config(top)


def test_cli_bad_maneuver_name_is_exit_2_before_any_work(tmp_path, capsys):
    path = _write(tmp_path / "d.toml", {"flights": {"maneuvers": ["loop_the_loop"]}})
    assert main(["design", "--config", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "'flights.maneuvers[0]'" in err
    assert not (tmp_path / "out").exists()


def test_cli_unknown_washout_algorithm_is_exit_2(tmp_path, capsys):
    path = _write(tmp_path / "d.toml", {"washout": {"algorithm": "nope"}})
    assert main(["design", "--config", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert "washout.algorithm must be one of 'classical', 'mpc' (got 'nope')" in err
    assert not (tmp_path / "out").exists()


def test_washout_mpc_by_shipped_name_and_by_relative_path(tmp_path):
    config = load_design_config(
        _write(tmp_path / "d.toml", {"washout": {"algorithm": "mpc", "mpc": "mpc"}}))
    assert config.washout.algorithm == "mpc"
    assert config.washout.mpc == load_mpc_parameters(MPC_PATH)
    (tmp_path / "sets").mkdir()
    own = dataclasses.replace(load_mpc_parameters(MPC_HYBRID_PATH), name="own", rate_weight=7.0)
    save_mpc_parameters(own, tmp_path / "sets" / "own.json")
    nested = tmp_path / "configs"
    nested.mkdir()
    path = _write(nested / "d.toml", {"washout": {"algorithm": "mpc", "mpc": "../sets/own.json"}})
    assert load_design_config(path).washout.mpc == own


def test_washout_mpc_defaults_to_the_shipped_hybrid_set():
    mpc = load_design_config().washout.mpc
    assert mpc == load_mpc_parameters(MPC_HYBRID_PATH) and mpc.rotation_feedforward


@pytest.mark.parametrize(("value", "expected"), [
    ("nope", "'washout.mpc': unknown MPC set 'nope' (shipped: mpc, mpc_hybrid;"),
    ("missing.json", "washout.mpc"),
])
def test_cli_bad_washout_mpc_is_exit_2_before_any_work(tmp_path, capsys, value, expected):
    path = _write(tmp_path / "d.toml", {"washout": {"algorithm": "mpc", "mpc": value}})
    assert main(["design", "--config", str(path), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and expected in err and str(path) in err
    assert not (tmp_path / "out").exists()


def test_washout_algorithm_classical_is_the_default():
    assert load_design_config().washout.algorithm == "classical"
