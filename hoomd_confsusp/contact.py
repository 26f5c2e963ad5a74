"""Short-range repulsion: contact springs, the Heyes-Melrose rule and the seed's wall.

Contact between overlapping spheres (overlap ``delta = a_i + a_j - |r_ij| > 0``), force on i
along ``n = r_ij/|r_ij|``:

* Hookean: ``F = k delta``, ``U = k delta^2 / 2``;
* Hertzian: ``F = k delta (delta / a_ij)^(1/2)``, ``U = (2/5) k delta^(5/2) / a_ij^(1/2)``,

with ``a_ij = a_i a_j / (a_i + a_j)`` and ``k`` in force per length in both laws.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

from hoomd_confsusp import _core, _validate

CONTACT_LAWS = {"hookean": 0, "hertzian": 1}


@dataclasses.dataclass(frozen=True)
class ContactModel:
    """Repulsive contact force between overlapping spheres.

    Attributes:
        law: ``"hookean"`` (the seed's linear spring) or ``"hertzian"``.
        stiffness: k [force/length: eta_f a gammadot_0 in reduced units, so that
            ``F = k delta`` is in eta_f a^2 gammadot_0, the unit in which the Stokes
            drag of a sphere of radius a moving at a gammadot_0 is 6 pi]. It must keep
            overlaps small: check the mean and maximum overlap a run reports.
    """

    law: str = "hookean"
    stiffness: float = 1.0e4

    def __post_init__(self):
        if self.law not in CONTACT_LAWS:
            raise ValueError(
                f"contact.law: expected one of {sorted(CONTACT_LAWS)}, got {self.law!r}"
            )
        _validate.positive("contact.stiffness", self.stiffness)

    def core_args(self) -> tuple:
        """(law code, stiffness) for the compiled core."""
        return (CONTACT_LAWS[self.law], self.stiffness)

    def force(self, delta: float, a_ij: float) -> float:
        """Magnitude of the repulsion at overlap ``delta`` (0 if delta <= 0)."""
        return _core.contact_force(*self.core_args(), float(delta), float(a_ij))[0]

    def energy(self, delta: float, a_ij: float) -> float:
        """Elastic energy stored at overlap ``delta``."""
        return _core.contact_force(*self.core_args(), float(delta), float(a_ij))[1]


class HeyesMelroseMove(NamedTuple):
    """Result of the Heyes-Melrose rule for one overlapping pair.

    Attributes:
        force: equivalent pair force on i along n, ``delta / (dt (1/zeta_i + 1/zeta_j))``.
        displacement_i: move of i along +n.
        displacement_j: move of j along -n (the two add up to the overlap).
    """

    force: float
    displacement_i: float
    displacement_j: float


def heyes_melrose(delta: float, zeta_i: float, zeta_j: float, dt: float) -> HeyesMelroseMove:
    """Heyes-Melrose hard-sphere correction of one pair after a free step.

    Args:
        delta: overlap a_i + a_j - |r_ij| (no move if <= 0).
        zeta_i: Stokes drag coefficient of i (6 pi eta a_i).
        zeta_j: Stokes drag coefficient of j.
        dt: time step.
    """
    _validate.positive("zeta_i", zeta_i)
    _validate.positive("zeta_j", zeta_j)
    _validate.positive("dt", dt)
    return HeyesMelroseMove(*_core.heyes_melrose(float(delta), zeta_i, zeta_j, dt))


@dataclasses.dataclass(frozen=True)
class WallLJ:
    r"""The seed's purely repulsive, force-shifted Lennard-Jones wall.

    .. math::

        V(r) = 4\epsilon\left[(\sigma/r)^{12} - \alpha(\sigma/r)^6\right]
               - (r - r_c) V_{LJ}'(r_c) - V_{LJ}(r_c), \quad r < r_c

    with r the distance from the wall plane to the particle centre. The seed uses
    ``alpha = 0``, ``sigma = a``, ``r_cut = a`` and ``epsilon = kT Pe``.

    Attributes:
        epsilon: energy scale [kT Pe in the seed].
        sigma: length scale [a].
        alpha: attraction switch (0: purely repulsive).
        r_cut: cut-off distance from the wall [a].
    """

    epsilon: float = 1.0
    sigma: float = 1.0
    alpha: float = 0.0
    r_cut: float = 1.0

    def __post_init__(self):
        _validate.positive("wall.epsilon", self.epsilon)
        _validate.positive("wall.sigma", self.sigma)
        _validate.positive("wall.r_cut", self.r_cut)

    def force(self, r: float) -> float:
        """Repulsive force along the wall normal at distance r > 0 (0 beyond r_cut)."""
        _validate.positive("r", r)
        return _core.wall_lj(self.epsilon, self.sigma, self.alpha, self.r_cut, float(r))[0]

    def energy(self, r: float) -> float:
        """Wall energy at distance r > 0."""
        _validate.positive("r", r)
        return _core.wall_lj(self.epsilon, self.sigma, self.alpha, self.r_cut, float(r))[1]
