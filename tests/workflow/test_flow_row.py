"""signac-flow project.py (status, run, submit --pretend with SLURM) and the row entry point."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import tomllib

ROOT = Path(__file__).resolve().parents[2]
PROJ = ROOT / "projects" / "confinement"
SYNTH = "hoomd_confsusp.workflow.synthetic:run_shear"


def run(args, env, check=True, **kw):
    r = subprocess.run(
        [sys.executable, *args],
        cwd=PROJ,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        **kw,
    )
    if check and r.returncode:
        raise AssertionError(f"{args} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r


@pytest.fixture
def env(tmp_path):
    e = dict(os.environ, CONFSUSP_PROJECT=str(tmp_path / "proj"), CONFSUSP_SHEAR_ENGINE=SYNTH)
    e.pop("SIGNAC_FLOW_ENVIRONMENT", None)
    return e


def outside(env) -> str:
    """A working directory outside the repository (the test's temporary folder)."""
    return os.path.dirname(env["CONFSUSP_PROJECT"])


def small_init(env):
    code = (
        "from hoomd_confsusp.workflow import runner; import os; "
        "runner.init_study(os.environ['CONFSUSP_PROJECT'], 'reduced', L=6.0, "
        "gaps=(2.0, 3.0), side_gaps=(), stokesian={'frames': 1, 'brownian': "
        "{'n_particles': 24, 'compression_time': 0.2, 'cycles': 1, 'steps_per_cycle': 100}})"
    )
    # run outside the repository, so that the installed package (with its compiled
    # extension), not the source tree, is imported
    subprocess.run([sys.executable, "-c", code], env=env, check=True, cwd=outside(env))


def test_status_run_is_idempotent_and_makes_figures(env):
    small_init(env)
    st = run(["project.py", "status"], env)
    assert "build" in st.stdout
    run(["project.py", "run"], env)
    root = Path(env["CONFSUSP_PROJECT"])
    figs = {p.name for p in (root / "figures").glob("*.png")}
    assert "viscosity_vs_gap.png" in figs and "hydro_contact_vs_gap.png" in figs
    mtime = (root / "figures" / "manifest.json").stat().st_mtime_ns
    again = run(["project.py", "run"], env)
    assert (root / "figures" / "manifest.json").stat().st_mtime_ns == mtime
    assert "FAILED" not in again.stderr
    st = run(["project.py", "status", "--detailed"], env)
    assert "0 jobs/aggregates with eligible operations" in st.stdout


def test_flow_goes_on_after_a_bad_job_and_labels_it(env):
    small_init(env)
    code = (
        "import signac, os; p = signac.get_project(os.environ['CONFSUSP_PROJECT']); "
        "j = next(iter(p)); sp = j.sp(); sp['phi'] = 0.63; sp['gap'] = 1.1; "
        "print(p.open_job(sp).init().id)"
    )
    bad = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        check=True,
        capture_output=True,
        text=True,
        cwd=outside(env),
    ).stdout.strip()
    r = run(["project.py", "run"], env, check=False)
    # issue 15, bug 7: the other jobs finish, and the exit status says that one failed
    assert r.returncode == 1, r.stderr
    assert f"job {bad}" in r.stderr and "impossible state point" in r.stderr
    assert "project.py: 1 job(s) failed" in r.stderr and "--clear-errors" in r.stderr
    st = run(["project.py", "status"], env)
    assert "failed in build" in st.stdout
    assert (Path(env["CONFSUSP_PROJECT"]) / "figures" / "viscosity_vs_gap.png").is_file()


def test_project_py_before_init_says_what_to_do(env):
    # no project yet (issue 15): a one-line hint, not a LookupError traceback
    for args in (["project.py", "--help"], ["project.py", "status"]):
        r = run(args, env, check=False)
        assert r.returncode == 2
        assert "run `python init.py` first" in r.stderr and "Traceback" not in r.stderr


def test_submit_pretend_renders_the_slurm_template(env, tmp_path):
    small_init(env)
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "squeue").write_text("#!/bin/sh\nexit 0\n")
    (fake / "squeue").chmod(0o755)
    e = dict(
        env,
        SIGNAC_FLOW_ENVIRONMENT="DefaultSlurmEnvironment",
        PATH=f"{fake}{os.pathsep}{env['PATH']}",
    )
    run(["project.py", "run", "-o", "build", "relax"], env)
    r = run(["project.py", "submit", "--pretend", "-o", "shear"], e)
    out = r.stdout
    assert "#SBATCH --job-name=" in out
    assert "#SBATCH --cpus-per-task=1" in out
    assert "#SBATCH -t 01:00:00" in out  # small jobs: the one-hour floor
    assert "#SBATCH --mem=4G" in out or "#SBATCH --mem=4g" in out.lower()
    assert "export OMP_NUM_THREADS=1" in out
    assert f"export CONFSUSP_PROJECT={env['CONFSUSP_PROJECT']}" in out
    assert "project.py run -o shear -j" in out


def test_shear_ranks_launch_the_hoomd_engine_under_mpi(env):
    # CONFSUSP_SHEAR_RANKS with the HOOMD engine: flow runs the shear as an MPI command
    small_init(env)
    run(["project.py", "run", "-o", "build", "relax"], env)
    hoomd_env = dict(env, CONFSUSP_SHEAR_ENGINE="hoomd_confsusp.hoomd_engine:run_shear",
                     CONFSUSP_SHEAR_RANKS="2")  # fmt: skip
    r = run(["project.py", "run", "-o", "shear", "--pretend"], hoomd_env)
    lines = [ln for ln in r.stdout.splitlines() if "exec shear" in ln]
    assert lines and all("mpiexec -n 2 " in ln for ln in lines)
    # the embedded engine on several ranks would run the same job twice: refused
    r = run(["project.py", "run", "-o", "shear", "--pretend"], dict(env, CONFSUSP_SHEAR_RANKS="2"),
            check=False)  # fmt: skip
    assert r.returncode == 2 and "needs the HOOMD-blue engine" in r.stderr
    assert "Traceback" not in r.stderr
    r = run(["project.py", "status"], dict(env, CONFSUSP_SHEAR_RANKS="two"), check=False)
    assert r.returncode == 2 and "a number of MPI ranks" in r.stderr
    # the default: no launcher
    r = run(["project.py", "run", "-o", "shear", "--pretend"], env)
    assert "mpiexec" not in r.stdout


@pytest.mark.skipif(shutil.which("sbatch") is not None, reason="a SLURM machine")
def test_submit_on_a_workstation_says_what_works(env):
    # issue 15: NoSchedulerError was a traceback; it now names the commands that work
    small_init(env)
    for extra in ({}, {"SIGNAC_FLOW_ENVIRONMENT": "DefaultSlurmEnvironment"}):
        r = run(["project.py", "submit", "-o", "build"], dict(env, **extra), check=False)
        assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
        assert "python project.py run" in r.stderr and "SlurmPreview" in r.stderr
    preview = dict(env, SIGNAC_FLOW_ENVIRONMENT="SlurmPreview")
    r = run(["project.py", "submit", "--pretend", "-o", "build", "-n", "1"], preview)
    assert "#SBATCH --cpus-per-task=1" in r.stdout and "project.py run -o build -j" in r.stdout
    r = run(["project.py", "submit", "-o", "build", "-n", "1"], preview, check=False)
    assert r.returncode == 1 and "add --pretend" in r.stderr and "Traceback" not in r.stderr


def test_row_workflow_file_and_actions(env):
    wf = tomllib.loads((PROJ / "workflow.toml").read_text())
    names = [a["name"] for a in wf["action"]]
    assert names == [
        "build",
        "relax",
        "shear",
        "rheology",
        "structure",
        "brownian",
        "stokesian",
        "figures",
    ]
    small_init(env)
    ws = Path(env["CONFSUSP_PROJECT"]) / "workspace"
    dirs = sorted(str(p) for p in ws.iterdir())
    for a in wf["action"]:
        r = run(["actions.py", a["name"], *dirs], env, check=False)
        assert r.returncode == 0, r.stderr
        for d in dirs:
            for product in a["products"]:
                assert (Path(d) / product).is_file(), (a["name"], product)
    r = run(["actions.py", "nonsense"], env, check=False)
    assert r.returncode == 2 and "usage" in r.stderr
