"""The overdamped problem of a shear cell and the solvers of its SPD system A x = b.

Solvers: :func:`solve_spd` solves one right-hand side with the integrator's solver
(CHOLMOD through cholespy; conjugate gradients preconditioned by the factor of an
earlier step's matrix, :class:`ReusedCholesky`, or by the 6x6 diagonal blocks);
:func:`solve_spd_many` several right-hand sides with one factorisation.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse
import scipy.sparse.linalg


def _cholesky(A: scipy.sparse.csr_matrix):
    """CHOLMOD factor of the SPD matrix A (cholespy), as an object with ``solve(b, x)``."""
    import cholespy

    A = A.tocsr()
    A.sort_indices()
    return cholespy.CholeskySolverD(A.shape[0], A.indptr.astype(np.int32),
                                    A.indices.astype(np.int32), A.data,
                                    cholespy.MatrixType.CSR)  # fmt: skip


def _direct_solve(factor, b: np.ndarray) -> np.ndarray:
    x = np.zeros_like(b)
    factor.solve(np.ascontiguousarray(b), x)
    if not np.all(np.isfinite(x)):
        raise FloatingPointError("the resistance matrix is not positive definite")
    return x


class ReusedCholesky:
    """The Cholesky factor of an earlier step's matrix, reused to precondition CG.

    The overdamped resistance matrix changes little from one step to the next (the
    spheres move by at most ``max_displacement``), so the exact factor of an earlier
    matrix is an almost perfect preconditioner: conjugate gradients converge in a few
    iterations, each costing a triangular solve instead of a factorisation. When they
    do not converge within ``max_iterations`` the matrix is factorised afresh.

    Attributes:
        max_iterations: CG iterations allowed before refactorising.
        factorizations: factorisations so far (for benchmarks).
        iterations: CG iterations so far.
    """

    def __init__(self, max_iterations: int = 20):
        self.max_iterations = int(max_iterations)
        self.factor = None
        self.factorizations = 0
        self.iterations = 0

    def reset(self) -> None:
        """Forget the factor (the next solve factorises)."""
        self.factor = None

    def solve(self, A: scipy.sparse.csr_matrix, b: np.ndarray, x0, rtol: float) -> np.ndarray:
        """Solve A x = b to relative residual ``rtol`` (exactly after a refactorisation)."""
        if self.factor is not None and x0 is not None:
            factor = self.factor

            def precondition(r):
                return _direct_solve(factor, r)

            M = scipy.sparse.linalg.LinearOperator(A.shape, matvec=precondition, dtype=float)
            count = [0]

            def counted(_):
                count[0] += 1

            x, info = scipy.sparse.linalg.cg(A, b, x0=x0, rtol=rtol, maxiter=self.max_iterations,
                                             M=M, callback=counted)  # fmt: skip
            self.iterations += count[0]
            if info == 0 and np.all(np.isfinite(x)):
                return x
        self.factor = _cholesky(A)
        self.factorizations += 1
        return _direct_solve(self.factor, b)


def _uses_cg(A, integrator) -> bool:
    """Whether the integrator's solver takes the block-Jacobi CG path for A."""
    # CG converges fast when the one-body drag bounds the spectrum from below; for small
    # systems a direct factorisation is cheaper than the iterations' Python overhead
    auto_cg = integrator.self_drag >= 0.1 and A.shape[0] > 1500
    return integrator.solver == "cg" or (integrator.solver == "auto" and auto_cg)


def solve_spd_many(A: scipy.sparse.csr_matrix, rhs, integrator, n=None) -> list[np.ndarray]:
    """Solve A x = b exactly for several right-hand sides.

    One factorisation serves them all (or the CG path of :func:`solve_spd`, each from
    zero).
    """
    if _uses_cg(A, integrator):
        return [solve_spd(A, b, integrator, n=n) for b in rhs]
    factor = _cholesky(A)
    return [_direct_solve(factor, b) for b in rhs]


def solve_spd(A: scipy.sparse.csr_matrix, b: np.ndarray, integrator, x0=None, n=None,
              factor: ReusedCholesky | None = None):  # fmt: skip
    """Solve the SPD system A x = b with the integrator's solver.

    ``"cholesky"``: CHOLMOD through cholespy (direct, a new factorisation per call);
    ``"reused_cholesky"``: conjugate gradients preconditioned by the factor of an
    earlier call's matrix (``factor``, a :class:`ReusedCholesky`; refactorised when CG
    needs more than its ``max_iterations``), to relative residual ``integrator.tolerance``;
    ``"cg"``: conjugate gradients with a 6x6 block-Jacobi preconditioner, warm-started
    from ``x0``. A failed iterative solve falls back to the direct one. ``"auto"``: CG
    above 1500 unknowns when the one-body drag is at least 0.1 (it bounds the spectrum
    from below), else the reused factor (direct when no ``factor`` is given).
    """
    if _uses_cg(A, integrator):
        M = _block_jacobi(A, n)
        x, info = scipy.sparse.linalg.cg(A, b, x0=x0, rtol=integrator.tolerance,
                                         maxiter=5000, M=M)  # fmt: skip
        if info == 0:
            return x
    elif integrator.solver in ("auto", "reused_cholesky") and factor is not None:
        return factor.solve(A, b, x0, integrator.tolerance)
    return _direct_solve(_cholesky(A), b)


def _block_jacobi(A: scipy.sparse.csr_matrix, n: int) -> scipy.sparse.linalg.LinearOperator:
    """Inverse of the 6x6 diagonal blocks of A as a preconditioner."""
    rows = np.repeat(np.arange(A.shape[0]), np.diff(A.indptr))
    keep = (rows // 6) == (A.indices // 6)
    blocks = np.zeros((n, 6, 6))
    blocks[rows[keep] // 6, rows[keep] % 6, A.indices[keep] % 6] = A.data[keep]
    inv = np.linalg.inv(blocks)

    def apply(x):
        return np.einsum("kij,kj->ki", inv, x.reshape(n, 6)).ravel()

    return scipy.sparse.linalg.LinearOperator(A.shape, matvec=apply, dtype=float)
