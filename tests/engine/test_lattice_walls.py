"""Walls of particles on a lattice in the C++ inertial loop: partners by index arithmetic.

The loop finds each sphere's partners on a rough wall from the lattice's indices (the
rows and columns that the disc of the sphere's reach cuts) instead of from a candidate
list built with the neighbour skin (at the seed's 0.1a wall particles about 80 candidates
per sphere near a wall, 1 or 2 of them within reach). Checked against the candidate
lists, which remain the path for lattices that do not tile the box:

* explicit squeeze, a square lattice with the top wall moving and a triangular one (odd
  rows shifted by half a spacing) with both walls moving: the same trajectory to
  round-off over 2000 steps;
* implicit squeeze with the same calls (the lattice path no longer stops a call for the
  walls' motion, which moves the split points of a run, an O(dt) effect of the implicit
  scheme; with equal calls the trajectories agree to round-off);
* two threads give the one-thread result;
* the loop refuses lattice rows that do not tile the box.
"""

import numpy as np
import pytest

from hoomd_confsusp import _core, set_num_threads
from hoomd_confsusp.models import Inertial, OscillatoryShear, ShearCellSpec, Wall
from hoomd_confsusp.shear import ShearCell

SAME = 1e-11


def make_spec(lattice="square", squeeze="explicit", moving="top", Lx=8.0, Lz=8.0):
    return ShearCellSpec(gap=3.0, phi=0.5, Lx=Lx, Lz=Lz, seed=1,
                         wall=Wall("rough", 0.2, lubrication=True, lattice=lattice),
                         protocol=OscillatoryShear(gamma0=1.0, cycles=1.0, moving=moving),
                         integrator=Inertial(stokes_number=0.01, self_drag=0.0,
                                             squeeze=squeeze))  # fmt: skip


def run(spec, use_lattice, steps=2000, chunk=None):
    emb = ShearCell(spec)
    emb.SQUEEZE_RTOL = 1e-13
    if not use_lattice:
        emb._lattice_rows = lambda: np.zeros((0, 7))
    else:
        assert len(emb._lattice_rows()) == 2  # the cell takes the lattice path
    if chunk is None:
        emb.advance(steps * emb.dt_inertial)
    else:
        for _ in range(steps // chunk):
            emb.advance(1e6, max_steps=chunk)
    return emb


def assert_same(a, b):
    assert a.step == b.step
    assert np.abs(a.positions - b.positions).max() < SAME
    vmax = np.abs(b.velocities).max()
    assert np.abs(a.velocities - b.velocities).max() < SAME * max(1.0, vmax)
    sa, sb = a.sample(), b.sample()
    for key in ("stress_xy_hydro", "stress_xy_contact", "wall_force_top_x", "wall_force_bottom_x"):
        assert sa[key] == pytest.approx(sb[key], abs=SAME * max(1.0, abs(sb[key]))), key


@pytest.mark.parametrize("lattice, moving", [("square", "top"), ("triangular", "both")])
def test_explicit_run_follows_the_candidate_lists(lattice, moving):
    sp = make_spec(lattice, moving=moving)
    if lattice == "triangular":
        assert all(w.row_shift > 0 for w in ShearCell(sp).cell.walls)
    a, b = run(sp, True), run(sp, False)
    assert_same(a, b)
    # the walls did their work: lubricated and touching wall pairs all along
    assert abs(b.sample()["wall_force_top_x"]) > 0.1


def test_implicit_run_with_the_same_calls_follows_the_candidate_lists():
    sp = make_spec(squeeze="implicit")
    a, b = run(sp, True, chunk=50), run(sp, False, chunk=50)
    assert_same(a, b)
    assert a.squeeze_iterations == b.squeeze_iterations


def test_two_threads_give_the_one_thread_result():
    # a cell with enough pairs for the threaded loop (at least 2 x 512 terms)
    sp = make_spec(squeeze="implicit", Lx=24.0, Lz=24.0)
    probe = ShearCell(sp)
    assert len(probe._suspension_pairs(probe.box_at(0.0))[0]) >= 1024
    try:
        set_num_threads(1)
        one = run(sp, True, steps=600)
        set_num_threads(2)
        two = run(sp, True, steps=600)
    finally:
        set_num_threads(1)
    assert np.array_equal(one.positions, two.positions)
    assert np.array_equal(one.velocities, two.velocities)


def test_lattice_rows_must_tile_the_box():
    n = 2
    z3, z1 = np.zeros((n, 3)), np.zeros(n)
    pos = np.array([[1.0, 0.0, 1.0], [3.5, 0.0, 1.0]])
    idx = lambda *v: np.array(v, dtype=np.int32)  # noqa: E731
    bad = np.array([[-2.0, 0.1, 0.2, 0.2, 0.0, 30, 40], [2.0, 0.1, 0.2, 0.2, 0.0, 40, 40]])
    with pytest.raises(ValueError, match="nx sx = Lx"):
        _core.verlet_run(
            pos, z3.copy(), z3.copy(), z3.copy(), z3.copy(), np.ones(n), np.ones(n), np.ones(n),
            z1, z1, np.zeros((0, 3)), np.zeros(0), idx(), idx(), idx(), idx(), idx(),
            1.0, 0.002, 0.1, 0, 0, True, True, True, 0, 1e4,
            0, 8.0, 4.0, 8.0, False, False, 4.0, -2.0, 2.0, True, 1.0, 1.0,
            0.0, 1e-4, 1, 0.5, False, 1e-6, bad, False,
        )  # fmt: skip
