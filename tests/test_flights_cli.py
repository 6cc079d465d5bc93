import numpy as np

from bench.cli import main
from pilot.flight_file import FlightRecord, write_flight_file


def make_record(n=50):
    level = np.tile([0.0, 0.0, -9.81], (n, 1))
    return FlightRecord(np.arange(n) / 100.0, level, np.zeros((n, 3)), np.zeros((n, 3)))


def test_check_good_file(tmp_path, capsys):
    path = write_flight_file(tmp_path / "f.csv", make_record())
    assert main(["flights", "check", str(path)]) == 0
    assert "ok: 50 samples" in capsys.readouterr().out


def test_check_bad_file_is_one_line_exit_2(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    path.write_text("t,f_x,f_y,f_z,p,q,r,phi,theta\n0,0,0,-9.81,0,0,0,0,0\n")
    assert main(["flights", "check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "bad.csv: line 1: missing column(s) psi" in err
