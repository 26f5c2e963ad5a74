r"""Exchange of particles with a reservoir: grand-canonical moves between Brownian steps.

The seed's gap is open at its sides to a bulk suspension that holds the osmotic pressure;
the number of spheres in the gap follows from the balance with that reservoir rather than
being prescribed. Here the reservoir is coupled through its chemical potential:
every ``interval`` Brownian steps the engine makes ``attempts`` Monte Carlo insertion or
deletion attempts (half each on average) with the grand-canonical Metropolis rule

.. math::

    \mathrm{acc}(N \to N+1) = \min\!\left[1, \frac{zV}{N+1}\, e^{-\beta\Delta U}\right],
    \qquad
    \mathrm{acc}(N \to N-1) = \min\!\left[1, \frac{N}{zV}\, e^{-\beta\Delta U}\right],

trial positions uniform in the volume V the suspension can reach (slab: :math:`L_x H
L_z`, centres between the wall planes), :math:`\Delta U` the change of the wall energy
(an insertion overlapping a sphere, centre distance below :math:`a_i + a_j`, is
rejected: hard spheres), :math:`\beta = 1/k_BT` with the engine's ``kT``. The activity is
the number density of an ideal gas at the reservoir's chemical potential,
:math:`z = e^{\beta\mu}/\Lambda^3` [1/a^3]. Given the reservoir's volume fraction
:math:`\phi_r` (spheres of radius a, number density :math:`\rho_r = 3\phi_r / 4\pi a^3`),
Carnahan-Starling fixes it:

.. math::

    z = \rho_r\, e^{\beta\mu_{\rm ex}(\phi_r)}, \qquad
    \beta\mu_{\rm ex} = \frac{8\phi - 9\phi^2 + 3\phi^3}{(1-\phi)^3}, \qquad
    \frac{p_r}{\rho_r k_BT} = \frac{1 + \phi + \phi^2 - \phi^3}{(1-\phi)^3}.

Why this and not open side regions: the cell is periodic in x and z, with walls that span
the box; an explicit reservoir would need wall edges, a bulk region several times the gap's
volume that stays at phi_r while it feeds the gap (it is itself canonical and drifts), and
diffusive equilibration over its length (tau ~ L^2 / D, hundreds of tau_D). The
insertion/deletion move holds the chemical potential exactly at no extra volume, and its
detailed balance with the grand-canonical weight makes the gap's equilibrium the one in
contact with the reservoir: the wall pressure equals p_r in a wide gap, and the gap's
number of spheres responds to its width as in the seed's open gap.

Limits: the insertion probability is about :math:`e^{-\beta\mu_{\rm ex}}`, 1e-3 at phi_r =
0.35 and 1e-6 at 0.45, so the exchange is practical up to phi_r ~ 0.4 (the summary reports
the acceptance); at the seed's phi = 0.52 (above freezing, 0.494) it is not. The rule is an
equilibrium one: under shear the gap's normal stress is no longer the reservoir's
pressure, so by default the exchange is off while the cell is sheared
(``during_shear=False``).

Units: lengths in a (the radius of the large spheres), activities in 1/a^3, pressures in
kT/a^3.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hoomd_confsusp import _core, _validate

#: Largest reservoir volume fraction accepted (the Carnahan-Starling fluid beyond the
#: freezing point 0.494 is metastable; insertions are rarer than 1e-7 there).
PHI_MAX = 0.5


def carnahan_starling(phi: float) -> tuple[float, float]:
    """(Z = p / (rho kT), beta mu_ex) of the Carnahan-Starling fluid at volume fraction phi."""
    return _core.carnahan_starling(float(phi))


def _as_tuple(name: str, value) -> tuple[float, ...]:
    vals = (value,) if np.ndim(value) == 0 else tuple(value)
    if not vals:
        raise ValueError(f"{name}: expected at least one value")
    return tuple(_validate.positive(f"{name}", v) for v in vals)


@dataclasses.dataclass(frozen=True)
class Reservoir:
    r"""A reservoir of hard spheres that exchanges particles with the Brownian cell.

    Give exactly one of ``phi`` (the reservoir's volume fraction; one species) and
    ``activity`` (z, per species). See the module docstring for the acceptance rules.

    Attributes:
        phi: reservoir volume fraction phi_r, 0 < phi_r < 0.5; the activity follows from
            Carnahan-Starling, :math:`z = \rho_r \exp[(8\phi - 9\phi^2 + 3\phi^3)/(1-\phi)^3]`
            with :math:`\rho_r = 3\phi_r / (4\pi a^3)`.
        activity: z = exp(beta mu) / Lambda^3 [1/a^3]: a number, or one per species
            (``radius`` then lists the species, large first). The ideal-gas limit is
            :math:`\langle N\rangle = zV`.
        radius: radius of the exchanged spheres [a] (one per species with ``activity``);
            spheres of other radii stay in the cell and are never deleted.
        interval: Brownian steps between two exchange rounds (k >= 1).
        attempts: insertion/deletion attempts per round (m >= 1).
        during_shear: exchange also while the cell is sheared (the driver's shear stage).
    """

    phi: float | None = None
    activity: float | tuple[float, ...] | None = None
    radius: float | tuple[float, ...] = 1.0
    interval: int = 10
    attempts: int = 100
    during_shear: bool = False

    def __post_init__(self):
        if (self.phi is None) == (self.activity is None):
            raise ValueError(
                "reservoir: give exactly one of phi (the reservoir's volume fraction) and "
                "activity (z = exp(beta mu) / Lambda^3)"
            )
        radii = _as_tuple("reservoir.radius", self.radius)
        if len(set(radii)) != len(radii):
            raise ValueError(f"reservoir.radius: the species radii {radii} must differ")
        if self.phi is not None:
            try:
                phi = float(self.phi)
            except (TypeError, ValueError):
                raise ValueError(f"reservoir.phi: expected a number, got {self.phi!r}") from None
            if not (0.0 < phi < PHI_MAX):  # also catches NaN
                raise ValueError(
                    f"reservoir.phi: {self.phi!r} is outside (0, {PHI_MAX}); give the "
                    "reservoir's volume fraction of the fluid (Carnahan-Starling), e.g. 0.3"
                )
            if len(radii) != 1:
                raise ValueError(
                    "reservoir.phi: a bidisperse reservoir needs a mixture equation of state, "
                    "which is not implemented; give one activity per species instead "
                    "(activity=(z_large, z_small), radius=(a_large, a_small))"
                )
            object.__setattr__(self, "phi", phi)
        else:
            z = _as_tuple("reservoir.activity", self.activity)
            if len(z) != len(radii):
                raise ValueError(
                    f"reservoir.activity: {len(z)} activities for {len(radii)} species radii "
                    f"{radii}; give one per species"
                )
            object.__setattr__(self, "activity", z[0] if len(z) == 1 else z)
        object.__setattr__(self, "radius", radii[0] if len(radii) == 1 else radii)
        for name in ("interval", "attempts"):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v or v < 1:
                raise ValueError(
                    f"reservoir.{name}: expected a positive integer, got {v!r} (interval: "
                    "Brownian steps between exchange rounds; attempts: moves per round)"
                )
            object.__setattr__(self, name, int(v))
        object.__setattr__(self, "during_shear", bool(self.during_shear))

    @property
    def radii(self) -> tuple[float, ...]:
        """The exchanged species' radii [a], large first as given."""
        return _as_tuple("reservoir.radius", self.radius)

    def activities(self) -> np.ndarray:
        """Activity z_s of each species [1/a^3]."""
        if self.activity is not None:
            return np.array(_as_tuple("reservoir.activity", self.activity))
        _, mu_ex = carnahan_starling(self.phi)
        a = self.radii[0]
        return np.array([self.phi / (4.0 / 3.0 * math.pi * a**3) * math.exp(mu_ex)])

    def reservoir_phi(self) -> float | None:
        """The reservoir's volume fraction phi_r.

        ``phi``, or (one species) the Carnahan-Starling fluid whose activity is
        ``activity``; None for several species.
        """
        if self.phi is not None:
            return self.phi
        if len(self.radii) != 1:
            return None
        v = 4.0 / 3.0 * math.pi * self.radii[0] ** 3
        target = math.log(float(self.activities()[0]) * v)  # ln(phi) + beta mu_ex(phi)

        def f(phi):
            return math.log(phi) + carnahan_starling(phi)[1] - target

        lo, hi = 1e-300, 0.999
        for _ in range(200):  # f increases monotonically
            mid = math.sqrt(lo * hi) if hi < 1e-3 else 0.5 * (lo + hi)
            lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
        return 0.5 * (lo + hi)

    def pressure(self, kT: float = 1.0) -> float | None:
        """The reservoir's osmotic pressure p_r = rho_r kT Z(phi_r) [kT/a^3] (one species)."""
        phi = self.reservoir_phi()
        if phi is None:
            return None
        z_cs, _ = carnahan_starling(phi)
        return phi / (4.0 / 3.0 * math.pi * self.radii[0] ** 3) * kT * z_cs

    def to_dict(self) -> dict:
        """Plain-JSON dictionary (tuples as lists)."""
        d = dataclasses.asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict) -> Reservoir:
        """Inverse of :meth:`to_dict`."""
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})
