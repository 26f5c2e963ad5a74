"""Run a whole study without a scheduler: the plain-function driver behind ``confsusp demo``.

:func:`init_study` creates (or reopens) a signac project and adds a preset's state
points; :func:`run_study` runs every pending operation of every job (optionally
several jobs at once), then the aggregate figures. A job whose operation fails gets
an error record and the others go on; a second call skips finished work.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

from hoomd_confsusp.workflow import aggregate as A
from hoomd_confsusp.workflow import figures as F
from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import operations as ops
from hoomd_confsusp.workflow import presets

FIGURE_DIR = "figures"


def _unreadable_statepoint(job_id: str, reason) -> str:
    """The message for a job whose ``signac_statepoint.json`` cannot be read."""
    return (
        f"job {job_id}: signac_statepoint.json cannot be read ({reason}); "
        "restore it with `python init.py --repair` or remove the job"
    )


def init_study(root: str, preset: str = "reduced", stokesian: dict | None = None,
               on_unreadable=None, **preset_args):  # fmt: skip
    """Create or open the signac project at ``root`` and add a preset's state points.

    Args:
        root: project directory.
        preset: a key of :data:`hoomd_confsusp.workflow.presets.PRESETS`.
        stokesian: overrides of the preset's
            :class:`~hoomd_confsusp.workflow.presets.StokesianSettings` (for instance
            ``{"enabled": False}`` or ``{"frames": 1, "brownian": {"n_particles": 30}}``),
            stored in the project document under ``"stokesian"``, where the
            ``brownian`` and ``stokesian`` operations read them.
        on_unreadable: called with one message per existing job of the preset whose
            ``signac_statepoint.json`` cannot be read (default: print it to stderr);
            such a job is left out of the returned jobs, the others are kept.
        **preset_args: passed to the preset (``replicas``, ``L``, ``cycles``, ...).

    Returns:
        ``(project, jobs)``: the project and the (readable) jobs of the preset.

    Raises:
        ValueError: for an unknown preset or bad preset arguments.
    """
    import signac
    from signac.errors import JobsCorruptedError

    if on_unreadable is None:

        def on_unreadable(message):
            print(f"confsusp: skipping {message}", file=sys.stderr)

    specs = presets.get_preset(preset, **preset_args)
    sd = presets.stokesian_settings(preset, **(stokesian or {}))
    os.makedirs(root, exist_ok=True)
    try:
        project = signac.get_project(root, search=False)
    except LookupError:
        project = signac.init_project(root)
    jobs = []
    for s in specs:
        job = project.open_job(s.to_dict())
        try:
            jobs.append(job.init())
        except JobsCorruptedError:
            on_unreadable(_unreadable_statepoint(job.id, "the file is corrupted"))
    try:
        project.doc["stokesian"] = sd.to_dict()
    except Exception:  # noqa: BLE001 (the operations then use the reduced settings)
        pass
    try:
        project.doc.setdefault("presets", [])
        if preset not in project.doc["presets"]:
            project.doc["presets"] = [*project.doc["presets"], preset]
    except Exception:  # noqa: BLE001 (a broken project document is not fatal)
        pass
    return project, jobs


def scan_workspace(root: str) -> tuple[list, list[str]]:
    """Open every job of a project one by one.

    Returns:
        ``(jobs, problems)``: the readable jobs and one message per job directory whose
        state point cannot be read (instead of signac's project-wide error).
    """
    import signac

    project = signac.get_project(root, search=False)
    ws = os.path.join(project.path, "workspace")
    jobs, problems = [], []
    for name in sorted(os.listdir(ws)) if os.path.isdir(ws) else []:
        if not os.path.isdir(os.path.join(ws, name)):
            continue
        try:
            job = project.open_job(id=name)
            _ = J.statepoint_of(job)
            jobs.append(job)
        except Exception as err:  # noqa: BLE001
            problems.append(_unreadable_statepoint(name, err))
    return jobs, problems


def repair_statepoints(root: str) -> list[str]:
    """Rewrite corrupted ``signac_statepoint.json`` files from the job's ``spec.json``.

    Only where the state point in ``spec.json`` hashes to the job id.

    Returns:
        One message per job looked at.
    """
    from signac.job import calc_id

    msgs = []
    ws = os.path.join(root, "workspace")
    _, problems = scan_workspace(root)
    for p in problems:
        jid = p.split()[1].rstrip(":")
        spec_path = os.path.join(ws, jid, J.SPEC_FILE)
        try:
            with open(spec_path, encoding="utf-8") as fh:
                sp = json.load(fh)["statepoint"]
        except (OSError, ValueError, KeyError):
            msgs.append(f"job {jid}: no readable {J.SPEC_FILE}; cannot repair, remove the job")
            continue
        if calc_id(sp) != jid:
            msgs.append(f"job {jid}: {J.SPEC_FILE} does not match the job id; not repaired")
            continue
        with open(os.path.join(ws, jid, "signac_statepoint.json"), "w", encoding="utf-8") as fh:
            json.dump(sp, fh)
        msgs.append(f"job {jid}: state point restored from {J.SPEC_FILE}")
    return msgs


def figure_dir(project) -> str:
    """Where a project's aggregate figures go."""
    return os.path.join(project.path, FIGURE_DIR)


def figures_up_to_date(jobs, out_dir: str) -> bool:
    """Whether ``manifest.json`` in ``out_dir`` matches the jobs' current results."""
    try:
        with open(os.path.join(out_dir, "manifest.json"), encoding="utf-8") as fh:
            return json.load(fh).get("fingerprint") == A.fingerprint(jobs)
    except (OSError, ValueError):
        return False


def make_figures(jobs, out_dir: str, warn=None) -> dict:
    """Aggregate the jobs and draw the figures into ``out_dir``; return the manifest."""
    jobs = list(jobs)
    rows = A.summarize(A.collect(jobs, warn))
    return F.make_figures(rows, out_dir, fingerprint=A.fingerprint(jobs))


def _job_cost(job) -> float:
    try:
        sp = job.statepoint
        g = sp["gap"] if sp["gap"] is not None else sp["Lx"] / 2
        return float(sp["Lx"]) * float(sp["Lz"]) * g
    except Exception:  # noqa: BLE001
        return 0.0


def _ignore_sigint() -> None:
    """Worker initializer: ignore Ctrl-C, which the parent handles.

    A terminal sends SIGINT to the whole process group; the parent cancels the queue and
    terminates the workers (:func:`_stop_pool`).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel the queued jobs and terminate the running workers (after Ctrl-C).

    A terminated job keeps what its operations have written (every product is written
    atomically and the shear engine checkpoints each frame), so it resumes on the next
    run.
    """
    # the executor has no public way to stop running workers before Python 3.14
    workers = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in workers:
        proc.terminate()
    for proc in workers:
        proc.join(timeout=10)


def _worker(path: str, engine: str | None, operations=None,
            threads: int | None = None) -> tuple[str, bool, list[str]]:  # fmt: skip
    import signac

    job = signac.get_job(path)
    before = ops.pending_operations(job, operations)
    ok = ops.run_job(job, progress=False, engine=engine, operations=operations, threads=threads)
    return job.id, ok, before


@dataclass
class StudyReport:
    """What :func:`run_study` did."""

    completed: list = field(default_factory=list)
    failed: dict = field(default_factory=dict)
    skipped: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    manifest: dict | None = None
    wall_time_s: float = 0.0

    def to_dict(self) -> dict:
        """JSON-ready dictionary."""
        return dict(self.__dict__)


def run_study(
    root: str,
    processes: int = 1,
    engine=None,
    progress: bool = True,
    figures: bool = True,
    jobs=None,
    log=None,
    operations=None,
    threads: int | None = None,
) -> StudyReport:
    """Run every pending operation of every job of the project at ``root``, then figures.

    Args:
        root: the signac project directory.
        processes: jobs run at the same time (1: in this process, with the engine's
            progress bar).
        engine: shear engine (see :func:`operations.resolve_engine`); must be a
            ``"module:function"`` string when ``processes > 1``.
        progress: show progress bars.
        figures: draw the aggregate figures afterwards.
        jobs: restrict to these jobs (default: all).
        log: callable for messages (default: print to stderr).
        operations: run only these operation names (for example the
            lubrication-repulsion ones, leaving ``brownian`` and ``stokesian`` for
            later); None runs all.
        threads: threads of the compiled loops per job (None: one, or row's
            ``ACTION_THREADS_PER_PROCESS``; see :func:`operations.job_threads`), in this
            process and in each worker.

    Returns:
        A :class:`StudyReport`.

    Raises:
        KeyboardInterrupt: after Ctrl-C, once the queued jobs are cancelled and the
            running workers terminated; no error record is written, so every job
            resumes on the next call.
    """
    import signac
    from tqdm.auto import tqdm

    log = log or (lambda m: print(m, file=sys.stderr))
    t0 = time.perf_counter()
    report = StudyReport()
    if jobs is None:
        jobs, report.problems = scan_workspace(root)
        for p in report.problems:
            log(f"confsusp: skipping {p}")
    jobs = sorted(jobs, key=_job_cost)
    todo = [j for j in jobs if ops.pending_operations(j, operations)]
    for j in jobs:
        if J.failed(j):
            rec = J.read_error(j) or {}
            report.failed[j.id] = rec.get("message", "failed earlier")
            log(f"confsusp: not retrying {rec.get('message', j.id)} (clear with --retry-failed)")
        elif not ops.pending_operations(j, operations):
            report.skipped.append(j.id)
    bar = tqdm(total=len(todo), desc="jobs", unit="job", disable=not progress or not todo,
               position=0)  # fmt: skip
    try:
        if processes <= 1 or len(todo) <= 1:
            for job in todo:
                bar.set_postfix_str(J.describe(job)[4:40])
                ok = ops.run_job(job, progress=progress, engine=engine, operations=operations,
                                 threads=threads)  # fmt: skip
                _tally(report, job, ok)
                bar.update()
        else:
            if callable(engine):
                raise ValueError("with processes > 1 give the engine as 'module:function'")
            _run_pool(todo, processes, engine, report, bar, operations, threads)
    finally:
        bar.close()
    if figures:
        project = signac.get_project(root, search=False)
        out = figure_dir(project)
        if figures_up_to_date(jobs, out):
            with open(os.path.join(out, "manifest.json"), encoding="utf-8") as fh:
                report.manifest = json.load(fh)
        else:
            report.manifest = make_figures(jobs, out, warn=log)
    report.wall_time_s = time.perf_counter() - t0
    return report


def _run_pool(todo, processes, engine, report, bar, operations=None, threads=None) -> None:
    """Run the jobs ``todo`` in ``processes`` worker processes; stop them on Ctrl-C."""
    with ProcessPoolExecutor(max_workers=processes, initializer=_ignore_sigint) as pool:
        try:
            futs = {pool.submit(_worker, j.path, engine, operations, threads): j for j in todo}
            for fut in as_completed(futs):
                job = futs[fut]
                try:
                    _, ok, _ = fut.result()
                except Exception as err:  # noqa: BLE001 (a crashed worker: record, go on)
                    J.record_error(job, "run", err)
                    ok = False
                _tally(report, job, ok)
                bar.set_postfix_str(J.describe(job)[4:40])
                bar.update()
        except KeyboardInterrupt:
            # without this the executor's exit would wait for every queued job
            _stop_pool(pool)
            raise


def _tally(report, job, ok):
    if ok:
        report.completed.append(job.id)
    else:
        rec = J.read_error(job) or {}
        report.failed[job.id] = rec.get("message", "failed")


def clear_errors(jobs) -> int:
    """Remove the error records of the jobs; return how many were cleared."""
    return sum(J.clear_error(j) for j in jobs)
