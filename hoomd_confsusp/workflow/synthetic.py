"""A stand-in shear engine that writes made-up but plausible output in a fraction of a second.

:func:`run_shear` has the signature of :func:`hoomd_confsusp.shear.run.run_shear` and
writes a small ``trajectory.gsd`` (HOOMD schema, wall planes logged) and
``summary.json``. Its viscosity is an invented smooth function of the gap with the
seed's three regimes, and its configurations are layered with a spread that grows
with the gap. Every summary it writes carries ``"synthetic": true`` and figures made
from it are stamped SYNTHETIC. Use it to try a workflow out or in tests
(``CONFSUSP_SHEAR_ENGINE=hoomd_confsusp.workflow.synthetic:run_shear``); never for
results.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np


def _eta_bulk(phi: float) -> float:
    return (1.0 - phi / 0.64) ** -2.0


def _confinement_factor(gap: float, r: float) -> float:
    drop = 1.0 - 0.45 * math.exp(-max(gap - 2.0, 0.0) / 8.0) / (1.0 + r)
    wiggle = 0.08 * math.cos(2 * math.pi * gap) * math.exp(-max(gap - 3.0, 0.0) / 2.0)
    rise = 1.5 * math.exp(-(gap - 1.0) / 0.6)
    return drop + wiggle + rise


def run_shear(spec, out_dir, progress: bool = True) -> dict:
    """Write a synthetic run for ``spec`` into ``out_dir`` and return its summary."""
    import gsd.hoomd

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary_path = out / "summary.json"
    if summary_path.is_file():
        with open(summary_path, encoding="utf-8") as fh:
            old = json.load(fh)
        if old.get("completed"):
            return old
    rng = np.random.default_rng(1000 + spec.seed)
    fr = np.array([s.number_fraction for s in spec.species], float)
    fr /= fr.sum()
    r = fr[1:].sum() / fr[0] if len(fr) > 1 else 0.0
    v_mean = sum(f * 4 / 3 * math.pi * s.radius**3 for f, s in zip(fr, spec.species, strict=True))
    Ly = spec.Lx if spec.bulk else 2.0 * spec.gap
    n = max(2, int(round(spec.phi * spec.Lx * Ly * spec.Lz / v_mean)))
    counts = np.maximum(1, np.round(n * fr).astype(int))
    typeid = np.repeat(np.arange(len(counts)), counts)
    n = typeid.size
    radii = np.array([spec.species[t].radius for t in typeid])
    eta_b = _eta_bulk(spec.phi)
    factor = 1.0 if spec.bulk else _confinement_factor(spec.gap, r)
    eta = eta_b * factor * (1 + 0.02 * rng.standard_normal())
    contact_share = 0.4 + (0.0 if spec.bulk else 0.4 * math.exp(-(spec.gap - 1.0) / 1.0))
    frames = (
        int(spec.frames_per_cycle * spec.protocol.cycles)
        if hasattr(spec.protocol, "cycles")
        else 10
    )
    frames = max(frames, 2)
    sigma_layer = 0.15 if spec.bulk else 0.04 + 0.02 * spec.gap + 0.3 * r
    with gsd.hoomd.open(str(out / "trajectory.gsd"), mode="w") as traj:
        for k in range(frames):
            f = gsd.hoomd.Frame()
            f.configuration.step = k
            f.configuration.box = [spec.Lx, Ly, spec.Lz, 0, 0, 0]
            x = rng.uniform(-spec.Lx / 2, spec.Lx / 2, n)
            z = rng.uniform(-spec.Lz / 2, spec.Lz / 2, n)
            if spec.bulk:
                y = rng.uniform(-Ly / 2, Ly / 2, n)
            else:
                n_layers = max(1, int(math.floor((Ly - 2.0) / 1.8)) + 1)
                centres = np.linspace(-Ly / 2 + 1, Ly / 2 - 1, n_layers)
                y = centres[rng.integers(0, n_layers, n)] + sigma_layer * rng.standard_normal(n)
                y = np.clip(y, -Ly / 2 + radii, Ly / 2 - radii)
                f.log["confsusp/wall_bottom_y"] = np.array([-Ly / 2])
                f.log["confsusp/wall_top_y"] = np.array([Ly / 2])
            f.particles.N = n
            f.particles.types = [s.name for s in spec.species]
            f.particles.typeid = typeid.astype(np.uint32)
            f.particles.position = np.column_stack([x, y, z]).astype(np.float32)
            f.particles.diameter = (2 * radii).astype(np.float32)
            traj.append(f)
    per_cycle = (eta * (1 + 0.03 * rng.standard_normal(3))).tolist()
    summary = {
        "synthetic": True,
        "eta_star": eta, "eta_prime": 0.95 * eta, "eta_double_prime": 0.3 * eta,
        "phase": math.atan2(0.3, 0.95), "harmonic_ratio_3": 0.05,
        "eta_star_spread": float(np.std(per_cycle)), "eta_star_per_cycle": per_cycle,
        "eta_star_hydro": (1 - contact_share) * eta, "eta_star_contact": contact_share * eta,
        "eta_prime_hydro": 0.95 * (1 - contact_share) * eta,
        "overlap_mean": 1e-3, "overlap_max": 5e-3, "n_particles": int(n), "phi": spec.phi,
        "completed": True, "wall_time_s": 0.01,
    }  # fmt: skip
    tmp = summary_path.with_suffix(".tmp")
    tmp.write_text(json.dumps(summary, indent=2))
    os.replace(tmp, summary_path)
    return summary
