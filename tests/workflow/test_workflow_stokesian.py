"""The brownian + stokesian operations, their aggregation and the hydrodynamic figure."""

import json
import os

import numpy as np
import pytest

from hoomd_confsusp.workflow import aggregate as A
from hoomd_confsusp.workflow import figures as F
from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import operations as ops
from hoomd_confsusp.workflow import presets, runner

SYNTH = "hoomd_confsusp.workflow.synthetic:run_shear"

#: About a second of Brownian + Stokesian dynamics per job.
TINY_SD = {
    "frames": 2,
    "frame_stride": 3,
    "brownian": {"n_particles": 24, "compression_time": 0.2, "cycles": 1, "steps_per_cycle": 100},
}


@pytest.fixture
def study(tmp_path, monkeypatch):
    monkeypatch.setenv(ops.ENGINE_ENV, SYNTH)
    monkeypatch.delenv(ops.STOKESIAN_METHOD_ENV, raising=False)
    _, jobs = runner.init_study(
        str(tmp_path), "reduced", stokesian=TINY_SD, L=6.0, gaps=(2.0, 3.0), side_gaps=()
    )
    return tmp_path, jobs


def confined(jobs, gap=2.0):
    return next(j for j in jobs if j.sp["gap"] == gap)


def fake_evaluator(calls, fail_at=None):
    """A stand-in for the Stokesian evaluation: made-up numbers, counted calls."""

    def evaluate(conf, settings, method):
        calls.append((conf.step, method))
        if fail_at is not None and len(calls) == fail_at:
            raise KeyboardInterrupt  # as if the job were killed mid-frame
        n = len(conf.suspension_positions())
        return {
            "eta_wall": 3.0 + 0.01 * len(calls),
            "eta_stresslet": 3.0,
            "eta_lubrication_repulsion": 1.5,
            "S_xy": np.ones(n),
            "gap_wall_centres": conf.gap + 2.0,
            "gap": conf.gap,
            "n": n,
            "n_wall": 10,
        }

    return evaluate


def test_settings_presets_round_trip_and_are_stored_in_the_project(study):
    root, jobs = study
    seed = presets.stokesian_settings("seed")
    assert seed.method == "matrix_free" and seed.base == "seed" and seed.phis == (0.52,)
    red = presets.stokesian_settings("reduced")
    assert red.brownian["n_particles"] == 100 and red.method == "dense"
    merged = presets.stokesian_settings("reduced", brownian={"cycles": 5})
    assert merged.brownian["n_particles"] == 100 and merged.brownian["cycles"] == 5
    assert presets.StokesianSettings.from_dict(red.to_dict()) == red
    with pytest.raises(ValueError, match="unknown Stokesian setting"):
        presets.stokesian_settings("reduced", nonsense=1)
    with pytest.raises(ValueError, match="method"):
        presets.stokesian_settings("reduced", method="fast")
    s = ops.stokesian_settings_of(jobs[0])
    assert s.brownian["n_particles"] == 24 and s.frames == 2
    proto = ops.brownian_protocol(confined(jobs), s)
    assert proto.gap == 2.0 and proto.phi == 0.52 and proto.n_particles == 24


def test_operation_writes_viscosities_and_the_postcondition_flips(study):
    _, jobs = study
    job = confined(jobs)
    assert ops.build(job) is not None
    assert not J.has_brownian(job) and not J.has_stokesian(job)
    info = ops.brownian(job)
    assert info["applicable"] and J.has_brownian(job)
    assert job.isfile("brownian/trajectory.gsd")
    rec = ops.stokesian(job)
    assert J.has_stokesian(job) and not job.isfile(J.STOKESIAN_PARTIAL_FILE)
    on_disk = json.loads(open(job.fn(J.STOKESIAN_FILE)).read())
    assert on_disk["applicable"] and len(on_disk["frames"]) == 2 == len(rec["frames"])
    f = on_disk["frames"][0]
    for key in ("eta_stresslet", "eta_wall", "eta_lubrication_repulsion", "eta_stresslet_plane"):
        assert np.isfinite(f[key]), key
    assert len(f["S_xy"]) == f["n"] == 24
    assert f["method"] == "dense"
    # frames are shear-stage frames, frame_stride apart, counted back from the last
    assert np.diff(on_disk["options"]["frames"]).tolist() == [3]
    summ = on_disk["summary"]["eta_stresslet_plane"]
    vals = [x["eta_stresslet_plane"] for x in on_disk["frames"]]
    assert summ["mean"] == pytest.approx(np.mean(vals))
    assert summ["stderr"] == pytest.approx(np.std(vals, ddof=1) / np.sqrt(2))
    # SD (far field + lubrication) gives more than the pair-lubrication model alone
    assert f["eta_stresslet"] > f["eta_lubrication_repulsion"] > 1.0
    # the two SD estimators agree roughly (the stokesian tests bound them)
    assert f["eta_wall"] == pytest.approx(f["eta_stresslet"], rel=0.15)
    # plane normalisation: excess scaled by (H + 2 a_w) / H
    hc, h = f["gap_wall_centres"], f["gap"]
    assert f["eta_stresslet_plane"] - 1 == pytest.approx((f["eta_stresslet"] - 1) * hc / h)
    assert job.document["stokesian"]["n"] == 24
    assert ops.pending_operations(job) == ["relax", "shear", "rheology", "structure"]


def test_interrupted_evaluation_resumes_without_recomputing(study, monkeypatch):
    _, jobs = study
    job = confined(jobs)
    ops.build(job)
    ops.brownian(job)
    calls = []
    monkeypatch.setattr(ops, "_evaluate_frame", fake_evaluator(calls, fail_at=2))
    with pytest.raises(KeyboardInterrupt):
        ops.stokesian(job)  # KeyboardInterrupt passes the guard, as for shear
    assert len(calls) == 2 and not J.has_stokesian(job)
    part = json.loads(open(job.fn(J.STOKESIAN_PARTIAL_FILE)).read())
    assert len(part["frames"]) == 1
    done_frame = part["frames"][0]["frame"]
    calls.clear()
    monkeypatch.setattr(ops, "_evaluate_frame", fake_evaluator(calls))
    rec = ops.stokesian(job)
    assert len(calls) == 1  # only the frame that was not finished
    assert [f["frame"] for f in rec["frames"]] == rec["options"]["frames"]
    assert done_frame in rec["options"]["frames"]
    assert J.has_stokesian(job) and not job.isfile(J.STOKESIAN_PARTIAL_FILE)
    # finished: the runner does not call it again
    assert "stokesian" not in ops.pending_operations(job)


def test_method_is_passed_through(study, monkeypatch):
    _, jobs = study
    job = confined(jobs)
    ops.build(job)
    ops.brownian(job)
    calls = []
    monkeypatch.setattr(ops, "_evaluate_frame", fake_evaluator(calls))
    rec = ops.stokesian_unguarded(job, method="matrix_free")
    assert {m for _, m in calls} == {"matrix_free"}
    assert rec["options"]["method"] == "matrix_free"
    assert all(f["method"] == "matrix_free" for f in rec["frames"])
    os.unlink(job.fn(J.STOKESIAN_FILE))
    calls.clear()
    monkeypatch.setenv(ops.STOKESIAN_METHOD_ENV, "matrix_free")
    ops.stokesian_unguarded(job)
    assert {m for _, m in calls} == {"matrix_free"}
    with pytest.raises(J.JobError, match="dense, matrix_free"):
        ops.stokesian_unguarded(job, method="fast")


def test_job_without_brownian_frames_gives_a_clear_error(study):
    _, jobs = study
    job = confined(jobs)
    ops.build(job)
    with pytest.raises(J.JobError, match="no Brownian-dynamics frames") as err:
        ops.stokesian_unguarded(job)
    assert job.id in str(err.value) and "run the brownian operation first" in str(err.value)
    assert ops.stokesian(job) is None  # guarded: recorded, the driver goes on
    rec = J.read_error(job)
    assert rec["operation"] == "stokesian" and "no Brownian-dynamics frames" in rec["message"]
    J.clear_error(job)
    # a completion record whose trajectory is gone
    ops.brownian(job)
    os.unlink(job.fn("brownian/trajectory.gsd"))
    with pytest.raises(J.JobError, match="trajectory.gsd is missing"):
        ops.stokesian_unguarded(job)
    # a trajectory that is not a Brownian one (the shear engine's)
    ops.relax(job)
    ops.shear(job, progress=False)
    J.write_json(job, J.BROWNIAN_DONE_FILE, {"applicable": True, "trajectory": "trajectory.gsd"})
    with pytest.raises(J.JobError, match="not a Brownian-dynamics trajectory"):
        ops.stokesian_unguarded(job)
    assert not J.has_stokesian(job)


def test_changed_brownian_settings_are_refused_not_mixed(study):
    _, jobs = study
    job = confined(jobs)
    ops.build(job)
    ops.brownian_unguarded(job)
    os.unlink(job.fn(J.BROWNIAN_DONE_FILE))
    other = presets.stokesian_settings(
        "reduced", brownian={**TINY_SD["brownian"], "n_particles": 30}
    )
    with pytest.raises(J.JobError, match="delete brownian/"):
        ops.brownian_unguarded(job, settings=other)


def test_jobs_outside_the_sd_series_get_not_applicable_records(study):
    _, jobs = study
    bulk = next(j for j in jobs if j.sp["gap"] is None)
    no_bulk = presets.stokesian_settings("reduced", **TINY_SD, bulk=False)
    assert ops.brownian(bulk, settings=no_bulk)["applicable"] is False
    rec = ops.stokesian(bulk, settings=no_bulk)
    assert rec["applicable"] is False and "bulk" in rec["reason"]
    assert J.has_brownian(bulk) and J.has_stokesian(bulk)
    s = presets.stokesian_settings("reduced", enabled=False)
    assert ops.stokesian_applicable(confined(jobs), s)[0] is False
    low = dict(confined(jobs).sp(), phi=0.38)
    job = confined(jobs)._project.open_job(low).init()
    ok, why = ops.stokesian_applicable(job, presets.stokesian_settings("reduced"))
    assert not ok and "0.38" in why


def test_bulk_job_is_placed_at_phi_and_evaluated_in_a_lees_edwards_box(study):
    _, jobs = study
    bulk = next(j for j in jobs if j.sp["gap"] is None)
    s = ops.stokesian_settings_of(bulk)
    proto = ops.brownian_protocol(bulk, s)
    assert proto.gap is None and proto.phi_initial == proto.phi == 0.52
    assert proto.compression_time == 0 and proto.equilibration_time == 0.2
    ops.build(bulk)
    ops.brownian(bulk)
    rec = ops.stokesian(bulk)
    assert rec["applicable"] and len(rec["frames"]) == 2
    f = rec["frames"][0]
    assert f["phi"] == pytest.approx(0.52, rel=1e-6) and f["n_wall"] == 0
    assert f["eta_stresslet"] > 1.0 and f["eta_stresslet_plane"] == f["eta_stresslet"]
    assert f["eta_lubrication_repulsion"] > 1.0  # the frozen LR model, bulk too


def test_aggregate_has_both_curves_and_the_figure_is_drawn(study, monkeypatch):
    root, jobs = study
    calls = []
    monkeypatch.setattr(ops, "_evaluate_frame", fake_evaluator(calls))  # real SD: tested above

    def fake_bulk(path, index, settings, method):
        calls.append((index, method))
        return {"eta_stresslet": 9.0, "eta_stresslet_plane": 9.0, "n": 24, "n_wall": 0}

    monkeypatch.setattr(ops, "_evaluate_bulk_frame", fake_bulk)
    report = runner.run_study(str(root), progress=False)
    assert not report.failed, report.failed
    rows = A.summarize(A.collect(jobs))
    main = [r for r in rows if not r["bulk"]]
    assert len(main) == 2
    for r in main:
        assert r["lr_hydro"] is not None and r["lr_hydro"] > 1.0  # 1 + eta'_hydro
        assert r["sd_eta"] > 3.0 and r["sd_eta_err"] is not None  # fake: 3, plane-scaled
        assert r["sd_eta_lr_frozen"] is not None and r["sd_frames"] == 2
    assert len(calls) == 3 * 2  # three jobs, two frames each
    bulk = next(r for r in rows if r["bulk"])
    assert bulk["sd_eta"] == 9.0 and bulk["lr_hydro"] is not None
    assert bulk["sd_eta_lr_frozen"] is None  # the frozen-LR evaluation is for slabs
    figs = root / "figures"
    assert (figs / "hydrodynamic_viscosity_vs_gap.png").is_file()
    assert (figs / "hydrodynamic_viscosity_vs_gap.pdf").is_file()
    manifest = json.loads((figs / "manifest.json").read_text())
    assert "hydrodynamic_viscosity_vs_gap" in manifest["figures"]
    header = (figs / "results.csv").read_text().splitlines()[0].split(",")
    for col in ("lr_hydro", "sd_eta", "sd_eta_err", "sd_eta_lr_frozen"):
        assert col in header
    # SD changes the fingerprint, so the figures follow a new Stokesian result
    fp = A.fingerprint(jobs)
    job = confined(jobs)
    rec = json.loads(open(job.fn(J.STOKESIAN_FILE)).read())
    J.write_json(job, J.STOKESIAN_FILE, rec)
    assert A.fingerprint(jobs) != fp


def test_figure_without_stokesian_data_still_shows_the_lr_curve(tmp_path):
    rows = [
        {"series": "s", "gap": g, "bulk": False, "phi": 0.52, "r": 0.0, "synthetic": False,
         "lr_hydro": 2.0 + g, "lr_hydro_err": 0.1}
        for g in (2.0, 3.0)
    ]  # fmt: skip
    assert F.fig_hydrodynamic_viscosity_vs_gap(rows, str(tmp_path)).endswith(".png")
    assert F.fig_hydrodynamic_viscosity_vs_gap([], str(tmp_path)) is None


@pytest.mark.validation
def test_matrix_free_and_dense_agree_through_the_operation(study):
    _, jobs = study
    job = confined(jobs, 3.0)
    ops.build(job)
    ops.brownian(job)
    dense = ops.stokesian_unguarded(job, method="dense")
    os.unlink(job.fn(J.STOKESIAN_FILE))
    mf = ops.stokesian_unguarded(job, method="matrix_free")
    # the solvers' own default accuracies (Ewald tol 1e-10 dense, 1e-4 matrix-free: 4e-5
    # and 5e-5 on these frames, measured) set the agreement; tests/stokesian hold the
    # 1e-6 comparison at matched accuracy
    assert [f["method"] for f in mf["frames"]] == ["matrix_free"] * 2
    for a, b in zip(dense["frames"], mf["frames"], strict=True):
        assert b["eta_stresslet"] == pytest.approx(a["eta_stresslet"], rel=1e-4)
        assert b["eta_wall"] == pytest.approx(a["eta_wall"], rel=1e-4)
