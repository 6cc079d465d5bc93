"""The configuration of the integrated design (paper Fig. 1): one TOML file holds everything.

The settings dataclasses, one per stage, are in :mod:`bench.design.settings`; this
module reads and layers the files.

A design configuration is a nested frozen dataclass read with
:mod:`pilot.parameter_files`, so an unknown key, a missing key, a wrong type or a
value out of range gives one :class:`DesignConfigError` naming the file and the
dotted key (``hexapod.stroke_m``). Its sections, in the order of Fig. 1:

``aircraft``
    :class:`pilot.aircraft.Aircraft`: the linear attitude dynamics (Eq. 7), the
    pilot model and each axis × task's cost weights Q, R and multisine.
``washout``
    the initial washout set (:class:`washout.washout_parameters.WashoutParameters`)
    and whether to tune it in the pilot loop.
``flights``, ``hexapod``, ``codesign`` (Fig. 1's loop and the stroke trade-off), ``bench``,
``faults`` (with the safety thresholds,
:class:`bench.safety.SafetyParameters`), ``feedback``
    budgets and settings of the later stages.

The Wright Flyer configuration ships as ``bench/data/wright_flyer_design.toml``
and is the default of ``cuebench design``. A configuration file need only hold the
keys it overrides: :func:`load_design_config` lays it on top of its ``base`` (a
shipped design by name, ``base = "c172p"``, or a file path relative to it), or of
the Wright Flyer default, and checks every key as it is read, including the maneuver
names and the files the later stages would read (:func:`merge_config` merges).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from cuebench.bench.design.settings import DesignConfig, DesignConfigError
from cuebench.models.geometry import BASELINE_PATH, HexapodGeometry, load_geometry
from cuebench.models.optimisation import SearchBox, search_box_around
from cuebench.models.simulator_class import SimulatorClass, resolve_simulator_class_path
from cuebench.pilot.aircraft import resolve_aircraft_path
from cuebench.pilot.maneuvers import load_maneuvers
from cuebench.pilot.parameter_files import (
    ParameterFileError,
    parameters_from_mapping,
    read_mapping,
    resolve_relative,
)
from cuebench.pilot.validation import InputError
from cuebench.washout.mpc_parameters import (
    resolve_mpc_path,
)
from cuebench.washout.washout_parameters import resolve_washout_path

__all__ = [
    "DATA_DIR",
    "DEFAULT_CONFIG_PATH",
    "baseline_geometry",
    "design_config_from_mapping",
    "load_design_config",
    "merge_config",
    "quick_config",
    "search_box",
]

DATA_DIR = Path(__file__).parents[1] / "data"
#: The shipped Wright Flyer design (the default of ``cuebench design``).
DEFAULT_CONFIG_PATH = DATA_DIR / "wright_flyer_design.toml"


def _referenced_mapping(
    key: str, reference: str, resolve: Callable[[str | Path], Path], base_dir: Path,
    source: str,
) -> dict[str, Any]:
    """The mapping of a shipped data file (by name, ``resolve`` of its kind) or of a file
    path (relative to the config)."""
    if Path(reference).suffix in (".json", ".toml"):
        reference = _relative(reference, base_dir, key, source)
    try:
        return read_mapping(resolve(reference))
    except InputError as err:
        raise DesignConfigError(f"{source}: '{key}': {err}") from None


def _resolve_references(
    data: Mapping[str, Any], source: str, base_dir: Path
) -> tuple[dict[str, Any], frozenset[str]]:
    """One configuration layer with its references read and its paths made absolute.

    ``aircraft``, ``washout.initial`` and ``washout.mpc`` strings become the mappings of
    the files they name (and replace, rather than merge into, what a base gives:
    returned as the set of dotted keys to replace); ``flights.maneuver_file`` and a
    ``hexapod.baseline`` path resolve against ``base_dir``, the directory of the file
    that names them.
    """
    data = dict(data)
    replace = set()
    if isinstance(data.get("aircraft"), str):
        data["aircraft"] = _referenced_mapping(
            "aircraft", data["aircraft"], resolve_aircraft_path, base_dir, source
        )
        replace.add("aircraft")
    washout = data.get("washout")
    for key, resolve in (("initial", resolve_washout_path), ("mpc", resolve_mpc_path)):
        if isinstance(washout, Mapping) and isinstance(washout.get(key), str):
            washout = {**washout, key: _referenced_mapping(
                f"washout.{key}", washout[key], resolve, base_dir, source)}
            data["washout"] = washout
            replace.add(f"washout.{key}")
    flights = data.get("flights")
    if isinstance(flights, Mapping) and isinstance(flights.get("maneuver_file"), str):
        if flights["maneuver_file"]:
            data["flights"] = {**flights, "maneuver_file": _relative(
                flights["maneuver_file"], base_dir, "flights.maneuver_file", source)}
    if isinstance(data.get("simulator"), str):
        data.update(_simulator_layer(data, source, base_dir))
        replace.add("simulator")
    hexapod = data.get("hexapod")
    if isinstance(hexapod, Mapping) and isinstance(hexapod.get("baseline"), str):
        if Path(hexapod["baseline"]).suffix in (".json", ".toml"):
            data["hexapod"] = {**hexapod, "baseline": _relative(
                hexapod["baseline"], base_dir, "hexapod.baseline", source)}
    return data, frozenset(replace)


def _simulator_layer(data: Mapping[str, Any], source: str, base_dir: Path) -> dict[str, Any]:
    """``simulator``'s class mapping, and the hexapod and co-design keys it sets in the
    layer that names it (the file's own keys win)."""
    mapping = _referenced_mapping("simulator", data["simulator"], resolve_simulator_class_path,
                                  base_dir, source)
    try:
        simulator = parameters_from_mapping(SimulatorClass, mapping, source=source)
    except ParameterFileError as err:
        raise DesignConfigError(f"{source}: 'simulator': {err}") from None
    hexapod, codesign = data.get("hexapod", {}), data.get("codesign", {})
    if not isinstance(hexapod, Mapping) or not isinstance(codesign, Mapping):
        return {"simulator": mapping}  # the settings' own check names the bad table
    return {"simulator": mapping,
            "hexapod": {"baseline": "simulator", "stroke_m": simulator.actuator.stroke_m,
                        **hexapod},
            "codesign": {"strokes_m": list(simulator.tradeoff_strokes_m), **codesign}}


def baseline_geometry(config: DesignConfig) -> HexapodGeometry:
    """The design's baseline geometry (``hexapod.baseline``), the co-design's start, with
    the room its safety system needs at each end of the stroke
    (:attr:`bench.safety.SafetyParameters.stroke_reserve_m`) as its least reserve."""
    setting = config.hexapod.baseline
    if setting == "simulator":
        geometry = config.simulator.start_geometry()
    else:
        geometry = load_geometry(BASELINE_PATH if setting == "baseline" else setting)
    return geometry.replace(min_stroke_reserve_m=config.faults.safety.stroke_reserve_m)


def search_box(config: DesignConfig) -> SearchBox:
    """The geometry search's box, around the design's start layout (its simulator class's
    start base, or the baseline geometry it names): the same multiples of it for every
    class (:mod:`models.search_box`)."""
    return search_box_around(baseline_geometry(config))


def _relative(reference: str, base_dir: Path, key: str, source: str) -> str:
    """A path of the configuration resolved against its folder (or a named error)."""
    try:
        return resolve_relative(reference, base_dir, key, source)
    except ParameterFileError as err:
        raise DesignConfigError(str(err)) from None


def _check_references(config: DesignConfig, source: str) -> None:
    """Check now what the stages would read 30–40 s in: the maneuver file and its names,
    and the baseline geometry."""
    try:
        maneuvers = load_maneuvers(config.flights.maneuver_file or None)
    except InputError as err:
        raise DesignConfigError(f"{source}: 'flights.maneuver_file': {err}") from None
    names = [m.name for m in maneuvers.maneuvers]
    for i, name in enumerate(config.flights.maneuvers):
        if name not in names:
            raise DesignConfigError(
                f"{source}: 'flights.maneuvers[{i}]' names no maneuver {name!r} of the "
                f"maneuver file (maneuvers: {', '.join(names)})"
            )
    if config.hexapod.baseline not in ("baseline", "simulator"):
        if Path(config.hexapod.baseline).suffix not in (".json", ".toml"):
            raise DesignConfigError(
                f"{source}: 'hexapod.baseline' must be \"simulator\", \"baseline\" or a "
                f".json/.toml path (got {config.hexapod.baseline!r})"
            )
        try:
            load_geometry(config.hexapod.baseline)
        except InputError as err:
            raise DesignConfigError(f"{source}: 'hexapod.baseline': {err}") from None


def _build(data: Mapping[str, Any], source: str) -> DesignConfig:
    try:
        config = parameters_from_mapping(DesignConfig, data, source=source)
    except ParameterFileError as err:
        raise DesignConfigError(str(err)) from None
    _check_references(config, source)
    return config


def design_config_from_mapping(
    data: Mapping[str, Any], source: str = "<config>", base_dir: str | os.PathLike[str] = "."
) -> DesignConfig:
    """Build a :class:`DesignConfig` from a complete parsed TOML/JSON mapping, naming bad keys.

    ``aircraft``, ``washout.initial`` and ``washout.mpc`` may be tables, or strings
    naming a shipped file (``"wright_flyer"``, ``"cw2"``, ``"mpc_hybrid"``) or a path
    relative to ``base_dir``;
    ``flights.maneuver_file`` and a ``hexapod.baseline`` path are resolved against
    ``base_dir`` too. The maneuver file, its maneuver names and the baseline geometry
    are read and checked here, before any stage runs.
    """
    resolved, _ = _resolve_references(data, source, Path(base_dir))
    return _build(resolved, source)


def merge_config(
    base: Mapping[str, Any], override: Mapping[str, Any], replace: frozenset[str] = frozenset(),
    prefix: str = "",
) -> dict[str, Any]:
    """``override`` on top of ``base``: tables merge key by key, any other value replaces.

    ``replace`` holds dotted keys whose table replaces the base's whole (a reference to
    another file, such as ``aircraft = "c172p"``, is not merged with the base's aircraft).

    Examples
    --------
    >>> merge_config({"a": {"x": 1, "y": 2}, "b": [1]}, {"a": {"y": 3}, "b": [2]})
    {'a': {'x': 1, 'y': 3}, 'b': [2]}
    """
    merged = dict(base)
    for key, value in override.items():
        dotted = f"{prefix}{key}"
        if (isinstance(value, Mapping) and isinstance(merged.get(key), Mapping)
                and dotted not in replace):
            merged[key] = merge_config(merged[key], value, replace, f"{dotted}.")
        else:
            merged[key] = value
    return merged


def _base_path(reference: Any, path: Path, source: str) -> Path | None:
    """The file a configuration layer rests on: ``base`` (a shipped design name or a path
    relative to ``path``), else the Wright Flyer default (None for the default itself)."""
    shipped = sorted(p.name.removesuffix("_design.toml") for p in DATA_DIR.glob("*_design.toml"))
    if reference is None:
        return None if path.resolve() == DEFAULT_CONFIG_PATH.resolve() else DEFAULT_CONFIG_PATH
    if not isinstance(reference, str) or not reference:
        raise DesignConfigError(
            f"{source}: 'base' must name a shipped design ({', '.join(shipped)}) or a "
            f".toml/.json file (got {reference!r})"
        )
    if Path(reference).suffix in (".toml", ".json"):
        base = path.parent / reference
        if not base.is_file():
            raise DesignConfigError(f"{source}: 'base' file not found: {base}")
        return base
    base = DATA_DIR / f"{reference}_design.toml"
    if not base.is_file():
        raise DesignConfigError(
            f"{source}: 'base' names no shipped design {reference!r} (shipped: "
            f"{', '.join(shipped)})"
        )
    return base


def load_design_config(path: str | os.PathLike[str] | None = None) -> DesignConfig:
    """Load a design configuration (TOML or JSON); None gives the Wright Flyer default.

    A configuration holds only the keys it overrides, on top of its ``base``: a
    shipped design by name (``base = "c172p"`` is ``bench/data/c172p_design.toml``), a
    path relative to the file, or, without ``base``, the embedded Wright Flyer default
    (``bench/data/wright_flyer_design.toml``). Bases may rest on bases. Each layer is
    checked as it is laid on (unknown key, wrong type, value out of range, a reference
    or path that does not resolve), and an error names the file that brought it.
    Relative paths resolve against the file that names them.

    Examples
    --------
    >>> load_design_config().hexapod.stroke_m
    0.2
    """
    chain: list[tuple[Path, dict[str, Any]]] = []
    current: Path | None = DEFAULT_CONFIG_PATH if path is None else Path(path)
    while current is not None:
        if any(current.resolve() == seen.resolve() for seen, _ in chain):
            raise DesignConfigError(f"{chain[-1][0]}: 'base' {current} makes a loop")
        data = read_mapping(current)
        reference = data.pop("base", None)
        chain.append((current, data))
        current = _base_path(reference, current, str(current))
    merged: dict[str, Any] = {}
    for file, data in reversed(chain):
        layer, replace = _resolve_references(data, str(file), file.parent)
        merged = merge_config(merged, layer, replace)
        config = _build(merged, str(file))
    return config


def quick_config(config: DesignConfig, maneuvers: tuple[str, ...] | None = None) -> DesignConfig:
    """A smoke-test version of ``config``: the same chain with tiny budgets.

    A coarse washout-tuning grid, two 8 s flights (``maneuvers``, default the first
    two of the maneuver file),
    two optimiser generations, two co-design passes of quick tunes, a trade-off of the
    first two strokes, 3 s verification runs, a two-frequency bench OMCT, the quick envelope sweep,
    one runaway on one leg (guarded, serial) and one feedback iteration.
    """
    if maneuvers is None:
        names = [m.name for m in load_maneuvers(config.flights.maneuver_file or None).maneuvers]
        maneuvers = tuple(names[:2])
    replace = dataclasses.replace
    return replace(
        config,
        washout=replace(config.washout, grid_points=3),
        flights=replace(config.flights, maneuvers=tuple(maneuvers), duration_s=8.0),
        hexapod=replace(config.hexapod, max_iterations=2, population=3, designs=1),
        codesign=replace(config.codesign, max_iterations=2, budget="quick",
                         optimiser_iterations=2, population=3,
                         strokes_m=config.codesign.strokes_m[:2], tradeoff_budget="quick"),
        bench=replace(config.bench, verify_duration_s=3.0, omct_frequencies_rad_s=(1.0, 6.31),
                      loads_sweep="quick"),
        faults=replace(config.faults, types=("runaway",), legs=(1,), unguarded=False,
                       workers=1),
        feedback=replace(config.feedback, max_iterations=1),
    )
