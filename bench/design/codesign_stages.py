"""The design's Fig. 1 loop stages: stroke trade-off, co-design, and the fitted-CW2 baseline.

Each stage is a thin call of its owner and writes its files and report sections
(the stage protocol of :mod:`bench.design.stage`):

* ``tradeoff``: :func:`models.codesign.stroke_tradeoff.stroke_tradeoff` (the co-design's first
  pass at each stroke, in parallel processes: the co-designed washout and base) with
  the pilot metrics of each design (:func:`washout.washout_tuning.simulator_rows`);
  chooses the stroke (the knee) when ``codesign.choose_stroke`` is set;
* ``codesign``: :func:`models.codesign.codesign.co_design` (washout tuned on the base →
  envelope → geometry → …), its first pass the trade-off's at the same stroke,
  writing the final washout set and the final base;
* ``baseline_fit``: CW2 fitted to the final base
  (:func:`washout.base_fit.fit_to_base`) against the co-designed set, on the
  same objective (J per cell with the real-flight weights, perception error) and
  Table 1 rows.
"""

from __future__ import annotations

import math
import pickle
from collections.abc import Sequence
from pathlib import Path

from cuebench.bench.design.cache import StageOutput, StageResult
from cuebench.bench.design.config import baseline_geometry, search_box
from cuebench.bench.design.results import (
    BaselineFitResult,
    CodesignResult,
    FitSet,
    FlightsResult,
    PilotMetrics,
    StrokeChoice,
    Table1Row,
    TradeoffResult,
    TradeoffRow,
    WorkspaceTuningSummary,
)
from cuebench.bench.design.stage import StageContext, figure
from cuebench.bench.motion_response import bench_cue_fidelity
from cuebench.models.codesign.codesign import CoDesignIteration, PassSettings, co_design
from cuebench.models.codesign.stroke_tradeoff import stroke_tradeoff
from cuebench.models.codesign.stroke_tradeoff_plot import plot_stroke_tradeoff
from cuebench.models.geometry import load_geometry, save_geometry
from cuebench.models.trajectory_feasibility import feasibility_margin
from cuebench.pilot.atomic_write import atomic_path
from cuebench.pilot.flight_file import FlightRecord, read_flight_file
from cuebench.pilot.parameter_files import parameters_to_mapping
from cuebench.washout.base_fit import fit_to_base
from cuebench.washout.washout_parameters import load_washout_parameters, save_washout_parameters
from cuebench.washout.washout_tuning import simulator_rows
from cuebench.washout.workspace_tuning import WorkspaceObjective, flight_perception

__all__ = ["PASSES_FILE", "baseline_fit_stage", "choose_stroke", "codesign_stage",
           "pass_settings", "pilot_metrics", "tradeoff_stage"]

def _records(flights: StageResult[FlightsResult]) -> list[FlightRecord]:
    return [read_flight_file(flights.path(row.file)) for row in flights.result.flights]


def pilot_metrics(aircraft, params) -> dict[str, PilotMetrics]:
    """σ_e, ω_c, φ_m and the U/E distance to real flight per "axis task" cell with ``params``.

    ``pilot_distance`` is the rms log distance of
    :func:`washout.washout_tuning.pilot_distance`.

    The simulator rows of Table 1 (:func:`washout.washout_tuning.simulator_rows`,
    the pilot re-adapted with ``params`` in the loop).
    """
    rows = (Table1Row.from_json(row)
            for row in simulator_rows(aircraft, {"maneuver": params, "disturbance": params}))
    return {f"{row.axis} {row.task}": PilotMetrics(
        std_error_deg=row.std_error_deg, crossover_rad_s=row.crossover_rad_s,
        phase_margin_deg=row.phase_margin_deg,
        pilot_distance=row.pilot_distance.distance if row.pilot_distance else None)
        for row in rows if row.feedback == "optimal"}


def choose_stroke(rows: Sequence[TradeoffRow], tolerance: float) -> float | None:
    """The smallest feasible stroke whose cost is within ``tolerance`` of the best feasible.

    None when no stroke is feasible.

    Examples
    --------
    >>> def row(stroke_m, cost):
    ...     return TradeoffRow(stroke_m, cost, 1.0, True, cost, 0.1, {}, {})
    >>> choose_stroke([row(0.2, 2.0), row(0.3, 1.5), row(0.45, 1.45)], 0.05)
    0.3
    """
    feasible = [row for row in rows if row.feasible]
    if not feasible:
        return None
    best = min(row.cost for row in feasible)
    return min(row.stroke_m for row in feasible if row.cost <= best * (1.0 + tolerance))


def pass_settings(config, budget: str) -> PassSettings:
    """The settings of one pass of Fig. 1's loop with the tune ``budget``: the trade-off's
    and the co-design's passes differ only in it."""
    codesign = config.codesign
    return PassSettings(budget=budget, optimiser_iterations=codesign.optimiser_iterations,
                        population=codesign.population, seed=config.hexapod.seed,
                        constraints=config.hexapod.constraints, box=search_box(config))


#: The trade-off's passes, by stroke, for the co-design (a pickle in the stage's folder).
PASSES_FILE = "passes.pickle"


def _stroke_file(kind: str, stroke_m: float) -> str:
    return f"{kind}_{stroke_m:g}m.json"


def tradeoff_stage(context: StageContext, directory: Path) -> StageOutput[TradeoffResult]:
    """The stroke trade-off: the co-design's first pass at each stroke, in parallel
    processes (:func:`models.codesign.stroke_tradeoff.stroke_tradeoff`), with the pilot metrics
    of each washout; each washout and optimised base is written to the stage's folder,
    and the passes themselves for the co-design (:data:`PASSES_FILE`)."""
    config = context.config
    settings = config.codesign
    start = load_washout_parameters(context.upstream["washout"].path("washout.json"))
    designs = stroke_tradeoff(config.aircraft, start, _records(context.upstream["flights"]),
                              baseline_geometry(config), settings.strokes_m,
                              settings=pass_settings(config, settings.tradeoff_budget),
                              cue_fidelity=bench_cue_fidelity(), workers=settings.workers,
                              progress=context.progress)
    rows = []
    for design in designs:
        tuning = WorkspaceTuningSummary.from_json(design.tuning.to_dict())
        washout_file = _stroke_file("washout", design.stroke_m)
        geometry_file = _stroke_file("geometry", design.stroke_m)
        save_washout_parameters(design.tuning.params, directory / washout_file)
        save_geometry(design.design.geometry, directory / geometry_file)
        row = design.to_dict()
        rows.append(TradeoffRow(
            stroke_m=design.stroke_m, cost=design.tuning.cost,
            perception_error=design.tuning.perception, feasible=design.tuning.feasible,
            cost_j=tuning.cost_j, margin=tuning.margin, cells=tuning.cells,
            pilot=pilot_metrics(config.aircraft, design.tuning.params), k=row["k"],
            natural_frequency_hz=row["natural_frequency_hz"],
            peak_force_n=row["peak_force_n"], peak_power_w=row["peak_power_w"],
            binding=design.design.binding, carried=row["carried"],
            washout_file=washout_file, geometry_file=geometry_file))
    with atomic_path(directory / PASSES_FILE) as tmp:
        tmp.write_bytes(pickle.dumps({d.stroke_m: d.design for d in designs}))
    chosen = choose_stroke(rows, settings.stroke_cost_tolerance)
    plot_stroke_tradeoff([row.to_json() for row in rows], directory / "stroke_tradeoff.png",
                         chosen_stroke_m=chosen)
    figures = (figure("codesign", "Stroke trade-off", "stroke_tradeoff.png",
                      "Cost, perception error, k, natural frequency and pilot metrics of "
                      "the co-designed washout and base at each stroke; the chosen stroke "
                      "(the knee) marked."),)
    detail = ", ".join(f"{r.stroke_m:g} m: {r.cost:.3g}{'' if r.feasible else ' (inf.)'}"
                       for r in rows)
    choice = StrokeChoice(chosen, settings.choose_stroke, settings.stroke_cost_tolerance)
    return StageOutput(TradeoffResult(tuple(rows), choice), detail, figures)


def _tradeoff_passes(tradeoff: StageResult[TradeoffResult]) -> dict[float, CoDesignIteration]:
    return pickle.loads(tradeoff.path(PASSES_FILE).read_bytes())


def codesign_stage(context: StageContext, directory: Path) -> StageOutput[CodesignResult]:
    """Fig. 1's loop (:func:`models.codesign.codesign.co_design`) from the pilot-tuned maneuver set.

    Its first pass is the trade-off's at the same stroke when both tune with the same
    budget (the same inputs: the trade-off computed it); the trade-off's pass at the next
    smaller stroke is where the loop ends when more room brings no gain.
    """
    config = context.config
    settings = config.codesign
    stroke = config.hexapod.stroke_m
    tradeoff = context.upstream["tradeoff"]
    if settings.choose_stroke:
        chosen = tradeoff.result.choice.chosen_stroke_m
        stroke = chosen if chosen is not None else max(settings.strokes_m)
    passes = _tradeoff_passes(tradeoff)
    first = passes.get(stroke) if settings.tradeoff_budget == settings.budget else None
    smaller = [s for s in passes if s < stroke]
    start = load_washout_parameters(context.upstream["washout"].path("washout.json"))
    result = co_design(config.aircraft, start, _records(context.upstream["flights"]),
                       baseline_geometry(config), stroke_m=stroke,
                       max_iterations=settings.max_iterations, tolerance=settings.tolerance,
                       k_slack=settings.k_slack,
                       settings=pass_settings(config, settings.budget),
                       cue_fidelity=bench_cue_fidelity(), first_pass=first,
                       smaller=passes[max(smaller)] if smaller else None,
                       progress=context.progress)
    save_washout_parameters(result.params, directory / "washout.json")
    save_geometry(result.geometry, directory / "geometry.json")
    record = CodesignResult.from_json({**result.to_dict(),
                                       "washout_parameters": parameters_to_mapping(result.params),
                                       "first_pass_reused": first is not None})
    detail = (f"{len(result.iterations)} pass(es), cost {record.iterations[-1].cost:.4g}, "
              f"k {result.k:.3f}, ended: {result.ended}"
              + (" (first pass: the trade-off's)" if first is not None else ""))
    return StageOutput(record, detail)


def baseline_fit_stage(context: StageContext,
                       directory: Path) -> StageOutput[BaselineFitResult]:
    """CW2 fitted to the final base against the co-designed set, on the same objective."""
    config = context.config
    codesign = context.upstream["codesign"]
    geometry = load_geometry(codesign.path("geometry.json"))
    tuned = load_washout_parameters(codesign.path("washout.json"))
    flights = _records(context.upstream["flights"])
    feasibility = feasibility_margin(geometry)
    objective = WorkspaceObjective(config.aircraft, flights, feasibility,
                                   flight_perception(flights, geometry.pilot_head_m))
    fit = fit_to_base(config.washout.initial, flights, feasibility)
    save_washout_parameters(fit.params, directory / "cw2_fitted.json")
    sets = {"tuned": tuned, "cw2_fitted": fit.params}
    evaluated = {name: objective.evaluate(params) for name, params in sets.items()}
    rows = {name: FitSet(cost=e["cost"], cost_j=e["cost_j"], perception_error=e["perception"],
                         margin=e["margin"],
                         cells={cell: j if math.isfinite(j) else None  # None: unstable loop
                                for cell, j in e["cells"].items()},
                         pilot=pilot_metrics(config.aircraft, sets[name]))
            for name, e in evaluated.items()}
    cells = list(rows["tuned"].cells)
    tuned_j, fitted_j = evaluated["tuned"]["cells"], evaluated["cw2_fitted"]["cells"]
    lower_j = [cell for cell in cells if tuned_j[cell] < fitted_j[cell]]
    # A cell whose real-flight pilot does not use the motion channel (W_SCC = 0): J cannot
    # depend on the washout there, so no set can be lower; it is reported as such (and
    # must come out equal, which checks the claim).
    motionless = {f"{axis} {task}" for (axis, task), w in objective.weights.items()
                  if w.W_SCC == 0.0}
    flat_j = [cell for cell in cells if cell in motionless and cell not in lower_j
              and math.isclose(tuned_j[cell], fitted_j[cell], rel_tol=1e-9)]
    tuned_p, fitted_p = rows["tuned"].perception_error, rows["cw2_fitted"].perception_error
    record = BaselineFitResult(**rows, fit_factor=fit.factor, fit_feasible=fit.feasible,
                               lower_j_cells=tuple(lower_j), flat_j_cells=tuple(flat_j),
                               cells_total=len(cells), lower_perception=tuned_p < fitted_p)
    detail = (f"tuned lower J in {len(lower_j)}/{len(cells)} cells"
              + (f" ({len(flat_j)} where the pilot ignores motion: J does not depend on the "
                 "washout)" if flat_j else "") + ", perception "
              f"{tuned_p:.3g} vs {fitted_p:.3g}")
    return StageOutput(record, detail)
