"""The inertial integrator with the squeeze lubrication taken implicitly (issue 13, item 1).

``Inertial(squeeze="implicit")``: each half kick of velocity Verlet is followed by the
backward-Euler squeeze (M + dt/2 D) v' = M v (``plugin_src/core/implicit_squeeze.hpp``).
Checked against the exact backward-Euler update of an isolated pair written out by hand,
the conservation of momentum, and the explicit integrator at its own (about 20 times
shorter) step, in bulk and between particle walls.
"""

import dataclasses

import numpy as np
import pytest

from hoomd_confsusp import _core
from hoomd_confsusp.models import Inertial, ShearCellSpec, SteadyShear, Wall
from hoomd_confsusp.resistance import pair_resistance
from hoomd_confsusp.shear import ShearCell
from hoomd_confsusp.shear.integrate import Integration
from hoomd_confsusp.workflow.presets import SEED_WALL


def inertial(squeeze, **kw):
    return Inertial(stokes_number=0.01, self_drag=0.0, squeeze=squeeze, **kw)


def two_sphere_step(h0, approach, dt, mass, rtol=1e-14):
    """One implicit step of two unit spheres on the x axis approaching at `approach`."""
    x = 1.0 + 0.5 * h0
    pos = np.array([[x, 0.0, 0.0], [-x, 0.0, 0.0]])
    vel = np.array([[-0.5 * approach, 0.0, 0.0], [0.5 * approach, 0.0, 0.0]])
    omg, force, torque = np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3))
    ones = np.ones(2)
    none3, none1 = np.zeros((0, 3)), np.zeros(0)
    idx = lambda *v: np.array(v, dtype=np.int32)  # noqa: E731
    out = _core.verlet_run(
        pos, vel, omg, force, torque, ones, ones / mass, ones / (0.4 * mass), 0 * ones, 0 * ones,
        none3, none1, idx(), idx(0), idx(1), idx(), idx(),
        1.0, 0.002, 0.1, 0, 0, True, True, False, 0, 1e4,
        1, 40.0, 40.0, 40.0, True, False, 1.0, 0.0, 1.0, True, 0.0, 1.0,
        0.0, dt, 1, 0.5, True, rtol, np.zeros((0, 7)), False,
    )  # fmt: skip
    return out, pos, vel


def dense_backward_euler(ti, tj, normal, c, u, inv_mass, tau, vel):
    """(M + tau D) v' = M v + tau sum_k c_k u_k b_k solved densely, b_k = n_k (e_i - e_j)."""
    n = len(inv_mass)
    A = np.kron(np.diag(1.0 / inv_mass), np.eye(3))
    rhs = (vel / inv_mass[:, None]).reshape(-1)
    for i, j, nk, ck, uk in zip(ti, tj, normal, c, u, strict=True):
        b = np.zeros(3 * n)
        b[3 * i : 3 * i + 3] = nk
        if j >= 0:
            b[3 * j : 3 * j + 3] = -nk
        A += tau * ck * np.outer(b, b)
        rhs += tau * ck * uk * b
    return np.linalg.solve(A, rhs).reshape(n, 3)


@pytest.mark.parametrize("stiffness", [0.05, 3.0, 300.0])  # tau c / m
def test_kick_solves_the_backward_euler_system_of_a_random_network(stiffness):
    """The compiled kick (CG, block Jacobi, folded wall terms, four-way dot products) against a
    dense solve of the same linear system: sphere pairs and prescribed partners (j < 0) with
    frame velocities, unequal masses, a sphere in several terms."""
    rng = np.random.default_rng(7)
    n, k = 40, 120
    ti = rng.integers(0, n, k).astype(np.int32)
    tj = rng.integers(-1, n, k).astype(np.int32)
    tj[tj == ti] = -1
    normal = rng.normal(size=(k, 3))
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    c = stiffness * rng.uniform(0.1, 1.0, k)
    u = rng.normal(size=k)
    inv_mass = 1.0 / rng.uniform(0.5, 2.0, n)
    vel = rng.normal(size=(n, 3))
    expected = dense_backward_euler(ti, tj, normal, c, u, inv_mass, 1.0, vel)
    its, residual, converged = _core.implicit_squeeze_solve(ti, tj, normal, c, u, inv_mass,
                                                            1.0, vel, 1e-12)  # fmt: skip
    assert converged and residual < 1e-12 and its > 1
    assert np.abs(vel - expected).max() < 1e-9 * np.abs(expected).max()


@pytest.mark.parametrize("stiffness", [0.3, 30.0])  # tau c / m: explicit-like and stiff
def test_isolated_pair_follows_backward_euler_written_out_by_hand(stiffness):
    h0, w0, mass = 0.02, 0.5, 0.05
    c0 = pair_resistance(1.0, 1.0, h0).squeeze  # eta = 1
    dt = 2.0 * stiffness * mass / c0  # tau = dt/2, so tau c0 / m = stiffness
    (steps, iterations, _), pos, vel = two_sphere_step(h0, w0, dt, mass)
    # by hand: each kick w -> w / (1 + tau c (1/m_i + 1/m_j)), the drift with the new w
    w1 = -w0 / (1.0 + 0.5 * dt * c0 * 2.0 / mass)
    h1 = h0 + w1 * dt
    c1 = pair_resistance(1.0, 1.0, h1).squeeze
    w2 = w1 / (1.0 + 0.5 * dt * c1 * 2.0 / mass)
    assert steps == 1 and iterations >= 1
    np.testing.assert_allclose(pos[0, 0] - pos[1, 0] - 2.0, h1, rtol=1e-12)
    np.testing.assert_allclose(vel[0, 0] - vel[1, 0], w2, rtol=1e-10)
    np.testing.assert_allclose(vel[0, 0] + vel[1, 0], 0.0, atol=1e-14)  # momentum
    np.testing.assert_array_equal(vel[:, 1:], 0.0)
    # the stiff pair is nearly stopped in one kick, yet never reversed (no overshoot)
    assert -w0 < w1 < 0.0 and w1 < w2 < 0.0


def bulk_spec(squeeze, L=6.0, strain=0.1, **kw):
    return ShearCellSpec(
        gap=None,
        phi=0.5,
        Lx=L,
        Lz=L,
        integrator=inertial(squeeze, **kw),
        protocol=SteadyShear(strain_total=strain, analysed_strain=strain / 2),
    )


def mean_stress(sim, t_end, samples=40):
    rows = []
    for k in range(1, samples + 1):
        sim.advance(t_end * k / samples)
        s = sim.sample()
        rows.append((s["stress_xy_hydro"], s["stress_xy_contact"], s["stress_xy_wall"]))
    return np.array(rows)[samples // 2 :].mean(axis=0)


def test_implicit_step_is_twenty_times_longer_and_gives_the_explicit_stress():
    # bulk phi = 0.5, St = 0.01, no drag (the seed's model), steady shear to strain 0.1:
    # the implicit step is set by the sliding lubrication instead of the squeeze
    explicit = ShearCell(bulk_spec("explicit"))
    implicit = ShearCell(bulk_spec("implicit"), cell=explicit.cell)
    assert implicit.dt_inertial > 15 * explicit.dt_inertial
    ref, got = mean_stress(explicit, 0.1), mean_stress(implicit, 0.1)
    np.testing.assert_allclose(got[:2], ref[:2], rtol=0.02)  # hydrodynamic, contact
    assert implicit.squeeze_max_iterations > 0 and explicit.squeeze_iterations == 0


def test_implicit_step_between_particle_walls_gives_the_explicit_stress():
    # the seed's walls (fixed 0.1-diameter particles): their pairs enter the implicit
    # solve as partners of prescribed velocity
    spec = ShearCellSpec(gap=2.5, phi=0.5, Lx=5.0, Lz=5.0, wall=SEED_WALL,
                         integrator=inertial("explicit"),
                         protocol=SteadyShear(strain_total=0.03, analysed_strain=0.01))  # fmt: skip
    explicit = ShearCell(spec)
    implicit = ShearCell(dataclasses.replace(spec, integrator=inertial("implicit")),
                         cell=explicit.cell)  # fmt: skip
    assert implicit.dt_inertial > 15 * explicit.dt_inertial
    ref, got = mean_stress(explicit, 0.03, 20), mean_stress(implicit, 0.03, 20)
    np.testing.assert_allclose(got, ref, rtol=0.02)  # hydrodynamic, contact, wall traction


def test_implicit_kicks_conserve_momentum_and_stay_stable(monkeypatch):
    # random velocities on a sheared dense bulk packing, integrated at the implicit step:
    # the pairwise squeeze impulses conserve the y and z momentum (x changes only where a
    # sphere crosses the Lees-Edwards boundary), and the motion decays instead of growing
    monkeypatch.setattr(Integration, "SQUEEZE_RTOL", 1e-13)
    sim = ShearCell(bulk_spec("implicit", strain=0.02))
    rng = np.random.default_rng(3)
    v = rng.normal(size=sim.velocities.shape)
    v -= v.mean(axis=0)
    sim.velocities = sim.velocities + v

    def peculiar_energy():
        u = sim.velocities - sim.imposed_flow(sim.positions, sim.time)[0]
        return 0.5 * float((sim.mass[:, None] * u**2).sum())

    scale, energies = np.abs(sim.velocities).max(), [peculiar_energy()]
    for t in np.linspace(0.004, 0.02, 5):
        sim.advance(t)
        energies.append(peculiar_energy())
    assert sim.step > 100
    p = (sim.mass[:, None] * sim.velocities).sum(axis=0) / sim.mass.sum()
    np.testing.assert_allclose(p[1:], 0.0, atol=1e-10 * scale)
    # the random motion is damped within the first 40 steps and stays at the level the
    # shear sustains (spheres with no partner in range keep theirs: no drag)
    assert np.all(np.isfinite(sim.velocities)) and max(energies[1:]) < 0.5 * energies[0]


def test_explicit_run_at_the_implicit_step_blows_up():
    # the reason for the implicit kick: velocity Verlet at that step is unstable
    implicit = ShearCell(bulk_spec("implicit"))
    integ = inertial("explicit")
    object.__setattr__(integ, "safety", 0.5 * implicit.dt_inertial / ShearCell(
        bulk_spec("explicit"), cell=implicit.cell).dt_inertial)  # fmt: skip
    explicit = ShearCell(dataclasses.replace(bulk_spec("explicit"), integrator=integ),
                         cell=implicit.cell)  # fmt: skip
    assert explicit.dt_inertial == pytest.approx(implicit.dt_inertial)
    with pytest.raises(FloatingPointError, match="unstable"):
        explicit.advance(0.05)


def test_implicit_squeeze_is_refused_where_the_compiled_loop_does_not_run():
    smooth = Wall("smooth", lubrication=True)
    protocol = SteadyShear(strain_total=0.01, analysed_strain=0.005)
    spec = ShearCellSpec(gap=2.0, phi=0.4, Lx=6.0, Lz=6.0, wall=smooth,
                         integrator=inertial("implicit"), protocol=protocol)  # fmt: skip
    with pytest.raises(ValueError, match="squeeze='implicit' needs"):
        ShearCell(spec)  # before any work


def test_state_point_and_command_line():
    # the default is not written, so existing state points keep their ids
    spec = bulk_spec("implicit")
    assert spec.to_dict()["integrator"]["squeeze"] == "implicit"
    assert "squeeze" not in bulk_spec("explicit").to_dict()["integrator"]
    assert ShearCellSpec.from_dict(spec.to_dict()) == spec
    with pytest.raises(ValueError, match="integrator.squeeze"):
        Inertial(squeeze="exact")
    from hoomd_confsusp.cli import build_parser
    from hoomd_confsusp.cli.shear import spec_from_args

    args = build_parser().parse_args(["shear", "--integrator", "inertial", "--squeeze", "implicit"])
    assert spec_from_args(args).integrator.squeeze == "implicit"
    with pytest.raises(ValueError, match="--squeeze: only for --integrator inertial"):
        spec_from_args(build_parser().parse_args(["shear", "--squeeze", "implicit"]))


@pytest.mark.parametrize("lubrication", ["explicit", "implicit"])  # the squeeze, or all of it
def test_interrupted_implicit_run_resumes_to_the_same_result(tmp_path, lubrication):
    # each C++ call starts from the state alone (forces and implicit terms re-evaluated, a
    # zero first guess), so a run resumed from its checkpoint repeats the uninterrupted one
    from hoomd_confsusp.models import OscillatoryShear
    from hoomd_confsusp.shear import _read_log, run_shear

    spec = dataclasses.replace(
        bulk_spec("implicit", L=5.0, lubrication=lubrication),
        protocol=OscillatoryShear(cycles=1.0),
        samples_per_cycle=24, frames_per_cycle=2,
    )  # fmt: skip
    straight = run_shear(spec, tmp_path / "a", progress=False)
    first = run_shear(spec, tmp_path / "b", progress=False, max_wall_time=0.0)
    assert not first["completed"]
    resumed = run_shear(spec, tmp_path / "b", progress=False)
    assert resumed["completed"] and resumed["steps"] == straight["steps"]
    la, lb = _read_log(tmp_path / "a" / "log.gsd"), _read_log(tmp_path / "b" / "log.gsd")
    for key in ("stress_xy_hydro", "stress_xy_contact"):
        np.testing.assert_allclose(lb[key], la[key], rtol=1e-9, atol=1e-12)
    assert resumed["eta_star"] == pytest.approx(straight["eta_star"], rel=1e-9)
    assert straight["time_step"] > 15 * ShearCell(bulk_spec("explicit", L=5.0)).dt_inertial


def test_default_implicit_step_keeps_a_margin_below_its_stability_limit():
    # the sliding lubrication of all a sphere's neighbours adds up (NEIGHBOUR_FACTOR):
    # at twice the default step (safety 1, past the cap on purpose) a dense bidisperse
    # cell still gives the default step's stress; the limit was measured at 3.2-4 times
    from hoomd_confsusp.workflow.presets import seed_bidisperse

    def stress(safety):
        integ = inertial("implicit")
        object.__setattr__(integ, "safety", safety)
        protocol = SteadyShear(strain_total=0.2, analysed_strain=0.1)
        spec = ShearCellSpec(gap=None, phi=0.52, Lx=7.0, Lz=7.0, species=seed_bidisperse(3),
                             integrator=integ, protocol=protocol)  # fmt: skip
        return mean_stress(ShearCell(spec), 0.2, 16)[:2]

    np.testing.assert_allclose(stress(1.0), stress(0.5), rtol=0.01)


def test_command_line_refuses_squeeze_without_inertia_cleanly(tmp_path, capsys):
    from hoomd_confsusp.cli import main

    rc = main(["shear", "--squeeze", "implicit", "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert rc == 2 and "--squeeze: only for --integrator inertial" in err
    assert "Traceback" not in err and not (tmp_path / "run").exists()
