"""The shear engine gives the same trajectory and stresses on 1, 2 and 3 threads.

Overdamped steps (the conjugate-gradient path: threaded matrix and preconditioner
products, force loops and matrix assembly) and inertial steps (the C++ velocity Verlet),
on a confined cell between rough walls and on a bulk Lees-Edwards box; then the
thread options of run_shear, ``confsusp shear --threads`` and the workflow.
"""

import dataclasses
import json

import numpy as np
import pytest

import hoomd_confsusp
from hoomd_confsusp.cell import build_cell
from hoomd_confsusp.cli import main
from hoomd_confsusp.models import (
    Inertial,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    Species,
    SteadyShear,
    Wall,
)
from hoomd_confsusp.packing import box_for_volume_fraction
from hoomd_confsusp.shear import ShearCell, run_shear
from hoomd_confsusp.workflow import operations as ops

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
    # the squeeze backward-Euler: the pairs' squeeze terms gathered in pair order
    "inertial_implicit": Inertial(stokes_number=0.01, squeeze="implicit"),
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


def test_run_shear_and_the_command_line_take_a_thread_count(tmp_path, capsys):
    od = Overdamped(max_displacement=5e-3, max_strain_step=1e-2)
    spec = ShearCellSpec(gap=1.5, phi=0.4, Lx=6.0, Lz=6.0, samples_per_cycle=8,
                         frames_per_cycle=2, protocol=OscillatoryShear(cycles=0.25),
                         integrator=od)  # fmt: skip
    hoomd_confsusp.set_num_threads(1)
    two = run_shear(spec, tmp_path / "two", progress=False, threads=2)
    assert two["threads"] == 2 and hoomd_confsusp.get_num_threads() == 1  # restored
    one = run_shear(spec, tmp_path / "one", progress=False)
    assert one["threads"] == 1 and one["completed"] and two["completed"]
    for key in ("steps", "time", "overlap_mean", "overlap_max"):
        assert one[key] == two[key]
    with pytest.raises(ValueError, match="threads"):
        run_shear(spec, tmp_path / "zero", progress=False, threads=0)
    args = ["shear", "--gap", "1.5", "--phi", "0.4", "--Lx", "6", "--Lz", "6", "--cycles",
            "0.25", "--frames-per-cycle", "2", "--samples-per-cycle", "8", "--no-progress",
            "--max-displacement", "5e-3", "--max-strain-step", "1e-2"]  # fmt: skip
    assert main([*args, "--threads", "2", "--out", str(tmp_path / "cli")]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["threads"] == 2
    assert main([*args, "--threads", "0", "--out", str(tmp_path / "cli0")]) != 0
    assert "threads" in capsys.readouterr().err


def test_workflow_operations_run_one_thread_per_job(monkeypatch):
    monkeypatch.delenv(ops.ROW_THREADS_ENV, raising=False)
    hoomd_confsusp.set_num_threads(3)
    seen = []

    @ops.guarded("probe")
    def probe(job):
        seen.append(hoomd_confsusp.get_num_threads())

    probe(None)  # one thread inside a study's job, whatever the process's setting
    probe(None, threads=2)  # a directive that asks for more
    monkeypatch.setenv(ops.ROW_THREADS_ENV, "4")  # row's threads_per_process
    probe(None)
    assert seen == [1, 2, 4]
    assert hoomd_confsusp.get_num_threads() == 3  # restored after each operation
    assert ops.job_threads() == 4 and ops.job_threads(5) == 5
    monkeypatch.setenv(ops.ROW_THREADS_ENV, "none")
    with pytest.raises(ValueError, match=ops.ROW_THREADS_ENV):
        ops.job_threads()
