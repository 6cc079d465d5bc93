"""Stage 5: the MuJoCo test bench, fault scenarios, and the integrated design.

Names are imported on first use (PEP 562), so that ``cuebench --help``, whose
entry point lives in this package, does not pay for importing MuJoCo.
"""

from pilot.lazy_exports import lazy_getattr

#: Public name → defining module.
_EXPORTS = {
    "BenchEvent": "bench.physics",
    "BenchLog": "bench.bench_log",
    "BenchPhysics": "bench.physics",
    "BenchRecorder": "bench.bench_log",
    "CampaignSettings": "bench.campaign",
    "DesignConfig": "bench.design_config",
    "Fault": "bench.faults",
    "FaultError": "bench.faults",
    "FaultScenario": "bench.campaign",
    "Hook": "bench.scenario",
    "MeasuredCueing": "bench.measured_cueing",
    "SafetyParameters": "bench.safety",
    "Scenario": "bench.scenario",
    "ScenarioLimits": "bench.campaign",
    "ScenarioResult": "bench.campaign",
    "StageCache": "bench.stage_cache",
    "TrajectoryDriver": "bench.trajectory_driver",
    "VerifyLimits": "bench.verify",
    "chain_omct": "bench.chain_omct",
    "load_design_config": "bench.design_config",
    "load_faults": "bench.faults",
    "quick_config": "bench.design_config",
    "run_campaign": "bench.campaign",
    "run_design": "bench.design",
    "run_scenario": "bench.campaign",
    "scenario_matrix": "bench.campaign",
    "trajectory_from_flight": "bench.verify",
    "verify_trajectory": "bench.verify",
    "write_recording": "bench.rerun_log",
    "write_report": "bench.report",
}

__all__ = sorted(_EXPORTS)


__getattr__ = lazy_getattr(__name__, _EXPORTS)
