"""signac-flow project of the confinement study (seed: Ramaswamy et al.).

    python init.py                      # state points (reduced preset)
    python project.py status -d         # what is done, eligible, failed
    python project.py run               # run everything eligible, idempotently
    python project.py run -o shear -j <job id>
    SIGNAC_FLOW_ENVIRONMENT=DefaultSlurmEnvironment python project.py submit --pretend
    SIGNAC_FLOW_ENVIRONMENT=SlurmPreview python project.py submit --pretend   # no SLURM here

Operations (build, relax, shear, rheology, structure; brownian -> stokesian for the
Stokesian-dynamics viscosity of Brownian frames) are thin wrappers of
:mod:`hoomd_confsusp.workflow.operations`; pre and post conditions are files in the
job directories (see :mod:`hoomd_confsusp.workflow.jobs`), so ``run`` resumes after an
interruption and skips finished work. A failed operation writes ``confsusp_error.json`` and is
reported by job; the other jobs go on (``python init.py --clear-errors`` to retry), and
``run`` then names every failure and exits with status 1.
``figures`` aggregates all jobs once every job is complete or failed.

The project is this folder unless ``CONFSUSP_PROJECT`` names another (for
instance the demo's ``confsusp-demo``). SLURM scripts use ``templates/script.sh``.
"""

import os
import sys

from flow import FlowProject, aggregator
from flow.environment import DefaultSlurmEnvironment
from flow.errors import NoSchedulerError, SubmitError
from flow.scheduling.slurm import SlurmScheduler

from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import operations as ops
from hoomd_confsusp.workflow import runner

HERE = os.path.dirname(os.path.abspath(__file__))

#: Wall time (hours) of a shear job per 1000 spheres and cycle; scale for your machine.
#: Measured on this project's 2-core development machine with the embedded engine's
#: overdamped integrator at self_drag 0.01 (the medium preset, 16a walls, 10 cycles;
#: `results-medium/costs.csv`): with the reused-Cholesky solver, 444 and 464 CPU s for
#: H/2a = 4.25 and 4.5 (270 and 286 spheres, 12800 wall particles: 0.046 CPU hours per
#: 1000 spheres and cycle); before it 0.054-0.07 at H/2a = 2-2.5 (127-159 spheres) and
#: about 5 times more per job at H/2a = 3-4; peak memory 170-520 MB. The cost is set as
#: much by the wall particles as by the spheres; the default of 0.5 leaves a factor 5
#: or more of margin. The seed preset's inertial model (squeeze implicit, 60a walls of
#: 0.1a particles): 0.21 CPU hours per cycle at H/2a = 3, 2,681 spheres (0.08 per 1000
#: spheres and cycle; `bench_hoomd.py --cases seed` and the seed job's log).
SHEAR_HOURS_PER_KSPHERE_CYCLE = float(os.environ.get("CONFSUSP_HOURS_PER_KSPHERE_CYCLE", 0.5))


class _PreviewScheduler(SlurmScheduler):
    """SLURM without a queue: nothing to query, and submit only prints (``--pretend``)."""

    def jobs(self):
        """No cluster jobs (there is no ``squeue`` to ask)."""
        return iter(())

    def submit(self, script, *, pretend=False, **kwargs):
        """Print the job script; refuse a real submission."""
        if not pretend:
            raise SubmitError(
                "SlurmPreview only prints job scripts: add --pretend, or submit on the cluster"
            )
        return super().submit(script, pretend=True, **kwargs)

    @classmethod
    def is_present(cls):
        """Never detected: chosen with ``SIGNAC_FLOW_ENVIRONMENT=SlurmPreview`` only."""
        return False


class SlurmPreview(DefaultSlurmEnvironment):
    """This project's SLURM job scripts on a machine without SLURM (``submit --pretend``)."""

    scheduler_type = _PreviewScheduler


NO_SCHEDULER_HELP = (
    "project.py: submit needs a scheduler, and this machine has none that flow can use "
    "(SLURM: sbatch and squeue). Here, run the operations with `python project.py run` "
    "(e.g. `python project.py run -o build relax`); to print the SLURM job scripts "
    "without SLURM: `SIGNAC_FLOW_ENVIRONMENT=SlurmPreview python project.py submit "
    "--pretend -o shear`"
)


class Confinement(FlowProject):
    """The confinement study; templates always come from this folder."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._template_dir = os.path.join(HERE, "templates")


def shear_walltime(job):
    """Requested hours for one shear job, from its size and cycles (at least 1)."""
    try:
        sp = J.statepoint_of(job)
        n = ops.cell_geometry(ops.J.load_spec(job)).get("n_particles_estimate", 1000)
        cycles = sp["protocol"].get("cycles", sp["protocol"].get("strain_total", 10))
        return max(1.0, round(SHEAR_HOURS_PER_KSPHERE_CYCLE * n / 1000 * cycles, 1))
    except Exception:  # noqa: BLE001 (a bad state point fails in build, not here)
        return 1.0


def not_failed(job):
    return not J.failed(job)


@Confinement.label
def failed(job):
    rec = J.read_error(job)
    return f"failed in {rec.get('operation', '?')}" if rec else False


@Confinement.label
def bulk(job):
    return J.is_bulk(job)


@Confinement.pre(not_failed)
@Confinement.post(J.is_built)
@Confinement.operation(directives={"np": 1, "walltime": 0.1})
def build(job):
    """Validate the state point and write confsusp_build.json."""
    ops.build(job)


@Confinement.pre(not_failed)
@Confinement.pre.after(build)
@Confinement.post(J.is_relaxed)
@Confinement.operation(directives={"np": 1, "walltime": 0.5})
def relax(job):
    """Build and relax the initial cell; write init.gsd."""
    ops.relax(job)


def shear_threads(job):
    """Engine threads of one shear job: 1, since a submission runs many jobs side by side.

    Raise it (for instance for the N >= 2000 cells, on nodes with cores to spare): the
    directive then asks the scheduler for the cores and the operation uses them; the
    results do not depend on it.
    """
    return 1


HOOMD_ENGINE = "hoomd_confsusp.hoomd_engine:run_shear"


def shear_ranks(job=None):
    """MPI ranks of a shear job, the same for all: ``CONFSUSP_SHEAR_RANKS`` (0: no launcher).

    Only the HOOMD-blue engine (``CONFSUSP_SHEAR_ENGINE=hoomd_confsusp.hoomd_engine:run_shear``)
    runs a shear on several ranks; with 2 or more flow launches the operation as
    ``mpiexec -n N python project.py exec shear <job>`` (``run`` and ``submit`` alike) and
    the job's records are written by rank 0.
    """
    raw = os.environ.get("CONFSUSP_SHEAR_RANKS", "0")
    try:
        ranks = int(raw)
    except ValueError:
        raise ValueError(f"CONFSUSP_SHEAR_RANKS={raw!r}: give a number of MPI ranks") from None
    if ranks < 0:
        raise ValueError(f"CONFSUSP_SHEAR_RANKS={ranks}: give 0 or more MPI ranks")
    if ranks > 1 and os.environ.get("CONFSUSP_SHEAR_ENGINE") != HOOMD_ENGINE:
        raise ValueError(
            f"CONFSUSP_SHEAR_RANKS={ranks} needs the HOOMD-blue engine: export "
            f"CONFSUSP_SHEAR_ENGINE={HOOMD_ENGINE} (the embedded engine runs on one process)"
        )
    return ranks if ranks > 1 else 0


@Confinement.pre(not_failed)
@Confinement.pre.after(relax)
@Confinement.post(J.is_sheared)
@Confinement.operation(directives={"nranks": shear_ranks, "omp_num_threads": shear_threads,
                                   "walltime": shear_walltime, "memory": "4g"})  # fmt: skip
def shear(job):
    """Run (or resume) the shear; the engine checkpoints every frame."""
    ops.shear(job, progress=sys.stderr.isatty(), threads=shear_threads(job))


@Confinement.pre(not_failed)
@Confinement.pre.after(shear)
@Confinement.post(J.has_rheology)
@Confinement.operation(directives={"np": 1, "walltime": 0.1})
def rheology(job):
    """|eta*|, eta', eta'', the hydrodynamic and contact parts into the job document."""
    ops.rheology(job)


@Confinement.pre(not_failed)
@Confinement.pre.after(shear)
@Confinement.post(J.has_structure)
@Confinement.operation(directives={"np": 1, "walltime": 0.5})
def structure(job):
    """Layering xi, layers, bridges and regime over the last frames."""
    ops.structure(job)


def brownian_walltime(job):
    """Requested hours for the Brownian run: 0.25 us per sphere-step (measured, issue 7) x 3."""
    try:
        proto = ops.brownian_protocol(job, ops.stokesian_settings_of(job))
        steps = sum(s["steps"] for s in proto.schedule())
        return max(0.25, round(7.5e-7 * proto.n_particles * steps / 3600, 2))
    except Exception:  # noqa: BLE001
        return 1.0


@Confinement.pre(not_failed)
@Confinement.pre.after(build)
@Confinement.post(J.has_brownian)
@Confinement.operation(directives={"np": 1, "omp_num_threads": 1,
                                   "walltime": brownian_walltime})  # fmt: skip
def brownian(job):
    """Brownian dynamics (hard spheres, LJ walls) at the job's gap and phi; brownian/."""
    ops.brownian(job, progress=sys.stderr.isatty())


@Confinement.pre(not_failed)
@Confinement.pre.after(brownian)
@Confinement.post(J.has_stokesian)
@Confinement.operation(directives={"np": 1, "omp_num_threads": 1, "walltime": 4.0,
                                   "memory": "32g"})  # fmt: skip
def stokesian(job):
    """Stokesian-dynamics viscosity of the Brownian frames (resumable); stokesian.json.

    The solver is the study's setting (``init.py --sd-method``) unless
    ``CONFSUSP_STOKESIAN_METHOD`` names one.
    """
    ops.stokesian(job, log=print)


def _all_settled(*jobs):
    return all(J.is_settled(j) for j in jobs)


def _figures_current(*jobs):
    return runner.figures_up_to_date(jobs, _figure_dir(jobs))


def _figure_dir(jobs):
    return os.path.join(os.path.dirname(os.path.dirname(jobs[0].path)), runner.FIGURE_DIR)


@Confinement.pre(_all_settled)
@Confinement.post(_figures_current)
@Confinement.operation(aggregator=aggregator(), directives={"np": 1, "walltime": 0.5})
def figures(*jobs):
    """The seed's aggregate figures and results.csv into <project>/figures."""
    manifest = runner.make_figures(jobs, _figure_dir(jobs))
    print(f"figures: {sorted(manifest['figures'])} in {_figure_dir(jobs)}")


def _check_workspace(root):
    """Name jobs with unreadable state points before flow trips over them."""
    try:
        _, problems = runner.scan_workspace(root)
    except LookupError:
        return
    if problems:
        for msg in problems:
            print(f"project.py: {msg}", file=sys.stderr)
        sys.exit(2)


def _subcommand(argv):
    """The flow subcommand of a command line (``run``, ``status``, ...), or None."""
    return next((a for a in argv if not a.startswith("-")), None)


def _failed_jobs_status(root):
    """Name every failure of the project's jobs on stderr; return 1 if any, else 0."""
    jobs, _ = runner.scan_workspace(root)
    records = [J.read_error(j) for j in jobs if J.failed(j)]
    if not records:
        return 0
    print(f"project.py: {len(records)} job(s) failed:", file=sys.stderr)
    for rec in records:
        for failure in J.error_failures(rec):
            print(f"  FAILED {failure.get('message', '?')}", file=sys.stderr)
    print("project.py: fix the cause, then `python init.py --clear-errors` and run again",
          file=sys.stderr)  # fmt: skip
    return 1


if __name__ == "__main__":
    root = os.environ.get("CONFSUSP_PROJECT", HERE)
    try:  # a bad CONFSUSP_SHEAR_RANKS: its message, not flow's traceback
        shear_ranks(None)
    except ValueError as err:
        print(f"project.py: {err}", file=sys.stderr)
        sys.exit(2)
    _check_workspace(root)
    try:
        project = Confinement.get_project(root, search=False)
    except LookupError:
        print(f"project.py: no signac project in {root}: run `python init.py` first "
              "(or set CONFSUSP_PROJECT to an existing project)", file=sys.stderr)  # fmt: skip
        sys.exit(2)
    try:
        project.main()
    except NoSchedulerError:
        print(NO_SCHEDULER_HELP, file=sys.stderr)
        sys.exit(1)
    except SubmitError as err:
        print(f"project.py: {err}", file=sys.stderr)
        sys.exit(1)
    except RuntimeError as err:
        if "SLURM not available" not in str(err):  # squeue missing (DefaultSlurmEnvironment)
            raise
        print(NO_SCHEDULER_HELP, file=sys.stderr)
        sys.exit(1)
    # the operations record failures instead of raising (the other jobs go on): the
    # exit status says whether any job failed
    if _subcommand(sys.argv[1:]) == "run" and "--pretend" not in sys.argv:
        sys.exit(_failed_jobs_status(root))
