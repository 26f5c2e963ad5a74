"""examples/custom_signac_operation.py: the operation of one's own runs on a tiny project.

A signac project of the reduced preset (8a walls, H/2a = 2 and 3, and the bulk box) is
sheared by the synthetic engine (layered made-up frames in milliseconds), then the
example's ``middle_layer`` operation runs through signac-flow's command line. Its
coordination number and <|psi_6|> of the middle layer are checked against a direct numpy
computation from the GSD file: the synthetic H/2a = 3 cell has three layers centred at
y = -2, 0 and 2 with a spread of 0.1, so the middle layer is the spheres with |y| < 1.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hoomd_confsusp.workflow import operations as ops
from hoomd_confsusp.workflow import runner, synthetic

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "custom_signac_operation.py"
CUTOFF = 1.4  # d_max, the example's default


def _min_image_xz(points, box):
    """Pairwise in-plane separations (dx, dz) with the minimum image in x and z."""
    d = points[None, :, :] - points[:, None, :]
    dx = d[..., 0] - box[0] * np.round(d[..., 0] / box[0])
    dz = d[..., 2] - box[2] * np.round(d[..., 2] / box[2])
    return dx, dz


def direct_middle_layer(path, n_frames=10):
    """Mean coordination and <|psi_6|> of the spheres with |y| < 1, by brute force."""
    import gsd.hoomd

    z_frames, psi_frames = [], []
    with gsd.hoomd.open(str(path), "r") as traj:
        for frame in traj[len(traj) - n_frames :]:
            pos = np.asarray(frame.particles.position, float)
            d_max = float(np.max(frame.particles.diameter))
            box = np.asarray(frame.configuration.box[:3], float)
            layer = pos[np.abs(pos[:, 1]) < 1.0]
            dx, dz = _min_image_xz(layer, box)
            r = np.hypot(dx, dz)
            np.fill_diagonal(r, np.inf)
            z_frames.append(np.mean(np.sum(r < CUTOFF * d_max, axis=1)))
            nearest = np.argsort(r, axis=1)[:, :6]
            rows = np.arange(len(layer))[:, None]
            theta = np.arctan2(dz[rows, nearest], dx[rows, nearest])
            psi_frames.append(np.mean(np.abs(np.mean(np.exp(6j * theta), axis=1))))
    return float(np.mean(z_frames)), float(np.mean(psi_frames))


@pytest.fixture
def sheared_project(tmp_path):
    """A tiny project whose jobs are built, relaxed and sheared (synthetic engine)."""
    root = tmp_path / "proj"
    _, jobs = runner.init_study(
        str(root), "reduced", L=8.0, gaps=(2.0, 3.0), side_gaps=(), stokesian={"enabled": False}
    )
    for job in jobs:
        assert ops.run_job(
            job,
            progress=False,
            engine=synthetic.run_shear,
            operations=("build", "relax", "shear"),
        )
    return root, jobs


def test_middle_layer_operation_matches_a_direct_computation(sheared_project, tmp_path):
    root, jobs = sheared_project
    env = dict(os.environ, CONFSUSP_PROJECT=str(root))
    env.pop("SIGNAC_FLOW_ENVIRONMENT", None)
    res = subprocess.run(
        [sys.executable, str(SCRIPT), "run", "-o", "middle_layer"],
        cwd=tmp_path,  # outside the repository: the installed package is imported
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    by_gap = {job.sp["gap"]: job for job in jobs}
    for job in jobs:
        assert job.isfile("middle_layer.json"), job.sp["gap"]
        assert not job.isfile("confsusp_error.json")

    bulk = json.loads(Path(by_gap[None].fn("middle_layer.json")).read_text())
    assert bulk["applicable"] is False

    two = json.loads(Path(by_gap[2.0].fn("middle_layer.json")).read_text())
    assert two["n_layers"] == 2 and two["coordination"] > 0

    job = by_gap[3.0]
    rec = json.loads(Path(job.fn("middle_layer.json")).read_text())
    assert rec["n_layers"] == 3 and rec["layer"] == 1
    assert len(rec["frames"]) == 10
    z, psi6 = direct_middle_layer(job.fn("trajectory.gsd"))
    assert rec["coordination"] == pytest.approx(z, abs=1e-9)
    assert rec["psi6"] == pytest.approx(psi6, rel=1e-5)
    assert 0.0 < rec["psi6"] < 1.0
    assert job.document["middle_layer"]["coordination"] == rec["coordination"]

    # idempotent: the post-condition holds, so a second run does nothing
    mtime = os.stat(job.fn("middle_layer.json")).st_mtime_ns
    again = subprocess.run(
        [sys.executable, str(SCRIPT), "run", "-o", "middle_layer"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert again.returncode == 0, again.stderr
    assert os.stat(job.fn("middle_layer.json")).st_mtime_ns == mtime
