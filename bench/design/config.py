"""The configuration of the integrated design (paper Fig. 1): one TOML file holds everything.

Over 600 lines: one settings dataclass per stage, and the layered reader that checks them.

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.faults import FAULT_TYPES
from bench.safety import SafetyParameters
from models.geometry import load_geometry
from models.names import LEG_COUNT
from pilot.aircraft import Aircraft, resolve_aircraft_path
from pilot.maneuvers import load_maneuvers
from pilot.parameter_files import (
    ParameterFileError,
    parameters_from_mapping,
    read_mapping,
    resolve_relative,
)
from pilot.validation import InputError, require_range
from washout.mpc_parameters import (
    MPC_HYBRID_PATH,
    MpcParameters,
    load_mpc_parameters,
    resolve_mpc_path,
)
from washout.washout_parameters import WashoutParameters, resolve_washout_path

__all__ = [
    "ALGORITHMS",
    "DEFAULT_CONFIG_PATH",
    "LOADS_SWEEPS",
    "BenchSettings",
    "CodesignSettings",
    "DesignConfig",
    "DesignConfigError",
    "FaultSettings",
    "FeedbackSettings",
    "FlightSettings",
    "HexapodSettings",
    "WashoutSettings",
    "design_config_from_mapping",
    "load_design_config",
    "merge_config",
    "quick_config",
]

DATA_DIR = Path(__file__).parents[1] / "data"
#: The shipped Wright Flyer design (the default of ``cuebench design``).
DEFAULT_CONFIG_PATH = DATA_DIR / "wright_flyer_design.toml"


#: The envelope sweep's budgets (``bench.loads_sweep``).
LOADS_SWEEPS: tuple[str, ...] = ("full", "quick")
#: Cueing algorithms ``washout.algorithm`` may name (:mod:`washout.classical_washout`,
#: :mod:`washout.mpc_cueing`).
ALGORITHMS: tuple[str, ...] = ("classical", "mpc")


class DesignConfigError(InputError):
    """A design configuration key or value that is not allowed."""


def _positive_int(name: str, value: int, low: int = 1, high: int = 10**6) -> None:
    require_range(name, value, low, high, error=DesignConfigError)


@dataclass(frozen=True)
class WashoutSettings:
    """The washout stage (paper step 2, Figs 5, 6, 11).

    Parameters
    ----------
    initial : WashoutParameters
        The washout set the design starts from (CW2 for the Wright Flyer).
    tune : bool
        True: optimise the break frequencies in the pilot loop; False: keep ``initial``.
    simulation_delay_s : float
        Lumped simulation time delay of Fig. 5 [s], in [0, 0.5].
    grid_points : int
        Points per break frequency of the tuning's start grid
        (:func:`washout.washout_tuning.tune_washout`), 2–50.
    algorithm : str
        The cueing algorithm that drives the bench: ``"classical"`` (the co-designed
        washout) or ``"mpc"`` (:mod:`washout.mpc_cueing` with ``mpc`` on the co-designed
        base, compared with the co-designed washout). The co-design loop tunes the
        classical washout either way.
    mpc : MpcParameters
        The MPC set of ``algorithm = "mpc"``; in TOML a shipped name (``"mpc"``,
        ``"mpc_hybrid"``) or a path relative to the configuration. Default: the shipped
        hybrid set (``washout/data/mpc_hybrid.json``), which feeds the co-designed
        washout's rotational channel forward.
    """

    initial: WashoutParameters
    tune: bool = True
    simulation_delay_s: float = 0.07
    grid_points: int = 9
    algorithm: str = "classical"
    mpc: MpcParameters = field(default_factory=lambda: load_mpc_parameters(MPC_HYBRID_PATH))

    def __post_init__(self) -> None:
        _positive_int("grid_points", self.grid_points, 2, 50)
        if self.algorithm not in ALGORITHMS:
            raise DesignConfigError(
                f"washout.algorithm must be one of {', '.join(map(repr, ALGORITHMS))} "
                f"(got {self.algorithm!r})")
        require_range(
            "simulation_delay_s", self.simulation_delay_s, 0.0, 0.5, error=DesignConfigError
        )


@dataclass(frozen=True)
class FlightSettings:
    """The flight files (paper step 3): JSBSim flown by the adapted pilot model.

    Parameters
    ----------
    maneuver_file : str
        Maneuver set with its JSBSim setup (:func:`pilot.maneuvers.load_maneuvers`);
        empty: the shipped Wright Flyer set ``pilot/data/maneuvers.toml``; else a path
        relative to the config file. Its ``setup.linear_aircraft`` is not used: the pilot
        flies this configuration's aircraft with the weights adapted in stage 1.
    maneuvers : tuple of str
        Maneuvers to fly; empty means all of the file.
    seed : int
        Turbulence seed.
    duration_s : float
        Longest flight file [s]: longer maneuvers are cut to it, in (0, 3600].
    """

    maneuver_file: str = ""
    maneuvers: tuple[str, ...] = ()
    seed: int = 1
    duration_s: float = 3600.0

    def __post_init__(self) -> None:
        _positive_int("seed", self.seed, 0, 2**32 - 1)
        require_range(
            "duration_s", self.duration_s, 0.0, 3600.0, open_low=True, error=DesignConfigError
        )


@dataclass(frozen=True)
class HexapodSettings:
    """The hexapod optimisation (paper step 4, Figs 7, 8, 13).

    Parameters
    ----------
    baseline : str
        Baseline geometry: ``"baseline"`` (shipped) or a JSON path relative to the config file.
    stroke_m : float
        Actuator stroke kept fixed during the optimisation [m], in (0, 2].
    stroke_auto : bool
        True: also search the smallest stroke that contains the envelope (k = 1).
    max_iterations : int
        Iteration budget of the global optimiser.
    population : int
        Population size (per variable) of the global optimiser.
    designs : int
        Number of distinct best designs to report (the paper's local minima).
    seed : int
        Seed of the global optimiser.
    """

    baseline: str = "baseline"
    stroke_m: float = 0.2
    stroke_auto: bool = False
    max_iterations: int = 25
    population: int = 8
    designs: int = 3
    seed: int = 0

    def __post_init__(self) -> None:
        require_range("stroke_m", self.stroke_m, 0.0, 2.0, open_low=True, error=DesignConfigError)
        _positive_int("max_iterations", self.max_iterations)
        _positive_int("population", self.population, 2, 1000)
        _positive_int("designs", self.designs, 1, 20)
        _positive_int("seed", self.seed, 0, 2**32 - 1)


@dataclass(frozen=True)
class BenchSettings:
    """The MuJoCo verification runs and the whole-chain OMCT (paper: dynamics verification).

    Parameters
    ----------
    verify_duration_s : float
        Length of each verification run [s] (the flight files are cut to it).
    omct_frequencies_rad_s : tuple of float
        Frequencies of the whole-chain OMCT on the bench [rad/s], ascending.
    omct_amplitude_deg : float
        Attitude amplitude of the OMCT sines at the pilot's station [deg].
    scale_to_workspace : bool
        A diagnostic only, off by default. True: when the base cannot follow the
        trajectories, the verification runs and the fault campaign drive it with the
        trajectories scaled about the neutral pose after the washout
        (:func:`bench.safety.followable_scale`). Such a trajectory is not a
        washout's command (its tilt no longer matches its specific force), so the
        design's verdict fails whenever it is used. False: the washout's own
        trajectories at scale 1.0.
    loads_sweep : str
        Budget of the envelope sweep of the member loads (:mod:`bench.envelope_sweep`):
        ``"full"`` (its default settings) or ``"quick"`` (``QUICK_SWEEP``).
    """

    verify_duration_s: float = 30.0
    omct_frequencies_rad_s: tuple[float, ...] = (0.398, 1.0, 2.512, 3.981, 6.31, 10.0)
    omct_amplitude_deg: float = 1.0
    scale_to_workspace: bool = False
    loads_sweep: str = "full"

    def __post_init__(self) -> None:
        if self.loads_sweep not in LOADS_SWEEPS:
            raise DesignConfigError(f"loads_sweep must be one of {', '.join(LOADS_SWEEPS)} "
                                    f"(got {self.loads_sweep!r})")
        require_range(
            "verify_duration_s", self.verify_duration_s, 0.0, 3600.0, open_low=True,
            error=DesignConfigError,
        )
        if not self.omct_frequencies_rad_s:
            raise DesignConfigError("omct_frequencies_rad_s must not be empty")
        for i, omega in enumerate(self.omct_frequencies_rad_s):
            require_range(
                f"omct_frequencies_rad_s[{i}]", omega, 0.0, 100.0, open_low=True,
                error=DesignConfigError,
            )
        if list(self.omct_frequencies_rad_s) != sorted(set(self.omct_frequencies_rad_s)):
            raise DesignConfigError("omct_frequencies_rad_s must be ascending and distinct")
        require_range(
            "omct_amplitude_deg", self.omct_amplitude_deg, 0.0, 20.0, open_low=True,
            error=DesignConfigError,
        )


#: Tuning budgets a design may name (:data:`washout.workspace_tuning.BUDGETS`).
TUNING_BUDGETS = ("full", "design", "quick")


@dataclass(frozen=True)
class CodesignSettings:
    """Fig. 1's loop of washout and geometry (:func:`models.codesign.co_design`).

    Parameters
    ----------
    max_iterations : int
        At most this many washout-tune → envelope → geometry passes, 1–20.
    tolerance : float
        The loop stops when the cost changes by less than this fraction (and k ≥ 1).
    budget : str
        Budget of each workspace-aware tune: ``full``, ``design`` or ``quick``.
    optimiser_iterations, population : int
        Differential evolution of each geometry step (warm-started from the base).
    strokes_m : tuple of float
        Strokes of the trade-off [m], each in (0, 2].
    tradeoff_budget : str
        Budget of each trade-off tune.
    choose_stroke : bool
        True: the loop runs at the stroke the trade-off chooses (the smallest
        feasible stroke whose cost is within ``stroke_cost_tolerance`` of the best
        feasible one); False: at ``hexapod.stroke_m``.
    stroke_cost_tolerance : float
        Relative cost tolerance of that choice, in [0, 1].
    """

    max_iterations: int = 3
    tolerance: float = 0.01
    budget: str = "design"
    optimiser_iterations: int = 15
    population: int = 6
    strokes_m: tuple[float, ...] = (0.2, 0.3, 0.45, 0.6)
    tradeoff_budget: str = "quick"
    choose_stroke: bool = False
    stroke_cost_tolerance: float = 0.05

    def __post_init__(self) -> None:
        _positive_int("codesign.max_iterations", self.max_iterations, 1, 20)
        require_range("codesign.tolerance", self.tolerance, 0.0, 1.0, open_low=True,
                      error=DesignConfigError)
        for name in ("budget", "tradeoff_budget"):
            value = getattr(self, name)
            if value not in TUNING_BUDGETS:
                raise DesignConfigError(f"codesign.{name} must be one of "
                                        f"{', '.join(TUNING_BUDGETS)} (got {value!r})")
        _positive_int("codesign.optimiser_iterations", self.optimiser_iterations)
        _positive_int("codesign.population", self.population, 2, 1000)
        if not self.strokes_m:
            raise DesignConfigError("codesign.strokes_m must not be empty")
        for i, stroke in enumerate(self.strokes_m):
            require_range(f"codesign.strokes_m[{i}]", stroke, 0.0, 2.0, open_low=True,
                          error=DesignConfigError)
        require_range("codesign.stroke_cost_tolerance", self.stroke_cost_tolerance, 0.0, 1.0,
                      error=DesignConfigError)


@dataclass(frozen=True)
class FaultSettings:
    """The fault campaign (paper: failure modes such as runaway and valve-0).

    The campaign picks each leg's fault onsets on the simulator trajectories (where
    the leg moves fastest and where it is furthest out, :func:`bench.fault_phases.select_phases`).

    Parameters
    ----------
    types : tuple of str
        Fault types to inject (see :data:`bench.faults.FAULT_TYPES`).
    legs : tuple of int
        Legs to fault, each 0–5.
    unguarded : bool
        Also run every scenario without the safety system (to show it would fail).
    workers : int
        Local worker processes; 0: all cores.
    safety : SafetyParameters
        Safety-system thresholds (monitors, detection, park profile).
    """

    types: tuple[str, ...] = FAULT_TYPES
    legs: tuple[int, ...] = (0, 1, 2, 3, 4, 5)
    unguarded: bool = True
    workers: int = 0
    safety: SafetyParameters = field(default_factory=SafetyParameters)

    def __post_init__(self) -> None:
        if not self.types:
            raise DesignConfigError("types must not be empty")
        for i, kind in enumerate(self.types):
            if kind not in FAULT_TYPES:
                allowed = ", ".join(FAULT_TYPES)
                raise DesignConfigError(f"types[{i}] must be one of {allowed} (got {kind!r})")
        if not self.legs:
            raise DesignConfigError("legs must not be empty")
        for i, leg in enumerate(self.legs):
            _positive_int(f"legs[{i}]", leg, 0, LEG_COUNT - 1)
        _positive_int("workers", self.workers, 0, 256)


@dataclass(frozen=True)
class FeedbackSettings:
    """Fig. 1's feedback step: the measured motion system back in the pilot loop.

    The pilot's behaviour "holds" when, in every axis × task, the loop with the
    motion system measured on the bench stays stable, its phase margin is within
    ``phase_margin_tolerance_deg`` and its crossover within
    ``crossover_tolerance`` (relative) of the loop with a perfect motion system.

    Parameters
    ----------
    max_iterations : int
        Design iterations (re-tuning the washout with the measured motion system).
    phase_margin_tolerance_deg : float
        Allowed phase-margin change [deg].
    crossover_tolerance : float
        Allowed relative crossover change, in (0, 1].
    """

    max_iterations: int = 2
    phase_margin_tolerance_deg: float = 10.0
    crossover_tolerance: float = 0.15

    def __post_init__(self) -> None:
        _positive_int("max_iterations", self.max_iterations, 1, 10)
        require_range(
            "phase_margin_tolerance_deg", self.phase_margin_tolerance_deg, 0.0, 90.0,
            open_low=True, error=DesignConfigError,
        )
        require_range(
            "crossover_tolerance", self.crossover_tolerance, 0.0, 1.0, open_low=True,
            error=DesignConfigError,
        )


@dataclass(frozen=True)
class DesignConfig:
    """Everything the integrated design reads (paper Fig. 1).

    Parameters
    ----------
    name : str
        Name of the design (report title).
    aircraft : Aircraft
        Aircraft dynamics, pilot model, task weights Q, R and signals.
    washout : WashoutSettings
    flights : FlightSettings
    hexapod : HexapodSettings
    codesign : CodesignSettings
    bench : BenchSettings
    faults : FaultSettings
    feedback : FeedbackSettings
    """

    name: str
    aircraft: Aircraft
    washout: WashoutSettings
    flights: FlightSettings
    hexapod: HexapodSettings = HexapodSettings()
    codesign: CodesignSettings = CodesignSettings()
    bench: BenchSettings = BenchSettings()
    faults: FaultSettings = FaultSettings()
    feedback: FeedbackSettings = FeedbackSettings()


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
    hexapod = data.get("hexapod")
    if isinstance(hexapod, Mapping) and isinstance(hexapod.get("baseline"), str):
        if Path(hexapod["baseline"]).suffix in (".json", ".toml"):
            data["hexapod"] = {**hexapod, "baseline": _relative(
                hexapod["baseline"], base_dir, "hexapod.baseline", source)}
    return data, frozenset(replace)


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
    if config.hexapod.baseline != "baseline":
        if Path(config.hexapod.baseline).suffix not in (".json", ".toml"):
            raise DesignConfigError(
                f"{source}: 'hexapod.baseline' must be \"baseline\" or a .json/.toml path "
                f"(got {config.hexapod.baseline!r})"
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
    two optimiser generations, two co-design passes of quick tunes, a two-stroke
    trade-off, 3 s verification runs, a two-frequency bench OMCT, the quick envelope sweep,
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
                         optimiser_iterations=2, population=3, strokes_m=(0.2, 0.3),
                         tradeoff_budget="quick"),
        bench=replace(config.bench, verify_duration_s=3.0, omct_frequencies_rad_s=(1.0, 6.31),
                      loads_sweep="quick"),
        faults=replace(config.faults, types=("runaway",), legs=(1,), unguarded=False,
                       workers=1),
        feedback=replace(config.feedback, max_iterations=1),
    )
