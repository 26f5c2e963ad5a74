"""examples/hoomd_confined_shear.py runs in HOOMD-blue; its output reads like the embedded engine's.

Skipped, with the reason shown, where HOOMD-blue or the component is not importable.
"""

import pathlib
import subprocess
import sys

import numpy as np
from hoomd_support import require_hoomd

require_hoomd()

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "examples" / "hoomd_confined_shear.py"


def test_example_script_runs_and_logs_the_stress(tmp_path):
    import gsd.hoomd

    from hoomd_confsusp.analysis.frames import read_frame

    out = tmp_path / "run"
    # St = 10: about 3000 steps per cycle (the time step grows with the particle mass)
    res = subprocess.run(
        [sys.executable, str(SCRIPT), "--out", str(out), "--cycles", "1",
         "--stokes-number", "10", "--frames-per-cycle", "5", "--samples-per-cycle", "50"],
        capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "|eta*|" in res.stdout
    log = gsd.hoomd.read_log(out / "log.gsd")
    for name in ("time", "strain", "stress_xy", "stress_xy_hydro", "stress_xy_contact"):
        assert np.all(np.isfinite(log[f"log/confsusp/{name}"]))
    assert np.ptp(log["log/confsusp/stress_xy"]) > 0
    conf = read_frame(out / "trajectory.gsd", -1)
    assert conf.wall_source == "log"
    assert conf.gap == 4.0
