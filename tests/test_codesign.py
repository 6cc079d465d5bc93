"""Fig. 1's co-design loop: its stopping rule, the stroke choice, and full scale by default."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import flight_subset
from cuebench.bench.design.codesign_stages import choose_stroke
from cuebench.bench.design.config import DATA_DIR, load_design_config
from cuebench.bench.design.results import (
    SCHEMA_VERSION,
    BaselineFitResult,
    DesignResults,
    FaultRow,
    FaultsResult,
    FitSet,
    FlightRow,
    FlightsResult,
    StageRow,
    TradeoffRow,
)
from cuebench.bench.design.verdict import design_verdict
from cuebench.models.codesign.codesign import (
    CODESIGN_TOLERANCE,
    DEFAULT_K_SLACK,
    GEOMETRY_CANDIDATES,
    PassSettings,
    co_design,
    codesign_ending,
    next_room,
    room_margin,
)
from cuebench.models.geometry import BASELINE_PATH, load_geometry
from cuebench.models.trajectory_feasibility import (
    DEFAULT_STROKE_MARGIN_FRACTION,
    feasibility_margin,
    usable_objective,
)
from cuebench.models.workspace import workspace_objective
from cuebench.pilot.aircraft import load_aircraft
from cuebench.pilot.flight_file import read_flight_file
from cuebench.pilot.validation import InputError
from cuebench.washout.washout_parameters import WRIGHT_FLYER_OPTIMAL_PATH, load_washout_parameters


def _pass(k, cost):
    return SimpleNamespace(k_usable=k, tuning=SimpleNamespace(cost=cost))


def test_loop_ends_only_when_the_envelope_fills_the_base():
    assert DEFAULT_K_SLACK == 0.15 and CODESIGN_TOLERANCE == 0.01
    assert codesign_ending([_pass(1.0, 2.0)]) == "filled"
    assert codesign_ending([_pass(1.15, 2.0)]) == "filled"
    assert codesign_ending([_pass(2.0, 3.0), _pass(1.05, 3.0)]) == "filled"  # room used
    assert codesign_ending([_pass(0.999, 2.0)]) is None      # too small: less room next
    assert codesign_ending([_pass(float("nan"), 2.0)]) is None
    assert codesign_ending([_pass(1.16, 2.0)]) is None       # too large: more room next
    assert codesign_ending([_pass(2.31, 2.0)], k_slack=2.0) == "filled"


def test_more_room_that_does_not_lower_the_cost_ends_on_a_smaller_stroke():
    """k above the band twice running: the second pass had the room; a cost gain below
    1 % (or none, or no finite cost) ends the loop, 1 % or more goes on."""
    assert codesign_ending([_pass(2.3, 2.0), _pass(2.2, 2.0 * 0.991)]) == "smaller stroke"
    assert codesign_ending([_pass(2.3, 2.0), _pass(2.2, 2.1)]) == "smaller stroke"
    assert codesign_ending([_pass(2.3, 2.0), _pass(2.2, float("nan"))]) == "smaller stroke"
    assert codesign_ending([_pass(2.3, 2.0), _pass(2.2, 2.0 * 0.989)]) is None
    assert codesign_ending([_pass(2.3, float("inf")), _pass(2.2, 2.0)]) is None
    assert codesign_ending([_pass(0.8, 2.0), _pass(1.3, 2.0)]) is None  # room was taken


def test_room_follows_k_then_bisects_between_a_shortfall_and_a_surplus():
    """room·k while only one side is known; the geometric mean of the nearest rooms that
    gave k < 1 and k > 1 + slack once both are (the quick design's 0.77 → k 3.2)."""
    room = SimpleNamespace
    assert next_room([room(room=1.0, k_usable=0.765)]) == pytest.approx(0.765)
    assert next_room([room(room=1.0, k_usable=2.0)]) == 1.0
    assert next_room([room(room=0.5, k_usable=1.5)]) == pytest.approx(0.75)
    passes = [room(room=1.0, k_usable=0.765), room(room=0.765, k_usable=3.2)]
    assert next_room(passes) == pytest.approx((1.0 * 0.765) ** 0.5)
    passes.append(room(room=0.875, k_usable=0.95))  # still short: the upper bound comes down
    assert next_room(passes) == pytest.approx((0.875 * 0.765) ** 0.5)
    assert next_room([room(room=0.8, k_usable=float("nan"))]) == 0.8


def test_room_scales_the_usable_stroke():
    assert room_margin(0.1, 1.0) == pytest.approx(0.1)
    for room in (0.25, 0.5, 0.9):
        margin = room_margin(0.1, room)
        assert 1.0 - 2.0 * margin == pytest.approx(room * (1.0 - 2.0 * 0.1))
    with pytest.raises(InputError, match="room"):
        room_margin(0.1, 0.0)


def _stroke(stroke_m, cost, feasible):
    return TradeoffRow(stroke_m, cost, 1.0, feasible, cost, 0.1, {}, {})


def test_stroke_choice_is_the_smallest_feasible_stroke_within_tolerance_of_the_best():
    rows = [_stroke(0.2, 1.0, False), _stroke(0.3, 2.1, True), _stroke(0.45, 2.04, True),
            _stroke(0.6, 2.0, True)]
    assert choose_stroke(rows, 0.05) == pytest.approx(0.3)   # 2.1 <= 2.0 * 1.05
    assert choose_stroke(rows, 0.03) == pytest.approx(0.45)  # 2.04 <= 2.06 < 2.1
    assert choose_stroke(rows, 0.0) == pytest.approx(0.6)
    assert choose_stroke([_stroke(0.2, 1.0, False)], 0.05) is None


@pytest.mark.parametrize("name", ["wright_flyer_design.toml", "c172p_design.toml"])
def test_no_trajectory_scaling_in_the_default_path(name):
    assert load_design_config(DATA_DIR / name).bench.scale_to_workspace is False


def _ran(**records):
    """Results of one verification stage that ran, with ``records`` (stage name → record)."""
    return DesignResults(SCHEMA_VERSION, "t", "wright_flyer",
                         (StageRow("verification", "computed"),), **records)


def _fit(lower, flat, total, tuned_perception, fitted_perception):
    """The baseline-fit record with the cells where J is lower and flat."""
    def fit_set(perception):
        return FitSet(1.0, 1.0, perception, 0.1, {}, {})

    return BaselineFitResult(fit_set(tuned_perception), fit_set(fitted_perception), 0.5, True,
                             tuple(lower), tuple(flat), total,
                             tuned_perception < fitted_perception)


def test_verdict_fails_when_the_diagnostic_scaling_is_used_or_a_fitted_cw2_wins():
    config = load_design_config()
    scaled = dataclasses.replace(config, bench=dataclasses.replace(config.bench,
                                                                   scale_to_workspace=True))
    on = design_verdict(_ran(config=scaled))
    off = design_verdict(_ran(config=config))
    assert on.failed == ("bench.scale_to_workspace",) and off.passed
    verdict = design_verdict(_ran(baseline_fit=_fit(["pitch disturbance"], [], 2, 0.5, 0.4)))
    assert verdict.failed == ("baseline_fit.lower_j", "baseline_fit.lower_perception")


@pytest.mark.parametrize(("lower", "flat", "passed"), [
    (["pitch disturbance", "roll disturbance"], ["pitch maneuver", "roll maneuver"], True),
    (["pitch disturbance", "roll disturbance"], ["pitch maneuver"], False),
    ([], ["pitch disturbance", "roll disturbance", "pitch maneuver", "roll maneuver"], False),
])
def test_cells_where_the_pilot_ignores_motion_are_flat_not_lower(lower, flat, passed):
    """A cell whose pilot has W_SCC = 0 has a J no washout changes: it counts as flat, and
    the tuned set must be lower in every other cell (at least one)."""
    verdict = design_verdict(_ran(baseline_fit=_fit(lower, flat, 4, 0.4, 0.5)))
    assert ("baseline_fit.lower_j" not in verdict.failed) is passed


def test_verdict_needs_fault_phases_from_two_flights():
    flights = FlightsResult((FlightRow("a", "a.csv", 1.0), FlightRow("b", "b.csv", 1.0)))

    def scenario(trajectory):
        return FaultRow("s", True, "runaway", 0, 1.0, "pass", trajectory, "", "fast", True)

    results = _ran(flights=flights, faults=FaultsResult((scenario("a"), scenario("a"))))
    assert design_verdict(results).failed == ("faults.phase_flights",)
    results = dataclasses.replace(results, faults=FaultsResult((scenario("a"), scenario("b"))))
    assert design_verdict(results).passed


@pytest.mark.long
@pytest.mark.parametrize("accept", [False, True])
def test_geometry_step_keeps_the_base_when_no_optimised_base_can_give_the_cues(
        wright_flyer_flight_dir, tmp_path, accept):
    """A cue fidelity that fails on every base but the start one: the loop stays on the
    start base and counts every candidate it passed over; one that holds everywhere: the
    loop takes the optimised base whenever it holds more of the envelope. Either way the
    pass's base holds its envelope ~2× over: its joints or the start base's, whichever
    need less, get the shortest stroke that the envelope fills, a usable k of 1.075 (the
    band's middle) by an independent evaluation."""
    flight_subset(wright_flyer_flight_dir, ["bank_and_turn"], tmp_path)
    flights = [read_flight_file(p) for p in sorted(tmp_path.glob("*.csv"))]
    start = load_geometry(BASELINE_PATH)
    calls = []

    def fidelity(geometry):
        calls.append(geometry)
        same = np.allclose(geometry.base_joints_m, start.base_joints_m) and np.allclose(
            geometry.platform_joints_m, start.platform_joints_m)
        return lambda trajectories: 1.0 if (accept or same) else -1.0

    result = co_design(load_aircraft(None), load_washout_parameters(WRIGHT_FLYER_OPTIMAL_PATH),
                       flights, start, max_iterations=1, cue_fidelity=fidelity,
                       settings=PassSettings(budget="quick", optimiser_iterations=4,
                                             population=4))
    iteration = result.iterations[0]
    if accept:
        assert iteration.rejected_geometries == 0
        assert iteration.k >= iteration.k_before
    else:
        assert iteration.rejected_geometries >= 1
        assert iteration.rejected_geometries <= GEOMETRY_CANDIDATES
        # The start base as the fidelity above judges it (np.allclose's tolerances): the
        # search's own copy of it differs by rounding, and so does its k (2.4e-7 measured).
        np.testing.assert_allclose(iteration.k, iteration.k_before, rtol=1e-6)
        np.testing.assert_allclose(iteration.geometry.base_joints_m, start.base_joints_m,
                                   rtol=1e-5, atol=1e-8)
        np.testing.assert_allclose(iteration.geometry.platform_joints_m, start.platform_joints_m,
                                   rtol=1e-5, atol=1e-8)
    # The fitted stroke: the pass's base and washout, shorter actuators.
    assert iteration.k_usable > 1.0 + result.k_slack
    assert result.ended == "fitted stroke" and result.converged
    fitted = result.iterations[-1]
    assert fitted.fitted_stroke and fitted.tuning is iteration.tuning
    # The joints of the pass's base or of the start base, whichever fill a shorter stroke.
    joints = [g for g in (iteration.geometry, start)
              if np.array_equal(g.base_joints_m, result.geometry.base_joints_m)
              and np.array_equal(g.platform_joints_m, result.geometry.platform_joints_m)]
    assert len(joints) == 1
    assert result.geometry.stroke_m < iteration.geometry.stroke_m
    for other in (iteration.geometry, start):
        shorter = other.with_stroke(0.99 * result.geometry.stroke_m)
        assert usable_objective(shorter, iteration.envelope) < 1.075
    assert result.layout_stroke_m == iteration.geometry.stroke_m
    # Usable k by hand: the fitted base's legs with 10 % of the stroke off each end.
    reserve = DEFAULT_STROKE_MARGIN_FRACTION * result.geometry.stroke_m
    usable = result.geometry.replace(
        leg_min_length_m=result.geometry.leg_min_length_m + reserve,
        leg_max_length_m=result.geometry.leg_max_length_m - reserve)
    k = workspace_objective(usable, iteration.envelope).objective
    np.testing.assert_allclose([result.k_usable, k], 1.075, atol=1e-3)  # brentq's xtol 1e-5 m
    assert result.k == workspace_objective(result.geometry, iteration.envelope).objective
    margin = feasibility_margin(result.geometry, DEFAULT_STROKE_MARGIN_FRACTION)(
        iteration.trajectories)
    assert margin >= 0.0 and margin == pytest.approx(result.final_margin, abs=1e-12)
