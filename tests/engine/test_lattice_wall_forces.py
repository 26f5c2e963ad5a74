"""Forces of lattice walls from the compiled loop against the partner lists.

Where the walls are lattices that tile the box, the engine's force evaluation (the
overdamped solve's right-hand side, the samples) finds each sphere's wall particles by
index arithmetic in C++ (``plugin_src/embedded/wall_forces.hpp``) instead of from the
partner lists built in Python. Both must give the same forces, torques, virials, wall
forces and contact counts, pair by pair the same physics: the lists are the reference.
"""

from __future__ import annotations

import numpy as np
import pytest

from hoomd_confsusp.models import (
    Inertial,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    Species,
    Wall,
)
from hoomd_confsusp.shear import ShearCell


def _cell(wall: Wall, moving: str = "top", polydisperse: bool = False, **kw) -> ShearCell:
    species = ((Species("A", 1.0, 1.0), Species("B", 0.7, 1.0)) if polydisperse
               else (Species("A", 1.0, 1.0),))  # fmt: skip
    spec = ShearCellSpec(gap=3.0, phi=0.5, Lx=8.0, Lz=8.0, species=species, wall=wall,
                         protocol=OscillatoryShear(gamma0=0.5, moving=moving),
                         integrator=Overdamped(self_drag=0.3), **kw)  # fmt: skip
    sim = ShearCell(spec)
    sim.advance(0.05)  # leave the packing: spheres in contact with the walls
    return sim


def _both(sim: ShearCell, vel, omg, t, gap_rate=0.0):
    compiled = sim.evaluate(vel, omg, t, gap_rate=gap_rate)
    sim._lattice_walls = lambda: None
    try:
        lists = sim.evaluate(vel, omg, t, gap_rate=gap_rate)
    finally:
        del sim._lattice_walls
    return compiled, lists


@pytest.mark.parametrize(
    ("wall", "moving", "polydisperse"),
    [
        (Wall("rough", 0.1, lubrication=True), "top", False),  # the seed's walls
        (Wall("rough", 0.2, lubrication=False), "both", True),
        (Wall("rough", 0.25, lattice="triangular", lubrication=True), "top", True),
    ],
)
def test_lattice_wall_forces_equal_the_partner_lists(wall, moving, polydisperse):
    sim = _cell(wall, moving, polydisperse)
    assert sim._lattice_walls() is not None
    rng = np.random.default_rng(3)
    vel = rng.normal(size=(sim.n, 3))
    omg = rng.normal(size=(sim.n, 3))
    t = sim.time
    compiled, lists = _both(sim, vel, omg, t, gap_rate=0.3)
    assert lists.n_contacts > 0  # the walls touch spheres: the comparison has content
    for name in ("force_hydro", "force_contact", "torque", "virial_hydro", "virial_contact",
                 "wall_force_bottom", "wall_force_top"):  # fmt: skip
        a, b = getattr(compiled, name), getattr(lists, name)
        scale = max(np.abs(b).max(), 1e-300)
        assert np.abs(a - b).max() <= 1e-11 * scale, name
    for name in ("overlap_sum", "overlap_max", "wall_contact_bottom_y", "wall_contact_top_y"):
        assert getattr(compiled, name) == pytest.approx(getattr(lists, name), rel=1e-11, abs=1e-14)
    assert compiled.n_contacts == lists.n_contacts
    if wall.lubrication:
        assert np.abs(lists.force_hydro).max() > 0  # the walls lubricate


def test_lattice_wall_path_runs_the_engine_as_the_lists_do():
    # an overdamped run over a few steps: the same trajectory (to round-off) with and
    # without the compiled wall loop
    wall = Wall("rough", 0.1, lubrication=True)
    a, b = _cell(wall), _cell(wall)
    b._lattice_walls = lambda: None
    a.advance(a.time + 0.02)
    b.advance(b.time + 0.02)
    assert a.step == b.step
    assert np.abs(a.positions - b.positions).max() < 1e-10


def test_lattice_wall_path_falls_back_where_the_lattice_does_not_apply():
    # smooth walls and a shear direction other than x take the partner lists
    assert _cell(Wall("smooth"))._lattice_walls() is None
    spec = ShearCellSpec(gap=3.0, phi=0.5, Lx=8.0, Lz=8.0, wall=Wall("rough", 0.2),
                         protocol=OscillatoryShear(gamma0=0.5, direction=30.0),
                         integrator=Overdamped(self_drag=0.3))  # fmt: skip
    sim = ShearCell(spec)
    assert sim._lattice_walls() is None
    sim.advance(0.01)  # and the engine runs on the lists


def test_lattice_wall_forces_refuse_bad_lattices():
    from hoomd_confsusp import _core

    sim = _cell(Wall("rough", 0.2))
    rows = sim._lattice_walls()
    box = sim.box_at(sim.time)
    zeros = np.zeros((sim.n, 3))
    args = (*box.core_args(), box.velocity_jump)
    tail = (0.0, np.zeros(3), *sim.wall_lub.core_args(), *sim.con.core_args(), False)
    bad = rows[0].copy()
    bad[2] = 0.0  # spacing_x
    with pytest.raises(ValueError, match="spacings must be positive"):
        _core.lattice_wall_forces(sim.positions, zeros, zeros, sim.radii, *args, bad, *tail)
    for k, value in ((5, np.nan), (6, 1e300), (0, np.inf)):  # counts, a position
        bad = rows[0].copy()
        bad[k] = value
        with pytest.raises(ValueError, match="finite"):
            _core.lattice_wall_forces(sim.positions, zeros, zeros, sim.radii, *args, bad, *tail)
    nan_v = (0.0, np.array([np.nan, 0.0, 0.0]), *tail[2:])
    with pytest.raises(ValueError, match="v_wall finite"):
        _core.lattice_wall_forces(sim.positions, zeros, zeros, sim.radii, *args, rows[0], *nan_v)
    with pytest.raises(ValueError, match="lattice: expected"):
        _core.lattice_wall_forces(sim.positions, zeros, zeros, sim.radii, *args, rows[0][:5],
                                  *tail)  # fmt: skip


def test_lattice_walls_used_by_the_inertial_cell_too():
    # the inertial integrator's C++ loop takes the same rows; the samples' evaluation
    # of an inertial cell uses the compiled wall loop
    spec = ShearCellSpec(gap=3.0, phi=0.5, Lx=8.0, Lz=8.0,
                         wall=Wall("rough", 0.1, lubrication=True),
                         integrator=Inertial(stokes_number=0.01))  # fmt: skip
    sim = ShearCell(spec)
    assert sim._lattice_walls() is not None
