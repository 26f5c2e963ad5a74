"""The overdamped problem of a shear cell and the solvers of its SPD system A x = b.

:class:`OverdampedSolve` assembles the problem at time t, A U' = F with U' the spheres'
non-affine velocities (and, under a normal load, the gap rate), and solves it: for the
integrator's step (``_solve``) and, exactly and split by cause, for a stress sample
(``_sample_velocities``).

Solvers: :func:`solve_spd` solves one right-hand side with the integrator's solver
(CHOLMOD through cholespy; conjugate gradients preconditioned by the factor of an
earlier step's matrix, :class:`ReusedCholesky`, or by the 6x6 diagonal blocks);
:func:`solve_spd_many` several right-hand sides with one factorisation. The conjugate
gradients' products with the matrix and with the block-Jacobi preconditioner run in the
compiled module, on threads (:mod:`hoomd_confsusp.threads`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from hoomd_confsusp import _core
from hoomd_confsusp.forces import resistance_matrix
from hoomd_confsusp.shear.forces import Evaluation


class OverdampedSolve:
    """The overdamped problem of a shear cell.

    Reads the cell's state and models, its drag coefficients, its normal ``load``, and
    its forces (:class:`~hoomd_confsusp.shear.forces.Forces`); keeps the warm start
    ``nonaffine``, the gap rate ``gap_rate`` and the reused factor ``_factor``.
    """

    def _solve(self, t: float, exact: bool = False):
        """Velocities of the overdamped suspension at time t.

        ``exact``: do not reuse an earlier factor (the logged samples, whose force balance
        must hold to round-off); otherwise the integrator's solver, which with a reused
        factor stops at its tolerance.
        """
        A, ev, u_inf, w_inf = self._system(t)
        rhs = self._rhs(ev, t)
        # without a factor to reuse, solve_spd factorises afresh (or runs its CG path)
        x = solve_spd(A, rhs, self._integrator, x0=self.nonaffine, n=self.n,
                      factor=None if exact else self._factor,
                      couplings=self._couplings)  # fmt: skip
        self.nonaffine = x
        U = x[: 6 * self.n].reshape(self.n, 6)
        if self.load is not None:
            self.gap_rate = float(x[6 * self.n])
        return u_inf + U[:, :3], w_inf + U[:, 3:]

    @property
    def _integrator(self):
        # the block-Jacobi CG path knows 6 unknowns per sphere only: a load-controlled gap
        # (one more unknown) solves with the reused Cholesky factor
        integ = self.spec.integrator
        if self.load is not None and integ.solver in ("auto", "cg"):
            return dataclasses.replace(integ, solver="reused_cholesky")
        return integ

    def _rhs(self, ev: Evaluation, t: float, contact_only: bool = False) -> np.ndarray:
        """Right-hand side of the solve.

        The forces and torques on the spheres at the imposed motion, and under a load the
        generalised force on the gap, Q - P_N A (``contact_only``: their contact parts).
        """
        if contact_only:
            rhs = np.column_stack([ev.force_contact, np.zeros((self.n, 3))]).ravel()
        else:
            rhs = np.column_stack([ev.force_hydro + ev.force_contact, ev.torque]).ravel()
        if self.load is None:
            return rhs
        q = self._gap_force(ev, contact_only)
        if not contact_only:
            q -= self.load.at(t) * self.spec.Lx * self.spec.Lz
        return np.append(rhs, q)

    @staticmethod
    def _gap_force(ev: Evaluation, contact_only: bool = False) -> float:
        """Q = (F_top - F_bottom)_y / 2: the suspension's push on the walls (or contacts').

        The evaluation holds the walls' forces on the suspension, -F.
        """
        if contact_only:
            return 0.5 * float(ev.wall_contact_bottom_y - ev.wall_contact_top_y)
        return 0.5 * float(ev.wall_force_bottom[1] - ev.wall_force_top[1])

    def _system(self, t: float):
        """The overdamped problem at time t: A U' = F with U' the non-affine velocities.

        Returns:
            ``(A, ev, u_inf, w_inf)``: the resistance matrix plus the one-body drags (6N x
            6N, rows (U, omega) per sphere), the evaluation at the imposed motion (whose
            hydrodynamic and contact forces and torques make the right-hand side), and
            that motion.
        """
        pos, rad = self.positions, self.radii
        box = self.box_at(t)
        u_inf, w_inf = self.imposed_flow(pos, t)
        # the walls' partners serve the forces and the wall blocks both; lattice walls
        # without lubrication need none (their forces come from the compiled loop)
        lattice_only = not self.wall_lub.enabled and self._lattice_walls() is not None
        partners = None if self.spec.bulk or lattice_only else self._wall_partners(t)
        ev = self.evaluate(u_inf, w_inf, t, wall_partners=partners)  # of the affine motion
        # the squeeze couplings precondition the CG path (squeeze_network.hpp); the
        # loaded system has one more unknown and solves otherwise
        R, self._couplings = resistance_matrix(pos, rad, box, self.lub,
                                               self._suspension_pairs(box),
                                               squeeze_network=True)  # fmt: skip
        if self.load is not None:
            self._couplings = None
            drag = np.column_stack([np.repeat(self.drag_t[:, None], 3, 1),
                                    np.repeat(self.drag_r[:, None], 3, 1)]).ravel()  # fmt: skip
            return self._loaded_system(t, R, drag), ev, u_inf, w_inf
        # the drags and the wall terms live on the diagonal 6x6 blocks, which the assembled
        # matrix stores: added in place (a sparse sum would copy the matrix twice)
        blocks = self._drag_blocks()
        if self.wall_lub.enabled and not self.spec.bulk:
            blocks = blocks + self._wall_blocks(t, partners)
        _core.csr_add_diagonal_blocks(R.indptr, R.indices, R.data, blocks)
        return R, ev, u_inf, w_inf

    def _drag_blocks(self) -> np.ndarray:
        """The one-body drags as diagonal 6x6 blocks (N, 6, 6), built once per drag."""
        cached = getattr(self, "_drag_blocks_cache", None)
        if cached is not None and cached[0] is self.drag_t and cached[1] is self.drag_r:
            return cached[2]
        blocks = np.zeros((self.n, 6, 6))
        d = np.arange(3)
        blocks[:, d, d] = self.drag_t[:, None]
        blocks[:, d + 3, d + 3] = self.drag_r[:, None]
        self._drag_blocks_cache = (self.drag_t, self.drag_r, blocks)
        return blocks

    def _loaded_system(self, t: float, R, drag) -> scipy.sparse.csr_matrix:
        """The (6N + 1) system of a load-controlled gap.

        The unknowns are the spheres' velocities and the gap rate W = dH/dt, the walls
        moving rigidly at -+W/2 along y. With the walls' particles (or a smooth wall's
        virtual spheres) in the resistance matrix and E the rigid motion that W gives
        them (+-1/2 on their y velocities), the spheres feel R_sw E W and the gap the
        generalised force E^T F_w, so

            [[R_ss + Z, R_sw E], [E^T R_ws, E^T R_ww E + zeta_w]] (U', W)
                = (F_s, Q - P_N A),

        symmetric positive definite.
        """
        n6 = 6 * self.n
        coupling = np.zeros(n6)
        gap_resistance = self.load.drag_per_area * self.spec.Lx * self.spec.Lz
        if self.wall_lub.enabled:
            for side, partners in enumerate(self._wall_partners(t)):
                if partners is None:
                    continue
                pairs, ppos, prad = partners.pairs, partners.positions, partners.radii
                m = len(prad)
                full = resistance_matrix(np.vstack([self.positions, ppos]),
                                         np.concatenate([self.radii, prad]), self.box_at(t),
                                         self.wall_lub, pairs).tocsr()  # fmt: skip
                R = R + full[:n6, :n6]
                rigid = np.zeros(6 * m)
                rigid[1::6] = side - 0.5  # the bottom wall moves at -W/2, the top at +W/2
                coupling += full[:n6, n6:] @ rigid
                gap_resistance += float(rigid @ (full[n6:, n6:] @ rigid))
        A = scipy.sparse.bmat([[R + scipy.sparse.diags(drag), coupling[:, None]],
                               [coupling[None, :], np.array([[gap_resistance]])]])  # fmt: skip
        return A.tocsr()

    def _sample_velocities(self, t: float):
        """Velocities at t and the lubrication virial of the part the contacts drive.

        The non-affine velocities are linear in the forces: U' = A^-1 (F_flow + F_contact),
        so the lubrication stress splits into the response to the imposed flow and the
        response to the contact forces, R_SU A^-1 F_contact (the "GU" term that LF_DEM and
        Mari et al. 2014 book with the contact stress). Both solves are exact.

        Returns:
            ``(vel, omg, virial)`` with ``virial`` the (3, 3) lubrication virial of the
            contact-driven velocities.
        """
        A, ev, u_inf, w_inf = self._system(t)
        rhs, rhs_contact = self._rhs(ev, t), self._rhs(ev, t, contact_only=True)
        x, x_contact = solve_spd_many(A, (rhs, rhs_contact), self._integrator, n=self.n,
                                      couplings=self._couplings)  # fmt: skip
        self.nonaffine = x
        n6 = 6 * self.n
        U, Uc = x[:n6].reshape(self.n, 6), x_contact[:n6].reshape(self.n, 6)
        w_contact = 0.0
        if self.load is not None:
            self.gap_rate, w_contact = float(x[n6]), float(x_contact[n6])
        driven = self.evaluate(u_inf + Uc[:, :3], w_inf + Uc[:, 3:], t, gap_rate=w_contact)
        return u_inf + U[:, :3], w_inf + U[:, 3:], driven.virial_hydro - ev.virial_hydro

    def _wall_blocks(self, t: float, wall_partners) -> np.ndarray:
        """The suspension's diagonal resistance blocks (N, 6, 6) from lubrication with walls."""
        total = np.zeros((self.n, 6, 6))
        for wp in wall_partners:
            if wp is None:
                continue
            # the spheres near the wall (mobile) and the wall's partners (fixed)
            s = wp.spheres
            cpos = np.concatenate([self.positions[s], wp.positions])
            crad = np.concatenate([self.radii[s], wp.radii])
            mobile = np.arange(len(crad)) < len(s)
            W = resistance_matrix(cpos, crad, self.box_at(t), self.wall_lub, wp.local_pairs,
                                  mobile=mobile)  # fmt: skip
            total[s] += _core.csr_diagonal_blocks(W.indptr, W.indices, W.data)
        return total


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

            x, info = scipy.sparse.linalg.cg(_operator(A), b, x0=x0, rtol=rtol,
                                             maxiter=self.max_iterations, M=M,
                                             callback=counted)  # fmt: skip
            self.iterations += count[0]
            if info == 0 and np.all(np.isfinite(x)):
                return x
        self.factor = _cholesky(A)
        self.factorizations += 1
        return _direct_solve(self.factor, b)


def _uses_cg(A, integrator) -> bool:
    """Whether the integrator's solver takes a preconditioned CG path for A."""
    # CG converges fast when the one-body drag bounds the spectrum from below; for small
    # systems a direct factorisation is cheaper than the iterations' Python overhead
    auto_cg = integrator.self_drag >= 0.1 and A.shape[0] > 1500
    return integrator.solver in ("cg", "block_jacobi_cg") or (
        integrator.solver == "auto" and auto_cg
    )


def solve_spd_many(A: scipy.sparse.csr_matrix, rhs, integrator, n=None,
                   couplings=None) -> list[np.ndarray]:  # fmt: skip
    """Solve A x = b exactly for several right-hand sides.

    One factorisation serves them all (or the CG path of :func:`solve_spd`, each from
    zero).
    """
    if _uses_cg(A, integrator):
        return [solve_spd(A, b, integrator, n=n, couplings=couplings) for b in rhs]
    factor = _cholesky(A)
    return [_direct_solve(factor, b) for b in rhs]


def solve_spd(A: scipy.sparse.csr_matrix, b: np.ndarray, integrator, x0=None, n=None,
              factor: ReusedCholesky | None = None, couplings=None):  # fmt: skip
    """Solve the SPD system A x = b with the integrator's solver.

    ``"cholesky"``: CHOLMOD through cholespy (direct, a new factorisation per call);
    ``"reused_cholesky"``: conjugate gradients preconditioned by the factor of an
    earlier call's matrix (``factor``, a :class:`ReusedCholesky`; refactorised when CG
    needs more than its ``max_iterations``), to relative residual ``integrator.tolerance``;
    ``"cg"``: conjugate gradients warm-started from ``x0``, preconditioned by the squeeze
    network when ``couplings`` (a :class:`~hoomd_confsusp.forces.SqueezeCouplings` of A)
    are given (flexible CG in the compiled module; 14-20 iterations where block Jacobi
    needs about 130 at N = 2000), else by the 6x6 diagonal blocks; ``"block_jacobi_cg"``: always the
    latter (for comparison). A failed iterative solve falls back to the direct one.
    ``"auto"``: ``"cg"`` above 1500 unknowns when the one-body drag is at least 0.1 (it
    bounds the spectrum from below), else the reused factor (direct when no ``factor`` is
    given).
    """
    if _uses_cg(A, integrator):
        if couplings is not None and integrator.solver != "block_jacobi_cg":
            x, _, _, converged = _squeeze_network_cg(A, b, x0, couplings, integrator.tolerance)
            if converged:
                return x
            return _direct_solve(_cholesky(A), b)
        M = _block_jacobi(A, n)
        x, info = scipy.sparse.linalg.cg(_operator(A), b, x0=x0, rtol=integrator.tolerance,
                                         maxiter=5000, M=M)  # fmt: skip
        if info == 0:
            return x
    elif integrator.solver in ("auto", "reused_cholesky") and factor is not None:
        return factor.solve(A, b, x0, integrator.tolerance)
    return _direct_solve(_cholesky(A), b)


#: Relative residual of the squeeze network's inner solve in the overdamped CG. Measured
#: on a step of the confined N = 2000 cell (full drag, warm start, to 1e-8): 0.1, 0.2,
#: 0.3 and 0.5 gave 14, 17, 20 and 31 outer iterations in 21, 19, 18 and 27 ms.
SQUEEZE_NETWORK_INNER_RTOL = 0.3


def _squeeze_network_cg(A, b, x0, couplings, rtol: float, max_iter: int = 2000):
    """CG on A x = b preconditioned by the squeeze network: (x, iterations, residual, ok)."""
    B = _int32_csr(A)
    x0 = np.zeros(A.shape[0]) if x0 is None else _vector(x0)
    return _core.squeeze_network_cg(
        B.indptr, B.indices, np.ascontiguousarray(B.data, dtype=np.float64),
        couplings.i, couplings.j, couplings.b, _vector(b), x0, float(rtol), int(max_iter),
        inner_rtol=SQUEEZE_NETWORK_INNER_RTOL,
    )  # fmt: skip


def _int32_csr(A) -> scipy.sparse.csr_matrix | None:
    """A as a CSR matrix with int32 indices (what the compiled products take), or None."""
    A = A.tocsr()
    if A.nnz >= 2**31 - 1:
        return None
    if A.indptr.dtype != np.int32 or A.indices.dtype != np.int32:
        A = scipy.sparse.csr_matrix((A.data, A.indices.astype(np.int32),
                                     A.indptr.astype(np.int32)), shape=A.shape)  # fmt: skip
    return A


def _vector(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64).reshape(-1)


def _operator(A: scipy.sparse.csr_matrix) -> scipy.sparse.linalg.LinearOperator:
    """A as an operator whose products run in the compiled module, on threads.

    Each row is summed in storage order, as scipy's own product does (the same numbers).
    """
    B = _int32_csr(A)
    if B is None:
        return scipy.sparse.linalg.aslinearoperator(A)
    indptr, indices, data = B.indptr, B.indices, np.ascontiguousarray(B.data, dtype=np.float64)

    def matvec(x):
        return _core.csr_matvec(indptr, indices, data, _vector(x))

    return scipy.sparse.linalg.LinearOperator(A.shape, matvec=matvec, rmatvec=matvec,
                                              dtype=float)  # fmt: skip


def _block_jacobi(A: scipy.sparse.csr_matrix, n: int) -> scipy.sparse.linalg.LinearOperator:
    """Inverse of the 6x6 diagonal blocks of A (6n x 6n) as a preconditioner.

    The inverses and their products run in the compiled module, on threads.

    Raises:
        numpy.linalg.LinAlgError: if a diagonal block is singular.
    """
    B = _int32_csr(A)
    if B is None or A.shape[0] != 6 * n:
        raise ValueError(f"block-Jacobi: expected a 6n x 6n matrix (n = {n}), got {A.shape}")
    data = np.ascontiguousarray(B.data, dtype=np.float64)
    try:
        inv = _core.block_jacobi_inverse(B.indptr, B.indices, data)
    except ValueError as err:
        raise np.linalg.LinAlgError(str(err)) from None

    def apply(x):
        return _core.block_jacobi_apply(inv, _vector(x))

    return scipy.sparse.linalg.LinearOperator(A.shape, matvec=apply, dtype=float)
