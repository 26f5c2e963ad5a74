"""Collect per-job results into tables: replicas averaged, viscosities over the bulk one.

A *series* is a set of jobs that differ only in the gap, the walls, the box size, the
seed/replica and the output cadence; its bulk reference is the job of that series with
``gap=None``. Uncertainties: the standard error over replicas where a state point has
two or more, otherwise the cycle-to-cycle spread of the single run
(``eta_star_spread``) and, for structure, the frame-to-frame standard deviation.
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import os
import sys
from collections import defaultdict

import numpy as np

from hoomd_confsusp.workflow import jobs as J

#: State-point keys that do not define a series (they vary within one).
NON_SERIES_KEYS = ("gap", "wall", "seed", "replica", "Lx", "Lz", "frames_per_cycle",
                   "samples_per_cycle")  # fmt: skip


def series_key(sp: dict) -> str:
    """A stable key of the series a state point belongs to."""
    rest = {k: v for k, v in sp.items() if k not in NON_SERIES_KEYS}
    return hashlib.sha1(json.dumps(rest, sort_keys=True).encode()).hexdigest()[:10]


def job_record(job, warn=None) -> dict | None:
    """One job's scalars from its result files, or None (with a warning) if unusable."""
    warn = warn or _stderr
    if J.failed(job) or not J.has_rheology(job):
        return None
    try:
        sp = J.statepoint_of(job)
        rheo = J.read_json(job, J.RHEOLOGY_FILE, "aggregate")
        struct = J.read_json(job, J.STRUCTURE_FILE, "aggregate") if J.has_structure(job) else {}
    except J.JobError as err:
        warn(f"confsusp: skipping {err}")
        return None
    except Exception as err:  # noqa: BLE001 (a bad job must not stop the figures)
        warn(f"confsusp: skipping {J.describe(job)}: {err}")
        return None
    species = sp.get("species") or []
    rec = {
        "job": J.job_id(job), "series": series_key(sp), "gap": sp.get("gap"),
        "phi": sp.get("phi"), "r": J.number_ratio_of(species), "replica": sp.get("replica"),
        "bulk": sp.get("gap") is None, "synthetic": bool(rheo.get("synthetic", False)),
    }  # fmt: skip
    for k in ("eta_star", "eta_prime", "eta_double_prime", "eta_star_spread",
              "eta_star_hydro", "eta_star_contact", "harmonic_ratio_3", "overlap_mean",
              "overlap_max", "n_particles", "wall_time_s", "cpu_time_s",
              "peak_rss_mb"):  # fmt: skip
        rec[k] = rheo.get(k)
    rec["eta_prime_hydro"] = _prime_hydro(job, rheo)
    rec.update(strain_record(rheo))
    rec.update(stokesian_record(job, warn))
    if struct.get("applicable"):
        for k in ("xi", "xi_std", "n_bridges", "n_bridges_std", "n_layers", "psi6",
                  "regime"):  # fmt: skip
            rec[k] = struct.get(k)
        rec["profile"] = struct.get("mean_profile")
        traj = J.fn(job, J.TRAJECTORY_FILE)
        rec["trajectory"] = traj if os.path.isfile(traj) else None
        rec["reference_diameter"] = struct.get("reference_diameter")
    return rec


#: Keys of a job record taken from ``rheology.json["effective_strain"]``.
STRAIN_KEYS = ("gamma_eff", "gamma_eff_err", "slip_bottom_fraction", "slip_top_fraction",
               "eta_star_effective")  # fmt: skip


def strain_record(rheo: dict) -> dict:
    """The effective strain, wall slip and effective |eta*| of a job (empty if none)."""
    es = rheo.get("effective_strain")
    if not isinstance(es, dict) or not es.get("available"):
        return {}
    out = {}
    for k in STRAIN_KEYS:
        v = es.get(k)
        out[k] = float(v) if isinstance(v, (int, float)) and math.isfinite(v) else None
    return out


def _prime_hydro(job, rheo: dict):
    """The eta' of the hydrodynamic pair stress (from rheology.json, else summary.json)."""
    v = rheo.get("eta_prime_hydro")
    if v is None and J.isfile(job, J.SUMMARY_FILE):
        try:
            v = J.read_json(job, J.SUMMARY_FILE, "aggregate").get("eta_prime_hydro")
        except J.JobError:
            v = None
    try:
        return None if v is None else float(v)
    except (TypeError, ValueError):
        return None


#: Keys of a job record taken from ``stokesian.json`` (mean and standard error over
#: frames): the SD viscosity (stresslet and wall-force estimators) and the
#: lubrication-repulsion model's viscosity of the same frozen frames, all normalised
#: with the wall-plane gap H (``*_plane``, see :mod:`.operations`).
SD_KEYS = {"sd_eta": "eta_stresslet_plane", "sd_eta_wall": "eta_wall_plane",
           "sd_eta_lr_frozen": "eta_lubrication_repulsion_plane"}  # fmt: skip


def stokesian_record(job, warn=None) -> dict:
    """The Stokesian-dynamics scalars of a job (empty if it has none)."""
    if not J.has_stokesian(job):
        return {}
    try:
        sd = J.read_json(job, J.STOKESIAN_FILE, "aggregate")
    except J.JobError as err:
        (warn or _stderr)(f"confsusp: ignoring the Stokesian result of {err}")
        return {}
    if not sd.get("applicable"):
        return {}
    summ = sd.get("summary") or {}
    out = {"sd_n": sd.get("n"), "sd_frames": None}
    for key, src in SD_KEYS.items():
        s = summ.get(src) or {}
        out[key], out[key + "_err"] = s.get("mean"), s.get("stderr")
        if s.get("n_frames"):
            out["sd_frames"] = s["n_frames"]
    return out


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr)


def collect(jobs, warn=None) -> list[dict]:
    """:func:`job_record` of every usable job."""
    out = []
    for job in jobs:
        rec = job_record(job, warn)
        if rec is not None:
            out.append(rec)
    return out


def _mean_err(values, spreads=None):
    v = np.array([x for x in values if x is not None and math.isfinite(x)], float)
    if v.size == 0:
        return None, None
    if v.size >= 2:
        return float(v.mean()), float(v.std(ddof=1) / math.sqrt(v.size))
    s = [x for x in (spreads or []) if x is not None and math.isfinite(x)]
    return float(v[0]), (float(s[0]) if s else None)


def _ratio(a, ea, b, eb):
    if a is None or b is None or b == 0:
        return None, None
    q = a / b
    terms = [(ea / a) ** 2 if ea is not None and a else 0.0,
             (eb / b) ** 2 if eb is not None else 0.0]  # fmt: skip
    return q, abs(q) * math.sqrt(sum(terms))


def label_of(phi, r) -> str:
    """Legend label of a series."""
    return f"phi = {phi:g}" + ("" if not r else f", r = {r:g}")


def summarize(records: list[dict]) -> list[dict]:
    """One row per (series, gap): replica means and errors, normalised by the bulk run.

    Returns:
        Rows sorted by series and gap (bulk rows have ``gap`` None), with
        ``eta_rel``/``eta_rel_err`` (|eta*|/eta_bulk), ``hydro_rel``/``contact_rel``
        (each part over the total bulk |eta*|), ``xi``, ``n_bridges`` and their errors,
        ``lr_hydro`` (1 + eta' of the lubrication-repulsion runs' hydrodynamic stress,
        over eta_f) and the Stokesian ``sd_eta`` (SD, stresslet estimator),
        ``sd_eta_wall`` (SD, wall force) and ``sd_eta_lr_frozen`` (the
        lubrication-repulsion model on the same Brownian frames), over eta_f, with
        errors (replica standard error, else the standard error over frames); and the
        effective strain ``gamma_eff`` (with ``gamma_eff_err``), the slip at each wall as
        a share of the wall displacement (``slip_bottom_fraction``,
        ``slip_top_fraction``) and ``eta_star_effective`` (|eta*| normalised with the
        effective strain), replica means, where the jobs have them.
    """
    groups = defaultdict(list)
    for rec in records:
        groups[(rec["series"], rec["gap"])].append(rec)
    rows = []
    for (series, gap), recs in groups.items():
        row = {"series": series, "gap": gap, "phi": recs[0]["phi"], "r": recs[0]["r"],
               "bulk": gap is None, "n_replicas": len(recs),
               "jobs": [x["job"] for x in recs],
               "synthetic": any(x["synthetic"] for x in recs)}  # fmt: skip
        spreads = [x.get("eta_star_spread") for x in recs]
        for k in ("eta_star", "eta_star_hydro", "eta_star_contact"):
            # the parts get the spread of the total scaled by their share
            sp = spreads if k == "eta_star" else [
                (s * (x.get(k) or 0) / x["eta_star"]) if s is not None and x.get("eta_star")
                else None for s, x in zip(spreads, recs, strict=True)]  # fmt: skip
            row[k], row[k + "_err"] = _mean_err([x.get(k) for x in recs], sp)
        # the LR model's hydrodynamic viscosity over eta_f (solvent included) and its
        # error from the cycle spread of the total, scaled by the hydrodynamic share
        lr = [None if x.get("eta_prime_hydro") is None else 1.0 + x["eta_prime_hydro"]
              for x in recs]  # fmt: skip
        lr_sp = [(s * (x.get("eta_prime_hydro") or 0) / x["eta_star"])
                 if s is not None and x.get("eta_star") else None
                 for s, x in zip(spreads, recs, strict=True)]  # fmt: skip
        row["lr_hydro"], row["lr_hydro_err"] = _mean_err(lr, lr_sp)
        for k in SD_KEYS:
            row[k], row[k + "_err"] = _mean_err([x.get(k) for x in recs],
                                                [x.get(k + "_err") for x in recs])  # fmt: skip
        row["sd_n"], _ = _mean_err([x.get("sd_n") for x in recs])
        row["sd_frames"] = sum(x.get("sd_frames") or 0 for x in recs) or None
        row["gamma_eff"], row["gamma_eff_err"] = _mean_err(
            [x.get("gamma_eff") for x in recs], [x.get("gamma_eff_err") for x in recs]
        )
        for k in ("slip_bottom_fraction", "slip_top_fraction"):
            row[k], _ = _mean_err([x.get(k) for x in recs])
        # the effective-strain viscosity's error: the replica standard error, else the
        # total's spread scaled by the ratio (its own strain error adds to it)
        eff = [x.get("eta_star_effective") for x in recs]
        eff_sp = [(s * e / x["eta_star"]) if s is not None and e and x.get("eta_star")
                  else None for s, e, x in zip(spreads, eff, recs, strict=True)]  # fmt: skip
        row["eta_star_effective"], row["eta_star_effective_err"] = _mean_err(eff, eff_sp)
        for k in ("xi", "n_bridges"):
            row[k], row[k + "_err"] = _mean_err(
                [x.get(k) for x in recs], [x.get(k + "_std") for x in recs]
            )
        for k in (
            "n_layers",
            "psi6",
            "overlap_max",
            "harmonic_ratio_3",
            "n_particles",
            "cpu_time_s",
            "peak_rss_mb",
        ):
            row[k], _ = _mean_err([x.get(k) for x in recs])
        row["regime"] = recs[0].get("regime")
        prof = [x for x in recs if x.get("profile")]
        row["profile"] = prof[0]["profile"] if prof else None
        trajs = [x["trajectory"] for x in sorted(recs, key=lambda x: x.get("replica") or 0)
                 if x.get("trajectory")]  # fmt: skip
        row["trajectory"] = trajs[0] if trajs else None
        row["reference_diameter"] = prof[0].get("reference_diameter") if prof else None
        rows.append(row)
    bulk = {r["series"]: r for r in rows if r["bulk"]}
    for row in rows:
        ref = bulk.get(row["series"])
        row["eta_bulk"] = ref["eta_star"] if ref else None
        row["eta_bulk_err"] = ref["eta_star_err"] if ref else None
        for k, out in (("eta_star", "eta_rel"), ("eta_star_hydro", "hydro_rel"),
                       ("eta_star_contact", "contact_rel")):  # fmt: skip
            if ref is None:
                row[out], row[out + "_err"] = None, None
            else:
                row[out], row[out + "_err"] = _ratio(
                    row[k], row[k + "_err"], ref["eta_star"], ref["eta_star_err"]
                )
        # |eta*| with the strain the suspension feels (the bulk box feels the imposed one)
        if ref is None or row.get("eta_star_effective") is None:
            row["eta_eff_rel"], row["eta_eff_rel_err"] = None, None
        else:
            row["eta_eff_rel"], row["eta_eff_rel_err"] = _ratio(
                row["eta_star_effective"], row.get("eta_star_effective_err"),
                ref["eta_star"], ref["eta_star_err"])  # fmt: skip
    rows.sort(key=lambda r: (r["phi"], r["r"], r["series"], -1 if r["gap"] is None
                             else r["gap"]))  # fmt: skip
    return rows


def linear_fit(x, y) -> dict | None:
    """Least-squares line ``y = slope x + intercept`` and Pearson's R (None if < 3 points)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return None
    slope, intercept = np.polyfit(x, y, 1)
    R = float(np.corrcoef(x, y)[0, 1])
    return {"slope": float(slope), "intercept": float(intercept), "R": R, "n": int(x.size)}


TABLE_COLUMNS = ("phi", "r", "gap", "n_replicas", "eta_star", "eta_star_err", "eta_bulk",
                 "eta_rel", "eta_rel_err", "hydro_rel", "hydro_rel_err", "contact_rel",
                 "contact_rel_err", "xi", "xi_err", "n_bridges", "n_bridges_err", "n_layers",
                 "psi6", "regime", "overlap_max", "harmonic_ratio_3", "n_particles",
                 "lr_hydro", "lr_hydro_err", "sd_eta", "sd_eta_err", "sd_eta_wall",
                 "sd_eta_wall_err", "sd_eta_lr_frozen", "sd_eta_lr_frozen_err", "sd_n",
                 "sd_frames", "synthetic", "series", "gamma_eff", "gamma_eff_err",
                 "slip_bottom_fraction", "slip_top_fraction",
                 "eta_star_effective", "eta_star_effective_err", "eta_eff_rel",
                 "eta_eff_rel_err")  # fmt: skip


def write_table(rows: list[dict], path: str) -> str:
    """Write the summary rows as CSV (``gap`` empty for bulk rows)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(TABLE_COLUMNS)
        for row in rows:
            w.writerow(["" if row.get(c) is None else
                        (f"{row[c]:.6g}" if isinstance(row[c], float) else row[c])
                        for c in TABLE_COLUMNS])  # fmt: skip
    return path


def fingerprint(jobs) -> str:
    """A hash of the result files of the jobs (changes when any result changes)."""
    h = hashlib.sha1()
    for job in sorted(jobs, key=J.job_id):
        h.update(J.job_id(job).encode())
        for name in (J.RHEOLOGY_FILE, J.STRUCTURE_FILE, J.STOKESIAN_FILE, J.ERROR_FILE):
            p = J.fn(job, name)
            if os.path.isfile(p):
                st = os.stat(p)
                h.update(f"{name}:{st.st_mtime_ns}:{st.st_size}".encode())
    return h.hexdigest()
