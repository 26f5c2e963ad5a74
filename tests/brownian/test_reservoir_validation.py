"""Validation of the exchange with a reservoir against hard-sphere statistical mechanics.

The reservoir is the Carnahan-Starling fluid at phi_r; the grand-canonical cell must hold
the same fluid where it is bulk-like, and push on its walls with the reservoir's pressure
p_r = rho_r kT Z_CS(phi_r) (mechanical equilibrium of a wide slit; for a hard wall the
contact theorem p = kT rho(contact)). Pure Monte Carlo (exchange rounds without Brownian
steps) samples the grand-canonical ensemble exactly; with Brownian steps in between, the
Heyes-Melrose rule's finite-dt bias of the wall force (known from the bulk equation of
state) appears, and is allowed for. Errors from block averages; each test accepts 3
standard errors plus a stated allowance. The measured numbers are printed:
``pytest tests/brownian/test_reservoir_validation.py -rP``.
"""

import math

import numpy as np
import pytest

from hoomd_confsusp.box import Box
from hoomd_confsusp.brownian import BrownianSimulation, BrownianWalls, Reservoir
from hoomd_confsusp.brownian.reservoir import carnahan_starling
from hoomd_confsusp.contact import WallLJ

pytestmark = pytest.mark.validation

EMPTY = np.zeros((0, 3))


def wall_force(r, eps, sigma=1.0, r_cut=1.0):
    """Repulsive force of the force-shifted LJ wall (alpha = 0) at centre distance r."""
    r = np.asarray(r, dtype=float)
    f = 48 * eps * (sigma**12 / np.minimum(r, r_cut) ** 13 - sigma**12 / r_cut**13)
    return np.where(r < r_cut, f, 0.0)


def mean_err(x, blocks=20):
    x = np.asarray(x, dtype=float)
    b = x[: x.size // blocks * blocks].reshape(blocks, -1, *x.shape[1:]).mean(axis=1)
    return b.mean(axis=0), b.std(axis=0, ddof=1) / math.sqrt(blocks)


def p_cs(phi):
    return phi / (4 / 3 * math.pi) * carnahan_starling(phi)[0]


@pytest.mark.parametrize("phi_r", [0.2, 0.35])
def test_bulk_volume_fraction_matches_reservoir(phi_r):
    L = 12.0
    sim = BrownianSimulation(EMPTY, [], Box(L, L, L, "lees_edwards"),
                             reservoir=Reservoir(phi=phi_r), seed=11)  # fmt: skip
    for _ in range(400):
        sim.exchange(5000)
    phi = []
    # insertions alone decorrelate slowly at phi_r = 0.35 (acceptance 1e-3): 1.5e7 attempts
    for _ in range(3000):
        sim.exchange(5000)
        phi.append(sim.phi)
    m, e = mean_err(phi)
    print(f"bulk L = {L}: phi = {m:.4f} +- {e:.4f} at phi_r = {phi_r}")
    # finite-size allowance 0.5 % (a 6-diameter periodic box)
    assert abs(m - phi_r) < 3 * e + 0.005 * phi_r, (m, e, phi_r)


def _slab_samples(eps, phi_r, H, L, samples, attempts, seed):
    walls = BrownianWalls(WallLJ(epsilon=eps))
    sim = BrownianSimulation(EMPTY, [], Box(L, H, L, "slab"), walls,
                             reservoir=Reservoir(phi=phi_r), seed=seed)  # fmt: skip
    for _ in range(100):
        sim.exchange(10000)
    for _ in range(samples):
        sim.exchange(attempts)
        yield sim.positions[:, 1]


def test_hard_wall_contact_theorem_and_mid_gap_density():
    # the seed's wall (eps = 1700 kT): hard at r = a to within 1e-3 a
    phi_r, H, L, w = 0.25, 16.0, 12.0, 0.01
    edges = np.arange(1.0, 1.15 + 1e-9, w)
    contact, mid = [], []
    for y in _slab_samples(1700.0, phi_r, H, L, 20000, 2000, seed=12):
        r = np.concatenate([y + H / 2, H / 2 - y])
        contact.append(np.histogram(r, edges)[0] / (2 * L * L * w))
        mid.append(np.sum(np.abs(y) < 2.0) / (4.0 * L * L) * 4 / 3 * math.pi)
    centres = 0.5 * (edges[1:] + edges[:-1]) - 1.0
    blocks = np.asarray(contact)[: len(contact) // 20 * 20].reshape(20, -1, centres.size)
    est = [np.polyval(np.polyfit(centres, b.mean(axis=0), 1), 0.0) for b in blocks]
    c, ec = np.mean(est), np.std(est, ddof=1) / math.sqrt(len(est))
    p = p_cs(phi_r)
    m, e = mean_err(mid)
    print(f"seed wall, H/2a = {H / 2}, phi_r = {phi_r}: kT rho(contact) = {c:.4f} +- {ec:.4f} "
          f"against p_CS = {p:.4f} kT/a^3; mid-gap phi = {m:.4f} +- {e:.4f}")  # fmt: skip
    # contact theorem p = kT rho(contact); 3 % for the linear extrapolation to contact
    assert abs(c - p) < 3 * ec + 0.03 * p, (c, ec, p)
    assert abs(m - phi_r) < 3 * e + 0.015 * phi_r, (m, e, phi_r)


def test_soft_wall_force_balance():
    # a soft wall (eps = kT, a layer of ~0.2 a where exp(-beta V) matters): the force per
    # area int rho(y) F(y) dy, summed over the spheres of each sample, is the reservoir's
    # pressure; the Boltzmann factor of the wall energy decides the insertions there
    phi_r, H, L, eps = 0.25, 16.0, 10.0, 1.0
    force, mid = [], []
    for y in _slab_samples(eps, phi_r, H, L, 8000, 2000, seed=13):
        fb = wall_force(y + H / 2, eps).sum() / (L * L)
        ft = wall_force(H / 2 - y, eps).sum() / (L * L)
        force.append([fb, ft])
        mid.append(np.sum(np.abs(y) < 2.0) / (4.0 * L * L) * 4 / 3 * math.pi)
    (fb, ft), (eb, et) = mean_err(force)
    p = p_cs(phi_r)
    m, e = mean_err(mid)
    print(f"soft wall eps = kT, H/2a = {H / 2}, phi_r = {phi_r}: force per area bottom "
          f"{fb:.4f} +- {eb:.4f}, top {ft:.4f} +- {et:.4f} against p_CS = {p:.4f} kT/a^3; "
          f"mid-gap phi = {m:.4f} +- {e:.4f}")  # fmt: skip
    for f, e in ((fb, eb), (ft, et), (0.5 * (fb + ft), 0.5 * math.hypot(eb, et))):
        assert abs(f - p) < 3 * e + 0.01 * p, (fb, eb, ft, et, p)
    assert abs(m - phi_r) < 3 * e + 0.015 * phi_r, (m, e, phi_r)


def test_brownian_dynamics_with_exchange_holds_the_reservoir_state():
    # the engine as a run uses it: Brownian steps with exchange rounds in between
    phi_r, H, L, dt = 0.25, 16.0, 10.0, 1e-4
    res = Reservoir(phi=phi_r, interval=10, attempts=100)
    sim = BrownianSimulation(EMPTY, [], Box(L, H, L, "slab"), BrownianWalls.seed(1.0, 1700.0),
                             reservoir=res, seed=14)  # fmt: skip
    for _ in range(50):
        sim.exchange(10000)
    sim.run(round(1.0 / dt), dt)
    sim.averages()
    force, mid, acc = [], [], []
    for _ in range(20):
        for _ in range(10):
            sim.run(round(0.1 / dt), dt)
            y = sim.positions[:, 1]
            mid.append(np.sum(np.abs(y) < 2.0) / (4.0 * L * L) * 4 / 3 * math.pi)
        a = sim.averages()
        force.append(0.5 * (a.wall_force_bottom + a.wall_force_top))
        acc.append([a.insert_accepted, a.delete_accepted])
    m, e = mean_err(mid)
    assert abs(m - phi_r) < 3 * e + 0.015 * phi_r, (m, e, phi_r)
    f, ef = np.mean(force), np.std(force, ddof=1) / math.sqrt(len(force))
    p = p_cs(phi_r)
    print(f"Brownian + exchange, dt = {dt}, seed wall, H/2a = {H / 2}, phi_r = {phi_r}: wall "
          f"force per area {f:.4f} +- {ef:.4f} against p_CS = {p:.4f} kT/a^3 ({f / p:.3f}); "
          f"mid-gap phi = {m:.4f} +- {e:.4f}; gap phi = {sim.phi:.4f}")  # fmt: skip
    # Heyes-Melrose at dt = 1e-4 tau_D: the wall force is ~5 % low (-12 % at 4e-4, the
    # sqrt(dt) law of the bulk pressure); allowed: 8 %, and it must not be high
    assert abs(f - p) < 3 * ef + 0.08 * p, (f, ef, p)
    assert f < p + 3 * ef
    n_in, n_out = np.sum(acc, axis=0)
    assert abs(n_in - n_out) < 4 * math.sqrt(n_in + n_out)  # the exchange is balanced
