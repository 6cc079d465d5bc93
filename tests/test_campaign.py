"""Tests of the fault campaign (bench.campaign, bench.fault_phases, bench.fault_scenario):
the matrix, phases, verdict plumbing, failures and Dask."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest
from cuebench.bench.campaign import run_campaign, run_scenario
from cuebench.bench.fault_phases import scenario_matrix, select_phases
from cuebench.bench.fault_scenario import (
    CHECKS,
    CampaignError,
    CampaignSettings,
    FaultScenario,
    ScenarioLimits,
    TrajectoryPhase,
)
from cuebench.bench.faults import (
    COMMAND_FAULT_TYPES,
    FAULT_TYPES,
    Fault,
    FaultError,
    faulted_legs,
)
from cuebench.bench.loads import head_acceleration
from cuebench.bench.rerun_log import read_events
from cuebench.bench.scenario import Hook
from cuebench.models import inverse_kinematics, load_geometry
from cuebench.washout.simulator_trajectory import SimulatorTrajectory
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

GEOMETRY = load_geometry()
SHORT = CampaignSettings(lead_s=0.3, duration_s=1.5, unguarded_duration_s=1.5)


def _sine_trajectory(duration_s=8.0, dt=0.01):
    """Heave 2 cm at 0.5 Hz plus pitch 2° at 0.3 Hz: analytic rates and accelerations."""
    t = np.arange(0.0, duration_s, dt)
    pose, vel, acc = (np.zeros((t.size, 6)) for _ in range(3))
    for dof, amp, hz in ((2, 0.02, 0.5), (4, np.radians(2.0), 0.3)):
        w = 2 * np.pi * hz
        pose[:, dof], vel[:, dof], acc[:, dof] = (
            amp * np.sin(w * t), amp * w * np.cos(w * t), -amp * w**2 * np.sin(w * t))
    return SimulatorTrajectory(t, pose, vel, acc)


TRAJECTORY = _sine_trajectory()


def test_matrix_covers_every_type_leg_phase_and_safety_once():
    scenarios = scenario_matrix(GEOMETRY, TRAJECTORY, ("runaway", "valve-0", "loss-of-pressure"),
                                settings=SHORT)
    assert len(scenarios) == 3 * 6 * 2 * 2
    assert len({s.name for s in scenarios}) == len(scenarios)
    safe = [s for s in scenarios if s.safety_enabled]
    assert {(s.fault.type, s.fault.leg, s.phase.name) for s in safe} == {
        (t, leg, p) for t in ("runaway", "valve-0", "loss-of-pressure") for leg in range(6)
        for p in ("fast", "far")}
    assert {s.fault.direction for s in safe if s.phase.name == "fast"} == {1}
    assert {s.fault.direction for s in safe if s.phase.name == "far"} == {-1}


def test_default_matrix_adds_the_system_failure_modes():
    scenarios = scenario_matrix(GEOMETRY, TRAJECTORY, settings=SHORT)
    safe = [s for s in scenarios if s.safety_enabled]
    by_type = {t: [s for s in safe if s.fault.type == t] for t in FAULT_TYPES}
    # Four single-leg types × 6 legs × 2 phases; one supply loss × 2 phases of the one
    # trajectory; 3 sampled pairs covering the 6 legs × 2 phases; each host command
    # fault × the fastest and the highest moment.
    assert [len(by_type[t]) for t in FAULT_TYPES] == [12, 12, 12, 12, 2, 6, 2, 2, 2, 2]
    assert len(scenarios) == 2 * len(safe) and len({s.name for s in scenarios}) == len(scenarios)
    assert {s.phase.name for s in by_type["supply-loss"]} == {"fast", "high"}
    for kind in COMMAND_FAULT_TYPES:
        assert {s.phase.name for s in by_type[kind]} == {"fast", "high"}
    assert {s.fault.command_value for s in by_type["command-nan"]} == {"nan", "inf"}
    assert {s.fault.direction for s in by_type["command-spike"]} == {1, -1}
    assert sorted(leg for s in by_type["double"] if s.phase.name == "fast"
                  for leg in faulted_legs(s.fault)) == list(range(6))
    modes = {s.fault.leg: s.fault.sensor_mode for s in by_type["position-sensor"]}
    assert modes == {0: "freeze", 1: "drift", 2: "jump", 3: "freeze", 4: "drift", 5: "jump"}


def test_phases_against_the_legs_own_motion():
    settings = CampaignSettings(lead_s=0.3, duration_s=1.5)
    for leg in (0, 3):
        fast, far = select_phases(GEOMETRY, TRAJECTORY, leg, settings)
        lengths = inverse_kinematics(GEOMETRY, TRAJECTORY.pose)[:, leg]
        t = TRAJECTORY.t_s
        valid = (t >= 0.3) & (t <= t[-1] - 1.2)
        # Independent: the leg's travel within one unguarded run from each start, by a
        # plain loop; the chosen start is within 2 % of its maximum over the valid window.
        steps = round((settings.unguarded_duration_s - settings.lead_s) / (t[1] - t[0]))
        travel = np.array([np.abs(lengths[i:i + steps + 1] - lengths[i]).max()
                           for i in range(len(t))])
        assert travel[np.searchsorted(t, fast.time_s)] >= 0.98 * travel[valid].max()
        excursion = np.abs(lengths - GEOMETRY.neutral_leg_lengths_m[leg])
        assert excursion[np.searchsorted(t, far.time_s)] >= 0.98 * excursion[
            valid & (np.abs(t - fast.time_s) >= 1.5)].max()
    with pytest.raises(CampaignError, match="no trajectory is both longer"):
        select_phases(GEOMETRY, _sine_trajectory(1.0), 0, settings)


def test_head_acceleration_is_zero_at_rest_in_any_attitude():
    angles = np.array([[0.1, -0.2, 0.3], [0.0, 0.35, -1.0]])
    rotation = Rotation.from_euler("ZYX", angles[:, ::-1])
    specific_force = rotation.inv().apply([0.0, 0.0, -9.80665])  # f = Rᵀ(0 − g)
    log = SimpleNamespace(platform_pose=np.hstack([np.zeros((2, 3)), angles]),
                          specific_force_m_s2=specific_force)
    np.testing.assert_allclose(head_acceleration(log), 0.0, atol=1e-12)
    log.specific_force_m_s2 = specific_force + rotation.inv().apply([3.0, 0.0, 4.0])
    np.testing.assert_allclose(head_acceleration(log), 5.0, rtol=1e-12)


@pytest.mark.parametrize(
    ("cls", "kwargs", "match"),
    [
        (ScenarioLimits, {"detection_latency_bound_s": 0.0}, "detection_latency_bound_s"),
        (ScenarioLimits, {"cushion_load_factor": 0.5}, r"cushion_load_factor must be in \[1"),
        (CampaignSettings, {"lead_s": 4.0, "duration_s": 3.0}, r"lead_s must be in \[0, 3\)"),
        (CampaignSettings, {"control_period_s": 0.0}, "control_period_s"),
    ],
)
def test_bad_settings_are_rejected(cls, kwargs, match):
    with pytest.raises(CampaignError, match=match):
        cls(**kwargs)


def test_fault_time_outside_the_run_is_rejected():
    phase = TrajectoryPhase("fast", 2.0)
    with pytest.raises(FaultError, match="inside the run"):
        run_scenario(FaultScenario(Fault("runaway", 0, 1.5), phase), GEOMETRY, TRAJECTORY,
                     SHORT)


class _Explode(Hook):
    """Raises once the run passes a given time."""

    def __init__(self, at_s):
        self.at_s = at_s

    def after_step(self, physics):
        if physics.time_s >= self.at_s:
            raise RuntimeError("bench exploded")


def test_a_scenario_that_raises_leaves_a_complete_recording_with_the_fault(tmp_path):
    scenario = FaultScenario(Fault("runaway", 2, 0.3), TrajectoryPhase("fast", 2.0))
    result = run_scenario(scenario, GEOMETRY, TRAJECTORY, SHORT, rrd_dir=tmp_path,
                          extra_hooks=[_Explode(0.5)])
    assert result.error == "RuntimeError: bench exploded"
    assert not result.passed
    texts = [text for _, text in read_events(result.rrd_path)]
    assert texts[0] == "[fault] runaway-leg2+@0.30s sets in"
    assert any(text.startswith("[detection]") for text in texts)
    assert texts[-1] == "[error] run stopped: RuntimeError: bench exploded"


@pytest.mark.long
def test_campaign_reports_failures_and_goes_on_on_a_dask_local_cluster(tmp_path,
                                                                       dask_scheduler):
    good = FaultScenario(Fault("loss-of-pressure", 1, 0.3), TrajectoryPhase("fast", 2.0))
    unguarded = dataclasses.replace(good, safety_enabled=False)
    outside = FaultScenario(Fault("runaway", 0, 0.3), TrajectoryPhase("late", 7.9))
    results = run_campaign(GEOMETRY, TRAJECTORY, [good, outside, unguarded], SHORT,
                           rrd_dir=tmp_path, scheduler=dask_scheduler)
    assert [r.name for r in results] == [good.name, outside.name, unguarded.name]
    assert "lies outside the trajectory" in results[1].error
    assert results[0].error is None and results[0].passed, results[0].to_dict()
    assert tuple(name for name, _ in results[0].checks) == CHECKS
    assert results[2].error is None and not results[2].passed and results[2].exceeded
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        f"{s.name}.rrd" for s in (good, unguarded))
    assert results[0].to_dict()["checks"]["detected"] is True


def test_campaign_settings_are_a_parameter_file(tmp_path):
    from cuebench.bench.safety import SafetyParameters
    from cuebench.pilot.parameter_files import ParameterFileError, load_parameters, save_parameters

    settings = CampaignSettings(duration_s=2.5, safety=SafetyParameters(park_velocity_m_s=0.08),
                                limits=ScenarioLimits(uncommanded_motion_m=0.015))
    save_parameters(settings, tmp_path / "campaign.toml")
    assert load_parameters(CampaignSettings, tmp_path / "campaign.toml") == settings
    (tmp_path / "bad.toml").write_text("[safety]\ntracking_error_limit_m = 0.5\n")
    with pytest.raises(ParameterFileError, match=r"bad.toml: safety.tracking_error_limit_m "
                                                 r"must be in \(0, 0.1\] \(got 0.5\)"):
        load_parameters(CampaignSettings, tmp_path / "bad.toml")


@pytest.mark.parametrize("direction", [1, -1])
def test_valve_0_phases_are_where_the_lock_departs_from_the_command(direction):
    # A valve-0 holds its leg, creeping at 10 mm/s here: its departure from the command
    # is the command's travel less the creep, so the direction of the creep matters.
    settings = CampaignSettings(lead_s=0.3, duration_s=1.5, unguarded_duration_s=3.0)
    lock = Fault("valve-0", 1, 0.3, direction=direction, creep_velocity_m_s=0.01)
    fast, far = select_phases(GEOMETRY, TRAJECTORY, 1, settings, lock)
    t = TRAJECTORY.t_s
    lengths = inverse_kinematics(GEOMETRY, TRAJECTORY.pose)[:, 1]
    steps = round(2.7 / (t[1] - t[0]))
    # Independent: a plain loop over the starts and the instants of one unguarded run.
    departure = np.array([
        max(abs(lengths[j] - lengths[i] - direction * 0.01 * (t[j] - t[i]))
            for j in range(i, min(i + steps + 1, len(t)))) for i in range(len(t))])
    valid = (t >= 0.3) & (t <= t[-1] - 1.2)
    assert departure[np.searchsorted(t, fast.time_s)] >= 0.98 * departure[valid].max()
    # far: the furthest out among the moments where the lock exceeds the 12 mm limit plus
    # the locked leg's yield (4 kN over the 1e7 N/m servo stiffness).
    harm = 0.012 + 4000.0 / 1e7
    far_index = np.searchsorted(t, far.time_s)
    assert departure[far_index] > harm
    excursion = np.abs(lengths - GEOMETRY.neutral_leg_lengths_m[1])
    allowed = valid & (np.abs(t - fast.time_s) >= 1.5) & (departure > harm)
    assert excursion[far_index] >= 0.98 * excursion[allowed].max()
    # The other direction gives another fast phase: the creep is not ignored.
    other, _ = select_phases(GEOMETRY, TRAJECTORY, 1, settings,
                             dataclasses.replace(lock, direction=-direction))
    assert other.time_s != fast.time_s


class _Events(Hook):
    """Keeps the bench's events of the run."""

    events: tuple = ()

    def finish(self, physics, error):
        self.events = tuple(physics.events)


class _Legs(Hook):
    """Records the true leg lengths and velocities after each period."""

    def __init__(self):
        self.rows = []

    def after_step(self, physics):
        self.rows.append((physics.time_s, *physics.leg_lengths_m(),
                          *physics.leg_velocities_m_s()))


def test_a_lock_shows_when_it_has_moved_its_leg_off_the_command_and_is_caught_then():
    settings = CampaignSettings(lead_s=0.3, duration_s=1.5, unguarded_duration_s=3.0)
    lock = Fault("valve-0", 2, 0.3, direction=1)
    phase, _ = select_phases(GEOMETRY, TRAJECTORY, 2, settings, lock)
    scenario = FaultScenario(lock, phase)
    legs = _Legs()
    result = run_scenario(scenario, GEOMETRY, TRAJECTORY, settings, extra_hooks=[legs])
    assert result.passed, result.to_dict()
    rows = np.array(legs.rows)
    time, length, speed = rows[:, 0], rows[:, 3], rows[:, 9]
    # Independent: the command from the trajectory (the run starts at rest on it; the
    # start's rate fades out within 0.75 lead, long before the fault).
    start = phase.time_s - lock.time_s
    poses = np.array([np.interp(start + time, TRAJECTORY.t_s, TRAJECTORY.pose[:, i])
                      for i in range(6)]).T
    command = inverse_kinematics(GEOMETRY, poses)[:, 2]
    rate = np.gradient(command, time)
    visible = (np.abs(length - command) > 0.005) | (np.abs(speed - rate) > 0.04)
    shown = result.manifest_s
    assert shown > lock.time_s + 0.01  # the lock hid at first: the leg was where asked
    hidden = (time >= lock.time_s + 0.002) & (time < shown - 0.002)
    assert not np.any(visible[hidden])
    assert np.any(visible[(time >= shown - 0.002) & (time <= shown + 0.006)])
    # Caught within the monitors' confirmation (4 ms) and a period of the showing.
    assert_allclose(result.detection_latency_s, 0.004, atol=0.0025)
    assert result.isolated_leg == 2
    # The locked leg cannot be let down: the base holds every leg where it is, within a
    # second of the detection.
    assert result.safe_state == "hold" and result.safe_state_s - result.detected_s <= 1.0


def test_a_lost_pressure_is_caught_at_once_by_the_actuator_pressure():
    scenario = FaultScenario(Fault("loss-of-pressure", 1, 0.3), TrajectoryPhase("fast", 2.0))
    result = run_scenario(scenario, GEOMETRY, TRAJECTORY, SHORT)
    assert result.passed, result.to_dict()
    assert result.monitor == "actuator_pressure" and result.isolated_leg == 1
    assert_allclose(result.detection_latency_s, 0.005, atol=0.0015)


def test_a_guarded_run_lasts_until_its_response_is_done():
    # A supply loss lets the cab down at 5 cm/s onto its cushions: from mid-stroke that
    # takes longer than the 1.5 s run, which is lengthened to see the descent end.
    scenario = FaultScenario(Fault("supply-loss", 0, 0.3), TrajectoryPhase("high", 2.0))
    result = run_scenario(scenario, GEOMETRY, TRAJECTORY, SHORT)
    commanded = inverse_kinematics(GEOMETRY, TRAJECTORY.pose[[200]])[0]
    descent_s = (commanded.max() - GEOMETRY.leg_min_length_m) / 0.05
    assert 0.3 + descent_s > SHORT.duration_s  # the plain run would stop mid-descent
    assert result.monitor == "supply_pressure"
    assert dict(result.checks)["safe_state"] and result.safe_state == "park", result.to_dict()
    assert result.passed, result.to_dict()
    assert_allclose(result.min_leg_length_m, GEOMETRY.leg_min_length_m, atol=0.002)


#: Each host command fault: the monitor that must catch it at the input, and its latency
#: from the onset at 0.3 s (frames every 10 ms, each sent one frame early): the first
#: bad frame is sent at the onset; the last frame of a lost stream was sent at 0.29 s, so
#: the 25 ms watchdog trips at 0.315 s.
COMMAND_FAULTS = {
    "command-spike": ("command_rate", 0.0),
    "command-nan": ("command_finite", 0.0),
    "command-range": ("command_range", 0.0),
    "command-loss": ("command_watchdog", 0.015),
}


@pytest.mark.parametrize("kind", list(COMMAND_FAULTS))
def test_a_host_command_fault_is_caught_at_the_input_and_flagged_without_it(kind):
    monitor, latency = COMMAND_FAULTS[kind]
    fault = Fault(kind, 0, 0.3)
    guarded = FaultScenario(fault, TrajectoryPhase("fast", 2.0))
    result = run_scenario(guarded, GEOMETRY, TRAJECTORY, SHORT)
    assert result.passed, result.to_dict()
    assert result.monitor == monitor and result.isolated_leg is None
    assert_allclose(result.detection_latency_s, latency, atol=1e-9)
    assert result.safe_state == "park"
    # No bad frame reached a leg: each stayed within the healthy servo's error of the
    # washout's command (a lost stream's 15 ms of dead reckoning included).
    assert result.peak_uncommanded_motion_m < 0.002, result.to_dict()
    events = _Events()
    unguarded = run_scenario(dataclasses.replace(guarded, safety_enabled=False), GEOMETRY,
                             TRAJECTORY, SHORT, extra_hooks=[events])
    assert unguarded.error is None and unguarded.detected_s is None
    assert unguarded.exceeded, unguarded.to_dict()
    if kind == "command-nan":  # the NaN reached the bench: MuJoCo's bad-control warning
        assert unguarded.exceeded == ("finite",), unguarded.to_dict()
        assert any(e.kind == "mujoco" and "CTRL" in e.message for e in events.events)
    else:
        assert unguarded.peak_uncommanded_motion_m > SHORT.limits.uncommanded_motion_m
