"""Ctrl-C on a parallel fault campaign: a real SIGINT against a ``cuebench faults`` process."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import flight_subset
from cuebench.bench.faults_cli import INTERRUPTED_FILE
from cuebench.bench.rerun_log import recording_summary


@pytest.fixture(scope="module")
def flights(wright_flyer_flight_dir, tmp_path_factory):
    return flight_subset(wright_flyer_flight_dir, ["pitch_doublet_descent"],
                         tmp_path_factory.mktemp("flights"))


def _as_a_terminal() -> None:
    """In the child before it starts: Ctrl-C's default disposition, as a shell gives a
    foreground command (Python then installs its KeyboardInterrupt handler)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _faults_command(flights, legs: str) -> list[str]:
    return [sys.executable, "-m", "cuebench.bench.design.cli", "faults", "--geometry",
            "baseline", "--flights", str(flights), "--types", "runaway", "--legs", legs,
            "--workers", "2"]


@pytest.mark.long
def test_ctrl_c_stops_a_campaign_at_once_keeping_what_finished(flights, tmp_path):
    """Ctrl-C in the middle of a campaign, sent to its process group as a terminal does."""
    rrd, cache = tmp_path / "rrd", tmp_path / "cache"
    command = [*_faults_command(flights, "0,1,2"), "--rrd-dir", str(rrd),
               "--cache-dir", str(cache)]
    # Its own process group, so the signal reaches the workers too, and Ctrl-C's default
    # disposition, as from a terminal (the test process may have inherited it ignored).
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True, preexec_fn=_as_a_terminal)
    deadline = time.monotonic() + 180.0
    while not list(cache.glob("*.pickle")) and process.poll() is None:
        assert time.monotonic() < deadline, "no scenario finished in 180 s"
        time.sleep(0.02)
    assert process.poll() is None, "the campaign ended before the signal"
    sent = time.monotonic()
    os.killpg(process.pid, signal.SIGINT)
    time.sleep(0.1)
    os.killpg(process.pid, signal.SIGINT)  # a second Ctrl-C must not hang or raise
    out, err = process.communicate(timeout=30)
    stopped_s = time.monotonic() - sent
    assert process.returncode == 130, (process.returncode, out[-1500:], err[-1500:])
    assert stopped_s < 2.0, f"stopped {stopped_s:.2f} s after the signal"
    assert "Traceback" not in err and "Warning" not in err
    message = err.strip().splitlines()[-1]
    assert message.startswith("cuebench: interrupted (") and "of 12 scenarios finished" in message
    recordings = sorted(path for path in rrd.glob("*.rrd"))
    # The table's rows: scenario name first, the verdict last ("FLAGGED <limits>", "PASS", ...).
    rows = [line.split() for line in out.splitlines() if line.startswith("runaway-")]
    finished = [row[0] for row in rows if row[-1] != "INTERRUPTED"]
    unfinished = (rrd / INTERRUPTED_FILE).read_text().split()
    assert len(finished) >= 1 and len(finished) + len(unfinished) == 12
    assert sorted(path.stem for path in recordings) == sorted(finished)
    assert len(list(cache.glob("*.pickle"))) == len(finished)
    assert not list(rrd.glob(".*"))  # no partial recording of a killed worker left
    for path in recordings:  # each finished recording is complete and readable
        assert "/legs/length/measured" in recording_summary(path)
    assert sorted(row[0] for row in rows if row[-1] == "INTERRUPTED") == sorted(unfinished)
