"""The documented unit of each parameter (docs/physics.md) is the one the code uses.

Each test reads the unit from the table in docs/physics.md and checks it against a
physical measurement made with the code: a contact force in a two-sphere overlap, the
separation of that overlap against the Stokes drag, the lubrication range of an unequal
pair, the decay of a massive sphere's velocity, the geometry of a built cell.
"""

import math
import pathlib
import re

import numpy as np
import pytest

from hoomd_confsusp.box import Box
from hoomd_confsusp.cell import Cell, build_cell
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.forces import compute_forces
from hoomd_confsusp.lubrication import LubricationModel, pair_lubrication
from hoomd_confsusp.models import Inertial, Overdamped, ShearCellSpec, SteadyShear, Wall
from hoomd_confsusp.shear import ShearCell

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "physics.md"


def documented_units() -> dict[str, str]:
    """{parameter: unit} from the rows "| `Class.field` | `unit` | ... |" of the docs."""
    rows = re.findall(r"^\| `([A-Za-z]+\.[a-z_A-Z0-9]+)` \| `([^`]+)` \|", DOC.read_text(), re.M)
    return dict(rows)


UNITS = documented_units()


def test_the_table_documents_every_model_parameter():
    import dataclasses

    from hoomd_confsusp import models

    classes = [models.Species, models.Wall, models.OscillatoryShear, models.SteadyShear,
               models.Overdamped, models.Inertial, models.NormalLoad, LubricationModel,
               ContactModel]  # fmt: skip
    dimensionless = {"name", "number_fraction", "polydispersity", "kind", "lattice",
                     "lubrication", "gap_scale", "enabled", "law", "cycles", "analysed_cycles",
                     "moving", "analysed_strain", "tolerance", "solver", "safety", "form",
                     "squeeze", "overlapping"}  # fmt: skip
    names = [f"{cls.__name__}.{f.name}" for cls in classes for f in dataclasses.fields(cls)
             if f.name not in dimensionless]  # fmt: skip
    missing = [name for name in names if name not in UNITS]
    assert not missing, f"docs/physics.md has no unit for {missing}"


def isolated_pair(r, a_i=1.0, a_j=1.0, axis=2):
    """Two spheres at centre distance r along ``axis`` in a large periodic box."""
    n = np.eye(3)[axis]
    pos = np.array([0.5 * r * n, -0.5 * r * n])
    return pos, np.array([a_i, a_j]), Box(40.0, 40.0, 40.0, "lees_edwards")


@pytest.mark.parametrize("law", ["hookean", "hertzian"])
def test_contact_stiffness_is_force_per_length_in_eta_a2_gammadot(law):
    assert UNITS["ContactModel.stiffness"] == "eta_f a gammadot_0"
    k, delta = 1.0e4, 0.01
    a_i, a_j = 1.0, 0.5
    pos, rad, box = isolated_pair(a_i + a_j - delta, a_i, a_j)
    res = compute_forces(pos, rad, box, lubrication=LubricationModel(enabled=False),
                         contact=ContactModel(law, k))  # fmt: skip
    a_ij = a_i * a_j / (a_i + a_j)
    expected = k * delta if law == "hookean" else k * delta * math.sqrt(delta / a_ij)
    # on sphere 0 along +z (away from sphere 1), in the force unit eta_f a^2 gammadot_0
    np.testing.assert_allclose(res.force_contact[0], [0.0, 0.0, expected], rtol=1e-12)


@pytest.mark.parametrize("viscosity, self_drag", [(1.0, 1.0), (2.5, 0.3)])
def test_an_overlap_separates_against_the_stokes_drag_6_pi_eta_a(viscosity, self_drag):
    # overdamped, no lubrication: each sphere moves at F / (self_drag 6 pi eta_f a);
    # the pair lies along the vorticity, so the imposed flow does not separate it
    assert UNITS["LubricationModel.viscosity"] == "eta_f"
    assert UNITS["Overdamped.self_drag"] == "6 pi eta_f a_i"
    k, delta = 1.0e3, 0.02
    spec = ShearCellSpec(gap=None, phi=0.01, Lx=40.0, Lz=40.0,
                         protocol=SteadyShear(strain_total=0.01, analysed_strain=0.01),
                         lubrication=LubricationModel(viscosity=viscosity, enabled=False),
                         contact=ContactModel("hookean", k),
                         integrator=Overdamped(self_drag=self_drag))  # fmt: skip
    pos, rad, box = isolated_pair(2.0 - delta)
    cell = Cell(spec, pos, rad, np.zeros(2, np.int32), ["A"], box, 40.0, [], 0.0, box.volume)
    vel, _ = ShearCell(spec, cell)._solve(0.0)
    separation_rate = vel[0, 2] - vel[1, 2]
    assert separation_rate == pytest.approx(2 * k * delta / (self_drag * 6 * math.pi * viscosity),
                                            rel=1e-8)  # fmt: skip


@pytest.mark.parametrize("gap_scale", ["reduced_radius", "mean_radius"])
def test_lubrication_thresholds_are_in_units_of_the_gap_scale(gap_scale):
    assert UNITS["LubricationModel.h_min"] == UNITS["LubricationModel.h_max"] == "gap_scale"
    a_i, a_j = 1.0, 0.5  # a_ij = 1/3, mean radius 3/4, a = 1: three different lengths
    scale = a_i * a_j / (a_i + a_j) if gap_scale == "reduced_radius" else 0.5 * (a_i + a_j)
    model = LubricationModel(h_min=0.002, h_max=0.1, gap_scale=gap_scale)
    v_i = np.array([0.0, 0.0, -1.0])  # approaching along the line of centres (z)

    def squeeze_force(h):
        pos, _, _ = isolated_pair(a_i + a_j + h, a_i, a_j)
        res = pair_lubrication(pos[0] - pos[1], a_i, a_j, v_i, np.zeros(3), np.zeros(3),
                               np.zeros(3), model)  # fmt: skip
        return res.active, res.force_i[2]

    assert squeeze_force(0.99 * model.h_max * scale)[0]
    assert not squeeze_force(1.01 * model.h_max * scale)[0]
    # below h_min the force is that of h_min; above it the force falls off
    at_h_min = squeeze_force(model.h_min * scale)[1]
    assert squeeze_force(0.5 * model.h_min * scale)[1] == pytest.approx(at_h_min, rel=1e-12)
    assert squeeze_force(1.5 * model.h_min * scale)[1] < 0.8 * at_h_min


def test_stokes_number_sets_the_mass_and_the_velocity_decays_at_6_pi_eta_a_over_m():
    # an isolated sphere at y = 0 (no imposed flow there) moving along z: Verlet with the
    # Stokes drag decays as exp(-zeta t / m), m = St (4/3) pi a^3, zeta = self_drag 6 pi
    assert UNITS["Inertial.stokes_number"] == "rho gammadot_0 a^2 / eta_f"
    assert UNITS["Inertial.self_drag"] == "6 pi eta_f a_i"
    st, drag = 0.05, 0.5
    spec = ShearCellSpec(gap=None, phi=0.01, Lx=40.0, Lz=40.0,
                         protocol=SteadyShear(strain_total=0.01, analysed_strain=0.01),
                         integrator=Inertial(stokes_number=st, self_drag=drag))  # fmt: skip
    box = Box(40.0, 40.0, 40.0, "lees_edwards")
    cell = Cell(spec, np.zeros((1, 3)), np.ones(1), np.zeros(1, np.int32), ["A"], box, 40.0,
                [], 0.0, box.volume)  # fmt: skip
    sim = ShearCell(spec, cell)
    sim.use_native = False
    sim.velocities[0] = [0.0, 0.0, 1.0]
    mass = st * 4.0 / 3.0 * math.pi
    t_end = 0.5 * mass / (drag * 6 * math.pi)
    sim.advance(t_end)
    assert sim.velocities[0, 2] == pytest.approx(math.exp(-0.5), rel=1e-3)


def test_gap_and_wall_particles_are_in_units_of_the_largest_diameter():
    assert UNITS["ShearCellSpec.gap"] == UNITS["Wall.particle_diameter"] == "2a"
    assert UNITS["ShearCellSpec.Lx"] == UNITS["Species.radius"] == "a"
    spec = ShearCellSpec(gap=2.5, phi=0.3, Lx=8.0, Lz=8.0, wall=Wall(particle_diameter=0.2))
    cell = build_cell(spec)
    assert cell.H == pytest.approx(2 * 2.5)  # H = 2a gap
    bottom, top = cell.walls
    assert bottom.radius == pytest.approx(0.2)  # diameter 0.2 * 2a
    # the fluid is bounded by the planes tangent to the wall particles, H apart
    assert (top.y - top.radius) - (bottom.y + bottom.radius) == pytest.approx(cell.H)
