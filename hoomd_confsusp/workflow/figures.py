"""The seed paper's aggregate figures from the summary rows of :mod:`.aggregate`.

Each ``fig_*`` function takes the rows and an output directory, writes
``<name>.png`` and ``<name>.pdf`` and returns the PNG path, or returns None when the
rows lack what it needs. :func:`make_figures` draws them all, writes
``results.csv`` and ``manifest.json`` (what was drawn, what was skipped and why,
the fit of eta against xi) and returns the manifest.

Conventions: the gap axis is H/2a (wall plane to wall plane over the largest
diameter); error bars as described in :mod:`.aggregate`; the seed's regimes (rise below
H/2a = 3, oscillations from 3 to 6, drop below the bulk from 6 to 15) are shaded and
named in the legend; every figure against the gap has the same x range, from 0 to just
past the largest confined gap of the rows.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np

from hoomd_confsusp.workflow import aggregate as A

FIGURES = ("viscosity_vs_gap", "xi_vs_gap", "viscosity_vs_xi", "hydro_contact_vs_gap",
           "bridges_vs_gap", "y_histograms", "phi_comparison", "bidisperse",
           "hydrodynamic_viscosity_vs_gap", "cross_sections",
           "effective_strain_vs_gap")  # fmt: skip


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _series(rows, series=None):
    return [r for r in rows if not r["bulk"] and (series is None or r["series"] == series)]


def main_series(rows) -> str | None:
    """The series of the headline figures: phi 0.52 monodisperse, else the longest one."""
    confined = [r for r in rows if not r["bulk"]]
    if not confined:
        return None
    counts = {}
    for r in confined:
        counts[r["series"]] = counts.get(r["series"], 0) + 1
    pref = [r["series"] for r in confined if abs(r["phi"] - 0.52) < 1e-9 and not r["r"]]
    if pref:
        return max(set(pref), key=counts.get)
    return max(counts, key=counts.get)


#: The seed's regimes against H/2a: (start, end, colour, alpha, legend label).
REGIMES = (
    (0.0, 3.0, "tab:red", 0.07, "seed: sharp rise (H/2a < 3)"),
    (3.0, 6.0, "tab:orange", 0.07, "seed: oscillations (3-6)"),
    (6.0, 15.0, "tab:blue", 0.05, "seed: drop below bulk (6-15)"),
)


def gap_range(rows) -> tuple[float, float]:
    """The x range of every figure against H/2a: 0 to 1.08 times the largest confined gap."""
    gaps = [r["gap"] for r in rows if not r["bulk"] and r.get("gap") is not None]
    return 0.0, 1.08 * max(gaps, default=6.0)


def _gap_axis(ax, rows) -> None:
    """Shade the seed's regimes inside the common gap range, labelled for the legend."""
    lo, hi = gap_range(rows)
    for start, end, color, alpha, label in REGIMES:
        if start < hi:
            ax.axvspan(start, min(end, hi), color=color, alpha=alpha, lw=0, label=label)
    ax.set_xlim(lo, hi)


def _save(fig, out_dir, name, synthetic) -> str:
    if synthetic:
        fig.text(0.5, 0.5, "SYNTHETIC ENGINE - NOT RESULTS", ha="center", va="center",
                 fontsize=16, color="red", alpha=0.35, rotation=20)  # fmt: skip
    fig.tight_layout()
    png = os.path.join(out_dir, name + ".png")
    fig.savefig(png, dpi=150)
    fig.savefig(os.path.join(out_dir, name + ".pdf"))
    _plt().close(fig)
    return png


def _xy(rows, key):
    rows = [r for r in rows if r.get(key) is not None]
    rows.sort(key=lambda r: r["gap"])
    g = np.array([r["gap"] for r in rows], float)
    y = np.array([r[key] for r in rows], float)
    e = np.array([np.nan if r.get(key + "_err") is None else r[key + "_err"] for r in rows])
    return g, y, e


def _errorbar(ax, g, y, e, **kw):
    ax.errorbar(g, y, yerr=np.where(np.isfinite(e), e, 0.0), capsize=3, **kw)


def fig_viscosity_vs_gap(rows, out_dir):
    """|eta*|/eta_bulk against H/2a for the main series (dashed: the bulk value)."""
    s = main_series(rows)
    g, y, e = _xy(_series(rows, s), "eta_rel")
    if g.size == 0:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    _gap_axis(ax, rows)
    _errorbar(ax, g, y, e, fmt="s-", color="tab:red", label="LRD (this code)")
    ax.axhline(1.0, ls="--", color="gray", label="bulk")
    ax.set_xlabel("H / 2a")
    ax.set_ylabel(r"$|\eta^*| / \eta_{bulk}$")
    r0 = _series(rows, s)[0]
    ax.set_title(A.label_of(r0["phi"], r0["r"]))
    ax.legend(frameon=False, fontsize=7)
    return _save(fig, out_dir, "viscosity_vs_gap", any(r["synthetic"] for r in rows))


def fig_effective_strain_vs_gap(rows, out_dir):
    """The walls slip: |eta*| with the imposed and the effective strain, and the slip.

    Left: |eta*|/eta_bulk normalised with the imposed and with the effective strain;
    right: the effective strain and the slip at each wall; the main series.
    """
    s = main_series(rows)
    conf = _series(rows, s)
    g, y, e = _xy(conf, "eta_eff_rel")
    if g.size == 0:
        return None
    plt = _plt()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.6))
    _gap_axis(ax, rows)
    gi, yi, ei = _xy(conf, "eta_rel")
    _errorbar(ax, gi, yi, ei, fmt="s-", color="tab:red", label="imposed strain")
    _errorbar(ax, g, y, e, fmt="o-", color="tab:purple", label="effective strain")
    ax.axhline(1.0, ls="--", color="gray", label="bulk")
    ax.set_xlabel("H / 2a")
    ax.set_ylabel(r"$|\eta^*| / \eta_{bulk}$")
    ax.set_title(A.label_of(conf[0]["phi"], conf[0]["r"]))
    ax.legend(frameon=False, fontsize=7)
    _gap_axis(bx, rows)
    gg, yg, eg = _xy(conf, "gamma_eff")
    _errorbar(bx, gg, yg, eg, fmt="o-", color="k", label=r"$\gamma_{eff} / \gamma_0$")
    for key, color, label in (("slip_bottom_fraction", "tab:blue", "slip, bottom wall"),
                              ("slip_top_fraction", "tab:green", "slip, top wall")):  # fmt: skip
        gs, ys, _ = _xy(conf, key)
        bx.plot(gs, ys, "v--", color=color, label=label)
    bx.set_ylim(0, 1)
    bx.set_xlabel("H / 2a")
    bx.set_ylabel("fraction of the wall displacement")
    bx.legend(frameon=False, fontsize=7)
    return _save(fig, out_dir, "effective_strain_vs_gap", any(r["synthetic"] for r in rows))


def fig_xi_vs_gap(rows, out_dir):
    """Layering order parameter xi against H/2a (main series)."""
    g, y, e = _xy(_series(rows, main_series(rows)), "xi")
    if g.size == 0:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    _gap_axis(ax, rows)
    _errorbar(ax, g, y, e, fmt="o-", color="tab:purple")
    ax.set_xlabel("H / 2a")
    ax.set_ylabel(r"layering order $\xi$")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(frameon=False, fontsize=7)
    return _save(fig, out_dir, "xi_vs_gap", any(r["synthetic"] for r in rows))


def fit_viscosity_xi(rows) -> dict | None:
    """Linear fit of |eta*|/eta_bulk against xi over the main series."""
    sel = [r for r in _series(rows, main_series(rows))
           if r.get("xi") is not None and r.get("eta_rel") is not None]  # fmt: skip
    return A.linear_fit([r["xi"] for r in sel], [r["eta_rel"] for r in sel])


def fig_viscosity_vs_xi(rows, out_dir):
    """|eta*|/eta_bulk against xi with a linear fit and its R (seed: R = 0.8031)."""
    sel = [r for r in _series(rows, main_series(rows))
           if r.get("xi") is not None and r.get("eta_rel") is not None]  # fmt: skip
    if not sel:
        return None
    x = np.array([r["xi"] for r in sel])
    y = np.array([r["eta_rel"] for r in sel])
    ex = np.array([r.get("xi_err") or 0.0 for r in sel])
    ey = np.array([r.get("eta_rel_err") or 0.0 for r in sel])
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    sc = ax.scatter(x, y, c=[r["gap"] for r in sel], cmap="viridis", zorder=3)
    ax.errorbar(x, y, xerr=ex, yerr=ey, fmt="none", ecolor="gray", capsize=2, zorder=2)
    fig.colorbar(sc, ax=ax, label="H / 2a")
    fit = A.linear_fit(x, y)
    if fit:
        xx = np.linspace(x.min(), x.max(), 20)
        ax.plot(xx, fit["slope"] * xx + fit["intercept"], "k--",
                label=f"linear fit, R = {fit['R']:.3f} (seed 0.8031)")  # fmt: skip
        ax.legend(frameon=False, fontsize=8)
    ax.set_xlabel(r"layering order $\xi$")
    ax.set_ylabel(r"$|\eta^*| / \eta_{bulk}$")
    return _save(fig, out_dir, "viscosity_vs_xi", any(r["synthetic"] for r in rows))


def fig_hydro_contact_vs_gap(rows, out_dir):
    """Total, hydrodynamic and contact parts over the total bulk |eta*| against H/2a.

    Each curve is the magnitude of a complex viscosity: |eta*_H| and |eta*_C| need not
    add up to |eta*| = |eta*_H + eta*_C| (their phases differ); the figure says so.
    """
    s = _series(rows, main_series(rows))
    g, y, e = _xy(s, "eta_rel")
    if g.size == 0:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    _gap_axis(ax, rows)
    _errorbar(ax, g, y, e, fmt="s-", color="tab:red", label="total")
    parts = (("hydro_rel", "goldenrod", r"hydrodynamic $|\eta^*_H|$"),
             ("contact_rel", "hotpink", r"short-range repulsion $|\eta^*_C|$"))  # fmt: skip
    for key, c, lab in parts:
        gg, yy, ee = _xy(s, key)
        if gg.size:
            _errorbar(ax, gg, yy, ee, fmt="o-", color=c, label=lab)
    ax.set_xlabel("H / 2a")
    ax.set_ylabel(r"$|\eta^*| / |\eta^*_{bulk}|$ (total bulk)")
    ax.set_title("magnitudes of complex parts: they need not add up to the total", fontsize=8)
    ax.legend(frameon=False, fontsize=7)
    return _save(fig, out_dir, "hydro_contact_vs_gap", any(r["synthetic"] for r in rows))


def fig_bridges_vs_gap(rows, out_dir):
    """Number of wall-to-wall contact bridges against H/2a (main series)."""
    g, y, e = _xy(_series(rows, main_series(rows)), "n_bridges")
    if g.size == 0:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    _gap_axis(ax, rows)
    _errorbar(ax, g, y, e, fmt="D-", color="tab:green")
    ax.set_xlabel("H / 2a")
    ax.set_ylabel("system-spanning bridges per frame")
    ax.legend(frameon=False, fontsize=7)
    return _save(fig, out_dir, "bridges_vs_gap", any(r["synthetic"] for r in rows))


def fig_y_histograms(rows, out_dir):
    """Histograms of the centre height y/2a at the smallest and the largest gap."""
    s = [r for r in _series(rows, main_series(rows)) if r.get("profile")]
    if not s:
        return None
    s.sort(key=lambda r: r["gap"])
    picks = [s[0]] if len(s) == 1 else [s[0], s[-1]]
    plt = _plt()
    fig, axes = plt.subplots(1, len(picks), figsize=(4.2 * len(picks), 3.4), squeeze=False)
    for ax, r in zip(axes[0], picks, strict=True):
        prof = r["profile"]
        d = r.get("reference_diameter") or 2.0
        x = np.asarray(prof["centers"], float) / d
        dens = prof["density"]
        total = np.sum([np.nan_to_num(np.asarray(v, float)) for v in dens.values()], axis=0)
        width = prof.get("bin_width", x[1] - x[0] if x.size > 1 else 0.1) / d
        ax.bar(x, total / max(total.max(), 1e-300), width=width, color="tab:red", alpha=0.8)
        ax.set_xlabel("y / 2a (bottom wall at 0)")
        ax.set_ylabel("normalised count")
        ax.set_title(f"H/2a = {r['gap']:g}" + (f", xi = {r['xi']:.2f}" if r.get("xi")
                                                is not None else ""))  # fmt: skip
    return _save(fig, out_dir, "y_histograms", any(r["synthetic"] for r in rows))


def _by_series(rows, keep):
    out = {}
    for r in rows:
        if not r["bulk"] and keep(r) and r.get("eta_rel") is not None:
            out.setdefault(r["series"], []).append(r)
    return out


def _compare(rows, out_dir, name, keep, title, label=None):
    """Series that ``keep`` selects, labelled ``label(phi, r)`` (default: phi and r)."""
    label = label or A.label_of
    groups = _by_series(rows, keep)
    if len(groups) < 1:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3.6))
    _gap_axis(ax, rows)
    markers = "so^Dv<>"
    for i, (_, rs) in enumerate(
        sorted(groups.items(), key=lambda kv: (kv[1][0]["phi"], kv[1][0]["r"]))
    ):
        g, y, e = _xy(rs, "eta_rel")
        _errorbar(ax, g, y, e, fmt=markers[i % len(markers)] + "-",
                  label=label(rs[0]["phi"], rs[0]["r"]))  # fmt: skip
    ax.axhline(1.0, ls="--", color="gray")
    ax.set_xlabel("H / 2a")
    ax.set_ylabel(r"$|\eta^*| / \eta_{bulk}$")
    ax.set_title(title)
    ax.legend(frameon=False, fontsize=7)
    return _save(fig, out_dir, name, any(r["synthetic"] for r in rows))


def fig_phi_comparison(rows, out_dir):
    """Monodisperse series at every phi (seed: 0.38 against 0.52)."""
    return _compare(
        rows, out_dir, "phi_comparison", lambda r: not r["r"], "volume fraction (monodisperse)"
    )


def _ratio_label(phi, r) -> str:
    return "r = 0 (monodisperse)" if not r else f"r = {r:g}"


def fig_bidisperse(rows, out_dir):
    """Series at phi = 0.52 for every small:large number ratio r (seed: 0, 1, 3)."""
    return _compare(
        rows,
        out_dir,
        "bidisperse",
        lambda r: abs(r["phi"] - 0.52) < 1e-9,
        "bidisperse 2 um / 1.3 um, phi = 0.52",
        label=_ratio_label,
    )


def fig_hydrodynamic_viscosity_vs_gap(rows, out_dir):
    """Hydrodynamic viscosity over eta_f against H/2a: LR runs, SD, LR on the SD frames.

    The seed's comparison (Fig. "hydrocontact" b) of the lubrication-repulsion model's
    hydrodynamic viscosity (``lr_hydro`` = 1 + eta' of the runs' hydrodynamic pair
    stress) with the full hydrodynamic viscosity by Stokesian dynamics of
    Brownian-dynamics configurations (``sd_eta``, mean stresslet), plus, where the
    evaluation made it, the lubrication-repulsion model's viscosity of the same frozen
    Brownian frames (``sd_eta_lr_frozen``: like for like with SD, pair lubrication only).
    Dashed: the bulk values (LR runs; SD of a bulk Lees-Edwards Brownian run). There is
    no bulk LR-frozen value (``lubrication_repulsion_viscosity`` is for slabs).
    """
    s = _series(rows, main_series(rows))
    curves = [
        ("lr_hydro", "s-", "goldenrod", "LR runs (1 + hydrodynamic eta')"),
        ("sd_eta", "o-", "tab:blue", "SD of BD frames"),
        ("sd_eta_lr_frozen", "^--", "tab:gray", "LR model on the same BD frames"),
    ]
    data = [(k, _xy(s, k), fmt, c, lab) for k, fmt, c, lab in curves]
    if not any(xy[0].size for k, xy, *_ in data if k in ("lr_hydro", "sd_eta")):
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.6))
    _gap_axis(ax, rows)
    for _, (g, y, e), fmt, c, lab in data:
        if g.size:
            _errorbar(ax, g, y, e, fmt=fmt, color=c, label=lab)
    main = main_series(rows)
    bulk = [r for r in rows if r["bulk"] and r["series"] == main]
    lows, highs = [], []
    for _, (_g, y, e), *_ in data:
        e = np.where(np.isfinite(e), e, 0.0)
        lows += list(y - e)
        highs += list(y + e)
    for key, c, lab in (("lr_hydro", "goldenrod", "LR bulk"), ("sd_eta", "tab:blue", "SD bulk")):
        if bulk and bulk[0].get(key) is not None:
            ax.axhline(bulk[0][key], ls="--", color=c, lw=1, label=lab)
            lows.append(bulk[0][key])
            highs.append(bulk[0][key])
    ax.set_xlabel("H / 2a")
    ax.set_ylabel(r"hydrodynamic viscosity $\eta_H / \eta_f$")
    # the y range fits the data (10 % margins); the legend goes outside, to the right
    lo, hi = min(lows), max(highs)
    pad = 0.1 * (hi - lo) if hi > lo else 0.1 * max(abs(hi), 1.0)
    ax.set_ylim(max(0.0, lo - pad), hi + pad)
    r0 = s[0]
    ax.set_title(A.label_of(r0["phi"], r0["r"]))
    ax.legend(frameon=False, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return _save(fig, out_dir, "hydrodynamic_viscosity_vs_gap", any(r["synthetic"] for r in rows))


def pick_cross_section_gaps(gaps, n: int = 2) -> tuple[list[float], list[float]]:
    """Up to ``n`` commensurate and ``n`` incommensurate gaps between 2.5 and 5.

    Commensurate: H/2a nearest to an integer (whole layers fit); incommensurate: nearest
    to a half-integer (the seed's buckled gaps, 3.5 and 3.9). Ties go to the smaller gap.
    """
    pool = sorted({float(g) for g in gaps if 2.5 <= g <= 5.0})

    def frac(g):
        return abs(g - round(g))

    com = sorted(pool, key=lambda g: (frac(g), g))
    com = sorted([g for g in com if frac(g) <= 0.125][:n])
    inc = sorted(pool, key=lambda g: (abs(frac(g) - 0.5), g))
    inc = sorted([g for g in inc if frac(g) >= 0.375][:n])
    return com, inc


def fig_cross_sections(rows, out_dir):
    """x-z cross-sections of the middle layer, coloured by height (seed, Appendix A).

    For two commensurate and two incommensurate gaps of the main series: the spheres of
    the layer nearest the mid-plane (layers from the histogram pooled over the last 10
    frames) in the last frame of the first replica, drawn at
    their size in the x-z plane (flow to the right, vorticity up) and coloured by their
    height y/2a above the bottom wall. Buckled stripes show as bands of one colour
    along x.
    """
    s = [r for r in _series(rows, main_series(rows)) if r.get("trajectory")]
    com, inc = pick_cross_section_gaps([r["gap"] for r in s])
    picks = [(g, "commensurate") for g in com] + [(g, "incommensurate") for g in inc]
    if not picks:
        return None
    from matplotlib.collections import EllipseCollection

    from hoomd_confsusp.analysis.frames import from_frame, open_trajectory
    from hoomd_confsusp.analysis.layering import assign_layers, layering_order
    from hoomd_confsusp.analysis.profiles import density_profile, pool_profiles

    plt = _plt()
    fig, axes = plt.subplots(1, len(picks), figsize=(3.6 * len(picks), 3.9), squeeze=False)
    by_gap = {r["gap"]: r for r in s}
    for ax, (gap, kind) in zip(axes[0], picks, strict=True):
        with open_trajectory(by_gap[gap]["trajectory"]) as traj:
            # the layers of the last frames' pooled histogram: one frame of a small
            # cell resolves too few peaks
            confs = [from_frame(traj[i]) for i in range(max(0, len(traj) - 10), len(traj))]
        conf = confs[-1]
        lay = layering_order(pool_profiles([density_profile(c) for c in confs]))
        labels = assign_layers(conf, layering=lay)
        h = conf.heights()
        d_ref = conf.reference_diameter
        if lay.n_layers:
            mids = [0.5 * (lo + hi) for lo, hi in lay.layer_bounds]
            mid = int(np.argmin([abs(m - 0.5 * conf.gap) for m in mids]))
            sel = labels == mid
        else:  # no layers resolved: a slab one diameter thick about the mid-plane
            sel = np.abs(h - 0.5 * conf.gap) < 0.5 * d_ref
        pos = conf.suspension_positions()[sel]
        dia = conf.suspension_diameters()[sel]
        order = np.argsort(h[sel])
        coll = EllipseCollection(dia[order], dia[order], np.zeros(order.size), units="xy",
                                 offsets=pos[order][:, [0, 2]], offset_transform=ax.transData,
                                 cmap="viridis", edgecolors="k", linewidths=0.2)  # fmt: skip
        coll.set_array(h[sel][order] / d_ref)
        ax.add_collection(coll)
        Lx, _, Lz = conf.box
        ax.set_xlim(-Lx / 2, Lx / 2)
        ax.set_ylim(-Lz / 2, Lz / 2)
        ax.set_aspect("equal")
        ax.set_xlabel("x [a] (flow)")
        ax.set_ylabel("z [a] (vorticity)")
        ax.set_title(f"H/2a = {gap:g} ({kind})", fontsize=9)
        fig.colorbar(coll, ax=ax, shrink=0.7, label="y / 2a")
    return _save(fig, out_dir, "cross_sections", any(r["synthetic"] for r in rows))


def make_figures(rows: list[dict], out_dir: str, fingerprint: str | None = None) -> dict:
    """Draw every figure, write ``results.csv`` and ``manifest.json``; return the manifest."""
    os.makedirs(out_dir, exist_ok=True)
    made, skipped = {}, {}
    for name in FIGURES:
        func = globals()["fig_" + name]
        try:
            path = func(rows, out_dir)
        except Exception as err:  # noqa: BLE001 (one figure must not stop the others)
            skipped[name] = f"error: {type(err).__name__}: {err}"
            continue
        if path:
            made[name] = os.path.basename(path)
        else:
            skipped[name] = "no data for it yet"
    for name in skipped:  # remove stale output of a figure that can no longer be drawn
        for ext in (".png", ".pdf"):
            p = os.path.join(out_dir, name + ext)
            if os.path.exists(p):
                os.unlink(p)
    A.write_table(
        [{k: v for k, v in r.items() if k not in ("profile", "trajectory")} for r in rows],
        os.path.join(out_dir, "results.csv"),
    )
    manifest = {
        "figures": made, "skipped": skipped, "fit_viscosity_xi": fit_viscosity_xi(rows),
        "main_series": main_series(rows), "n_rows": len(rows),
        "synthetic": any(r["synthetic"] for r in rows), "fingerprint": fingerprint,
        "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }  # fmt: skip
    with open(os.path.join(out_dir, "manifest.json"), "w", encoding="utf-8") as fh:
        json.dump(manifest, fh, indent=2)
    return manifest
