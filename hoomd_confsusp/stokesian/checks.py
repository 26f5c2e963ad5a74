"""Input checks shared by the dense and the matrix-free Stokesian paths.

* :func:`particles`: positions and radii (shape, NaN, N = 0, non-positive radii), with
  errors that name the argument;
* :func:`check_overlaps`: the refusal of overlapping configurations whose far-field
  grand mobility is not positive definite.

Overlaps. The overlapping-sphere RPY forms (:func:`.rpy.overlap_correction`) keep the
translation and rotation couplings positive definite, but the stresslet couplings of
overlapping spheres are not regularised, so a deep enough overlap makes the grand
mobility ``M`` indefinite. The dense path then fails to factorise ``M``; the
matrix-free path never forms ``M`` and GMRES converged to a meaningless answer (two
spheres of radius 1 at r = 1.5 gave eta below the solvent's). Both paths now run the
same check before solving: the spheres joined by pairs closer than
:data:`DEEP_OVERLAP` ``(a_i + a_j)`` form clusters, and the periodic grand mobility of
each cluster, a principal submatrix of the ``M`` the dense path factorises, must be
positive definite (Cholesky). A principal submatrix of a positive definite matrix is
positive definite, so the check never refuses a configuration the dense path
accepts. Conversely, shallower overlaps do not make ``M`` indefinite: the smallest
eigenvalue of the diagonally scaled free-space mobility of equal spheres at centre
distance ``s (a_i + a_j)`` (measured) turns negative at s = 0.78 for a pair, 0.79 for
a triangle, 0.81 for a tetrahedron and 0.85-0.90 for a 13-sphere FCC cluster, and is
at least +0.08 at s = 0.95 for all of them.
"""

from __future__ import annotations

import numpy as np

from hoomd_confsusp import _validate

__all__ = ["DEEP_OVERLAP", "OverlapError", "check_overlaps", "overlap_report", "particles"]

#: centre distance, in units of ``a_i + a_j``, below which a pair counts as a deep
#: overlap whose cluster's mobility is checked (see the module notes)
DEEP_OVERLAP = 0.95

#: largest cluster whose mobility is checked as one matrix; larger clusters are checked
#: in connected pieces of this size (each a principal submatrix as well)
CLUSTER_CHUNK = 200


class OverlapError(np.linalg.LinAlgError):
    """An overlapping configuration whose grand mobility is not positive definite.

    A :class:`numpy.linalg.LinAlgError` (and so a :class:`ValueError`): raised by the
    dense and the matrix-free paths alike, with the same message.
    """


def particles(positions, radii, name="positions", radii_name="radii", allow_empty=False):
    """Checked ``(N, 3)`` positions and ``(N,)`` radii.

    Args:
        positions: Centres.
        radii: Radii (a scalar is broadcast).
        name: Name of the positions argument in error messages.
        radii_name: Name of the radii argument in error messages.
        allow_empty: Accept N = 0.

    Returns:
        (positions, radii) as float64 arrays.

    Raises:
        ValueError: wrong shape, NaN or infinity, no particles, or a radius that is not
            positive; the message names the argument.
    """
    if radii is None:
        raise ValueError(
            f"{radii_name}: radii are required (a frame without diameters cannot be evaluated)"
        )
    x = _validate.as_vectors(name, positions)
    if x.shape[0] == 0 and not allow_empty:
        raise ValueError(f"{name}: no particles (N = 0); give at least one sphere")
    a = np.asarray(radii, dtype=float)
    if a.ndim == 0:
        a = np.full(x.shape[0], float(a))
    a = _validate.as_radii(radii_name, a, x.shape[0])
    return x, a


def _overlapping(x, a, box, factor):
    """Pairs (i <= j, images included) with centre distance below ``factor (a_i + a_j)``."""
    if x.shape[0] == 0:
        return np.zeros(0, int), np.zeros(0, int), np.zeros((0, 3))
    r_cut = 2 * factor * float(a.max())
    if box is None:
        from scipy.spatial import cKDTree

        p = cKDTree(x).query_pairs(r_cut, output_type="ndarray").reshape(-1, 2)
        ii, jj = p[:, 0], p[:, 1]
        d = x[ii] - x[jj]
    else:
        from .rpy import image_pairs

        ii, jj, d = image_pairs(x, box, r_cut)
    r = np.linalg.norm(d, axis=1)
    sel = r < factor * (a[ii] + a[jj])
    return ii[sel], jj[sel], d[sel]


def overlap_report(x, a, box):
    """One sentence on the overlapping pairs (images included) of a configuration."""
    ii, jj, d = _overlapping(x, a, box, 1.0)
    if ii.size == 0:
        return "no overlapping pairs"
    gap = np.linalg.norm(d, axis=1) - a[ii] - a[jj]
    # a sphere's own image is listed at +n and -n
    count = int(np.sum(ii != jj) + np.sum(ii == jj) // 2)
    return (
        f"{count} overlapping pairs (deepest overlap {-gap.min():.3g}); the "
        "stresslet couplings of overlapping spheres are not regularised, so overlapping "
        "configurations are refused: separate the particles"
    )


def _clusters(n, ii, jj):
    """Connected pieces (index arrays, at most :data:`CLUSTER_CHUNK` long) of a graph."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    g = sp.coo_matrix((np.ones(ii.size), (ii, jj)), shape=(n, n)).tocsr()
    g = g + g.T
    _, label = connected_components(g, directed=False)
    touched = np.unique(np.concatenate([ii, jj]))
    out = []
    for lab in np.unique(label[touched]):
        members = np.flatnonzero(label == lab)
        if members.size > CLUSTER_CHUNK:
            # breadth-first order keeps each piece connected and compact
            members = breadth_first_order(g, members[0], directed=False)[0]
        out += [members[k : k + CLUSTER_CHUNK] for k in range(0, members.size, CLUSTER_CHUNK)]
    return out


def check_overlaps(positions, radii, box):
    """Refuse configurations whose overlaps make the grand mobility indefinite.

    The same check for the dense and the matrix-free paths (see the module notes):
    every cluster of spheres joined by pairs closer than :data:`DEEP_OVERLAP`
    ``(a_i + a_j)`` (periodic images included) must have a positive definite grand
    mobility, the principal submatrix of the full ``M`` for those spheres.

    Args:
        positions: (N, 3) centres (all particles of the problem, walls included).
        radii: (N,) radii.
        box: :class:`.rpy.Box` or ``None`` (free space).

    Raises:
        OverlapError: with the overlap report of :func:`overlap_report`.
    """
    import scipy.linalg as sla

    from .rpy import RPYMobility

    x = np.asarray(positions, dtype=float).reshape(-1, 3)
    a = np.broadcast_to(np.asarray(radii, dtype=float), (x.shape[0],))
    ii, jj, _ = _overlapping(x, a, box, DEEP_OVERLAP)
    if ii.size == 0:
        return
    for members in _clusters(x.shape[0], ii, jj):
        m = RPYMobility(x[members], a[members], box=box, tol=1e-8).dense()
        s = 1.0 / np.sqrt(np.diag(m))
        _, info = sla.lapack.dpotrf(m * s[:, None] * s[None, :], lower=1)
        if info != 0:
            raise OverlapError(
                f"the grand mobility of {members.size} overlapping spheres (around particle "
                f"{int(members[0])}) is not positive definite: {overlap_report(x, a, box)}"
            )
