"""Finite-size, protocol and model-fidelity checks that decide the study's preset (issue 12).

Three groups of shear-cell runs, all at phi = 0.52, monodisperse, rough walls of
0.1-diameter particles that lubricate (the presets' walls):

* ``fidelity``: the seed's model (inertial velocity Verlet at St = 0.01, no one-body
  drag) against the overdamped integrator with the full one-body drag (self_drag 1)
  and with the drag reduced (0.01, 0.001), at H/2a = 2.5, 3.5, 4 and in the bulk,
  8a x 8a walls, 3 cycles (last 2 analysed). What the drag changes decides the model.
* ``size``: the chosen model at H/2a = 3, 3.5, 4 with Lx = Lz = 8, 16, 24, 32 a (and
  bulk boxes of edge 8, 12, 16 a), 3 cycles.
* ``cycles``: the chosen model and size (16a; bulk 12a) with 10 cycles; |eta*| is
  evaluated over the last cycle of the first 3, 5 and 10 cycles (the same run,
  re-analysed), so the 3-, 5- and 10-cycle protocols differ only in how long the
  transient lasted. Their first 3 cycles (last 2 analysed) are also the size group's
  rows at the chosen size: the integration is deterministic and does not depend on
  the planned duration, so a 3-cycle run would repeat them step for step.

Usage (from this folder; resumable: run it again to go on)::

    python convergence.py list
    python convergence.py run --group fidelity --only inertial   # the slow ones
    python convergence.py run --group fidelity --skip inertial
    python convergence.py run --group size cycles
    python convergence.py table          # -> convergence/convergence.csv, .md, figure
    python convergence.py import medium  # finished runs -> the medium study's same jobs

Runs live in ``convergence/runs/<name>/`` (not committed; the summaries and the table
are). Set ``--model`` of the size and cycle groups with ``CONFSUSP_CONVERGENCE_DRAG``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pathlib
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
OUT = HERE / "convergence"
RUNS = OUT / "runs"

FIDELITY_GAPS = (2.5, 3.5, 4.0)
SIZE_GAPS = (3.0, 3.5, 4.0)
SIZES = (8.0, 16.0, 24.0, 32.0)
BULK_SIZES = (8.0, 12.0, 16.0)
#: The overdamped integrator's step (the reduced preset's: displacement and strain).
MAX_STEP = 4e-3
#: The model of the size and cycle groups: overdamped with this one-body drag fraction.
CHOSEN_DRAG = float(os.environ.get("CONFSUSP_CONVERGENCE_DRAG", "0.01"))
CHOSEN_SIZE = float(os.environ.get("CONFSUSP_CONVERGENCE_SIZE", "16"))


def _spec(gap, L, integrator, cycles=3.0, analysed=2):
    from hoomd_confsusp.models import OscillatoryShear, ShearCellSpec
    from hoomd_confsusp.workflow.presets import SEED_WALL

    return ShearCellSpec(
        gap=gap, phi=0.52, Lx=float(L), Lz=float(L), wall=SEED_WALL,
        protocol=OscillatoryShear(gamma0=1.0, cycles=float(cycles), analysed_cycles=analysed),
        integrator=integrator, frames_per_cycle=10, samples_per_cycle=100,
    )  # fmt: skip


def _models():
    from hoomd_confsusp.models import Inertial, Overdamped

    def od(drag):
        return Overdamped(max_displacement=MAX_STEP, max_strain_step=MAX_STEP, self_drag=drag)

    return {
        "inertial": Inertial(stokes_number=0.01, self_drag=0.0),
        "drag1": od(1.0),
        "drag0.01": od(0.01),
        "drag0.001": od(0.001),
    }


def _gap_name(gap):
    return "bulk" if gap is None else f"gap{gap:g}"


def runs() -> dict[str, tuple[str, object]]:
    """Every run: name -> (group, spec), in the order they should run."""
    models = _models()
    out = {}
    for model in ("inertial", "drag1", "drag0.01", "drag0.001"):
        for gap in (*FIDELITY_GAPS, None):
            out[f"fidelity_{model}_L8_{_gap_name(gap)}"] = (
                "fidelity", _spec(gap, 8.0, models[model]))  # fmt: skip
    chosen = _models()["drag0.01"]
    chosen = dataclasses.replace(chosen, self_drag=CHOSEN_DRAG)
    tag = f"drag{CHOSEN_DRAG:g}"
    for L in SIZES:
        if L == CHOSEN_SIZE:
            continue  # the first 3 cycles of the 10-cycle runs below are these runs
        for gap in SIZE_GAPS:
            out[f"size_{tag}_L{L:g}_{_gap_name(gap)}"] = ("size", _spec(gap, L, chosen))
    cycles = {}
    for gap in (*SIZE_GAPS, None):
        L = CHOSEN_SIZE if gap is not None else min(CHOSEN_SIZE, 12.0)
        cycles[f"cycles_{tag}_L{L:g}_{_gap_name(gap)}"] = (
            "cycles", _spec(gap, L, chosen, cycles=10.0, analysed=1))  # fmt: skip
    bulk = {}
    for L in BULK_SIZES:
        if L != min(CHOSEN_SIZE, 12.0):
            bulk[f"size_{tag}_L{L:g}_bulk"] = ("size", _spec(None, L, chosen))
    # the 10-cycle runs first: their first 3 cycles are also the chosen size's size runs
    return {**out, **cycles, **bulk}


def _done(name) -> bool:
    p = RUNS / name / "summary.json"
    try:
        return bool(json.loads(p.read_text()).get("completed"))
    except (OSError, ValueError):
        return False


LOCK = "runner.lock"


def _lock(name) -> bool:
    """Claim a run for this process (several runners may share the list); False if taken.

    A lock whose process has died (the session ended) is taken over.
    """
    d = RUNS / name
    d.mkdir(parents=True, exist_ok=True)
    path = d / LOCK
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                os.kill(int(path.read_text() or 0), 0)
                return False  # its runner is alive
            except (ProcessLookupError, ValueError, OSError):
                path.unlink(missing_ok=True)  # stale: its runner is gone
                continue
        with os.fdopen(fd, "w") as fh:
            fh.write(str(os.getpid()))
        return True
    return False


def cmd_list(args) -> int:
    for name, (group, _) in runs().items():
        print(f"{'done' if _done(name) else '    '}  {group:9s} {name}")
    return 0


def cmd_run(args) -> int:
    from hoomd_confsusp.shear import run_shear

    todo = [
        (n, s)
        for n, (g, s) in runs().items()
        if g in args.group
        and (not args.only or any(o in n for o in args.only))
        and not any(k in n for k in args.skip)
        and not _done(n)
    ]
    first = {}  # identical state points share one run (a symlink to the first name)
    for n, (_, sp) in runs().items():
        first.setdefault(json.dumps(sp.to_dict(), sort_keys=True), n)
    for name, spec in todo:
        alias = first[json.dumps(spec.to_dict(), sort_keys=True)]
        if alias != name and not (RUNS / name).exists():
            RUNS.mkdir(parents=True, exist_ok=True)
            (RUNS / name).symlink_to(alias)
    todo = [(n, s) for n, s in todo if not (RUNS / n).is_symlink()]
    print(f"{len(todo)} runs to do", flush=True)
    for name, spec in todo:
        if _done(name) or not _lock(name):
            continue  # finished or taken by another runner meanwhile
        t0 = time.time()
        print(f"{time.strftime('%H:%M:%S')} start {name}", flush=True)
        try:
            s = run_shear(spec, RUNS / name, progress=False)
        except Exception as err:  # noqa: BLE001 (one bad run does not stop the others)
            print(f"  FAILED {name}: {err}", flush=True)
            continue
        finally:
            (RUNS / name / LOCK).unlink(missing_ok=True)
        eta = s.get("eta_star", float("nan"))
        print(f"  done {name}: |eta*| {eta:.4g} N {s['n_particles']} steps {s['steps']} "
              f"{time.time() - t0:.0f} s", flush=True)  # fmt: skip
    return 0


#: The files of a run that make a job's shear result (what run_shear resumes from).
RUN_FILES = ("spec.json", "trajectory.gsd", "log.gsd", "checkpoint.npz", "summary.json")


def cmd_import(args) -> int:
    """Give a study's jobs the finished runs that have exactly their state point.

    A 10-cycle run here at 16a is the same state point as a ``medium`` job; copying its
    files into the job lets the job's shear operation finish from the checkpoint instead
    of computing it again. Jobs that already have shear output are left alone.
    """
    import shutil

    root = pathlib.Path(args.project).resolve()
    jobs = {}
    for sp_file in (root / "workspace").glob("*/signac_statepoint.json"):
        jobs[json.dumps(json.loads(sp_file.read_text()), sort_keys=True)] = sp_file.parent
    n = 0
    for name in runs():
        d = RUNS / name
        if d.is_symlink() or not _done(name):
            continue
        key = json.dumps(json.loads((d / "spec.json").read_text()), sort_keys=True)
        job = jobs.get(key)
        if job is None or any((job / f).exists() for f in RUN_FILES):
            continue
        for f in RUN_FILES:
            shutil.copyfile(d / f, job / f)
        source = json.loads((d / "summary.json").read_text())
        note = {"run": name, "folder": str(d), "wall_time_s": source.get("wall_time_s"),
                "time": time.strftime("%Y-%m-%dT%H:%M:%S")}  # fmt: skip
        (job / "imported_from.json").write_text(json.dumps(note, indent=2))
        print(f"{name} -> {job.name}")
        n += 1
    print(f"imported {n} run(s) into {root}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list").set_defaults(func=cmd_list)
    r = sub.add_parser("run")
    r.add_argument("--group", nargs="+", default=["fidelity", "size", "cycles"])
    r.add_argument("--only", nargs="*", default=[], help="run names containing any of these")
    r.add_argument("--skip", nargs="*", default=[], help="skip names containing any of these")
    r.set_defaults(func=cmd_run)
    i = sub.add_parser("import", help="copy finished runs into a study's matching jobs")
    i.add_argument("project", help="the signac project folder (e.g. medium)")
    i.set_defaults(func=cmd_import)
    t = sub.add_parser("table")
    t.set_defaults(func=lambda a: __import__("convergence_table").main())
    args = ap.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
