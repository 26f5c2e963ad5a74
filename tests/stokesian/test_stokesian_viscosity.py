"""High-frequency viscosity: Einstein limit, splitting independence, walls, bad input."""

import numpy as np
import pytest

from hoomd_confsusp.stokesian.rpy import Box
from hoomd_confsusp.stokesian.viscosity import (
    confined_viscosity,
    high_frequency_viscosity,
    wall_layers,
)


def _periodic_stresslet_coefficient(radius=40):
    """Independent O(phi^2) coefficient c of eta = 1 + 5/2 phi + c phi^2 (simple cubic).

    A sphere in a dilute periodic array feels the strain E' of its images' stresslets,
    S = (20/3) pi a^3 (E + E'), so eta - 1 = 5/2 phi (1 + E'_xy / E_xy) and
    E'_xy / E_xy = 5 phi t with the lattice sum t (unit lattice, S_xy = S_yx = 1) of the
    point-stresslet strain rate e'_xy = -(3 / 8 pi) ((x^2 + y^2) / r^5 - 10 x^2 y^2 / r^7),
    i.e. c = 25/2 t. Summed over a sphere of lattice points, plus 1/5: the mean
    disturbance strain of a spherical cluster, -n S / 5 (from the surface integral of
    the stresslet flow), which a periodic cell with the mean strain E does not have.
    Finite-size (Faxen, quadrupole) terms enter at O(phi^(8/3)). Brute force, no Ewald.
    """
    g = np.arange(-radius, radius + 1, dtype=float)
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    r2 = x * x + y * y + z * z
    m = (r2 > 0) & (r2 <= radius**2)
    x, y, r2 = x[m], y[m], r2[m]
    e = -(3 / (8 * np.pi)) * ((x * x + y * y) / r2**2.5 - 10 * x * x * y * y / r2**3.5)
    return 12.5 * (e.sum() + 0.2)


def test_single_sphere_einstein_limit_and_periodic_correction():
    # Einstein (1906): 1 + 5/2 phi; a simple cubic array adds c phi^2, c from the
    # stresslet lattice sum (computed independently, about -2.1445)
    coef, phis = [], []
    for L in (10.0, 16.0, 24.0):
        r = high_frequency_viscosity(np.ones((1, 3)), [1.0], Box.orthorhombic(L, L, L))
        phi = 4 * np.pi / 3 / L**3
        assert abs((r.eta - 1) / (2.5 * phi) - 1) < 1.2 * phi
        coef.append((r.eta - 1 - 2.5 * phi) / phi**2)
        phis.append(phi)
        # single sphere: Batchelor stresslet (20/3) pi a^3 E, moves affinely
        assert np.allclose(r.velocities[0], [1.0, 0, 0], atol=1e-12)
        assert np.allclose(r.angular_velocities[0], [0, 0, -0.5], atol=1e-12)
    # next order is phi^(2/3) relative: extrapolate c(L) = c + b phi^(2/3) from L = 16, 24
    p = np.array(phis[1:]) ** (2 / 3)
    b = (coef[1] - coef[2]) / (p[0] - p[1])
    c_extrapolated = coef[2] - b * p[1]
    c_lattice = _periodic_stresslet_coefficient()
    assert c_lattice == pytest.approx(-2.1445, abs=2e-3)
    assert c_extrapolated == pytest.approx(c_lattice, rel=5e-3)
    # and the L = 10 value follows the same two-term law within 1 %
    assert coef[0] == pytest.approx(c_extrapolated + b * phis[0] ** (2 / 3), rel=1e-2)


def test_viscosity_independent_of_ewald_parameter():
    L = 8.0
    box = Box.orthorhombic(L, L, L, xy_shift=1.3)
    x = np.array([[1, 1, 1], [3.05, 1.2, 1.1], [5.0, 4.0, 6.0]])
    etas = [high_frequency_viscosity(x, [1, 1, 0.5], box, xi=xi).eta for xi in (0.3, 0.6, 1.0)]
    assert np.ptp(etas) < 1e-8


def test_lubrication_only_option_and_ordering():
    L = 8.0
    box = Box.orthorhombic(L, L, L)
    x = np.array([[1, 1, 1], [1.0 + 2.01 / np.sqrt(2), 1 + 2.01 / np.sqrt(2), 1.0]])
    full = high_frequency_viscosity(x, [1, 1], box).eta
    lub = high_frequency_viscosity(x, [1, 1], box, far_field=False)
    nolub = high_frequency_viscosity(x, [1, 1], box, lubrication=False).eta
    assert full > nolub > 1.0
    assert np.isfinite(lub.eta)


def test_confined_estimators_agree():
    rng = np.random.default_rng(0)
    L, H = 5.0, 4.0
    xw, aw, top = wall_layers(L, L, 0.0, H, 0.5, spacing=1.0)
    box = Box.orthorhombic(L, H + 2.0, L)
    x = []
    while len(x) < 4:
        p = np.array([rng.uniform(0, L), rng.uniform(1.6, H - 1.6), rng.uniform(0, L)])
        if all(np.linalg.norm(box.wrap(p - q)) > 2.1 for q in x):
            x.append(p)
    r = confined_viscosity(np.array(x), np.ones(4), box, xw, aw, top, lubrication=False)
    assert r.eta_wall > 1.2
    assert abs(r.eta_wall - r.eta_stresslet) < 0.01 * r.eta_wall


def test_bad_input():
    box = Box.orthorhombic(5, 5, 5)
    with pytest.raises(ValueError, match="radii"):
        high_frequency_viscosity(np.zeros((2, 3)), None, box)
    with pytest.raises(ValueError, match="shape"):
        high_frequency_viscosity(np.zeros((2, 2)), [1, 1], box)
    with pytest.raises(ValueError, match="positive"):
        high_frequency_viscosity(np.zeros((1, 3)), [-1.0], box)
    with pytest.raises(ValueError, match="periodic box"):
        high_frequency_viscosity(np.zeros((1, 3)), [1.0], None)


def test_stokesian_overlapping_spheres_refused_with_report():
    # deep overlaps make the far-field grand mobility indefinite: a clear error, not garbage
    box = Box.orthorhombic(6, 6, 6)
    x = np.array([[1.0, 1.0, 1.0], [1.3, 1.0, 1.0], [1.0, 1.3, 1.0], [1.15, 1.15, 1.25]])
    with pytest.raises(np.linalg.LinAlgError, match="overlapping pairs"):
        high_frequency_viscosity(x, np.ones(4), box)


def _slab_case(x):
    L, H = 6.0, 4.0
    box = Box.orthorhombic(L, 3 * H, L)
    xw, aw, top = wall_layers(L, L, 0.0, H, 0.5, spacing=1.0)
    return np.asarray(x, float), box, xw, aw, top


def test_zero_net_wall_force_option():
    # spheres crowded near the bottom wall: prescribing both wall velocities leaves a
    # net force on the fluid (balanced by a periodic pressure gradient); the option
    # removes it with a common wall translation
    x, box, xw, aw, top = _slab_case([[1.0, 1.3, 1.0], [3.2, 1.4, 2.0], [1.5, 1.35, 4.0]])
    a = np.full(3, 0.7)
    plain = confined_viscosity(x, a, box, xw, aw, top, reuse_reference=False)
    bal = confined_viscosity(
        x, a, box, xw, aw, top, reuse_reference=False, zero_net_wall_force=True
    )
    scale = np.abs(plain.wall_forces[:, 0]).sum()
    assert abs(plain.info["net_wall_force"][0]) > 1e-3 * scale
    assert np.all(np.abs(bal.info["net_wall_force"]) < 1e-9 * scale)
    ftop, fbot = bal.wall_forces[top, 0].sum(), bal.wall_forces[~top, 0].sum()
    assert ftop == pytest.approx(-fbot, rel=1e-9)
    assert bal.eta_wall == pytest.approx(plain.eta_wall, rel=0.05)
    assert abs(bal.info["common_wall_velocity"][0]) > 0
    # the matrix-free path solves the same extra right-hand sides on its operator
    mf = confined_viscosity(
        x, a, box, xw, aw, top, reuse_reference=False, zero_net_wall_force=True,
        method="matrix_free", tol=1e-8, rtol=1e-8,
    )  # fmt: skip
    assert mf.eta_wall == pytest.approx(bal.eta_wall, rel=1e-6)
    assert mf.info["common_wall_velocity"] == pytest.approx(
        bal.info["common_wall_velocity"], rel=1e-5, abs=1e-9
    )


def test_zero_net_wall_force_is_idle_for_a_point_symmetric_slab():
    # inversion through the slab centre, r -> (L, H, L) - r, maps the slab and the shear
    # flow onto themselves and reverses every force: the net wall force vanishes by
    # symmetry, so the option changes nothing
    L, H = 6.0, 4.0
    p = np.array([[1.0, 1.3, 1.0], [2.0, 1.5, 3.5]])
    q = np.array([L, H, L]) - p
    x, box, xw, aw, top = _slab_case(np.concatenate([p, q]))
    a = np.full(4, 0.6)
    plain = confined_viscosity(x, a, box, xw, aw, top, reuse_reference=False)
    bal = confined_viscosity(
        x, a, box, xw, aw, top, reuse_reference=False, zero_net_wall_force=True
    )
    assert np.abs(bal.info["common_wall_velocity"]).max() < 1e-8
    assert bal.eta_wall == pytest.approx(plain.eta_wall, rel=1e-8)
    assert bal.eta_stresslet == pytest.approx(plain.eta_stresslet, rel=1e-8)


def _refusal(x, a, box, method):
    """The error message of a refused configuration, or the viscosity if accepted."""
    try:
        kw = {"tol": 1e-8} if method != "dense" else {}
        return high_frequency_viscosity(x, a, box, method=method, **kw).eta
    except np.linalg.LinAlgError as err:
        assert isinstance(err, ValueError)
        return str(err)


def test_stokesian_matrix_free_refuses_overlaps_as_dense_does():
    # issue 13 item 5: two spheres of radius 1 at r = 1.5 made the matrix-free path
    # return eta below the solvent's (0.40 here) while the dense path refused them
    box = Box.orthorhombic(6, 6, 6)
    for r, refused in ((1.5, True), (1.2, True), (1.9, False)):
        x = np.array([[1.0, 1.0, 1.0], [1.0 + r, 1.0, 1.0]])
        dense, free = (
            _refusal(x, np.ones(2), box, "dense"),
            _refusal(x, np.ones(2), box, "matrix_free"),
        )
        assert isinstance(dense, str) == refused
        if refused:
            assert free == dense and "overlapping pairs" in dense
        else:
            assert free == pytest.approx(dense, rel=1e-6) and dense > 1.0
    # compressed random packings (one pair overlaps by 14 %, 11 %, ...): the two paths
    # refuse the same ones; the independent criterion is the Cholesky factorisation of
    # the whole periodic grand mobility
    from hoomd_confsusp.packing import box_for_volume_fraction, random_packing
    from hoomd_confsusp.stokesian.rpy import RPYMobility

    rad = np.ones(20)
    pbox = box_for_volume_fraction(rad, 0.58, None)
    x0 = random_packing(rad, pbox, seed=5).positions
    outcomes = []
    for shrink in (0.86, 0.89, 0.95):
        L = pbox.Lx * shrink
        x, cell = x0 * shrink, Box.orthorhombic(L, L, L)
        dense, free = _refusal(x, rad, cell, "dense"), _refusal(x, rad, cell, "matrix_free")
        try:
            np.linalg.cholesky(RPYMobility(x, rad, cell).dense())
            positive_definite = True
        except np.linalg.LinAlgError:
            positive_definite = False
        assert isinstance(dense, str) == (not positive_definite)
        if isinstance(dense, str):
            assert free == dense
        else:
            assert free == pytest.approx(dense, rel=1e-5)
        outcomes.append(positive_definite)
    assert outcomes == [False, True, True]
    from hoomd_confsusp.stokesian.checks import OverlapError

    x = np.array([[1.0, 1.0, 1.0], [2.5, 1.0, 1.0]])
    for method in ("dense", "matrix_free"):
        with pytest.raises(OverlapError, match="overlapping pairs"):
            high_frequency_viscosity(x, np.ones(2), box, method=method)


def _replicate(x, box, m=2):
    """m x m x m copies of a cell (a periodic image lattice unchanged)."""
    g = np.arange(m)
    ints = np.array(np.meshgrid(g, g, g, indexing="ij")).reshape(3, -1).T
    shifts = ints @ box.matrix
    big = Box(m * box.matrix)
    return (x[None] + shifts[:, None]).reshape(-1, 3), big


@pytest.mark.parametrize("method", ["dense", "matrix_free"])
def test_stokesian_near_field_includes_periodic_images(method):
    # issue 13 item 5: boxes shorter than the lubrication range (s' < 4.5: 9a for equal
    # spheres) must include every image within range, a sphere's own images too. The
    # reference is independent of the image bookkeeping: the same periodic suspension
    # described by a 2 x 2 x 2 replicated cell (8 times the spheres, the same images)
    # has the same viscosity. Before: one sphere in L = 2.5 gave 1.6871, 3 % below the
    # replicated cell's 1.7091, itself below the converged 1.7412 (4 x 4 x 4)
    kw = {"tol": 1e-8} if method != "dense" else {}
    one = np.array([[0.3, 0.2, 0.1]])
    for L, m in ((2.5, 2), (2.5, 4), (3.2, 2), (6.0, 2)):
        box = Box.orthorhombic(L, L, L)
        base = high_frequency_viscosity(one, [1.0], box, method=method, **kw)
        xr, big = _replicate(one, box, m)
        rep = high_frequency_viscosity(xr, np.ones(len(xr)), big, method=method, **kw)
        assert base.eta == pytest.approx(rep.eta, rel=1e-7, abs=0)
        if L < 4.5:
            assert base.info["lubrication"]["n_self_image_pairs"] >= 3
    # three spheres of two sizes in a sheared (Lees-Edwards) cell of edge 4.3
    rng = np.random.default_rng(11)
    a = np.array([1.0, 0.7, 0.8])
    box = Box.orthorhombic(4.3, 4.3, 4.3, xy_shift=1.1)
    from sd_configs import random_spheres

    x = random_spheres(3, 4.3, a, box, rng, gap=0.05)
    base = high_frequency_viscosity(x, a, box, method=method, **kw)
    xr, big = _replicate(x, box)
    rep = high_frequency_viscosity(xr, np.tile(a, 8), big, method=method, **kw)
    assert base.eta == pytest.approx(rep.eta, rel=1e-7, abs=0)
    assert base.eta > 1.2


def test_stokesian_bad_box_and_particles_name_the_argument():
    # issue 13 item 5: L <= 0, NaN box, N = 0, non-positive radii
    x = np.ones((1, 3))
    for lengths in ((0.0, 5, 5), (-5.0, 5, 5), (5, np.nan, 5), (5, 5, np.inf)):
        with pytest.raises(ValueError, match=r"box\.L[xyz]"):
            Box.orthorhombic(*lengths)
    with pytest.raises(ValueError, match="box"):
        Box(np.array([[5.0, 0, 0], [5.0, 0, 0], [0, 0, 5.0]]))
    box = Box.orthorhombic(5, 5, 5)
    for method in ("dense", "matrix_free"):
        with pytest.raises(ValueError, match=r"positions: no particles \(N = 0\)"):
            high_frequency_viscosity(np.zeros((0, 3)), np.zeros(0), box, method=method)
        with pytest.raises(ValueError, match="radii: entry 1 is .*every radius must be positive"):
            high_frequency_viscosity(np.ones((2, 3)) * [[1], [3]], [1.0, 0.0], box,
                                     method=method)  # fmt: skip
        with pytest.raises(ValueError, match="positions: row 0"):
            high_frequency_viscosity(np.full((1, 3), np.nan), [1.0], box, method=method)
        with pytest.raises(ValueError, match="gammadot"):
            high_frequency_viscosity(x, [1.0], box, gammadot=0.0, method=method)
        with pytest.raises(ValueError, match="xi_min"):
            high_frequency_viscosity(x, [1.0], box, xi_min=0.0, method=method)
    xw, aw, top = wall_layers(5, 5, 0.0, 4.0, 0.5, spacing=1.0)
    cell = Box.orthorhombic(5, 6, 5)
    centre = np.array([[2.5, 2.0, 2.5]])
    with pytest.raises(ValueError, match="positions: no particles"):
        confined_viscosity(np.zeros((0, 3)), np.zeros(0), cell, xw, aw, top)
    with pytest.raises(ValueError, match="wall_radii: entry 0"):
        confined_viscosity(centre, [1.0], cell, xw, -aw, top)
    with pytest.raises(ValueError, match="wall_is_top"):
        confined_viscosity(centre, [1.0], cell, xw, aw, np.ones(len(xw), bool))
