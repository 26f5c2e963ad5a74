import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hoomd_confsusp import cli
from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import runner

SYNTH = "hoomd_confsusp.workflow.synthetic:run_shear"
HERE = Path(__file__).resolve().parent


def demo(tmp_path, *extra):
    return cli.main(
        [
            "demo",
            "--out",
            str(tmp_path / "demo"),
            "--engine",
            SYNTH,
            "--box",
            "6",
            "--gaps",
            "2",
            "3",
            "--no-progress",
            "--sd-particles",
            "24",
            "--sd-frames",
            "1",
            *extra,
        ]
    )


def test_demo_writes_project_and_figures_then_skips_finished_work(tmp_path, capsys):
    assert demo(tmp_path, "-j", "1") == 0
    root = tmp_path / "demo"
    assert (root / "workspace").is_dir()
    figs = root / "figures"
    for name in (
        "viscosity_vs_gap",
        "xi_vs_gap",
        "viscosity_vs_xi",
        "hydro_contact_vs_gap",
        "bridges_vs_gap",
        "y_histograms",
        "phi_comparison",
        "bidisperse",
        "hydrodynamic_viscosity_vs_gap",
    ):
        assert (figs / f"{name}.png").is_file() and (figs / f"{name}.pdf").is_file(), name
    report = json.loads((root / "demo_report.json").read_text())
    n_jobs = len(report["completed"])
    assert n_jobs >= 10 and not report["failed"]
    out = capsys.readouterr()
    assert "synthetic engine" in out.err
    mtime = (figs / "manifest.json").stat().st_mtime_ns
    assert demo(tmp_path, "-j", "2") == 0
    report = json.loads((root / "demo_report.json").read_text())
    assert report["completed"] == [] and len(report["skipped"]) == n_jobs
    assert (figs / "manifest.json").stat().st_mtime_ns == mtime
    assert f"0 run now, {n_jobs} already done" in capsys.readouterr().out


def test_demo_in_parallel_and_retry_failed(tmp_path, capsys):
    assert demo(tmp_path, "-j", "2") == 0
    root = tmp_path / "demo"
    job_dir = next((root / "workspace").iterdir())
    (job_dir / "rheology.json").unlink()
    (job_dir / "summary.json").write_text("not json")
    assert demo(tmp_path, "-j", "2") == 1
    err = capsys.readouterr().err
    assert job_dir.name in err and "summary.json is corrupted" in err
    (job_dir / "summary.json").unlink()
    (job_dir / "shear_complete.json").unlink()
    assert demo(tmp_path, "--retry-failed") == 0


def test_demo_refuses_reduced_only_flags_with_another_preset(tmp_path, capsys):
    assert cli.main(["demo", "--out", str(tmp_path / "x"), "--preset", "seed", "--box", "4"]) == 2
    assert "reduced preset only" in capsys.readouterr().err


def test_dashboard_builds(tmp_path):
    pytest.importorskip("signac_dashboard")
    import importlib.util

    demo(tmp_path, "-j", "1")
    path = Path(__file__).resolve().parents[2] / "projects/confinement/dashboard.py"
    spec = importlib.util.spec_from_file_location("confinement_dashboard", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    dash = mod.make_dashboard(str(tmp_path / "demo"))
    job = next(iter(dash.project))
    assert "phi" in dash.job_title(job)
    assert isinstance(dash.job_sorter(job), tuple)


def test_ctrl_c_stops_the_demo_promptly_and_every_job_resumes(tmp_path, monkeypatch):
    # issue 15, bug 4: Ctrl-C (SIGINT to the whole process group, as a terminal sends it)
    # cancels the queued jobs, terminates the running ones, says how to resume, exits 130
    root = tmp_path / "demo"
    path = os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])
    env = dict(os.environ, SLOW_ENGINE_SECONDS="60", PYTHONPATH=path)
    cmd = [sys.executable, "-m", "hoomd_confsusp.cli", "demo", "--out", str(root),
           "--engine", "slow_engine:run_shear", "--box", "6", "--gaps", "2", "3",
           "--no-progress", "--no-stokesian", "-j", "2"]  # fmt: skip
    # cwd: not the repository root, whose source tree (without the compiled extension)
    # `python -m` would put first on the import path
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True, cwd=tmp_path)  # fmt: skip
    started = lambda: sorted(root.glob("workspace/*/slow_engine_started"))  # noqa: E731
    deadline = time.monotonic() + 120
    while len(started()) < 2:  # both workers are inside a shear
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the shears did not start"
        time.sleep(0.1)
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("confsusp demo still ran 30 s after Ctrl-C")
    assert proc.returncode == 130, err
    assert time.monotonic() - t0 < 15
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    assert "again to resume" in err
    interrupted = started()
    assert len(interrupted) == 2  # the queued jobs did not start
    for marker in interrupted:  # the running workers are gone
        with pytest.raises(ProcessLookupError):
            os.kill(int(marker.read_text()), 0)
    jobs, problems = runner.scan_workspace(str(root))
    assert not problems and not any(J.failed(j) for j in jobs)
    # the interrupted jobs resume and complete
    monkeypatch.syspath_prepend(str(HERE))
    monkeypatch.setenv("SLOW_ENGINE_SECONDS", "0")
    mine = [j for j in jobs if Path(j.fn("slow_engine_started")).exists()]
    report = runner.run_study(str(root), jobs=mine, engine="slow_engine:run_shear",
                              progress=False, figures=False)  # fmt: skip
    assert sorted(report.completed) == sorted(j.id for j in mine) and not report.failed
