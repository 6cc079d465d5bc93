"""Tests of ``cuebench faults``: bad input exits 2, a small campaign prints JSON and .rrd."""

from __future__ import annotations

import json
import re

import pytest
from conftest import flight_subset
from cuebench.bench.design.cli import main


@pytest.fixture(scope="module")
def flights(wright_flyer_flight_dir, tmp_path_factory):
    """One Wright Flyer flight file, flown in JSBSim by the pilot model."""
    return flight_subset(wright_flyer_flight_dir, ["pitch_doublet_descent"],
                         tmp_path_factory.mktemp("flights"))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--types", "runaway,stuck"], "unknown fault type 'stuck'"),
        (["--legs", "0,6"], r"leg index must be in \[0, 5\] \(got 6\)"),
        (["--legs", "-1"], r"leg index must be in \[0, 5\] \(got -1\)"),
        (["--workers", "0"], r"argument --workers: must be an integer >= 1 \(got '0'\)"),
    ],
)
def test_bad_input_is_one_line_and_status_2(argv, message, flights, capsys):
    try:
        status = main(["faults", "--flights", str(flights), *argv])
    except SystemExit as exit_:  # a usage error, found by the parser
        status = exit_.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("cuebench") and ": error:" in err and "\n" not in err
    assert re.search(message, err)


def test_fault_time_outside_the_run_and_file_errors(flights, tmp_path, capsys):
    late = tmp_path / "late.toml"
    late.write_text('[[faults]]\ntype = "valve-0"\nleg = 2\ntime_s = 3.5\n')
    assert main(["faults", "--flights", str(flights), "--faults", str(late)]) == 2
    assert "fault time_s must be in [0, 3) s, inside the run (got 3.5)" in capsys.readouterr().err
    unknown = tmp_path / "unknown.json"
    unknown.write_text('{"faults": [{"type": "jam", "leg": 1, "time_s": 1.0}]}')
    assert main(["faults", "--flights", str(flights), "--faults", str(unknown)]) == 2
    assert "fault type must be one of runaway" in capsys.readouterr().err
    assert main(["faults", "--flights", str(tmp_path)]) == 2
    assert "no flight files" in capsys.readouterr().err
    assert main(["faults", "--flights", str(flights), "--faults", str(late),
                 "--types", "runaway"]) == 2


@pytest.mark.long
def test_small_campaign_on_a_dask_cluster_prints_json_and_one_rrd_per_scenario(
        flights, tmp_path, capsys, dask_scheduler):
    faults = tmp_path / "faults.json"
    faults.write_text(json.dumps({"faults": [
        {"type": "runaway", "leg": 4, "time_s": 0.4, "direction": -1}]}))
    status = main(["faults", "--geometry", "baseline", "--flights", str(flights),
                   "--faults", str(faults), "--json", "--rrd-dir", str(tmp_path / "rrd"),
                   "--scheduler", dask_scheduler, "--cache-dir", str(tmp_path / "cache")])
    report = json.loads(capsys.readouterr().out)
    names = [s["name"] for s in report["scenarios"]]
    assert names == ["runaway-leg4--fast-safe", "runaway-leg4--far-safe",
                     "runaway-leg4--fast-unguarded", "runaway-leg4--far-unguarded"]
    assert status == 0 and report["summary"]["passed"]
    assert all(s["passed"] for s in report["scenarios"][:2])
    assert all(s["exceeded"] for s in report["scenarios"][2:])
    assert sorted(p.name for p in (tmp_path / "rrd").iterdir()) == sorted(
        f"{name}.rrd" for name in names)
