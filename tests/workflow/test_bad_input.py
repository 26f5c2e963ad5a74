import json
import subprocess
import sys
from pathlib import Path

import pytest

from hoomd_confsusp import cli
from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import operations as ops
from hoomd_confsusp.workflow import runner

ROOT = Path(__file__).resolve().parents[2]
SYNTH = "hoomd_confsusp.workflow.synthetic:run_shear"


@pytest.fixture
def study(tmp_path, monkeypatch):
    monkeypatch.setenv(ops.ENGINE_ENV, SYNTH)
    _, jobs = runner.init_study(
        str(tmp_path), "reduced", stokesian={"enabled": False}, L=6.0, gaps=(2.0, 3.0), side_gaps=()
    )
    return tmp_path, jobs


def test_unknown_preset_in_init_and_demo(tmp_path, capsys):
    r = subprocess.run(
        [
            sys.executable,
            str(ROOT / "projects/confinement/init.py"),
            "--preset",
            "nope",
            "--root",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "unknown preset 'nope'" in r.stderr and "reduced" in r.stderr
    assert cli.main(["demo", "--preset", "nope", "--out", str(tmp_path / "d")]) == 2
    assert "unknown preset 'nope'" in capsys.readouterr().err


def test_impossible_state_point_fails_in_build_and_others_go_on(study, capsys):
    root, jobs = study
    import signac

    project = signac.get_project(str(root))
    good = jobs[0].sp()
    bad = project.open_job(dict(good, gap=1.2, phi=0.6)).init()  # above the slab's limit
    report = runner.run_study(str(root), progress=False)
    assert bad.id in report.failed
    msg = report.failed[bad.id]
    assert bad.id in msg and "build" in msg and "impossible state point" in msg
    assert "jamming" in msg
    assert len(report.completed) == len(jobs)
    assert report.manifest["figures"]
    assert bad.id in capsys.readouterr().err


def test_state_point_the_model_refuses(study):
    root, jobs = study
    import signac

    project = signac.get_project(str(root))
    bad = project.open_job(dict(jobs[0].sp(), protocol={"type": "Nonsense"})).init()
    ops.build(bad)
    rec = J.read_error(bad)
    assert rec["operation"] == "build" and bad.id in rec["message"]
    assert "unknown model type" in rec["message"]


def test_corrupted_job_document_names_the_job(study, capsys):
    root, jobs = study
    victim = next(j for j in jobs if j.sp["gap"] == 2.0)
    ops.build(victim)
    Path(victim.fn("signac_job_document.json")).write_text("{ not json")
    report = runner.run_study(str(root), progress=False)
    assert victim.id in report.failed
    msg = report.failed[victim.id]
    assert "job document" in msg and victim.id in msg
    assert len(report.completed) == len(jobs) - 1
    assert report.manifest["n_rows"] == len(jobs) - 1


def test_corrupted_summary_is_not_overwritten(study):
    root, jobs = study
    victim = next(j for j in jobs if j.sp["gap"] == 3.0)
    for op in (ops.build, ops.relax):
        op(victim)
    Path(victim.fn("summary.json")).write_text('{"eta_star": 1.0,')
    report = runner.run_study(str(root), progress=False)
    msg = report.failed[victim.id]
    assert "summary.json is corrupted" in msg and victim.id in msg and "shear" in msg
    assert Path(victim.fn("summary.json")).read_text() == '{"eta_star": 1.0,'
    assert len(report.completed) == len(jobs) - 1


def test_corrupted_summary_after_shear_fails_rheology(study):
    root, jobs = study
    victim = next(j for j in jobs if j.sp["gap"] == 2.0)
    for op in (ops.build, ops.relax, ops.shear):
        op(victim, **({"progress": False} if op is ops.shear else {}))
    Path(victim.fn("summary.json")).write_text("garbage")
    assert ops.rheology(victim) is None
    rec = J.read_error(victim)
    assert rec["operation"] == "rheology" and "summary.json is corrupted" in rec["message"]


def test_summary_missing_keys(study):
    _, jobs = study
    victim = jobs[0]
    J.write_json(victim, "summary.json", {"eta_star": 1.0, "completed": True})
    ops.rheology(victim)
    assert "lacks" in J.read_error(victim)["message"]


def test_corrupted_state_point_is_named_and_repaired(study):
    root, jobs = study
    report = runner.run_study(str(root), progress=False)
    assert not report.failed
    victim = jobs[1]
    sp_file = Path(victim.fn("signac_statepoint.json"))
    sp_file.write_text("{oops")
    readable, problems = runner.scan_workspace(str(root))
    assert len(readable) == len(jobs) - 1
    assert len(problems) == 1 and victim.id in problems[0]
    report = runner.run_study(str(root), progress=False)
    assert report.problems and victim.id in report.problems[0]
    msgs = runner.repair_statepoints(str(root))
    assert "restored" in msgs[0]
    assert json.loads(sp_file.read_text()) == victim.sp()
    readable, problems = runner.scan_workspace(str(root))
    assert not problems


def test_demo_skips_a_job_with_a_corrupted_state_point(tmp_path, capsys):
    # issue 15, bug 3: init_study (and so confsusp demo) raised JobsCorruptedError
    args = dict(L=6.0, cycles=1, gaps=(2.0,))
    _, jobs = runner.init_study(str(tmp_path), "reduced", **args)
    victim = jobs[0]
    Path(victim.fn("signac_statepoint.json")).write_text("{oops")
    rc = cli.main(["demo", "--out", str(tmp_path), "--engine", SYNTH, "--box", "6",
                   "--cycles", "1", "--gaps", "2", "--no-stokesian", "--no-progress"])  # fmt: skip
    assert rc == 1  # not every job ran
    err = capsys.readouterr().err
    assert f"skipping job {victim.id}" in err and "SKIPPED" in err
    report = json.loads((tmp_path / "demo_report.json").read_text())
    assert len(report["completed"]) == len(jobs) - 1 and not report["failed"]
    assert victim.id in report["problems"][0]
    seen = []
    _, again = runner.init_study(str(tmp_path), "reduced", on_unreadable=seen.append, **args)
    assert len(again) == len(jobs) - 1 and victim.id not in {j.id for j in again}
    assert len(seen) == 1 and victim.id in seen[0] and "init.py --repair" in seen[0]


def test_error_record_keeps_every_failure(study):
    # issue 15, bug 7: a second failure (e.g. two operations of one flow pass) used to
    # overwrite the first
    _, jobs = study
    job = jobs[0]
    J.record_error(job, "rheology", ValueError("first"))
    J.record_error(job, "structure", RuntimeError("second"))
    rec = J.read_error(job)
    assert rec["operation"] == "rheology" and "first" in rec["message"]  # the first: the cause
    failures = J.error_failures(rec)
    assert [f["operation"] for f in failures] == ["rheology", "structure"]
    assert "second" in failures[1]["message"]
    assert J.clear_error(job) and J.read_error(job) is None
