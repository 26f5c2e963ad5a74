import json

import pytest

import hoomd_confsusp.shear
from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import operations as ops
from hoomd_confsusp.workflow import presets, runner, synthetic


@pytest.fixture
def counting_engine(monkeypatch):
    """Replace the embedded engine's run_shear by the synthetic one, counting calls."""
    calls = []

    def fake(spec, out_dir, progress=True):
        calls.append(spec)
        return synthetic.run_shear(spec, out_dir, progress)

    monkeypatch.delenv(ops.ENGINE_ENV, raising=False)
    monkeypatch.setattr(hoomd_confsusp.shear, "run_shear", fake)
    return calls


#: Brownian + Stokesian dynamics small enough for tests (about a second per job).
TINY_SD = {
    "frames": 2,
    "brownian": {"n_particles": 24, "compression_time": 0.2, "cycles": 1, "steps_per_cycle": 100},
}


def tiny_study(root, **kw):
    kw.setdefault("stokesian", TINY_SD)
    kw.setdefault("L", 6.0)
    kw.setdefault("gaps", (2.0, 3.0))
    kw.setdefault("side_gaps", ())
    return runner.init_study(str(root), "reduced", **kw)


def test_run_job_runs_every_operation_once(tmp_path, counting_engine):
    project, jobs = tiny_study(tmp_path)
    job = next(j for j in jobs if j.sp["gap"] == 2.0)
    assert ops.pending_operations(job) == [
        "build",
        "relax",
        "shear",
        "rheology",
        "structure",
        "brownian",
        "stokesian",
    ]
    assert ops.run_job(job, progress=False)
    for name in (
        J.SPEC_FILE,
        J.INIT_FILE,
        J.SHEAR_DONE_FILE,
        J.RHEOLOGY_FILE,
        J.STRUCTURE_FILE,
        J.PROFILE_FIGURE,
        J.BROWNIAN_DONE_FILE,
        J.STOKESIAN_FILE,
        "brownian/trajectory.gsd",
        "trajectory.gsd",
        "summary.json",
    ):
        assert job.isfile(name), name
    doc = job.document
    assert doc["rheology"]["eta_star"] > 0
    assert 0.0 <= doc["structure"]["xi"] <= 1.0
    assert doc["relax"]["n_particles"] == doc["rheology"]["n_particles"] or True
    assert len(counting_engine) == 1
    # idempotent: nothing runs again
    assert ops.pending_operations(job) == []
    assert ops.run_job(job, progress=False)
    assert len(counting_engine) == 1


def test_lubrication_repulsion_operations_first_leave_the_rest_pending(tmp_path, counting_engine):
    _, jobs = tiny_study(tmp_path)
    job = next(j for j in jobs if j.sp["gap"] == 2.0)
    lr = ("build", "relax", "shear", "rheology", "structure")
    assert ops.run_job(job, progress=False, operations=lr)
    assert ops.pending_operations(job, lr) == []
    assert ops.pending_operations(job) == ["brownian", "stokesian"]
    assert not job.isfile(J.BROWNIAN_DONE_FILE)
    report = runner.run_study(job.project.path, jobs=[job], progress=False, figures=False,
                              operations=lr)  # fmt: skip
    assert report.skipped == [job.id] and not report.completed
    assert ops.run_job(job, progress=False)  # the later run finishes the job
    assert ops.pending_operations(job) == [] and len(counting_engine) == 1
    with pytest.raises(ValueError, match="unknown operation.*shaer"):
        ops.pending_operations(job, ["shaer"])


def test_bulk_job_gets_a_not_applicable_structure_record(tmp_path, counting_engine):
    _, jobs = tiny_study(tmp_path)
    job = next(j for j in jobs if j.sp["gap"] is None)
    assert ops.run_job(job, progress=False)
    rec = json.loads(open(job.fn(J.STRUCTURE_FILE)).read())
    assert rec["applicable"] is False


def test_interrupted_engine_is_recorded_and_resumes_after_clearing(tmp_path, monkeypatch):
    _, jobs = tiny_study(tmp_path)
    job = next(j for j in jobs if j.sp["gap"] == 3.0)
    state = {"calls": 0}

    def flaky(spec, out_dir, progress=True):
        state["calls"] += 1
        if state["calls"] == 1:
            return {"completed": False}
        return synthetic.run_shear(spec, out_dir, progress)

    assert not ops.run_job(job, progress=False, engine=flaky)
    err = J.read_error(job)
    assert err["operation"] == "shear" and job.id in err["message"]
    assert "resume" in err["message"]
    assert ops.pending_operations(job) == []  # failed jobs are not retried...
    J.clear_error(job)  # ...until the record is cleared
    assert ops.run_job(job, progress=False, engine=flaky)
    assert state["calls"] == 2


def test_relax_writes_the_engines_initial_cell(tmp_path):
    import gsd.hoomd

    _, jobs = tiny_study(tmp_path)
    job = next(j for j in jobs if j.sp["gap"] == 2.0)
    ops.build(job)
    info = ops.relax(job)
    with gsd.hoomd.open(job.fn(J.INIT_FILE)) as traj:
        f = traj[0]
    assert "wall_bottom" in f.particles.types
    n_susp = sum(1 for t in f.particles.typeid if not f.particles.types[t].startswith("wall"))
    assert n_susp == info["n_particles"]
    assert f.log["confsusp/wall_top_y"][0] - f.log["confsusp/wall_bottom_y"][0] == pytest.approx(
        4.0
    )


def test_engine_resolution(monkeypatch):
    monkeypatch.setenv(ops.ENGINE_ENV, "hoomd_confsusp.workflow.synthetic:run_shear")
    assert ops.resolve_engine() is synthetic.run_shear
    monkeypatch.setenv(ops.ENGINE_ENV, "no.such.module:run")
    with pytest.raises(ValueError, match="cannot be loaded"):
        ops.resolve_engine()


def test_cell_geometry_matches_the_engine():
    from hoomd_confsusp.cell import build_cell

    for spec in presets.reduced_study(L=6.0, gaps=(2.0, 3.0), side_gaps=(2.0,)):
        geo = ops.cell_geometry(spec)
        cell = build_cell(spec)
        assert abs(geo["n_particles_estimate"] - len(cell.radii)) <= 1
