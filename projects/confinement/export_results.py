"""Copy a study's figures and results into the repository, with a manifest and a cost table.

    python export_results.py --project medium --out results-medium \
        --command "confsusp demo --preset medium --out projects/confinement/medium -j 2"

Writes into ``--out``: every ``figures/*.png`` of the project, ``results.csv``, and

* ``costs.csv``: one row per job (state point, spheres, wall particles, steps, CPU
  seconds and peak memory of the shear run, and the CPU seconds of its Brownian and
  Stokesian operations where it has them), finished or not;
* ``manifest.json``: the git commit, the command that made the results, the date, how
  many jobs are finished, partly run and not started, and the CPU hours spent.

A job still running is reported from its checkpoint (``partial``). Nothing in the
project is changed.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def _read(path):
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def _checkpoint_cpu(path) -> float | None:
    """CPU (or, for older checkpoints, wall) seconds recorded in a shear checkpoint."""
    try:
        with np.load(path, allow_pickle=False) as st:
            for key in ("cpu_time_s", "wall_time_s"):
                if key in st.files:
                    return float(st[key])
    except (OSError, ValueError, EOFError):
        return None
    return None


def job_costs(root: str) -> list[dict]:
    """One cost record per job directory of the project at ``root``."""
    from hoomd_confsusp.workflow import jobs as J

    ws = os.path.join(root, "workspace")
    out = []
    for jid in sorted(os.listdir(ws)) if os.path.isdir(ws) else []:
        d = os.path.join(ws, jid)
        sp = _read(os.path.join(d, "signac_statepoint.json")) or {}
        summ = _read(os.path.join(d, J.SUMMARY_FILE)) or {}
        species = sp.get("species") or []
        rec = {
            "job": jid, "gap": sp.get("gap"), "phi": sp.get("phi"),
            "r": J.number_ratio_of(species) if species else None,
            "replica": sp.get("replica"), "Lx": sp.get("Lx"),
            "cycles": (sp.get("protocol") or {}).get("cycles"),
            "n_particles": summ.get("n_particles"),
            "n_wall_particles": summ.get("n_wall_particles"), "steps": summ.get("steps"),
            "shear_cpu_s": summ.get("cpu_time_s", summ.get("wall_time_s")),
            "peak_rss_mb": summ.get("peak_rss_mb"),
        }  # fmt: skip
        if summ.get("completed"):
            rec["state"] = "finished"
        elif os.path.isfile(os.path.join(d, "checkpoint.npz")):
            rec["state"] = "partial"
            rec["shear_cpu_s"] = _checkpoint_cpu(os.path.join(d, "checkpoint.npz"))
        else:
            rec["state"] = "not started"
        imported = _read(os.path.join(d, "imported_from.json"))
        if imported:  # computed by a convergence run of the same state point
            rec["shear_cpu_s"] = imported.get("wall_time_s")
            rec["imported_from"] = imported.get("run")
        if os.path.isfile(os.path.join(d, J.ERROR_FILE)):
            rec["state"] = "failed"
        bd = _read(os.path.join(d, "brownian", "summary.json")) or {}
        sd = _read(os.path.join(d, J.STOKESIAN_FILE)) or {}
        rec["brownian_s"] = bd.get("wall_time_s")
        rec["stokesian_s"] = sd.get("wall_time_s")
        out.append(rec)
    return out


def _git_commit() -> str | None:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=HERE, capture_output=True,
                              text=True, check=True).stdout.strip()  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--project", required=True, help="the signac project folder")
    ap.add_argument("--out", required=True, help="folder in the repository for the results")
    ap.add_argument("--command", default=None, help="the command that made the results")
    args = ap.parse_args(argv)
    root = os.path.abspath(args.project)
    if not os.path.isdir(os.path.join(root, "workspace")):
        print(f"export_results.py: {root} holds no signac workspace", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    fig = os.path.join(root, "figures")
    copied = []
    for name in sorted(os.listdir(fig)) if os.path.isdir(fig) else []:
        if name.endswith(".png") or name in ("results.csv", "manifest.json"):
            target = "figures_manifest.json" if name == "manifest.json" else name
            shutil.copyfile(os.path.join(fig, name), os.path.join(args.out, target))
            copied.append(target)
    costs = job_costs(root)
    cols = ["job", "state", "gap", "phi", "r", "replica", "Lx", "cycles", "n_particles",
            "n_wall_particles", "steps", "shear_cpu_s", "peak_rss_mb", "brownian_s",
            "stokesian_s", "imported_from"]  # fmt: skip
    with open(os.path.join(args.out, "costs.csv"), "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=cols)
        w.writeheader()
        for rec in sorted(costs, key=lambda r: (r["phi"] or 0, r["r"] or 0, r["gap"] or 0)):
            w.writerow({k: "" if rec.get(k) is None else rec[k] for k in cols})
    seconds = sum((r.get(k) or 0.0) for r in costs
                  for k in ("shear_cpu_s", "brownian_s", "stokesian_s"))  # fmt: skip
    states = {}
    for r in costs:
        states[r["state"]] = states.get(r["state"], 0) + 1
    manifest = {
        "commit": _git_commit(), "command": args.command, "project": root,
        "exported": time.strftime("%Y-%m-%dT%H:%M:%S"), "jobs": len(costs),
        "job_states": states, "cpu_hours": round(seconds / 3600.0, 2),
        "files": copied + ["costs.csv"],
    }  # fmt: skip
    with open(os.path.join(args.out, "manifest.json"), "w", encoding="utf-8") as fh:
        json.dump(manifest, fh, indent=2)
    print(json.dumps(manifest, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
