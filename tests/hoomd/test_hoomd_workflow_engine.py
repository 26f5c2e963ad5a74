"""A signac job runs its shear on HOOMD-blue (``hoomd_confsusp.hoomd_engine:run_shear``).

The engine takes the embedded engine's cell, start and time step and writes the same
products, so the workflow's rheology reads them unchanged. Checked on a small confined
cell of the seed's inertial model (lubricating walls of 0.2-diameter particles, St = 2,
one cycle): the job's operations run, and |eta*| and its split agree with the embedded
engine's run of the same state point within 2 % (the engines integrate the same
trajectory; HOOMD-blue logs the stress at the half-step velocities, an O(dt) offset). A
run stopped early resumes from its checkpoint. Models HOOMD-blue does not carry are
refused with a message.

Skipped, with the reason shown, where HOOMD-blue or the component is not importable.
"""

import json

import pytest
from hoomd_support import require_hoomd  # noqa: E402

hoomd = require_hoomd()

from hoomd_confsusp import hoomd_engine  # noqa: E402
from hoomd_confsusp.models import (  # noqa: E402
    Inertial,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    Wall,
)
from hoomd_confsusp.shear import run_shear as embedded_run_shear  # noqa: E402
from hoomd_confsusp.workflow import jobs as J  # noqa: E402
from hoomd_confsusp.workflow import operations as ops  # noqa: E402

ENGINE = "hoomd_confsusp.hoomd_engine:run_shear"


def small_spec(**kw):
    kw.setdefault("integrator", Inertial(stokes_number=2.0, self_drag=0.0))
    return ShearCellSpec(gap=2.0, phi=0.35, Lx=7.0, Lz=7.0,
                         wall=Wall(particle_diameter=0.2, lubrication=True),
                         protocol=OscillatoryShear(gamma0=0.1, cycles=1.0), seed=2,
                         frames_per_cycle=5, samples_per_cycle=50, **kw)  # fmt: skip


def test_a_signac_job_runs_its_shear_on_hoomd(tmp_path):
    import signac

    spec = small_spec()
    project = signac.init_project(str(tmp_path / "project"))
    job = project.open_job(spec.to_dict()).init()
    ops.build_unguarded(job)
    ops.relax_unguarded(job)
    done = ops.shear_unguarded(job, progress=False, engine=ENGINE)
    assert done["engine"] == ENGINE
    rheo = ops.rheology_unguarded(job)
    summary = J.read_json(job, J.SUMMARY_FILE, "test")
    assert summary["engine"].startswith("HOOMD-blue")
    for name in ("trajectory.gsd", "log.gsd", "summary.json"):
        assert (tmp_path / "project" / "workspace" / job.id / name).exists()
    ref = embedded_run_shear(spec, tmp_path / "embedded", progress=False)
    for key in ("eta_star", "eta_star_hydro", "eta_star_contact", "eta_star_wall"):
        assert summary[key] == pytest.approx(ref[key], rel=0.02, abs=0.02 * ref["eta_star"]), key
    assert rheo  # the workflow stored the rheology


def test_a_stopped_run_resumes(tmp_path):
    spec = small_spec()
    first = hoomd_engine.run_shear(spec, tmp_path, progress=False, max_wall_time=0.0)
    assert not first["completed"]
    again = hoomd_engine.run_shear(spec, tmp_path, progress=False)
    assert again["completed"] and again["steps"] > first["steps"]
    whole = hoomd_engine.run_shear(spec, tmp_path / "whole", progress=False)
    # the checkpoint is a GSD frame (single-precision positions): the resumed run is the
    # uninterrupted one to the precision of the restart, not to the bit
    assert again["eta_star"] == pytest.approx(whole["eta_star"], rel=1e-3)


def test_a_killed_run_keeps_its_logs_up_to_its_checkpoint(tmp_path):
    # HOOMD-blue's GSD writers buffer; the engine flushes them at every frame, so a run
    # killed mid-way (a session's end, a scheduler's limit) has logged every sample up to
    # the checkpoint it resumes from, and resuming completes the run without a gap
    import os
    import signal
    import subprocess
    import sys

    import gsd.hoomd
    import numpy as np

    spec = small_spec(integrator=Inertial(stokes_number=2.0, self_drag=0.0, squeeze="implicit"))
    spec = ShearCellSpec.from_dict({**spec.to_dict(), "frames_per_cycle": 10})
    out = tmp_path / "run"
    code = ("import sys, json; from hoomd_confsusp import hoomd_engine; "
            "from hoomd_confsusp.models import ShearCellSpec; "
            "spec = ShearCellSpec.from_dict(json.loads(sys.argv[1])); "
            "hoomd_engine.run_shear(spec, sys.argv[2], progress=True)")  # fmt: skip
    proc = subprocess.Popen([sys.executable, "-c", code, json.dumps(spec.to_dict()), str(out)],
                            stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, OMP_NUM_THREADS="1"))  # fmt: skip
    frames_seen = 0
    for line in proc.stderr:
        frames_seen += line.startswith("hoomd engine: step")
        if frames_seen == 3:
            proc.send_signal(signal.SIGKILL)
            break
    proc.wait(timeout=60)
    assert frames_seen == 3
    with gsd.hoomd.open(str(out / "checkpoint.gsd")) as f:
        ckpt_step = int(f[-1].configuration.step)
    log = gsd.hoomd.read_log(str(out / "log.gsd"))
    logged_steps = np.asarray(log["configuration/step"])
    assert ckpt_step > 0 and logged_steps.max() >= ckpt_step
    done = hoomd_engine.run_shear(spec, out, progress=False)
    assert done["completed"]
    t = np.asarray(gsd.hoomd.read_log(str(out / "log.gsd"))["log/confsusp/time"])
    step = np.diff(t)
    assert step == pytest.approx(np.full(len(step), step[0]), rel=1e-9)  # no gap, no repeat
    # a checkpoint left empty (killed while it was rewritten): a message, not a traceback
    (out / "checkpoint.gsd").write_bytes(b"")
    with pytest.raises(ValueError, match="checkpoint"):
        hoomd_engine.run_shear(spec, out, progress=False)


def test_models_outside_hoomd_are_refused(tmp_path):
    with pytest.raises(ValueError, match="without one-body drag"):
        hoomd_engine.run_shear(small_spec(integrator=Overdamped()), tmp_path / "a")
    with pytest.raises(ValueError, match="without one-body drag"):
        hoomd_engine.run_shear(small_spec(integrator=Inertial(self_drag=0.01)), tmp_path / "b")
    assert not (tmp_path / "a" / "summary.json").exists()
    json.dumps(small_spec().to_dict())


def test_a_bulk_steady_shear_job_runs_on_hoomd(tmp_path):
    # a Lees-Edwards box (LeesEdwards method) under steady shear: the summary has the
    # steady-shear keys and agrees with the embedded engine
    from hoomd_confsusp.models import SteadyShear

    spec = ShearCellSpec(gap=None, phi=0.35, Lx=7.0, Lz=7.0, seed=2,
                         protocol=SteadyShear(strain_total=0.4, analysed_strain=0.2),
                         integrator=Inertial(stokes_number=2.0, self_drag=0.0),
                         frames_per_cycle=5, samples_per_cycle=50)  # fmt: skip
    got = hoomd_engine.run_shear(spec, tmp_path / "hoomd", progress=False)
    ref = embedded_run_shear(spec, tmp_path / "embedded", progress=False)
    assert got["completed"] and ref["completed"]
    assert got["eta_star"] == pytest.approx(ref["eta_star"], rel=0.02)
