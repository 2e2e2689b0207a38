"""examples/python/speed_gain.py draws Fig. 8 from a sweep: the figure is written, and its gains
are those of `vsaopt figure 8` (the same throws, built in C++ from the preset there and from
qa_joint.yaml with settings here)."""

import csv
import os
import subprocess
import sys

import pytest

from conftest import SOURCE, run_cli


@pytest.mark.heavy
def test_speed_gain_draws_fig_8(tmp_path):
    script = SOURCE / "examples" / "python" / "speed_gain.py"
    done = subprocess.run([sys.executable, str(script), "--out", str(tmp_path), "--step", "20"],
                          capture_output=True, text=True, stdin=subprocess.DEVNULL, timeout=300,
                          env=dict(os.environ, MPLCONFIGDIR=str(tmp_path / "mpl")))
    assert done.returncode == 0, done.stderr
    png = tmp_path / "speed_gain.png"
    assert png.stat().st_size > 10000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "speed gain: largest" in done.stdout

    run_cli("figure", "8", "--out", tmp_path / "fig")
    with open(tmp_path / "fig" / "fig08.csv") as f:
        figure = {float(r["motor_velocity_deg_s"]): r for r in csv.DictReader(f)}
    with open(tmp_path / "speed_gain.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 7 * 5  # 20, 40, ..., 140 deg/s and five presets
    compared, drawn = 0, 0
    for v in range(20, 141, 20):
        drawn += sum(figure[float(v)]["gain_sigma_%d" % s] != "nan" for s in (3, 6, 9, 12, 15))
    for r in rows:
        expected = float(figure[float(r["motor_velocity_deg_s"])]["gain_sigma_" + r["sigma_deg"]])
        gain = float(r["speed_gain"])
        if expected != expected:  # NaN: Fig. 8 leaves out gains below 1 and failed points
            assert gain < 1.0 or r["status"] not in ("converged", "suboptimal", "optimal")
            continue
        assert gain == pytest.approx(expected, rel=1e-11)  # the CSV's 12 digits
        compared += 1
    assert compared == drawn and drawn >= 20  # every point the figure draws
