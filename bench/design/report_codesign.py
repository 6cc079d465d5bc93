"""The report's Fig. 1 loop sections: co-design iterations, stroke trade-off, fitted CW2,
and the finding on the paper's claim.

Each function takes a stage's record (:mod:`bench.design.results`) and returns an
HTML fragment; :mod:`bench.design.report` places them.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from typing import Any

from cuebench.bench.design.report_html import table
from cuebench.bench.design.results import (
    BaselineFitResult,
    CodesignResult,
    HexapodResult,
    ResponseDistance,
    Table1Row,
    TradeoffResult,
)

__all__ = [
    "PAPER_CLAIM",
    "base_dynamics_table",
    "baseline_fit_table",
    "codesign_table",
    "finding",
    "finding_cells",
    "tradeoff_table",
]

#: The paper's conclusion on the tuned washout (Advani, Hosman et al., Conclusions).
PAPER_CLAIM = ("by making a correct choice of the wash-out parameters the pilot's control "
               "behavior can be restored very closely to that in real flight")

#: The cells where the J-optimal set moves the pilot away from real flight, and the metric.
FINDING_CELLS = (("pitch", "disturbance", "pilot_distance", "U/E distance to real flight"),
                 ("roll", "maneuver", "std_error_gap_deg", "|σ_e − σ_e(real flight)| [deg]"))


def _num(value: Any, digits: int = 4) -> str:
    if isinstance(value, bool) or value is None:
        return html.escape(str(value))
    if isinstance(value, int | float):
        return f"{value:.{digits}g}" if math.isfinite(value) else "–"
    return html.escape(str(value))


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    return table(header, ([f"<td>{_num(v)}</td>" for v in row] for row in rows))


#: What ended the loop, in words (:data:`models.codesign.codesign.ENDINGS`).
_ENDINGS = {
    "filled": "the envelope fills the base (1 ≤ k ≤ 1 + slack)",
    "fitted stroke": "more room did not lower the cost: the last pass's base keeps its joints "
                     "on actuators of the stroke that its envelope fills (1 ≤ k ≤ 1 + slack)",
    "smaller stroke": "more room did not lower the cost: the design ends on the trade-off's "
                      "smaller stroke",
    "no gain": "more room did not lower the cost, and the trade-off has no smaller stroke",
    "iterations": "the last pass allowed, with k outside 1 … 1 + slack",
}


def codesign_table(codesign: CodesignResult) -> str:
    """One row per pass (and the stroke fit): cost, J̄, perception error, room, k on the
    whole stroke and in the usable workspace, the stroke, the base's lowest natural
    frequency and the binding constraint; what ended the loop."""
    rows = [["stroke fit" if it.fitted_stroke else i, it.cost, it.cost_j, it.perception_error,
             it.room, it.margin_tuned_base, it.k_before, it.k, it.k_usable, it.stroke_m,
             it.natural_frequency_hz, it.binding or "workspace",
             it.margin_optimised_base, it.peak_force_n, it.rejected_geometries, it.cpu_s]
            for i, it in enumerate(codesign.iterations)]
    table = _table(["pass", "cost", "J̄", "perception error", "room", "margin (tuned base)",
                    "k before", "k (optimised base)", "usable k", "stroke [m]",
                    "lowest natural frequency [Hz]",
                    "binding", "margin (optimised base)", "peak force [N]",
                    "bases the bench refused", "CPU [s]"], rows)
    ended = _ENDINGS.get(codesign.ended, codesign.ended)
    note = (f"<p>Ended: {html.escape(ended)}; final k = {_num(codesign.k)} on the whole "
            f"stroke, {_num(codesign.k_usable)} in the usable workspace (band 1 … "
            f"{_num(1.0 + codesign.k_slack)}), final washout's feasibility margin on the "
            f"final base = {_num(codesign.final_margin)}, stroke "
            f"{_num(codesign.stroke_m)} m; first pass: "
            f"{'the stroke trade-off' + chr(39) + 's' if codesign.first_pass_reused else 'its own'}"
            ".</p>")
    params = _table(["parameter", "value (SI)"], sorted(codesign.final_tuning.values.items()))
    return table + note + "<h3>Final washout parameters</h3>" + params


def tradeoff_table(tradeoff: TradeoffResult) -> str:
    """Per stroke the co-designed washout and base (cost, perception error, k, natural
    frequency, peak actuator force and power), then per cell σ_e, ω_c, φ_m, U/E distance."""
    designs = _table(["stroke [m]", "cost", "J̄", "perception error", "feasible", "k",
                      "lowest natural frequency [Hz]", "peak force [N]", "peak power [W]",
                      "binding", "smaller strokes' washouts here (cost)"],
                     [[row.stroke_m, row.cost, row.cost_j, row.perception_error, row.feasible,
                       row.k, row.natural_frequency_hz, row.peak_force_n, row.peak_power_w,
                       row.binding or "workspace",
                       ", ".join(f"{s} m: {_num(c)}" for s, c in row.carried.items()) or "–"]
                      for row in tradeoff.rows])
    body = []
    for row in tradeoff.rows:
        for cell, metrics in sorted(row.pilot.items()):
            body.append([row.stroke_m, cell, metrics.std_error_deg, metrics.crossover_rad_s,
                         metrics.phase_margin_deg, metrics.pilot_distance])
    pilot = _table(["stroke [m]", "cell", "σ_e [deg]", "ω_c [rad/s]", "φ_m [deg]",
                    "U/E distance"], body)
    choice = tradeoff.choice
    return designs + (f"<p>Chosen stroke (the knee: the smallest within "
                      f"{_num(100 * choice.tolerance)} % of the best cost): "
                      f"{_num(choice.chosen_stroke_m)} m (used by the design: "
                      f"{choice.used}).</p>") + pilot


def base_dynamics_table(hexapod: HexapodResult) -> str:
    """The start and the optimised base's natural frequencies (model and bench), the
    lowest over the envelope, the conditioning, and the constraint that binds."""
    rows = []
    for name, base in hexapod.dynamics.items():
        bench = base.bench_modes_hz or (None,) * len(base.modes_hz)
        for index, (f, zeta, motion, measured) in enumerate(zip(
                base.modes_hz, base.damping_ratios, base.motions, bench, strict=True)):
            rows.append([name if index == 0 else "", index + 1, motion, f, measured, zeta,
                         base.lowest_over_envelope_hz if index == 0 else None,
                         base.max_condition if index == 0 else None])
    if not rows:
        return ""
    margins = ", ".join(f"{html.escape(k)} {_num(v, 3)}"
                        for k, v in hexapod.constraint_margins.items()) or "–"
    return ("<h3>The bases' dynamics</h3>"
            + _table(["base", "mode", "motion", "model [Hz]", "bench [Hz]", "damping ratio",
                      "lowest over the envelope [Hz]", "worst condition number"], rows)
            + f"<p>Binding constraint of the optimised base: "
              f"{html.escape(hexapod.binding or 'none (the workspace limits k)')}; "
              f"margins: {margins}. Model: models.base_dynamics (M⁻¹JᵀKJ); bench: the "
              "natural frequencies identified from its multisine response.</p>")


def baseline_fit_table(fit: BaselineFitResult) -> str:
    """J per cell, perception error and pilot metrics of the tuned set and fitted CW2."""
    tuned, fitted = fit.tuned, fit.cw2_fitted
    rows = [[cell, tuned.cells[cell], fitted.cells[cell],
             tuned.pilot[cell].pilot_distance, fitted.pilot[cell].pilot_distance,
             tuned.pilot[cell].std_error_deg, fitted.pilot[cell].std_error_deg]
            for cell in tuned.cells]
    rows.append(["perception error", tuned.perception_error, fitted.perception_error,
                 None, None, None, None])
    return (_table(["cell", "J tuned", "J CW2 fitted", "U/E dist. tuned", "U/E dist. CW2 fitted",
                    "σ_e tuned [deg]", "σ_e CW2 fitted [deg]"], rows)
            + f"<p>CW2 gains scaled by {_num(fit.fit_factor)} to fit the base "
              f"(feasible: {fit.fit_feasible}).</p>"
            + (f"<p>J does not depend on the washout in {html.escape(', '.join(flat))}: "
               "the real-flight pilot does not use the motion channel there (W_SCC = 0), so "
               "no washout can lower it; the two sets' J are equal there.</p>"
               if (flat := fit.flat_j_cells) else ""))


def finding_cells(table1: Sequence[Table1Row]) -> list[dict[str, Any]]:
    """The two finding cells with the J-optimal set's and CW2's value (Table 1 rows)."""
    found = []
    for axis, task, key, label in FINDING_CELLS:
        values = {row.feedback: getattr(row, key) for row in table1
                  if row.axis == axis and row.task == task}
        values = {name: v.distance if isinstance(v, ResponseDistance) else v
                  for name, v in values.items()}
        if "optimal" in values and "cw2" in values:
            optimal, cw2 = values["optimal"], values["cw2"]
            found.append({"axis": axis, "task": task, "metric": label, "optimal": optimal,
                          "cw2": cw2, "further": bool(optimal is not None and cw2 is not None
                                                      and optimal > cw2)})
    return found


def finding(table1: Sequence[Table1Row]) -> str | None:
    """The finding beside the paper's claim, measured on this design's Table 1."""
    cells = finding_cells(table1)
    if not cells:
        return None
    rows = [[f"{c['axis']} {c['task']}", c["metric"], c["optimal"], c["cw2"], c["further"]]
            for c in cells]
    return (f"<p>The paper: “{html.escape(PAPER_CLAIM)}”. Measured: the J-optimal set "
            "(the paper's J with the real-flight pilot weights) moves the pilot further from "
            "real flight than CW2 in these cells:</p>"
            + _table(["cell", "metric", "J-optimal set", "CW2", "further than CW2"], rows))
