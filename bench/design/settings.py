"""The settings of the integrated design (paper Fig. 1): one frozen dataclass per stage.

:class:`DesignConfig` nests one settings dataclass per stage, in the order of
Fig. 1; each checks its values when it is built, raising
:class:`DesignConfigError` that names the key (the reader,
:mod:`bench.design.config`, adds the file and the dotted section).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from cuebench.bench.faults import FAULT_TYPES
from cuebench.bench.safety import SafetyParameters
from cuebench.models.names import LEG_COUNT
from cuebench.models.optimisation import DEFAULT_MIN_NATURAL_FREQUENCY_HZ, DynamicConstraints
from cuebench.models.simulator_class import SimulatorClass, simulator_class
from cuebench.pilot.aircraft import Aircraft
from cuebench.pilot.validation import InputError, require_range
from cuebench.washout.mpc_parameters import (
    ALGORITHMS,
    MPC_HYBRID_PATH,
    MpcParameters,
    load_mpc_parameters,
)
from cuebench.washout.washout_parameters import WashoutParameters

__all__ = [
    "LOADS_SWEEPS",
    "TUNING_BUDGETS",
    "BenchSettings",
    "CodesignSettings",
    "DesignConfig",
    "DesignConfigError",
    "FaultSettings",
    "FeedbackSettings",
    "FlightSettings",
    "HexapodSettings",
    "WashoutSettings",
]

#: The envelope sweep's budgets (``bench.loads_sweep``).
LOADS_SWEEPS: tuple[str, ...] = ("full", "quick")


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
        Baseline geometry: ``"simulator"`` (the start base of the design's simulator
        class, :meth:`models.simulator_class.SimulatorClass.start_geometry`),
        ``"baseline"`` (shipped) or a JSON path relative to the config file.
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
    min_natural_frequency_hz : float
        Least lowest natural frequency of an optimised base over the envelope [Hz], in
        [0, 200]; default from the bench's required bandwidth
        (:data:`models.optimisation.DEFAULT_MIN_NATURAL_FREQUENCY_HZ`).
    max_condition : float
        Largest condition number of an optimised base over the envelope; 0: the base's
        own ``max_jacobian_condition``.
    """

    baseline: str = "baseline"
    stroke_m: float = 0.2
    stroke_auto: bool = False
    max_iterations: int = 25
    population: int = 8
    designs: int = 3
    seed: int = 0
    min_natural_frequency_hz: float = DEFAULT_MIN_NATURAL_FREQUENCY_HZ
    max_condition: float = 0.0

    @property
    def constraints(self) -> DynamicConstraints:
        """The geometry search's dynamic constraints."""
        return DynamicConstraints(self.min_natural_frequency_hz, self.max_condition or None)

    def __post_init__(self) -> None:
        require_range("stroke_m", self.stroke_m, 0.0, 2.0, open_low=True, error=DesignConfigError)
        require_range("min_natural_frequency_hz", self.min_natural_frequency_hz, 0.0, 200.0,
                      error=DesignConfigError)
        if self.max_condition != 0.0:
            require_range("max_condition", self.max_condition, 1.0, 1e6, open_low=True,
                          error=DesignConfigError)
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
    """Fig. 1's loop of washout and geometry (:func:`models.codesign.codesign.co_design`).

    Parameters
    ----------
    max_iterations : int
        At most this many washout-tune → envelope → geometry passes, 1–20.
    tolerance : float
        Relative cost gain that more room must bring, in (0, 1): while k > 1 + ``k_slack``
        the washout is re-tuned with the room it has; a re-tune that gains less ends the
        loop on the trade-off's smaller stroke (:mod:`models.codesign.codesign`).
    k_slack : float
        The loop ends when the final envelope fills the base: 1 ≤ k ≤ 1 + ``k_slack``,
        in [0, 1].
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
    workers : int
        Processes of the trade-off's strokes; 0: one per core.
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
    k_slack: float = 0.15
    workers: int = 0

    def __post_init__(self) -> None:
        _positive_int("codesign.max_iterations", self.max_iterations, 1, 20)
        require_range("codesign.tolerance", self.tolerance, 0.0, 1.0, open_low=True,
                      error=DesignConfigError)
        require_range("codesign.k_slack", self.k_slack, 0.0, 1.0, error=DesignConfigError)
        _positive_int("codesign.workers", self.workers, 0, 256)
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
        Legs to fault, each 0–5; at least two distinct legs when ``types`` has ``double``.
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
        if "double" in self.types and len(set(self.legs)) < 2:
            raise DesignConfigError(
                f"legs must name 2 to {LEG_COUNT} distinct legs for the 'double' of types "
                f"(got {list(self.legs)}; or drop 'double' from types)")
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
    simulator : SimulatorClass
        The class of simulator (cab, pilot's head, actuators, start base): in TOML a
        shipped class name (``"transport"``) or a path relative to the configuration.
        Naming one also sets, in that file's layer, ``hexapod.baseline = "simulator"``,
        ``hexapod.stroke_m`` (the class's actuator stroke) and ``codesign.strokes_m``
        (its trade-off strokes), unless the file sets them itself.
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
    simulator: SimulatorClass = field(default_factory=lambda: simulator_class("wright_flyer"))
