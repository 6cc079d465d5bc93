"""The fault-scenario suite: every fault type × every leg × two phases of Wright Flyer flights.

The five Wright Flyer flight files are flown in JSBSim by the pilot model
(:func:`pilot.flight_generation.generate_flights`) and put through the washout; for each
leg the campaign picks the moment where that leg travels furthest within one run (``fast``)
and where it is furthest from neutral (``far``, a runaway that retracts). Each
scenario runs 3 s around the fault on the bench with the safety system, and 6 s without it.
The system-level failure modes (a failed length transducer, the loss of supply to every leg,
two simultaneous faults) run 3 s with the safety system and 3 s without it. With the safety
system each ends in its safe state (:func:`expected_state`): a park, or a hold where a leg
cannot be moved (a valve at its null, a transducer the pose sensor contradicts).

Geometry: the shipped optimised Wright Flyer base (``models/data/wright_flyer_optimised.json``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import expected_safe_state
from cuebench.bench.campaign import run_scenario
from cuebench.bench.fault_phases import scenario_matrix
from cuebench.bench.fault_scenario import CHECKS, CampaignSettings
from cuebench.bench.faults import LEG_FAULT_TYPES, SENSOR_MODES, Fault, faulted_legs
from cuebench.bench.scenario import Hook
from cuebench.models import OPTIMISED_PATH, load_geometry
from numpy.testing import assert_allclose

GEOMETRY = load_geometry(OPTIMISED_PATH)
SETTINGS = CampaignSettings()
LIMITS = SETTINGS.limits
RATING_N = GEOMETRY.actuator_force_rating_n


@pytest.fixture(scope="module")
def trajectories(wright_flyer_trajectories):
    return wright_flyer_trajectories


def _scenarios(trajectories, fault_type, leg, phase):
    matrix = scenario_matrix(GEOMETRY, trajectories, [fault_type], [leg], SETTINGS)
    return [s for s in matrix if s.phase.name == phase]  # guarded, then unguarded


@pytest.mark.parametrize("phase", ["fast", "far"])
@pytest.mark.parametrize("leg", range(6))
@pytest.mark.parametrize("fault_type", LEG_FAULT_TYPES[:3])
def test_fault_is_caught_and_brought_to_its_safe_state_and_unchecked_exceeds_a_limit(
        trajectories, fault_type, leg, phase):
    guarded, unguarded = _scenarios(trajectories, fault_type, leg, phase)
    assert guarded.safety_enabled and not unguarded.safety_enabled
    result = run_scenario(guarded, GEOMETRY, trajectories, SETTINGS)
    assert result.error is None, result.error
    checks = dict(result.checks)
    assert tuple(checks) == CHECKS
    summary = {k: v for k, v in result.to_dict().items() if k.startswith(("peak", "det"))}

    # Detection within the latency bound, on the faulted leg.
    assert result.detected_s is not None, summary
    bound = 0.15 if fault_type == "runaway" else 0.5
    assert LIMITS.latency_bound_s(fault_type) == bound
    assert result.detected_s - result.manifest_s <= bound, summary
    assert result.isolated_leg == leg, summary
    # Loads in all members: servo force within the rating, cushion and joints within the
    # cushion's design load (2 × rating).
    assert result.peak_servo_force_n <= RATING_N * (1 + 1e-6), summary
    assert result.peak_cushion_force_n <= 2.0 * RATING_N, summary
    assert max(result.peak_base_reaction_n, result.peak_platform_reaction_n) <= 2.0 * RATING_N
    # The pilot's head: below 1 g (5 Hz low-pass), and no uncommanded motion beyond 12 mm.
    assert result.peak_head_acceleration_m_s2 <= 9.80665, summary
    assert result.peak_uncommanded_motion_m <= 0.012, summary
    # No leg beyond its mechanical stops (the end of the stroke plus the cushion travel).
    assert GEOMETRY.leg_min_length_m - 0.01 <= result.min_leg_length_m, summary
    assert result.max_leg_length_m <= GEOMETRY.leg_max_length_m + 0.01, summary
    # No NaN, and at rest in its safe state at the end: a lock (valve-0) holds.
    assert all(math.isfinite(v) for k, v in summary.items() if k.startswith("peak"))
    assert checks["finite"] and checks["safe_state"], checks
    assert result.safe_state == expected_safe_state(guarded.fault), summary
    assert result.passed

    # Without the safety system the same fault exceeds a limit: the checks can fail.
    unchecked = run_scenario(unguarded, GEOMETRY, trajectories, SETTINGS)
    assert unchecked.error is None, unchecked.error
    assert unchecked.detected_s is None and not dict(unchecked.checks)["safe_state"]
    assert unchecked.exceeded, unchecked.to_dict()
    assert unchecked.peak_uncommanded_motion_m > LIMITS.uncommanded_motion_m
    assert not unchecked.passed


def test_matrix_is_every_type_leg_and_two_phases(trajectories):
    matrix = scenario_matrix(GEOMETRY, trajectories, LEG_FAULT_TYPES[:3], settings=SETTINGS)
    guarded = [s for s in matrix if s.safety_enabled]
    assert len(guarded) == 3 * 6 * 2 == 36
    assert len(matrix) == 72
    # The phases are moments of the Wright Flyer flights, inside each trajectory.
    for scenario in matrix:
        t = trajectories[scenario.phase.trajectory].t_s
        assert t[0] <= scenario.start_s and scenario.start_s + SETTINGS.duration_s <= t[-1]
    assert all(s.phase.trajectory in trajectories for s in matrix)
    assert np.all([s.fault.time_s == SETTINGS.lead_s for s in matrix])


# ---------------------------------------------------------------------------------------
# System-level failure modes: a failed length transducer, the loss of supply to every leg
# (the emergency stop), and two simultaneous single-leg faults. Short runs: 3 s with the
# safety system and 3 s without it.

SHORT = CampaignSettings(unguarded_duration_s=3.0)


class _Events(Hook):
    """Keeps the bench's events of the run."""

    events: tuple = ()

    def finish(self, physics, error):
        self.events = tuple(physics.events)


def _run_pair(trajectories, scenarios):
    """Run the guarded and the unguarded scenario; check both; return the guarded result."""
    guarded, unguarded = scenarios
    assert guarded.safety_enabled and not unguarded.safety_enabled
    events = _Events()
    result = run_scenario(guarded, GEOMETRY, trajectories, SHORT, extra_hooks=[events])
    assert result.error is None, result.error
    summary = {k: v for k, v in result.to_dict().items() if k.startswith(("peak", "det"))}
    # Contained: detected within the bound, every load, the head and the stops within
    # their limits, no NaN, and in its safe state at the end (parked, settled on the
    # cushions, or held).
    assert result.detected_s is not None, summary
    bound = LIMITS.fault_latency_bound_s(guarded.fault)
    assert result.detected_s - result.manifest_s <= bound, summary
    assert result.peak_servo_force_n <= RATING_N * (1 + 1e-6), summary
    assert result.peak_cushion_force_n <= 2.0 * RATING_N, summary
    assert max(result.peak_base_reaction_n, result.peak_platform_reaction_n) <= 2.0 * RATING_N
    assert result.peak_head_acceleration_m_s2 <= 9.80665, summary
    assert result.peak_uncommanded_motion_m <= 0.012, summary
    assert all(ok for _, ok in result.checks), result.checks
    assert result.safe_state == expected_safe_state(guarded.fault), summary
    assert result.passed
    # Unchecked, the same fault exceeds a physical limit.
    unchecked = run_scenario(unguarded, GEOMETRY, trajectories, SHORT)
    assert unchecked.error is None, unchecked.error
    assert unchecked.detected_s is None and unchecked.exceeded, unchecked.to_dict()
    assert unchecked.peak_uncommanded_motion_m > LIMITS.uncommanded_motion_m
    assert not unchecked.passed
    return result, events.events


@pytest.mark.parametrize("phase", ["fast", "far"])
@pytest.mark.parametrize("leg", range(6))
def test_position_sensor_fault_is_caught_and_held(trajectories, leg, phase):
    scenarios = [s for s in scenario_matrix(GEOMETRY, trajectories, ["position-sensor"], [leg],
                                            SHORT) if s.phase.name == phase]
    fault = scenarios[0].fault
    assert fault.sensor_mode == SENSOR_MODES[leg % 3]
    result, _ = _run_pair(trajectories, scenarios)
    assert result.isolated_leg == leg


def test_slow_sensor_drift_is_caught_by_the_platform_pose(trajectories):
    # A drift slower than the velocity-tracking limit, that the servo follows (the leg's
    # own transducer agrees with the command): only the platform pose sensor sees it.
    drift = Fault("position-sensor", 2, SHORT.lead_s, sensor_drift_m_s=0.02)
    scenarios = [s for s in scenario_matrix(GEOMETRY, trajectories, settings=SHORT,
                                            faults=[drift]) if s.phase.name == "far"]
    result, _ = _run_pair(trajectories, scenarios)
    assert result.monitor == "platform_tracking" and result.isolated_leg == 2
    # It trips when the leg has moved 5 mm off its command: 0.25 s of drift, + 4 ms.
    assert_allclose(result.detection_latency_s, 0.005 / 0.02, atol=0.03)


@pytest.mark.parametrize("phase", ["fast", "high"])
def test_supply_loss_settles_on_the_cushions(trajectories, phase):
    matrix = scenario_matrix(GEOMETRY, trajectories, ["supply-loss"], settings=SHORT)
    phases = sorted({s.phase.name for s in matrix if s.phase.name.startswith(phase)})
    assert phases  # one per followable flight
    for name in phases:
        scenarios = [s for s in matrix if s.phase.name == name]
        result, events = _run_pair(trajectories, scenarios)
        assert result.monitor == "supply_pressure" and result.isolated_leg is None
        assert any("every leg locked" in e.message for e in events)
        # Settled on the cushions: every leg at the end of its stroke (the safe state).
        assert dict(result.checks)["safe_state"] and result.safe_state == "park"
        assert_allclose(result.min_leg_length_m, GEOMETRY.leg_min_length_m, atol=0.002)


@pytest.mark.parametrize("phase", ["fast", "far"])
@pytest.mark.parametrize("pair", range(3))
def test_double_fault_isolates_both_legs(trajectories, pair, phase):
    matrix = scenario_matrix(GEOMETRY, trajectories, ["double"], settings=SHORT)
    doubles = list(dict.fromkeys(s.fault for s in matrix))
    # The sampled pairs cover every leg once.
    assert sorted(leg for f in doubles for leg in faulted_legs(f)) == list(range(6))
    fault = doubles[pair]
    scenarios = [s for s in matrix if s.fault == fault and s.phase.name == phase]
    result, events = _run_pair(trajectories, scenarios)
    isolated = {int(e.message.split()[1]) for e in events
                if e.kind == "response" and "isolated" in e.message}
    legs = set(faulted_legs(fault))
    assert result.isolated_leg in legs and isolated <= legs
    # A runaway never follows the park: a second runaway leg is caught during it. (A
    # passive second fault may follow the park well enough to need no isolation.)
    assert {p.leg for p in fault.components if p.type == "runaway"} <= isolated
