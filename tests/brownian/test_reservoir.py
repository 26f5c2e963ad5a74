"""Fast tests of the exchange with a reservoir (grand-canonical moves in the Brownian engine).

References outside the code: the Poisson statistics of an ideal gas (<N> = z V, Var N =
<N>, also in an external field: <N> = z A int exp(-beta V_wall) dy, with the wall potential
written out here), the hard-sphere virial coefficients and the thermodynamic consistency
of the Carnahan-Starling pressure and chemical potential, and the grand-canonical
weight z^N / N! exp(-beta U) for the acceptance of a move and its reverse.
"""

import dataclasses
import json
import math

import gsd.hoomd
import numpy as np
import pytest
from scipy import integrate, stats

from hoomd_confsusp.box import Box
from hoomd_confsusp.brownian import (
    REDUCED,
    BrownianProtocol,
    BrownianSimulation,
    BrownianWalls,
    Reservoir,
    run_protocol,
)
from hoomd_confsusp.brownian.reservoir import carnahan_starling
from hoomd_confsusp.cli import main
from hoomd_confsusp.contact import WallLJ
from hoomd_confsusp.packing import box_for_volume_fraction, random_packing

EMPTY = np.zeros((0, 3))


def wall_energy(r, eps, sigma=1.0, r_cut=1.0):
    """The seed's force-shifted, purely repulsive LJ wall (alpha = 0), written out."""
    r = np.asarray(r, dtype=float)

    def lj(x):
        return 4 * eps * (sigma / x) ** 12

    def dlj(x):
        return -48 * eps * sigma**12 / x**13

    return np.where(r < r_cut, lj(r) - (r - r_cut) * dlj(r_cut) - lj(r_cut), 0.0)


def sample_n(sim, rounds, attempts, burn=200):
    for _ in range(burn):
        sim.exchange(attempts)
    n = np.empty(rounds, dtype=int)
    for k in range(rounds):
        sim.exchange(attempts)
        n[k] = sim.n
    return n


def assert_poisson(n, mean, blocks=20):
    # blocks of the chain give the error of the mean; the variance and the whole
    # distribution are Poisson
    b = n[: n.size // blocks * blocks].reshape(blocks, -1).mean(axis=1)
    err = b.std(ddof=1) / math.sqrt(blocks)
    assert abs(n.mean() - mean) < 4 * err + 1e-3 * mean, (n.mean(), err, mean)
    assert n.var() / mean == pytest.approx(1.0, abs=0.08)
    k = np.arange(max(0, int(mean - 4 * math.sqrt(mean))), int(mean + 4 * math.sqrt(mean)) + 1)
    observed = np.array([(n == v).mean() for v in k])
    assert np.abs(observed - stats.poisson.pmf(k, mean)).max() < 0.015


def test_ideal_gas_limit_is_poisson():
    # spheres of radius 1e-3 in a 10^3 box: the excluded volume changes <N> by 1e-7
    z, L = 0.03, 10.0
    res = Reservoir(activity=z, radius=1e-3, attempts=60)
    sim = BrownianSimulation(EMPTY, [], Box(L, L, L, "lees_edwards"), reservoir=res, seed=1)
    n = sample_n(sim, 20000, 60)
    assert_poisson(n, z * L**3)
    a = sim.averages()
    assert a.insert_attempts + a.delete_attempts == 60 * 20200
    assert a.insert_accepted - a.delete_accepted == sim.n  # started empty
    # mean acceptances over the Poisson distribution of N: sum_N P(N) min(1, zV / (N + 1))
    # for insertions, sum_N P(N) min(1, N / zV) for deletions
    lam, k = z * L**3, np.arange(200)
    pk = stats.poisson.pmf(k, lam)
    expect_in = np.sum(pk * np.minimum(1.0, lam / (k + 1)))
    expect_out = np.sum(pk * np.minimum(1.0, k / lam))
    assert a.insert_accepted / a.insert_attempts == pytest.approx(expect_in, abs=0.01)
    assert a.delete_accepted / a.delete_attempts == pytest.approx(expect_out, abs=0.01)


def test_ideal_gas_in_the_wall_field_follows_the_boltzmann_factor():
    # a soft wall (eps = 2 kT, so exp(-beta V) matters over a layer of ~0.2 a): the mean
    # number is z A int exp(-beta V(y)) dy, here evaluated by quadrature
    z, L, H, eps, kT = 0.05, 8.0, 6.0, 4.0, 2.0
    walls = BrownianWalls(WallLJ(epsilon=eps))
    res = Reservoir(activity=z, radius=1e-3, attempts=60)
    sim = BrownianSimulation(EMPTY, [], Box(L, H, L, "slab"), walls, kT=kT, reservoir=res, seed=2)
    layer, _ = integrate.quad(lambda r: math.exp(-wall_energy(r, eps) / kT), 1e-6, 1.0,
                              points=[0.9, 0.95], epsabs=1e-12)  # fmt: skip
    mean = z * L * L * (H - 2.0 + 2.0 * layer)
    assert layer < 0.95  # the wall removes a visible part of the unit layer
    n = sample_n(sim, 20000, 60)
    assert_poisson(n, mean)
    y = sim.positions[:, 1]
    assert np.all(np.abs(y) < H / 2)


def test_two_species_each_follow_their_activity():
    z = (0.01, 0.02)
    L = 10.0
    res = Reservoir(activity=z, radius=(1e-3, 5e-4), attempts=60)
    sim = BrownianSimulation(EMPTY, [], Box(L, L, L, "lees_edwards"), reservoir=res, seed=3)
    counts = []
    for _ in range(200):
        sim.exchange(60)
    for _ in range(15000):
        sim.exchange(60)
        counts.append([np.sum(sim.radii == 1e-3), np.sum(sim.radii == 5e-4)])
    counts = np.array(counts)
    for s in range(2):
        assert_poisson(counts[:, s], z[s] * L**3)


def test_spheres_of_another_radius_are_never_exchanged():
    box = Box(10.0, 10.0, 10.0, "lees_edwards")
    pos = np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    sim = BrownianSimulation(pos, [1.0, 1.0], box, reservoir=Reservoir(activity=1e-4, radius=0.5),
                             seed=4)  # fmt: skip
    for _ in range(200):
        sim.exchange(50)
    assert np.sum(sim.radii == 1.0) == 2
    assert set(sim.tags[sim.radii == 1.0]) == {0, 1}


def _slab_config(seed=5):
    rad = np.ones(60)
    box = box_for_volume_fraction(rad, 0.2, gap=8.0)
    pk = random_packing(rad, box, seed=seed)
    return pk.positions, rad, box


def test_round_trip_obeys_detailed_balance_and_restores_the_state():
    # insertion at x into N and the deletion of that sphere from N + 1 (and the other way
    # round) are each other's reverse: their acceptances must be min(1, R) and min(1, 1/R)
    # with R = z V / (N + 1) exp(-beta U_wall(x)), the grand-canonical weight ratio
    pos, rad, box = _slab_config()
    eps, kT, z = 3.0, 1.5, 0.4
    walls = BrownianWalls(WallLJ(epsilon=eps))
    sim = BrownianSimulation(pos, rad, box, walls, kT=kT, reservoir=Reservoir(activity=z),
                             seed=6)  # fmt: skip
    eng, V, H = sim.engine, sim.volume, box.Ly
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 12:
        x = np.array([rng.uniform(-box.Lx / 2, box.Lx / 2), rng.uniform(-H / 2 + 0.8, -H / 2 + 1.3),
                      rng.uniform(-box.Lz / 2, box.Lz / 2)])  # fmt: skip
        d = pos - x
        d[:, [0, 2]] -= np.array([box.Lx, box.Lz]) * np.round(d[:, [0, 2]] / [box.Lx, box.Lz])
        free = np.all(np.einsum("ij,ij->i", d, d) >= 4.0)
        a_in = eng.insertion_acceptance(x)
        if not free:
            assert a_in == 0.0
            continue
        n0, before = sim.n, sim.positions
        u = wall_energy([x[1] + H / 2, H / 2 - x[1]], eps).sum() / kT
        R = z * V / (n0 + 1) * math.exp(-u)
        assert a_in == pytest.approx(min(1.0, R), rel=1e-12)
        eng.insert(x)
        assert eng.deletion_acceptance(n0) == pytest.approx(min(1.0, 1.0 / R), rel=1e-12)
        eng.remove(n0)
        np.testing.assert_array_equal(eng.positions(), before)
        # the other way round: delete a sphere near the wall, then put it back
        k = int(np.argmin(before[:, 1]))
        xk = before[k].copy()
        uk = wall_energy([xk[1] + H / 2, H / 2 - xk[1]], eps).sum() / kT
        a_out = eng.deletion_acceptance(k)
        assert a_out == pytest.approx(min(1.0, n0 / (z * V) * math.exp(uk)), rel=1e-12)
        eng.remove(k)
        assert eng.insertion_acceptance(xk) == pytest.approx(
            min(1.0, z * V / n0 * math.exp(-uk)), rel=1e-12
        )
        eng.insert(xk)
        after = eng.positions()
        assert eng.n == n0 and eng.solid_volume == pytest.approx(n0 * 4 / 3 * math.pi)
        # the same set of spheres (the last one took the freed slot, the re-inserted
        # sphere is now last)
        order = np.lexsort(before.T)
        np.testing.assert_array_equal(after[np.lexsort(after.T)], before[order])
        eng.set_positions(before)  # restore the original order for the next trial
        pos = before
        checked += 1
    with pytest.raises(ValueError, match="species"):
        eng.insertion_acceptance(np.zeros(3), 3)


def test_deletion_then_insertion_leaves_statistics_unchanged():
    # a chain interrupted by a forced deletion and a re-insertion of the same sphere (a
    # round trip) samples the same <N> as one that was not: the move leaves the
    # grand-canonical ensemble invariant
    z, L = 0.04, 8.0
    for trip in (False, True):
        res = Reservoir(activity=z, radius=1e-3, attempts=50)
        sim = BrownianSimulation(EMPTY, [], Box(L, L, L, "lees_edwards"), reservoir=res, seed=8)
        n = []
        for k in range(12000):
            if trip and k % 10 == 0 and sim.n:
                x = sim.positions[0].copy()
                sim.engine.remove(0)
                sim.engine.insert(x)
            sim.exchange()
            n.append(sim.n)
        assert_poisson(np.array(n[500:]), z * L**3)


def test_carnahan_starling_against_virial_series_and_gibbs_duhem():
    # virial coefficients of hard spheres: B2..B4 in phi = 4, 10, 18.365 (exact); CS gives
    # 4, 10, 18
    for phi in (1e-3, 3e-3):
        Z, _ = carnahan_starling(phi)
        assert Z == pytest.approx(1 + 4 * phi + 10 * phi**2 + 18.365 * phi**3, rel=1e-8)
    # beta mu_ex = int_0^phi (Z - 1) / phi' dphi' + Z - 1 (Gibbs-Duhem at constant T)
    for phi in (0.1, 0.3, 0.45):
        integral, _ = integrate.quad(lambda x: (carnahan_starling(x)[0] - 1) / x, 0, phi)
        Z, mu = carnahan_starling(phi)
        assert mu == pytest.approx(integral + Z - 1, rel=1e-10)
    res = Reservoir(phi=0.3)
    z = res.activities()[0]
    assert z == pytest.approx(0.3 / (4 / 3 * math.pi) * math.exp(carnahan_starling(0.3)[1]))
    assert Reservoir(activity=z).reservoir_phi() == pytest.approx(0.3, rel=1e-10)
    rho = 0.3 / (4 / 3 * math.pi)
    assert res.pressure(kT=2.0) == pytest.approx(2.0 * rho * carnahan_starling(0.3)[0])
    assert Reservoir(activity=1e-9).reservoir_phi() == pytest.approx(4 / 3 * math.pi * 1e-9,
                                                                      rel=1e-6)  # fmt: skip


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(phi=0.0), "outside"),
        (dict(phi=0.5), "outside"),
        (dict(phi=-0.1), "outside"),
        (dict(phi=float("nan")), "outside"),
        (dict(phi="dense"), "expected a number"),
        (dict(), "exactly one"),
        (dict(phi=0.3, activity=1.0), "exactly one"),
        (dict(activity=-1.0), "activity"),
        (dict(activity=float("inf")), "activity"),
        (dict(phi=0.3, attempts=-5), "attempts"),
        (dict(phi=0.3, attempts=2.5), "attempts"),
        (dict(phi=0.3, interval=0), "interval"),
        (dict(phi=0.3, radius=(1.0, 0.65)), "mixture equation of state"),
        (dict(activity=(1.0, 2.0), radius=1.0), "one per species"),
        (dict(activity=1.0, radius=-1.0), "radius"),
    ],
)
def test_bad_reservoir_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Reservoir(**kwargs)


def test_bad_use():
    box = Box(10.0, 10.0, 10.0, "lees_edwards")
    with pytest.raises(ValueError, match="reservoir"):
        BrownianSimulation(EMPTY, [], box)
    sim = BrownianSimulation(np.zeros((1, 3)), [1.0], box)
    with pytest.raises(ValueError, match="no reservoir"):
        sim.exchange()
    sim = BrownianSimulation(EMPTY, [], box, reservoir=Reservoir(phi=0.2))
    with pytest.raises(ValueError, match="attempts"):
        sim.exchange(-3)


def test_bad_protocol_reservoir():
    with pytest.raises(ValueError, match="reservoir.radius"):
        BrownianProtocol(reservoir=Reservoir(phi=0.2, radius=0.5))
    with pytest.raises(ValueError, match="mixture"):
        BrownianProtocol(number_ratio=1.0, size_ratio=0.65,
                         reservoir=Reservoir(phi=0.2, radius=(1.0, 0.65)))  # fmt: skip


def _small(**kw):
    return dataclasses.replace(
        REDUCED, n_particles=60, gap=3.0, phi=0.25, phi_initial=0.25, compression_time=0.0,
        equilibration_time=0.2, equilibration_frames=4, cycles=1, frames_per_cycle=4,
        steps_per_cycle=200, samples_per_frame=5, dt=1e-4,
        reservoir=Reservoir(phi=0.3, interval=5, attempts=200), **kw,
    )  # fmt: skip


def test_protocol_frames_checkpoint_and_summary(tmp_path):
    p = _small()
    assert BrownianProtocol.from_dict(json.loads(json.dumps(p.to_dict()))) == p
    assert "reservoir" not in dataclasses.replace(p, reservoir=None).to_dict()
    s = run_protocol(p, str(tmp_path), progress=False)
    assert s["status"] == "complete"
    with gsd.hoomd.open(str(tmp_path / "trajectory.gsd")) as t:
        ns = [f.particles.N for f in t]
        assert len(set(ns)) > 1  # N follows the reservoir
        for f in t:
            n = f.particles.N
            assert f.particles.position.shape == (n, 3) and f.particles.diameter.shape == (n,)
            assert f.log["confsusp/n_particles"][0] == n
            tags = f.log["particles/confsusp/tag"]
            assert tags.shape == (n,) and np.unique(tags).size == n
        # shear stage: no exchange by default
        shear = [f for f in t if f.log["confsusp/stage"][0] == 2]
        assert len({f.particles.N for f in shear}) == 1
        assert all(f.log["confsusp/insert_attempts"][0] == 0 for f in shear)
        # spheres inserted during an interval have no mean velocity; the others do
        f0, f1 = t[1], t[2]
        new = ~np.isin(f1.log["particles/confsusp/tag"], f0.log["particles/confsusp/tag"])
        assert new.any() and np.all(f1.particles.velocity[new] == 0)
        assert np.all(np.abs(f1.particles.velocity[~new]).sum(axis=1) > 0)
    r = s["reservoir"]
    assert r["phi_reservoir"] == 0.3
    eq = r["equilibrate"]
    assert eq["frames_averaged"] == 2 and 0.1 < eq["phi_mean"]["mean"] < 0.3
    assert 0 < eq["insert_acceptance"] < 0.05 and eq["insert_attempts"] > 0
    assert "shear" not in r and "wall_force_top" in eq


def test_exchange_during_shear(tmp_path):
    p = _small()
    p = dataclasses.replace(p, reservoir=dataclasses.replace(p.reservoir, during_shear=True))
    s = run_protocol(p, str(tmp_path), progress=False)
    assert s["reservoir"]["shear"]["insert_attempts"] > 0


def test_cli_reservoir(tmp_path, capsys):
    out = str(tmp_path / "cli")
    rc = main(["brownian", "--out", out, "--n", "60", "--gap", "3", "--phi", "0.25",
               "--phi-initial", "0.25", "--compression-time", "0", "--equilibration-time",
               "0.1", "--equilibration-frames", "2", "--cycles", "1", "--steps-per-cycle",
               "100", "--reservoir-phi", "0.3", "--exchange-every", "5", "50",
               "--no-progress"])  # fmt: skip
    assert rc == 0
    text = capsys.readouterr().out
    assert "equilibrate: <N> =" in text and "reservoir 0.3000" in text
    doc = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert doc["protocol"]["reservoir"]["interval"] == 5
    assert doc["protocol"]["reservoir"]["attempts"] == 50
    assert main(["brownian", "--out", out, "--reservoir-phi", "0.6"]) == 2
    assert "reservoir.phi" in capsys.readouterr().err
    assert main(["brownian", "--out", out, "--reservoir-phi", "0.3", "--exchange-every", "5",
                 "-1"]) == 2  # fmt: skip
    assert "attempts" in capsys.readouterr().err
