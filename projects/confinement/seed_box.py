"""The seed preset's jobs (60a walls) as they stand: per-cycle |eta*|, stripes, cross-sections.

The seed-size jobs run for many CPU hours, over several sessions; this reads what their
folders hold now (finished or not) and writes, under ``--out``:

* ``per_cycle.csv``: |eta*| and its hydrodynamic, contact and wall-traction parts for
  every whole cycle done (``complex_viscosity`` over that cycle alone);
* ``stripes.csv``: for the last ``--frames`` trajectory frames of each confined job, the
  layers (from the pooled density profile) and per layer the buckling analysis of
  :func:`hoomd_confsusp.analysis.buckling.layer_stripes` (wavelength, amplitude, angle to
  the flow, contrast S_u(q*)/<S_u>, mean over the frames, and the largest contrast);
* ``jobs.csv``: one row per job with a finished rheology analysis: the analysed cycle's
  |eta*| and its parts, the effective strain and |eta*| with it (``rheology.json``), xi,
  layers, bridges per frame and regime (``structure.json``), spheres and CPU hours;
* ``series.csv`` and ``viscosity_vs_gap.png``: per confined job, |eta*| over cycles
  3-10 (mean and standard error of the per-cycle values) over its preset's bulk (the
  same cycles), with the effective strain where ``jobs.csv`` has it, against H/2a,
  beside the medium study's (16a) series from ``--medium`` (its ``results.csv``);
* ``cross_sections.png`` (``--figure``): the x-z plane of every layer of each job's last
  frame, spheres drawn at their size and coloured by height y/2a (the seed's Appendix
  A: buckled stripes show as bands of one colour).

Rows already in the CSV files for jobs that are no longer in the workspace (a job folder
of an earlier checkout: the folders are not committed) are kept, so the tables grow
from session to session; a job that is in the workspace replaces its old rows.

Run:  python seed_box.py --project seed --out results-medium/seed-box
"""

from __future__ import annotations

import argparse
import csv
import json
import pathlib

import numpy as np

from hoomd_confsusp.analysis.buckling import layer_stripes
from hoomd_confsusp.analysis.frames import from_frame, open_trajectory
from hoomd_confsusp.analysis.layering import assign_layers, layering_order
from hoomd_confsusp.analysis.profiles import density_profile, pool_profiles
from hoomd_confsusp.models import ShearCellSpec
from hoomd_confsusp.rheology import complex_viscosity
from hoomd_confsusp.shear.sampling import _read_log

PARTS = ("", "_hydro", "_contact", "_wall")


def started_jobs(project: pathlib.Path):
    """(job folder, spec) of every job with a stress log or a trajectory, bulk first."""
    out = []
    for d in sorted((project / "workspace").iterdir()):
        if not ((d / "log.gsd").exists() or (d / "trajectory.gsd").exists()):
            continue
        src = d / "spec.json" if (d / "spec.json").exists() else d / "signac_statepoint.json"
        out.append((d, ShearCellSpec.from_dict(json.loads(src.read_text()))))
    return sorted(out, key=lambda js: (js[1].gap is not None, js[1].gap or 0.0))


def per_cycle(job: pathlib.Path, spec: ShearCellSpec) -> list[dict]:
    p = spec.protocol
    log = _read_log(job / "log.gsd")
    if not log:
        return []
    t = log["time"]
    rows = []
    for c in range(1, int(np.floor(t[-1] / p.period + 1e-9)) + 1):
        row = {"job": job.name[:8], "gap": spec.gap, "cycle": c,
               "pair_lubrication": getattr(spec.integrator, "lubrication", "")}  # fmt: skip
        for suffix in PARTS:
            if "stress_xy" + suffix in log:
                cv = complex_viscosity(t, log["stress_xy" + suffix], p.gamma0, p.omega, 1,
                                       t_end=c * p.period)  # fmt: skip
                row["eta_star" + (suffix or "")] = cv.eta_star
        rows.append(row)
    return rows


def last_frames(job: pathlib.Path, count: int):
    with open_trajectory(str(job / "trajectory.gsd")) as traj:
        return [from_frame(traj[i]) for i in range(max(0, len(traj) - count), len(traj))]


def stripes(job: pathlib.Path, spec: ShearCellSpec, confs) -> tuple[list[dict], object, np.ndarray]:
    lay = layering_order(pool_profiles([density_profile(c) for c in confs]))
    per_layer: dict[int, list] = {}
    for conf in confs:
        labels = assign_layers(conf, layering=lay)
        for res in layer_stripes(conf, labels=labels):
            per_layer.setdefault(res.layer, []).append(res)
    rows = []
    for layer, res in sorted(per_layer.items()):
        rows.append({
            "job": job.name[:8], "gap": spec.gap, "layer": layer, "frames": len(res),
            "n": int(np.mean([r.n for r in res])),
            "height": float(np.mean([r.height for r in res])),
            "wavelength": float(np.mean([r.wavelength for r in res])),
            "amplitude": float(np.mean([r.amplitude for r in res])),
            "angle_deg": float(np.mean([r.angle_deg for r in res])),
            "contrast": float(np.mean([r.contrast for r in res])),
            "contrast_max": float(np.max([r.contrast for r in res])),
            "buckled_frames": int(sum(bool(r.buckled) for r in res)),
        })  # fmt: skip
    return rows, lay, assign_layers(confs[-1], layering=lay)


def write_csv(path: pathlib.Path, rows: list[dict]) -> None:
    keys = list(dict.fromkeys(k for r in rows for k in r))  # in order of first appearance
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)


def job_row(job: pathlib.Path, spec: ShearCellSpec) -> dict | None:
    """The analysed cycle's rheology and the structure of a finished job (None if not)."""
    try:
        rh = json.loads((job / "rheology.json").read_text())
    except (OSError, ValueError):
        return None
    try:
        st = json.loads((job / "structure.json").read_text())
    except (OSError, ValueError):
        st = {}
    eff = rh.get("effective_strain") or {}
    row = {"job": job.name[:8], "gap": spec.gap,
           "pair_lubrication": getattr(spec.integrator, "lubrication", ""),
           "n_particles": int(rh.get("n_particles", 0)),
           "n_wall_particles": int(rh.get("n_wall_particles", 0)),
           "eta_star": rh.get("eta_star"), "eta_star_hydro": rh.get("eta_star_hydro"),
           "eta_star_contact": rh.get("eta_star_contact"),
           "gamma_ratio": eff.get("gamma_ratio") if eff.get("available") else None,
           "eta_star_effective": rh.get("eta_star_effective"),
           "xi": st.get("xi"), "xi_frame_mean": st.get("xi_frame_mean"),
           "n_layers": st.get("n_layers"), "n_bridges": st.get("n_bridges"),
           "n_bridges_std": st.get("n_bridges_std"), "regime": st.get("regime"),
           "cpu_h": float(rh.get("cpu_time_s", 0.0)) / 3600.0}  # fmt: skip
    return row


def preset_schemes() -> dict[str, str]:
    """Job id (first 8 characters) -> pair-lubrication scheme, for the two seed presets."""
    from signac.job import calc_id

    from hoomd_confsusp.workflow import presets

    out = {}
    for name in ("seed", "seed_all_implicit"):
        for s in presets.get_preset(name, replicas=1):
            out[calc_id(s.to_dict())[:8]] = s.integrator.lubrication
    return out


def series(cycles: list[dict], job_rows: list[dict], first_cycle: int = 3) -> list[dict]:
    """Per job: |eta*| over cycles >= first_cycle, normalised by its preset's bulk job."""
    per_job: dict[str, list[dict]] = {}
    for r in cycles:
        per_job.setdefault(r["job"], []).append(r)
    stats = {}
    for job, rs in per_job.items():
        vals = np.array([float(r["eta_star"]) for r in rs if int(r["cycle"]) >= first_cycle])
        contact = [float(r["eta_star_contact"]) for r in rs if int(r["cycle"]) >= first_cycle]
        if len(vals) < 2:
            continue
        gap = rs[0]["gap"]
        stats[job] = {"job": job, "gap": float(gap) if gap not in ("", None) else None,
                      "pair_lubrication": rs[0].get("pair_lubrication", ""),
                      "cycles": len(vals), "eta_star": float(vals.mean()),
                      "eta_star_err": float(vals.std(ddof=1) / np.sqrt(len(vals))),
                      "contact_share": float(np.mean(contact) / vals.mean())}  # fmt: skip
    bulk = {}
    for s in stats.values():  # the bulk of each scheme: the mean over its bulk jobs
        if s["gap"] is None:
            bulk.setdefault(s["pair_lubrication"], []).append(s)
    info = {r["job"]: r for r in job_rows}
    out = []
    for s in sorted(stats.values(), key=lambda s: (s["gap"] is not None, s["gap"] or 0.0)):
        if s["gap"] is None or s["pair_lubrication"] not in bulk:
            continue
        b = bulk[s["pair_lubrication"]]
        eb = float(np.mean([x["eta_star"] for x in b]))
        eb_err = float(np.sqrt(sum(x["eta_star_err"] ** 2 for x in b)) / len(b))
        rel = s["eta_star"] / eb
        err = rel * float(np.hypot(s["eta_star_err"] / s["eta_star"], eb_err / eb))
        s.update(eta_bulk=eb, eta_rel=rel, eta_rel_err=err)
        ratio = info.get(s["job"], {}).get("gamma_ratio")
        if ratio not in (None, ""):
            s["gamma_ratio"] = float(ratio)
            s["eta_eff_rel"] = rel / float(ratio)
        out.append(s)
    return out


def plot_series(rows: list[dict], medium_csv: pathlib.Path | None, path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    g = np.array([r["gap"] for r in rows])
    ax.errorbar(g, [r["eta_rel"] for r in rows], [r["eta_rel_err"] for r in rows], fmt="o-",
                color="C0", label="60a walls (seed model, inertial)")  # fmt: skip
    eff = [r for r in rows if "eta_eff_rel" in r]
    if eff:
        bx.plot([r["gap"] for r in eff], [r["eta_eff_rel"] for r in eff], "o-", color="C0",
                label="60a walls")  # fmt: skip
    if medium_csv is not None and medium_csv.exists():
        with open(medium_csv, newline="") as f:  # the monodisperse phi = 0.52 series
            med = [r for r in csv.DictReader(f)
                   if r["phi"] == "0.52" and r["r"] == "0" and r["gap"]]  # fmt: skip
        med = sorted(med, key=lambda r: float(r["gap"]))
        mg = [float(r["gap"]) for r in med if float(r["gap"]) <= 6.5]
        ax.plot(mg, [float(r["eta_rel"]) for r in med if float(r["gap"]) <= 6.5], "s--",
                color="C1", ms=4, label="16a walls (medium, overdamped)")  # fmt: skip
        me = [r for r in med if float(r["gap"]) <= 6.5 and r.get("eta_eff_rel") not in ("", None)]
        bx.plot([float(r["gap"]) for r in me], [float(r["eta_eff_rel"]) for r in me], "s--",
                color="C1", ms=4, label="16a walls (medium)")  # fmt: skip
    ax.set_ylabel("|eta*| / eta_bulk (imposed strain)")
    bx.set_ylabel("|eta*| / eta_bulk (effective strain)")
    for a in (ax, bx):
        a.set_xlabel("H / 2a")
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def merge_kept(path: pathlib.Path, rows: list[dict], present: set[str]) -> list[dict]:
    """Rows of the CSV at ``path`` for jobs not in ``present``, then ``rows``."""
    if not path.exists():
        return rows
    with open(path, newline="") as f:
        kept = [r for r in csv.DictReader(f) if r["job"] not in present]
    schemes = preset_schemes()
    for r in kept:  # rows written before the column: the scheme of the preset the job is of
        if "eta_star" in r and not r.get("pair_lubrication"):
            r["pair_lubrication"] = schemes.get(r["job"], "")
    return kept + rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--project", default="seed")
    parser.add_argument("--out", default="results-medium/seed-box")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--medium", default="results-medium/results.csv",
                        help="the medium study's results.csv, drawn for comparison")  # fmt: skip
    parser.add_argument("--figure", default="cross_sections.png",
                        help="file name of the cross-sections figure under --out")  # fmt: skip
    args = parser.parse_args(argv)
    if not (pathlib.Path(args.project) / "workspace").is_dir():
        print(f"seed_box.py: {args.project} holds no signac workspace (give --project)")
        return 2
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = started_jobs(pathlib.Path(args.project))
    cycles, stripe_rows, panels, job_rows = [], [], [], []
    for job, spec in jobs:
        cycles += per_cycle(job, spec)
        if (row := job_row(job, spec)) is not None:
            job_rows.append(row)
        if spec.gap is not None and (job / "trajectory.gsd").exists():
            confs = last_frames(job, args.frames)
            rows, lay, labels = stripes(job, spec, confs)
            stripe_rows += rows
            panels.append((spec.gap, confs[-1], lay, labels))
    present = {job.name[:8] for job, _ in jobs}
    cycles_all = merge_kept(out / "per_cycle.csv", cycles, present)
    write_csv(out / "per_cycle.csv", cycles_all)
    job_all = merge_kept(out / "jobs.csv", job_rows, present)
    if job_all:
        write_csv(out / "jobs.csv", job_all)
    rows = series(cycles_all, job_all or [])
    if rows:
        write_csv(out / "series.csv", rows)
        plot_series(rows, pathlib.Path(args.medium), out / "viscosity_vs_gap.png")
    stripe_all = merge_kept(out / "stripes.csv", stripe_rows, present)
    if stripe_all:
        write_csv(out / "stripes.csv", stripe_all)
    for r in cycles:
        print(r["job"], r["gap"], r["cycle"], " ".join(f"{r.get('eta_star' + s, np.nan):.3f}"
                                                       for s in PARTS))  # fmt: skip
    for r in stripe_rows:
        print(r)
    if panels:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import EllipseCollection

        n_cols = max(lay.n_layers for _, _, lay, _ in panels)
        fig, axes = plt.subplots(len(panels), n_cols, figsize=(4.0 * n_cols, 4.2 * len(panels)),
                                 squeeze=False)  # fmt: skip
        for row, (gap, conf, lay, labels) in zip(axes, panels, strict=True):
            h = conf.heights()
            d_ref = conf.reference_diameter
            for k, ax in enumerate(row):
                sel = labels == k
                if k >= lay.n_layers or not np.any(sel):
                    ax.axis("off")
                    continue
                pos = conf.suspension_positions()[sel]
                dia = conf.suspension_diameters()[sel]
                coll = EllipseCollection(dia, dia, np.zeros(dia.size), units="xy",
                                         offsets=pos[:, [0, 2]], offset_transform=ax.transData,
                                         cmap="viridis", linewidths=0)  # fmt: skip
                coll.set_array(h[sel] / d_ref)
                ax.add_collection(coll)
                Lx, _, Lz = conf.box
                ax.set_xlim(-Lx / 2, Lx / 2)
                ax.set_ylim(-Lz / 2, Lz / 2)
                ax.set_aspect("equal")
                ax.set_title(f"H/2a = {gap:g}, layer {k}", fontsize=9)
                ax.set_xlabel("x [a] (flow)")
                ax.set_ylabel("z [a]")
                fig.colorbar(coll, ax=ax, shrink=0.7, label="y / 2a")
        fig.tight_layout()
        fig.savefig(out / args.figure, dpi=80)
        print("wrote", out / args.figure)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
