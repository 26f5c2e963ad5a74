"""Tables and figures of the convergence and fidelity runs (``python convergence.py table``).

Reads every finished run under ``convergence/runs/`` and writes, into ``convergence/``:

* ``convergence.csv``: one row per run and analysis window: |eta*| and its hydrodynamic,
  contact and one-body-drag parts, the wall traction, eta_bulk of the same model and
  size, xi per frame (mean) and pooled over the window's frames, the number of layers,
  the largest stripe amplitude and its wavelength and angle (buckling structure factor),
  bridges per frame, overlaps, steps and wall seconds of the run (on a shared core);
* ``convergence.md``: the same as Markdown tables (fidelity, size, cycles);
* ``fidelity.png``, ``size_convergence.png``, ``cycle_convergence.png``.

The structure is analysed over the frames of the analysed cycles (10 frames a cycle).
For the 10-cycle runs each window is the last cycle of the first 3, 5 and 10 cycles,
and their first 3 cycles (last 2 analysed) are the size group's rows at that size.
"""

from __future__ import annotations

import csv
import json
import math
import pathlib
import re

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
OUT = HERE / "convergence"
RUNS = OUT / "runs"
NAME = re.compile(
    r"^(?P<group>[a-z]+)_(?P<model>[a-z0-9.]+)_L(?P<L>[0-9.]+)_(?P<gap>bulk|gap[0-9.]+)$"
)


def _structure(path: pathlib.Path, frames: list[int]) -> dict:
    """Per-frame and pooled xi, layers, stripes and bridges over the given frames.

    Layers for the stripe analysis come from the pooled histogram: a small cell's single
    frame holds too few spheres for its own peaks to pass the significance test.
    """
    from hoomd_confsusp.analysis.bridges import bridges as find_bridges
    from hoomd_confsusp.analysis.buckling import layer_stripes
    from hoomd_confsusp.analysis.frames import from_frame, open_trajectory
    from hoomd_confsusp.analysis.layering import assign_layers, layering_order
    from hoomd_confsusp.analysis.profiles import density_profile, pool_profiles

    with open_trajectory(str(path)) as traj:
        confs = [from_frame(traj[i]) for i in frames]
    profs = [density_profile(c) for c in confs]
    xi = [layering_order(p).xi for p in profs]
    pooled = layering_order(pool_profiles(profs))
    nb, amp, wl, ang, buck = [], [], [], [], []
    for conf in confs:
        nb.append(find_bridges(conf).n_bridges)
        if not pooled.n_layers:
            continue
        stripes = layer_stripes(conf, labels=assign_layers(conf, layering=pooled))
        if stripes:
            best = max(stripes, key=lambda s: s.amplitude)
            amp.append(best.amplitude)
            wl.append(best.wavelength)
            ang.append(best.angle_deg)
            buck.append(any(s.buckled for s in stripes))
    return {
        "xi_frame": float(np.mean(xi)),
        "xi_pooled": float(pooled.xi),
        "n_layers": int(pooled.n_layers),
        "bridges": float(np.mean(nb)),
        "bridges_std": float(np.std(nb)),
        "stripe_amplitude": float(np.mean(amp)) if amp else math.nan,
        "stripe_wavelength": float(np.median(wl)) if wl else math.nan,
        "stripe_angle_deg": float(np.median(ang)) if ang else math.nan,
        "buckled_fraction": float(np.mean(buck)) if buck else math.nan,
    }


def _windows(summary: dict, group: str) -> list[tuple[int, int, str]]:
    """(cycles up to the window's end, cycles analysed, group) of a run's windows.

    A 10-cycle run gives the cycle group's 3-, 5- and 10-cycle windows (last cycle each)
    and, from its first 3 cycles with the last 2 analysed, the size group's row.
    """
    p = summary["spec"]["protocol"]
    cycles, analysed = int(round(p["cycles"])), int(p["analysed_cycles"])
    if group == "cycles":
        return [(3, 2, "size"), (3, 1, "cycles"), (5, 1, "cycles"), (10, 1, "cycles")]
    return [(cycles, analysed, group)]


def rows() -> list[dict]:
    """Every (run, window) row, without the bulk normalisation."""
    from hoomd_confsusp.models import ShearCellSpec
    from hoomd_confsusp.rheology import complex_viscosity
    from hoomd_confsusp.shear import _read_log

    out = []
    for d in sorted(RUNS.iterdir()) if RUNS.is_dir() else []:
        m = NAME.match(d.name)
        try:
            s = json.loads((d / "summary.json").read_text())
        except (OSError, ValueError):
            continue
        if not m or not s.get("completed"):
            continue
        spec = ShearCellSpec.from_dict(s["spec"])
        p = spec.protocol
        log = _read_log(d / "log.gsd")
        for upto, analysed, group in _windows(s, m["group"]):
            row = {
                "run": d.name, "group": group, "model": m["model"], "L": float(m["L"]),
                "gap": None if m["gap"] == "bulk" else float(m["gap"][3:]),
                "N": s["n_particles"], "cycles": upto, "analysed_cycles": analysed,
                "steps": s["steps"], "wall_s": round(s["wall_time_s"], 1),
                "overlap_max": s.get("overlap_max"),
            }  # fmt: skip
            t_end = upto * p.period
            for suffix in ("", "_hydro", "_contact", "_drag", "_wall"):
                key = "stress_xy" + suffix
                cv = complex_viscosity(log["time"], log[key], p.gamma0, p.omega, analysed,
                                       t_end=t_end)  # fmt: skip
                row["eta_star" + suffix] = cv.eta_star
                row["eta_prime" + suffix] = cv.eta_prime
                if suffix == "":
                    row["eta_star_spread"] = cv.spread
                    row["harmonic_ratio_3"] = cv.harmonic_ratio_3
            if not spec.bulk:
                fpc = spec.frames_per_cycle
                frames = list(range((upto - analysed) * fpc, upto * fpc + 1))
                row.update(_structure(d / "trajectory.gsd", frames))
            out.append(row)
    return out


def normalise(table: list[dict]) -> None:
    """Add eta_bulk (same model; the bulk box of the same edge, else the largest) and ratios."""
    bulk = {}
    for r in table:
        if r["gap"] is None:
            bulk.setdefault((r["group"] if r["group"] != "cycles" else "size", r["model"]), {})[
                (r["L"], r["cycles"])] = r["eta_star"]  # fmt: skip
    for r in table:
        key = ("fidelity" if r["group"] == "fidelity" else "size", r["model"])
        cands = bulk.get(key) or bulk.get(("size", r["model"])) or {}
        if not cands:
            continue
        same = [(L, c) for (L, c) in cands if L == r["L"]]
        pick = max(same or cands, key=lambda k: (k[0], k[1] == r["cycles"], k[1]))
        eb = cands[pick]
        r["eta_bulk"] = eb
        r["eta_bulk_L"] = pick[0]
        for suffix in ("", "_hydro", "_contact", "_wall"):
            r["ratio" + suffix] = r["eta_star" + suffix] / eb


COLUMNS = ["run", "group", "model", "L", "gap", "N", "cycles", "analysed_cycles", "eta_star",
           "eta_star_spread", "eta_star_hydro", "eta_star_contact", "eta_star_drag",
           "eta_star_wall", "eta_bulk", "eta_bulk_L", "ratio", "ratio_hydro", "ratio_contact",
           "ratio_wall", "harmonic_ratio_3", "xi_frame", "xi_pooled", "n_layers", "bridges",
           "bridges_std", "stripe_amplitude", "stripe_wavelength", "stripe_angle_deg",
           "buckled_fraction", "overlap_max", "steps", "wall_s"]  # fmt: skip


def _fmt(v, nd=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return str(v)


def markdown(table: list[dict]) -> str:
    """The three tables as Markdown."""
    cols = [("model", "model"), ("L", "L [a]"), ("gap", "H/2a"), ("N", "N"),
            ("cycles", "cycles"), ("eta_star", "|eta*|"), ("eta_star_hydro", "hydro"),
            ("eta_star_contact", "contact"), ("eta_star_drag", "drag"),
            ("eta_star_wall", "wall"), ("ratio", "/eta_bulk"), ("xi_frame", "xi frame"),
            ("xi_pooled", "xi pooled"), ("n_layers", "layers"), ("bridges", "bridges"),
            ("stripe_amplitude", "stripe A [a]"), ("stripe_wavelength", "stripe lambda [a]"),
            ("stripe_angle_deg", "angle"), ("wall_s", "wall s")]  # fmt: skip
    text = []
    for group in ("fidelity", "size", "cycles"):
        rs = [r for r in table if r["group"] == group]
        if not rs:
            continue
        rs.sort(key=lambda r: (r["model"], r["gap"] is None, r["gap"] or 0, r["L"], r["cycles"]))
        text.append(f"### {group}\n")
        text.append("| " + " | ".join(c[1] for c in cols) + " |")
        text.append("|" + "---|" * len(cols))
        for r in rs:
            vals = [("bulk" if r["gap"] is None else _fmt(r["gap"])) if k == "gap"
                    else _fmt(r.get(k)) for k, _ in cols]  # fmt: skip
            text.append("| " + " | ".join(vals) + " |")
        text.append("")
    return "\n".join(text)


def figures(table: list[dict]) -> list[str]:
    """The fidelity, size and cycle figures (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    made = []

    def save(fig, name):
        fig.savefig(OUT / f"{name}.png", dpi=120)
        plt.close(fig)
        return f"{name}.png"

    fid = [r for r in table if r["group"] == "fidelity" and r["gap"] is not None]
    if fid:
        fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True)
        for model in sorted({r["model"] for r in fid}):
            rs = sorted((r for r in fid if r["model"] == model), key=lambda r: r["gap"])
            g = [r["gap"] for r in rs]
            panels = (("eta_star", "|eta*| (pair stress)"), ("eta_star_contact", "contact part"),
                      ("xi_pooled", "xi (pooled)"))  # fmt: skip
            for ax, (key, lab) in zip(axes, panels, strict=True):
                ax.plot(g, [r.get(key, np.nan) for r in rs], "o-", label=model)
                ax.set_xlabel("H/2a")
                ax.set_ylabel(lab)
        axes[0].legend(title="model (8a walls, 3 cycles)")
        made.append(save(fig, "fidelity"))
    size = [r for r in table if r["group"] == "size" and r["gap"] is not None and "ratio" in r]
    if size:
        fig, axes = plt.subplots(1, 4, figsize=(15, 3.6), constrained_layout=True)
        for gap in sorted({r["gap"] for r in size}):
            rs = sorted((r for r in size if r["gap"] == gap), key=lambda r: r["L"])
            L = [r["L"] for r in rs]
            axes[0].errorbar(L, [r["ratio"] for r in rs],
                             [r["eta_star_spread"] / r["eta_bulk"] for r in rs], marker="o",
                             capsize=3, label=f"H/2a = {gap:g}")  # fmt: skip
            axes[1].plot(L, [r["ratio_contact"] for r in rs], "o-", label=f"{gap:g}")
            axes[2].plot(L, [r["xi_frame"] for r in rs], "o-", label=f"{gap:g} frame")
            axes[2].plot(L, [r["xi_pooled"] for r in rs], "s--", label=f"{gap:g} pooled")
            axes[3].plot(L, [r["bridges"] / (r["L"] ** 2) * 64 for r in rs], "o-",
                         label=f"{gap:g}")  # fmt: skip
        axes[0].set_ylabel("|eta*| / eta_bulk")
        axes[1].set_ylabel("contact part / eta_bulk")
        axes[2].set_ylabel("xi")
        axes[3].set_ylabel("bridges per (8a)^2 of wall")
        for ax in axes:
            ax.set_xlabel("wall edge Lx = Lz [a]")
        axes[0].legend()
        axes[2].legend(fontsize=7)
        made.append(save(fig, "size_convergence"))
    cyc = [r for r in table if r["group"] == "cycles" and r["gap"] is not None and "ratio" in r]
    if cyc:
        fig, ax = plt.subplots(figsize=(4.5, 3.6), constrained_layout=True)
        for gap in sorted({r["gap"] for r in cyc}):
            rs = sorted((r for r in cyc if r["gap"] == gap), key=lambda r: r["cycles"])
            ax.plot([r["cycles"] for r in rs], [r["ratio"] for r in rs], "o-",
                    label=f"H/2a = {gap:g}")  # fmt: skip
        ax.set_xlabel("cycles run (last one analysed)")
        ax.set_ylabel("|eta*| / eta_bulk")
        ax.legend()
        made.append(save(fig, "cycle_convergence"))
    return made


def main() -> int:
    table = rows()
    normalise(table)
    OUT.mkdir(exist_ok=True)
    with open(OUT / "convergence.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in table:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in COLUMNS})
    (OUT / "convergence.md").write_text(markdown(table), encoding="utf-8")
    made = figures(table)
    print(markdown(table))
    print(f"wrote convergence.csv, convergence.md, {', '.join(made)} in {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
