"""The typed results of the integrated design: what each stage returns, and ``results.json``.

Every stage of :data:`bench.design.pipeline.STAGES` returns one frozen record of
this module (a :class:`pilot.records.Record`: ``to_json()``, ``from_json()``),
and :class:`DesignResults` is the tree of them: ``results.json`` is
``DesignResults.to_json()`` with :data:`SCHEMA_VERSION`, and the stage cache stores
each stage's record (:class:`bench.design.cache.StageCache`). The report
(:mod:`bench.design.report`) and the verdict (:mod:`bench.design.verdict`) read
their attributes: a field renamed here fails at once, where it is used.

Units are SI (degrees in ``*_deg`` fields); a value that could not be measured (a
non-finite number) is None. A key that the JSON lacks takes the field's default.

Adding to the results
---------------------
* a figure to an existing stage: a field of that stage's record here, set in the
  stage's compute function; the record's JSON and the cache follow by themselves;
* a section the report shows: a renderer in :mod:`bench.design.report` that reads
  ``results.<stage>.<field>``;
* a check: a function in :mod:`bench.design.verdict` that reads the same and
  returns :class:`Check` records (added to :func:`bench.design.verdict.design_checks`);
* a stage: its record here, a field of :class:`DesignResults` named as the stage
  (type ``Record | None``, default None), and its :class:`bench.design.stage.Stage`.

Bump :data:`SCHEMA_VERSION` when a field is renamed or removed, or changes meaning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from cuebench.bench.design.settings import DesignConfig
from cuebench.pilot.records import Record
from cuebench.pilot.validation import InputError
from cuebench.washout.washout_parameters import WashoutParameters

__all__ = [
    "SCHEMA_VERSION", "AlgorithmCueing", "BaseDynamicsFigures", "BaselineFitResult", "Check",
    "CodesignIteration",
    "CodesignResult", "CueingComparison", "DesignResults", "EnvelopeResult", "FaultRow",
    "FaultsResult", "FeedbackIteration", "FeedbackResult", "FeedbackRow", "Figure", "FitSet",
    "FlightRow", "FlightsResult", "HexapodResult", "Limiting", "LoadsResult", "MemberLoadRow",
    "MpcEnvelopeSummary", "MpcRound", "PaperDistance", "PaperValues", "PilotMetrics",
    "PilotResult", "Provenance", "Refinement", "ResponseDistance", "ResultsSchemaError",
    "SolveTimes", "StageRow", "StrokeChoice", "Table1Row", "TradeoffResult", "TradeoffRow",
    "TrajectoriesResult", "TrajectoryRow", "TuningRow", "Verdict", "VerificationCheck",
    "VerificationResult", "VerificationRun", "WashoutResult", "Weights",
    "WorkspaceTuningSummary",
]

#: Version of the ``results.json`` layout (:class:`DesignResults`).
SCHEMA_VERSION = 2


class ResultsSchemaError(InputError):
    """A ``results.json`` of another schema version than this cuebench writes."""


# --------------------------------------------------------------------------------------
# The run: stages, figures, provenance, verdict
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Figure(Record):
    """A plot the report shows: its group (``"pilot"``, ``"omct"``, …), title and image
    (relative to the stage's directory in a stage's output, to the output directory in
    :class:`DesignResults`), and a one-line caption."""

    group: str
    title: str
    path: str
    caption: str = ""


@dataclass(frozen=True)
class StageRow(Record):
    """How one stage ran: ``status`` is "computed", "cached", "not available" or "failed";
    ``seconds`` the wall time of its computation (of the original run when cached);
    ``input_error`` marks a failure on bad input (exit status 2)."""

    name: str
    status: str
    seconds: float | None = None
    detail: str = ""
    wall_seconds: float | None = None
    cpu_seconds: float | None = None
    input_error: bool = False


@dataclass(frozen=True)
class Provenance(Record):
    """When and by what the results were computed (:func:`bench.design.provenance.provenance`)."""

    date: str
    cuebench_version: str
    git_commit: str | None
    config_digest: str


@dataclass(frozen=True)
class Check(Record):
    """One check of the design (:mod:`bench.design.verdict`).

    Parameters
    ----------
    name : str
        Dotted name, e.g. ``verification.straight_turbulence.specific_force_correlation``.
    stage : str
        The stage whose result it checks (``pilot`` … ``feedback``).
    value
        The measured value (number, pair, text or None when it could not be measured).
    relation : str
        How ``value`` is compared with ``limit``: ``≥``, ``≤``, ``=``, ``within``, ``none``.
    limit
        The limit (number, [low, high] pair or text).
    unit : str
        Unit of value and limit (SI; ``1`` for a ratio).
    passed : bool
    """

    name: str
    stage: str
    value: Any
    relation: str
    limit: Any
    unit: str
    passed: bool


@dataclass(frozen=True)
class Verdict(Record):
    """``passed`` when every check passed; ``failed`` names the others, in stage order."""

    passed: bool
    failed: tuple[str, ...]
    checks: tuple[Check, ...]


# --------------------------------------------------------------------------------------
# pilot, washout, flights
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Weights(Record):
    """The pilot model's weights (:class:`pilot.pilot_model.PilotWeights`)."""

    W_C_att: float
    W_C_rate: float
    W_SCC: float


@dataclass(frozen=True)
class PaperValues(Record):
    """A published row of Table 1 (:class:`pilot.paper_table.PaperRow`)."""

    crossover_rad_s: float | None
    phase_margin_deg: float | None
    std_error_deg: float | None
    weights: Weights


@dataclass(frozen=True)
class PaperDistance(Record):
    """A computed row against the published one: relative ω_c, σ_e and weights errors,
    φ_m difference [deg]."""

    crossover_rel: float | None
    phase_margin_deg: float | None
    std_error_rel: float | None
    weights_rel: float | None


@dataclass(frozen=True)
class ResponseDistance(Record):
    """The rms log distance of two pilot responses
    (:func:`washout.washout_tuning.pilot_distance`)."""

    distance: float
    magnitude_db_rms: float
    phase_deg_rms: float


@dataclass(frozen=True)
class Table1Row(Record):
    """One row of Table 1: a pilot adapted for an axis, task and condition (``feedback``:
    "visual", "visual-motion", or a simulator washout, "cw2", "optimal")."""

    axis: str
    task: str
    feedback: str
    crossover_rad_s: float | None
    phase_margin_deg: float | None
    std_error_deg: float | None
    std_control: float | None
    cost: float | None
    closed_loop_stable: bool
    sensitivity_peak: float | None
    weights: Weights
    paper: PaperValues | None = None
    distance: PaperDistance | None = None
    pilot_distance: ResponseDistance | None = None
    strategy_distance: ResponseDistance | None = None
    std_error_gap_deg: float | None = None


@dataclass(frozen=True)
class PilotResult(Record):
    """Stage ``pilot``: the real-flight rows of Table 1."""

    table1: tuple[Table1Row, ...]


@dataclass(frozen=True)
class TuningRow(Record):
    """One axis × task of the washout's pilot-in-the-loop tuning
    (:meth:`washout.washout_tuning.WashoutTuning.to_dict`)."""

    axis: str
    task: str
    values: dict[str, float]
    cost: float | None
    cost_start: float | None
    cost_real_flight: float | None
    cost_ratio_to_real_flight: float | None
    evaluations: int
    stable: bool
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True)
class WashoutResult(Record):
    """Stage ``washout``: the washout set of each task; when tuned, the simulator rows of
    Table 1, the tuning of each cell, the cost map of Fig. 11 (:func:`washout.washout_tuning.
    cost_map`); the OMCT of the maneuver set alone (:func:`washout.omct.run_omct`)."""

    sets: dict[str, WashoutParameters]
    omct_filter: Any
    table1: tuple[Table1Row, ...] = ()
    tuning: tuple[TuningRow, ...] = ()
    cost_map: Any = None


@dataclass(frozen=True)
class FlightRow(Record):
    """One flight file of stage ``flights`` (``file`` relative to the stage's directory)."""

    maneuver: str
    file: str
    duration_s: float


@dataclass(frozen=True)
class FlightsResult(Record):
    """Stage ``flights``: the flight files flown with the adapted pilot."""

    flights: tuple[FlightRow, ...]


# --------------------------------------------------------------------------------------
# tradeoff, codesign, baseline_fit
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PilotMetrics(Record):
    """σ_e, ω_c, φ_m and the U/E distance to real flight of one "axis task" cell."""

    std_error_deg: float | None
    crossover_rad_s: float | None
    phase_margin_deg: float | None
    pilot_distance: float | None


@dataclass(frozen=True)
class TradeoffRow(Record):
    """The co-designed washout and base at one stroke
    (:func:`models.codesign.stroke_tradeoff.stroke_tradeoff`): the washout's cost, J̄ and
    perception error, the optimised base's k, lowest natural frequency over the envelope
    and the trajectories' peak actuator force and power on it; ``carried``: each smaller
    stroke's washout's cost on this stroke's base (None: infeasible there); the files of
    the washout and the optimised base in the stage's folder."""

    stroke_m: float
    cost: float
    perception_error: float
    feasible: bool
    cost_j: float | None
    margin: float
    cells: dict[str, float | None]
    pilot: dict[str, PilotMetrics]
    k: float | None = None
    natural_frequency_hz: float | None = None
    peak_force_n: float | None = None
    peak_power_w: float | None = None
    binding: str | None = None
    carried: dict[str, float | None] = field(default_factory=dict)
    washout_file: str = ""
    geometry_file: str = ""


@dataclass(frozen=True)
class StrokeChoice(Record):
    """The smallest feasible stroke within ``tolerance`` of the best cost, and whether the
    design used it (``codesign.choose_stroke``)."""

    chosen_stroke_m: float | None
    used: bool
    tolerance: float


@dataclass(frozen=True)
class TradeoffResult(Record):
    """Stage ``tradeoff``: one row per stroke, and the stroke chosen."""

    rows: tuple[TradeoffRow, ...]
    choice: StrokeChoice


@dataclass(frozen=True)
class CodesignIteration(Record):
    """One pass of Fig. 1's loop (:meth:`models.codesign.codesign.CoDesignIteration.to_dict`)."""

    cost: float
    cost_j: float | None
    perception_error: float | None
    cells: dict[str, float | None]
    margin_tuned_base: float
    feasible_tuned_base: bool
    k_before: float
    k: float
    margin_optimised_base: float
    evaluations: int
    rejected_geometries: int
    cpu_s: float
    room: float = 1.0
    natural_frequency_hz: float | None = None
    natural_frequency_neutral_hz: float | None = None
    max_condition: float | None = None
    constraint_margins: dict[str, float] = field(default_factory=dict)
    binding: str | None = None
    peak_force_n: float | None = None
    peak_power_w: float | None = None
    stroke_m: float | None = None
    fitted_stroke: bool = False
    k_usable: float | None = None


@dataclass(frozen=True)
class WorkspaceTuningSummary(Record):
    """A six-channel tuning on a base (:meth:`washout.workspace_tuning.WorkspaceTuning.to_dict`)."""

    params: str
    values: dict[str, float]
    cost: float | None
    cost_j: float | None
    perception_error: float | None
    perception_ratio: float | None
    cells: dict[str, float | None]
    cells_real_flight: dict[str, float | None]
    margin: float
    feasible: bool
    limits: dict[str, str]
    start: dict[str, float]
    evaluations: int
    time_s: float
    cpu_s: float
    budget: str
    perception_weight: float


@dataclass(frozen=True)
class CodesignResult(Record):
    """Stage ``codesign``: Fig. 1's loop (:meth:`models.codesign.codesign.CoDesign.to_dict`) and the
    final washout set; ``ended`` says what ended it (:data:`models.codesign.codesign.ENDINGS`),
    ``first_pass_reused`` whether its first pass was the trade-off's; ``layout_stroke_m`` the
    stroke its washout was tuned on (``stroke_m`` is shorter when the stroke was fitted)."""

    iterations: tuple[CodesignIteration, ...]
    converged: bool
    k: float
    final_margin: float
    stroke_m: float
    washout: str
    final_tuning: WorkspaceTuningSummary
    washout_parameters: WashoutParameters
    ended: str = ""
    k_slack: float = 0.15
    first_pass_reused: bool = False
    layout_stroke_m: float | None = None
    k_usable: float | None = None


@dataclass(frozen=True)
class FitSet(Record):
    """One washout set of the fair baseline on the final base: cost, J̄, perception error,
    feasibility margin, J per cell (None: unstable loop) and the pilot metrics per cell."""

    cost: float
    cost_j: float | None
    perception_error: float
    margin: float
    cells: dict[str, float | None]
    pilot: dict[str, PilotMetrics]


@dataclass(frozen=True)
class BaselineFitResult(Record):
    """Stage ``baseline_fit``: CW2 fitted to the final base against the co-designed set.

    ``flat_j_cells`` are cells whose real-flight pilot does not use the motion channel
    (W_SCC = 0), where J does not depend on the washout and the two sets' J are equal.
    """

    tuned: FitSet
    cw2_fitted: FitSet
    fit_factor: float
    fit_feasible: bool
    lower_j_cells: tuple[str, ...]
    flat_j_cells: tuple[str, ...]
    cells_total: int
    lower_perception: bool


# --------------------------------------------------------------------------------------
# trajectories, envelope, hexapod
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrajectoryRow(Record):
    """One simulator trajectory (CSV relative to the stage's directory; peak |pose| by DOF, SI)."""

    maneuver: str
    file: str
    samples: int
    peak_pose: tuple[float, ...]


@dataclass(frozen=True)
class SolveTimes(Record):
    """Solve times of the MPC [ms] (None without a solve)."""

    median: float | None
    p99: float | None
    max: float | None


@dataclass(frozen=True)
class AlgorithmCueing(Record):
    """One algorithm's cues on the base (:func:`models.codesign.cueing_comparison.cueing_metrics`):
    perception error per axis (in units of each axis's threshold) and in total, perceived-cue
    correlation per axis, false cues [s], peak leg stroke fraction, feasibility
    (:meth:`models.trajectory_feasibility.Feasibility.to_dict`), solver fallbacks; with
    the MPC, its solves; with ``omct``, the OMCT in the crossover band."""

    perception_error: dict[str, float]
    perception_error_total: float
    correlation: dict[str, float | None]
    false_cue_s: float
    peak_stroke_fraction: float
    feasibility: dict[str, Any]
    fallbacks: int
    params: str
    solve_ms: SolveTimes | None = None
    solves: int | None = None
    late: int | None = None
    omct: Any = None


@dataclass(frozen=True)
class CueingComparison(Record):
    """The MPC against the co-designed washout
    (:func:`models.codesign.cueing_comparison.compare_cueing`)."""

    algorithms: dict[str, AlgorithmCueing]
    total_error_reduction: float | None
    correlation_at_least_classical: dict[str, bool]


@dataclass(frozen=True)
class MpcRound(Record):
    """One round of holding the MPC to its base: free (scale and target None) or held."""

    scale: float | None
    target: float | None
    objective: float
    fallbacks: int


@dataclass(frozen=True)
class MpcEnvelopeSummary(Record):
    """The MPC held to an envelope its base holds
    (:meth:`models.codesign.mpc_envelope.MpcEnvelopeFit.summary`); ``envelope`` is that
    design envelope (fields keyed by DOF) or None (free)."""

    held: bool
    objective: float
    rounds: tuple[MpcRound, ...]
    envelope: dict[str, dict[str, float]] | None


@dataclass(frozen=True)
class TrajectoriesResult(Record):
    """Stage ``trajectories``: the flights through the cueing that drives the bench, at
    scale 1.0. With the MPC: its solve statistics, the envelope file it was held to (or
    None), its fit to the base and the comparison with the co-designed washout."""

    trajectories: tuple[TrajectoryRow, ...]
    mpc: dict[str, Any] | None = None
    mpc_envelope_file: str | None = None
    mpc_envelope: MpcEnvelopeSummary | None = None
    cueing_comparison: CueingComparison | None = None


@dataclass(frozen=True)
class EnvelopeResult(Record):
    """Stage ``envelope``: the 6-D hyperellipsoid of the trajectories (Table 2), each
    field keyed by DOF (SI), and the published semi-axes (Wright Flyer only, else None)."""

    center: dict[str, float]
    semi_axes: dict[str, float]
    max_velocity: dict[str, float]
    max_acceleration: dict[str, float]
    paper: dict[str, float] | None


@dataclass(frozen=True)
class Limiting(Record):
    """What limits a base's envelope scale k: the bound, the leg (or leg pair), the
    direction in normalised pose space and the pose, keyed by DOF."""

    bound: str
    leg: int | str
    direction: dict[str, float]
    pose: dict[str, float]


@dataclass(frozen=True)
class BaseDynamicsFigures(Record):
    """One base's dynamics: its six natural frequencies at neutral (ascending) with their
    damping ratios and dominant motion (:func:`models.base_dynamics.base_modes`), the
    lowest over the envelope and the worst conditioning there, and the frequencies
    identified on the bench from its multisine response
    (:func:`bench.base_resonance.resonance_check`)."""

    modes_hz: tuple[float, ...]
    damping_ratios: tuple[float, ...]
    motions: tuple[str, ...]
    lowest_over_envelope_hz: float
    max_condition: float
    bench_modes_hz: tuple[float, ...] = ()


@dataclass(frozen=True)
class HexapodResult(Record):
    """Stage ``hexapod``: k of the baseline and of the co-designed base on the final
    envelope (Fig. 13), the paper's, and with ``hexapod.stroke_auto`` the smallest stroke
    that holds the envelope; ``simulator`` names the design's simulator class;
    ``usable_objective`` k of the final envelope in the co-designed base's usable
    workspace (:func:`models.trajectory_feasibility.usable_objective`)."""

    baseline_objective: float
    optimised_objective: float
    improvement_percent: float | None
    paper_baseline_objective: float
    paper_optimised_objective: float
    stroke_m: float
    baseline_limiting: Limiting
    optimised_limiting: Limiting
    warnings: tuple[str, ...]
    auto_stroke_m: float | None = None
    auto_stroke_objective: float | None = None
    simulator: str = ""
    dynamics: dict[str, BaseDynamicsFigures] = field(default_factory=dict)
    binding: str | None = None
    constraint_margins: dict[str, float] = field(default_factory=dict)
    min_natural_frequency_hz: float | None = None
    usable_objective: float | None = None


# --------------------------------------------------------------------------------------
# verification, faults, loads, feedback
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class VerificationCheck(Record):
    """One check of a bench run (:func:`bench.verify.verify_trajectory`)."""

    passed: bool
    value: Any
    limit: Any
    unit: str = ""


@dataclass(frozen=True)
class VerificationRun(Record):
    """One simulator trajectory on the MuJoCo bench with the optimised base; ``rrd`` is
    its recording."""

    flight: str
    trajectory_scale: float
    passed: bool
    duration_s: float
    peak_leg_force_n: float | None
    peak_leg_tracking_error_m: float | None
    constraint_violation_m: float | None
    specific_force_correlation: float | None
    predicted_specific_force_correlation: float | None
    failed_checks: tuple[str, ...]
    checks: dict[str, VerificationCheck]
    rrd: str | None = None


@dataclass(frozen=True)
class VerificationResult(Record):
    """Stage ``verification``: every trajectory on the bench."""

    runs: tuple[VerificationRun, ...]


@dataclass(frozen=True)
class FaultRow(Record):
    """One fault scenario (:class:`bench.fault_scenario.ScenarioResult`): ``passed`` is the
    expected outcome (a guarded run passes, an unguarded one is flagged); ``verdict`` says
    which; ``safe_state`` is the state the safety system brought the base to (park or
    hold); forces in N, accelerations in m/s², lengths in m, times in s."""

    scenario: str
    passed: bool
    fault_type: str
    leg: int | None
    trajectory_scale: float
    verdict: str
    trajectory: str
    failed_checks: str
    phase: str
    safety_enabled: bool
    manifest_s: float | None = None
    detected_s: float | None = None
    detection_latency_s: float | None = None
    monitor: str | None = None
    isolated_leg: int | None = None
    safe_state: str | None = None
    safe_state_s: float | None = None
    peak_servo_force_n: float | None = None
    peak_cushion_force_n: float | None = None
    peak_base_reaction_n: float | None = None
    peak_platform_reaction_n: float | None = None
    peak_head_acceleration_m_s2: float | None = None
    peak_uncommanded_motion_m: float | None = None
    min_leg_length_m: float | None = None
    max_leg_length_m: float | None = None
    error: str | None = None
    rrd: str | None = None


@dataclass(frozen=True)
class FaultsResult(Record):
    """Stage ``faults``: every scenario of the campaign."""

    scenarios: tuple[FaultRow, ...]


@dataclass(frozen=True)
class MemberLoadRow(Record):
    """The peak load of one member over the envelope sweep
    (:class:`bench.envelope_sweep.MemberLoad`; pose keyed by DOF, SI)."""

    member: str
    peak_n: float
    design_load_n: float
    margin: float
    pose: dict[str, float]
    trajectory: str
    time_s: float


@dataclass(frozen=True)
class LoadsResult(Record):
    """Stage ``loads``: the envelope sweep (:class:`bench.envelope_sweep.SweepResult`) at
    ``scale`` of the envelope, ``sweep`` "full" or "quick"."""

    scale: float
    objective: float
    passed: bool
    members: tuple[MemberLoadRow, ...]
    sweep: str
    full_envelope: bool = False
    trajectories: int = 0
    clipped_rays: int = 0
    elapsed_s: float | None = None
    worst: str | None = None


@dataclass(frozen=True)
class FeedbackRow(Record):
    """One axis × task of the feedback step (:func:`bench.design.feedback.
    check_pilot_behaviour`): the reference pilot's loop, the same pilot with the motion
    system measured on the bench, and the pilot re-adapted there."""

    axis: str
    task: str
    holds: bool
    weights: Weights | None = None
    reference_crossover_rad_s: float | None = None
    reference_phase_margin_deg: float | None = None
    reference_std_error_deg: float | None = None
    reference_cost: float | None = None
    reference_closed_loop_stable: bool | None = None
    bench_crossover_rad_s: float | None = None
    bench_phase_margin_deg: float | None = None
    bench_std_error_deg: float | None = None
    bench_cost: float | None = None
    bench_closed_loop_stable: bool | None = None
    readapted_crossover_rad_s: float | None = None
    readapted_phase_margin_deg: float | None = None
    readapted_std_error_deg: float | None = None
    readapted_cost: float | None = None
    readapted_closed_loop_stable: bool | None = None
    readapted_weights: Weights | None = None
    readapted_error: str | None = None
    reference_error: str | None = None


@dataclass(frozen=True)
class Refinement(Record):
    """A washout re-tuned with the measured motion system in the loop: J before and after."""

    axis: str
    task: str
    cost_before: float | None
    cost_after: float | None


@dataclass(frozen=True)
class FeedbackIteration(Record):
    """One iteration of the feedback step: the rows, the whole-chain OMCT measured on the
    bench, the washout sets by task; the refinements made after it; with the MPC, its
    set, the filter's OMCT, its solves and the rows against the washout's pilots."""

    holds: bool
    rows: tuple[FeedbackRow, ...]
    omct: Any
    washout: dict[str, str]
    refinements: tuple[Refinement, ...] = ()
    note: str | None = None
    mpc: str | None = None
    washout_filter: Any = None
    model_to_filter: Any = None
    mpc_statistics: dict[str, Any] | None = None
    against_washout: tuple[FeedbackRow, ...] = ()


@dataclass(frozen=True)
class FeedbackResult(Record):
    """Stage ``feedback``: Fig. 1's feedback step (:mod:`bench.design.feedback`)."""

    holds: bool
    iterations_run: int
    verdict: str
    phase_margin_tolerance_deg: float
    crossover_tolerance: float
    iterations: tuple[FeedbackIteration, ...]
    algorithm: str = "classical"


# --------------------------------------------------------------------------------------
# The whole design
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DesignResults(Record):
    """``results.json``: the run (its stages, figures, configuration, provenance and
    verdict) and the record of each stage that ran (None for one that did not), by name.

    Examples
    --------
    >>> results = DesignResults.from_json({"schema_version": SCHEMA_VERSION, "title": "t",
    ...     "aircraft": "wright_flyer", "stages": [{"name": "pilot", "status": "computed"}]})
    >>> results.stages[0].status, results.pilot is None
    ('computed', True)
    >>> DesignResults.from_json(results.to_json()) == results
    True
    """

    schema_version: int
    title: str
    aircraft: str
    stages: tuple[StageRow, ...]
    figures: tuple[Figure, ...] = ()
    config: DesignConfig | None = None
    provenance: Provenance | None = None
    verdict: Verdict | None = None
    pilot: PilotResult | None = None
    washout: WashoutResult | None = None
    flights: FlightsResult | None = None
    tradeoff: TradeoffResult | None = None
    codesign: CodesignResult | None = None
    trajectories: TrajectoriesResult | None = None
    envelope: EnvelopeResult | None = None
    hexapod: HexapodResult | None = None
    baseline_fit: BaselineFitResult | None = None
    verification: VerificationResult | None = None
    faults: FaultsResult | None = None
    loads: LoadsResult | None = None
    feedback: FeedbackResult | None = None

    @classmethod
    def from_json(cls, data: Any, source: str | None = None) -> DesignResults:
        """The results of a ``results.json`` mapping of this schema version."""
        version = data.get("schema_version") if isinstance(data, dict) else None
        if version != SCHEMA_VERSION:
            raise ResultsSchemaError(
                f"{source or 'results'}: schema_version {version!r}, this cuebench reads "
                f"{SCHEMA_VERSION} (rerun the design to rewrite the results)")
        return super().from_json(data, source)

    def stage(self, name: str) -> StageRow | None:
        """The row of stage ``name``, or None when it is not in the run."""
        return next((row for row in self.stages if row.name == name), None)

    @property
    def table1(self) -> tuple[Table1Row, ...]:
        """Table 1: the real-flight rows, then the simulator rows (when the washout was tuned)."""
        return ((self.pilot.table1 if self.pilot else ())
                + (self.washout.table1 if self.washout else ()))
