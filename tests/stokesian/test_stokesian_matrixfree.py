"""Matrix-free path with the direct reciprocal sum (``method="matrix_free_direct"``: far
field as an operator, GMRES with the near-field preconditioner) against the dense path:
eta and stresslets to 1e-6 relative. The default spectral-Ewald matrix-free path is
tested in test_stokesian_spectral_ewald.py."""

import numpy as np
from sd_configs import confined_three_spheres, random_spheres

from hoomd_confsusp.stokesian.rpy import Box
from hoomd_confsusp.stokesian.viscosity import (
    confined_viscosity,
    high_frequency_viscosity,
)


def test_stokesian_matrix_free_equals_dense_bulk():
    rng = np.random.default_rng(4)
    n, L = 14, 7.0
    a = rng.uniform(0.6, 1.0, n)
    box = Box.orthorhombic(L, L, L, xy_shift=0.9)
    x = random_spheres(n, L, a, box, rng)
    d = high_frequency_viscosity(x, a, box)
    m = high_frequency_viscosity(x, a, box, method="matrix_free_direct", tol=1e-10, rtol=1e-8)
    assert abs(m.eta - d.eta) < 1e-6 * d.eta
    assert np.abs(m.stresslets - d.stresslets).max() < 1e-6 * np.abs(d.stresslets).max()
    assert np.abs(m.velocities - d.velocities).max() < 1e-6
    assert m.info["iterations"] < 100


def test_stokesian_matrix_free_equals_dense_confined():
    x, a, box, xw, aw, top = confined_three_spheres()
    d = confined_viscosity(x, a, box, xw, aw, top)
    m = confined_viscosity(
        x, a, box, xw, aw, top, method="matrix_free_direct", tol=1e-10, rtol=1e-8
    )
    assert abs(m.eta_wall - d.eta_wall) < 1e-6 * d.eta_wall
    assert abs(m.eta_stresslet - d.eta_stresslet) < 1e-6 * d.eta_stresslet


def test_stokesian_sparse_near_field_equals_dense_with_images():
    # a sheared cell shorter than the lubrication range: the sparse assembly of the
    # matrix-free path and the dense one hold the same pairs, images and self-images
    from hoomd_confsusp.stokesian.matrixfree import lubrication_sparse
    from hoomd_confsusp.stokesian.resistance import lubrication_correction

    rng = np.random.default_rng(7)
    a = np.array([1.0, 0.6, 0.8])
    box = Box.orthorhombic(4.0, 4.4, 3.6, xy_shift=1.3)
    x = random_spheres(3, 3.6, a, box, rng, gap=0.05)
    dense, dinfo = lubrication_correction(x, a, box=box)
    sparse, sinfo = lubrication_sparse(x, a, box)
    # brute-force count of the pairs within s' < 4.5 over the lattice images (a sphere's
    # own image pair n, -n once)
    count = 0.0
    for i in range(3):
        for j in range(i, 3):
            for n in np.ndindex(5, 5, 5):
                r = np.linalg.norm(x[j] + (np.array(n) - 2) @ box.matrix - x[i])
                if r > 0 and 2 * r / (a[i] + a[j]) < 4.5:
                    count += 0.5 if i == j else 1.0
    assert dinfo["n_pairs"] == sinfo["n_pairs"] == count
    assert np.abs(sparse.toarray() - dense).max() <= 1e-12 * np.abs(dense).max()
    assert dinfo["n_self_image_pairs"] == 2
    assert np.allclose(dense, dense.T, rtol=0, atol=1e-12 * np.abs(dense).max())


def test_stokesian_gmres_non_convergence_is_a_named_error(monkeypatch):
    import pytest

    from hoomd_confsusp.stokesian import matrixfree

    x, a, box, xw, aw, top = confined_three_spheres()
    monkeypatch.setattr(matrixfree, "GMRES_MAXITER", 2)
    with pytest.raises(matrixfree.GMRESNotConverged, match="GMRES did not converge") as err:
        confined_viscosity(x, a, box, xw, aw, top, method="matrix_free", reuse_reference=False)
    assert err.value.iterations <= 2 and err.value.residual > err.value.rtol
