"""Spectral-Ewald (gridded) reciprocal part and the matrix-free path built on it.

The gridded reciprocal operator must reproduce the direct wavevector sum of
:meth:`RPYMobility.recip_factors` to a tolerance set by its window accuracy, be exactly
symmetric, and give the dense path's viscosities and stresslets to 1e-6 relative
(bulk polydisperse Lees-Edwards cell and the confined wall-particle problem),
independent of the Ewald splitting parameter.
"""

import numpy as np
import pytest
from sd_configs import confined_three_spheres, random_spheres

from hoomd_confsusp.stokesian.matrixfree import RPYOperator, default_xi_spectral
from hoomd_confsusp.stokesian.rpy import Box, RPYMobility
from hoomd_confsusp.stokesian.spectral_ewald import SpectralEwaldReciprocal, window_parameters
from hoomd_confsusp.stokesian.viscosity import (
    confined_viscosity,
    high_frequency_viscosity,
)


def _direct_recip(mob):
    n = mob.n
    m = np.zeros((11 * n, 11 * n))
    for wr, wi in mob.recip_factors():
        m += wr @ wr.T + wi @ wi.T
    return m


@pytest.fixture(scope="module")
def sheared_cell():
    rng = np.random.default_rng(0)
    n = 24
    box = Box.orthorhombic(8.0, 7.0, 9.0, xy_shift=2.3)  # triclinic (Lees-Edwards) cell
    x = rng.uniform(0, 1, (n, 3)) @ box.matrix
    a = rng.uniform(0.5, 1.0, n)
    return x, a, box


@pytest.mark.parametrize("window_tol", [1e-6, 1e-8])
def test_stokesian_gridded_reciprocal_equals_direct_sum(sheared_cell, window_tol):
    # error of the gridded reciprocal product relative to the full mobility product:
    # measured 2e-7 (window_tol 1e-6) and 1e-8 (1e-8) at xi a_max = 0.7; asserted 10 x tol
    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.7, tol=1e-8)
    direct = _direct_recip(mob)
    full = mob.dense()
    se = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, window_tol=window_tol)
    f = np.random.default_rng(1).standard_normal((11 * mob.n, 3))
    err = np.abs(se.matvec(f) - direct @ f).max()
    assert err < 10 * window_tol * np.abs(full @ f).max()
    # relative to the reciprocal part itself, per coupling family (U, Omega, E rows)
    assert err < 100 * window_tol * np.abs(direct @ f).max()


def test_stokesian_gridded_reciprocal_exactly_symmetric(sheared_cell):
    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.9, tol=1e-6)
    se = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut)
    rng = np.random.default_rng(2)
    f, g = rng.standard_normal((2, 11 * mob.n))
    lhs, rhs = f @ se.matvec(g), g @ se.matvec(f)
    assert abs(lhs - rhs) < 1e-12 * abs(lhs)
    assert f @ se.matvec(f) > 0  # positive semi-definite, like the direct sum


def test_stokesian_gridded_reciprocal_independent_of_particle_order(sheared_cell):
    # the windows are stored in grid order (for cache locality); relabelling the
    # particles must permute the product and change nothing else (beyond round-off)
    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.8, tol=1e-6)
    se = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut)
    assert not np.array_equal(se._order, np.arange(len(a)))  # the sort does something
    perm = np.random.default_rng(5).permutation(len(a))
    sp_ = SpectralEwaldReciprocal(x[perm], a[perm], box, mob.xi, mob.k_cut)
    f = np.random.default_rng(6).standard_normal((len(a), 11))
    ref = se.matvec(f.ravel()).reshape(-1, 11)[perm]
    got = sp_.matvec(f[perm].ravel()).reshape(-1, 11)
    assert np.abs(got - ref).max() < 1e-12 * np.abs(ref).max()


def test_stokesian_spectral_operator_equals_direct_operator(sheared_cell):
    x, a, box = sheared_cell
    spec = RPYOperator(x, a, box, xi=0.8, tol=1e-8)
    direct = RPYOperator(x, a, box, xi=0.8, tol=1e-8, reciprocal="direct")
    f = np.random.default_rng(3).standard_normal(11 * len(a))
    ref = direct.matvec(f)
    assert np.abs(spec.matvec(f) - ref).max() < 1e-7 * np.abs(ref).max()
    info = spec.info()
    assert info["reciprocal"] == "spectral" and info["window_support"] >= 4


@pytest.fixture(scope="module")
def bulk_case():
    rng = np.random.default_rng(4)
    n, L = 14, 7.0
    a = rng.uniform(0.6, 1.0, n)
    box = Box.orthorhombic(L, L, L, xy_shift=0.9)
    x = random_spheres(n, L, a, box, rng)
    dense = high_frequency_viscosity(x, a, box)
    return x, a, box, dense


def test_stokesian_spectral_matrix_free_equals_dense_bulk(bulk_case):
    x, a, box, d = bulk_case
    m = high_frequency_viscosity(x, a, box, method="matrix_free", tol=1e-6, rtol=1e-8)
    assert m.info["reciprocal"] == "spectral"
    assert abs(m.eta - d.eta) < 1e-6 * d.eta
    assert np.abs(m.stresslets - d.stresslets).max() < 1e-6 * np.abs(d.stresslets).max()
    assert np.abs(m.velocities - d.velocities).max() < 1e-6


def test_stokesian_spectral_default_tolerances_within_1e_4_of_dense(bulk_case):
    # the default Ewald tol 1e-4 trades 1e-6 for 1e-4 in eta at two thirds of the
    # cost; measured 4e-7 here, 1e-5 at N = 200, phi = 0.52, 9e-5 for the confined case
    x, a, box, d = bulk_case
    m = high_frequency_viscosity(x, a, box, method="matrix_free")
    assert m.info["tol"] == 1e-4 and m.info["rtol"] == 1e-8  # recorded, not None
    tight = high_frequency_viscosity(x, a, box, method="matrix_free", tol=1e-6)
    assert m.info["window_points"] < 0.5 * tight.info["window_points"]
    assert abs(m.eta - d.eta) < 1e-4 * d.eta
    assert np.abs(m.stresslets - d.stresslets).max() < 1e-4 * np.abs(d.stresslets).max()
    xc, ac, boxc, xw, aw, top = confined_three_spheres()
    dc = confined_viscosity(xc, ac, boxc, xw, aw, top)
    mc = confined_viscosity(xc, ac, boxc, xw, aw, top, method="matrix_free", reuse_reference=False)
    assert abs(mc.eta_wall - dc.eta_wall) < 2e-4 * dc.eta_wall
    assert abs(mc.eta_stresslet - dc.eta_stresslet) < 2e-4 * dc.eta_stresslet


@pytest.mark.parametrize(
    ("tol", "xis", "bound"), [(1e-6, (0.6, 0.8, 1.0), 1e-6), (1e-8, (0.6, 0.9, 1.2), 1e-7)]
)
def test_stokesian_spectral_viscosity_independent_of_xi(bulk_case, tol, xis, bound):
    # the window error grows with xi a (finer grid, larger Faxen terms): at the default
    # tol = 1e-6, xi a_max <= 1 keeps eta within 1e-6; tol = 1e-8 reaches 1e-7 up to 1.2
    x, a, box, d = bulk_case
    etas = [
        high_frequency_viscosity(x, a, box, method="matrix_free", xi=xi, tol=tol, rtol=1e-8).eta
        for xi in xis
    ]
    assert np.ptp(etas) < bound * d.eta
    assert abs(np.mean(etas) - d.eta) < bound * d.eta


def test_stokesian_spectral_matrix_free_equals_dense_confined():
    x, a, box, xw, aw, top = confined_three_spheres()
    d = confined_viscosity(x, a, box, xw, aw, top)
    # the wall-force estimator is a difference of large wall forces: tol 1e-8 gives 1e-8
    # (measured), 1e-6 gives 1.2e-6 here and the default 1e-4 9e-5
    kw = dict(method="matrix_free", tol=1e-8, rtol=1e-8)
    m = confined_viscosity(x, a, box, xw, aw, top, reuse_reference=False, **kw)
    assert m.info["ewald_xi"] <= 0.8
    assert abs(m.eta_wall - d.eta_wall) < 1e-6 * d.eta_wall
    assert abs(m.eta_stresslet - d.eta_stresslet) < 1e-6 * d.eta_stresslet
    assert np.abs(m.stresslets - d.stresslets).max() < 1e-6 * np.abs(d.stresslets).max()
    # the walls-only reference is reused for the same walls and parameters
    m2 = confined_viscosity(x, a, box, xw, aw, top, **kw)
    m3 = confined_viscosity(x, a, box, xw, aw, top, **kw)
    assert m3.info["reference_reused"]
    assert abs(m3.eta_wall - m2.eta_wall) < 1e-12 * m2.eta_wall


def test_stokesian_default_xi_gives_short_cutoff():
    # N/V of the seed's slab: r_c about 3 mean spacings, a few radii
    xi = default_xi_spectral(2800, 40.0 * 21.0 * 40.0, tol=1e-6)
    r_cut = 5.2 / xi
    assert 5.0 < r_cut < 8.0


def test_stokesian_window_parameters():
    sigma, support, radius = window_parameters(1e-6)
    assert abs(sigma - 1.183) < 1e-3 and abs(radius - 7.0) < 0.05 and support == 15
    assert window_parameters(1e-6, width_factor=1.0)[1] < support


def test_stokesian_spherical_window_fewer_points_same_accuracy(sheared_cell):
    # the default window (sphere R = 7 grid spacings) keeps ~35 % fewer grid points than
    # the 13^3 cube cut at window_tol and is at least as accurate against the direct sum
    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.8, tol=1e-6)
    direct = _direct_recip(mob)
    f = np.random.default_rng(7).standard_normal((11 * mob.n, 2))
    ref = direct @ f
    full = np.abs(mob.dense() @ f).max()
    sphere = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut)
    cube = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, support=13)
    assert cube.window_points == 13**3
    assert sphere.window_points < 0.7 * cube.window_points
    err_sphere = np.abs(sphere.matvec(f) - ref).max() / full
    err_cube = np.abs(cube.matvec(f) - ref).max() / full
    assert err_sphere < 1.2 * err_cube and err_sphere < 2e-6


def test_stokesian_spectral_bad_input(sheared_cell):
    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.9, tol=1e-6)
    with pytest.raises(ValueError, match="cannot resolve k_cut"):
        SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, grid=(8, 8, 8))
    with pytest.raises(ValueError, match="exceeds the grid"):
        SpectralEwaldReciprocal(x, a, box, mob.xi, 2.0, support=20, grid=(16, 16, 16))
    with pytest.raises(ValueError, match="at least 2"):
        SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, support=1)
    with pytest.raises(ValueError, match="window_tol"):
        SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, window_tol=2.0)
    with pytest.raises(ValueError, match="three sizes"):
        SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, grid=(64, 64))
    with pytest.raises(ValueError, match="kernel must be"):
        SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, kernel="gpu")
    with pytest.raises(ValueError, match="reciprocal must be"):
        RPYOperator(x, a, box, reciprocal="pme")
    with pytest.raises(ValueError, match="method must be"):
        high_frequency_viscosity(x, a, box, method="fast")


@pytest.mark.parametrize(
    "options",
    [{}, {"support": 13}, {"window_tol": 1e-8}, {"window_tol": 1e-4, "grid": (25, 21, 27)}],
)
def test_stokesian_compiled_windows_equal_the_sparse_window_matrix(sheared_cell, options):
    # the windows evaluated on the fly in C++ (gaussian_window.hpp) against the stored
    # sparse window matrix built in numpy: an independent implementation of the same
    # operator; the triclinic cell, odd grids and the cube support wrap windows around
    # the cell's faces
    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.8, tol=1e-6)
    compiled = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, **options)
    sparse = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut, kernel="sparse", **options)
    assert compiled.window_points == sparse.window_points
    f = np.random.default_rng(8).standard_normal((11 * mob.n, 2))
    ref = sparse.matvec(f)
    assert np.abs(compiled.matvec(f) - ref).max() < 1e-13 * np.abs(ref).max()
    assert compiled.memory_bytes < sparse.memory_bytes


def test_stokesian_window_spread_and_gather_are_adjoint(sheared_cell):
    # <spread(c), field> = <c, gather(field)> for any coefficients and field: the two
    # compiled loops are exact transposes (what keeps the operator symmetric)
    from hoomd_confsusp import _core

    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.8, tol=1e-6)
    se = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut)
    u, grid, *rest = se._window_args()
    rng = np.random.default_rng(9)
    c = rng.standard_normal((se.n, 4, 6))
    field = rng.standard_normal((*se.grid, 6))
    lhs = np.vdot(_core.gaussian_window_spread(u, c, grid, *rest), field)
    rhs = np.vdot(c, _core.gaussian_window_gather(u, field, grid, *rest))
    assert abs(lhs - rhs) < 1e-12 * abs(lhs)
    # a particle's window holds its weight: sum_g w = (2 pi sigma^2)^(3/2) up to the
    # truncation (window_tol / 40 at the sphere's edge) for the value basis
    one = np.zeros((se.n, 4, 6))
    one[:, 0, 0] = 1.0
    mass = _core.gaussian_window_spread(u, one, grid, *rest)[..., 0].sum() / se.n
    assert mass == pytest.approx((2 * np.pi * se.sigma**2) ** 1.5, rel=1e-5)


def test_stokesian_window_kernels_refuse_bad_input(sheared_cell):
    from hoomd_confsusp import _core

    x, a, box = sheared_cell
    mob = RPYMobility(x, a, box, xi=0.8, tol=1e-6)
    se = SpectralEwaldReciprocal(x, a, box, mob.xi, mob.k_cut)
    u, grid, sigma, radius, support, cd = se._window_args()
    c = np.zeros((se.n, 4, 6))
    bad_u = u.copy()
    bad_u[0, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        _core.gaussian_window_spread(bad_u, c, grid, sigma, radius, support, cd)
    far_u = u.copy()
    far_u[0, 0] = 1e300  # would overflow the window's grid indices
    with pytest.raises(ValueError, match="within the grid"):
        _core.gaussian_window_gather(far_u, np.zeros((*se.grid, 6)), grid, sigma, radius,
                                     support, cd)  # fmt: skip
    with pytest.raises(ValueError, match="coeff"):
        _core.gaussian_window_spread(u, c[:, :3], grid, sigma, radius, support, cd)
    with pytest.raises(ValueError, match="exceeds the grid"):
        _core.gaussian_window_spread(u, c, grid, sigma, radius, int(grid.min()) + 1, cd)
    with pytest.raises(ValueError, match="sigma"):
        _core.gaussian_window_gather(u, np.zeros((*se.grid, 6)), grid, 0.0, radius, support, cd)
    with pytest.raises(ValueError, match="field"):
        _core.gaussian_window_gather(u, np.zeros((*se.grid, 5)), grid, sigma, radius, support, cd)
    with pytest.raises(ValueError, match="field"):
        _core.reciprocal_multiply(np.zeros(10), *se._flat_multiplier)
