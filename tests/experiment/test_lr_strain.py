"""The effective strain of lubrication-repulsion runs, through the signac operations.

The outside reference is the engine's own velocity field: the overdamped integrator
writes the solved sphere velocities into every frame, and the slope of v_x against the
height, fitted as ``omega Re[...]`` over the frames, is an effective strain computed
without any displacement between frames. The imposed strain comes from the wall
particles' motion and must be the protocol's gamma0 = 1.
"""

import json

import gsd.hoomd
import numpy as np
import pytest

from hoomd_confsusp.analysis import strain
from hoomd_confsusp.cli import main
from hoomd_confsusp.models import OscillatoryShear, Overdamped, ShearCellSpec, Wall
from hoomd_confsusp.shear import run_shear
from hoomd_confsusp.workflow import aggregate as A
from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import operations as ops


def lr_spec(**kw):
    base = dict(gap=2.5, phi=0.45, Lx=8.0, Lz=8.0, samples_per_cycle=20, frames_per_cycle=10,
                wall=Wall("rough", lubrication=True), protocol=OscillatoryShear(cycles=1.0),
                integrator=Overdamped(max_displacement=5e-3, max_strain_step=1e-2))  # fmt: skip
    base.update(kw)
    return ShearCellSpec(**base)


def strain_from_velocities(path, frames):
    """gamma phasor from the logged velocities: slope of v_x(y) = omega Im[g e^{i w t}]'."""
    with gsd.hoomd.open(str(path)) as traj:
        idx = range(len(traj))[frames]
        t, slope = [], []
        for i in idx:
            f = traj[i]
            sus = np.array([not f.particles.types[k].startswith("wall")
                            for k in f.particles.typeid])  # fmt: skip
            y = f.particles.position[sus, 1]
            t.append(f.log["confsusp/time"][0])
            slope.append(np.polyfit(y, f.particles.velocity[sus, 0], 1)[0])
    t, slope = np.array(t), np.array(slope)
    # d/dt (a sin wt + b cos wt) = w (a cos wt - b sin wt), omega = 1 (gamma0 = 1)
    (a, b), *_ = np.linalg.lstsq(np.column_stack([np.cos(t), -np.sin(t)]), slope, rcond=None)
    return complex(a, b)


@pytest.fixture(scope="module")
def job(tmp_path_factory, monkeypatch_module):
    import signac

    monkeypatch_module.delenv(ops.ENGINE_ENV, raising=False)
    project = signac.init_project(str(tmp_path_factory.mktemp("lr")))
    job = project.open_job(lr_spec().to_dict()).init()
    ops.build_unguarded(job)
    ops.shear_unguarded(job, progress=False)
    ops.rheology_unguarded(job)
    return job


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def test_rheology_carries_the_effective_strain_and_slip(job):
    rheo = json.loads(open(J.fn(job, J.RHEOLOGY_FILE)).read())
    es = rheo["effective_strain"]
    assert es["available"], es.get("reason")
    assert es["frames"] == "last:11"  # the analysed cycle
    assert es["wall_source"] == "wall particles"
    assert es["gamma_imposed"] == pytest.approx(1.0, abs=2e-3)
    assert es["gamma_imposed_phase"] == pytest.approx(0.0, abs=2e-3)
    for side in ("bottom", "top"):
        assert 0.0 < es[f"slip_{side}_fraction"] < 1.0
        assert es[f"slip_{side}_length"] > 0
    # the engine's own velocity field gives the same effective strain
    g_vel = strain_from_velocities(J.fn(job, J.TRAJECTORY_FILE), slice(-11, None))
    assert es["gamma_eff"] == pytest.approx(abs(g_vel), abs=0.05)
    assert es["gamma_eff_phase"] == pytest.approx(np.angle(g_vel), abs=0.2)
    # the viscosity normalised with the strain the suspension feels (gamma0 = 1)
    assert rheo["eta_star_effective"] == pytest.approx(rheo["eta_star"] / es["gamma_eff"])
    assert job.document["rheology"]["effective_strain"]["gamma_eff"] == es["gamma_eff"]
    rec = A.job_record(job)
    assert rec["gamma_eff"] == es["gamma_eff"]
    row = A.summarize([rec])[0]
    assert row["slip_top_fraction"] == es["slip_top_fraction"]
    print(f"LR rough walls, H/2a = 2.5: gamma_eff = {es['gamma_eff']:.3f} (velocities "
          f"{abs(g_vel):.3f}), slip {es['slip_bottom_fraction']:.3f} / "
          f"{es['slip_top_fraction']:.3f}, eta* = {rheo['eta_star']:.3f}, "
          f"eta*_eff = {rheo['eta_star_effective']:.3f}")  # fmt: skip


def test_slip_and_strain_add_up_to_the_walls_displacement(job):
    res = strain.effective_strain(J.fn(job, J.TRAJECTORY_FILE), frames="last:11")
    H = res.gap
    assert abs(res.gamma_eff * H + res.slip_bottom + res.slip_top - res.gamma_imposed * H) < 1e-9
    # the bottom wall is fixed, the top one moves by gamma0 H sin(t)
    assert abs(res.wall_bottom) < 1e-6
    assert res.wall_top == pytest.approx(H, rel=1e-3)


def test_strain_cli_updates_the_run_summary(job, capsys):
    path = J.fn(job, J.TRAJECTORY_FILE)
    before = json.loads(open(J.fn(job, J.SUMMARY_FILE)).read())
    assert main(["strain", path, "--update-summary"]) == 0
    after = json.loads(open(J.fn(job, J.SUMMARY_FILE)).read())
    keys = ("effective_strain", "eta_star_effective")
    assert {k: v for k, v in after.items() if k not in keys} == {
        k: v for k, v in before.items() if k not in keys}  # fmt: skip
    # the engine's own record (summary.json since the shear run) is the CLI's
    assert after["effective_strain"]["gamma_eff"] == pytest.approx(
        before["effective_strain"]["gamma_eff"])  # fmt: skip
    rheo = json.loads(open(J.fn(job, J.RHEOLOGY_FILE)).read())
    assert after["effective_strain"]["gamma_eff"] == pytest.approx(
        rheo["effective_strain"]["gamma_eff"]
    )
    assert "updated" in capsys.readouterr().out


@pytest.mark.validation
def test_walls_that_do_not_lubricate_let_the_suspension_slide_as_a_plug(tmp_path):
    # workflow/presets.py (SEED_WALL): with repulsion only, the frictionless contacts with
    # the tiny wall particles carry almost no tangential force and the suspension slides
    # as a plug: no strain across the gap, half the wall displacement slips at each wall
    run_shear(lr_spec(wall=Wall("rough", lubrication=False)), tmp_path / "plug",
              progress=False)  # fmt: skip
    plug = strain.effective_strain(tmp_path / "plug" / "trajectory.gsd", frames="last:11")
    assert plug.amplitude < 0.05
    s = plug.summary()
    assert s["slip_bottom_fraction"] + s["slip_top_fraction"] == pytest.approx(1.0, abs=0.05)
    # smooth walls that lubricate (a sphere-plane pair) transmit most of the strain
    run_shear(lr_spec(wall=Wall("smooth", lubrication=True)), tmp_path / "smooth",
              progress=False)  # fmt: skip
    smooth = strain.effective_strain(tmp_path / "smooth" / "trajectory.gsd", frames="last:11")
    assert smooth.wall_source.startswith("logged wall displacement")
    assert smooth.gamma_imposed == pytest.approx(1.0, abs=2e-3)
    assert smooth.amplitude > 0.7


def test_jobs_without_dynamics_record_why_and_aggregate(tmp_path):
    import signac

    project = signac.init_project(str(tmp_path))
    recs = []
    for gap in (3.0, None):
        job = project.open_job(lr_spec(gap=gap).to_dict()).init()
        ops.shear_unguarded(
            job, progress=False, engine="hoomd_confsusp.workflow.synthetic:run_shear"
        )
        rheo = ops.rheology_unguarded(job)
        assert rheo["effective_strain"]["available"] is False
        assert rheo["eta_star_effective"] is None
        recs.append(A.job_record(job))
    assert recs[0]["synthetic"] is True and "gamma_eff" not in recs[0]
    assert json.loads(open(J.fn(job, J.RHEOLOGY_FILE)).read())["effective_strain"] == {
        "available": False,
        "reason": "bulk box: no walls",
    }
    rows = A.summarize(recs)
    assert all(r["gamma_eff"] is None for r in rows)
    A.write_table(rows, str(tmp_path / "results.csv"))
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    assert header[-8:] == ["gamma_eff", "gamma_eff_err", "slip_bottom_fraction",
                           "slip_top_fraction", "eta_star_effective", "eta_star_effective_err",
                           "eta_eff_rel", "eta_eff_rel_err"]  # fmt: skip
