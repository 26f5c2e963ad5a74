"""Two-sphere resistance functions against the exact table (Jeffrey-Onishi/Townsend).

The table holds the full scalars; the code holds their singular parts. Their difference
is the O(1) constant of each scalar plus a remainder that vanishes with the gap:
O(xi) where the xi ln(1/xi) term is included (X^A, Y^A, Y^B, Y^C_11), O(xi ln 1/xi)
where only the leading log is (Y^C_12). The tests check exactly that: the difference
is constant to 1e-4 at xi <= 1e-3 (which pins every singular coefficient: an error of
1 % in g1 would show as 25 at xi = 1e-5 for equal spheres), and stays within the next
asymptotic order out to xi = 0.05.
"""

import numpy as np
import pytest
from reference import load_table, rows

from hoomd_confsusp.resistance import pair_resistance, two_sphere_singular

TABLE = load_table()
RATIOS = [0.1, 1.0, 10.0]


@pytest.mark.parametrize("lam", RATIOS)
@pytest.mark.parametrize("name", ["XA", "YA", "YB", "YC"])
def test_singular_parts_11(lam, name):
    r = rows(TABLE, lam, gamma=0, xi_max=0.05)
    resid = r[name] - two_sphere_singular(lam, r["xi"])[name + "11"]
    near = r["xi"] <= 1e-3
    assert np.ptp(resid[near]) < 1e-4
    # beyond: the next order, O(xi) with an O(1) coefficient
    assert np.all(np.abs(resid - resid[0]) <= 2.0 * r["xi"] + 1e-4)


@pytest.mark.parametrize("lam", RATIOS)
def test_singular_part_yc12(lam):
    r = rows(TABLE, lam, gamma=1, xi_max=0.05)
    resid = r["YC"] - two_sphere_singular(lam, r["xi"])["YC12"]
    g4 = lam**2 / (10 * (1 + lam))
    # remainder O(xi ln 1/xi): its ratio to xi ln(1/xi) stays bounded as xi -> 0, while a
    # 1 % error in g4 would make that ratio exceed 30 g4 at the innermost table points
    xi, L = r["xi"][1:], np.log(1 / r["xi"][1:])
    ratio = np.abs(resid[1:] - resid[0]) / (xi * L)
    assert np.all(ratio < 10.0 * g4 + 0.05)


def test_xa11_equal_spheres_within_o1_constant():
    # docs/design.md, tests/data/README.md: the asymptotic form matches X^A_11 to 0.4 %
    # at s' = 2.001
    r = rows(TABLE, 1.0, gamma=0)
    k = np.argmin(np.abs(r["s_dash"] - 2.001))
    exact = r["XA"][k]
    approx = two_sphere_singular(1.0, r["xi"][k])["XA11"]
    assert abs(approx - exact) / exact < 0.004


def test_reynolds_limit_equal_spheres():
    # F = (3/2) pi eta a^2 V / h for two equal spheres approaching at relative speed V
    a, h = 1.0, 1e-6
    sq = pair_resistance(a, a, h).squeeze
    assert sq * h / (1.5 * np.pi * a**2) == pytest.approx(1.0, rel=1e-4)


@pytest.mark.parametrize("lam", [0.01, 0.1, 0.5, 1.0, 2.0, 10.0, 100.0])
def test_pair_resistance_swap_symmetry(lam):
    # the squeeze and shear resistances and the pump are properties of the pair: the same
    # from either sphere; the sliding-rolling coupling changes sign with the labels
    a_i, a_j, h = 1.0, lam, 1e-3 * lam / (1 + lam)
    r_ij, r_ji = pair_resistance(a_i, a_j, h), pair_resistance(a_j, a_i, h)
    assert r_ij.squeeze == pytest.approx(r_ji.squeeze, rel=1e-10)
    assert r_ij.shear == pytest.approx(r_ji.shear, rel=1e-10)
    assert r_ij.pump == pytest.approx(r_ji.pump, rel=1e-10)
    assert r_ij.coupling == pytest.approx(-r_ji.coupling, rel=1e-10, abs=1e-14)
