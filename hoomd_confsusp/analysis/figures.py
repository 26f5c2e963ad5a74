"""Figures of the structure analysis (matplotlib, Agg backend, PNG files).

* :func:`plot_profile`: the height histogram across the gap (as the seed's
  layering figure), per species, with the detected peaks and minima;
* :func:`plot_layer_maps`: each layer in the x-z plane, coloured by the
  out-of-plane displacement ``u = y - <y>_layer``, which shows buckled stripes;
* :func:`plot_bridges`: x-y projection of the suspension with the contacts of
  spanning clusters drawn and the walls marked;
* :func:`plot_series`: xi and the bridge count against frame;
* :func:`plot_rdf`: overall, in-layer and adjacent-layer g(r).

Every function takes a :class:`~hoomd_confsusp.analysis.frames.Configuration`
and/or analysis results, writes one PNG and returns its path.
"""

from __future__ import annotations

import os

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def plot_profile(profile, layering, path, note: str | None = None) -> str:
    """Height histogram across the gap, with peaks marked.

    Args:
        profile: the :class:`~hoomd_confsusp.analysis.profiles.DensityProfile`.
        layering: its :class:`~hoomd_confsusp.analysis.layering.LayeringResult`.
        path: the PNG to write.
        note: added to the title after xi (e.g. "pooled over 10 frames").

    Returns:
        ``path``.
    """
    plt = _plt()
    d = profile.reference_diameter
    fig, ax = plt.subplots(figsize=(6, 3.5))
    x = profile.centers / d
    for key, c in profile.counts.items():
        if key == "all" and len(profile.counts) == 2:
            continue
        ax.step(x, c, where="mid", lw=1.2 if key == "all" else 0.9, label=key)
    if layering.n_layers:
        ax.plot(layering.peak_heights / d, layering.f_max, "v", color="k", ms=5, label="peaks")
        ax.plot(
            layering.peak_heights / d,
            layering.f_min,
            "_",
            color="k",
            ms=10,
            label="reference minima",
        )
    ax.set_xlabel("height above bottom wall  y / d")
    ax.set_ylabel(f"count per bin (bin {profile.bin_width / d:.4f} d)")
    title = f"H/d = {profile.gap / d:.3g},  xi = {layering.xi:.3f}"
    ax.set_title(title if note is None else f"{title} ({note})")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)


def plot_layer_maps(conf, labels, stripes, path, max_layers: int = 6) -> str:
    """x-z maps of each layer coloured by out-of-plane displacement."""
    plt = _plt()
    pos = conf.suspension_positions()
    h = conf.heights()
    n_layers = int(labels.max()) + 1 if labels.size else 0
    shown = list(range(min(n_layers, max_layers)))
    if not shown:
        fig, ax = plt.subplots(figsize=(4, 3))
        ax.text(0.5, 0.5, "no layers detected", ha="center", va="center")
        ax.set_axis_off()
        fig.savefig(path, dpi=100)
        plt.close(fig)
        return os.fspath(path)
    ncol = min(3, len(shown))
    nrow = int(np.ceil(len(shown) / ncol))
    aspect = conf.box[2] / conf.box[0]
    fig, axes = plt.subplots(
        nrow, ncol, figsize=(4.2 * ncol, 4.2 * nrow * aspect + 0.6), squeeze=False
    )
    by_layer = {s.layer: s for s in stripes}
    d = conf.reference_diameter
    for ax, layer in zip(axes.ravel(), shown, strict=False):
        sel = labels == layer
        u = h[sel] - h[sel].mean()
        lim = max(float(np.abs(u).max()), 1e-12)
        sc = ax.scatter(
            pos[sel, 0], pos[sel, 2], c=u / d, s=4, cmap="coolwarm", vmin=-lim / d, vmax=lim / d
        )
        s = by_layer.get(layer)
        title = f"layer {layer}"
        if s is not None:
            title += (
                f": lambda={s.wavelength / d:.2g} d, A={s.amplitude / d:.2g} d, "
                f"{s.angle_deg:.0f} deg" + (" (buckled)" if s.buckled else "")
            )
        ax.set_title(title, fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlabel("x (flow)")
        ax.set_ylabel("z (vorticity)")
        fig.colorbar(sc, ax=ax, shrink=0.8, label="u / d")
    for ax in axes.ravel()[len(shown) :]:
        ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)


def _count(n: int, noun: str) -> str:
    """``"1 chain"``, ``"2 chains"``: a count with its noun in the right number."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def plot_bridges(conf, bridge_result, path) -> str:
    """x-y projection with the spanning clusters' contacts drawn."""
    plt = _plt()
    from matplotlib.collections import LineCollection

    pos = conf.suspension_positions()
    d = conf.reference_diameter
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.scatter(pos[:, 0] / d, pos[:, 1] / d, s=2, c="0.75", lw=0)
    members = bridge_result.bridge_particles
    if members.size:
        inset = np.isin(bridge_result.network.pairs, members).all(axis=1)
        pr = bridge_result.network.pairs[inset]
        a, b = pos[pr[:, 0]], pos[pr[:, 1]]
        lx = conf.box[0]
        dx = b[:, 0] - a[:, 0]
        b = b.copy()
        b[:, 0] = a[:, 0] + dx - lx * np.round(dx / lx)
        segs = np.stack([a[:, [0, 1]], b[:, [0, 1]]], axis=1) / d
        ax.add_collection(LineCollection(segs, colors="C3", lw=1.0))
        ax.scatter(pos[members, 0] / d, pos[members, 1] / d, s=6, c="C3", lw=0)
    for yw in (conf.wall_bottom_y, conf.wall_top_y):
        ax.axhline(yw / d, color="k", lw=1.5)
    ax.set_xlabel("x / d (flow)")
    ax.set_ylabel("y / d (gradient)")
    ax.set_title(
        f"bridges: {_count(bridge_result.n_bridges, 'chain')}, "
        f"{_count(bridge_result.n_spanning_clusters, 'spanning cluster')}",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)


def plot_series(series, frames, path, xi_pooled: float | None = None) -> str:
    """Xi (per frame, and pooled over the frames if given) and bridges against frame."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3))
    ax.plot(frames, series["xi"], "o-", ms=3, label="xi per frame")
    if xi_pooled is not None:
        ax.axhline(xi_pooled, color="k", ls=":", lw=1.2, label=f"xi pooled = {xi_pooled:.3f}")
        ax.legend(fontsize=8, loc="upper left")
    ax.set_xlabel("frame")
    ax.set_ylabel("xi")
    ax2 = ax.twinx()
    ax2.plot(frames, series["n_bridges"], "s--", ms=3, color="C3", label="bridges")
    ax2.set_ylabel("bridges", color="C3")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)


def plot_rdf(rdf_result, reference_diameter, path) -> str:
    """Overall (3D), in-layer and adjacent-layer (2D) g(r)."""
    plt = _plt()
    d = reference_diameter
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(rdf_result.r / d, rdf_result.g, label="overall (slab-normalised)")
    if np.isfinite(rdf_result.g_layer).any():
        ax.plot(rdf_result.r_layer / d, rdf_result.g_layer, label="in layer (2D)")
    if np.isfinite(rdf_result.g_interlayer).any():
        ax.plot(rdf_result.r_layer / d, rdf_result.g_interlayer, label="adjacent layers (2D)")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("r / d")
    ax.set_ylabel("g(r)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)
