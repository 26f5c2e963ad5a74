"""Validation of the shear-cell engine against exact identities and known limits."""

import dataclasses
import json
import math

import gsd.hoomd
import numpy as np
import pytest

from hoomd_confsusp.box import Box
from hoomd_confsusp.cell import Cell, build_cell
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.models import (
    Inertial,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    Species,
    SteadyShear,
    Wall,
)
from hoomd_confsusp.resistance import pair_resistance
from hoomd_confsusp.shear import ShearCell, _read_log, run_shear

SMALL = dict(gap=1.5, phi=0.4, Lx=6.0, Lz=6.0, samples_per_cycle=24, frames_per_cycle=4)


def small_spec(**kw):
    # the full one-body drag (the engine's default before issue 15): these tests check
    # identities and the stress split, which the drag makes non-trivial
    base = dict(SMALL, protocol=OscillatoryShear(cycles=0.25), wall=Wall(lubrication=True),
                integrator=Overdamped(max_displacement=5e-3, max_strain_step=1e-2,
                                      self_drag=1.0))  # fmt: skip
    base.update(kw)
    return ShearCellSpec(**base)


def test_wall_stress_equals_pair_stress_and_split_adds_up(tmp_path):
    spec = small_spec(protocol=OscillatoryShear(cycles=0.5))
    run_shear(spec, tmp_path, progress=False)
    log = _read_log(tmp_path / "log.gsd")
    total = log["stress_xy_hydro"] + log["stress_xy_contact"]
    np.testing.assert_allclose(log["stress_xy"], total, rtol=1e-12)
    # force balance of every sphere makes the virial (pairs + one-body drags) equal to
    # the wall traction at every sample
    scale = np.max(np.abs(log["stress_xy_wall"]))
    assert scale > 0
    np.testing.assert_allclose(log["stress_xy"] + log["stress_xy_drag"], log["stress_xy_wall"],
                               atol=1e-5 * scale)  # fmt: skip
    # no net force on the suspension: the walls' forces and the one-body drags balance
    net = log["wall_force_top_x"] + log["wall_force_bottom_x"] + log["drag_force_x"]
    np.testing.assert_allclose(net, 0.0, atol=1e-9 * scale)


def test_wall_traction_equals_pair_stress_when_the_drag_is_negligible(tmp_path):
    # docs/design.md 6.3: with walls that lubricate and a vanishing one-body drag, the walls carry
    # the whole particle stress: mean over the run and sample by sample
    spec = small_spec(protocol=OscillatoryShear(cycles=0.5),
                      integrator=Overdamped(max_displacement=5e-3, max_strain_step=1e-2,
                                            self_drag=1e-3))  # fmt: skip
    run_shear(spec, tmp_path, progress=False)
    log = _read_log(tmp_path / "log.gsd")
    scale = np.max(np.abs(log["stress_xy"]))
    assert np.max(np.abs(log["stress_xy_drag"])) < 0.02 * scale
    np.testing.assert_allclose(log["stress_xy"], log["stress_xy_wall"], atol=0.02 * scale)
    assert abs(np.mean(log["stress_xy"] - log["stress_xy_wall"])) < 0.01 * scale


def test_resume_gives_the_same_result(tmp_path):
    spec = small_spec(protocol=OscillatoryShear(cycles=1.0))
    straight = run_shear(spec, tmp_path / "a", progress=False)
    first = run_shear(spec, tmp_path / "b", progress=False, max_wall_time=0.0)
    assert not first["completed"]
    resumed = run_shear(spec, tmp_path / "b", progress=False)
    assert resumed["completed"]
    la, lb = _read_log(tmp_path / "a" / "log.gsd"), _read_log(tmp_path / "b" / "log.gsd")
    assert len(la["time"]) == len(lb["time"])
    for key in ("stress_xy", "stress_xy_wall", "overlap_max"):
        np.testing.assert_allclose(lb[key], la[key], rtol=1e-9, atol=1e-12)
    assert resumed["eta_star"] == pytest.approx(straight["eta_star"], rel=1e-9)
    with gsd.hoomd.open(str(tmp_path / "b" / "trajectory.gsd")) as f:
        assert len(f) == spec.frames_per_cycle + 1
        assert f[0].particles.diameter is not None
        assert "wall_bottom" in f[0].particles.types


def test_folder_of_another_state_point_is_refused(tmp_path):
    run_shear(small_spec(protocol=OscillatoryShear(cycles=0.25)), tmp_path, progress=False)
    with pytest.raises(ValueError, match="different state point"):
        run_shear(small_spec(phi=0.35), tmp_path, progress=False)
    (tmp_path / "spec.json").write_text("{not json")
    with pytest.raises(ValueError, match="unreadable"):
        run_shear(small_spec(), tmp_path, progress=False)


def test_refused_geometry_leaves_the_folder_usable(tmp_path):
    # issue 15, bug 1: a box too small for the pair cut-off is refused before spec.json
    # is written, so the corrected request runs in the same folder
    with pytest.raises(ValueError, match="Lx/Lz"):
        run_shear(small_spec(Lx=0.5, protocol=OscillatoryShear(cycles=0.25)), tmp_path,
                  progress=False)  # fmt: skip
    assert not (tmp_path / "spec.json").exists()
    summary = run_shear(small_spec(protocol=OscillatoryShear(cycles=0.25)), tmp_path,
                        progress=False)  # fmt: skip
    assert summary["completed"]


def test_resumed_run_reports_the_total_wall_time(tmp_path):
    # the checkpoint carries the wall time of the earlier segments; summary.json adds it
    spec = small_spec(protocol=OscillatoryShear(cycles=0.25))
    first = run_shear(spec, tmp_path, progress=False, max_wall_time=0.0)
    assert not first["completed"]
    with np.load(tmp_path / "checkpoint.npz") as st:
        before = float(st["wall_time_s"])
    assert 0.0 < before <= first["wall_time_s"]
    resumed = run_shear(spec, tmp_path, progress=False)
    assert resumed["completed"]
    assert resumed["wall_time_s"] == pytest.approx(before + resumed["wall_time_segment_s"])
    assert resumed["wall_time_s"] > resumed["wall_time_segment_s"]
    # CPU time is carried the same way (what the study's cost table reports)
    with np.load(tmp_path / "checkpoint.npz") as st:
        assert float(st["cpu_time_s"]) == pytest.approx(resumed["cpu_time_s"], rel=0.5)
    assert resumed["cpu_time_s"] > 0.0
    assert resumed["peak_rss_mb"] > 10.0


def two_sphere_cell(theta: float, gap: float):
    """Two equal spheres in a large bulk box, their line of centres at angle theta in x-y."""
    spec = ShearCellSpec(gap=None, phi=0.01, Lx=30.0, Lz=30.0,
                         protocol=SteadyShear(strain_total=0.01, analysed_strain=0.01),
                         integrator=Overdamped(self_drag=1.0),
                         lubrication=LubricationModel(h_min=1e-4, h_max=1.0))  # fmt: skip
    r = 2.0 + gap
    n = np.array([math.cos(theta), math.sin(theta), 0.0])
    pos = np.array([0.5 * r * n, -0.5 * r * n])
    box = Box(30.0, 30.0, 30.0, "lees_edwards")
    cell = Cell(spec, pos, np.ones(2), np.zeros(2, np.int32), ["A"], box, 30.0, [], 0.0,
                box.volume)  # fmt: skip
    return ShearCell(spec, cell), n


@pytest.mark.parametrize("gap", [1e-3, 1e-2, 0.1])
def test_squeeze_of_a_pair_in_shear_matches_the_resistance_function(gap):
    # along the compressional axis the normal balance decouples:
    # zeta (w - w_inf) = -2 eta R_sq w  =>  w_n = w_inf,n / (1 + 2 eta R_sq / zeta)
    sim, n = two_sphere_cell(3 * math.pi / 4, gap)
    vel, _ = sim._solve(0.0)
    w_n = (vel[0] - vel[1]) @ n
    w_inf = (sim.positions[0, 1] - sim.positions[1, 1]) * 1.0 * n[0]
    zeta = 6 * math.pi
    R_sq = pair_resistance(1.0, 1.0, gap).squeeze
    assert w_n == pytest.approx(w_inf / (1 + 2 * R_sq / zeta), rel=1e-8)
    assert w_n < 0  # approaching


def test_impossible_requests_fail_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="gap"):
        ShearCellSpec(gap=0.4)
    with pytest.raises(ValueError, match="phi"):
        ShearCellSpec(phi=0.7)
    with pytest.raises(ValueError, match="phi"):
        build_cell(ShearCellSpec(gap=1.0, phi=0.6))
    with pytest.raises(ValueError, match="radius"):
        ShearCellSpec(species=(Species(radius=-1.0),))
    assert not any(tmp_path.iterdir())


def test_state_point_round_trip():
    spec = small_spec(integrator=Inertial(stokes_number=0.05))
    d = json.loads(json.dumps(spec.to_dict()))
    assert ShearCellSpec.from_dict(d) == spec
    d["schema_version"] = 99
    with pytest.raises(ValueError, match="schema"):
        ShearCellSpec.from_dict(d)


@pytest.mark.validation
def test_inertial_tends_to_overdamped_as_stokes_number_vanishes(tmp_path):
    # same cell and protocol, softer near field so that the explicit step stays affordable
    common = dict(SMALL, gap=1.2, Lx=6.0, Lz=6.0, phi=0.3, samples_per_cycle=60,
                  protocol=SteadyShear(strain_total=0.3, analysed_strain=0.1),
                  wall=Wall(kind="smooth"),
                  lubrication=LubricationModel(h_min=0.05, h_max=0.5),
                  contact=ContactModel(stiffness=300.0))  # fmt: skip
    fine = Overdamped(self_drag=1.0, max_displacement=5e-4, max_strain_step=5e-4)
    ref = ShearCell(ShearCellSpec(**common, integrator=fine))
    times = np.linspace(0.1, 0.3, 5)

    def velocities(sim):
        out = []
        for t in times:
            sim.advance(t)
            if isinstance(sim.spec.integrator, Overdamped):
                sim.velocities, sim.omegas = sim._solve(sim.time)
            out.append(sim.velocities.copy())
        return np.array(out)

    v_ref = velocities(ref)
    errors = []
    for st in (0.1, 0.01):
        sim = ShearCell(ShearCellSpec(**common, integrator=Inertial(stokes_number=st,
                                                                     self_drag=1.0)),
                        cell=ref.cell)  # fmt: skip
        sim.positions = ref.cell.positions.copy()
        errors.append(np.abs(velocities(sim) - v_ref).max() / np.abs(v_ref).max())
    print("inertial vs overdamped, max velocity difference / max velocity:", errors)
    # the inertial lag is O(St): ten times smaller St, several times smaller error
    assert errors[1] < 0.3 * errors[0]
    assert errors[1] < 0.05


@pytest.mark.validation
def test_overdamped_time_step_convergence():
    def final_positions(step):
        integrator = Overdamped(max_displacement=step, max_strain_step=step, self_drag=1.0)
        spec = small_spec(phi=0.35, protocol=SteadyShear(strain_total=0.2, analysed_strain=0.1),
                          integrator=integrator)  # fmt: skip
        sim = ShearCell(spec)
        sim.advance(0.2)
        return sim.positions

    ref = final_positions(5e-4)
    errors = [np.abs(final_positions(s) - ref).max() for s in (4e-3, 2e-3, 1e-3)]
    # the explicit (Euler) update converges as the step shrinks; contacts switching on
    # and off make the order noisy, so ask for monotone decrease and a factor 2 over 4x
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.5 * errors[0]


@pytest.mark.validation
def test_bulk_viscosity_rises_steeply_towards_jamming(tmp_path):
    etas = []
    for phi in (0.40, 0.45, 0.50, 0.55):
        spec = ShearCellSpec(gap=None, phi=phi, Lx=9.0, Lz=9.0, seed=3,
                             protocol=SteadyShear(strain_total=1.0, analysed_strain=0.5),
                             integrator=Overdamped(max_displacement=5e-3, max_strain_step=5e-3,
                                                   self_drag=1.0),
                             samples_per_cycle=20, frames_per_cycle=1)  # fmt: skip
        etas.append(run_shear(spec, tmp_path / f"{phi}", progress=False)["eta"])
    assert all(b > a for a, b in zip(etas, etas[1:], strict=False))
    # steep: the last increment exceeds the first
    assert etas[3] - etas[2] > etas[1] - etas[0]


@pytest.mark.validation
def test_narrow_gap_shows_layers(tmp_path):
    from hoomd_confsusp.analysis.frames import read_frame
    from hoomd_confsusp.analysis.layering import layering_order

    spec = small_spec(gap=2.0, phi=0.45, Lx=16.0, Lz=16.0)
    run_shear(spec, tmp_path, progress=False)
    # ~110 spheres: a 3-sigma peak criterion (the default 5 sigma suits larger frames)
    lay = layering_order(read_frame(str(tmp_path / "trajectory.gsd"), -1), n_sigma=3.0)
    assert len(lay.peak_heights) == 2  # two layers in a gap of two diameters
    assert lay.xi > 0.8


def test_smooth_lubricated_walls_carry_the_pair_stress(tmp_path):
    # smooth walls act through a virtual sphere of radius 1e6 a (the plane limit): with
    # lubrication and a vanishing one-body drag they carry the whole particle stress
    spec = small_spec(wall=Wall(kind="smooth", lubrication=True),
                      protocol=OscillatoryShear(cycles=0.25),
                      integrator=Overdamped(max_displacement=5e-3, max_strain_step=1e-2,
                                            self_drag=1e-3))  # fmt: skip
    run_shear(spec, tmp_path, progress=False)
    log = _read_log(tmp_path / "log.gsd")
    scale = np.max(np.abs(log["stress_xy"]))
    assert scale > 0
    np.testing.assert_allclose(log["stress_xy"] + log["stress_xy_drag"], log["stress_xy_wall"],
                               atol=1e-5 * scale)  # fmt: skip
    np.testing.assert_allclose(log["stress_xy"], log["stress_xy_wall"], atol=0.02 * scale)


def test_damaged_run_folders_give_clear_errors_and_lose_nothing(tmp_path):
    spec = small_spec(protocol=OscillatoryShear(cycles=0.25))
    run_shear(spec, tmp_path, progress=False, max_wall_time=0.0)
    ckpt = tmp_path / "checkpoint.npz"
    good = ckpt.read_bytes()
    ckpt.write_bytes(good[: len(good) // 2])  # truncated
    with pytest.raises(ValueError, match="cannot resume"):
        run_shear(spec, tmp_path, progress=False)
    assert (tmp_path / "trajectory.gsd").stat().st_size > 0  # nothing deleted
    # a checkpoint that claims more frames than the trajectory holds
    with np.load(__import__("io").BytesIO(good)) as st:
        arrays = {k: st[k] for k in st.files}
    arrays["n_frames"] = np.array(99)
    np.savez(ckpt, **arrays)
    with pytest.raises(ValueError, match="inconsistent"):
        run_shear(spec, tmp_path, progress=False)
    for bad in (dict(frames_per_cycle=2.5), dict(seed=-1)):
        with pytest.raises(ValueError, match=next(iter(bad))):
            small_spec(**bad)


def test_lees_edwards_frames_are_tilted_boxes_that_hold_every_sphere():
    spec = ShearCellSpec(gap=None, phi=0.3, Lx=8.0, Lz=8.0, integrator=Overdamped(self_drag=1.0),
                         protocol=SteadyShear(strain_total=0.4, analysed_strain=0.2))  # fmt: skip
    sim = ShearCell(spec)
    sim.advance(0.37)
    frame = sim.frame(sim.sample())
    Lx, Ly, Lz, xy = frame.configuration.box[:4]
    assert xy == pytest.approx(0.37, rel=1e-6)  # the strain of the images
    p = frame.particles.position.astype(float)
    fractional = (p[:, 0] - xy * p[:, 1]) / Lx
    assert np.all(np.abs(fractional) <= 0.5 + 1e-6)
    assert np.all(np.abs(p[:, 1]) <= Ly / 2 + 1e-6) and np.all(np.abs(p[:, 2]) <= Lz / 2 + 1e-6)


@pytest.mark.parametrize(
    "kw",
    [
        dict(gap=None, phi=0.45, Lx=8.0, Lz=8.0, protocol=OscillatoryShear(cycles=1)),
        dict(gap=2.0, phi=0.4, Lx=7.0, Lz=7.0, wall=Wall(lubrication=True),
             protocol=OscillatoryShear(cycles=1, moving="both")),
        dict(gap=2.0, phi=0.4, Lx=7.0, Lz=7.0, protocol=SteadyShear(1.0, 0.5)),
    ],
)  # fmt: skip
def test_native_verlet_loop_equals_the_python_twin(kw):
    # the C++ velocity-Verlet loop and the Python one are the same scheme: equal to
    # round-off over ~5000 steps (bulk Lees-Edwards; rough walls with and without
    # lubrication, one or both walls moving)
    spec = ShearCellSpec(**kw, integrator=Inertial(stokes_number=0.1, self_drag=0.3))
    native = ShearCell(spec)
    python = ShearCell(spec, cell=native.cell)
    python.use_native = False
    rng = np.random.default_rng(1)
    v0 = 0.3 * rng.normal(size=native.velocities.shape)
    for sim in (native, python):
        sim.velocities, sim.omegas = v0.copy(), 0.5 * v0.copy()
        sim.advance(0.05)
    assert native.step == python.step > 1000
    np.testing.assert_allclose(native.positions, python.positions, atol=1e-11)
    scale = np.abs(python.velocities).max()
    np.testing.assert_allclose(native.velocities, python.velocities, atol=1e-11 * scale)
    np.testing.assert_allclose(native.omegas, python.omegas, atol=1e-11 * scale)


def test_unstable_explicit_integration_is_reported_not_silent():
    # beyond the stability limit (measured between 1 and 2 times the estimate) the run must
    # stop with a message rather than write exploded velocities
    integ = Inertial(stokes_number=0.01, self_drag=1.0)
    object.__setattr__(integ, "safety", 4.0)  # bypass the cap on purpose
    spec = ShearCellSpec(gap=None, phi=0.5, Lx=8.0, Lz=8.0, integrator=integ,
                         protocol=SteadyShear(strain_total=0.1, analysed_strain=0.05))  # fmt: skip
    sim = ShearCell(spec)
    with pytest.raises(FloatingPointError, match="safety"):
        sim.advance(0.01)


def test_steps_beyond_the_measured_accuracy_warn_in_the_summary_and_on_stderr(tmp_path, capsys):
    # issue 15, bug 8: --max-displacement 0.5 --max-strain-step 0.5 ran without a word
    tiny = dict(gap=1.5, phi=0.3, Lx=5.0, Lz=5.0, protocol=OscillatoryShear(cycles=0.05),
                samples_per_cycle=40, frames_per_cycle=20)  # fmt: skip
    big = Overdamped(max_displacement=0.5, max_strain_step=0.5)
    summary = run_shear(ShearCellSpec(**tiny, integrator=big), tmp_path / "big", progress=False)
    warnings = summary["warnings"]
    assert len(warnings) == 2
    assert "max_strain_step = 0.5" in warnings[0] and "0.01" in warnings[0]
    assert "max_displacement = 0.5" in warnings[1]
    assert json.loads((tmp_path / "big" / "summary.json").read_text())["warnings"] == warnings
    err = capsys.readouterr().err
    assert all(w in err for w in warnings)
    fine = Overdamped(max_displacement=1e-2, max_strain_step=1e-2)
    summary = run_shear(ShearCellSpec(**tiny, integrator=fine), tmp_path / "fine", progress=False)
    assert summary["warnings"] == []
    assert "max_strain_step" not in capsys.readouterr().err


def test_reused_cholesky_solves_a_drifting_sequence_to_the_tolerance():
    # a sequence of SPD matrices drifting step by step, as the resistance matrix does
    import scipy.sparse

    from hoomd_confsusp.shear import ReusedCholesky

    rng = np.random.default_rng(3)
    n = 120
    base = scipy.sparse.random(n, n, density=0.05, random_state=rng)
    base = base @ base.T + scipy.sparse.eye(n) * 0.05
    solver = ReusedCholesky(max_iterations=20)
    x = None
    for k in range(40):
        drift = scipy.sparse.diags(1.0 + 0.02 * np.sin(0.3 * k + np.arange(n)))
        A = (drift @ base @ drift).tocsr()
        b = rng.standard_normal(n)
        x = solver.solve(A, b, x, rtol=1e-10)
        exact = np.linalg.solve(A.toarray(), b)
        assert np.linalg.norm(A @ x - b) <= 1e-10 * np.linalg.norm(b) * 1.0001
        np.testing.assert_allclose(x, exact, rtol=1e-6, atol=1e-8 * np.abs(exact).max())
    # the factor is reused: far fewer factorisations than solves
    assert solver.factorizations < 10, solver.factorizations
    assert solver.iterations > 0


def test_reused_cholesky_follows_the_direct_trajectory():
    spec = small_spec(protocol=OscillatoryShear(cycles=0.1))
    runs = {}
    for solver in ("cholesky", "reused_cholesky"):
        s = dataclasses.replace(
            spec, integrator=dataclasses.replace(spec.integrator, solver=solver)
        )
        cell = ShearCell(s)
        for k in range(6):
            cell.advance(0.1 * (k + 1) / 6 * spec.protocol.period)
        runs[solver] = (cell.positions.copy(), cell.sample()["stress_xy"], cell._factor)
    (p0, s0, _), (p1, s1, f1) = runs["cholesky"], runs["reused_cholesky"]
    np.testing.assert_allclose(p1, p0, atol=1e-7)
    assert s1 == pytest.approx(s0, rel=1e-6)
    assert f1.iterations > 0  # the reused factor was used, not only fresh ones


@pytest.mark.parametrize("displacement", [0.0, 0.37, -5.3, (0.37, 0.21), (-1.2, 4.9)])
def test_wall_candidates_match_a_brute_force_search(displacement):
    from hoomd_confsusp.cell import WallLattice

    wall = WallLattice(side=-1, y=0.0, radius=0.05, spacing_x=0.1, spacing_z=0.1 * 3**0.5 / 2,
                       nx=60, nz=70, row_shift=0.05, type_name="wall_bottom")  # fmt: skip
    Lx, Lz = wall.nx * wall.spacing_x, wall.nz * wall.spacing_z
    rng = np.random.default_rng(7)
    points = np.column_stack([rng.uniform(-1, Lx + 1, 25), np.zeros(25), rng.uniform(0, Lz, 25)])
    reach = 1.35
    got = {tuple(p) for p in wall.candidates(points, reach, displacement)}
    w = wall.positions(displacement)
    dx = points[:, None, 0] - w[None, :, 0]
    dz = points[:, None, 2] - w[None, :, 2]
    dx -= Lx * np.round(dx / Lx)
    dz -= Lz * np.round(dz / Lz)
    want = {tuple(p) for p in np.argwhere(dx**2 + dz**2 < reach**2)}
    assert got == want


def test_contact_driven_lubrication_stress_of_an_overlapping_pair():
    # two spheres overlapping by 0.01 along (1, 1, 0)/sqrt(2): the contact force F drives
    # them apart along n against the squeeze resistance and the drag,
    #   v_i = -v_j = F / (2 eta R_sq + zeta),  F_lub,i = -2 eta R_sq F / (2 eta R_sq + zeta),
    # so the lubrication stress of that motion is -2 R_sq / (2 R_sq + zeta) times the
    # contact stress, and contacts with their response carry zeta / (2 R_sq + zeta) of it
    sim, n = two_sphere_cell(math.pi / 4, -0.01)
    log = sim.sample()
    zeta = 6 * math.pi  # self_drag = 1
    h_eff = sim.lub.h_min * 0.5  # regularised gap, h_min in reduced radii (a/2)
    R_sq = pair_resistance(1.0, 1.0, h_eff).squeeze
    contact = log["stress_xy_contact"]
    assert contact < 0  # a repulsive pair along the extensional diagonal
    driven = log["stress_xy_hydro_contact_driven"]
    assert driven == pytest.approx(-contact * 2 * R_sq / (2 * R_sq + zeta), rel=1e-8)
    assert log["stress_xy_contact_total"] == pytest.approx(contact * zeta / (2 * R_sq + zeta),
                                                           rel=1e-6)  # fmt: skip
    # the two splits share the total
    assert log["stress_xy_contact_total"] + log["stress_xy_hydro_flow_driven"] == pytest.approx(
        log["stress_xy"], rel=1e-12)  # fmt: skip


def test_contact_driven_split_is_linear_in_the_contact_forces():
    sim, _ = two_sphere_cell(math.pi / 4, -0.01)
    base = sim.sample()
    stiff_spec = dataclasses.replace(sim.spec, contact=dataclasses.replace(
        sim.spec.contact, stiffness=2 * sim.spec.contact.stiffness))  # fmt: skip
    stiff = ShearCell(stiff_spec, sim.cell)
    twice = stiff.sample()
    for key in ("stress_xy_contact", "stress_xy_hydro_contact_driven", "stress_xy_contact_total"):
        assert twice[key] == pytest.approx(2 * base[key], rel=1e-9), key
    # the flow-driven part does not see the contacts
    assert twice["stress_xy_hydro_flow_driven"] == pytest.approx(
        base["stress_xy_hydro_flow_driven"], rel=1e-9)  # fmt: skip
    # without contacts the contact-driven part vanishes
    apart, _ = two_sphere_cell(math.pi / 4, 0.05)
    log = apart.sample()
    assert log["stress_xy_hydro_contact_driven"] == 0.0
    assert log["stress_xy_hydro_flow_driven"] == log["stress_xy_hydro"]


def test_summary_reports_both_stress_splits(tmp_path):
    summary = run_shear(small_spec(protocol=OscillatoryShear(cycles=1.0)), tmp_path,
                        progress=False)  # fmt: skip
    total = summary["eta_star_contact_total"]
    assert summary["eta_star_hydro_flow_driven"] > 0 and total > 0
    # the splits are complex parts: their complex sums agree with the total
    lhs = complex(
        summary["eta_prime_hydro"] + summary["eta_prime_contact"],
        summary["eta_double_prime_hydro"] + summary["eta_double_prime_contact"],
    )
    rhs = complex(summary["eta_prime_hydro_flow_driven"] + summary["eta_prime_contact_total"],
                  summary["eta_double_prime_hydro_flow_driven"]
                  + summary["eta_double_prime_contact_total"])  # fmt: skip
    assert abs(lhs - rhs) < 1e-9 * abs(lhs)


def _rotated_cell_pair(wall_kind):
    """A confined cell sheared along x and the same cell rotated by 90 degrees about y
    (x -> z, z -> -x) and sheared along z."""
    kw = dict(gap=2.0, phi=0.35, Lx=6.0, Lz=6.0, samples_per_cycle=24, frames_per_cycle=4,
              wall=Wall(kind=wall_kind, lubrication=True),
              integrator=Overdamped(max_displacement=5e-3, max_strain_step=1e-2,
                                    self_drag=1.0, solver="cholesky"))  # fmt: skip
    spec_x = ShearCellSpec(protocol=OscillatoryShear(cycles=0.1), **kw)
    spec_z = ShearCellSpec(protocol=OscillatoryShear(cycles=0.1, direction=90.0), **kw)
    cell = build_cell(spec_x)
    rot = np.column_stack([-cell.positions[:, 2], cell.positions[:, 1], cell.positions[:, 0]])
    cell_z = dataclasses.replace(cell, spec=spec_z, positions=rot)
    return ShearCell(spec_x, cell), ShearCell(spec_z, cell_z)


def test_shear_along_z_is_shear_along_x_rotated():
    # smooth walls are isotropic in the plane, so a rotation by 90 degrees about y maps
    # the x-sheared run onto the z-sheared one: positions R x(t), sigma_zy = sigma_xy
    sx, sz = _rotated_cell_pair("smooth")
    for k in range(1, 4):
        t = 0.1 * sx.spec.protocol.period * k / 3
        sx.advance(t)
        sz.advance(t)
    px = sx.positions
    want = np.column_stack([-px[:, 2], px[:, 1], px[:, 0]])
    d = sz.positions - want
    for ax in (0, 2):  # compare modulo the periodic lengths
        d[:, ax] -= 6.0 * np.round(d[:, ax] / 6.0)
    assert np.abs(d).max() < 1e-9
    lx, lz = sx.sample(), sz.sample()
    scale = abs(lx["stress_xy"])
    assert scale > 0
    for part in ("", "_hydro", "_contact", "_wall", "_drag"):
        assert lz["stress_zy" + part] == pytest.approx(lx["stress_xy" + part], abs=1e-9 * scale)
        assert lz["stress_xy" + part] == pytest.approx(-lx["stress_zy" + part], abs=1e-9 * scale)


def test_oblique_shear_summary_projects_on_the_drive(tmp_path):
    spec = small_spec(protocol=OscillatoryShear(cycles=1.0, direction=30.0))
    summary = run_shear(spec, tmp_path, progress=False)
    log = _read_log(tmp_path / "log.gsd")
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    # the wall moves along (cos, 0, sin): its logged traction points that way
    assert np.any(np.abs(log["stress_zy_wall"]) > 0)
    # eta_star is the viscosity along the drive: its complex value is c eta_xy + s eta_zy
    along = complex(summary["eta_prime"], summary["eta_double_prime"])
    xy = complex(summary["eta_prime_xy"], summary["eta_double_prime_xy"])
    zy = complex(summary["eta_prime_zy"], summary["eta_double_prime_zy"])
    assert abs(along - (c * xy + s * zy)) < 1e-9 * abs(along)
    # an isotropic random cell responds mostly along the drive
    assert summary["eta_star_transverse"] < 0.5 * summary["eta_star"]


def test_bulk_refuses_another_shear_direction():
    with pytest.raises(ValueError, match="direction"):
        ShearCellSpec(gap=None, protocol=OscillatoryShear(direction=45.0))
    with pytest.raises(ValueError, match="direction"):
        OscillatoryShear(direction=float("nan"))
    # the default direction stays out of the state point (existing job ids are kept)
    assert "direction" not in ShearCellSpec().to_dict()["protocol"]
    assert ShearCellSpec(protocol=OscillatoryShear(direction=90.0)).to_dict()["protocol"][
        "direction"] == 90.0  # fmt: skip


def _loaded_single_sphere(half_gap_h, pressure=2.0, drag_per_area=0.5):
    """One sphere midway between smooth lubricating walls, the gap under a normal load."""
    from hoomd_confsusp.models import NormalLoad

    H = 2.0 + 2.0 * half_gap_h
    spec = ShearCellSpec(gap=H / 2, phi=0.01, Lx=8.0, Lz=8.0,
                         wall=Wall(kind="smooth", lubrication=True),
                         protocol=OscillatoryShear(cycles=0.05),
                         integrator=Overdamped(self_drag=0.01),
                         normal_load=NormalLoad(pressure=pressure,
                                                drag_per_area=drag_per_area))  # fmt: skip
    box = Box(8.0, H, 8.0, "slab")
    cell = Cell(spec, np.array([[0.3, 0.0, -0.2]]), np.ones(1), np.zeros(1, np.int32), ["A"],
                box, H, [], 0.0, 64.0 * H)  # fmt: skip
    return ShearCell(spec, cell)


def test_loaded_walls_without_partners_close_at_the_drag_rate():
    # the sphere is beyond the lubrication range of both walls: Q = 0, so W = -P_N A / zeta_w
    sim = _loaded_single_sphere(0.5)
    sim._solve(0.0, exact=True)
    assert sim.gap_rate == pytest.approx(-2.0 * 64.0 / (0.5 * 64.0), rel=1e-12)


@pytest.mark.parametrize("h", [0.01, 0.05])
def test_loaded_walls_squeeze_a_centred_sphere(h):
    # each wall squeezes its film at W/2: Q = -R_w W / 2 with R_w the sphere-plane squeeze
    # resistance, so W = -P_N A / (zeta_w + R_w / 2); the sphere stays centred
    sim = _loaded_single_sphere(h)
    vel, _ = sim._solve(0.0, exact=True)
    R_w = pair_resistance(1.0, ShearCell.SMOOTH_WALL_RADIUS, h).squeeze
    A = 64.0
    assert sim.gap_rate == pytest.approx(-2.0 * A / (0.5 * A + R_w / 2), rel=1e-6)
    assert abs(vel[0, 1]) < 1e-9 * abs(sim.gap_rate)
    # the logged push of the suspension balances the load and the walls' drag
    log = sim.sample()
    assert log["normal_stress_walls"] == pytest.approx(2.0 + 0.5 * log["gap_rate"], rel=1e-6)
    assert log["gap_H"] == pytest.approx(2.0 + 2 * h)


def test_loaded_gap_moves_and_resumes(tmp_path):
    from hoomd_confsusp.models import NormalLoad

    spec = small_spec(protocol=OscillatoryShear(cycles=0.5),
                      normal_load=NormalLoad(pressure=0.5, drag_per_area=2.0))  # fmt: skip
    straight = run_shear(spec, tmp_path / "a", progress=False)
    log = _read_log(tmp_path / "a" / "log.gsd")
    assert np.ptp(log["gap_H"]) > 0  # the gap follows the load
    # force balance of the walls at every sample
    np.testing.assert_allclose(log["normal_stress_walls"],
                               log["normal_load"] + 2.0 * log["gap_rate"], rtol=1e-6,
                               atol=1e-9)  # fmt: skip
    first = run_shear(spec, tmp_path / "b", progress=False, max_wall_time=0.0)
    assert not first["completed"]
    resumed = run_shear(spec, tmp_path / "b", progress=False)
    lb = _read_log(tmp_path / "b" / "log.gsd")
    np.testing.assert_allclose(lb["gap_H"], log["gap_H"], rtol=1e-9)
    assert resumed["H"] == pytest.approx(straight["H"], rel=1e-9)
    with gsd.hoomd.open(str(tmp_path / "a" / "trajectory.gsd")) as f:
        # the frames' wall particles sit on the moved walls
        fr = f[-1]
        top = fr.particles.typeid == fr.particles.types.index("wall_top")
        r_w = 0.5 * float(fr.particles.diameter[top][0])
        assert float(fr.particles.position[top][0, 1]) == pytest.approx(
            straight["H"] / 2 + r_w, abs=1e-5)  # fmt: skip


def test_normal_load_bad_input():
    from hoomd_confsusp.models import NormalLoad

    with pytest.raises(ValueError, match="bulk"):
        ShearCellSpec(gap=None, normal_load=NormalLoad())
    with pytest.raises(ValueError, match="overdamped"):
        ShearCellSpec(integrator=Inertial(), normal_load=NormalLoad())
    with pytest.raises(ValueError, match="pressure"):
        NormalLoad(pressure=float("nan"))
    with pytest.raises(ValueError, match="increasing"):
        NormalLoad(pressure=((1.0, 2.0), (0.5, 3.0)))
    with pytest.raises(ValueError, match="drag_per_area"):
        NormalLoad(drag_per_area=0.0)
    assert NormalLoad(pressure=((0.0, 1.0), (2.0, 3.0))).at(1.0) == pytest.approx(2.0)
    assert "normal_load" not in ShearCellSpec().to_dict()


def test_summary_carries_the_effective_strain(tmp_path):
    summary = run_shear(small_spec(protocol=OscillatoryShear(cycles=1.0)), tmp_path,
                        progress=False)  # fmt: skip
    rec = summary["effective_strain"]
    assert rec["available"], rec
    # |eta*| normalised with the strain the suspension feels instead of the imposed one
    assert summary["eta_star_effective"] == pytest.approx(
        summary["eta_star"] * 1.0 / abs(rec["gamma_eff"]), rel=1e-9)  # fmt: skip
