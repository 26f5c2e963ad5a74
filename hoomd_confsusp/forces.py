"""Forces, torques and stresses of the lubrication-repulsion model on a configuration.

Stress convention: with ``r_ij = x_i - x_j`` and ``F_ij`` the force on i from j, the pair
virial is ``W = sum_pairs r_ij (x) F_ij`` (HOOMD-blue's sign) and the Cauchy stress is
``sigma = -W / V``, so a positive shear rate gives a positive ``sigma_xy``. ``V`` is the
volume the suspension can reach (for a slab, the gap times the wall area); the seed's
formula ``(1/V) sum_i sum_j!=i r_ij F_ij`` counts each pair twice and uses the opposite
sign. Component ``sigma[a, b] = -(1/V) sum r_a F_b``: the b-force per area carried
across planes normal to a. The shear stress of a flow along x with gradient along y is
``sigma[1, 0]`` (what the walls measure); the tensor is not symmetric while the
particles carry lubrication torques. Forces are in units of ``eta_f a^2 / time`` when
positions are in ``a``, velocities in ``a / time`` and the viscosity in ``eta_f``.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np
import scipy.sparse

from hoomd_confsusp import _core, _validate
from hoomd_confsusp.box import Box
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.neighbors import neighbor_pairs


@dataclasses.dataclass
class ForceResult:
    """Everything one force evaluation returns.

    Attributes:
        force_hydro: (N, 3) lubrication force on each particle.
        force_contact: (N, 3) contact (repulsive) force on each particle.
        torque: (N, 3) lubrication torque on each particle (contacts are central).
        virial_hydro: (3, 3) sum over pairs of r_ij (x) F^h_ij.
        virial_contact: (3, 3) sum over pairs of r_ij (x) F^c_ij.
        volume: the volume V used for the stresses.
        n_pairs: pairs examined; n_lubricated and n_contacts those within range / touching.
        overlap_mean: mean overlap over touching pairs [a]; overlap_max the largest.
    """

    force_hydro: np.ndarray
    force_contact: np.ndarray
    torque: np.ndarray
    virial_hydro: np.ndarray
    virial_contact: np.ndarray
    volume: float
    n_pairs: int
    n_lubricated: int
    n_contacts: int
    overlap_mean: float
    overlap_max: float

    @property
    def force(self) -> np.ndarray:
        """Total pair force on each particle."""
        return self.force_hydro + self.force_contact

    @property
    def stress_hydro(self) -> np.ndarray:
        """Hydrodynamic (lubrication) part of the stress, -W_h / V."""
        return -self.virial_hydro / self.volume

    @property
    def stress_contact(self) -> np.ndarray:
        """Contact (repulsive) part of the stress, -W_c / V."""
        return -self.virial_contact / self.volume

    @property
    def stress(self) -> np.ndarray:
        """Total particle stress (hydrodynamic + contact)."""
        return self.stress_hydro + self.stress_contact

    @property
    def shear_stress_hydro(self) -> float:
        """Hydrodynamic shear stress sigma[y, x] = -(1/V) sum r_y F^h_x."""
        return float(self.stress_hydro[1, 0])

    @property
    def shear_stress_contact(self) -> float:
        """Contact shear stress sigma[y, x] = -(1/V) sum r_y F^c_x."""
        return float(self.stress_contact[1, 0])

    @property
    def shear_stress(self) -> float:
        """Total particle shear stress sigma[y, x]."""
        return self.shear_stress_hydro + self.shear_stress_contact


def _state(positions, radii, velocities, angular_velocities):
    pos = _validate.as_vectors("positions", positions)
    n = pos.shape[0]
    rad = _validate.as_radii("radii", radii, n)
    vel = np.zeros((n, 3)) if velocities is None else velocities
    omg = np.zeros((n, 3)) if angular_velocities is None else angular_velocities
    vel = _validate.as_vectors("velocities", vel, n)
    omg = _validate.as_vectors("angular_velocities", omg, n)
    return pos, rad, vel, omg


def compute_forces(
    positions,
    radii,
    box: Box,
    velocities=None,
    angular_velocities=None,
    lubrication: LubricationModel | None = None,
    contact: ContactModel | None = None,
    pairs=None,
    volume: float | None = None,
) -> ForceResult:
    """Lubrication and contact forces, torques and the split stress of a configuration.

    Args:
        positions: (N, 3) centres [a].
        radii: (N,) radii [a] or a scalar.
        box: simulation box (slab or Lees-Edwards; its ``shear_rate`` moves the images).
        velocities: (N, 3) translational velocities [a/time] (default zero).
        angular_velocities: (N, 3) angular velocities [1/time] (default zero).
        lubrication: lubrication parameters (default: the seed's).
        contact: contact law (default: Hookean, k = 1e4).
        pairs: a pair list from :func:`neighbor_pairs` (built here if omitted). A list
            built with a skin may be reused while no particle has moved more than half of it.
        volume: V for the stress (default: the box volume).

    Returns:
        A :class:`ForceResult`.
    """
    pos, rad, vel, omg = _state(positions, radii, velocities, angular_velocities)
    lub = lubrication or LubricationModel()
    con = contact or ContactModel()
    if pairs is None:
        pairs = neighbor_pairs(pos, rad, box, lub)
    pi, pj = _validate.as_pairs(pairs, pos.shape[0])
    vol = box.volume if volume is None else _validate.positive("volume", volume)
    out = _core.pair_forces(
        pos, vel, omg, rad, *box.core_args(), box.velocity_jump, pi, pj,
        *lub.core_args(), *con.core_args(), lub.enabled,
    )  # fmt: skip
    n_c = int(out["n_contacts"])
    return ForceResult(
        force_hydro=out["force_hydro"],
        force_contact=out["force_contact"],
        torque=out["torque"],
        virial_hydro=out["virial_hydro"],
        virial_contact=out["virial_contact"],
        volume=vol,
        n_pairs=int(pi.size),
        n_lubricated=int(out["n_lubricated"]),
        n_contacts=n_c,
        overlap_mean=float(out["overlap_sum"]) / n_c if n_c else 0.0,
        overlap_max=float(out["overlap_max"]),
    )


def resistance_matrix(
    positions,
    radii,
    box: Box,
    lubrication: LubricationModel | None = None,
    pairs=None,
    mobile=None,
    self_drag: float = 0.0,
    squeeze_network: bool = False,
):
    """Sparse lubrication resistance matrix R_FU of the mobile particles.

    Unknowns per particle are (vx, vy, vz, wx, wy, wz); ``-R @ U`` is the vector of
    lubrication forces and torques (times eta_f) when the other particles are at rest.
    The matrix is symmetric positive semi-definite; ``self_drag`` > 0 adds the
    isolated-sphere drag ``self_drag * (6 pi eta a, 8 pi eta a^3)`` on the diagonal
    and makes it definite. With ``lubrication.enabled`` False it holds only that drag
    (the pair blocks are those of the forces :func:`compute_forces` exerts: none).

    Args:
        positions: (N, 3) centres [a].
        radii: (N,) radii [a].
        box: simulation box.
        lubrication: lubrication parameters.
        pairs: pair list (built if omitted).
        mobile: boolean mask (N,) of the particles whose velocity is unknown (default
            all); the others (wall particles) are left out of the matrix.
        self_drag: fraction of the Stokes drag added on the diagonal.
        squeeze_network: also return the squeeze couplings between mobile particles.

    Returns:
        A ``scipy.sparse.csr_matrix`` of shape (6M, 6M) with int32 indices, sharing its
        buffers with the compiled core (they can go to ``cholespy`` without a copy); with
        ``squeeze_network``, ``(R, couplings)``, couplings a :class:`SqueezeCouplings`.
    """
    pos = _validate.as_vectors("positions", positions)
    n = pos.shape[0]
    rad = _validate.as_radii("radii", radii, n)
    lub = lubrication or LubricationModel()
    _validate.positive("self_drag", self_drag, allow_zero=True)
    if pairs is None:
        pairs = neighbor_pairs(pos, rad, box, lub)
    pi, pj = _validate.as_pairs(pairs, n)
    if not lub.enabled:  # no lubrication: no pair resistance, as in the force loop
        pi, pj = pi[:0], pj[:0]
    if mobile is None:
        index = np.arange(n, dtype=np.int32)
    else:
        mask = np.asarray(mobile, dtype=bool)
        if mask.shape != (n,):
            raise ValueError(f"mobile: expected a boolean mask of shape ({n},), got {mask.shape}")
        index = np.where(mask, np.cumsum(mask) - 1, -1).astype(np.int32)
    out = _core.resistance_csr(
        pos, rad, *box.core_args(), pi, pj, *lub.core_args(), index, float(self_drag),
        squeeze_network=squeeze_network,
    )  # fmt: skip
    size, indptr, indices, data = out[:4]
    R = scipy.sparse.csr_matrix((data, indices, indptr), shape=(size, size), copy=False)
    return (R, SqueezeCouplings(*out[4:])) if squeeze_network else R


class SqueezeCouplings(NamedTuple):
    """The squeeze couplings between mobile particles of a resistance matrix.

    Pair k couples the translations of block rows ``i[k]`` and ``j[k]`` by ``-b_k b_k^T``,
    ``b_k = sqrt(eta_f R_sq) n`` (its squeeze; the matrix's ij block holds it plus the
    sliding terms). With the matrix's diagonal 6x6 blocks they make the squeeze-network
    preconditioner (``plugin_src/core/squeeze_network.hpp``).
    """

    i: np.ndarray
    j: np.ndarray
    b: np.ndarray
