"""Beyond the seed (issue 17, item 4): load-controlled gaps, and shear along and across stripes.

Two parts, each run in its own folder under ``--work`` (skipped when its summary.json
exists, resumed from its checkpoint when interrupted), results written atomically into
``--out`` (figures, a Markdown table and a CSV per part, ``results.json``):

* ``load``: the medium study's model (rough lubricating walls of 0.1-diameter
  particles, overdamped, self_drag 0.01, 4e-3 steps, gamma0 = 1) in 8a x 8a cells. For
  each start gap H0/2a = 2, 2.5, ..., 6 the number of spheres of phi = 0.52 at H0; a
  fixed-gap run gives the walls' normal stress Q/A (``normal_stress_walls``, mean over
  the last 2 of 4 cycles), then the same cell with the walls freed runs under the load
  P_N = that Q/A (``NormalLoad(P_N, drag_per_area=1)``, 4 cycles): where does the gap
  settle (mean and spread over the last cycle, and the final gap), and does it stay,
  drift or jump to a commensurate (integer) H/2a? At H0/2a = 3.5 also loads of 0.5 and
  2 times Q/A: the gap must open and close.
* ``direction``: a 16a x 16a cell at H/2a = 2.5, restarted from the last state of the
  medium study's job (phi 0.52, replica 0, monodisperse; read only) through the
  engine's checkpoint, time reset to 0. The stripe analysis
  (:func:`hoomd_confsusp.analysis.buckling.layer_stripes`) of its last frame gives the
  stripe orientation alpha (degrees from x towards z); the cell is then sheared along
  alpha + 0, 45 and 90 degrees (3 cycles, the last 2 analysed): |eta*| along the drive,
  eta_star_xy, eta_star_zy, the transverse response and the effective strain.

    python beyond_seed.py --part all --work beyond-seed-work --out results-beyond-seed
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import json
import math
import pathlib
import time

import numpy as np
from load_control_check import analysed, medium_cell

from hoomd_confsusp.io import atomic_write_bytes, atomic_write_json, atomic_write_text
from hoomd_confsusp.models import NormalLoad, ShearCellSpec
from hoomd_confsusp.shear import _read_log, run_shear

HERE = pathlib.Path(__file__).resolve().parent
GAPS = (2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5, 6.0)
PHI = 0.52
LOAD_BOX = 8.0
LOAD_CYCLES = 4.0
#: cycles of the fixed-gap run over which Q/A is averaged
Q_WINDOW = 2
DRAG_PER_AREA = 1.0
OFF_LOAD_GAP = 3.5
OFF_LOAD_FACTORS = (0.5, 2.0)
#: |settled - start| (and |final - integer|) in H/2a below which a gap "stays" ("jumps")
GAP_TOL = 0.1
DIRECTION_GAP = 2.5
DIRECTION_CYCLES = 3.0
DIRECTION_ANALYSED = 2
OFFSETS = (0.0, 45.0, 90.0)


# -- estimators ---------------------------------------------------------------------


def settled_gap(t, gap_H, period: float, cycles: int = 1) -> dict:
    """Where a load-controlled gap sits: H/2a over the last ``cycles`` cycles of a log.

    Args:
        t: sample times.
        gap_H: the gap H [a] at those times (the log's ``gap_H``).
        period: duration of one cycle.
        cycles: width of the window, in cycles.

    Returns:
        ``mean`` and ``spread`` (standard deviation) of H/2a in the last window, ``final``
        (the last sample), ``previous`` (the mean over the window before, or None) and
        ``trend`` (mean minus previous, or 0): a gap still moving has a trend.
    """
    t = np.asarray(t, dtype=float)
    h = np.asarray(gap_H, dtype=float) / 2.0
    if t.size == 0:
        raise ValueError("settled_gap: empty gap series")
    w = cycles * period
    last = t >= t[-1] - w - 1e-9
    before = (t >= t[-1] - 2 * w - 1e-9) & ~last
    prev = float(h[before].mean()) if np.any(before) else None
    mean = float(h[last].mean())
    return {"mean": mean, "spread": float(h[last].std()), "final": float(h[-1]),
            "previous": prev, "trend": 0.0 if prev is None else mean - prev}  # fmt: skip


def gap_verdict(start: float, settled: dict, tol: float = GAP_TOL) -> str:
    """Classify a loaded gap: ``stays``, ``jumps to n`` (a commensurate H/2a) or ``drifts``.

    * ``stays``: the mean over the last cycle lies within ``tol`` of the start gap and the
      gap no longer moves (|trend| <= tol / 2);
    * ``jumps to n``: started away from an integer H/2a, the gap moved by more than
      ``tol`` and its mean and final value lie within ``tol`` of the integer n, not moving;
    * ``near H0, still moving``: within ``tol`` of the start but with a trend;
    * ``drifts (opens|closes by d[, still moving])``: anything else.
    """
    mean, final, trend = settled["mean"], settled["final"], settled.get("trend") or 0.0
    moving = abs(trend) > tol / 2
    moved = mean - start
    if abs(moved) <= tol and not moving:
        return "stays"
    n = round(mean)
    if (abs(start - round(start)) > tol and abs(moved) > tol and abs(mean - n) <= tol
            and abs(final - n) <= tol and not moving):  # fmt: skip
        return f"jumps to {n}"
    if abs(moved) <= tol:
        return f"near H0, still moving ({trend:+.2f} per cycle)"
    way = "opens" if moved > 0 else "closes"
    return f"drifts ({way} by {moved:+.2f}{', still moving' if moving else ''})"


def stripe_orientation(q) -> float:
    """Direction of the stripes of wavevector q = (q_x, q_z): degrees from x towards z, [0, 180).

    The stripes run perpendicular to q, along (q_z, -q_x).
    """
    qx, qz = float(q[0]), float(q[1])
    return float(math.degrees(math.atan2(-qx, qz)) % 180.0)


# -- running -------------------------------------------------------------------------


def run_once(spec: ShearCellSpec, folder: pathlib.Path, label: str, runner=None,
             prepare=None) -> dict:  # fmt: skip
    """Run ``spec`` in ``folder`` unless its summary.json says it has finished.

    ``runner`` defaults to :func:`~hoomd_confsusp.shear.run_shear`; ``prepare(folder)`` is
    called before a run that has no checkpoint yet (to seed one).
    """
    runner = runner or run_shear
    folder = pathlib.Path(folder)
    summary = folder / "summary.json"
    if summary.exists():
        try:
            done = json.loads(summary.read_text())
        except json.JSONDecodeError:
            done = {}
        if done.get("completed"):
            print(f"  {label}: done before ({done.get('cpu_time_s', 0):.0f} CPU s), skipped",
                  flush=True)  # fmt: skip
            return done
    folder.mkdir(parents=True, exist_ok=True)
    if prepare is not None and not (folder / "checkpoint.npz").exists():
        prepare(folder)
    print(f"  {label}: running ...", flush=True)
    t0 = time.perf_counter()
    s = runner(spec, folder, progress=False)
    print(f"  {label}: N = {s.get('n_particles')}, {s.get('cpu_time_s', 0):.0f} CPU s, "
          f"{time.perf_counter() - t0:.0f} s wall", flush=True)  # fmt: skip
    return s


# -- part (a): load-controlled gaps --------------------------------------------------


def load_specs(gap: float, args) -> ShearCellSpec:
    """The fixed-gap spec at start gap ``gap`` (phi at H0, the study's box and cycles)."""
    return medium_cell(gap, args.phi, L=args.box, cycles=args.cycles, analysed_cycles=Q_WINDOW)


def part_load(args, work: pathlib.Path) -> dict:
    """Fixed-gap Q/A and the load-controlled gap at every start gap (and the off-loads)."""
    rows, series, cpu = [], {}, 0.0
    jobs = [(g, 1.0) for g in args.gaps] + [(OFF_LOAD_GAP, f) for f in args.off_load_factors
                                            if OFF_LOAD_GAP in args.gaps]  # fmt: skip
    fixed = {}
    for k, (gap, factor) in enumerate(jobs, 1):
        spec = load_specs(gap, args)
        period = spec.protocol.period
        if gap not in fixed:
            print(f"[load {k}/{len(jobs)}] H0/2a = {gap:g}", flush=True)
            d = work / "load" / f"fixed_{gap:g}"
            s = run_once(spec, d, f"fixed gap {gap:g}")
            fixed[gap] = {"N": s["n_particles"], "phi": s["phi"], "cpu": s["cpu_time_s"],
                          "Q_over_A_cycles": cycle_means(d, spec, "normal_stress_walls"),
                          **analysed(d, spec, Q_WINDOW)}  # fmt: skip
            cpu += s["cpu_time_s"]
        else:
            print(f"[load {k}/{len(jobs)}] H0/2a = {gap:g}, {factor:g} x Q/A", flush=True)
        f = fixed[gap]
        p_n = factor * f["Q_over_A"]
        loaded = dataclasses.replace(spec, normal_load=NormalLoad(p_n, DRAG_PER_AREA))
        d = work / "load" / f"loaded_{gap:g}_x{factor:g}"
        s = run_once(loaded, d, f"loaded {gap:g}, P_N = {p_n:.4g}")
        cpu += s["cpu_time_s"]
        log = _read_log(d / "log.gsd")
        st = settled_gap(log["time"], log["gap_H"], period, 1)
        q_loaded = analysed(d, loaded, 1)["Q_over_A"]
        verdict = gap_verdict(gap, st)
        right_way = None
        if factor != 1.0:  # a heavier load must close the gap, a lighter one open it
            right_way = bool((st["mean"] - gap) * (1.0 - factor) > 0)
        rows.append({
            "H0_over_2a": gap, "N": f["N"], "phi_H0": f["phi"], "load_factor": factor,
            "P_N": p_n, "Q_over_A_fixed": f["Q_over_A"],
            "Q_over_A_fixed_err": f["Q_over_A_err"],
            "Q_over_A_fixed_cycles": f["Q_over_A_cycles"], "Q_over_A_loaded_last": q_loaded,
            "H_settled": st["mean"], "H_spread": st["spread"], "H_final": st["final"],
            "H_previous_cycle": st["previous"], "H_trend": st["trend"],
            "verdict": verdict, "right_way": right_way,
            "cpu_s_fixed": f["cpu"], "cpu_s_loaded": s["cpu_time_s"],
        })  # fmt: skip
        series[f"{gap:g}_x{factor:g}"] = {
            "H0": gap, "factor": factor, "t_over_T": (log["time"] / period).tolist(),
            "H_over_2a": (log["gap_H"] / 2.0).tolist()}  # fmt: skip
    return {"rows": rows, "series": series, "cpu_s": cpu,
            "fixed": {f"{g:g}": v for g, v in fixed.items()}}  # fmt: skip


def cycle_means(run_dir: pathlib.Path, spec, key: str) -> list[float]:
    """The mean of a logged quantity over each whole cycle of a run."""
    log = _read_log(run_dir / "log.gsd")
    k = np.floor(log["time"] / spec.protocol.period + 1e-9).astype(int)
    n = int(round(spec.protocol.cycles))
    return [float(log[key][k == c].mean()) for c in range(n) if np.any(k == c)]


# -- part (b): shear direction -------------------------------------------------------


def find_medium_job(project: pathlib.Path, gap: float = DIRECTION_GAP) -> pathlib.Path:
    """The medium study's job at ``gap``, phi 0.52, replica 0, monodisperse (read only)."""
    for sp_file in sorted((project / "workspace").glob("*/signac_statepoint.json")):
        sp = json.loads(sp_file.read_text())
        species = [s for s in sp.get("species", []) if s.get("number_fraction", 0) > 0]
        if (sp.get("gap") == gap and sp.get("phi") == 0.52 and sp.get("replica") == 0
                and len(species) == 1):  # fmt: skip
            return sp_file.parent
    raise FileNotFoundError(f"{project}: no job at H/2a = {gap:g}, phi 0.52, replica 0, "
                            "monodisperse")  # fmt: skip


def source_state(source: pathlib.Path) -> dict:
    """The source run's spec, final checkpoint and last frame (all read, none written)."""
    import gsd.hoomd

    spec = ShearCellSpec.from_dict(json.loads((source / "spec.json").read_text()))
    with np.load(source / "checkpoint.npz", allow_pickle=False) as st:
        ckpt = {k: np.array(st[k]) for k in st.files}
    if abs(float(ckpt["time"]) - spec.protocol.duration) > 1e-6 * spec.protocol.period:
        raise ValueError(f"{source}: the checkpoint is at t = {float(ckpt['time']):.4g}, not at "
                         "the run's end; let the source run finish first")  # fmt: skip
    with gsd.hoomd.open(str(source / "trajectory.gsd"), "r") as traj:
        frame = traj[len(traj) - 1]
        recent = [traj[i] for i in range(max(0, len(traj) - 10), len(traj))]
    return {"spec": spec, "checkpoint": ckpt, "frame": frame, "recent": recent}


def seed_checkpoint(ckpt: dict):
    """A ``prepare`` for :func:`run_once`: a checkpoint at t = 0 with the source's spheres.

    The engine resumes from it (``run_shear`` reads ``checkpoint.npz``), so the run starts
    from the source's positions with the walls at rest at zero displacement (the source
    ends after whole cycles, where the wall displacement is zero again).
    """
    pos = np.asarray(ckpt["positions"], dtype=np.float64)

    def prepare(folder: pathlib.Path) -> None:
        n = len(pos)
        st = {"time": np.array(0.0), "step": np.array(0), "positions": pos,
              "velocities": np.zeros((n, 3)), "omegas": np.zeros((n, 3)),
              "nonaffine": np.zeros(6 * n), "gap_rate": np.array(0.0),
              "n_frames": np.array(0), "n_samples": np.array(0)}  # fmt: skip
        if "gap_H" in ckpt:  # checkpoints before the load-controlled gap have none
            st["gap_H"] = np.array(ckpt["gap_H"])
        buf = io.BytesIO()
        np.savez(buf, **st)
        atomic_write_bytes(folder / "checkpoint.npz", buf.getvalue())

    return prepare


def stripes(frame, shear_direction: float = 0.0) -> list[dict]:
    """Per-layer stripe results of a frame, with the stripes' own orientation added."""
    import warnings

    from hoomd_confsusp.analysis.buckling import layer_stripes

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        res = layer_stripes(frame, shear_direction=shear_direction)
    return [r.to_dict() | {"orientation_deg": stripe_orientation(r.q)} for r in res]


def noise_contrast(n: int, box, trials: int = 2000, seed: int = 0) -> dict:
    """Contrast of the stripe analysis for uncorrelated heights: what "no stripes" gives.

    ``n`` spheres at uniform random x, z in the box with independent Gaussian heights;
    the same wavevectors as :func:`~hoomd_confsusp.analysis.buckling.layer_stripes`
    (lambda_min = 1.5 diameters of 2a).
    """
    from hoomd_confsusp.analysis.buckling import displacement_structure_factor

    rng = np.random.default_rng(seed)
    lx, lz = float(box[0]), float(box[2])
    c = np.empty(trials)
    for i in range(trials):
        p = rng.uniform(0.0, 1.0, (n, 3)) * np.array([lx, 1.0, lz])
        u = rng.normal(size=n)
        s = displacement_structure_factor(p, u - u.mean(), (lx, 1.0, lz), 2 * np.pi / 3.0)[2]
        c[i] = np.nanmax(s) / np.nanmean(s)
    return {"n": n, "trials": trials, "median": float(np.median(c)),
            "p95": float(np.percentile(c, 95)), "samples": c}  # fmt: skip


def part_direction(args, work: pathlib.Path) -> dict:
    """The stripe orientation of the source cell, then shear at alpha + offsets."""
    source = pathlib.Path(args.source_run) if args.source_run else find_medium_job(
        pathlib.Path(args.medium))  # fmt: skip
    try:
        shown = str(source.resolve().relative_to(HERE))
    except ValueError:
        shown = str(source)
    print(f"[direction] source: {shown}", flush=True)
    src = source_state(source)
    spec0 = src["spec"]
    src_dir = float(getattr(spec0.protocol, "direction", 0.0))
    layers = stripes(src["frame"], src_dir)
    history = [stripes(f, src_dir) for f in src["recent"]]
    if layers:
        best = max(layers, key=lambda r: r["contrast"])
        alpha = best["orientation_deg"]
    else:
        best, alpha = None, 0.0
    print(f"[direction] stripe orientation {alpha:.1f} deg"
          + (f" (layer {best['layer']}, contrast {best['contrast']:.1f}, amplitude "
             f"{best['amplitude']:.3f} a)" if best else " (no layer to analyse)"),
          flush=True)  # fmt: skip
    noise = None
    if best:
        box = src["frame"].configuration.box
        noise = noise_contrast(best["n"], box)
        samples = noise.pop("samples")
        noise["p_at_least_best"] = float(np.mean(samples >= best["contrast"]))
        print(f"[direction] uncorrelated heights give contrasts {noise['median']:.1f} "
              f"(median), {noise['p95']:.1f} (95 %); P(>= {best['contrast']:.1f}) = "
              f"{noise['p_at_least_best']:.2f}", flush=True)  # fmt: skip
    rows, cpu = [], 0.0
    # the last 2 cycles (one cycle of a shorter run), never the first
    analysed_n = max(1, min(DIRECTION_ANALYSED, int(args.direction_cycles) - 1))
    for k, off in enumerate(args.offsets, 1):
        direction = round((alpha + off) % 360.0, 6)
        protocol = dataclasses.replace(spec0.protocol, cycles=float(args.direction_cycles),
                                       analysed_cycles=analysed_n, direction=direction)  # fmt: skip
        spec = dataclasses.replace(spec0, protocol=protocol)
        print(f"[direction {k}/{len(args.offsets)}] alpha + {off:g} = {direction:.1f} deg",
              flush=True)  # fmt: skip
        d = work / "direction" / f"offset_{off:g}"
        s = run_once(spec, d, f"drive at alpha + {off:g}",
                     prepare=seed_checkpoint(src["checkpoint"]))  # fmt: skip
        cpu += s["cpu_time_s"]
        atomic_write_json(d / "source.json", {"source": shown, "alpha_deg": alpha,
                                              "offset_deg": off})  # fmt: skip
        end = _last_frame(d)
        eff = s.get("effective_strain") or {}
        rows.append({
            "offset_deg": off, "direction_deg": direction, "N": s.get("n_particles"),
            "eta_star": s.get("eta_star"), "eta_star_spread": s.get("eta_star_spread"),
            "eta_star_xy": s.get("eta_star_xy"), "eta_star_zy": s.get("eta_star_zy"),
            "eta_star_transverse": s.get("eta_star_transverse"),
            "eta_star_wall": s.get("eta_star_wall"),
            "gamma_eff": eff.get("gamma_eff"), "gamma_eff_err": eff.get("gamma_eff_err"),
            "eta_star_effective": s.get("eta_star_effective"),
            "end_stripes": stripes(end, direction) if end is not None else [],
            "cpu_s": s["cpu_time_s"],
        })  # fmt: skip
    return {"source": shown, "source_spec": spec0.to_dict(), "alpha_deg": alpha,
            "best_layer": best, "noise_contrast": noise, "layers": layers,
            "history": history, "rows": rows,
            "cpu_s": cpu, "frame": src["frame"]}  # fmt: skip


def _last_frame(folder: pathlib.Path):
    import gsd.hoomd

    with gsd.hoomd.open(str(folder / "trajectory.gsd"), "r") as traj:
        return traj[len(traj) - 1] if len(traj) else None


# -- output --------------------------------------------------------------------------


def _fmt(v, spec=".3g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return format(v, spec) if isinstance(v, float | int) and not isinstance(v, bool) else str(v)


def _csv(rows: list[dict], keys: list[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k) for k in keys})
    return buf.getvalue()


LOAD_KEYS = ["H0_over_2a", "N", "phi_H0", "load_factor", "P_N", "Q_over_A_fixed",
             "Q_over_A_fixed_err", "Q_over_A_fixed_cycles", "Q_over_A_loaded_last",
             "H_settled", "H_spread", "H_final", "H_previous_cycle", "H_trend", "verdict",
             "right_way", "cpu_s_fixed", "cpu_s_loaded"]  # fmt: skip
DIRECTION_KEYS = ["offset_deg", "direction_deg", "N", "eta_star", "eta_star_spread",
                  "eta_star_xy", "eta_star_zy", "eta_star_transverse", "eta_star_wall",
                  "gamma_eff", "gamma_eff_err", "eta_star_effective", "cpu_s"]  # fmt: skip


def load_table(rows: list[dict]) -> str:
    lines = ["| H0/2a | N | P_N (x Q/A) | Q/A fixed +- err (per cycle) | settled H/2a +- "
             "spread | final H/2a | previous cycle | verdict |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        per = ", ".join(f"{v:.2f}" for v in r.get("Q_over_A_fixed_cycles") or [])
        lines.append(
            f"| {r['H0_over_2a']:g} | {r['N']} | {r['P_N']:.3g} ({r['load_factor']:g}x) | "
            f"{r['Q_over_A_fixed']:.3g} +- {r['Q_over_A_fixed_err']:.2g} ({per}) | "
            f"{r['H_settled']:.3f} +- {r['H_spread']:.3f} | {r['H_final']:.3f} | "
            f"{_fmt(r['H_previous_cycle'], '.3f')} | {r['verdict']}"
            + ("" if r["right_way"] is None else
               f" ({'right' if r['right_way'] else 'wrong'} way)") + " |")  # fmt: skip
    return "\n".join(lines) + "\n"


def direction_table(res: dict) -> str:
    lines = ["| drive - stripes | drive (deg from x) | \\|eta*\\| along +- spread | "
             "\\|eta*_xy\\| | \\|eta*_zy\\| | \\|eta*\\| transverse | gamma_eff | "
             "eta*_effective |", "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in res["rows"]:
        lines.append(
            f"| {r['offset_deg']:g} | {r['direction_deg']:.1f} | {_fmt(r['eta_star'])} +- "
            f"{_fmt(r['eta_star_spread'], '.2g')} | {_fmt(r['eta_star_xy'])} | "
            f"{_fmt(r['eta_star_zy'])} | {_fmt(r['eta_star_transverse'])} | "
            f"{_fmt(r['gamma_eff'])} | {_fmt(r['eta_star_effective'])} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def stripe_table(layers: list[dict]) -> str:
    lines = ["| layer | n | height [a] | wavelength [a] | amplitude [a] | contrast | "
             "orientation (deg from x) |", "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in layers:
        lines.append(f"| {r['layer']} | {r['n']} | {r['height']:.2f} | {r['wavelength']:.2f} | "
                     f"{r['amplitude']:.3f} | {r['contrast']:.1f} | "
                     f"{r['orientation_deg']:.1f} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def _save(fig, path: pathlib.Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=130)
    atomic_write_bytes(path, buf.getvalue())


def load_figures(res: dict, out: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
    at_q = [s for s in res["series"].values() if s["factor"] == 1.0]
    cmap = plt.get_cmap("viridis")
    for i, s in enumerate(at_q):
        c = cmap(i / max(1, len(at_q) - 1))
        axes[0].plot(s["t_over_T"], s["H_over_2a"], color=c, lw=0.9, label=f"{s['H0']:g}")
        axes[0].axhline(s["H0"], color=c, ls=":", lw=0.7)
    axes[0].set(xlabel="t / T (cycles)", ylabel="H / 2a",
                title="P_N = Q/A of the fixed gap H0")  # fmt: skip
    axes[0].legend(title="H0/2a", fontsize=7, ncol=2)
    off = [s for s in res["series"].values() if s["H0"] == OFF_LOAD_GAP]
    for s in sorted(off, key=lambda s: s["factor"]):
        axes[1].plot(s["t_over_T"], s["H_over_2a"], lw=0.9, label=f"{s['factor']:g} x Q/A")
    axes[1].axhline(OFF_LOAD_GAP, color="k", ls=":", lw=0.7)
    for n in range(2, 7):
        axes[1].axhline(n, color="grey", ls="--", lw=0.5)
    axes[1].set(xlabel="t / T (cycles)", ylabel="H / 2a",
                title=f"H0/2a = {OFF_LOAD_GAP:g}: loads off Q/A")  # fmt: skip
    if off:
        axes[1].legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out / "load_gap_vs_time.png")
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.2, 4.6))
    fx = sorted(((float(g), v) for g, v in res["fixed"].items()), key=lambda x: x[0])
    ax.errorbar([v["Q_over_A"] for _, v in fx], [g for g, _ in fx],
                xerr=[v["Q_over_A_err"] for _, v in fx], color="k", marker="s", ms=4, lw=1,
                label="fixed gap: Q/A(H), phi = 0.52 at each H")  # fmt: skip
    for kind, sel, color in (("P_N = Q/A(H0)", 1.0, "C0"), ("off-loads, H0/2a = 3.5", None,
                                                            "C3")):  # fmt: skip
        rows = [r for r in res["rows"] if (r["load_factor"] == 1.0) == (sel == 1.0)]
        if not rows:
            continue
        ax.errorbar([r["P_N"] for r in rows], [r["H_settled"] for r in rows],
                    yerr=[r["H_spread"] for r in rows], color=color, marker="o", ls="none",
                    ms=5, capsize=2, label=f"load-controlled, {kind}: last cycle")  # fmt: skip
        ax.plot([r["P_N"] for r in rows], [r["H_final"] for r in rows], color=color,
                marker="x", ls="none", ms=6, label=f"{kind}: final gap")  # fmt: skip
    for n in range(2, 7):
        ax.axhline(n, color="grey", ls="--", lw=0.5)
    ax.set(xlabel="normal load P_N, fixed-gap Q/A [eta_f gammadot_0]", ylabel="H / 2a",
           title="Settled gap against load (8a x 8a, 4 cycles)")  # fmt: skip
    ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out / "load_settled_vs_pressure.png")
    plt.close(fig)


def direction_figures(res: dict, out: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from hoomd_confsusp.analysis.frames import as_configuration
    from hoomd_confsusp.analysis.layering import assign_layers

    rows = res["rows"]
    off = [r["offset_deg"] for r in rows]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for key, label, m in (("eta_star", "|eta*| along the drive", "o"),
                          ("eta_star_xy", "|eta*_xy|", "s"), ("eta_star_zy", "|eta*_zy|", "^"),
                          ("eta_star_transverse", "|eta*| across the drive", "v")):  # fmt: skip
        y = [np.nan if r[key] is None else r[key] for r in rows]
        err = [r["eta_star_spread"] or 0 for r in rows] if key == "eta_star" else None
        axes[0].errorbar(off, y, yerr=err, marker=m, capsize=3, label=label)
    axes[0].set(xlabel="drive direction - stripe direction [deg]", ylabel="|eta*| [eta_f]",
                xticks=list(off), title=f"H/2a = {DIRECTION_GAP:g}, 16a x 16a")  # fmt: skip
    axes[0].legend(fontsize=8)
    y = [np.nan if r["gamma_eff"] is None else r["gamma_eff"] for r in rows]
    axes[1].errorbar(off, y, yerr=[r["gamma_eff_err"] or 0 for r in rows], marker="o",
                     capsize=3, color="C4", label="effective strain")  # fmt: skip
    ax2 = axes[1].twinx()
    y = [np.nan if r["eta_star_effective"] is None else r["eta_star_effective"] for r in rows]
    ax2.plot(off, y, marker="s", color="C5", label="|eta*| at the effective strain")
    axes[1].set(xlabel="drive direction - stripe direction [deg]", ylabel="gamma_eff",
                xticks=list(off))  # fmt: skip
    ax2.set_ylabel("eta*_effective [eta_f]")
    axes[1].legend(loc="upper left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    _save(fig, out / "direction_viscosity_vs_angle.png")
    plt.close(fig)

    conf = as_configuration(res["frame"])
    pos = conf.suspension_positions()
    h = conf.heights()
    labels = assign_layers(conf)
    lx, lz = float(conf.box[0]), float(conf.box[2])
    fig, ax = plt.subplots(figsize=(6.6, 6.6))
    u = np.zeros(len(h))
    for lab in np.unique(labels):
        sel = labels == lab
        u[sel] = h[sel] - h[sel].mean()
    best = res["best_layer"]
    sel = labels == (best["layer"] if best else -2)
    ax.scatter(pos[~sel, 0], pos[~sel, 2], s=25, color="0.8", label="other layers")
    if best:
        lim = max(1e-6, float(np.abs(u[sel]).max()))
        sc = ax.scatter(pos[sel, 0], pos[sel, 2], c=u[sel], cmap="coolwarm", vmin=-lim,
                        vmax=lim, marker="s", s=60, edgecolors="k", linewidths=0.6,
                        label=f"layer {best['layer']} (largest contrast)")  # fmt: skip
        fig.colorbar(sc, ax=ax, label="height within the layer, u [a]")
        # crests of u ~ cos(q.r + phase) at the measured q*: q.r = -phase + 2 pi k
        q = np.array(best["q"])
        f = np.sum(u[sel] * np.exp(-1j * (pos[sel, 0] * q[0] + pos[sel, 2] * q[1])))
        qn = float(np.hypot(*q))
        t = np.array([-q[1], q[0]]) / qn
        for k in range(-8, 9):
            c = q / qn * (-np.angle(f) + 2 * np.pi * k) / qn
            seg = np.array([c - 2 * lx * t, c + 2 * lx * t])
            label = (f"crests of q*: stripes at {res['alpha_deg']:.1f} deg from x, "
                     f"wavelength {best['wavelength']:.2f} a")  # fmt: skip
            ax.plot(seg[:, 0], seg[:, 1], color="grey", lw=0.7, ls="--",
                    label=label if k == 0 else None)  # fmt: skip
    for r, color in zip(rows, ("C0", "C1", "C2"), strict=False):
        d = math.radians(r["direction_deg"])
        ax.annotate("", xy=(0.42 * lx * math.cos(d), 0.42 * lz * math.sin(d)), xytext=(0, 0),
                    arrowprops={"arrowstyle": "->", "color": color, "lw": 2})  # fmt: skip
        ax.plot([], [], color=color, lw=2, label=f"drive, stripes + {r['offset_deg']:g} deg")
    ax.set(xlim=(-lx / 2, lx / 2), ylim=(-lz / 2, lz / 2), xlabel="x [a]", ylabel="z [a]",
           aspect="equal")  # fmt: skip
    contrast = f", contrast {best['contrast']:.1f}" if best else ""
    ax.set_title(f"start cell, x-z plane (H/2a = {DIRECTION_GAP:g}){contrast}", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    fig.tight_layout()
    _save(fig, out / "direction_structure_xz.png")
    plt.close(fig)


def write_outputs(results: dict, out: pathlib.Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    store = out / "results.json"
    old = json.loads(store.read_text()) if store.exists() else {}
    if "load" in results:
        r = results["load"]
        atomic_write_text(out / "load.csv", _csv(r["rows"], LOAD_KEYS))
        atomic_write_text(out / "load.md", load_table(r["rows"]))
        load_figures(r, out)
        old["load"] = {k: v for k, v in r.items() if k != "series"}
    if "direction" in results:
        r = results["direction"]
        atomic_write_text(out / "direction.csv", _csv(r["rows"], DIRECTION_KEYS))
        nz = r.get("noise_contrast")
        noise = ("" if not nz else
                 f"\nUncorrelated heights ({nz['n']} spheres, {nz['trials']} trials) give a "
                 f"contrast of {nz['median']:.1f} (median), {nz['p95']:.1f} (95th percentile);"
                 f" {100 * nz['p_at_least_best']:.0f} % reach the best layer's.\n")  # fmt: skip
        atomic_write_text(out / "direction.md", f"Source: {r['source']}\n\nStripes of the "
                          "start cell (its last frame):\n\n" + stripe_table(r["layers"])
                          + noise + "\n" + direction_table(r))  # fmt: skip
        direction_figures(r, out)
        old["direction"] = {k: v for k, v in r.items() if k != "frame"}
    old["cpu_s"] = sum(v.get("cpu_s", 0.0) for k, v in old.items() if isinstance(v, dict))
    atomic_write_json(store, old)


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--part", choices=["load", "direction", "all"], default="all")
    p.add_argument("--work", default="beyond-seed-work", help="run folders (resumable)")
    p.add_argument("--out", default=str(HERE / "results-beyond-seed"))
    p.add_argument("--gaps", type=float, nargs="+", default=list(GAPS), help="start H0/2a")
    p.add_argument("--phi", type=float, default=PHI, help="phi at the start gap")
    p.add_argument("--box", type=float, default=LOAD_BOX, help="Lx = Lz of the load part [a]")
    p.add_argument("--cycles", type=float, default=LOAD_CYCLES, help="cycles per load run")
    p.add_argument("--off-load-factors", type=float, nargs="*", default=list(OFF_LOAD_FACTORS),
                   help=f"P_N / Q/A at H0/2a = {OFF_LOAD_GAP:g} (besides 1)")  # fmt: skip
    p.add_argument("--medium", default=str(HERE / "medium"), help="the medium signac project")
    p.add_argument("--source-run", default=None,
                   help="run folder to restart the direction part from (default: the medium "
                        "job at H/2a = 2.5)")  # fmt: skip
    p.add_argument("--direction-cycles", type=float, default=DIRECTION_CYCLES)
    p.add_argument("--offsets", type=float, nargs="+", default=list(OFFSETS),
                   help="drive minus stripe direction [deg]")  # fmt: skip
    args = p.parse_args(argv)
    work = pathlib.Path(args.work)
    results = {}
    if args.part in ("load", "all"):
        results["load"] = part_load(args, work)
    if args.part in ("direction", "all"):
        results["direction"] = part_direction(args, work)
    write_outputs(results, pathlib.Path(args.out))
    cpu = sum(r["cpu_s"] for r in results.values())
    print(f"done: {cpu:.0f} CPU s in the runs of this invocation's parts; results in "
          f"{args.out}", flush=True)  # fmt: skip
    return results


if __name__ == "__main__":
    main()
