"""The integrated motion-cueing design of paper Fig. 1, stage by stage.

Stages, in the order of Fig. 1, each calling the stage library that owns it:

1. ``pilot``: adapt Hosman's pilot model to the aircraft (Table 1, real-flight
   rows; Figs 9, 10);
2. ``washout``: tune the washout in the pilot–simulated-aircraft loop and re-adapt
   the pilot (Table 1, simulator rows; Figs 10, 11); OMCT of the filter alone;
3. ``flights``: fly JSBSim with the adapted pilot model (flight files);
   ``tradeoff``: the best feasible washout at each stroke
   (:mod:`bench.design.codesign_stages`);
   ``codesign``: Fig. 1's loop, washout tuned on the base → envelope → geometry
   → washout re-tuned on the new base … (:func:`models.codesign.codesign.co_design`);
4. ``trajectories``: the flight files through the co-designed washout, or the MPC
   (``washout.algorithm``; scale 1.0; the MPC held to an envelope the base holds:
   :mod:`models.codesign.mpc_envelope`), and the MPC against that washout;
5. ``envelope``: the hyperellipsoid of the trajectories (Table 2, Fig. 12);
6. ``hexapod``: the co-designed base on that envelope (k, Fig. 13);
   ``baseline_fit``: CW2 fitted to the same base, against the co-designed set;
7. ``verification``, ``faults`` and ``loads``: the MuJoCo bench runs, the fault
   campaign and the envelope sweep (the loads in every member throughout the envelope;
   :mod:`bench.design.bench_stages`);
8. ``feedback``: Fig. 1's feedback step: the OMCT through the whole chain
   (washout, kinematics, actuators, platform) measured on the bench goes back
   into the pilot-loop analysis as the cueing system's frequency response;
   where the pilot's behaviour does not hold, the washout is re-tuned with the
   measured motion system in the loop and the check repeats
   (:mod:`bench.design.bench_stages`).

The pipeline owns no domain loop: each stage calls its owner's functions
(:func:`washout.washout_tuning.tune_per_task`, :func:`bench.safety.followable_scale`,
:func:`bench.design.feedback.iterate_feedback`, ...) and writes their results
(the stage protocol: :mod:`bench.design.stage`).
Each stage runs through :class:`bench.design.cache.StageCache`, keyed by its
configuration slice, the digests of its upstream results and the digest of
cuebench's code (:func:`pilot.code_version.code_digest`), so a rerun with one setting changed
recomputes only what depends on it, and a code change recomputes everything. A
stage that raises :class:`bench.design.stage.StageUnavailable` is reported as "not
available" (and so is everything downstream); a stage that raises anything else is
reported as "failed" with its error (``input_error`` true for an
:class:`pilot.InputError`, such as a flight that departs), and the report is still
written. The stage libraries are imported statically, so a broken import fails loudly.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import time
import traceback
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from cuebench.bench.base_resonance import resonance_check
from cuebench.bench.design.bench_stages import (
    fault_inputs,
    faults_stage,
    feedback_stage,
    loads_inputs,
    loads_stage,
    verification_inputs,
    verification_stage,
)
from cuebench.bench.design.cache import StageCache, StageOutput, StageResult
from cuebench.bench.design.codesign_stages import (
    baseline_fit_stage,
    codesign_stage,
    tradeoff_stage,
)
from cuebench.bench.design.config import baseline_geometry, search_box
from cuebench.bench.design.provenance import provenance
from cuebench.bench.design.report import NOT_AVAILABLE, write_report
from cuebench.bench.design.results import (
    SCHEMA_VERSION,
    BaseDynamicsFigures,
    BaselineFitResult,
    CodesignResult,
    CueingComparison,
    DesignResults,
    EnvelopeResult,
    FaultsResult,
    FeedbackResult,
    Figure,
    FlightRow,
    FlightsResult,
    HexapodResult,
    Limiting,
    LoadsResult,
    MpcEnvelopeSummary,
    PilotResult,
    StageRow,
    Table1Row,
    TradeoffResult,
    TrajectoriesResult,
    TrajectoryRow,
    TuningRow,
    VerificationResult,
    WashoutResult,
)
from cuebench.bench.design.settings import DesignConfig
from cuebench.bench.design.stage import (
    Stage,
    StageContext,
    StageUnavailable,
    figure,
    sections,
    simulator_trajectories,
)
from cuebench.bench.design.verdict import design_verdict
from cuebench.models.base_dynamics import base_modes, envelope_dynamics
from cuebench.models.codesign.cueing_comparison import compare_cueing
from cuebench.models.codesign.mpc_envelope import fit_mpc_to_base
from cuebench.models.geometry import load_geometry, save_geometry
from cuebench.models.optimisation import optimise_geometry, scaled_stroke
from cuebench.models.trajectory_feasibility import usable_objective
from cuebench.models.workspace import workspace_objective
from cuebench.models.workspace_plot import plot_rotation_slices, plot_translation_workspace
from cuebench.pilot.code_version import code_digest
from cuebench.pilot.flight_file import read_flight_file
from cuebench.pilot.flight_generation import generate_flights
from cuebench.pilot.maneuvers import load_maneuvers
from cuebench.pilot.paper_table import paper_workspace
from cuebench.pilot.parameter_files import json_value, parameters_to_mapping
from cuebench.pilot.pilot_model import PilotWeights
from cuebench.pilot.plots import plot_aircraft_bode, plot_pilot_bode
from cuebench.pilot.progress import Progress
from cuebench.pilot.records import Record
from cuebench.pilot.table import pilot_table
from cuebench.pilot.tasks import TASKS
from cuebench.pilot.validation import InputError
from cuebench.washout.envelope import DATA_DIR as ENVELOPE_DATA_DIR
from cuebench.washout.envelope import fit_envelope, load_envelope
from cuebench.washout.envelope_plot import plot_envelope_pairs
from cuebench.washout.flight_trajectory import trajectory_from_flight
from cuebench.washout.omct import run_omct
from cuebench.washout.omct_plot import plot_omct
from cuebench.washout.washout_parameters import load_washout_parameters, save_washout_parameters
from cuebench.washout.washout_tuning import (
    cost_map,
    simulator_conditions,
    simulator_rows,
    tune_per_task,
)
from cuebench.washout.washout_tuning_plot import plot_cost_map

__all__ = ["STAGES", "STAGE_NAMES", "run_design"]


# --------------------------------------------------------------------------------------
# Stages. Each compute function writes its files into ``directory`` and returns its
# StageOutput: its record (bench.design.results), a detail and its figures (paths
# relative to ``directory``).
# --------------------------------------------------------------------------------------


def _pilot_plots(config: DesignConfig, rows: list, directory: Path,
                 conditions: Mapping[str, Mapping[str, Any]] | None = None) -> list[Figure]:
    """Fig. 9 (aircraft Bode, real flight only) and Fig. 10 (pilot-model Bode per task).

    ``conditions`` maps each task to its simulator conditions (name → cueing); None
    draws the real-flight curves only.
    """
    figures: list[Figure] = []
    if conditions is None:
        plot_aircraft_bode(config.aircraft, directory / "fig9_aircraft_bode.png")
        figures.append(figure("pilot", "Fig. 9", "fig9_aircraft_bode.png",
                              f"Bode plot of the linear aircraft model ({config.aircraft.name})."))
    for task in TASKS:
        suffix, where = ("_simulator", "real flight, CW2 and optimised washout") \
            if conditions else ("", "real flight")
        name = f"fig10_pilot_bode_{task}{suffix}.png"
        plot_pilot_bode(config.aircraft, rows, directory / name, task=task,
                        conditions=(conditions or {}).get(task, {}))
        figures.append(figure("pilot", "Fig. 10", name, f"Pilot model, {task} task ({where})."))
    return figures


def _pilot_stage(context: StageContext, directory: Path) -> StageOutput[PilotResult]:
    """Stage 1: adapt the weights to the real aircraft (Table 1 real-flight rows; Figs 9, 10)."""
    config = context.config
    rows = pilot_table(config.aircraft, progress=context.progress)
    (directory / "adapted_weights.json").write_text(json.dumps(rows, indent=1), "utf-8")
    figures = _pilot_plots(config, rows, directory)
    table1 = tuple(Table1Row.from_json(row) for row in rows)
    return StageOutput(PilotResult(table1), f"{len(rows)} adaptations", tuple(figures))


def _washout_stage(context: StageContext, directory: Path) -> StageOutput[WashoutResult]:
    """Stage 2: tune the washout in the pilot loop, re-adapt the pilot (Table 1 simulator
    rows, Figs 10, 11); OMCT of the filter alone.

    Each task gets its own optimum (:func:`washout.washout_tuning.tune_per_task`); the
    maneuver-task set drives the flight files' trajectories, as the flight files are
    flown maneuvers.
    """
    config = context.config
    aircraft, delay = config.aircraft, config.washout.simulation_delay_s
    initial = config.washout.initial
    tuned_sections: dict[str, Any] = {}
    figures: list[Figure] = []
    if not config.washout.tune:
        tuned = dict.fromkeys(TASKS, initial)
        detail = f"initial set {initial.name}"
    else:
        pilot = context.upstream["pilot"].result
        real = _real_flight_weights(pilot)
        tuned, tunings = tune_per_task(aircraft, real, initial, simulation_delay_s=delay,
                                       grid_points=config.washout.grid_points,
                                       progress=context.progress)
        rows = simulator_rows(aircraft, tuned, progress=context.progress)
        cost = cost_map(aircraft, "roll", "disturbance", real["roll", "disturbance"],
                        params=tuned["disturbance"], simulation_delay_s=delay)
        plot_cost_map(cost, directory / "fig11_cost_map.png")
        tuned_sections = {"table1": tuple(Table1Row.from_json(row) for row in rows),
                          "tuning": tuple(TuningRow.from_json(t.to_dict()) for t in tunings),
                          "cost_map": cost}
        figures.append(figure("washout", "Fig. 11", "fig11_cost_map.png",
                              "Cost J against the tilt and rotation break frequencies, "
                              "roll disturbance task."))
        conditions = {task: simulator_conditions(task, tuned[task], delay) for task in TASKS}
        real_rows = [row.to_json() for row in pilot.table1]
        figures += _pilot_plots(config, real_rows + rows, directory, conditions)
        detail = "tuned per task (pitch, roll)"
    save_washout_parameters(tuned["maneuver"], directory / "washout.json")
    save_washout_parameters(tuned["disturbance"], directory / "washout_disturbance.json")
    bar = context.progress_bar("washout OMCT (filter alone)", 1)
    omct = run_omct(tuned["maneuver"])
    plot_omct(omct, directory / "omct_filter.png")
    bar.advance(tuned["maneuver"].name)
    figures.append(figure("omct", "OMCT, washout alone", "omct_filter.png",
                          tuned["maneuver"].name))
    result = WashoutResult(sets=dict(tuned), omct_filter=json_value(omct), **tuned_sections)
    return StageOutput(result, detail, tuple(figures))


def _flight_inputs(config: DesignConfig) -> dict[str, Any]:
    """The aircraft, the flight settings and the maneuver file's content."""
    maneuvers = load_maneuvers(config.flights.maneuver_file or None)
    return {**sections("aircraft", "flights")(config),
            "maneuver_set": parameters_to_mapping(maneuvers)}


def _real_flight_weights(pilot: PilotResult) -> dict[tuple[str, str], PilotWeights]:
    """The pilot stage's real-flight (visual-and-motion) weights by (axis, task)."""
    return {(row.axis, row.task): PilotWeights(**row.weights.to_json())
            for row in pilot.table1 if row.feedback == "visual-motion"}


def _flights_stage(context: StageContext, directory: Path) -> StageOutput[FlightsResult]:
    """Stage 3: fly JSBSim with the pilot model adapted in stage 1 (flight files)."""
    config = context.config
    settings = config.flights
    maneuver_set = load_maneuvers(settings.maneuver_file or None)
    cut = tuple(
        dataclasses.replace(m, duration_s=min(m.duration_s, settings.duration_s))
        for m in maneuver_set.maneuvers
    )
    files = generate_flights(
        directory, settings.seed, maneuvers=list(settings.maneuvers) or None,
        maneuver_set=dataclasses.replace(maneuver_set, maneuvers=cut), aircraft=config.aircraft,
        weights=_real_flight_weights(context.upstream["pilot"].result),
        progress=context.progress,
    )
    flights = tuple(
        FlightRow(path.stem, path.name, next(m.duration_s for m in cut if m.name == path.stem))
        for path in files
    )
    detail = f"{len(files)} flights, {sum(f.duration_s for f in flights):g} s"
    return StageOutput(FlightsResult(flights), detail)


def _trajectories_inputs(config: DesignConfig) -> dict[str, Any]:
    washout = config.washout
    return {"algorithm": washout.algorithm,
            "mpc": parameters_to_mapping(washout.mpc) if washout.algorithm == "mpc" else None}


#: The ``washout`` keys that choose the cueing driving the bench, not the classical washout.
_CUEING_KEYS = ("algorithm", "mpc")


def _classical_washout_inputs(config: DesignConfig) -> dict[str, Any]:
    """The aircraft and the classical washout's settings, without the cueing algorithm's:
    the stages that tune or fit the classical washout do not depend on them."""
    inputs = sections("aircraft", "washout")(config)
    inputs["washout"] = {key: value for key, value in inputs["washout"].items()
                         if key not in _CUEING_KEYS}
    return inputs


def _trajectories_stage(context: StageContext,
                        directory: Path) -> StageOutput[TrajectoriesResult]:
    """Stage 4: the flight files through the cueing that drives the bench, at scale 1.0.

    ``washout.algorithm = "classical"``: the co-designed washout. ``"mpc"``: the MPC
    on the co-designed base, from neutral, with the co-designed washout's rotation fed
    forward if its set asks for it, and held to a design envelope the base holds where
    its own envelope does not fit (:func:`models.codesign.mpc_envelope.fit_mpc_to_base`, saved as
    ``mpc_envelope.json``); the record then holds ``mpc_envelope`` and
    ``cueing_comparison`` (:func:`models.codesign.cueing_comparison.compare_cueing`, the MPC
    against the co-designed washout on the same base and flights).
    """
    flights = context.upstream["flights"]
    codesign = context.upstream["codesign"]
    params = load_washout_parameters(codesign.path("washout.json"))
    records = [read_flight_file(flights.path(flight.file)) for flight in flights.result.flights]
    names = [flight.maneuver for flight in flights.result.flights]
    mpc = context.config.washout.mpc if context.config.washout.algorithm == "mpc" else None
    if mpc is None:
        bar = context.progress_bar("simulator trajectories", len(records))
        trajectories = []
        for name, record in zip(names, records, strict=True):
            trajectories.append(trajectory_from_flight(record, params))
            bar.advance(name)
    else:
        base = load_geometry(codesign.path("geometry.json"))
        fit = fit_mpc_to_base(base, mpc, records, params, progress=context.progress)
        trajectories = fit.run.trajectories
        if fit.envelope is not None:
            fit.envelope.save(directory / "mpc_envelope.json")
    rows = []
    for name, trajectory in zip(names, trajectories, strict=True):
        trajectory.to_csv(directory / f"{name}.csv")
        peak = np.max(np.abs(trajectory.pose), axis=0)
        rows.append(TrajectoryRow(name, f"{name}.csv", len(trajectory), tuple(peak.tolist())))
    if mpc is None:
        return StageOutput(TrajectoriesResult(tuple(rows)), f"{len(rows)} trajectories")
    comparison = compare_cueing(base, records, params, mpc, names=names, omct=True,
                                mpc_run=fit.run)
    held = "held to the base's envelope" if fit.envelope is not None else "free"
    result = TrajectoriesResult(
        tuple(rows), mpc=json_value(fit.run.statistics.summary()),
        mpc_envelope_file="mpc_envelope.json" if fit.envelope is not None else None,
        mpc_envelope=MpcEnvelopeSummary.from_json(fit.summary()),
        cueing_comparison=CueingComparison.from_json(comparison))
    return StageOutput(result, f"{len(rows)} MPC trajectories, {held} (k {fit.objective:.3f})")


def _envelope_stage(context: StageContext, directory: Path) -> StageOutput[EnvelopeResult]:
    """Stage 5: the hyperellipsoid that circumscribes the trajectories (Table 2, Fig. 12)."""
    trajectories = simulator_trajectories(context.upstream["trajectories"])
    bar = context.progress_bar("envelope", 1)
    envelope = fit_envelope(trajectories)
    envelope.save(directory / "envelope.json")
    bar.advance()
    paper = None
    if context.config.aircraft.name == "wright_flyer":
        published = load_envelope(ENVELOPE_DATA_DIR / "paper_table2_envelope.json")
        paper = published.to_mapping()["semi_axes"]
    plot_envelope_pairs(trajectories, envelope, directory / "fig12_pairs.png")
    figures = (figure("envelope", "Fig. 12", "fig12_pairs.png",
                      "Simulator trajectories and the envelope's projections."),)
    result = EnvelopeResult(**envelope.to_mapping(), paper=paper)
    return StageOutput(result, "6-D hyperellipsoid", figures)


def _base_dynamics(geometry, envelope, k: float) -> BaseDynamicsFigures:
    """A base's modes (model), over the part of the envelope it holds, and on the bench."""
    modes = base_modes(geometry)
    over = envelope_dynamics(geometry, envelope, min(k, 1.0))
    bench = resonance_check(geometry)
    return BaseDynamicsFigures(tuple(modes.frequencies_hz.tolist()),
                               tuple(modes.damping_ratios.tolist()), modes.names,
                               over.lowest_hz, over.max_condition,
                               tuple(bench.bench_hz.tolist()))


def _hexapod_stage(context: StageContext, directory: Path) -> StageOutput[HexapodResult]:
    """Stage 6: the co-designed base on the final envelope, against its start (Fig. 13).

    The attachment points were optimised (stroke fixed) inside the co-design loop
    (:func:`models.codesign.codesign.co_design`); this stage reports k of the start base (the
    baseline at the co-design's stroke, on the final base's actuators when the co-design
    fitted their stroke) and of the final base on the final envelope, their
    natural frequencies (model and bench) and the constraint that binds the final base.
    """
    settings = context.config.hexapod
    codesign = context.upstream["codesign"]
    final = load_geometry(codesign.path("geometry.json"))
    layout = codesign.result.layout_stroke_m or final.stroke_m
    baseline = scaled_stroke(baseline_geometry(context.config), layout)
    if final.stroke_m != layout:  # the co-design fitted the stroke: the same actuators
        baseline = baseline.with_stroke(final.stroke_m)
    envelope = load_envelope(context.upstream["envelope"].path("envelope.json"))
    before = workspace_objective(baseline, envelope)
    after = workspace_objective(final, envelope)
    save_geometry(final, directory / "geometry.json")
    save_geometry(baseline, directory / "baseline.json")
    k0, k1 = before.objective, after.objective
    paper = paper_workspace()
    auto = None
    if settings.stroke_auto:  # also: the smallest stroke that holds the envelope (k = 1)
        found = optimise_geometry(
            final, envelope, stroke_m=None, max_iterations=settings.max_iterations,
            population_size=settings.population, seed=settings.seed, designs=1,
            box=search_box(context.config), progress=context.progress,
        ).designs
        auto = found[0] if found else None
        if auto is not None:
            save_geometry(auto.geometry, directory / "geometry_auto_stroke.json")
    result = HexapodResult(
        baseline_objective=k0,
        optimised_objective=k1,
        improvement_percent=100.0 * (k1 / k0 - 1.0) if k0 > 0 else None,
        paper_baseline_objective=paper.baseline_objective,
        paper_optimised_objective=paper.optimised_objective,
        stroke_m=final.stroke_m,
        baseline_limiting=Limiting.from_json(before.to_mapping()["limiting"]),
        optimised_limiting=Limiting.from_json(after.to_mapping()["limiting"]),
        warnings=tuple(f"{name}: {w}" for name, objective in (("baseline", before),
                       ("optimised", after)) for w in objective.warnings),
        auto_stroke_m=None if auto is None else auto.geometry.stroke_m,
        auto_stroke_objective=None if auto is None else auto.objective.objective,
        simulator=context.config.simulator.name,
        dynamics={"start": _base_dynamics(baseline, envelope, k0),
                  "optimised": _base_dynamics(final, envelope, k1)},
        binding=codesign.result.iterations[-1].binding,
        constraint_margins=dict(codesign.result.iterations[-1].constraint_margins),
        min_natural_frequency_hz=settings.min_natural_frequency_hz,
        usable_objective=usable_objective(final, envelope),
    )
    designs = {"baseline": baseline, "optimised": final}
    plot_translation_workspace(designs, envelope, directory / "fig13_workspace.png")
    plot_rotation_slices(designs, envelope, directory / "rotation_slices.png")
    figures = (
        figure("hexapod", "Fig. 13", "fig13_workspace.png",
               "Translational workspace of the baseline and optimised bases."),
        figure("hexapod", "Rotational slices", "rotation_slices.png"),
    )
    return StageOutput(result, f"k {k0:.3f} → {k1:.3f}", figures)


#: The stages of Fig. 1, in the order they run.
STAGES: tuple[Stage, ...] = (
    Stage("pilot", (), sections("aircraft"), _pilot_stage, PilotResult),
    Stage("washout", ("pilot",), _classical_washout_inputs, _washout_stage, WashoutResult),
    Stage("flights", ("pilot",), _flight_inputs, _flights_stage, FlightsResult),
    Stage("tradeoff", ("washout", "flights"),
          sections("aircraft", "hexapod", "codesign", "simulator"), tradeoff_stage,
          TradeoffResult),
    Stage("codesign", ("washout", "flights", "tradeoff"),
          sections("aircraft", "hexapod", "codesign", "simulator"), codesign_stage,
          CodesignResult),
    Stage("trajectories", ("flights", "codesign"), _trajectories_inputs, _trajectories_stage,
          TrajectoriesResult),
    Stage("envelope", ("trajectories",), lambda config: None, _envelope_stage, EnvelopeResult),
    Stage("hexapod", ("envelope", "codesign"), sections("hexapod", "simulator"),
          _hexapod_stage, HexapodResult),
    Stage("baseline_fit", ("codesign", "flights"), _classical_washout_inputs,
          baseline_fit_stage, BaselineFitResult),
    Stage("verification", ("hexapod", "trajectories"), verification_inputs,
          verification_stage, VerificationResult),
    Stage("faults", ("hexapod", "trajectories"), fault_inputs, faults_stage, FaultsResult),
    Stage("loads", ("envelope", "hexapod"), loads_inputs, loads_stage, LoadsResult),
    Stage("feedback", ("codesign", "hexapod", "trajectories"),
          sections("aircraft", "washout", "bench", "feedback"), feedback_stage, FeedbackResult),
)
STAGE_NAMES: tuple[str, ...] = tuple(stage.name for stage in STAGES)


# --------------------------------------------------------------------------------------
# Orchestration
# --------------------------------------------------------------------------------------


def _publish(source: Path, target: Path) -> None:
    """Put a stage file into the report directory (hard link if possible)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    target.unlink(missing_ok=True)
    try:
        os.link(source, target)
    except OSError:
        shutil.copyfile(source, target)


def _published_recordings(name: str, record: Record, out: Path, directory: Path) -> Record:
    """``record`` with each row's ``rrd`` recording published under ``out/rrd/<name>/`` and
    its path made relative to ``out`` (rows: tuples of records in the record's fields)."""
    changes = {}
    for item in dataclasses.fields(record):  # type: ignore[arg-type]
        rows = getattr(record, item.name)
        if not isinstance(rows, tuple) or not any(getattr(row, "rrd", None) for row in rows):
            continue
        published = []
        for row in rows:
            if row.rrd:
                relative = f"rrd/{name}/{row.rrd}"
                _publish(directory / row.rrd, out / relative)
                row = dataclasses.replace(row, rrd=relative)
            published.append(row)
        changes[item.name] = tuple(published)
    return dataclasses.replace(record, **changes) if changes else record  # type: ignore[type-var]


def _assemble(config: DesignConfig, out: Path, stage_rows: list[StageRow],
              done: Mapping[str, StageResult]) -> DesignResults:
    """The results tree: the run's rows and figures (published into ``out``) and each
    stage's record by name."""
    figures = []
    records = {}
    for name, result in done.items():
        for entry in result.output.figures:
            relative = f"figures/{name}/{entry.path}"
            _publish(result.path(entry.path), out / relative)
            figures.append(dataclasses.replace(entry, path=relative))
        records[name] = _published_recordings(name, result.result, out, result.directory)
    return DesignResults(schema_version=SCHEMA_VERSION, title=f"cuebench design: {config.name}",
                         aircraft=config.aircraft.name, stages=tuple(stage_rows),
                         figures=tuple(figures), config=config, **records)


def _publish_artefacts(out: Path, done: Mapping[str, StageResult]) -> None:
    """The final base, washout set and trajectories at the top of ``out``, for
    independent checks: ``geometry.json``, ``washout.json``, ``trajectories/*.csv``."""
    if "hexapod" in done:
        _publish(done["hexapod"].path("geometry.json"), out / "geometry.json")
    if "codesign" in done:
        _publish(done["codesign"].path("washout.json"), out / "washout.json")
    if "trajectories" in done:
        for row in done["trajectories"].result.trajectories:
            _publish(done["trajectories"].path(row.file), out / "trajectories" / row.file)


def _run_stage(stage: Stage, context: StageContext, cache: StageCache, code: str,
               out: Path) -> tuple[StageRow, StageResult | None]:
    """Run one stage through the cache: its row, and its result (None when it did not run)."""
    start, cpu = time.perf_counter(), time.process_time()
    try:
        result = cache.run(stage.name, {"code": code, "config": stage.inputs(context.config)},
                           lambda directory: stage.compute(context, directory), stage.result,
                           upstream=context.upstream)
    except StageUnavailable as err:
        return StageRow(stage.name, NOT_AVAILABLE, detail=str(err)), None
    except Exception as err:  # one stage's failure must not lose the others' results
        log = out / "errors.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        with log.open("a", encoding="utf-8") as stream:
            stream.write(f"--- stage {stage.name}\n{traceback.format_exc()}\n")
        return StageRow(stage.name, "failed", detail=f"{type(err).__name__}: {err}",
                        input_error=isinstance(err, InputError)), None
    row = StageRow(stage.name, "cached" if result.cached else "computed",
                   seconds=round(result.seconds, 3), detail=result.output.detail,
                   wall_seconds=round(time.perf_counter() - start, 3),
                   cpu_seconds=round(time.process_time() - cpu, 3))
    return row, result


def run_design(
    config: DesignConfig,
    out_dir: str | os.PathLike[str],
    *,
    use_cache: bool = True,
    progress: bool = True,
    stages: tuple[Stage, ...] | None = None,
) -> DesignResults:
    """Run the integrated design and write ``index.html`` and ``results.json``.

    Parameters
    ----------
    config : DesignConfig
    out_dir : path
        Output directory; the stage cache is ``out_dir/.cache``.
    use_cache : bool
        False recomputes every stage.
    progress : bool
        Progress lines on stderr.

    Returns
    -------
    DesignResults
        The results tree written to ``results.json`` (:mod:`bench.design.results`).
    """
    out = Path(out_dir)
    cache = StageCache(out / ".cache", enabled=use_cache)
    stages = STAGES if stages is None else stages
    overall = Progress("design", len(stages), enabled=progress,
                       steps=[stage.name for stage in stages])
    done: dict[str, StageResult] = {}
    rows: list[StageRow] = []
    (out / "errors.log").unlink(missing_ok=True)
    code = code_digest()
    shared: dict[str, Any] = {}  # computed once per run, used by several stages
    for stage in stages:
        overall.start(stage.name)
        missing = [name for name in stage.upstream if name not in done]
        if missing:
            row = StageRow(stage.name, NOT_AVAILABLE, detail=f"needs {', '.join(missing)}")
        else:
            upstream = {name: done[name] for name in stage.upstream}
            row, result = _run_stage(stage, StageContext(config, upstream, progress, shared),
                                     cache, code, out)
            if result is not None:
                done[stage.name] = result
        rows.append(row)
        overall.advance(f"{stage.name}: {row.status}")
    results = _assemble(config, out, rows, done)
    _publish_artefacts(out, done)
    results = dataclasses.replace(results, provenance=provenance(parameters_to_mapping(config)))
    results = dataclasses.replace(results, verdict=design_verdict(results))
    write_report(results, out)
    return results
