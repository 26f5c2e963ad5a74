"""The one-body drag stress is invariant under a rigid translation (issue 21, item 1)."""

import dataclasses

import numpy as np
import pytest

from hoomd_confsusp.cell import Cell, build_cell
from hoomd_confsusp.models import Inertial, Overdamped, ShearCellSpec, Wall
from hoomd_confsusp.shear import ShearCell, drag_stress_xy

SHIFTS = (0.0, 1.3, 2.9, -0.7)


def bulk_sample(spec, cell, c, t=0.3, perturbation=None):
    """Sample of the bulk cell with every sphere moved rigidly by c along y at time t."""
    sim = ShearCell(spec, dataclasses.replace(cell, positions=cell.positions.copy()))
    sim.time = t
    if perturbation is not None:  # inertial: the velocities move with the translation
        u_inf, _ = sim.imposed_flow(sim.positions, t)
        sim.velocities = u_inf + perturbation
    sim.positions[:, 1] += c
    sim.velocities[:, 0] += sim.strain_rate(t) * c
    sim._wrap()  # back into the primary box, with the Lees-Edwards image shift
    out = sim.sample()
    # the virial about the fixed plane y = 0 (the old definition), to show the shift matters
    ev = sim.evaluate(sim.velocities, sim.omegas, t)
    out["virial_about_origin"] = -np.sum(sim.positions[:, 1] * ev.force_drag[:, 0]) / (
        sim.cell.stress_volume
    )
    return out


def test_bulk_drag_stress_is_invariant_under_a_rigid_translation():
    spec = ShearCellSpec(gap=None, phi=0.45, Lx=8.0, Lz=8.0, integrator=Overdamped(self_drag=1.0))
    cell = build_cell(spec)
    samples = [bulk_sample(spec, cell, c) for c in SHIFTS]
    scale = abs(samples[0]["stress_xy"])
    assert scale > 1.0
    # the shifts carry spheres across the Lees-Edwards boundary: the one-body virial about
    # a fixed origin changes by a sizeable fraction of the pair stress
    old = [s["virial_about_origin"] for s in samples]
    assert np.ptp(old) > 0.05 * scale
    for s in samples:
        assert s["stress_xy"] == pytest.approx(samples[0]["stress_xy"], rel=1e-10)
        assert s["stress_xy_drag"] == pytest.approx(samples[0]["stress_xy_drag"], abs=1e-10 * scale)
        # overdamped: the drags balance the pair forces, sum D = 0, so the drag stress too
        assert abs(s["stress_xy_drag"]) < 1e-9 * scale


def test_bulk_drag_stress_is_the_virial_averaged_over_the_boundary_plane():
    # inertial sample with velocities off the imposed flow: sum D != 0
    spec = ShearCellSpec(gap=None, phi=0.45, Lx=8.0, Lz=8.0,
                         integrator=Inertial(stokes_number=0.1, self_drag=0.5))  # fmt: skip
    cell = build_cell(spec)
    rng = np.random.default_rng(3)
    dv = 0.2 * rng.normal(size=cell.positions.shape) + [0.05, 0.0, 0.0]
    samples = [bulk_sample(spec, cell, c, perturbation=dv) for c in SHIFTS]
    drag = samples[0]["stress_xy_drag"]
    assert abs(drag) > 1e-3
    for s in samples[1:]:
        assert s["stress_xy_drag"] == pytest.approx(drag, rel=1e-10)
        assert s["stress_xy"] == pytest.approx(samples[0]["stress_xy"], rel=1e-10)
    # brute force: the one-body virial about a boundary plane Y0, averaged over Y0
    sim = ShearCell(spec, cell)
    sim.time = 0.3
    u_inf, _ = sim.imposed_flow(sim.positions, 0.3)
    sim.velocities = u_inf + dv
    d_x = sim.evaluate(sim.velocities, sim.omegas, 0.3).force_drag[:, 0]
    Ly, V = cell.box.Ly, cell.stress_volume
    planes = (np.arange(20000) + 0.5) / 20000 * Ly
    virials = [-np.sum(np.mod(cell.positions[:, 1] - y0, Ly) * d_x) / V for y0 in planes]
    assert np.ptp(virials) > abs(drag)  # each plane alone gives something else
    assert np.mean(virials) == pytest.approx(drag, rel=1e-3)
    assert drag_stress_xy(cell.positions[:, 1], d_x, V, None, Ly) == pytest.approx(drag)


@dataclasses.dataclass
class ShiftedCell(Cell):
    """A cell moved rigidly along y by ``shift`` (walls, spheres and planes)."""

    shift: float = 0.0

    @property
    def y_surfaces(self):
        return (self.shift - self.H / 2, self.shift + self.H / 2)


def shifted(cell: Cell, c: float) -> ShiftedCell:
    pos = cell.positions.copy()
    pos[:, 1] += c
    walls = [dataclasses.replace(w, y=w.y + c) for w in cell.walls]
    fields = {f.name: getattr(cell, f.name) for f in dataclasses.fields(Cell)}
    return ShiftedCell(**(fields | dict(positions=pos, walls=walls)), shift=c)


@pytest.mark.parametrize("kind", ["rough", "smooth"])
def test_confined_drag_stress_is_invariant_under_a_rigid_translation(kind):
    spec = ShearCellSpec(gap=2.0, phi=0.35, Lx=7.0, Lz=7.0,
                         wall=Wall(kind=kind, lubrication=True),
                         integrator=Overdamped(self_drag=1.0))  # fmt: skip
    cell = build_cell(spec)
    samples = []
    for c in SHIFTS:
        sim = ShearCell(spec, shifted(cell, c))
        sim.time = 0.3
        samples.append(sim.sample())
    ref = samples[0]
    scale = abs(ref["stress_xy"])
    # the walls and the drags exchange a net force, so a virial about a fixed origin
    # would change with the shift by c sum_i D_i,x / V
    area = spec.Lx * spec.Lz
    origin_error = max(map(abs, SHIFTS)) * abs(ref["drag_force_x"]) * area / cell.stress_volume
    assert origin_error > 0.02 * scale
    for s in samples:
        for key in ("stress_xy", "stress_xy_drag", "stress_xy_wall"):
            assert s[key] == pytest.approx(ref[key], rel=1e-8, abs=1e-10 * scale), key
        # force balance of every sphere: wall traction = pair stress + drag stress
        assert s["stress_xy"] + s["stress_xy_drag"] == pytest.approx(
            s["stress_xy_wall"], abs=1e-6 * scale
        )
