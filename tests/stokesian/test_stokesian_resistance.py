"""Two-sphere lubrication correction against the exact tables (Townsend 2023 data)."""

import numpy as np
import pytest

from hoomd_confsusp.stokesian.resistance import TwoSphereTable, pair_resistance_blocks
from hoomd_confsusp.stokesian.rpy import RPYMobility


@pytest.mark.parametrize("lam", [0.1, 1.0, 10.0])
@pytest.mark.parametrize("sdash", [2.001, 2.05, 3.0, 4.0])
def test_far_field_part_is_inverse_rpy(lam, sdash):
    # exact minus (exact - inverse RPY) must equal inverse RPY: checks the RPY FTS
    # couplings, the stresslet basis and the tensor assembly of all 11 scalars.
    a1, a2 = 1.0, lam
    d = np.array([0.3, -0.5, 0.8])
    d /= np.linalg.norm(d)
    x = np.array([[0, 0, 0], sdash * (a1 + a2) / 2 * d])
    rinf = np.linalg.inv(RPYMobility(x, [a1, a2]).dense())
    xi = np.array([sdash - 2])
    rex = pair_resistance_blocks(xi, np.array([a1]), np.array([a2]), d[None], "exact")[0]
    rlub = pair_resistance_blocks(xi, np.array([a1]), np.array([a2]), d[None])[0]
    assert np.abs(rex - rlub - rinf).max() < 1e-6 * np.abs(rinf).max()
    # the exact two-sphere resistance is symmetric positive definite
    assert np.abs(rex - rex.T).max() < 1e-6 * np.abs(rex).max()
    assert np.linalg.eigvalsh(0.5 * (rex + rex.T)).min() > 0


@pytest.mark.parametrize("lam", [0.1, 1.0, 10.0])
def test_near_field_extension(lam):
    tab = TwoSphereTable("exact")
    il = int(np.argmin(abs(tab.lambdas - lam)))
    xi0 = tab.xi_nodes[0]
    v = tab(np.array([xi0 * (1 - 1e-9), xi0 * (1 + 1e-9)]), np.array([lam, lam]))
    assert np.allclose(v[0], v[1], rtol=1e-6, atol=1e-9)  # continuous at the innermost point
    # below the table: the Jeffrey-Onishi form, X^A_11 xi -> g1 = 2 lam^2 / (1 + lam)^3
    g1 = 2 * lam**2 / (1 + lam) ** 3
    xa = tab(np.array([1e-9]), np.array([lam]))[0, :, 0]
    assert abs(xa[0] * 1e-9 - g1) < 1e-6 * g1
    assert abs(xa[1] * 1e-9 + g1) < 1e-6 * g1  # X^A_12 = -X^A_11 (squeeze force balance)
    assert tab.lambdas[il] == lam


def test_spline_reproduces_nodes_and_interpolates():
    tab = TwoSphereTable("exact")
    v = tab.at_table_lambdas(tab.xi_nodes)
    assert np.allclose(v, tab.values, rtol=1e-10, atol=1e-12)
    for il, lam in enumerate(tab.lambdas):
        w = tab(tab.xi_nodes, np.full(tab.xi_nodes.size, lam))
        assert np.allclose(np.moveaxis(w, 0, 1), tab.values[il], rtol=1e-10, atol=1e-12)


def test_stokesian_pair_blocks_contracted_by_hand_equal_the_tensor_forms():
    # _blocks_from_scalars contracts Kim & Karrila's G, H (rank 3) and d0, d1, d2 (rank 4)
    # with the stresslet basis by hand; here the tensors are formed and contracted
    from hoomd_confsusp.stokesian.resistance import SCALARS, _blocks_from_scalars
    from hoomd_confsusp.stokesian.rpy import _EPS, STRESSLET_BASIS

    rng = np.random.default_rng(11)
    P = 50
    d = rng.normal(size=(P, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    a = rng.uniform(0.5, 1.5, P)
    sc = rng.normal(size=(P, 11))
    got = _blocks_from_scalars(sc, d, a)
    X = dict(zip(SCALARS, sc.T, strict=True))
    eye, E = np.eye(3), STRESSLET_BASIS
    dd = np.einsum("pi,pj->pij", d, d)
    fb, fc, fm = 4 * np.pi * a**2, 8 * np.pi * a**3, 20 / 3 * np.pi * a**3
    g1 = np.einsum("pij,pk->pijk", dd - eye / 3, d)
    g2 = (np.einsum("pi,jk->pijk", d, eye) + np.einsum("pj,ik->pijk", d, eye)
          - 2 * np.einsum("pij,pk->pijk", dd, d))  # fmt: skip
    G = (X["XG"] * fb)[:, None, None, None] * g1 + (X["YG"] * fb)[:, None, None, None] * g2
    h = np.einsum("pik,pj->pijk", np.einsum("ikl,pl->pik", _EPS, d), d)
    H = (X["YH"] * fc)[:, None, None, None] * (h + np.swapaxes(h, 1, 2))
    for name, T in (("G5", G), ("H5", H)):
        ref = np.einsum("pijk,lij->plk", T, E)
        assert np.abs(got[name] - ref).max() < 1e-12 * np.abs(ref).max()
        # the other index pair (the transposed pair's coupling) gives the transpose
        other = np.einsum("pjki,ljk->pil", T, E)
        assert np.abs(np.swapaxes(got[name], 1, 2) - other).max() < 1e-12 * np.abs(ref).max()
    dm = dd - eye / 3
    t1 = np.einsum("pi,jl,pk->pijkl", d, eye, d)
    sym = (
        t1 + t1.transpose(0, 2, 1, 3, 4) + t1.transpose(0, 1, 2, 4, 3) + t1.transpose(0, 2, 1, 4, 3)
    )
    dddd = np.einsum("pij,pkl->pijkl", dd, dd)
    d0 = 1.5 * np.einsum("pij,pkl->pijkl", dm, dm)
    d1 = 0.5 * sym - 2 * dddd
    ik_jl = np.einsum("ik,jl->ijkl", eye, eye)
    d2 = 0.5 * (ik_jl + ik_jl.transpose(1, 0, 2, 3) - np.einsum("ij,kl->ijkl", eye, eye)
                + np.einsum("pij,kl->pijkl", dd, eye) + np.einsum("ij,pkl->pijkl", eye, dd)
                - sym + dddd)  # fmt: skip
    M4 = sum((X[k] * fm)[:, None, None, None, None] * t
             for k, t in (("XM", d0), ("YM", d1), ("ZM", d2)))  # fmt: skip
    ref = np.einsum("kij,pijlm,nlm->pkn", E, M4, E)
    assert np.abs(got["M"] - ref).max() < 1e-12 * np.abs(ref).max()
