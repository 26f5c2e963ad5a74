"""Run the seed's phi = 0.52 monodisperse series at the seed's own box, gap after gap.

The ``seed_all_implicit`` preset (60a walls, 10 cycles, every pair lubrication term
implicit; the same normalised viscosity as the ``seed`` preset at H/2a = 3, see
``results-medium/README.md``) holds 186 jobs; this runs the ones asked for, one at a time
(one core), in the order given, each resumable from its own checkpoint: interrupt it and
run the same command again.

Run:  nohup nice -n 5 python run_seed_series.py --gaps bulk 2.0 2.75 3.25 2.25 4.0 &

Then ``python seed_box.py --project seed --out results-medium/seed-box`` reads what the
jobs hold. Job folders are not committed (``seed/`` is ignored); ``--stash DIR`` copies
the folders of unfinished jobs to DIR and ``--unstash DIR`` copies them back before
running, so a job can go on in a later checkout from a copy kept outside the repository
(a confined job's folder holds 0.8-1.0 GB of trajectory: the wall particles are written
in every frame; too large to commit).
"""

from __future__ import annotations

import argparse
import pathlib
import shutil

from hoomd_confsusp.cli.demo import LR_OPERATIONS
from hoomd_confsusp.workflow import runner


def pick(jobs, gap):
    """The phi = 0.52 monodisperse replica-0 job at ``gap`` (None: the bulk)."""
    out = [j for j in jobs
           if j.sp["phi"] == 0.52 and len(j.sp["species"]) == 1 and j.sp["replica"] == 0
           and (j.sp["gap"] is None if gap is None else j.sp["gap"] == gap)]  # fmt: skip
    if len(out) != 1:
        raise SystemExit(f"run_seed_series.py: {len(out)} jobs at gap {gap}, expected one")
    return out[0]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--project", default="seed")
    parser.add_argument("--preset", default="seed_all_implicit")
    parser.add_argument("--gaps", nargs="+",
                        default=["bulk", "2.0", "2.75", "3.25", "2.25", "4.0"],
                        help="H/2a values in order ('bulk': the bulk cell)")  # fmt: skip
    parser.add_argument("--unstash", help="copy job folders from this directory first")
    parser.add_argument("--stash", help="only copy the unfinished jobs' folders here, then stop")
    args = parser.parse_args(argv)
    gaps = [None if g == "bulk" else float(g) for g in args.gaps]
    workspace = pathlib.Path(args.project) / "workspace"
    if args.unstash:
        for d in sorted(pathlib.Path(args.unstash).iterdir()):
            if d.is_dir() and not (workspace / d.name).exists():
                shutil.copytree(d, workspace / d.name)
                print("restored", d.name)
    project, jobs = runner.init_study(args.project, preset=args.preset, replicas=1)
    todo = [pick(jobs, g) for g in gaps]
    if args.stash:
        from hoomd_confsusp.workflow import operations as ops

        stash = pathlib.Path(args.stash)
        for job in todo:
            if ops.pending_operations(job, LR_OPERATIONS) and any(pathlib.Path(job.path).iterdir()):
                shutil.copytree(job.path, stash / job.id, dirs_exist_ok=True)
                print("stashed", job.id, job.sp["gap"])
        return 0
    for job in todo:
        print("gap", job.sp["gap"], "job", job.id, flush=True)
        runner.run_study(args.project, processes=1, jobs=[job], operations=LR_OPERATIONS,
                         figures=False)  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
