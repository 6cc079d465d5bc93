"""The integrated motion-cueing design of paper Fig. 1, stage by stage.

Over 600 lines: the ten stages' I/O (files, report sections, figures) and their
orchestration, each stage a thin call of its owner, read best in one place.

Stages, in the order of Fig. 1, each calling the stage library that owns it:

1. ``pilot``: adapt Hosman's pilot model to the aircraft (Table 1, real-flight
   rows; Figs 9, 10);
2. ``washout``: tune the washout in the pilot–simulated-aircraft loop and re-adapt
   the pilot (Table 1, simulator rows; Figs 10, 11); OMCT of the filter alone;
3. ``flights``: fly JSBSim with the adapted pilot model (flight files);
   ``tradeoff``: the best feasible washout at each stroke
   (:mod:`bench.design.codesign_stages`);
   ``codesign``: Fig. 1's loop, washout tuned on the base → envelope → geometry
   → washout re-tuned on the new base … (:func:`models.codesign.co_design`);
4. ``trajectories``: the flight files through the co-designed washout (scale 1.0);
5. ``envelope``: the hyperellipsoid of the trajectories (Table 2, Fig. 12);
6. ``hexapod``: the co-designed base on that envelope (k, Fig. 13);
   ``baseline_fit``: CW2 fitted to the same base, against the co-designed set;
7. ``verification``, ``faults`` and ``loads``: the MuJoCo bench runs, the fault
   campaign and the envelope sweep (the loads in every member throughout the envelope);
8. ``feedback``: Fig. 1's feedback step: the OMCT through the whole chain
   (washout, kinematics, actuators, platform) measured on the bench goes back
   into the pilot-loop analysis as the cueing system's frequency response;
   where the pilot's behaviour does not hold, the washout is re-tuned with the
   measured motion system in the loop and the check repeats.

The pipeline owns no domain loop: each stage calls its owner's functions
(:func:`washout.washout_tuning.tune_per_task`, :func:`bench.safety.followable_scale`,
:func:`bench.design.feedback.iterate_feedback`, ...) and writes their results.
Each stage runs through :class:`bench.design.cache.StageCache`, keyed by its
configuration slice, the digests of its upstream results and the digest of
cuebench's code (:func:`code_digest`), so a rerun with one setting changed
recomputes only what depends on it, and a code change recomputes everything. A
stage that raises :class:`StageUnavailable` is reported as "not available" (and
so is everything downstream); a stage that raises anything else is reported as
"failed" with its error (``input_error`` true for an :class:`pilot.InputError`,
such as a flight that departs), and the report is still written. The stage
libraries are imported statically, so a broken import fails loudly.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import shutil
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bench.campaign import run_campaign
from bench.chain_omct_plot import plot_chain_omct
from bench.design.cache import StageCache, StageResult
from bench.design.codesign_stages import (
    baseline_fit_stage,
    codesign_stage,
    tradeoff_stage,
)
from bench.design.config import DesignConfig
from bench.design.feedback import iterate_feedback
from bench.design.provenance import provenance
from bench.design.report import NOT_AVAILABLE, write_report
from bench.design.verdict import design_verdict
from bench.envelope_sweep import QUICK_SWEEP, SweepSettings, sweep_envelope
from bench.fault_phases import scenario_matrix
from bench.fault_scenario import CampaignSettings
from bench.motion_response import measure_motion_response
from bench.safety import followable_scale
from bench.verify import verify_trajectory
from models.geometry import BASELINE_PATH, HexapodGeometry, load_geometry, save_geometry
from models.optimisation import optimise_geometry
from models.workspace import workspace_objective
from models.workspace_plot import plot_rotation_slices, plot_translation_workspace
from pilot.flight_file import read_flight_file
from pilot.flight_generation import generate_flights
from pilot.maneuvers import load_maneuvers
from pilot.paper_table import paper_workspace
from pilot.parameter_files import parameters_to_mapping
from pilot.pilot_model import PilotWeights
from pilot.plots import plot_aircraft_bode, plot_pilot_bode
from pilot.progress import Progress
from pilot.table import pilot_table
from pilot.tasks import TASKS
from pilot.validation import InputError
from washout.cue_fidelity import cue_correlation
from washout.envelope import DATA_DIR as ENVELOPE_DATA_DIR
from washout.envelope import fit_envelope, load_envelope
from washout.envelope_plot import plot_envelope_pairs
from washout.flight_trajectory import trajectory_from_flight
from washout.omct import run_omct
from washout.omct_plot import plot_omct
from washout.simulator_trajectory import SimulatorTrajectory, read_trajectory_csv
from washout.washout_parameters import load_washout_parameters, save_washout_parameters
from washout.washout_tuning import cost_map, simulator_conditions, simulator_rows, tune_per_task
from washout.washout_tuning_plot import plot_cost_map

__all__ = ["STAGES", "STAGE_NAMES", "Stage", "StageContext", "StageUnavailable", "code_digest",
           "run_design"]


class StageUnavailable(Exception):
    """A stage declines to run (reported as "not available", with everything downstream)."""


@dataclass(frozen=True)
class StageContext:
    """What a stage's computation gets: the configuration, upstream results, progress.

    ``shared`` holds what several stages of one design run use and is computed once
    (the optimised geometry, the deliverable trajectories).
    """

    config: DesignConfig
    upstream: Mapping[str, StageResult]
    progress: bool
    shared: dict[str, Any] = dataclasses.field(default_factory=dict)

    def progress_bar(self, label: str, total: int) -> Progress:
        """A progress bar labelled ``design: label``."""
        return Progress(f"design: {label}", total, enabled=self.progress)

    def once(self, key: str, compute: Callable[[], Any]) -> Any:
        """``compute()``, run once per design run under ``key``."""
        if key not in self.shared:
            self.shared[key] = compute()
        return self.shared[key]


@dataclass(frozen=True)
class Stage:
    """One stage: its name, upstream stages, configuration slice and computation."""

    name: str
    upstream: tuple[str, ...]
    inputs: Callable[[DesignConfig], Any]
    compute: Callable[[StageContext, Path], dict[str, Any]]


def _sections(*names: str) -> Callable[[DesignConfig], dict[str, Any]]:
    """Config slice: the named top-level sections as plain mappings."""

    def inputs(config: DesignConfig) -> dict[str, Any]:
        return {name: parameters_to_mapping(getattr(config, name)) for name in names}

    return inputs


def _figure(group: str, title: str, path: str, caption: str = "") -> dict[str, str]:
    return {"group": group, "title": title, "path": path, "caption": caption}


# --------------------------------------------------------------------------------------
# Stages. Each compute function writes its files into ``directory`` and returns a JSON
# summary with ``report`` (sections of the results mapping) and ``figures`` (paths
# relative to ``directory``).
# --------------------------------------------------------------------------------------


def _pilot_plots(config: DesignConfig, rows: list, directory: Path,
                 conditions: Mapping[str, Mapping[str, Any]] | None = None) -> list[dict]:
    """Fig. 9 (aircraft Bode, real flight only) and Fig. 10 (pilot-model Bode per task).

    ``conditions`` maps each task to its simulator conditions (name → cueing); None
    draws the real-flight curves only.
    """
    figures: list[dict] = []
    if conditions is None:
        plot_aircraft_bode(config.aircraft, directory / "fig9_aircraft_bode.png")
        figures.append(_figure("pilot", "Fig. 9", "fig9_aircraft_bode.png",
                               f"Bode plot of the linear aircraft model ({config.aircraft.name})."))
    for task in TASKS:
        suffix, where = ("_simulator", "real flight, CW2 and optimised washout") \
            if conditions else ("", "real flight")
        name = f"fig10_pilot_bode_{task}{suffix}.png"
        plot_pilot_bode(config.aircraft, rows, directory / name, task=task,
                        conditions=(conditions or {}).get(task, {}))
        figures.append(_figure("pilot", "Fig. 10", name, f"Pilot model, {task} task ({where})."))
    return figures


def _pilot_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 1: adapt the weights to the real aircraft (Table 1 real-flight rows; Figs 9, 10)."""
    config = context.config
    rows = pilot_table(config.aircraft, progress=context.progress)
    (directory / "adapted_weights.json").write_text(json.dumps(rows, indent=1), "utf-8")
    figures = _pilot_plots(config, rows, directory)
    return {"detail": f"{len(rows)} adaptations", "report": {"table1": rows}, "figures": figures,
            "rows": rows}


def _washout_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 2: tune the washout in the pilot loop, re-adapt the pilot (Table 1 simulator
    rows, Figs 10, 11); OMCT of the filter alone.

    Each task gets its own optimum (:func:`washout.washout_tuning.tune_per_task`); the
    maneuver-task set drives the flight files' trajectories, as the flight files are
    flown maneuvers.
    """
    config = context.config
    aircraft, delay = config.aircraft, config.washout.simulation_delay_s
    initial = config.washout.initial
    report: dict[str, Any] = {}
    figures: list[dict[str, str]] = []
    if not config.washout.tune:
        tuned = dict.fromkeys(TASKS, initial)
        detail = f"initial set {initial.name}"
    else:
        real = _real_flight_weights(context.upstream["pilot"])
        tuned, tunings = tune_per_task(aircraft, real, initial, simulation_delay_s=delay,
                                       grid_points=config.washout.grid_points,
                                       progress=context.progress)
        rows = simulator_rows(aircraft, tuned, progress=context.progress)
        report["table1"] = rows
        report["washout_tuning"] = [tuning.to_dict() for tuning in tunings]
        cost = cost_map(aircraft, "roll", "disturbance", real["roll", "disturbance"],
                        params=tuned["disturbance"], simulation_delay_s=delay)
        plot_cost_map(cost, directory / "fig11_cost_map.png")
        report["cost_map"] = cost
        figures.append(_figure("washout", "Fig. 11", "fig11_cost_map.png",
                               "Cost J against the tilt and rotation break frequencies, "
                               "roll disturbance task."))
        conditions = {task: simulator_conditions(task, tuned[task], delay) for task in TASKS}
        figures += _pilot_plots(config, context.upstream["pilot"].data["rows"] + rows,
                                directory, conditions)
        detail = "tuned per task (pitch, roll)"
    save_washout_parameters(tuned["maneuver"], directory / "washout.json")
    save_washout_parameters(tuned["disturbance"], directory / "washout_disturbance.json")
    bar = context.progress_bar("washout OMCT (filter alone)", 1)
    omct = run_omct(tuned["maneuver"])
    plot_omct(omct, directory / "omct_filter.png")
    bar.advance(tuned["maneuver"].name)
    report["omct_filter"] = omct
    report["washout"] = {task: parameters_to_mapping(p) for task, p in tuned.items()}
    figures.append(_figure("omct", "OMCT, washout alone", "omct_filter.png",
                           tuned["maneuver"].name))
    return {"detail": detail, "report": report, "figures": figures}


def _flight_inputs(config: DesignConfig) -> dict[str, Any]:
    """The aircraft, the flight settings and the maneuver file's content."""
    maneuvers = load_maneuvers(config.flights.maneuver_file or None)
    return {**_sections("aircraft", "flights")(config),
            "maneuver_set": parameters_to_mapping(maneuvers)}


def _real_flight_weights(pilot: StageResult) -> dict[tuple[str, str], PilotWeights]:
    """The pilot stage's real-flight (visual-and-motion) weights by (axis, task)."""
    return {(row["axis"], row["task"]): PilotWeights(**row["weights"])
            for row in pilot.data["rows"] if row["feedback"] == "visual-motion"}


def _flights_stage(context: StageContext, directory: Path) -> dict[str, Any]:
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
        weights=_real_flight_weights(context.upstream["pilot"]), progress=context.progress,
    )
    flights = [
        {"maneuver": path.stem, "file": path.name,
         "duration_s": next(m.duration_s for m in cut if m.name == path.stem)}
        for path in files
    ]
    return {
        "detail": f"{len(files)} flights, {sum(f['duration_s'] for f in flights):g} s",
        "flights": flights,
        "report": {"flights": flights},
    }


def _trajectories_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 4: the flight files through the co-designed washout, at scale 1.0."""
    flights = context.upstream["flights"]
    params = load_washout_parameters(context.upstream["codesign"].path("washout.json"))
    bar = context.progress_bar("simulator trajectories", len(flights.data["flights"]))
    rows = []
    for flight in flights.data["flights"]:
        trajectory = trajectory_from_flight(read_flight_file(flights.path(flight["file"])), params)
        name = f"{flight['maneuver']}.csv"
        trajectory.to_csv(directory / name)
        peak = np.max(np.abs(trajectory.pose), axis=0)
        rows.append({"maneuver": flight["maneuver"], "file": name,
                     "samples": len(trajectory), "peak_pose": peak.tolist()})
        bar.advance(flight["maneuver"])
    return {"detail": f"{len(rows)} trajectories", "trajectories": rows}


def _trajectories(result: StageResult) -> list[SimulatorTrajectory]:
    return [read_trajectory_csv(result.path(row["file"])) for row in result.data["trajectories"]]


def _envelope_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 5: the hyperellipsoid that circumscribes the trajectories (Table 2, Fig. 12)."""
    trajectories = _trajectories(context.upstream["trajectories"])
    bar = context.progress_bar("envelope", 1)
    envelope = fit_envelope(trajectories)
    envelope.save(directory / "envelope.json")
    bar.advance()
    report = envelope.to_mapping()
    if context.config.aircraft.name == "wright_flyer":
        paper = load_envelope(ENVELOPE_DATA_DIR / "paper_table2_envelope.json")
        report["paper"] = paper.to_mapping()["semi_axes"]
    else:
        report["paper"] = None
    plot_envelope_pairs(trajectories, envelope, directory / "fig12_pairs.png")
    figures = [_figure("envelope", "Fig. 12", "fig12_pairs.png",
                       "Simulator trajectories and the envelope's projections.")]
    return {"detail": "6-D hyperellipsoid", "report": {"envelope": report}, "figures": figures}


def _hexapod_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 6: the co-designed base on the final envelope, against the baseline (Fig. 13).

    The attachment points were optimised (stroke fixed) inside the co-design loop
    (:func:`models.codesign.co_design`); this stage reports k of the baseline and
    of the final base on the final envelope.
    """
    settings = context.config.hexapod
    baseline = load_geometry(
        BASELINE_PATH if settings.baseline == "baseline" else settings.baseline
    )
    final = load_geometry(context.upstream["codesign"].path("geometry.json"))
    envelope = load_envelope(context.upstream["envelope"].path("envelope.json"))
    before = workspace_objective(baseline, envelope)
    after = workspace_objective(final, envelope)
    save_geometry(final, directory / "geometry.json")
    save_geometry(baseline, directory / "baseline.json")
    k0, k1 = before.objective, after.objective
    paper = paper_workspace()
    report = {
        "baseline_objective": k0,
        "optimised_objective": k1,
        "improvement_percent": 100.0 * (k1 / k0 - 1.0) if k0 > 0 else None,
        "paper_baseline_objective": paper.baseline_objective,
        "paper_optimised_objective": paper.optimised_objective,
        "stroke_m": final.stroke_m,
        "baseline_limiting": before.to_mapping()["limiting"],
        "optimised_limiting": after.to_mapping()["limiting"],
        "warnings": [f"{name}: {w}" for name, objective in (("baseline", before),
                     ("optimised", after)) for w in objective.warnings],
    }
    if settings.stroke_auto:  # also: the smallest stroke that holds the envelope (k = 1)
        auto = optimise_geometry(
            final, envelope, stroke_m=None, max_iterations=settings.max_iterations,
            population_size=settings.population, seed=settings.seed, designs=1,
            progress=context.progress,
        ).designs[0]
        save_geometry(auto.geometry, directory / "geometry_auto_stroke.json")
        report["auto_stroke_m"] = auto.geometry.stroke_m
        report["auto_stroke_objective"] = auto.objective.objective
    designs = {"baseline": baseline, "optimised": final}
    plot_translation_workspace(designs, envelope, directory / "fig13_workspace.png")
    plot_rotation_slices(designs, envelope, directory / "rotation_slices.png")
    figures = [
        _figure("hexapod", "Fig. 13", "fig13_workspace.png",
                "Translational workspace of the baseline and optimised bases."),
        _figure("hexapod", "Rotational slices", "rotation_slices.png"),
    ]
    detail = f"k {k0:.3f} → {k1:.3f}"
    return {"detail": detail, "report": {"hexapod": report}, "figures": figures,
            "objective": k1, "envelope_center": list(envelope.center)}


def _geometry(context: StageContext) -> HexapodGeometry:
    """The optimised geometry of the hexapod stage, loaded once per design run."""
    return context.once("geometry", lambda: load_geometry(
        context.upstream["hexapod"].path("geometry.json")))


def _deliverable(context: StageContext) -> tuple[dict[str, SimulatorTrajectory], float]:
    """The simulator trajectories the optimised base is driven with, and their scale.

    The washout's own trajectories (scale 1.0). Only the diagnostic
    ``bench.scale_to_workspace`` (off by default; the verdict fails when it is on)
    scales them about the neutral pose after the washout by
    :func:`bench.safety.followable_scale`: not a washout's command. Computed once
    per design run.
    """
    def compute() -> tuple[dict[str, SimulatorTrajectory], float]:
        stage, hexapod = context.upstream["trajectories"], context.upstream["hexapod"]
        names = [row["maneuver"] for row in stage.data["trajectories"]]
        originals = dict(zip(names, _trajectories(stage), strict=True))
        if not context.config.bench.scale_to_workspace or hexapod.data["objective"] >= 1.0:
            return originals, 1.0
        scale = followable_scale(_geometry(context), originals.values(),
                                 context.config.faults.safety)
        if scale == 1.0:
            return originals, 1.0
        return {name: SimulatorTrajectory(t.t_s, scale * t.pose, scale * t.velocity,
                                          scale * t.acceleration)
                for name, t in originals.items()}, scale

    return context.once("deliverable", compute)


def _verification_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 7a: every simulator trajectory on the MuJoCo bench with the optimised base."""
    geometry = _geometry(context)
    trajectories, scale = _deliverable(context)
    limit = context.config.bench.verify_duration_s
    bar = context.progress_bar("verification runs", len(trajectories))
    response = measure_motion_response(geometry)  # what the tuning predicted the cues from
    rows = []
    for name, full in trajectories.items():
        keep = full.t_s <= full.t_s[0] + limit
        trajectory = SimulatorTrajectory(full.t_s[keep], full.pose[keep], full.velocity[keep],
                                         full.acceleration[keep])
        rrd = f"{name}.rrd"
        summary = verify_trajectory(geometry, trajectory, rrd_path=directory / rrd).summary
        peaks = summary["peaks"]
        rows.append({
            "flight": name,
            "trajectory_scale": scale,
            "passed": summary["passed"],
            "duration_s": summary["duration_s"],
            "peak_leg_force_n": peaks["leg_force_n"],
            "peak_leg_tracking_error_m": peaks["leg_tracking_error_m"],
            "constraint_violation_m": peaks["constraint_violation_m"],
            "specific_force_correlation": summary["specific_force"].get("correlation"),
            "predicted_specific_force_correlation": cue_correlation(response, trajectory,
                                                                    geometry.pilot_head_m),
            "failed_checks": [k for k, c in summary["checks"].items() if not c["passed"]],
            "checks": summary["checks"],
            "rrd": rrd,
        })
        (directory / f"{name}.json").write_text(json.dumps(summary, indent=1), "utf-8")
        bar.advance(f"{name}: {'pass' if summary['passed'] else 'FAIL'}")
    passed = sum(row["passed"] for row in rows)
    detail = f"{passed}/{len(rows)} runs pass" + (
        f" (diagnostic: trajectories scaled by {scale:.3f}, not a washout's command)"
        if scale != 1.0 else " at scale 1.0")
    return {"detail": detail, "report": {"verification": rows}}


def _feedback_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Fig. 1's feedback: the whole-chain OMCT measured on the bench, back in the pilot loop
    (:func:`bench.design.feedback.iterate_feedback`); one OMCT plot per iteration."""
    config = context.config
    final = load_washout_parameters(context.upstream["codesign"].path("washout.json"))
    washouts = dict.fromkeys(TASKS, final)  # the co-designed set serves both tasks
    washouts, report = iterate_feedback(
        config.aircraft, _geometry(context), washouts, config.washout.simulation_delay_s,
        config.bench, config.feedback, progress=context.progress)
    figures = []
    for iteration, record in enumerate(report["iterations"]):
        name = f"omct_chain_{iteration}.png"
        plot_chain_omct(record["omct"], directory / name,
                        f"OMCT of '{record['washout']['maneuver']}': washout alone and on the "
                        "optimised bench")
        figures.append(_figure("omct", f"OMCT, whole chain (iteration {iteration})", name,
                               "Dashed: washout alone; solid: measured on the MuJoCo bench."))
    for task, params in washouts.items():
        save_washout_parameters(params, directory / f"washout_final_{task}.json")
    return {"detail": report["verdict"], "report": {"feedback": report}, "figures": figures}


def _fault_inputs(config: DesignConfig) -> dict[str, Any]:
    return {"faults": parameters_to_mapping(config.faults),
            "scale_to_workspace": config.bench.scale_to_workspace}


def _verification_inputs(config: DesignConfig) -> dict[str, Any]:
    return {"bench": parameters_to_mapping(config.bench),
            "safety": parameters_to_mapping(config.faults.safety)}


def _faults_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 7b: the fault campaign on the optimised base (runaway, valve-0, pressure loss).

    The campaign (:func:`bench.fault_phases.scenario_matrix`) places each leg's faults at
    the most demanding moments of all the simulator trajectories.
    """
    settings = context.config.faults
    geometry = _geometry(context)
    trajectories, scale = _deliverable(context)
    campaign = CampaignSettings(safety=settings.safety)
    scenarios = scenario_matrix(geometry, trajectories, settings.types, settings.legs, campaign,
                                safety=(True, False) if settings.unguarded else (True,))
    results = run_campaign(geometry, trajectories, scenarios, campaign, rrd_dir=directory,
                           workers=settings.workers or None, progress=context.progress)
    rows = []
    for scenario, result in zip(scenarios, results, strict=True):
        # A guarded scenario must pass; an unguarded one must be flagged (exceed a limit).
        expected = result.passed if result.safety_enabled else bool(result.exceeded)
        row = {"scenario": result.name, "passed": expected, "fault_type": scenario.fault.type,
               "leg": scenario.fault.leg, "trajectory_scale": scale,
               "verdict": ("pass" if result.passed else "FAIL") if result.safety_enabled
               else ("flagged" if result.exceeded else "not flagged"),
               "trajectory": scenario.phase.trajectory,
               "failed_checks": ", ".join(k for k, ok in result.checks if not ok)}
        row.update({key: value for key, value in result.to_dict().items()
                    if not isinstance(value, Mapping | list)
                    and key not in ("name", "rrd_path", "passed")})
        rrd = f"{result.name}.rrd"
        if (directory / rrd).exists():
            row["rrd"] = rrd
        rows.append(row)
    guarded = [row for row, s in zip(rows, scenarios, strict=True) if s.safety_enabled]
    flagged = [row for row, s in zip(rows, scenarios, strict=True) if not s.safety_enabled]
    detail = f"{sum(r['passed'] for r in guarded)}/{len(guarded)} guarded scenarios pass"
    if scale != 1.0:
        detail += f" (diagnostic: trajectories scaled by {scale:.3f}, not a washout's command)"
    if flagged:
        detail += f", {sum(r['passed'] for r in flagged)}/{len(flagged)} unguarded flagged"
    return {"detail": detail, "report": {"faults": rows}}


def _loads_inputs(config: DesignConfig) -> dict[str, Any]:
    return {"loads_sweep": config.bench.loads_sweep}


def _loads_stage(context: StageContext, directory: Path) -> dict[str, Any]:
    """Stage 7c: the envelope sweep on the optimised base (:func:`bench.envelope_sweep.
    sweep_envelope`): the peak load in every member against its design load.

    The sweep covers the envelope scaled by min(1, k) (what the base reaches; the
    ``hexapod.objective`` check fails when k < 1); ``bench.loads_sweep = "quick"`` runs
    :data:`bench.envelope_sweep.QUICK_SWEEP`.
    """
    objective = context.upstream["hexapod"].data["objective"]
    if objective <= 0.0:  # no part of the envelope to sweep: the scale check fails
        return {"detail": f"the base holds none of the envelope (k = {objective:.3g}): no sweep",
                "report": {"loads": {"scale": 0.0, "objective": objective, "passed": False,
                                     "members": [], "sweep": context.config.bench.loads_sweep}}}
    envelope = load_envelope(context.upstream["envelope"].path("envelope.json"))
    quick = context.config.bench.loads_sweep == "quick"
    result = sweep_envelope(_geometry(context), envelope, QUICK_SWEEP if quick else SweepSettings(),
                            workers=context.config.faults.workers or None,
                            progress=context.progress)
    report = result.to_dict()
    report.pop("rrd_paths")
    report["sweep"] = context.config.bench.loads_sweep
    worst = result.worst
    detail = (f"worst {worst.member}: margin {worst.margin:.3f}, {result.trajectories} "
              f"trajectories at envelope scale {result.scale:.3f}")
    return {"detail": detail, "report": {"loads": report}}


#: The stages of Fig. 1, in the order they run.
STAGES: tuple[Stage, ...] = (
    Stage("pilot", (), _sections("aircraft"), _pilot_stage),
    Stage("washout", ("pilot",), _sections("aircraft", "washout"), _washout_stage),
    Stage("flights", ("pilot",), _flight_inputs, _flights_stage),
    Stage("tradeoff", ("washout", "flights"), _sections("aircraft", "hexapod", "codesign"),
          tradeoff_stage),
    Stage("codesign", ("washout", "flights", "tradeoff"),
          _sections("aircraft", "hexapod", "codesign"), codesign_stage),
    Stage("trajectories", ("flights", "codesign"), lambda config: None, _trajectories_stage),
    Stage("envelope", ("trajectories",), lambda config: None, _envelope_stage),
    Stage("hexapod", ("envelope", "codesign"), _sections("hexapod"), _hexapod_stage),
    Stage("baseline_fit", ("codesign", "flights"), _sections("aircraft", "washout"),
          baseline_fit_stage),
    Stage("verification", ("hexapod", "trajectories"), _verification_inputs,
          _verification_stage),
    Stage("faults", ("hexapod", "trajectories"), _fault_inputs, _faults_stage),
    Stage("loads", ("envelope", "hexapod"), _loads_inputs, _loads_stage),
    Stage("feedback", ("codesign", "hexapod"),
          _sections("aircraft", "washout", "bench", "feedback"), _feedback_stage),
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


def _assemble(
    config: DesignConfig,
    out: Path,
    stage_rows: list[dict[str, Any]],
    done: Mapping[str, StageResult],
) -> dict[str, Any]:
    results: dict[str, Any] = {
        "title": f"cuebench design: {config.name}",
        "aircraft": config.aircraft.name,
        "stages": stage_rows,
        "figures": [],
        "config": parameters_to_mapping(config),
    }
    for name, result in done.items():
        for figure in result.data.get("figures", []):
            relative = f"figures/{name}/{figure['path']}"
            _publish(result.path(figure["path"]), out / relative)
            results["figures"].append({**figure, "path": relative})
        for section, value in result.data.get("report", {}).items():
            if isinstance(value, list):
                rows = []
                for row in value:
                    if isinstance(row, Mapping) and row.get("rrd"):
                        relative = f"rrd/{name}/{row['rrd']}"
                        _publish(result.path(row["rrd"]), out / relative)
                        row = {**row, "rrd": relative}
                    rows.append(row)
                results.setdefault(section, []).extend(rows)
            else:
                results[section] = value
    return results


def _publish_artefacts(out: Path, done: Mapping[str, StageResult]) -> None:
    """The final base, washout set and trajectories at the top of ``out``, for
    independent checks: ``geometry.json``, ``washout.json``, ``trajectories/*.csv``."""
    if "hexapod" in done:
        _publish(done["hexapod"].path("geometry.json"), out / "geometry.json")
    if "codesign" in done:
        _publish(done["codesign"].path("washout.json"), out / "washout.json")
    if "trajectories" in done:
        for row in done["trajectories"].data["trajectories"]:
            _publish(done["trajectories"].path(row["file"]), out / "trajectories" / row["file"])


def code_digest() -> str:
    """SHA-256 of cuebench's own source and data files: part of every stage key, so
    results computed by other code are never reused."""
    root = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for package in ("pilot", "washout", "models", "bench"):
        for path in sorted((root / package).rglob("*")):
            if path.is_file() and path.suffix in (".py", ".toml", ".json", ".xml"):
                digest.update(path.relative_to(root).as_posix().encode())
                digest.update(path.read_bytes())
    return digest.hexdigest()


def run_design(
    config: DesignConfig,
    out_dir: str | os.PathLike[str],
    *,
    use_cache: bool = True,
    progress: bool = True,
    stages: tuple[Stage, ...] | None = None,
) -> dict[str, Any]:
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
    dict
        The results mapping written to ``results.json`` (layout: :mod:`bench.design.report`).
    """
    out = Path(out_dir)
    cache = StageCache(out / ".cache", enabled=use_cache)
    stages = STAGES if stages is None else stages
    overall = Progress("design", len(stages), enabled=progress,
                       steps=[stage.name for stage in stages])
    done: dict[str, StageResult] = {}
    rows: list[dict[str, Any]] = []
    (out / "errors.log").unlink(missing_ok=True)
    code = code_digest()
    shared: dict[str, Any] = {}  # computed once per run, used by several stages
    for stage in stages:
        overall.start(stage.name)
        missing = [name for name in stage.upstream if name not in done]
        row: dict[str, Any] = {"name": stage.name, "status": NOT_AVAILABLE, "seconds": None}
        if missing:
            row["detail"] = f"needs {', '.join(missing)}"
        else:
            upstream = {name: done[name] for name in stage.upstream}
            context = StageContext(config, upstream, progress, shared)
            start, cpu = time.perf_counter(), time.process_time()
            try:
                result = cache.run(
                    stage.name,
                    {"code": code, "config": stage.inputs(config)},
                    lambda directory, stage=stage, context=context: stage.compute(
                        context, directory
                    ),
                    upstream=upstream,
                )
            except StageUnavailable as err:
                row["detail"] = str(err)
            except Exception as err:  # one stage's failure must not lose the others' results
                row.update(status="failed", detail=f"{type(err).__name__}: {err}",
                           input_error=isinstance(err, InputError))
                log = out / "errors.log"
                log.parent.mkdir(parents=True, exist_ok=True)
                with log.open("a", encoding="utf-8") as stream:
                    stream.write(f"--- stage {stage.name}\n{traceback.format_exc()}\n")
            else:
                done[stage.name] = result
                row.update(
                    status="cached" if result.cached else "computed",
                    seconds=round(result.seconds, 3),
                    wall_seconds=round(time.perf_counter() - start, 3),
                    cpu_seconds=round(time.process_time() - cpu, 3),
                    detail=result.data.get("detail", ""),
                )
        rows.append(row)
        overall.advance(f"{stage.name}: {row['status']}")
    results = _assemble(config, out, rows, done)
    _publish_artefacts(out, done)
    results["provenance"] = provenance(results["config"])
    results["verdict"] = design_verdict(results)
    write_report(results, out)
    return results
