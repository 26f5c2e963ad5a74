"""OVITO reads the engine's GSD trajectories: radii, types, the box and the logged values.

Skipped, with the reason shown, where OVITO's Python module (``pip install ovito``, about
120 MB with PySide6) is not installed.
"""

import gsd.hoomd
import numpy as np
import pytest

from hoomd_confsusp.models import (
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    Wall,
    seed_bidisperse,
)
from hoomd_confsusp.shear import run_shear

ovito_io = pytest.importorskip("ovito.io", reason="OVITO is not installed (pip install ovito)")


def test_ovito_imports_a_shear_trajectory(tmp_path):
    # a tiny bidisperse cell between rough walls, three frames (well under a second)
    spec = ShearCellSpec(
        gap=2.0,
        phi=0.4,
        Lx=6.0,
        Lz=6.0,
        species=seed_bidisperse(1),
        wall=Wall(particle_diameter=0.5),
        protocol=OscillatoryShear(gamma0=1.0, cycles=0.05),
        integrator=Overdamped(max_displacement=1e-2, max_strain_step=1e-2),
        frames_per_cycle=40,
        samples_per_cycle=40,
    )
    run_shear(spec, tmp_path, progress=False)
    path = tmp_path / "trajectory.gsd"
    with gsd.hoomd.open(path) as traj:
        n_frames = len(traj)
        frame = traj[-1]

    pipeline = ovito_io.import_file(str(path))
    assert pipeline.source.num_frames == n_frames
    data = pipeline.compute(n_frames - 1)
    particles = data.particles
    assert particles.count == frame.particles.N
    # radii from the GSD diameters, types by name, the box
    np.testing.assert_allclose(particles["Radius"], 0.5 * frame.particles.diameter, rtol=1e-6)
    names = [t.name for t in particles.particle_types.types]
    assert names == list(frame.particles.types) == ["A", "B", "wall_bottom", "wall_top"]
    np.testing.assert_array_equal(particles["Particle Type"], frame.particles.typeid)
    np.testing.assert_allclose(np.diag(data.cell[:, :3]), frame.configuration.box[:3], rtol=1e-6)
    np.testing.assert_allclose(particles["Position"], frame.particles.position, atol=1e-5)
    # the logged scalars become global attributes
    for name in ("stress_xy", "stress_xy_hydro", "wall_bottom_y", "wall_top_y"):
        assert data.attributes[f"confsusp/{name}"] == pytest.approx(
            float(frame.log[f"confsusp/{name}"][0])
        )
