"""Buckled phase: out-of-plane displacement field of a layer and its stripes.

Within a nominal layer (from :mod:`~hoomd_confsusp.analysis.layering`) the
out-of-plane displacement of particle j is ``u_j = y_j - <y>_layer`` (length).
Its structure factor in the x-z plane, on the wavevectors allowed by the
periodic box ``q = 2 pi (m / Lx, n / Lz)``, is

    S_u(q) = |sum_j u_j exp(-i q . r_j)|^2 / n      (length^2),

with r_j = (x_j, z_j) and n the number of particles in the layer. For a
sinusoidal buckle ``u = A sin(q0 . r)`` on a dense layer, ``S_u(q0) = n A^2 / 4``
and the amplitude is recovered as ``A = 2 |sum_j u_j exp(-i q0 . r_j)| / n``.
Thermal, uncorrelated displacements give a flat ``S_u`` equal to ``<u^2>``.

Reported per layer: the stripe wavevector q* (the maximum of S_u over
``0 < |q| <= 2 pi / (lambda_min d_max)``, half plane ``q_x >= 0``), the
wavelength ``2 pi / |q*|``, the amplitude A, the angle between the stripes and
the shear direction (x, or ``shear_direction`` degrees from x towards z; stripes
run perpendicular to q*, so for shear along x q* along z means stripes aligned
with the flow and an angle of 0 degrees), and the contrast
``S_u(q*) / mean S_u``. A layer is *buckled* when ``A >= amplitude_threshold``
(default 0.05 d_max) and the contrast is at least ``contrast_threshold``
(default 20; for uncorrelated noise the largest of ~1000 exponentially
distributed values is about 7 times the mean).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .frames import as_configuration
from .layering import LayeringResult, assign_layers


@dataclass
class StripeResult:
    """Stripe analysis of one layer.

    Attributes:
        layer: layer index.
        n: particles in the layer.
        height: mean height of the layer.
        rms_displacement: ``sqrt(<u^2>)``.
        q: the peak wavevector ``(q_x, q_z)``.
        wavelength: ``2 pi / |q|``.
        amplitude: buckle amplitude A.
        angle_deg: angle between the stripes and the shear direction, 0 (along) to 90
            (across) degrees.
        contrast: ``S_u(q*) / mean S_u``.
        buckled: whether the thresholds are met.
        qx: the q_x grid (for maps), or None.
        qz: the q_z grid, or None.
        s_u: ``S_u`` on the grid ``(len(qx), len(qz))``, or None.
    """

    layer: int
    n: int
    height: float
    rms_displacement: float
    q: tuple[float, float]
    wavelength: float
    amplitude: float
    angle_deg: float
    contrast: float
    buckled: bool
    qx: np.ndarray | None = None
    qz: np.ndarray | None = None
    s_u: np.ndarray | None = None

    def to_dict(self) -> dict:
        """JSON-ready dictionary (without the grids)."""
        return {
            "layer": self.layer,
            "n": self.n,
            "height": self.height,
            "rms_displacement": self.rms_displacement,
            "q": list(self.q),
            "wavelength": self.wavelength,
            "amplitude": self.amplitude,
            "angle_deg": self.angle_deg,
            "contrast": self.contrast,
            "buckled": self.buckled,
        }


def displacement_structure_factor(points: np.ndarray, u: np.ndarray, box, q_max: float):
    """Structure factor of a displacement field on the periodic-box wavevectors.

    Args:
        points: ``(n, 3)`` positions (x and z used).
        u: ``(n,)`` displacements.
        box: ``(Lx, Ly, Lz)``.
        q_max: largest |q| considered.

    Returns:
        ``(qx, qz, S, F)``: grids ``qx`` (m = 0..M) and ``qz`` (n = -K..K), and
        ``S_u``, ``F = sum_j u_j exp(-i q.r_j)`` of shape ``(M + 1, 2K + 1)``.
        ``S`` is NaN at ``q = 0``, outside ``|q| <= q_max`` and on the redundant
        half of the ``m = 0`` column.
    """
    lx, lz = float(box[0]), float(box[2])
    m_max = max(1, int(np.floor(q_max * lx / (2 * np.pi))))
    k_max = max(1, int(np.floor(q_max * lz / (2 * np.pi))))
    qx = 2 * np.pi * np.arange(0, m_max + 1) / lx
    qz = 2 * np.pi * np.arange(-k_max, k_max + 1) / lz
    ex = np.exp(-1j * np.outer(points[:, 0], qx))  # (n, M+1)
    ez = np.exp(-1j * np.outer(points[:, 2], qz))  # (n, 2K+1)
    f = ex.T @ (u[:, None] * ez)
    s = np.abs(f) ** 2 / max(len(u), 1)
    qq = np.hypot(qx[:, None], qz[None, :])
    bad = (qq > q_max * (1 + 1e-12)) | (qq == 0)
    bad[0, : k_max + 1] = True  # m = 0, n <= 0 duplicates n > 0 (S(q) = S(-q))
    s[bad] = np.nan
    return qx, qz, s, f


def layer_stripes(
    system,
    labels: np.ndarray | None = None,
    layering: LayeringResult | None = None,
    lambda_min: float = 1.5,
    amplitude_threshold: float = 0.05,
    contrast_threshold: float = 20.0,
    keep_maps: bool = False,
    shear_direction: float = 0.0,
    **kwargs,
) -> list[StripeResult]:
    """Stripe wavelength, amplitude and angle of every layer.

    Args:
        system: a frame, configuration or arrays.
        labels: layer labels of the suspension particles; computed if None.
        layering: precomputed layering (used when labels is None).
        lambda_min: shortest stripe wavelength considered, in d_max.
        amplitude_threshold: buckle amplitude threshold, in d_max.
        contrast_threshold: peak-to-mean ratio of S_u required for "buckled".
        keep_maps: keep the S_u grids in the results (for figures).
        shear_direction: direction of the wall motion [degrees from x towards z] to
            which ``angle_deg`` refers (a run's ``protocol.direction``).
        **kwargs: arguments of :func:`~hoomd_confsusp.analysis.layering.layering_order`.

    Returns:
        One :class:`StripeResult` per layer (layers with fewer than 4 particles
        are skipped with a warning).
    """
    conf = as_configuration(system)
    if labels is None:
        labels = assign_layers(conf, layering=layering, **kwargs)
    labels = np.asarray(labels)
    if labels.shape != (conf.n_suspension,):
        raise ValueError("labels must have one entry per suspension particle")
    dmax = conf.reference_diameter
    q_max = 2 * np.pi / (lambda_min * dmax)
    pos = conf.suspension_positions()
    h = conf.heights()
    out = []
    n_layers = int(labels.max()) + 1 if labels.size else 0
    for layer in range(n_layers):
        sel = labels == layer
        n = int(sel.sum())
        if n < 4:
            warnings.warn(f"layer {layer} holds {n} particles; no stripe analysis", stacklevel=2)
            continue
        u = h[sel] - h[sel].mean()
        qx, qz, s, f = displacement_structure_factor(pos[sel], u, conf.box, q_max)
        if np.all(np.isnan(s)):
            raise ValueError(
                "no wavevector fits between the box size and lambda_min; lower lambda_min or use "
                "a larger box"
            )
        i, k = np.unravel_index(np.nanargmax(s), s.shape)
        q = (float(qx[i]), float(qz[k]))
        amp = 2.0 * abs(f[i, k]) / n
        mean_s = float(np.nanmean(s))
        contrast = float(s[i, k] / mean_s) if mean_s > 0 else 0.0
        # the stripes run along t = (q_z, -q_x) / |q|; d = (cos, sin) is the shear
        theta = np.radians(shear_direction)
        along = abs(q[1] * np.cos(theta) - q[0] * np.sin(theta)) / np.hypot(*q)
        angle = float(np.degrees(np.arccos(min(1.0, along))))
        out.append(
            StripeResult(
                layer=layer,
                n=n,
                height=float(h[sel].mean()),
                rms_displacement=float(np.sqrt(np.mean(u**2))),
                q=q,
                wavelength=float(2 * np.pi / np.hypot(*q)),
                amplitude=float(amp),
                angle_deg=angle,
                contrast=contrast,
                buckled=bool(amp >= amplitude_threshold * dmax and contrast >= contrast_threshold),
                qx=qx if keep_maps else None,
                qz=qz if keep_maps else None,
                s_u=s if keep_maps else None,
            )
        )
    return out
