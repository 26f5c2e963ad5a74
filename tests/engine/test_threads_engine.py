"""The shear engine gives the same trajectory and stresses on 1, 2 and 3 threads.

Overdamped steps (the conjugate-gradient path: threaded matrix and preconditioner
products, force loops and matrix assembly) and inertial steps (the C++ velocity Verlet),
on a confined cell between rough walls and on a bulk Lees-Edwards box.
"""

import dataclasses

import numpy as np
import pytest

import hoomd_confsusp
from hoomd_confsusp.cell import build_cell
from hoomd_confsusp.models import (
    Inertial,
    Overdamped,
    ShearCellSpec,
    Species,
    SteadyShear,
    Wall,
)
from hoomd_confsusp.packing import box_for_volume_fraction
from hoomd_confsusp.shear import ShearCell

COUNTS = (1, 2, 3)


def spec_of(case: str, integrator) -> ShearCellSpec:
    protocol = SteadyShear(strain_total=10.0, analysed_strain=1.0)
    if case == "confined":  # ~ 600 spheres, H/2a = 3, rough walls that lubricate
        box = box_for_volume_fraction(np.ones(600), 0.5, gap=6.0)
        return ShearCellSpec(gap=3.0, phi=0.5, Lx=box.Lx, Lz=box.Lz, protocol=protocol,
                             wall=Wall("rough", 0.1, lubrication=True),
                             integrator=integrator)  # fmt: skip
    radii = np.where(np.arange(600) % 2, 1.0, 1 / 1.4)  # bulk, bidisperse, ~ 600 spheres
    box = box_for_volume_fraction(radii, 0.5)
    return ShearCellSpec(gap=None, phi=0.5, Lx=box.Lx, Lz=box.Lz, protocol=protocol,
                         species=(Species("A", 1.0, 1.0), Species("B", 1 / 1.4, 1.0)),
                         integrator=integrator)  # fmt: skip


INTEGRATORS = {
    # full one-body drag: conjugate gradients with the block-Jacobi preconditioner
    "overdamped_cg": Overdamped(2e-3, 2e-3, self_drag=1.0, solver="cg"),
    # the default drag: CHOLMOD's factor of an earlier step preconditions CG
    "overdamped_reused": Overdamped(max_displacement=2e-3, max_strain_step=2e-3),
    "inertial": Inertial(stokes_number=0.01),
}


@pytest.mark.parametrize("integrator", sorted(INTEGRATORS))
@pytest.mark.parametrize("case", ["confined", "bulk"])
def test_trajectory_does_not_depend_on_threads(case, integrator):
    spec = spec_of(case, INTEGRATORS[integrator])
    cell = build_cell(spec)
    runs = []
    for t in COUNTS:
        hoomd_confsusp.set_num_threads(t)
        sim = ShearCell(spec, cell=dataclasses.replace(cell))
        sim.advance(10.0, max_steps=50)
        runs.append((sim.step, sim.time, sim.positions, sim.velocities, sim.omegas, sim.sample()))
    assert runs[0][0] == 50 and len(runs[0][2]) > 400
    for step, time, pos, vel, omg, log in runs[1:]:
        assert (step, time) == runs[0][:2]
        np.testing.assert_array_equal(pos, runs[0][2])
        np.testing.assert_array_equal(vel, runs[0][3])
        np.testing.assert_array_equal(omg, runs[0][4])
        assert log == runs[0][5]  # every logged stress, force and overlap, to the bit
