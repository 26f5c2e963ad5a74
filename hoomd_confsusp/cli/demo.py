"""``confsusp demo``: the reduced confinement study, end to end, in a few minutes.

Creates a signac project in ``--out`` (default ``./confsusp-demo``), adds the
``reduced`` preset's state points (a small box, a few cycles, a handful of gaps at
phi = 0.52 plus phi = 0.38 and bidisperse r = 1, 3 side sweeps, each with its bulk
Lees-Edwards reference), runs build, relax, shear, rheology and structure on every
job, and brownian + stokesian (Stokesian-dynamics viscosity of Brownian-dynamics frames,
as in the seed) on the phi = 0.52 monodisperse confined jobs, with a progress display,
and draws the seed's aggregate figures into ``<out>/figures/``. Running it again skips
finished work (and resumes an interrupted shear or Stokesian evaluation); a job that
fails is reported by name and the others go on.
"""

from __future__ import annotations

import json
import os
import sys

#: Demo defaults: chosen so that the real engine finishes in well under 15 minutes on
#: two cores (see the notes of the workflow); ``--quick`` halves the work.
DEMO_ARGS = {"L": 8.0, "cycles": 3}

#: The lubrication-repulsion operations (``--lubrication-repulsion-first``).
LR_OPERATIONS = ("build", "relax", "shear", "rheology", "structure")


def add_parser(subparsers) -> None:
    """Register the ``demo`` subcommand."""
    p = subparsers.add_parser(
        "demo",
        help="run the reduced confinement study and draw the seed's figures",
        description=__doc__,
    )
    p.add_argument("--out", default="confsusp-demo", help="project directory "
                   "(default: ./confsusp-demo)")  # fmt: skip
    p.add_argument("--preset", default="reduced", help="study preset (default: reduced; "
                   "'seed' is the cluster-sized full study)")  # fmt: skip
    p.add_argument(
        "--box",
        type=float,
        default=None,
        help=f"wall size Lx = Lz [a] (reduced preset; default {DEMO_ARGS['L']:g})",
    )
    p.add_argument(
        "--cycles",
        type=float,
        default=None,
        help=f"shear cycles (reduced preset; default {DEMO_ARGS['cycles']:g})",
    )
    p.add_argument(
        "--gaps",
        type=float,
        nargs="+",
        default=None,
        help="H/2a of the phi = 0.52 sweep (reduced preset)",
    )
    p.add_argument("--replicas", type=int, default=None, help="replicas per state point")
    p.add_argument(
        "-j",
        "--processes",
        type=int,
        default=None,
        help="jobs run at once (default: the number of cores, at most 2)",
    )
    p.add_argument(
        "--engine",
        default=None,
        help="shear engine 'module:function' (default: the embedded engine; "
        "'hoomd_confsusp.workflow.synthetic:run_shear' makes fake data fast)",
    )
    p.add_argument(
        "--retry-failed",
        action="store_true",
        help="clear the error records of failed jobs and try them again",
    )
    p.add_argument(
        "--sd-particles",
        type=int,
        default=None,
        help="spheres of the Brownian runs evaluated by Stokesian dynamics "
        "(default: the preset's; reduced: 100)",
    )
    p.add_argument(
        "--sd-frames",
        type=int,
        default=None,
        help="Brownian frames evaluated by Stokesian dynamics per job (reduced: 3)",
    )
    p.add_argument(
        "--sd-method",
        choices=("dense", "matrix_free"),
        default=None,
        help="Stokesian-dynamics solver (default: the preset's; reduced: dense)",
    )
    p.add_argument(
        "--no-stokesian",
        action="store_true",
        help="skip the Brownian-dynamics + Stokesian-dynamics operations",
    )
    p.add_argument(
        "--lubrication-repulsion-first",
        action="store_true",
        help="run only build, relax, shear, rheology and structure now (every job's "
        "lubrication-repulsion result first); brownian and stokesian stay pending for a "
        "later run without this flag",
    )
    p.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    p.set_defaults(func=run)


def _preset_args(args) -> dict:
    if args.preset != "reduced":
        kw = {}
    else:
        kw = dict(DEMO_ARGS)
        if args.box is not None:
            kw["L"] = args.box
        if args.cycles is not None:
            kw["cycles"] = args.cycles
        if args.gaps is not None:
            kw["gaps"] = tuple(args.gaps)
    if args.replicas is not None:
        kw["replicas"] = args.replicas
    return kw


def run(args) -> int:
    """Run the demo; return 0 if every job completed, 1 if some failed or were skipped.

    Ctrl-C stops it promptly (queued jobs cancelled, running ones terminated, all
    resumable) and returns 130.
    """
    from hoomd_confsusp.workflow import presets, runner

    if args.preset != "reduced" and (args.box or args.cycles or args.gaps):
        raise ValueError("--box, --cycles and --gaps apply to the reduced preset only")
    root = os.path.abspath(args.out)
    problems = []
    project, jobs = runner.init_study(
        root,
        args.preset,
        stokesian=presets.stokesian_overrides_from_args(args),
        on_unreadable=problems.append,
        **_preset_args(args),
    )
    for msg in problems:
        print(f"confsusp demo: skipping {msg}", file=sys.stderr)
    if args.retry_failed:
        n = runner.clear_errors(jobs)
        print(f"cleared {n} error record(s)", file=sys.stderr)
    procs = args.processes or min(2, os.cpu_count() or 1)
    print(f"confsusp demo: {len(jobs)} jobs in {root} ({procs} at a time)", file=sys.stderr)
    try:
        report = runner.run_study(root, processes=procs, engine=args.engine,
                                  progress=not args.no_progress, jobs=jobs,
                                  operations=LR_OPERATIONS if args.lubrication_repulsion_first
                                  else None)  # fmt: skip
    except KeyboardInterrupt:
        print(f"\nconfsusp demo: interrupted; finished work is kept and no job is marked "
              f"failed: run `confsusp demo --out {args.out}` (same options) again to resume",
              file=sys.stderr)  # fmt: skip
        return 130
    report.problems = problems + report.problems
    with open(os.path.join(root, "demo_report.json"), "w", encoding="utf-8") as fh:
        json.dump(report.to_dict(), fh, indent=2)
    m = report.manifest or {}
    fig_dir = os.path.join(root, runner.FIGURE_DIR)
    print(f"confsusp demo: {len(report.completed)} run now, {len(report.skipped)} already "
          f"done, {len(report.failed)} failed; {report.wall_time_s:.0f} s")  # fmt: skip
    print(f"figures ({len(m.get('figures', {}))}) and results.csv in {fig_dir}")
    fit = m.get("fit_viscosity_xi")
    if fit:
        print(f"|eta*|/eta_bulk against xi: slope {fit['slope']:.3g}, R = {fit['R']:.3f} "
              f"over {fit['n']} gaps (seed: R = 0.8031)")  # fmt: skip
    for line in _hydro_lines(root):
        print(line)
    for name, why in (m.get("skipped") or {}).items():
        print(f"  not drawn: {name} ({why})")
    for msg in report.failed.values():
        print(f"  FAILED {msg}", file=sys.stderr)
    for msg in report.problems:
        print(f"  SKIPPED {msg}", file=sys.stderr)
    if m.get("synthetic"):
        print("NOTE: made with the synthetic engine; the numbers are invented", file=sys.stderr)
    return 1 if report.failed or report.problems else 0


def _hydro_lines(root) -> list[str]:
    """One line per gap: the LR runs' and the SD hydrodynamic viscosities (results.csv)."""
    import csv

    from hoomd_confsusp.workflow import runner

    path = os.path.join(root, runner.FIGURE_DIR, "results.csv")
    try:
        with open(path, encoding="utf-8") as fh:
            rows = [r for r in csv.DictReader(fh) if r.get("sd_eta")]
    except OSError:
        return []
    out = []
    if rows:
        out.append("hydrodynamic viscosity / eta_f (LR runs | SD of BD frames | LR on BD frames):")
    for r in rows:
        out.append(f"  H/2a {r['gap']:>5}: {r['lr_hydro'] or '-':>8} | {r['sd_eta']:>8} +- "
                   f"{r['sd_eta_err'] or '-'} | {r['sd_eta_lr_frozen'] or '-'}")  # fmt: skip
    return out
