"""The backward-Euler kick of the whole pair lubrication (issue 13, item 1: the next step limit).

``_core.implicit_lubrication_solve`` (``plugin_src/core/implicit_lubrication.hpp``) solves
(M + tau R) U' = M U + tau b for the spheres' velocities and angular velocities, with every
lubrication mode (squeeze, shear, rolling, their couplings). Checked against a dense solve
assembled from the core's 12 x 12 pair blocks (``_core.pair_lubrication``, a different
path from the force the solver's products use), against the conservation of momentum, the
dissipation of kinetic energy, and the stiff limit, in which a pair ends in rigid motion
(the model is objective: rigid motion carries no lubrication).
"""

import numpy as np
import pytest

from hoomd_confsusp import _core

H_MIN, H_MAX = 0.001, 0.1  # [reduced radius], the seed's


def network(rng, n, k, wall_fraction=0.3):
    """Random lubricated terms: pairs of spheres and spheres with small wall particles."""
    radius = rng.uniform(0.7, 1.0, n)
    ti = rng.integers(0, n, k).astype(np.int32)
    tj = rng.integers(0, n, k).astype(np.int32)
    tj[(tj == ti) | (rng.uniform(size=k) < wall_fraction)] = -1
    terms = []
    for i, j in zip(ti, tj, strict=True):
        a_i, a_j = radius[i], (radius[j] if j >= 0 else 0.1)
        scale = a_i * a_j / (a_i + a_j)
        h = scale * np.exp(rng.uniform(np.log(2 * H_MIN), np.log(0.9 * H_MAX)))
        n_ij = rng.normal(size=3)
        n_ij /= np.linalg.norm(n_ij)
        r = a_i + a_j + h
        frame = rng.normal(size=3)
        terms.append((i, j, a_i, a_j, r * n_ij, frame))
    return radius, terms


def term_arrays(terms, viscosity):
    normal, levers, res, frame = [], [], [], []
    for _i, _j, a_i, a_j, r_ij, u in terms:
        r = np.linalg.norm(r_ij)
        h_eff = max(r - a_i - a_j, H_MIN * a_i * a_j / (a_i + a_j))
        normal.append(r_ij / r)
        levers.append((a_i * r / (a_i + a_j), a_j * r / (a_i + a_j)))
        res.append(viscosity * np.array(_core.pair_resistance(a_i, a_j, h_eff)))
        frame.append(u)
    ti = np.array([t[0] for t in terms], dtype=np.int32)
    tj = np.array([t[1] for t in terms], dtype=np.int32)
    return ti, tj, np.array(normal), np.array(levers), np.array(res), np.array(frame)


def dense_system(terms, viscosity, mass, inertia, tau, vel, omg):
    """(M + tau R, M U + tau b) with R and b from the core's pair blocks."""
    M = np.diag(np.column_stack([mass, mass, mass, inertia, inertia, inertia]).reshape(-1))
    A = M.copy()
    rhs = M @ np.column_stack([vel, omg]).reshape(-1)
    z3 = np.zeros(3)
    for i, j, a_i, a_j, r_ij, u in terms:
        active, _, _, blocks = _core.pair_lubrication(r_ij, a_i, a_j, z3, z3, z3, z3, viscosity,
                                                      H_MIN, H_MAX, 0, 0, True)  # fmt: skip
        assert active
        ii, ij, ji, jj = blocks
        si = slice(6 * i, 6 * i + 6)
        A[si, si] += tau * ii
        # the partner's frame (j's image or a wall particle moving at u, not rotating)
        frame = np.concatenate([u, z3])
        rhs[si] -= tau * ij @ frame
        if j >= 0:
            sj = slice(6 * j, 6 * j + 6)
            A[si, sj] += tau * ij
            A[sj, si] += tau * ji
            A[sj, sj] += tau * jj
            rhs[sj] -= tau * jj @ frame
    return A, rhs


def kick(terms, viscosity, mass, inertia, tau, vel, omg, rtol=1e-12):
    vel, omg = vel.copy(), omg.copy()
    its, residual, converged = _core.implicit_lubrication_solve(
        *term_arrays(terms, viscosity), 1.0 / mass, 1.0 / inertia, tau, vel, omg, rtol
    )
    return vel, omg, its, residual, converged


def random_problem(seed=11, n=30, k=90):
    """A random network of n spheres with unequal masses and random velocities."""
    rng = np.random.default_rng(seed)
    radius, terms = network(rng, n, k)
    mass = 0.01 * 4.0 / 3.0 * np.pi * radius**3 * rng.uniform(0.5, 2.0, n)
    inertia = 0.4 * mass * radius**2
    return terms, mass, inertia, rng.normal(size=(n, 3)), rng.normal(size=(n, 3))


@pytest.mark.parametrize("tau", [1e-4, 1e-2, 1.0])  # tau R / m from about 0.05 to 500
@pytest.mark.parametrize("squeeze_network", [True, False])  # the two preconditioners
def test_kick_solves_the_dense_backward_euler_system(tau, squeeze_network):
    terms, mass, inertia, vel, omg = random_problem()
    A, rhs = dense_system(terms, 1.0, mass, inertia, tau, vel, omg)
    v, w = vel.copy(), omg.copy()
    its, residual, converged = _core.implicit_lubrication_solve(
        *term_arrays(terms, 1.0), 1.0 / mass, 1.0 / inertia, tau, v, w, 1e-12, 1000, None,
        squeeze_network)  # fmt: skip
    assert converged and residual < 1e-12 and its > 1
    # the momentum balance to the asked residual (relative to that of U), and the velocities
    # to what the condition number of A (up to 4e6 here) leaves of it
    U0, U = (np.column_stack(p).reshape(-1) for p in ((vel, omg), (v, w)))
    assert np.linalg.norm(rhs - A @ U) <= 2e-12 * np.linalg.norm(rhs - A @ U0)
    expected = np.linalg.solve(A, rhs)
    np.testing.assert_allclose(U, expected, rtol=0, atol=1e-6 * np.abs(expected).max())


def test_sphere_pairs_conserve_momentum_and_dissipate_energy():
    rng = np.random.default_rng(3)
    n = 25
    radius, terms = network(rng, n, 70, wall_fraction=0.0)
    # sphere pairs only, without frames: nothing drives them
    terms = [t[:5] + (np.zeros(3),) for t in terms if t[1] >= 0]
    mass = 0.01 * 4.0 / 3.0 * np.pi * radius**3
    inertia = 0.4 * mass * radius**2
    vel, omg = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    v, w, _, _, converged = kick(terms, 1.0, mass, inertia, 0.05, vel, omg)
    assert converged
    p0 = (mass[:, None] * vel).sum(0)
    # to the solver's residual (1e-12 of the lubrication impulses, ~1e2 times M U here)
    np.testing.assert_allclose((mass[:, None] * v).sum(0), p0, rtol=0,
                               atol=1e-8 * np.abs(mass[:, None] * vel).sum())  # fmt: skip
    energy = lambda v_, w_: 0.5 * (mass @ (v_**2).sum(1) + inertia @ (w_**2).sum(1))  # noqa: E731
    assert energy(v, w) < energy(vel, omg)


def test_a_stiff_pair_ends_in_rigid_motion():
    """tau R >> M: the pair's relative motion is damped out in one kick; what is left is a
    rigid motion of the pair (plus a relative spin about the line of centres, which the
    model does not resist), on which the objective model exerts no force."""
    rng = np.random.default_rng(5)
    a = np.array([1.0, 0.8])
    r_ij = np.array([0.3, 1.0, -0.2])
    r_ij *= (a.sum() + 0.01) / np.linalg.norm(r_ij)
    terms = [(0, 1, a[0], a[1], r_ij, np.zeros(3))]
    mass = 0.01 * a**3
    inertia = 0.4 * mass * a**2
    vel, omg = rng.normal(size=(2, 3)), rng.normal(size=(2, 3))
    v, w, _, _, converged = kick(terms, 1.0, mass, inertia, 1e3, vel, omg)  # tau R / m ~ 1e7
    assert converged
    n_ij = r_ij / np.linalg.norm(r_ij)
    levers = a * np.linalg.norm(r_ij) / a.sum()
    tangential = lambda x: x - (x @ n_ij) * n_ij  # noqa: E731
    # no rolling: equal tangential rotations (a spin about the line of centres is free)
    np.testing.assert_allclose(tangential(w[0] - w[1]), 0.0, atol=1e-4 * np.abs(w).max())
    # no approach, no sliding: v_i - v_j = (l_i w_i + l_j w_j) x n, a rigid rotation's
    np.testing.assert_allclose(v[0] - v[1], np.cross(levers[0] * w[0] + levers[1] * w[1], n_ij),
                               atol=1e-4 * np.abs(v).max())  # fmt: skip
    assert np.linalg.norm(tangential(vel[0] - vel[1])) > 0.3  # which it was not at first
    # momentum to the solver's residual (1e-12 of tau F_lub, here 1e7 times M U)
    np.testing.assert_allclose((mass[:, None] * v).sum(0), (mass[:, None] * vel).sum(0),
                               rtol=1e-3)  # fmt: skip


def test_bad_input_is_refused_or_reported():
    rng = np.random.default_rng(1)
    radius, terms = network(rng, 4, 6)
    arrays = term_arrays(terms, 1.0)
    mass = np.ones(4)
    vel, omg = rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
    vel[2, 1] = np.nan
    its, residual, converged = _core.implicit_lubrication_solve(*arrays, mass, mass, 0.1,
                                                                vel, omg)  # fmt: skip
    assert not converged
    bad = (np.array([0, 9], dtype=np.int32), np.array([1, -1], dtype=np.int32)) + tuple(
        a[:2] for a in arrays[2:]
    )
    with pytest.raises(ValueError, match="out of range"):
        _core.implicit_lubrication_solve(*bad, mass, mass, 0.1, vel, omg)
    with pytest.raises(ValueError, match="resistances"):
        _core.implicit_lubrication_solve(*arrays[:4], arrays[4][:, :3], arrays[5], mass, mass,
                                         0.1, vel, omg)  # fmt: skip


def test_engine_steps_are_the_backward_euler_scheme_solved_directly(monkeypatch):
    """``Inertial(lubrication="implicit")``: 10 steps of the C++ loop (bulk Lees-Edwards,
    phi = 0.5, St = 0.01, no drag) against the same scheme written out in numpy with the
    resistance matrix of the overdamped engine and a direct sparse solve per half kick."""
    import scipy.sparse
    import scipy.sparse.linalg

    from hoomd_confsusp.forces import compute_forces, resistance_matrix
    from hoomd_confsusp.models import Inertial, ShearCellSpec, Species, SteadyShear
    from hoomd_confsusp.neighbors import neighbor_pairs
    from hoomd_confsusp.packing import box_for_volume_fraction
    from hoomd_confsusp.shear import ShearCell
    from hoomd_confsusp.shear.integrate import Integration

    monkeypatch.setattr(Integration, "LUBRICATION_RTOL", 1e-9)  # a tight comparison
    n = 200
    box = box_for_volume_fraction(np.ones(n), 0.5)
    integ = Inertial(stokes_number=0.01, self_drag=0.0, squeeze="implicit",
                     lubrication="implicit")  # fmt: skip
    spec = ShearCellSpec(gap=None, phi=0.5, Lx=box.Lx, Lz=box.Lz, species=(Species("A", 1.0, 1.0),),
                         protocol=SteadyShear(strain_total=1.0, analysed_strain=1.0),
                         integrator=integ)  # fmt: skip
    cell = ShearCell(spec)
    dt, lub, con, rad = cell.dt_inertial, cell.lub, cell.con, cell.radii
    # the contact period sets the step, no longer the lubrication
    mass = 4.0 / 3.0 * np.pi * rad**3 * 0.01
    assert dt == pytest.approx(0.5 * np.sqrt(mass.min() / con.stiffness), rel=1e-12)
    inertia = 0.4 * mass * rad**2
    m6 = np.column_stack([mass, mass, mass, inertia, inertia, inertia]).reshape(-1)
    x, v, w = cell.positions.copy(), cell.velocities.copy(), cell.omegas.copy()

    def lubrication_kick(t, v, w, tau):
        b_box = cell.box_at(t)
        pairs = neighbor_pairs(x, rad, b_box, lub)
        at_rest = compute_forces(x, rad, b_box, None, None, lub, con, pairs)
        b = np.column_stack([at_rest.force_hydro, at_rest.torque]).reshape(-1)
        A = scipy.sparse.diags(m6) + tau * resistance_matrix(x, rad, b_box, lub, pairs)
        U = np.column_stack([v, w]).reshape(-1)
        U = scipy.sparse.linalg.spsolve(A.tocsc(), m6 * U + tau * b).reshape(n, 6)
        return U[:, :3], U[:, 3:]

    t = 0.0
    f_contact = compute_forces(x, rad, cell.box_at(0.0), v, w, lub, con).force_contact
    for _ in range(10):
        v, w = lubrication_kick(t, v + 0.5 * dt * f_contact / mass[:, None], w, 0.5 * dt)
        x = x + dt * v
        t += dt
        b_box = cell.box_at(t)
        k = np.floor(x[:, 1] / b_box.Ly + 0.5)  # the primary Lees-Edwards box
        x[:, 1] -= k * b_box.Ly
        x[:, 0] -= k * cell.strain(t) * b_box.Ly
        v[:, 0] -= k * b_box.velocity_jump
        f_contact = compute_forces(x, rad, b_box, v, w, lub, con).force_contact
        v, w = lubrication_kick(t, v + 0.5 * dt * f_contact / mass[:, None], w, 0.5 * dt)
    cell.advance(10 * dt)
    assert cell.step == 10 and cell.squeeze_iterations > 0
    # to the kicks' CG tolerance
    np.testing.assert_allclose(cell.velocities, v, rtol=0, atol=1e-7 * np.abs(v).max())
    np.testing.assert_allclose(cell.omegas, w, rtol=0, atol=1e-7 * np.abs(w).max())
    np.testing.assert_allclose(cell.positions, x, rtol=0, atol=1e-8)


def test_the_whole_lubrication_implicit_needs_the_squeeze_implicit():
    from hoomd_confsusp.models import Inertial

    with pytest.raises(ValueError, match="squeeze='implicit' as well"):
        Inertial(lubrication="implicit")
    with pytest.raises(ValueError, match="integrator.lubrication"):
        Inertial(squeeze="implicit", lubrication="implicitly")
    # the default is left out of the state point (old state points keep their ids)
    from hoomd_confsusp.models import _to_plain

    assert "lubrication" not in _to_plain(Inertial(squeeze="implicit"))
    assert _to_plain(Inertial(squeeze="implicit", lubrication="implicit"))["lubrication"] == (
        "implicit"
    )


def test_between_particle_walls_the_start_matches_the_implicit_squeeze():
    """The seed's walls of 0.1-diameter particles (lattice path, wall terms folded into the
    diagonal): the first 0.1 of a cycle at H/2a = 3 (8a walls, phi = 0.52, St = 0.01) with
    the whole lubrication implicit at its 21 times longer step against the implicit
    squeeze, from the same start, before the trajectories part: the stresses within a few
    per cent (measured: 0.3-3 %, the means within 1 %)."""
    from hoomd_confsusp.models import Inertial, OscillatoryShear, ShearCellSpec, Species
    from hoomd_confsusp.shear import ShearCell
    from hoomd_confsusp.workflow.presets import SEED_WALL

    samples = {}
    for lubrication in ("explicit", "implicit"):
        integ = Inertial(stokes_number=0.01, self_drag=0.0, squeeze="implicit",
                         lubrication=lubrication)  # fmt: skip
        protocol = OscillatoryShear(gamma0=1.0, frequency=1.0, cycles=1)
        spec = ShearCellSpec(gap=3.0, phi=0.52, Lx=8.0, Lz=8.0, species=(Species("A", 1.0, 1.0),),
                             wall=SEED_WALL, integrator=integ, protocol=protocol)  # fmt: skip
        cell = ShearCell(spec)
        rows = []
        for k in range(1, 11):
            cell.advance(0.01 * k)
            s = cell.sample()
            rows.append((s["stress_xy_hydro"], s["stress_xy_contact"]))
        samples[lubrication] = np.array(rows)
        dt = cell.dt_inertial
    assert dt > 20 * 4.8e-5  # the step: the contact spring's, not the sliding lubrication's
    ref, new = samples["explicit"], samples["implicit"]
    np.testing.assert_allclose(new[:, 0], ref[:, 0], rtol=0.05)
    assert new[:, 0].mean() == pytest.approx(ref[:, 0].mean(), rel=0.02)
    assert new[3:, 1].mean() == pytest.approx(ref[3:, 1].mean(), rel=0.03)


def _all_implicit_bulk(L=6.0, strain=0.2, species=None, phi=0.5, safety=0.5):
    from hoomd_confsusp.models import Inertial, ShearCellSpec, Species, SteadyShear

    integ = Inertial(stokes_number=0.01, self_drag=0.0, squeeze="implicit", lubrication="implicit")
    object.__setattr__(integ, "safety", safety)  # past the cap on purpose where asked
    protocol = SteadyShear(strain_total=strain, analysed_strain=strain / 2)
    return ShearCellSpec(gap=None, phi=phi, Lx=L, Lz=L, integrator=integ, protocol=protocol,
                         species=species or (Species("A", 1.0, 1.0),))  # fmt: skip


def test_default_step_keeps_a_margin_below_its_stability_limit():
    # the step is half the contact period sqrt(m / k); at twice that (safety 1, past the cap)
    # a dense bidisperse cell still gives the default step's stresses within a few per cent
    # (the prototype of docs/benchmarks.md was stable, and 20 % off, at four times)
    from hoomd_confsusp.shear import ShearCell
    from hoomd_confsusp.workflow.presets import seed_bidisperse

    def stress(safety):
        cell = ShearCell(_all_implicit_bulk(L=7.0, phi=0.52, species=seed_bidisperse(3),
                                            safety=safety))  # fmt: skip
        rows = []
        for k in range(1, 17):
            cell.advance(0.1 + 0.1 * k / 16)
            s = cell.sample()
            rows.append((s["stress_xy_hydro"], s["stress_xy_contact"]))
        assert np.all(np.isfinite(rows))
        return np.mean(rows, axis=0)

    np.testing.assert_allclose(stress(1.0), stress(0.5), rtol=0.05)


def test_command_line_takes_the_whole_lubrication_implicitly():
    from hoomd_confsusp.cli import build_parser
    from hoomd_confsusp.cli.shear import spec_from_args

    args = build_parser().parse_args(["shear", "--integrator", "inertial", "--squeeze", "all"])
    integ = spec_from_args(args).integrator
    assert (integ.squeeze, integ.lubrication) == ("implicit", "implicit")
    with pytest.raises(ValueError, match="--squeeze: only for --integrator inertial"):
        spec_from_args(build_parser().parse_args(["shear", "--squeeze", "all"]))


def test_a_converged_correction_as_the_first_guess_needs_no_iteration():
    # the kicks warm-start from the previous kick's correction (both solvers' bindings take it)
    rng = np.random.default_rng(2)
    n = 12
    radius, terms = network(rng, n, 30)
    mass = 0.01 * radius**3
    inertia = 0.4 * mass * radius**2
    vel, omg = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    arrays = term_arrays(terms, 1.0)
    correction = np.zeros(6 * n)
    v1, w1 = vel.copy(), omg.copy()
    its, _, _ = _core.implicit_lubrication_solve(*arrays, 1 / mass, 1 / inertia, 0.01, v1, w1,
                                                 1e-10, 1000, correction)  # fmt: skip
    assert its > 1
    np.testing.assert_allclose(correction, np.column_stack([v1 - vel, w1 - omg]).ravel())
    v2, w2 = vel.copy(), omg.copy()
    its, _, _ = _core.implicit_lubrication_solve(*arrays, 1 / mass, 1 / inertia, 0.01, v2, w2,
                                                 1e-8, 1000, correction)  # fmt: skip
    assert its == 0 and np.array_equal(v2, v1) and np.array_equal(w2, w1)
    ti, tj, normal, _, res, frame = arrays
    squeeze_correction = np.zeros(3 * n)
    args = (ti, tj, normal, res[:, 0].copy(), (normal * frame).sum(1), 1 / mass, 0.01)
    v3 = vel.copy()
    assert _core.implicit_squeeze_solve(*args, v3, 1e-10, squeeze_correction)[0] > 1
    v4 = vel.copy()
    assert _core.implicit_squeeze_solve(*args, v4, 1e-8, squeeze_correction)[0] == 0
    np.testing.assert_array_equal(v4, v3)


def test_the_squeeze_network_preconditioner_saves_most_iterations():
    # block Jacobi leaves the stiff squeeze chains to CG; solving them inside the
    # preconditioner (the default) cuts the outer iterations (measured 41 against 103 here,
    # 7 against 54 along a bulk phi = 0.5 trajectory)
    terms, mass, inertia, vel, omg = random_problem()
    its = {}
    for network_pc in (True, False):
        its[network_pc], _, converged = _core.implicit_lubrication_solve(
            *term_arrays(terms, 1.0), 1.0 / mass, 1.0 / inertia, 1e-2, vel.copy(), omg.copy(),
            1e-8, 1000, None, network_pc)  # fmt: skip
        assert converged
    assert its[True] < 0.6 * its[False]


def test_the_hoomd_engine_refuses_it_with_a_message(tmp_path):
    # the component has the implicit squeeze only; the refusal comes before HOOMD-blue is
    # imported, so it holds where HOOMD-blue is not installed
    from hoomd_confsusp import hoomd_engine

    spec = _all_implicit_bulk(L=5.0)
    with pytest.raises(ValueError, match="not the whole lubrication"):
        hoomd_engine.run_shear(spec, tmp_path / "run")
    assert not (tmp_path / "run").exists()
