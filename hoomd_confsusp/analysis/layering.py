"""Layering order parameter xi and layer assignment.

The seed's order parameter over the N peaks of the height histogram is

    xi = 1 - (1/N) sum_i f_min^i / f_max^i ,

with ``f_max^i`` the height (count) of peak i and ``f_min^i`` the height of its
neighbouring minimum; xi = 1 for fully separated layers and 0 for a flat
profile. Dimensionless.

Peak detection (robust against counting noise), on the histogram padded with
one empty bin beyond each wall:

1. candidate peaks are local maxima at least ``min_separation`` (default
   0.5 d_max) apart (``scipy.signal.find_peaks`` with ``distance``);
2. each candidate's reference minimum is the *higher* of the lowest bins found
   on its left and on its right within ``window`` (default 1 d_max) of the
   peak, stopping at a higher peak (the topographic prominence base with a
   window, ``wlen``); ``f_min^i`` is that base and ``f_max^i`` the peak count;
3. a candidate is a significant peak when its prominence exceeds ``n_sigma``
   (default 5) Poisson standard deviations of the difference, either in its own
   bin, ``f_max - f_min >= n_sigma sqrt(f_max + f_min)`` (a sharp peak, e.g. at
   a wall), or summed over the ``w`` bins centred on it (``peak_width``, default
   0.2 d_max: 3 bins of the default width, about the width of a layer),
   ``F - w f_min >= n_sigma sqrt(F + w^2 f_min)`` with ``F`` their count (a broad
   one). The sum matters for pooled histograms of small cells: the demo's
   H/2a = 6 histogram (95 spheres, 10 frames) shows 7 peaks, of which the
   single-bin test passes only 5 (the two weak interior peaks are at 4.4 and 4.6
   sigma); summed over 3 bins the weakest is at 6.6 sigma. For a flat profile the
   largest noise value is 3.6 to 4.3 sigma in one bin and 3.6 to 5.3 summed
   over 3 (300 profiles each of 500, 2000 and 20000 particles in 148 bins; above
   5 in at most 0.7 % of them), so spurious peaks are rare.

If no peak is significant, xi = 0 (homogeneous). The window keeps a single
noise spike in a flat fluid from being compared with the empty bins at the
walls. Because the comparison is with the higher adjacent minimum, a peak
touching a wall is compared with the valley on its interior side.

Layers: layer i holds the particles whose heights lie between the minima that
separate peak i from its neighbours (the lowest bin between two significant
peaks), and within ``half_width`` (default 0.5 d_max) of the peak position;
other particles are unassigned (label -1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from .frames import as_configuration
from .profiles import DensityProfile, density_profile


@dataclass
class LayeringResult:
    """Peaks of the height histogram and the order parameter.

    Attributes:
        xi: the layering order parameter (dimensionless, 0 to 1).
        peak_heights: heights (above the bottom wall) of the significant peaks.
        f_max: peak counts.
        f_min: reference minimum counts.
        layer_bounds: ``(N, 2)`` height intervals of the layers.
        profile: the histogram used.
    """

    xi: float
    peak_heights: np.ndarray
    f_max: np.ndarray
    f_min: np.ndarray
    layer_bounds: np.ndarray
    profile: DensityProfile

    @property
    def n_layers(self) -> int:
        """Number of significant peaks (layers)."""
        return int(self.peak_heights.size)

    def to_dict(self) -> dict:
        """JSON-ready dictionary."""
        return {
            "xi": self.xi,
            "n_layers": self.n_layers,
            "peak_heights": self.peak_heights.tolist(),
            "f_max": self.f_max.tolist(),
            "f_min": self.f_min.tolist(),
            "layer_bounds": self.layer_bounds.tolist(),
        }


def find_layer_peaks(
    counts: np.ndarray,
    bin_width: float,
    reference_diameter: float,
    min_separation: float = 0.5,
    window: float = 1.0,
    n_sigma: float = 5.0,
    peak_width: float = 0.2,
):
    """Significant peaks of a height histogram (see the module description).

    Args:
        counts: histogram counts (non-negative).
        bin_width: bin width (length).
        reference_diameter: d_max (length).
        min_separation: smallest peak distance, in units of d_max.
        window: prominence window half-width, in units of d_max.
        n_sigma: significance threshold in Poisson standard deviations.
        peak_width: width over which a peak's counts are summed for the
            significance test, in units of d_max (rounded to an odd number of
            bins, at least 1; one bin gives the single-bin test).

    Returns:
        ``(index, f_max, f_min)``: bin indices of the peaks and their counts and
        reference minima.
    """
    c = np.asarray(counts, dtype=float)
    if c.ndim != 1 or np.any(~np.isfinite(c)) or np.any(c < 0):
        raise ValueError("counts must be a 1D array of non-negative finite numbers")
    padded = np.concatenate([[0.0], c, [0.0]])
    dist = max(1, int(round(min_separation * reference_diameter / bin_width)))
    wlen = 2 * max(1, int(round(window * reference_diameter / bin_width))) + 1
    idx, props = find_peaks(padded, distance=dist, prominence=0, wlen=wlen)
    h = padded[idx]
    prom = props["prominences"]
    base = h - prom
    w = max(1, int(round(peak_width * reference_diameter / bin_width)))
    w += 1 - w % 2  # odd: the window is centred on the peak
    summed = np.convolve(padded, np.ones(w), mode="same")[idx]
    sharp = prom >= n_sigma * np.sqrt(np.maximum(h + base, 1e-300))
    broad = summed - w * base >= n_sigma * np.sqrt(np.maximum(summed + w * w * base, 1e-300))
    keep = (sharp | broad) & (prom > 0)
    return idx[keep] - 1, h[keep], base[keep]


def layering_order(
    system,
    bin_width: float | None = None,
    min_separation: float = 0.5,
    window: float = 1.0,
    n_sigma: float = 5.0,
    half_width: float = 0.5,
    peak_width: float = 0.2,
    **overrides,
) -> LayeringResult:
    """Layering order parameter xi of the total suspension profile.

    Args:
        system: a frame, configuration, arrays, or a :class:`DensityProfile`.
        bin_width: histogram bin width (default 0.0675 d_max).
        min_separation: smallest layer distance in d_max.
        window: prominence window half-width in d_max.
        n_sigma: peak significance threshold (Poisson sigmas).
        half_width: largest distance of a layer member from its peak, in d_max.
        peak_width: width of the significance test's sum, in d_max.
        **overrides: passed to ``as_configuration``.

    Returns:
        :class:`LayeringResult`.
    """
    if isinstance(system, DensityProfile):
        prof = system
    else:
        prof = density_profile(system, bin_width=bin_width, **overrides)
    c = prof.counts["all"]
    idx, fmax, fmin = find_layer_peaks(
        c, prof.bin_width, prof.reference_diameter, min_separation, window, n_sigma, peak_width
    )
    xi = float(1.0 - np.mean(fmin / fmax)) if idx.size else 0.0
    hw = half_width * prof.reference_diameter
    bounds = np.zeros((idx.size, 2))
    for i, k in enumerate(idx):
        lo = 0.0 if i == 0 else prof.edges[idx[i - 1] + np.argmin(c[idx[i - 1] : k + 1])]
        hi = prof.gap if i == idx.size - 1 else prof.edges[k + np.argmin(c[k : idx[i + 1] + 1]) + 1]
        yk = prof.centers[k]
        bounds[i] = (max(lo, yk - hw), min(hi, yk + hw))
    if idx.size and idx.size > 1:
        # make neighbouring intervals disjoint: split at the shared minimum bin's centre
        for i in range(idx.size - 1):
            if bounds[i, 1] > bounds[i + 1, 0]:
                mid = 0.5 * (bounds[i, 1] + bounds[i + 1, 0])
                bounds[i, 1] = bounds[i + 1, 0] = mid
    return LayeringResult(
        xi=xi,
        peak_heights=prof.centers[idx] if idx.size else np.zeros(0),
        f_max=fmax,
        f_min=fmin,
        layer_bounds=bounds,
        profile=prof,
    )


def assign_layers(system, layering: LayeringResult | None = None, **kwargs) -> np.ndarray:
    """Layer label of every suspension particle (-1 for none).

    Args:
        system: a frame, configuration or arrays.
        layering: a precomputed :class:`LayeringResult` for this system; computed
            if None.
        **kwargs: arguments of :func:`layering_order`, used when layering is None.

    Returns:
        ``(n_suspension,)`` integer labels, layers numbered from the bottom wall.
    """
    conf = as_configuration(system)
    if layering is None:
        layering = layering_order(conf, **kwargs)
    h = conf.heights()
    labels = np.full(h.size, -1, dtype=np.int64)
    for i, (lo, hi) in enumerate(layering.layer_bounds):
        last = i == len(layering.layer_bounds) - 1
        sel = (h >= lo) & ((h <= hi) if last else (h < hi))
        if i == 0 and lo <= 0:
            sel |= h < 0  # overlapping the bottom wall
        if last and hi >= layering.profile.gap:
            sel |= h > layering.profile.gap
        labels[sel & (labels < 0)] = i
    return labels
