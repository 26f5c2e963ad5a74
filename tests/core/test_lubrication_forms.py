"""The optional lubrication forms against their formulas (issue 21, item 6; issue 19).

``form="leading_order"``: R_sq = 6 pi a_i g1 / (xi + delta), R_sh = 6 pi a_i y2
ln(1/(xi + delta)), no coupling or pump, xi = 2 max(h, 0)/(a_i + a_j), delta = 2 h_min
/(a_i + a_j); ``overlapping="off"``: no lubrication while h < 0. The coefficients are
written out here from Jeffrey & Onishi (1984) rather than taken from the code.
"""

import dataclasses
import math

import numpy as np
import pytest

from hoomd_confsusp.box import Box
from hoomd_confsusp.forces import compute_forces, resistance_matrix
from hoomd_confsusp.lubrication import LubricationModel, pair_lubrication
from hoomd_confsusp.models import ShearCellSpec
from hoomd_confsusp.resistance import pair_resistance

ETA = 1.7
LEADING = LubricationModel(viscosity=ETA, h_min=0.01, h_max=0.5, form="leading_order")


def g1(lam):
    return 2 * lam**2 / (1 + lam) ** 3


def y2(lam):
    return 4 * lam * (2 + lam + 2 * lam**2) / (15 * (1 + lam) ** 3)


def gap_scale(model, a_i, a_j):
    if model.gap_scale == "reduced_radius":
        return a_i * a_j / (a_i + a_j)
    return 0.5 * (a_i + a_j)


def pair_force(model, a_i, a_j, h, v_i, w_i=(0, 0, 0), w_j=(0, 0, 0)):
    """Lubrication of i (moving at v_i) and j (at rest), centres along z."""
    r_ij = np.array([0.0, 0.0, a_i + a_j + h])
    return pair_lubrication(r_ij, a_i, a_j, v_i, np.zeros(3), w_i, w_j, model)


@pytest.mark.parametrize("a_j", [1.0, 0.5, 0.25])
@pytest.mark.parametrize("h_over_scale", [-0.05, -0.005, 0.0, 0.003, 0.02, 0.2])
@pytest.mark.parametrize("gap_scale_name", ["reduced_radius", "mean_radius"])
def test_leading_order_squeeze_and_shear_are_regularised_as_1_over_xi_plus_delta(
    a_j, h_over_scale, gap_scale_name
):
    a_i = 1.0
    model = LubricationModel(viscosity=ETA, h_min=0.01, h_max=0.5, gap_scale=gap_scale_name,
                             form="leading_order")  # fmt: skip
    scale = gap_scale(model, a_i, a_j)
    h = h_over_scale * scale
    lam = a_j / a_i
    xi = 2 * max(h, 0.0) / (a_i + a_j)
    delta = 2 * model.h_min * scale / (a_i + a_j)
    squeeze = pair_force(model, a_i, a_j, h, [0.0, 0.0, -1.0])  # approach along n = z
    assert squeeze.active
    expected = ETA * 6 * math.pi * a_i * g1(lam) / (xi + delta)
    np.testing.assert_allclose(squeeze.force_i, [0.0, 0.0, expected], rtol=1e-12)
    shear = pair_force(model, a_i, a_j, h, [1.0, 0.0, 0.0])  # sliding, no rotation
    expected = -ETA * 6 * math.pi * a_i * y2(lam) * math.log(1 / (xi + delta))
    np.testing.assert_allclose(shear.force_i, [expected, 0.0, 0.0], rtol=1e-12, atol=1e-14)
    assert shear.dissipation == pytest.approx(-expected, rel=1e-12)


def test_leading_order_has_no_coupling_or_pump():
    # relative rolling with the surfaces at rest relative to each other: q_t = 0, q_r != 0
    a_i, a_j = 1.0, 0.5
    w_i = np.array([0.3, -0.2, 0.0])
    w_j = -(a_i / a_j) * w_i  # l_i w_i + l_j w_j = 0
    res = pair_force(LEADING, a_i, a_j, 0.02, [0.0, 0.0, 0.0], w_i, w_j)
    assert res.active
    for vec in (res.force_i, res.torque_i, res.torque_j):
        np.testing.assert_allclose(vec, 0.0, atol=1e-13)
    # the default (Jeffrey-Onishi) model resists the same rolling (the pump term)
    seed = pair_force(LubricationModel(viscosity=ETA, h_max=0.5), a_i, a_j, 0.02, [0.0] * 3,
                      w_i, w_j)  # fmt: skip
    assert np.linalg.norm(seed.torque_i) > 1e-2


def test_leading_order_against_a_plane():
    # a partner 1e6 times larger is a plane: R_sq = 6 pi a / xi, xi = (h + h_min a) / a
    a, big, h = 1.0, 1.0e6, 0.03
    res = pair_force(LEADING, a, big, h, [0.0, 0.0, -1.0])
    xi = (h + LEADING.h_min * a) / a
    # (h = r - a - R loses about 1e-10 to round-off at R = 1e6)
    assert res.force_i[2] == pytest.approx(ETA * 6 * math.pi * a / xi, rel=1e-8)


@pytest.mark.parametrize("form", ["jeffrey_onishi", "leading_order"])
def test_overlapping_off_switches_lubrication_off_for_overlapping_pairs_only(form):
    model = LubricationModel(viscosity=ETA, h_max=0.5, form=form, overlapping="off")
    regularised = LubricationModel(viscosity=ETA, h_max=0.5, form=form)
    for h in (-1e-2, -1e-6):
        off = pair_force(model, 1.0, 0.6, h, [0.0, 0.0, -1.0])
        assert not off.active and np.all(off.force_i == 0.0)
        assert pair_force(regularised, 1.0, 0.6, h, [0.0, 0.0, -1.0]).active
    for h in (0.0, 1e-3, 0.1):  # touching or apart: unchanged
        on = pair_force(model, 1.0, 0.6, h, [0.3, 0.1, -1.0], [0.1, 0.2, 0.3])
        ref = pair_force(regularised, 1.0, 0.6, h, [0.3, 0.1, -1.0], [0.1, 0.2, 0.3])
        assert on.active
        np.testing.assert_array_equal(on.force_i, ref.force_i)
        np.testing.assert_array_equal(on.torque_i, ref.torque_i)


def test_the_default_is_the_seeds_model_and_its_state_point_is_unchanged():
    default = LubricationModel()
    assert (default.form, default.overlapping) == ("jeffrey_onishi", "regularised")
    # the seed's resistances at max(h, h_min): the squeeze of an overlapping pair is that
    # of h_min a_ij (not of the shifted gap)
    a_ij = 0.5
    res = pair_force(default, 1.0, 1.0, -0.01, [0.0, 0.0, -1.0])
    assert res.force_i[2] == pytest.approx(pair_resistance(1.0, 1.0, 0.002 * a_ij).squeeze)
    # state points of the seed's model carry no new keys (job ids and spec.json stay)
    lub = ShearCellSpec().to_dict()["lubrication"]
    assert set(lub) == {"viscosity", "h_min", "h_max", "gap_scale", "enabled", "type"}
    spec = ShearCellSpec(lubrication=LEADING)
    assert spec.to_dict()["lubrication"]["form"] == "leading_order"
    assert ShearCellSpec.from_dict(spec.to_dict()) == spec
    with pytest.raises(ValueError, match="lubrication.form"):
        LubricationModel(form="lf_dem")
    with pytest.raises(ValueError, match="lubrication.overlapping"):
        LubricationModel(overlapping="no")


@pytest.mark.parametrize("model", [LEADING, LubricationModel(h_max=0.5, overlapping="off")])
@pytest.mark.parametrize("n_species", [2, 8])  # species table / per-pair fallback
def test_force_loop_and_resistance_matrix_use_the_form(model, n_species):
    rng = np.random.default_rng(7)
    n = 80
    box = Box(6.0, 6.0, 6.0, "lees_edwards")
    radii = rng.choice(np.linspace(0.5, 0.6, n_species), n)
    pos = rng.uniform(-3, 3, (n, 3))
    vel, omg = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    res = compute_forces(pos, radii, box, vel, omg, model)
    force, torque = np.zeros((n, 3)), np.zeros((n, 3))
    active = overlapping = 0
    for i in range(n):
        for j in range(i + 1, n):
            r_ij = box.minimum_image(pos[i] - pos[j])
            overlapping += np.linalg.norm(r_ij) < radii[i] + radii[j]
            p = pair_lubrication(r_ij, radii[i], radii[j], vel[i], vel[j], omg[i], omg[j], model)
            if p.active:
                active += 1
                force[i] += p.force_i
                force[j] -= p.force_i
                torque[i] += p.torque_i
                torque[j] += p.torque_j
    assert active > 10 and overlapping > 5  # random positions: many overlaps
    np.testing.assert_allclose(res.force_hydro, force, atol=1e-9 * np.abs(force).max())
    np.testing.assert_allclose(res.torque, torque, atol=1e-9 * np.abs(torque).max())
    R = resistance_matrix(pos, radii, box, model)
    ft = -(R @ np.column_stack([vel, omg]).ravel()).reshape(n, 6)
    np.testing.assert_allclose(ft[:, :3], force, atol=1e-9 * np.abs(force).max())
    np.testing.assert_allclose(ft[:, 3:], torque, atol=1e-9 * np.abs(torque).max())


# -- form="leading_singular" (LF_DEM's "tangential" lubrication) ----------------------------


def singular_scalars(model, lam, xi):
    """XA, YA, YB, YC (11 and 12) of the model's pair matrix at xi, in the table's scaling."""
    a1, a2 = 1.0, lam
    h = 0.5 * xi * (a1 + a2)
    r_ij = np.array([a1 + a2 + h, 0.0, 0.0])  # n = +x, from 2 to 1 (as test_pair_model_vs_table)
    zero = np.zeros(3)
    ii, ij = pair_lubrication(r_ij, a1, a2, zero, zero, zero, zero, model).blocks[:2]
    a6, b4, c8 = 6 * np.pi * a1, 4 * np.pi * a1**2, 8 * np.pi * a1**3
    return {"XA": (ii[0, 0] / a6, ij[0, 0] / a6), "YA": (ii[1, 1] / a6, ij[1, 1] / a6),
            "YB": (ii[5, 1] / b4, ij[5, 1] / b4), "YC": (ii[4, 4] / c8, ij[4, 4] / c8)}  # fmt: skip


@pytest.mark.parametrize("lam", [0.1, 1.0, 10.0])
@pytest.mark.parametrize("gamma", [0, 1])
def test_leading_singular_has_the_log_terms_of_the_exact_tables_and_only_1_over_xi(lam, gamma):
    # no shift (delta -> 0): the Y scalars must differ from the exact ones (Jeffrey-Onishi,
    # the reference table) by a constant plus O(xi ln 1/xi); X^A keeps only g1/xi, so it
    # differs by g2 ln(1/xi) + O(1) (the log term this form drops, as LF_DEM does)
    from reference import load_table, rows

    model = LubricationModel(h_min=1e-12, h_max=10.0, gap_scale="mean_radius",
                             form="leading_singular")  # fmt: skip
    r = rows(load_table(), lam, gamma=gamma, xi_max=0.02)
    xi, L = r["xi"], np.log(1 / r["xi"])
    got = {k: np.array([singular_scalars(model, lam, x)[k][gamma] for x in xi])
           for k in ("XA", "YA", "YB", "YC")}  # fmt: skip
    for name in ("YA", "YB", "YC"):
        resid = r[name] - got[name]
        slope = abs((r[name][1] - r[name][3]) / (L[1] - L[3]))
        ratio = np.abs(resid[1:] - resid[0]) / (xi[1:] * L[1:])
        assert np.all(ratio < 10.0 * max(slope, 0.01)), name
    # X^A: exactly +-g1/xi (11 and 12 differ in sign), and the exact table exceeds it by a
    # log term whose slope is the next coefficient of the exact expansion
    sign = 1.0 if gamma == 0 else -1.0
    np.testing.assert_allclose(got["XA"] * xi, sign * g1(lam), rtol=1e-6)  # h_min = 1e-12
    log_part = (r["XA"] - got["XA"])[1:] - (r["XA"] - got["XA"])[0]
    assert np.all(np.abs(log_part) <= 2.0 * abs(r["XA"][0]) * xi[0] * L[1:] + 1.0)


@pytest.mark.parametrize("a_j", [1.0, 1.4, 1e6])
@pytest.mark.parametrize("h", [-0.02, 0.0, 0.004, 0.3])
def test_leading_singular_is_the_unshifted_form_at_the_shifted_gap(a_j, h):
    # the regularisation shifts every resistance alike: R(h; delta) = R(max(h, 0) + h_min s; 0)
    # (the lever arms follow the true distance, so compare what they do not enter: the
    # force of a translation, and the pump torque of counter-rotating equal spheres)
    a_i = 1.0
    shifted = LubricationModel(h_min=1e-3, h_max=0.5, gap_scale="mean_radius",
                               form="leading_singular")  # fmt: skip
    bare = dataclasses.replace(shifted, h_min=1e-14)
    s = 0.5 * (a_i + a_j) if a_j < 1e4 else a_i
    h_eff = max(h, 0.0) + shifted.h_min * s
    v_i = np.random.default_rng(3).normal(size=3)
    got = pair_force(shifted, a_i, a_j, h, v_i)
    ref = pair_force(bare, a_i, a_j, h_eff, v_i)
    assert got.active and ref.active
    # (h = r - a - R loses about 1e-10 to round-off at R = 1e6)
    np.testing.assert_allclose(got.force_i, ref.force_i, rtol=1e-9 if a_j < 1e4 else 1e-7)
    if a_j == 1.0:
        w = np.array([0.2, 0.5, -0.1])
        got = pair_force(shifted, a_i, a_j, h, [0.0] * 3, w, -w)
        ref = pair_force(bare, a_i, a_j, h_eff, [0.0] * 3, w, -w)
        assert np.linalg.norm(got.torque_i) > 1e-2
        np.testing.assert_allclose(got.torque_i, ref.torque_i, rtol=1e-9)


def test_leading_singular_adds_the_pump_to_leading_order():
    # the rolling that leading_order ignores (see above) is resisted; sliding and squeeze
    # are those of leading_order
    a_i, a_j = 1.0, 0.5
    w_i = np.array([0.3, -0.2, 0.0])
    w_j = -(a_i / a_j) * w_i
    full = dataclasses.replace(LEADING, form="leading_singular")
    res = pair_force(full, a_i, a_j, 0.02, [0.0] * 3, w_i, w_j)
    assert np.linalg.norm(res.torque_i) > 1e-2
    for v in ([0.0, 0.0, -1.0], [1.0, 0.0, 0.0]):
        got = pair_force(full, a_i, a_j, 0.02, v)
        ref = pair_force(LEADING, a_i, a_j, 0.02, v)
        # the coupling R_c of unequal spheres adds a force from sliding-rolling only
        np.testing.assert_allclose(got.force_i, ref.force_i, rtol=1e-12, atol=1e-14)
