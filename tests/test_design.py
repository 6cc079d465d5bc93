"""The whole integrated design, end to end, on reduced configurations."""

import dataclasses
import json
import math
import shutil
from pathlib import Path

import pytest
from conftest import assert_readable, render_report
from cuebench.bench.design.cli import main
from cuebench.bench.design.config import DATA_DIR, load_design_config, quick_config
from cuebench.bench.design.report import report_references
from cuebench.bench.design.results import DesignResults
from cuebench.models.geometry import load_geometry
from cuebench.models.trajectory_feasibility import DEFAULT_STROKE_MARGIN_FRACTION
from cuebench.models.workspace import workspace_objective
from cuebench.pilot.parameter_files import parameters_to_mapping
from cuebench.washout.envelope import load_envelope
from cuebench.washout.pose import POSE_DOFS

STAGES = ("pilot", "washout", "flights", "tradeoff", "codesign", "trajectories", "envelope",
          "hexapod", "baseline_fit", "verification", "faults", "loads", "feedback")
#: The stages whose inputs hold no cueing algorithm: an MPC design reuses them.
CLASSICAL = ("pilot", "washout", "flights", "tradeoff", "codesign", "baseline_fit")


def _results(out: Path) -> DesignResults:
    """The typed results a run wrote (the JSON round trip included)."""
    saved = json.loads((out / "results.json").read_text())
    results = DesignResults.from_json(saved)
    assert results.to_json() == saved
    return results


def test_every_stage_runs_and_results_hold_every_number(quick_design):
    status, out = quick_design.status, quick_design.out
    results = _results(out)
    assert [row.name for row in results.stages] == list(STAGES)
    assert {row.name: row.status for row in results.stages} == dict.fromkeys(
        STAGES, "computed"
    ), results.stages
    # The exit status is the verdict's: the quick design's small optimiser budget leaves
    # k < 1, so it fails its checks (exit 1) and the verdict names them.
    verdict = results.verdict
    assert status == (0 if verdict.passed else 1)
    assert verdict.failed == tuple(c.name for c in verdict.checks if not c.passed)
    assert "hexapod.objective" in [c.name for c in verdict.checks]
    assert results.provenance.config_digest and results.provenance.cuebench_version
    # Table 1: eight real-flight rows next to the paper, and the simulator rows.
    real = [row for row in results.table1 if row.feedback in ("visual", "visual-motion")]
    assert len(real) == 8 and all(row.paper for row in real)
    # Table 2: a semi-axis per DOF next to the paper's.
    envelope = results.envelope
    assert set(envelope.semi_axes) == set(POSE_DOFS) == set(envelope.paper)
    assert all(value > 0 for value in envelope.semi_axes.values())
    # The hexapod stage reports both objectives; the optimiser starts from the baseline.
    hexapod = results.hexapod
    assert hexapod.optimised_objective >= hexapod.baseline_objective > 0
    # The verdict's hexapod.fills is the final base's usable k (its stroke less 10 % at
    # each end, or the safety system's 12 mm where that is more), by hand here; a fitted
    # stroke is shorter than the layout's 0.2 m.
    assert results.codesign.layout_stroke_m == pytest.approx(0.2)
    assert hexapod.stroke_m == pytest.approx(results.codesign.stroke_m)
    assert (hexapod.stroke_m < 0.2) == (results.codesign.ended == "fitted stroke")
    final = load_geometry(out / "geometry.json")
    safety = load_design_config().faults.safety
    assert final.min_stroke_reserve_m == safety.leg_length_margin_m \
        + safety.tracking_error_limit_m == pytest.approx(0.012)
    reserve = max(DEFAULT_STROKE_MARGIN_FRACTION * final.stroke_m, 0.012)
    usable = final.replace(min_stroke_reserve_m=0.0,
                           leg_min_length_m=final.leg_min_length_m + reserve,
                           leg_max_length_m=final.leg_max_length_m - reserve)
    envelope = load_envelope(next((out / ".cache").glob("envelope-*/envelope.json")))
    fills = next(c for c in verdict.checks if c.name == "hexapod.fills")
    assert fills.value == hexapod.usable_objective == results.codesign.k_usable
    assert fills.passed == (fills.value <= 1.0 + results.codesign.k_slack)
    assert workspace_objective(usable, envelope).objective == pytest.approx(fills.value,
                                                                            rel=1e-12)
    flights = [row.maneuver for row in results.flights.flights]
    assert len(flights) == 2 and all(row.duration_s <= 8.0 for row in results.flights.flights)
    runs, scenarios = results.verification.runs, results.faults.scenarios
    assert [row.flight for row in runs] == flights
    assert len(scenarios) == 2  # runaway on leg 1 at the two phases, guarded
    # Fig. 1's loop: at most the configured passes, each recorded; the final pair's k is the
    # hexapod stage's k on the final envelope; the bench runs the washout's own command.
    codesign = results.codesign
    passes = [it for it in codesign.iterations if not it.fitted_stroke]
    assert 1 <= len(passes) <= 2 and len(codesign.iterations) - len(passes) <= 1
    assert codesign.k == pytest.approx(hexapod.optimised_objective, rel=1e-3)
    assert {row.trajectory_scale for row in (*runs, *scenarios)} == {1.0}
    assert [row.stroke_m for row in results.tradeoff.rows] == [0.2, 0.3]
    assert results.baseline_fit.cells_total == 4
    for artefact in ("geometry.json", "washout.json", *(f"trajectories/{f}.csv" for f in flights)):
        assert (out / artefact).is_file(), artefact
    feedback = results.feedback
    assert feedback.iterations_run == 1 and len(feedback.iterations[0].rows) == 4
    assert isinstance(feedback.holds, bool)
    omct = feedback.iterations[0].omct["tests"]["pitch-pitch"]
    # At 1 rad/s the bench follows the washout: the motion system is near unity.
    assert omct["chain"]["gain"][0] == pytest.approx(omct["filter"]["gain"][0], rel=0.05)


def test_every_image_and_link_of_the_report_resolves(quick_design):
    out = quick_design.out
    targets = report_references(out / "index.html")
    images = [t for t in targets if t.endswith(".png")]
    recordings = [t for t in targets if t.endswith(".rrd")]
    assert len(images) >= 5 and len(recordings) >= 3
    for target in targets:
        assert (out / target).is_file(), target


def test_the_real_report_is_readable_in_a_browser(quick_design):
    out = quick_design.out
    measured = render_report(out / "index.html")
    assert_readable(measured)
    assert len(measured["images"]) >= 5


def test_rerun_is_cached_and_one_setting_redoes_only_its_dependants(quick_design, tmp_path):
    out = tmp_path / "design"
    shutil.copytree(quick_design.out, out)
    mapping = parameters_to_mapping(quick_config(load_design_config()))
    mapping["faults"]["legs"] = [4]
    changed = tmp_path / "changed.json"
    changed.write_text(json.dumps(mapping))
    status = main(["design", "--config", str(changed), "-o", str(out), "--quiet"])
    results = _results(out)
    assert status == (0 if results.verdict.passed else 1)
    status = {row.name: row.status for row in results.stages}
    assert status.pop("faults") == "computed"
    assert set(status.values()) == {"cached"}


def _smallest_budgets(config):
    """``config`` with the smallest budgets that still run every stage: one stroke (the
    co-design's first pass is the trade-off's, and the only one), one optimiser
    generation of two, a two-point washout grid and 1 s verification runs."""
    replace = dataclasses.replace
    return replace(
        config,
        washout=replace(config.washout, grid_points=2),
        hexapod=replace(config.hexapod, max_iterations=1, population=2),
        codesign=replace(config.codesign, max_iterations=1, optimiser_iterations=1,
                         population=2, strokes_m=config.codesign.strokes_m[:1]),
        bench=replace(config.bench, verify_duration_s=1.0),
    )


@pytest.mark.long
def test_second_aircraft_runs_end_to_end(tmp_path):
    """Every stage runs for another aircraft (its budgets do not matter here: the smallest
    ones that run every stage)."""
    config = _smallest_budgets(quick_config(load_design_config(DATA_DIR / "c172p_design.toml"),
                                            ("bank_and_turn",)))
    config_file = tmp_path / "c172p.json"
    config_file.write_text(json.dumps(parameters_to_mapping(config)))
    status = main(["design", "--config", str(config_file), "-o", str(tmp_path / "out"), "--quiet"])
    results = _results(tmp_path / "out")
    assert {row.name: row.status for row in results.stages} == dict.fromkeys(
        STAGES, "computed"
    ), results.stages
    assert status == (0 if results.verdict.passed else 1)
    assert results.aircraft == "c172p"
    assert all(row.paper is None for row in results.table1)  # no published values
    assert results.envelope.paper is None
    assert all(math.isfinite(v) for v in results.envelope.semi_axes.values())


def test_mpc_design_runs_end_to_end_with_the_comparison_and_its_checks(quick_design, tmp_path):
    """``washout.algorithm = "mpc"``: the MPC cues the flights, the comparison and its
    checks are in the results, and the feedback step measures the chain through the MPC
    (not re-tuned) and checks the pilot with it. The quick design's stages that do not
    depend on the cueing algorithm are reused from its cache; every other stage runs."""
    config = quick_config(load_design_config())
    mapping = parameters_to_mapping(config)
    mapping["washout"]["algorithm"] = "mpc"
    config_file = tmp_path / "wf_mpc.json"
    config_file.write_text(json.dumps(mapping))
    shutil.copytree(quick_design.out, tmp_path / "out")
    status = main(["design", "--config", str(config_file), "-o", str(tmp_path / "out"),
                   "--quiet"])
    results = _results(tmp_path / "out")
    statuses = {row.name: row.status for row in results.stages}
    assert statuses == {name: "cached" if name in CLASSICAL else "computed"
                        for name in STAGES}
    assert status == (0 if results.verdict.passed else 1)
    feedback = results.feedback
    assert feedback.algorithm == "mpc" and feedback.iterations_run == 1
    assert feedback.iterations[0].mpc == config.washout.mpc.name
    assert feedback.holds == all(row.holds for row in feedback.iterations[0].rows)
    comparison = results.trajectories.cueing_comparison
    classical, mpc = (comparison.algorithms[k] for k in ("classical", "mpc"))
    assert mpc.params == config.washout.mpc.name
    reduction = 1.0 - mpc.perception_error_total / classical.perception_error_total
    assert math.isclose(comparison.total_error_reduction, reduction, rel_tol=1e-12)
    checks = {c.name: c for c in results.verdict.checks}
    assert checks["feedback.holds"].passed == feedback.holds
    assert "stage.feedback" not in results.verdict.failed
    assert math.isclose(checks["cueing.error_reduction"].value, reduction, rel_tol=1e-12)
    assert checks["cueing.fallbacks"].value == mpc.fallbacks
    assert checks["cueing.correlation"].passed == all(
        comparison.correlation_at_least_classical.values())
    # The envelope stage's k is the one the MPC was held to reach (the trajectories read back
    # from their CSV files; 1e-6 covers the text round trip).
    held = results.trajectories.mpc_envelope
    assert math.isclose(results.hexapod.optimised_objective, held.objective, rel_tol=1e-6)
    assert held.rounds[-1].objective == held.objective
    page = (tmp_path / "out" / "index.html").read_text()
    assert "Cueing: the MPC against the co-designed washout" in page
    assert "Feedback step: measured motion system in the pilot loop" in page
