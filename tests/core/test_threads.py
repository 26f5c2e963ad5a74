"""The thread setting, and compiled loops whose results do not depend on the thread count.

Each loop gives every output value to one thread, which sums in the order of the serial
loop (plugin_src/core/parallel.hpp), so 1, 2 and 3 threads give the same bits.
"""

import multiprocessing

import numpy as np
import pytest
import scipy.sparse

import hoomd_confsusp
from hoomd_confsusp import _core, threads
from hoomd_confsusp.box import Box
from hoomd_confsusp.forces import compute_forces, resistance_matrix
from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.neighbors import neighbor_pairs
from hoomd_confsusp.shear.solve import _block_jacobi, _operator

COUNTS = (1, 2, 3)


def test_setting_and_its_default(monkeypatch):
    hoomd_confsusp.set_num_threads(3)
    assert hoomd_confsusp.get_num_threads() == 3
    with hoomd_confsusp.num_threads(2) as n:
        assert n == 2 and hoomd_confsusp.get_num_threads() == 2
    assert hoomd_confsusp.get_num_threads() == 3
    with hoomd_confsusp.num_threads(None) as n:
        assert n == 3
    for bad in (0, -1, 1.5, "2", True):
        with pytest.raises(ValueError, match="threads"):
            hoomd_confsusp.set_num_threads(bad)
    hoomd_confsusp.set_num_threads(np.int64(2))
    assert hoomd_confsusp.get_num_threads() == 2
    monkeypatch.setenv("OMP_NUM_THREADS", "5")
    assert threads.default_num_threads() == 5
    monkeypatch.setenv("OMP_NUM_THREADS", "4,2")  # OpenMP's nested list: the first level
    assert threads.default_num_threads() == 4
    monkeypatch.delenv("OMP_NUM_THREADS")
    assert threads.default_num_threads() == threads.available_cores() >= 1
    hoomd_confsusp.set_num_threads(None)
    assert hoomd_confsusp.get_num_threads() == threads.available_cores()
    monkeypatch.setenv("OMP_NUM_THREADS", "many")
    with pytest.warns(RuntimeWarning, match="OMP_NUM_THREADS"):
        assert threads.default_num_threads() == threads.available_cores()


def configuration(kind, n=2500, poly=False, seed=3):
    """Random spheres at phi ~ 0.45 with many lubricated and touching pairs."""
    rng = np.random.default_rng(seed)
    rad = rng.uniform(0.8, 1.2, n) if poly else np.where(np.arange(n) % 2, 1.0, 1 / 1.4)
    L = float(np.cbrt(4 / 3 * np.pi * np.sum(rad**3) / 0.45))
    pos = rng.uniform(-L / 2, L / 2, (n, 3))
    if kind == "slab":
        pos[:, 1] *= 0.9
    box = Box(L, L, L, kind, strain=0.37, shear_rate=1.0)
    vel, omg = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    return pos, rad, box, vel, omg


def evaluate(kind, poly, t):
    pos, rad, box, vel, omg = configuration(kind, poly=poly)
    lub = LubricationModel(h_max=0.3)
    with hoomd_confsusp.num_threads(t):
        pairs = neighbor_pairs(pos, rad, box, lub, skin=0.1)
        f = compute_forces(pos, rad, box, vel, omg, lub, pairs=pairs)
        R = resistance_matrix(pos, rad, box, lub, pairs, self_drag=0.5)
        mobile = np.arange(len(rad)) % 7 != 0  # some prescribed (wall-like) particles
        Rm = resistance_matrix(pos, rad, box, lub, pairs, mobile=mobile)
    return {
        "i": pairs[0], "j": pairs[1], "force_hydro": f.force_hydro,
        "force_contact": f.force_contact, "torque": f.torque, "stress": f.stress,
        "virial_hydro": f.virial_hydro, "virial_contact": f.virial_contact,
        "counts": np.array([f.n_lubricated, f.n_contacts, f.overlap_mean, f.overlap_max]),
        "R_indptr": R.indptr, "R_indices": R.indices, "R_data": R.data,
        "Rm_indptr": Rm.indptr, "Rm_indices": Rm.indices, "Rm_data": Rm.data,
    }  # fmt: skip


@pytest.mark.parametrize("kind", ["lees_edwards", "slab"])
@pytest.mark.parametrize("poly", [False, True], ids=["species", "polydisperse"])
def test_pairs_forces_stress_and_matrix_do_not_depend_on_threads(kind, poly):
    runs = [evaluate(kind, poly, t) for t in COUNTS]
    ref = runs[0]
    # enough work for every loop to be cut into blocks on threads
    assert len(ref["i"]) > 4000 and ref["counts"][0] > 1000 and ref["counts"][1] > 100
    for other in runs[1:]:
        for key, value in ref.items():
            np.testing.assert_array_equal(other[key], value, err_msg=key)


def test_matrix_assembly_sums_a_pair_met_twice():
    # a box barely two cut-offs wide: some pairs are listed through two images, whose
    # blocks land on the same matrix entries and are summed
    rng = np.random.default_rng(0)
    pos = rng.uniform(-1.7, 1.7, (6, 3))
    rad = np.full(6, 0.5)
    box = Box(3.4, 3.4, 3.4, "lees_edwards", strain=0.2)
    lub = LubricationModel(h_max=0.5)
    pi, pj = neighbor_pairs(pos, rad, box, lub)
    pairs = (np.concatenate([pi, pi]), np.concatenate([pj, pj]))
    once = resistance_matrix(pos, rad, box, lub, (pi, pj), self_drag=1.0)
    twice = resistance_matrix(pos, rad, box, lub, pairs, self_drag=1.0)
    drag = resistance_matrix(pos, rad, box, lub, (pi[:0], pj[:0]), self_drag=1.0)
    np.testing.assert_allclose((twice - drag).toarray(), 2 * (once - drag).toarray(),
                               rtol=1e-14, atol=1e-14 * abs(once).max())  # fmt: skip
    assert twice.nnz == once.nnz  # duplicates merged, not stored twice


def test_conjugate_gradient_products():
    pos, rad, box, _, _ = configuration("lees_edwards", n=1200)
    R = resistance_matrix(pos, rad, box, LubricationModel(h_max=0.3), self_drag=1.0)
    x = np.random.default_rng(1).normal(size=R.shape[0])
    for t in COUNTS:
        with hoomd_confsusp.num_threads(t):
            # the same sums in the same order as scipy's own product
            np.testing.assert_array_equal(_operator(R) @ x, R @ x)
            y = _block_jacobi(R, len(rad)) @ x
            if t == 1:
                y1 = y
            np.testing.assert_array_equal(y, y1)
    blocks = np.array([R[6 * k : 6 * k + 6, 6 * k : 6 * k + 6].toarray() for k in range(len(rad))])
    expect = np.einsum("kij,kj->ki", np.linalg.inv(blocks), x.reshape(-1, 6)).ravel()
    np.testing.assert_allclose(y1, expect, rtol=1e-12, atol=1e-14 * np.abs(expect).max())
    # int64 indices (scipy's choice for some sums of matrices) are taken too
    R64 = scipy.sparse.csr_matrix((R.data, R.indices.astype(np.int64), R.indptr.astype(np.int64)),
                                  shape=R.shape)  # fmt: skip
    np.testing.assert_array_equal(_operator(R64) @ x, R @ x)


def test_bad_input_of_the_products_is_refused():
    A = scipy.sparse.identity(12, format="csr")
    with pytest.raises(ValueError, match="column index out of range"):
        _core.csr_matvec(A.indptr, np.full(12, 12, dtype=np.int32), A.data, np.ones(12))
    with pytest.raises(ValueError, match="indptr"):
        _core.csr_matvec(A.indptr[::-1].copy(), A.indices, A.data, np.ones(12))
    singular = A.tolil()
    singular[7, 7] = 0.0
    with pytest.raises(np.linalg.LinAlgError, match="block 1 is singular"):
        _block_jacobi(singular.tocsr(), 2)
    pos, rad, box, _, _ = configuration("slab", n=10)
    with pytest.raises(ValueError, match="mobile_index"):
        _core.resistance_csr(pos, rad, *box.core_args(), np.zeros(0, np.int32),
                             np.zeros(0, np.int32), *LubricationModel().core_args(),
                             np.zeros(10, np.int32), 0.0)  # fmt: skip


def _forces_in_child(kind):
    pos, rad, box, vel, omg = configuration(kind)
    with hoomd_confsusp.num_threads(2):
        return compute_forces(pos, rad, box, vel, omg, LubricationModel(h_max=0.3)).force_hydro


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="no fork")
@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # fork of a threaded process
def test_a_forked_child_runs_threaded_loops():
    # the parent's pool has run (its workers exist only here); the child starts its own
    parent = _forces_in_child("lees_edwards")
    with multiprocessing.get_context("fork").Pool(1) as pool:
        child = pool.apply_async(_forces_in_child, ("lees_edwards",)).get(timeout=120)
    np.testing.assert_array_equal(child, parent)
