"""The overdamped solve's CG preconditioned by the squeeze network (squeeze_network.hpp).

Checked against what lies outside the solver: the squeeze couplings against the
resistance matrix's own ij blocks (B_ij n = -c n with c = |b|^2, the squeeze being the
axial eigenvalue of the block), the solution against a sparse direct solve, the
residual it reports against one computed here, and the engine's stress with the
squeeze-network CG against the same run with the direct solver.
"""

import dataclasses

import numpy as np
import pytest
import scipy.sparse
import scipy.sparse.linalg

from hoomd_confsusp import _core
from hoomd_confsusp.box import Box
from hoomd_confsusp.forces import SqueezeCouplings, resistance_matrix
from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.models import Overdamped, ShearCellSpec, SteadyShear
from hoomd_confsusp.neighbors import neighbor_pairs
from hoomd_confsusp.shear import ShearCell
from hoomd_confsusp.shear.solve import _block_jacobi, _operator, _squeeze_network_cg


def dense_suspension(kind="lees_edwards", n=300, seed=5):
    """Random bidisperse spheres at phi ~ 0.45 (many near and overlapping pairs)."""
    rng = np.random.default_rng(seed)
    rad = np.where(np.arange(n) % 2, 1.0, 1 / 1.4)
    L = float(np.cbrt(4 / 3 * np.pi * np.sum(rad**3) / 0.45))
    pos = rng.uniform(-L / 2, L / 2, (n, 3))
    if kind == "slab":
        pos[:, 1] *= 0.9
    box = Box(L, L, L, kind, strain=0.37, shear_rate=1.0)
    lub = LubricationModel()
    return pos, rad, box, lub, neighbor_pairs(pos, rad, box, lub)


def system(kind="lees_edwards", n=300, drag=1.0, seed=5):
    pos, rad, box, lub, pairs = dense_suspension(kind, n, seed)
    R, couplings = resistance_matrix(pos, rad, box, lub, pairs, self_drag=drag,
                                     squeeze_network=True)  # fmt: skip
    return R.tocsr(), couplings, np.random.default_rng(seed + 1).normal(size=R.shape[0])


@pytest.mark.parametrize("kind", ["lees_edwards", "slab"])
def test_couplings_are_the_squeeze_of_the_matrix_blocks(kind):
    pos, rad, box, lub, pairs = dense_suspension(kind)
    R, c = resistance_matrix(pos, rad, box, lub, pairs, squeeze_network=True)
    assert isinstance(c, SqueezeCouplings) and len(c.i) == len(c.j) == len(c.b) > 100
    assert np.array_equal(R.toarray(), resistance_matrix(pos, rad, box, lub, pairs).toarray())
    dense = R.toarray()
    pair_count = {}
    for i, j in zip(c.i, c.j, strict=True):
        pair_count[(i, j)] = pair_count.get((i, j), 0) + 1
    checked = 0
    for i, j, b in zip(c.i, c.j, c.b, strict=True):
        if pair_count[(i, j)] > 1:  # two periodic images of one pair share the block
            continue
        block = dense[6 * i : 6 * i + 3, 6 * j : 6 * j + 3]
        s = float(b @ b)
        n = b / np.sqrt(s)
        # the ij translational block is -(c n n^T + shear (I - n n^T)): n is its eigenvector
        np.testing.assert_allclose(block @ n, -s * n, rtol=1e-12, atol=1e-12 * s)
        assert s > 0
        checked += 1
    assert checked > 100
    # every lubricated mobile pair is listed: as many couplings as nonzero ij blocks
    blocks = {(r // 6, q // 6) for r, q in zip(*R.nonzero(), strict=True) if r // 6 < q // 6}
    assert {(min(i, j), max(i, j)) for i, j in zip(c.i, c.j, strict=True)} == blocks


@pytest.mark.parametrize("drag", [1.0, 0.01])
def test_solves_to_the_asked_residual(drag):
    A, c, b = system(drag=drag)
    exact = scipy.sparse.linalg.spsolve(A.tocsc(), b)
    for rtol in (1e-6, 1e-10):
        x, its, res, ok = _squeeze_network_cg(A, b, None, c, rtol)
        assert ok and its > 0
        true_res = np.linalg.norm(b - A @ x) / np.linalg.norm(b)
        np.testing.assert_allclose(res, true_res, rtol=1e-2, atol=1e-13)  # recursive vs true
        assert true_res <= rtol
        err = np.linalg.norm(x - exact) / np.linalg.norm(exact)
        assert err < 1e4 * rtol  # the error is the residual times (at most) the condition
    # warm start from the solution: no iteration
    x, its, res, ok = _squeeze_network_cg(A, b, exact, c, 1e-6)
    assert ok and its == 0
    # too few iterations: said, not hidden
    x, its, res, ok = _squeeze_network_cg(A, b, None, c, 1e-12, max_iter=1)
    assert not ok and its == 1 and res > 1e-12


def test_saves_most_of_block_jacobis_iterations():
    A, c, b = system(n=600)
    _, its, _, ok = _squeeze_network_cg(A, b, None, c, 1e-8)
    counted = [0]

    def count(_):
        counted[0] += 1

    _, info = scipy.sparse.linalg.cg(_operator(A), b, rtol=1e-8, maxiter=5000,
                                     M=_block_jacobi(A, len(b) // 6), callback=count)  # fmt: skip
    assert ok and info == 0
    assert its < counted[0] / 3, (its, counted[0])


def test_without_couplings_it_is_still_a_solver():
    # no couplings: the preconditioner is the exact inverse of the 6x6 diagonal blocks
    A, c, b = system(n=200)
    empty = SqueezeCouplings(c.i[:0], c.j[:0], c.b[:0])
    x, _, _, ok = _squeeze_network_cg(A, b, None, empty, 1e-9)
    assert ok and np.linalg.norm(b - A @ x) <= 1e-9 * np.linalg.norm(b)


def test_bad_input():
    A, c, b = system(n=50)
    B = A.tocsr()
    args = (B.indptr, B.indices, B.data)
    with pytest.raises(ValueError, match="one entry per row"):
        _core.squeeze_network_cg(*args, c.i, c.j, c.b, b[:-1], b, 1e-8, 10)
    with pytest.raises(ValueError, match="coupling_b"):
        _core.squeeze_network_cg(*args, c.i, c.j, c.b[:-1], b, b, 1e-8, 10)
    bad = c.i.copy()
    bad[0] = 50
    with pytest.raises(ValueError, match="coupling index"):
        _core.squeeze_network_cg(*args, bad, c.j, c.b, b, b, 1e-8, 10)
    singular = scipy.sparse.csr_matrix(
        (np.zeros(12), np.arange(12, dtype=np.int32), np.arange(13, dtype=np.int32)), (12, 12)
    )
    none = (c.i[:0], c.j[:0], c.b[:0])
    with pytest.raises(ValueError, match="singular"):
        _core.squeeze_network_cg(singular.indptr, singular.indices, singular.data, *none,
                                 np.ones(12), np.zeros(12), 1e-8, 10)  # fmt: skip


def test_engine_stress_matches_the_direct_solver():
    spec = ShearCellSpec(gap=4.0, phi=0.45, Lx=8.0, Lz=8.0,
                         protocol=SteadyShear(strain_total=0.02, analysed_strain=0.02),
                         integrator=Overdamped(2e-3, 2e-3, self_drag=1.0, solver="cg",
                                               tolerance=1e-10))  # fmt: skip
    runs = {}
    for solver in ("cg", "cholesky", "block_jacobi_cg"):
        s = dataclasses.replace(spec, integrator=dataclasses.replace(spec.integrator,
                                                                     solver=solver))  # fmt: skip
        sim = ShearCell(s)
        sim.advance(0.01)
        runs[solver] = (sim.positions.copy(), sim.nonaffine.copy())
    for solver in ("cholesky", "block_jacobi_cg"):
        np.testing.assert_allclose(runs["cg"][0], runs[solver][0], atol=1e-9)
        np.testing.assert_allclose(runs["cg"][1], runs[solver][1], atol=1e-6, rtol=1e-6)


def test_diagonal_blocks_added_in_place_match_a_sparse_sum():
    A, _, _ = system(n=120)
    rng = np.random.default_rng(2)
    blocks = rng.normal(size=(120, 6, 6))
    expected = (A + scipy.sparse.block_diag(list(blocks))).toarray()
    B = A.copy()
    _core.csr_add_diagonal_blocks(B.indptr, B.indices, B.data, blocks)
    np.testing.assert_allclose(B.toarray(), expected, rtol=1e-14, atol=1e-12)
    dense = A.toarray()
    want = np.stack([dense[6 * p : 6 * p + 6, 6 * p : 6 * p + 6] for p in range(120)])
    np.testing.assert_array_equal(_core.csr_diagonal_blocks(A.indptr, A.indices, A.data), want)
    sparse = scipy.sparse.csr_matrix(np.eye(12))  # diagonal blocks not all stored
    with pytest.raises(ValueError, match="every diagonal block"):
        _core.csr_add_diagonal_blocks(sparse.indptr, sparse.indices, sparse.data,
                                      np.zeros((2, 6, 6)))  # fmt: skip
    with pytest.raises(ValueError, match=r"\(n, 6, 6\)"):
        _core.csr_add_diagonal_blocks(B.indptr, B.indices, B.data, blocks[:-1])
    corrupt = B.indptr.copy()
    corrupt[1] = corrupt[-1] + 100  # a row reaching past the entries: refused, nothing read
    before = B.data.copy()
    with pytest.raises(ValueError, match="csr: indptr"):
        _core.csr_add_diagonal_blocks(corrupt, B.indices, B.data, blocks)
    np.testing.assert_array_equal(B.data, before)


def test_engine_system_is_lubrication_plus_walls_plus_drag():
    # the overdamped matrix the engine solves, against a sum built here from public pieces
    spec = ShearCellSpec(gap=4.0, phi=0.45, Lx=8.0, Lz=8.0,
                         integrator=Overdamped(self_drag=0.3, solver="cg"))  # fmt: skip
    sim = ShearCell(spec)
    sim.advance(0.005)
    t = sim.time
    A = sim._system(t)[0]
    box = sim.box_at(t)
    expected = resistance_matrix(sim.positions, sim.radii, box, sim.lub,
                                 sim._suspension_pairs(box))  # fmt: skip
    walls = 0
    for partners in sim._wall_partners(t):
        if partners is None:
            continue
        pairs, ppos, prad = partners.pairs, partners.positions, partners.radii
        full = resistance_matrix(np.vstack([sim.positions, ppos]),
                                 np.concatenate([sim.radii, prad]), box, sim.wall_lub,
                                 pairs).toarray()  # fmt: skip
        expected = expected + full[: 6 * sim.n, : 6 * sim.n]
        walls += 1
    assert walls == 2
    drag = np.column_stack([np.repeat(sim.drag_t[:, None], 3, 1),
                            np.repeat(sim.drag_r[:, None], 3, 1)]).ravel()  # fmt: skip
    expected = np.asarray(expected + np.diag(drag))
    np.testing.assert_allclose(A.toarray(), expected, rtol=1e-13, atol=1e-10)
