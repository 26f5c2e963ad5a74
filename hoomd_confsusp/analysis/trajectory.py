"""Every analysis of a frame, and time series over a trajectory.

:func:`analyze_frame` runs the profile, xi, layer assignment, psi_4/psi_6,
stripes, bridges, RDFs and the regime label on one frame and returns a
:class:`FrameAnalysis`. :func:`analyze_trajectory` does so for chosen frames of
a GSD file (with a tqdm progress bar) and averages: scalar time series
(xi, number of layers, bridges, ...) with mean and standard deviation over the
chosen frames, and the mean density profile and g(r) curves (frames whose
binning differs, e.g. because the gap changed, are excluded from the curve
averages with a warning).

Layers of several frames: a small cell holds too few spheres per frame for the peaks of
one frame's height histogram to pass the significance test, so its own xi is 0 and it
has no layers. :func:`analyze_trajectory` therefore finds the peaks once, in the
histogram pooled over the chosen frames (as the seed accumulates its histograms), and
assigns every frame's layers, and so its psi_4/psi_6, stripes and regime label, from
those pooled peaks. Each frame still reports its own xi (``xi``); the trajectory's
``layering`` record gives the xi it uses (pooled over the frames, or the frame's own for
a single frame) beside the per-frame mean.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from . import regime
from .bond_order import layer_bond_order
from .bridges import BridgeResult
from .bridges import bridges as find_bridges
from .buckling import layer_stripes
from .frames import as_configuration, from_frame, open_trajectory
from .layering import LayeringResult, assign_layers, layering_order
from .profiles import DensityProfile, density_profile, pool_profiles
from .rdf import RDFResult
from .rdf import rdf as compute_rdf


@dataclass
class AnalysisOptions:
    """Parameters of :func:`analyze_frame` (lengths in units of d_max unless noted).

    Attributes:
        bin_width: profile bin width in the frame's length unit (default 0.0675 d_max).
        n_sigma: peak significance (Poisson sigmas).
        min_separation: smallest layer distance.
        half_width: largest distance of a layer member from its peak.
        contact_tolerance: contact gap tolerance in the frame's length unit
            (default 0.01 d_max).
        lambda_min: shortest stripe wavelength.
        shear_direction: direction of the wall motion [degrees from x towards z] that the
            stripe angles refer to (a run's ``protocol.direction``).
        rdf_bins: bins of the g(r) curves.
        rdf_r_max: range of the overall g(r), frame length unit (default 2.5 d_max).
        compute_rdf: whether to compute the g(r) curves.
        thresholds: regime thresholds.
    """

    bin_width: float | None = None
    n_sigma: float = 5.0
    min_separation: float = 0.5
    half_width: float = 0.5
    contact_tolerance: float | None = None
    lambda_min: float = 1.5
    shear_direction: float = 0.0
    rdf_bins: int = 100
    rdf_r_max: float | None = None
    compute_rdf: bool = True
    thresholds: regime.RegimeThresholds = field(default_factory=regime.RegimeThresholds)

    def to_dict(self) -> dict:
        """JSON-ready dictionary."""
        d = dict(self.__dict__)
        d["thresholds"] = self.thresholds.to_dict()
        return d


@dataclass
class FrameAnalysis:
    """All structure measurements of one frame."""

    step: int | None
    gap: float
    reference_diameter: float
    n_suspension: int
    wall_source: str
    profile: DensityProfile
    layering: LayeringResult
    labels: np.ndarray
    layer_order: list
    stripes: list
    bridges: BridgeResult
    rdf: RDFResult | None
    regime: str
    layers_from: LayeringResult | None = None

    @property
    def layer_layering(self) -> LayeringResult:
        """The peaks the layers and the regime come from (pooled, or the frame's own)."""
        return self.layering if self.layers_from is None else self.layers_from

    def summary(self) -> dict:
        """Scalars and per-layer records of the frame (JSON-ready).

        ``xi`` and ``n_layers`` are the frame's own; ``layers_xi`` and
        ``layers_n_layers`` those of the peaks its layers were assigned from.
        """
        return {
            "step": self.step,
            "gap": self.gap,
            "gap_over_d": self.gap / self.reference_diameter,
            "reference_diameter": self.reference_diameter,
            "n_suspension": self.n_suspension,
            "wall_source": self.wall_source,
            "xi": self.layering.xi,
            "n_layers": self.layering.n_layers,
            "layers_xi": self.layer_layering.xi,
            "layers_n_layers": self.layer_layering.n_layers,
            "layers_from": "frame" if self.layers_from is None else "pooled",
            "layering": self.layering.to_dict(),
            "layers": [o.to_dict() for o in self.layer_order],
            "stripes": [s.to_dict() for s in self.stripes],
            "bridges": self.bridges.to_dict(),
            "n_bridges": self.bridges.n_bridges,
            "any_buckled": any(s.buckled for s in self.stripes),
            "regime": self.regime,
        }


def _layering(profile: DensityProfile, o: AnalysisOptions) -> LayeringResult:
    return layering_order(
        profile, min_separation=o.min_separation, n_sigma=o.n_sigma, half_width=o.half_width
    )


def analyze_frame(
    system,
    options: AnalysisOptions | None = None,
    keep_maps: bool = False,
    layers_from: LayeringResult | None = None,
    **overrides,
) -> FrameAnalysis:
    """Run every structure analysis on one frame.

    Args:
        system: a GSD frame, configuration or arrays.
        options: analysis parameters (defaults if None).
        keep_maps: keep the S_u grids of the stripe analysis (for figures).
        layers_from: peaks to assign the layers from and to label the regime with
            (e.g. those of the histogram pooled over several frames); default the
            frame's own. The frame's own xi is computed and reported either way.
        **overrides: passed to ``as_configuration``.

    Returns:
        :class:`FrameAnalysis`.
    """
    o = options or AnalysisOptions()
    conf = as_configuration(system, **overrides)
    prof = density_profile(conf, bin_width=o.bin_width)
    lay = _layering(prof, o)
    used = lay if layers_from is None else layers_from
    labels = assign_layers(conf, layering=used)
    order = layer_bond_order(conf, labels=labels)
    stripes = layer_stripes(conf, labels=labels, lambda_min=o.lambda_min, keep_maps=keep_maps,
                            shear_direction=o.shear_direction)  # fmt: skip
    br = find_bridges(conf, tolerance=o.contact_tolerance)
    g = (
        compute_rdf(conf, labels=labels, r_max=o.rdf_r_max, bins=o.rdf_bins)
        if o.compute_rdf
        else None
    )
    label = regime.classify_regime(
        used.xi, br.n_bridges, any(s.buckled for s in stripes), o.thresholds
    )
    return FrameAnalysis(
        step=conf.step,
        gap=conf.gap,
        reference_diameter=conf.reference_diameter,
        n_suspension=conf.n_suspension,
        wall_source=conf.wall_source,
        profile=prof,
        layering=lay,
        labels=labels,
        layer_order=order,
        stripes=stripes,
        bridges=br,
        rdf=g,
        regime=label,
        layers_from=layers_from,
    )


def select_frames(spec, n_frames: int) -> list[int]:
    """Frame indices from a selection.

    Args:
        spec: None (all frames), an int (one frame, negative from the end), a
            sequence of ints, a ``slice``, or a string: ``"start:stop[:step]"``
            (Python slice syntax), ``"last:N"`` (the last N frames) or ``"7"``.
        n_frames: frames in the trajectory.

    Returns:
        Sorted unique indices.
    """
    if spec is None:
        idx = list(range(n_frames))
    elif isinstance(spec, (int, np.integer)):
        idx = [int(spec) % n_frames] if -n_frames <= spec < n_frames else []
    elif isinstance(spec, slice):
        idx = list(range(n_frames))[spec]
    elif isinstance(spec, str):
        s = spec.strip()
        try:
            if s.startswith("last:"):
                k = int(s[5:])
                idx = list(range(max(0, n_frames - k), n_frames))
            elif ":" in s:
                parts = [int(p) if p.strip() else None for p in s.split(":")]
                if len(parts) > 3:
                    raise ValueError
                idx = list(range(n_frames))[slice(*parts)]
            else:
                return select_frames(int(s), n_frames)
        except ValueError as err:
            raise ValueError(
                f"cannot read the frame selection {spec!r}; use 'start:stop:step', 'last:N' or "
                "an index"
            ) from err
    else:
        idx = [int(i) for i in spec]
        bad = [i for i in idx if not -n_frames <= i < n_frames]
        if bad:
            raise ValueError(f"frames {bad} do not exist; the trajectory has {n_frames} frames")
        idx = [i % n_frames for i in idx]
    if not idx:
        raise ValueError(f"the frame selection {spec!r} selects no frame of {n_frames}")
    return sorted(set(idx))


@dataclass
class TrajectoryAnalysis:
    """Per-frame summaries and averages over the chosen frames.

    Attributes:
        frames: frame indices analysed.
        per_frame: list of :meth:`FrameAnalysis.summary` dictionaries.
        series: scalar time series (numpy arrays keyed by name).
        mean_profile: mean density profile (``centers`` and per-species ``density``).
        mean_rdf: mean g(r) curves (or None).
        last: the :class:`FrameAnalysis` of the last frame analysed (for figures).
        pooled: layering of the height histogram pooled over the frames, from which
            every frame's layers (and regime) were assigned; for one frame, its own.
    """

    frames: list
    per_frame: list
    series: dict
    mean_profile: dict
    mean_rdf: dict | None
    last: FrameAnalysis
    pooled: LayeringResult | None = None

    def layering_summary(self) -> dict:
        """The xi to quote, where it comes from, and the per-frame values beside it.

        ``xi`` and ``n_layers`` are those of the histogram pooled over the frames (the
        frame's own for a single frame): the meaningful value when single frames hold
        too few spheres for significant peaks. ``xi_frame_mean`` and ``xi_frame_std``
        are the per-frame values (0 in small cells).
        """
        xi_frames = np.asarray(self.series["xi"], dtype=float)
        n = len(self.frames)
        pooled = self.pooled if self.pooled is not None else self.last.layering
        return {
            "xi": pooled.xi,
            "n_layers": pooled.n_layers,
            "peak_heights": pooled.peak_heights.tolist(),
            "source": f"histogram pooled over {n} frames" if n > 1 else "single frame",
            "n_frames": n,
            "xi_frame_mean": float(np.mean(xi_frames)),
            "xi_frame_std": float(np.std(xi_frames)),
        }

    def averages(self) -> dict:
        """Mean and standard deviation of every scalar series, and regime counts."""
        out = {}
        for key, v in self.series.items():
            if key in ("step", "regime"):
                continue
            v = np.asarray(v, dtype=float)
            out[key] = {
                "mean": float(np.nanmean(v)) if np.isfinite(v).any() else None,
                "std": float(np.nanstd(v)) if np.isfinite(v).any() else None,
            }
        regimes = list(self.series["regime"])
        out["regime_counts"] = {r: regimes.count(r) for r in regime.REGIMES}
        out["regime"] = max(regime.REGIMES, key=regimes.count)
        return out

    def to_dict(self) -> dict:
        """JSON-ready dictionary."""
        return {
            "frames": self.frames,
            "layering": self.layering_summary(),
            "averages": self.averages(),
            "series": {
                k: [x if isinstance(x, str) else (None if x is None else float(x)) for x in v]
                for k, v in self.series.items()
            },
            "mean_profile": self.mean_profile,
            "mean_rdf": self.mean_rdf,
            "per_frame": self.per_frame,
        }


def _curve_mean(curves):
    ref = curves[0][0]
    ok = [c for x, c in curves if x.shape == ref.shape and np.allclose(x, ref)]
    if len(ok) < len(curves):
        warnings.warn(
            f"{len(curves) - len(ok)} frames have different bins and are left out of "
            "the mean curves",
            stacklevel=3,
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN bins stay NaN
        return ref, np.nanmean(np.vstack(ok), axis=0)


def analyze_trajectory(
    source, frames=None, options: AnalysisOptions | None = None, progress: bool = True, **overrides
) -> TrajectoryAnalysis:
    """Analyse chosen frames of a trajectory and average the results.

    Args:
        source: a GSD file name, or a sequence of frames / configurations.
        frames: frame selection (see :func:`select_frames`); default all.
        options: analysis parameters.
        progress: show a tqdm progress bar.
        **overrides: passed to ``as_configuration`` for every frame.

    Returns:
        :class:`TrajectoryAnalysis`.
    """
    from tqdm.auto import tqdm

    traj = None
    if isinstance(source, (str, bytes)) or hasattr(source, "__fspath__"):
        traj = open_trajectory(source)
        seq = traj
    else:
        seq = list(source)
        if not seq:
            raise ValueError("no frames to analyse; give a non-empty trajectory")
    o = options or AnalysisOptions()

    def read(i):
        try:
            item = seq[i]
        except Exception as err:
            raise ValueError(
                f"frame {i} cannot be read ({err}); the file may be "
                "truncated, select earlier frames"
            ) from err
        if hasattr(item, "particles"):
            return from_frame(item, **overrides)
        return as_configuration(item, **overrides)

    try:
        idx = select_frames(frames, len(seq))
        # the peaks of the pooled histogram give every frame its layers (module doc)
        pooled = None
        if len(idx) > 1:
            pooled = _layering(
                pool_profiles([density_profile(read(i), bin_width=o.bin_width) for i in idx]), o
            )
        results = []
        sparse = set()  # frames with a layer too sparse for psi or stripes
        for i in tqdm(idx, desc="analyze", unit="frame", disable=not progress):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                fa = analyze_frame(read(i), o, keep_maps=(i == idx[-1]), layers_from=pooled)
            for w in caught:
                if "holds" in str(w.message) and "particles" in str(w.message):
                    sparse.add(i)
                else:
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
            results.append((i, fa))
    finally:
        if traj is not None:
            traj.close()
    if sparse:
        # one note for the trajectory instead of one per layer and frame
        warnings.warn(
            f"{len(sparse)} of {len(idx)} frames have a layer with too few particles for "
            "psi_4/psi_6 or the stripe analysis (those values are NaN)",
            stacklevel=2,
        )
    per = [fa.summary() for _, fa in results]
    keys = ["step", "gap", "xi", "n_layers", "n_bridges", "regime"]
    series = {k: [p[k] for p in per] for k in keys}
    series["n_spanning_clusters"] = [fa.bridges.n_spanning_clusters for _, fa in results]
    series["mean_coordination"] = [p["bridges"]["mean_coordination"] for p in per]
    series["psi6_mean"] = [
        np.nanmean([o.psi6 for o in fa.layer_order]) if fa.layer_order else np.nan
        for _, fa in results
    ]
    series["psi4_mean"] = [
        np.nanmean([o.psi4 for o in fa.layer_order]) if fa.layer_order else np.nan
        for _, fa in results
    ]
    series["max_stripe_amplitude"] = [
        max((s.amplitude for s in fa.stripes), default=np.nan) for _, fa in results
    ]
    species = results[-1][1].profile.density.keys()
    mean_prof = {"bin_width": results[-1][1].profile.bin_width, "density": {}}
    for sp in species:
        x, m = _curve_mean(
            [
                (fa.profile.centers, fa.profile.density.get(sp, np.zeros_like(fa.profile.centers)))
                for _, fa in results
            ]
        )
        mean_prof["centers"] = x.tolist()
        mean_prof["density"][sp] = m.tolist()
    mean_rdf = None
    if all(fa.rdf is not None for _, fa in results):
        r, g = _curve_mean([(fa.rdf.r, fa.rdf.g) for _, fa in results])
        rl, gl = _curve_mean([(fa.rdf.r_layer, fa.rdf.g_layer) for _, fa in results])
        _, gi = _curve_mean([(fa.rdf.r_layer, fa.rdf.g_interlayer) for _, fa in results])
        mean_rdf = {
            "r": r.tolist(),
            "g": _nan_none(g),
            "r_layer": rl.tolist(),
            "g_layer": _nan_none(gl),
            "g_interlayer": _nan_none(gi),
        }
    # xi of the histogram pooled over the frames (significant where single frames are not)
    if pooled is None:
        pooled = results[-1][1].layering
    mean_prof["xi_pooled"] = pooled.xi
    mean_prof["n_layers_pooled"] = pooled.n_layers
    return TrajectoryAnalysis(
        frames=idx,
        per_frame=per,
        series=series,
        mean_profile=mean_prof,
        mean_rdf=mean_rdf,
        last=results[-1][1],
        pooled=pooled,
    )


def _nan_none(a):
    return [None if not np.isfinite(x) else float(x) for x in np.asarray(a, dtype=float)]
