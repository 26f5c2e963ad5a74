"""The HOOMD-blue component under MPI domain decomposition gives the serial run's trajectory.

``mpi_run.py`` runs a cell serially and under ``mpirun -n 2`` and ``-n 4`` (oversubscribed
on a 2-core machine) for 1000 steps and saves the final state by particle tag and the
logged stresses (every 100 steps, from a log writer inside the run):

* confined: 80 bidisperse spheres between two walls of 144 particles each, lubricating
  walls, top wall oscillating (``OscillatoryWall``), decompositions along z and x-z;
* bulk: 120 bidisperse spheres in a sheared Lees-Edwards box (``LeesEdwards``), split
  along y as well, so that ghosts cross the sheared boundary;
* both again with the squeeze implicit (``squeeze="implicit"``, spheres 100 times
  lighter, beyond the explicit step's limit): every rank gathers the squeeze terms and
  the spheres' velocities and solves the whole system in tag order, so the kick does not
  depend on the decomposition (solver tolerance 1e-12 here).

Positions, velocities, angular momenta and stresses agree to round-off (measured 1e-15
to 1e-12; tolerance 1e-10 of each array's largest entry). What makes this work: ghosts'
angular velocities are shared by tag (HOOMD-blue 4.x does not send ghost angular
momenta), a ghost sent across the sheared y boundary carries its image's velocity jump,
``LeesEdwards`` wraps with the global box (so the velocity shift is applied where a
particle crosses, not lost in the migration), and the logged totals are those of the
step's own evaluation. Brownian dynamics with ``HeyesMelrose`` (150 overlapping
bidisperse spheres, 1000 steps) also matches: the updater asks for the ghosts' radii,
which HOOMD-blue sends only on request (without them 55 of 150 spheres were off after one
step).

Skipped, with the reason shown, where HOOMD-blue (built with MPI), the component or
``mpirun`` is not available.
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hoomd_support import require_hoomd  # noqa: E402

hoomd = require_hoomd()
if not hoomd.version.mpi_enabled:
    pytest.skip("HOOMD-blue was built without MPI", allow_module_level=True)
MPIRUN = shutil.which("mpirun") or shutil.which("mpiexec")
if MPIRUN is None:
    pytest.skip("no mpirun or mpiexec on PATH", allow_module_level=True)

SCRIPT = Path(__file__).with_name("mpi_run.py")
STEPS = 1000
SAME = 1e-10


def _mpi_prefix(ranks):
    cmd = [MPIRUN, "-n", str(ranks)]
    version = subprocess.run([MPIRUN, "--version"], capture_output=True, text=True).stdout
    if "Open MPI" in version or "OpenRTE" in version:
        cmd.append("--oversubscribe")  # 4 ranks on fewer cores
    return cmd


def _env():
    env = dict(os.environ, OMP_NUM_THREADS="1")
    # Open MPI refuses to start as root unless told (containers, CI)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def _run(tmp, case, ranks=None, decomposition=None):
    out = tmp / f"{case}_{ranks}_{decomposition}.npz"
    cmd = [] if ranks is None else _mpi_prefix(ranks)
    cmd += [sys.executable, str(SCRIPT), case, str(STEPS), str(out)]
    if decomposition:
        cmd += [str(v) for v in decomposition]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=_env())
    assert res.returncode == 0, res.stderr[-3000:]
    return np.load(out)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serial")
    cases = ("confined", "bulk", "brownian", "confined_implicit", "bulk_implicit")
    return {case: _run(tmp, case) for case in cases}


@pytest.mark.parametrize(
    "case, ranks, decomposition",
    [("confined", 2, (1, 1, 2)), ("confined", 4, (2, 1, 2)),
     ("bulk", 2, (1, 2, 1)), ("bulk", 4, (2, 2, 1)),
     ("confined_implicit", 2, (1, 1, 2)), ("bulk_implicit", 4, (2, 2, 1))],
)  # fmt: skip
def test_domain_decomposition_gives_the_serial_trajectory(
    serial, tmp_path, case, ranks, decomposition
):
    ref = serial[case]
    got = _run(tmp_path, case, ranks, decomposition)
    box = ref["box"]
    d = got["position"] - ref["position"]
    for axis in (0, 2):  # wraps in x or z may differ by a box length
        d[:, axis] -= box[axis] * np.round(d[:, axis] / box[axis])
    assert np.abs(d).max() < SAME * np.abs(ref["position"]).max()
    for name in ("velocity", "angmom", "stresses"):
        scale = np.abs(ref[name]).max()
        assert np.abs(got[name] - ref[name]).max() < SAME * scale, name
    if case.startswith("bulk"):
        assert np.abs(ref["image"][:, 1]).sum() > 0  # spheres crossed the sheared faces


@pytest.mark.parametrize("ranks, decomposition", [(2, (1, 1, 2)), (4, (1, 2, 2))])
def test_heyes_melrose_under_domain_decomposition(serial, tmp_path, ranks, decomposition):
    # Brownian steps (random forces keyed by particle tag) and the Heyes-Melrose rule on
    # overlapping spheres: the rule reads the radii of ghosts, which the updater requests
    ref = serial["brownian"]
    got = _run(tmp_path, "brownian", ranks, decomposition)
    box = ref["box"]
    d = got["position"] - ref["position"]
    d -= box[:3] * np.round(d / box[:3])
    assert np.abs(d).max() < SAME * np.abs(ref["position"]).max()
    scale = np.abs(ref["stresses"]).max()
    assert np.abs(got["stresses"] - ref["stresses"]).max() < SAME * scale


@pytest.mark.parametrize("launcher", ["row", "flow"])
def test_a_signac_jobs_shear_runs_on_two_ranks(tmp_path, launcher):
    # the shear launched on 2 ranks with the HOOMD engine, as row's recipe does it
    # (docs/engines/hoomd.md: the shear action under the mpi launcher) and as signac-flow
    # does with CONFSUSP_SHEAR_RANKS=2 (`mpiexec -n 2 python project.py exec shear <id>`);
    # rank 0 alone writes the job's records, and the result is the serial one
    import json

    import signac

    from hoomd_confsusp.models import Inertial, OscillatoryShear, ShearCellSpec, Wall
    from hoomd_confsusp.workflow import operations as ops

    # 12a walls: each of two domains must be wider than twice the ghost layer (2.1 a)
    spec = ShearCellSpec(gap=2.0, phi=0.35, Lx=12.0, Lz=12.0,
                         wall=Wall(particle_diameter=0.2, lubrication=True),
                         protocol=OscillatoryShear(gamma0=0.1, cycles=1.0), seed=2,
                         frames_per_cycle=5, samples_per_cycle=50,
                         integrator=Inertial(stokes_number=2.0, self_drag=0.0))  # fmt: skip
    roots = [tmp_path / "serial", tmp_path / "mpi"]
    jobs = [signac.init_project(str(r)).open_job(spec.to_dict()).init() for r in roots]
    for job in jobs:
        ops.build_unguarded(job)
        ops.relax_unguarded(job)
    engine = "hoomd_confsusp.hoomd_engine:run_shear"
    ops.shear_unguarded(jobs[0], progress=False, engine=engine)
    if launcher == "row":
        code = ("import signac, sys; from hoomd_confsusp.workflow import operations as ops; "
                f"job = signac.get_project({str(roots[1])!r}).open_job(id={jobs[1].id!r}); "
                f"ops.shear_unguarded(job, progress=False, engine={engine!r})")  # fmt: skip
        cmd, cwd, env = [sys.executable, "-c", code], None, _env()
    else:
        project = Path(__file__).resolve().parents[2] / "projects" / "confinement"
        cmd = [sys.executable, str(project / "project.py"), "exec", "shear", jobs[1].id]
        env = dict(_env(), CONFSUSP_PROJECT=str(roots[1]), CONFSUSP_SHEAR_ENGINE=engine,
                   CONFSUSP_SHEAR_RANKS="2")  # fmt: skip
        cwd = str(tmp_path)
    res = subprocess.run(_mpi_prefix(2) + cmd, capture_output=True, text=True, timeout=600,
                         env=env, cwd=cwd)  # fmt: skip
    assert res.returncode == 0, res.stderr[-3000:]
    done = json.loads(Path(jobs[1].fn("shear_complete.json")).read_text())
    assert done["mpi_ranks"] == 2 and done["engine"] == engine
    serial = json.loads(Path(jobs[0].fn("summary.json")).read_text())
    mpi = json.loads(Path(jobs[1].fn("summary.json")).read_text())
    assert mpi["mpi_ranks"] == 2
    # the engine runs frame by frame (sim.run per frame) and each run() call re-evaluates
    # the forces under MPI (see the module docstring): 3e-7 relative here, not round-off
    for key in ("eta_star", "eta_star_hydro", "eta_star_contact", "eta_star_wall"):
        assert mpi[key] == pytest.approx(serial[key], rel=1e-5), key
