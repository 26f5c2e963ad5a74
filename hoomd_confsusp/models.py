"""Engine-independent model objects of a confined (or bulk) suspension under shear.

These are plain, frozen dataclasses: what a sphere species, a wall, a shear protocol, an
integrator and a whole shear-cell run *are*. Any engine (the embedded one in
:mod:`hoomd_confsusp.shear`, or the HOOMD-blue front end) builds its simulation from them,
and :meth:`ShearCellSpec.to_dict` gives the signac state point.

Units: lengths in the radius ``a`` of the largest species, the solvent viscosity
``eta_f``, and time in ``1/gammadot_0`` with ``gammadot_0 = gamma0 * omega`` the
amplitude of the imposed shear rate (steady shear: the shear rate); forces are then in
``eta_f a^2 gammadot_0`` and stresses in ``eta_f gammadot_0``. docs/physics.md tabulates
the unit of every parameter.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from hoomd_confsusp import _validate
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.lubrication import LubricationModel

SCHEMA_VERSION = 1

#: Default fraction of the isolated-sphere Stokes drag ``6 pi eta_f a`` (and ``8 pi eta_f
#: a^3``) of :class:`Overdamped`, :class:`Inertial` and ``confsusp shear --self-drag``.
#: The seed integrates inertial velocity Verlet with pair forces only (no one-body drag).
#: With 8a walls the overdamped integrator at 0.01 reproduces that drag-free inertial
#: model's |eta*| cycle by cycle (2.52 vs 2.55 at H/2a = 2.5, 1.58 vs 1.56 at H/2a = 3.5),
#: while 1 (the full drag of Fast Lubrication Dynamics) gives 2 to 3 times more (7.0 and
#: 5.3); see projects/confinement/convergence/. A weak drag makes the solve stiffer: the
#: ``"auto"`` solver then uses Cholesky.
DEFAULT_SELF_DRAG = 0.01

#: Largest ``Overdamped.max_strain_step`` the accuracy check allows. Measured on a
#: confined cell (H/2a = 2.5, phi = 0.52, 6a x 6a lubricating rough walls, 22 spheres, two
#: cycles at gamma0 = 1, the second analysed, self_drag 0.01): |eta*| = 4.31 with steps of
#: 1e-3, 4.44 / 4.40 with 4e-3 / 1e-2 (within 3.1 %), 3.69 / 3.84 / 3.49 with 0.02 / 0.03 /
#: 0.1 (11 to 19 % low; above about 0.03 the sampling interval caps the step).
ACCURATE_MAX_STRAIN_STEP = 1e-2
#: Largest ``Overdamped.max_displacement`` [a] the accuracy check allows: a fifth of the
#: lubrication range h_max = 0.1 a_ij (0.05 a for equal spheres), so that one step does not
#: jump through the near field. In the cell above a displacement step of 0.5 a with strain
#: steps of 1e-3 or 1e-2 gave |eta*| within 1 % of the reference (the strain step bound
#: the step there); a cell with faster non-affine motion is bound by this one.
ACCURATE_MAX_DISPLACEMENT = 1e-2


@dataclasses.dataclass(frozen=True)
class Species:
    """A sphere species.

    Attributes:
        name: particle type name in GSD files (must not start with "wall").
        radius: sphere radius [a] (the largest species should have radius 1).
        number_fraction: relative number of spheres of this species (normalised over
            all species).
        polydispersity: relative standard deviation of the radius (0: monodisperse);
            radii are drawn from a normal distribution truncated at +-3 sigma.
    """

    name: str = "A"
    radius: float = 1.0
    number_fraction: float = 1.0
    polydispersity: float = 0.0

    def __post_init__(self):
        if not self.name or self.name.startswith("wall"):
            raise ValueError(f"species.name: {self.name!r} is empty or starts with 'wall'")
        _validate.positive(f"species {self.name}: radius", self.radius)
        _validate.positive(f"species {self.name}: number_fraction", self.number_fraction)
        _validate.positive(f"species {self.name}: polydispersity", self.polydispersity, True)
        if self.polydispersity >= 0.3:
            raise ValueError(f"species {self.name}: polydispersity must be below 0.3")


def seed_bidisperse(number_ratio: float) -> tuple[Species, ...]:
    """The seed's bidisperse silica: 2 um and 1.3 um spheres, small:large number ratio r.

    Args:
        number_ratio: r = N_small / N_large (the seed uses 0, 1, 3).
    """
    _validate.positive("number_ratio", number_ratio, allow_zero=True)
    if number_ratio == 0:
        return (Species("A", 1.0, 1.0),)
    return (Species("A", 1.0, 1.0), Species("B", 0.65, float(number_ratio)))


@dataclasses.dataclass(frozen=True)
class Wall:
    """The confining walls (normal to y).

    Attributes:
        kind: ``"rough"`` (the seed's: dense arrays of fixed particles) or ``"smooth"``
            (planes).
        particle_diameter: diameter of the wall particles [in units of the largest
            suspension diameter] (seed: 0.1).
        lattice: ``"square"`` or ``"triangular"`` arrangement of wall particles, packed
            at contact.
        lubrication: whether wall particles (or planes) also lubricate suspension spheres
            (the seed: repulsion only). A smooth wall acts on each sphere near it through a
            virtual sphere of radius 1e6 a behind the plane, whose contact and lubrication
            are those of the plane (sphere-plane limit of the pair model).
    """

    kind: str = "rough"
    particle_diameter: float = 0.1
    lattice: str = "square"
    lubrication: bool = False

    def __post_init__(self):
        if self.kind not in ("rough", "smooth"):
            raise ValueError(f"wall.kind: expected 'rough' or 'smooth', got {self.kind!r}")
        if self.lattice not in ("square", "triangular"):
            raise ValueError(
                f"wall.lattice: expected 'square' or 'triangular', got {self.lattice!r}"
            )
        _validate.positive("wall.particle_diameter", self.particle_diameter)
        if self.particle_diameter > 1.0:
            raise ValueError("wall.particle_diameter: must not exceed the suspension diameter")


def _check_direction(direction) -> None:
    try:
        ok = math.isfinite(float(direction))
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"protocol.direction: expected a finite angle in degrees, got "
                         f"{direction!r}")  # fmt: skip


def shear_direction(protocol) -> np.ndarray:
    """Unit vector (3,) of the wall motion, (cos theta, 0, sin theta)."""
    theta = math.radians(float(getattr(protocol, "direction", 0.0)))
    return np.array([math.cos(theta), 0.0, math.sin(theta)])


@dataclasses.dataclass(frozen=True)
class OscillatoryShear:
    """Oscillatory shear by moving the walls: top-wall displacement u(t) = gamma0 H sin(omega t).

    Attributes:
        gamma0: strain amplitude (seed: 1; the seed's Brownian runs: 1.3).
        cycles: number of cycles to run (seed: 10).
        analysed_cycles: how many of the last cycles the rheology uses (seed: 1); a run
            shorter than that reports no rheology.
        moving: ``"top"`` (bottom wall fixed) or ``"both"`` (walls move by -+u/2).
        frequency: physical frequency [Hz], informational (seed: 1 Hz); the dynamics
            use omega = gammadot_0 / gamma0 in reduced time.
        direction: angle of the wall motion in the wall plane [degrees], from x towards
            z: the walls move along (cos, 0, sin) (the seed: 0; confined cells only).
    """

    _OMIT_AT_DEFAULT = ("direction",)

    gamma0: float = 1.0
    cycles: float = 10.0
    analysed_cycles: int = 1
    moving: str = "top"
    frequency: float = 1.0
    direction: float = 0.0

    def __post_init__(self):
        _check_direction(self.direction)
        _validate.positive("protocol.gamma0", self.gamma0)
        _validate.positive("protocol.cycles", self.cycles)
        if int(self.analysed_cycles) != self.analysed_cycles or self.analysed_cycles < 1:
            raise ValueError("protocol.analysed_cycles: must be a positive integer")
        if self.moving not in ("top", "both"):
            raise ValueError(f"protocol.moving: expected 'top' or 'both', got {self.moving!r}")

    @property
    def omega(self) -> float:
        """Angular frequency in reduced time units (gammadot_0 = gamma0 omega = 1)."""
        return 1.0 / self.gamma0

    @property
    def period(self) -> float:
        """Duration of one cycle in reduced time, 2 pi / omega."""
        return 2.0 * math.pi / self.omega

    @property
    def duration(self) -> float:
        """Total reduced time of the run."""
        return self.cycles * self.period

    def strain(self, t: float) -> float:
        """gamma(t) = gamma0 sin(omega t)."""
        return self.gamma0 * math.sin(self.omega * t)

    def strain_rate(self, t: float) -> float:
        """dgamma/dt = gamma0 omega cos(omega t)."""
        return self.gamma0 * self.omega * math.cos(self.omega * t)


@dataclasses.dataclass(frozen=True)
class SteadyShear:
    """Steady shear at unit rate (reduced time = strain) up to a total strain.

    Attributes:
        strain_total: accumulated strain to run.
        analysed_strain: the rheology averages over the last this much strain.
        moving: ``"top"`` or ``"both"``.
        direction: angle of the wall motion in the wall plane [degrees], from x towards
            z (confined cells only).
    """

    _OMIT_AT_DEFAULT = ("direction",)

    strain_total: float = 10.0
    analysed_strain: float = 5.0
    moving: str = "top"
    direction: float = 0.0

    def __post_init__(self):
        _check_direction(self.direction)
        _validate.positive("protocol.strain_total", self.strain_total)
        _validate.positive("protocol.analysed_strain", self.analysed_strain)
        if self.moving not in ("top", "both"):
            raise ValueError(f"protocol.moving: expected 'top' or 'both', got {self.moving!r}")

    @property
    def duration(self) -> float:
        """Total reduced time of the run."""
        return self.strain_total

    def strain(self, t: float) -> float:
        """gamma(t) = t."""
        return t

    def strain_rate(self, t: float) -> float:
        """dgamma/dt = 1."""
        return 1.0


@dataclasses.dataclass(frozen=True)
class NormalLoad:
    r"""A gap set by a normal load instead of prescribed: the walls move along y.

    The two walls move apart or together symmetrically, at -+W/2 (W = dH/dt), with W from
    the balance of the generalised force on the gap,

    .. math::

        Q - P_N A - \zeta_w W = 0, \qquad
        Q = \tfrac12 (F^{\rm susp\to top}_y - F^{\rm susp\to bottom}_y),

    Q being the mean outward force of the suspension on the walls (lubrication and
    contacts, solved together with the spheres' velocities, so the squeeze of the films
    at the walls is implicit), A = Lx Lz, and zeta_w the walls' own drag (their
    mobility's inverse). At a steady gap the load balances the suspension's normal
    stress on the walls, P_N = Q / A.

    Attributes:
        pressure: P_N, the load per wall area [eta_f gammadot_0] (positive squeezes):
            a number, or a time series ``((t0, P0), (t1, P1), ...)`` interpolated
            linearly in reduced time (held constant outside it).
        drag_per_area: zeta_w / A [eta_f / a]: how fast the gap follows an imbalance
            (a gap relaxes over about ``drag_per_area / |dP/dH|``, with P(H) the normal
            stress against gap).
    """

    pressure: float | tuple = 1.0
    drag_per_area: float = 1.0

    def __post_init__(self):
        _validate.positive("normal_load.drag_per_area", self.drag_per_area)
        if isinstance(self.pressure, tuple | list):
            pts = tuple(tuple(float(v) for v in p) for p in self.pressure)
            if not pts or any(len(p) != 2 for p in pts):
                raise ValueError("normal_load.pressure: a time series is a sequence of "
                                 "(time, pressure) pairs")  # fmt: skip
            t = np.array([p[0] for p in pts])
            if not np.all(np.isfinite(np.array(pts))) or np.any(np.diff(t) <= 0):
                raise ValueError("normal_load.pressure: times must be finite and increasing, "
                                 "pressures finite")  # fmt: skip
            object.__setattr__(self, "pressure", pts)
        else:
            try:
                ok = math.isfinite(float(self.pressure))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise ValueError(f"normal_load.pressure: expected a finite number or "
                                 f"(time, pressure) pairs, got {self.pressure!r}")  # fmt: skip
            object.__setattr__(self, "pressure", float(self.pressure))

    def at(self, t: float) -> float:
        """P_N at reduced time t."""
        if isinstance(self.pressure, float):
            return self.pressure
        ts, ps = zip(*self.pressure, strict=True)
        return float(np.interp(t, ts, ps))


@dataclasses.dataclass(frozen=True)
class Overdamped:
    """Overdamped (Stokes-limit) implicit integrator.

    Each step solves ``(R_lub + Z) (U - U_inf) = F_contact + F_wall + F_lub(U_inf)`` for the
    suspension velocities (wall particles carry their prescribed velocity), with Z the
    isolated-sphere Stokes drag ``self_drag * (6 pi eta a, 8 pi eta a^3)`` relative to the
    linear profile U_inf between the walls, then advances positions.

    Each step is the shorter of ``max_displacement / max|U - U_inf|`` and
    ``max_strain_step / |gammadot|``. Runs with steps above
    :data:`ACCURATE_MAX_STRAIN_STEP` or :data:`ACCURATE_MAX_DISPLACEMENT` (both 0.01)
    warn in ``summary.json`` and on stderr: the accuracy check found |eta*| within 3.1 %
    of a 1e-3 reference up to 0.01 and 11 to 19 % low at 0.02 to 0.1.

    Attributes:
        max_displacement: largest non-affine displacement per step [a] (sets dt).
        max_strain_step: largest strain increment per step.
        self_drag: fraction of the isolated-sphere Stokes drag (default
            :data:`DEFAULT_SELF_DRAG` = 0.01, which matches the seed's drag-free inertial
            model; 1: the full one-body drag of Fast Lubrication Dynamics and LF_DEM; a
            small value keeps the problem non-singular, and leaves walls without
            lubrication almost unable to shear the suspension).
        tolerance: relative residual of the iterative solve. 1e-6 is enough for the
            trajectory (measured: the stress after 35 steps of an N = 2000 confined cell
            and 229 steps of a medium-study cell changed by 1e-7 and 1e-6 relative,
            positions by 4e-6 a) and runs 1.8 times faster with the full drag, 13 %
            faster with the default weak drag; the default stays 1e-8 because the
            tolerance is part of a state point (the studies' jobs were made with it).
        solver: ``"cholesky"`` (sparse direct, CHOLMOD via cholespy, factorised at
            every step), ``"reused_cholesky"`` (conjugate gradients preconditioned by
            an earlier step's Cholesky factor, which the small change of the matrix
            per step makes converge in a few iterations; refactorised when they do
            not), ``"cg"`` (conjugate gradients, warm-started, preconditioned by the
            squeeze network: each sphere's 6x6 block plus the squeeze couplings between
            spheres, plugin_src/core/squeeze_network.hpp; 14-20 iterations per
            step), ``"block_jacobi_cg"`` (the same with the 6x6 blocks alone, about 130
            iterations; kept for comparison), or ``"auto"``: CG above 250 spheres
            when self_drag >= 0.1 (the drag bounds the spectrum from below), else the
            reused Cholesky factor (see benchmarks/bench_sparse_solvers.py: CHOLMOD's
            fill-in grows fast with N).
    """

    max_displacement: float = 1e-3
    max_strain_step: float = 1e-3
    self_drag: float = DEFAULT_SELF_DRAG
    tolerance: float = 1e-8
    solver: str = "auto"

    def __post_init__(self):
        if self.solver not in ("auto", "cholesky", "reused_cholesky", "cg", "block_jacobi_cg"):
            raise ValueError(
                "integrator.solver: expected 'auto', 'cholesky', 'reused_cholesky', 'cg' or "
                f"'block_jacobi_cg', got {self.solver!r}"
            )
        _validate.positive("integrator.max_displacement", self.max_displacement)
        _validate.positive("integrator.max_strain_step", self.max_strain_step)
        _validate.positive("integrator.self_drag", self.self_drag)
        _validate.positive("integrator.tolerance", self.tolerance)


@dataclasses.dataclass(frozen=True)
class Inertial:
    """Velocity-Verlet integrator with particle inertia (the seed's method).

    The particle density follows from the Stokes number St = rho gammadot_0 a^2 / eta_f.
    The time step is ``safety`` times the shortest of the lubrication damping time
    ``m / (eta R_sq(h_min))`` and the contact period ``sqrt(m / k)``.

    With ``squeeze="implicit"`` the squeeze term of the pair lubrication,
    F_i = -eta R_sq (n . (v_i - v_j) - u) n, is taken backward-Euler in each half kick
    (``plugin_src/core/implicit_squeeze.hpp``): (M + dt/2 D) v' = M v + dt/2 D u, with D
    the squeeze resistances and u the normal velocity of a partner's frame (a wall
    particle's, a Lees-Edwards image's), solved by conjugate gradients. That kick is
    stable at any step and gives the overdamped limit of pairs whose damping time is
    shorter than the step, so the step is set by the next stiffest rates instead: the
    sliding and rolling lubrication at h_min (about 60 times slower per pair than the
    squeeze at St = 0.01 for equal spheres; counted twice for a sphere's neighbours), the
    contact spring and the one-body drag: 22 times the explicit step. Bulk and
    particle-wall cells sheared along x (the C++ loop) only.

    With ``lubrication="implicit"`` (and ``squeeze="implicit"``) every mode of the pair
    lubrication (squeeze, sliding, rolling, their couplings) is taken backward-Euler in
    each half kick (``plugin_src/core/implicit_lubrication.hpp``):
    (M + dt/2 R) U' = M U + dt/2 b, with U the velocities and angular velocities, M the
    masses and moments of inertia, R the lubrication resistance matrix and b the
    lubrication forces of the partners' frames at U = 0; the contacts and the drag stay
    explicit, and the step is ``safety`` times the contact period sqrt(m / k) (and the
    drag time): about 21 times the implicit squeeze's at St = 0.01. Same geometries.

    Attributes:
        stokes_number: St (seed: Re = 0.01).
        safety: fraction of the stability estimate used as the time step (measured on a
            bulk phi = 0.50 cell at St = 0.01: 0.2 and 0.5 give the same trajectory to 3
            digits, 1 is stable but less accurate, 2 blows up).
        self_drag: fraction of the isolated-sphere Stokes drag, as in :class:`Overdamped`
            (default :data:`DEFAULT_SELF_DRAG`; the seed's model is 0).
        squeeze: ``"explicit"`` (velocity Verlet, the seed's) or ``"implicit"`` (the
            squeeze damping backward-Euler in each half kick; a longer stable step).
        lubrication: ``"explicit"`` (the other modes as the seed's; the squeeze as
            ``squeeze`` says) or ``"implicit"`` (every lubrication mode backward-Euler;
            needs ``squeeze="implicit"``).
    """

    _OMIT_AT_DEFAULT = ("squeeze", "lubrication")

    stokes_number: float = 0.01
    safety: float = 0.5
    self_drag: float = DEFAULT_SELF_DRAG
    squeeze: str = "explicit"
    lubrication: str = "explicit"

    def __post_init__(self):
        _validate.positive("integrator.stokes_number", self.stokes_number)
        _validate.positive("integrator.safety", self.safety)
        _validate.positive("integrator.self_drag", self.self_drag, allow_zero=True)
        if self.safety > 0.5:
            raise ValueError(
                "integrator.safety: must not exceed 0.5 (several near contacts share a sphere)"
            )
        if self.squeeze not in ("explicit", "implicit"):
            raise ValueError(f"integrator.squeeze: {self.squeeze!r}; use 'explicit' or 'implicit'")
        if self.lubrication not in ("explicit", "implicit"):
            raise ValueError(
                f"integrator.lubrication: {self.lubrication!r}; use 'explicit' or 'implicit'"
            )
        if self.lubrication == "implicit" and self.squeeze != "implicit":
            raise ValueError(
                "integrator.lubrication='implicit' takes the squeeze implicitly too: "
                "set squeeze='implicit' as well"
            )


def _to_plain(obj) -> Any:
    if dataclasses.is_dataclass(obj):
        omit = getattr(type(obj), "_OMIT_AT_DEFAULT", ())
        d = {f.name: _to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)
             if not (f.name in omit and getattr(obj, f.name) == f.default)}  # fmt: skip
        d["type"] = type(obj).__name__
        return d
    if isinstance(obj, tuple | list):
        return [_to_plain(x) for x in obj]
    return obj


_TYPES = {
    cls.__name__: cls
    for cls in (Species, Wall, OscillatoryShear, SteadyShear, Overdamped, Inertial, NormalLoad,
                LubricationModel, ContactModel)
}  # fmt: skip


def _from_plain(d):
    if isinstance(d, dict) and "type" in d:
        cls = _TYPES.get(d["type"])
        if cls is None:
            raise ValueError(f"unknown model type {d['type']!r} in the state point")
        return cls(**{k: _from_plain(v) for k, v in d.items() if k != "type"})
    if isinstance(d, list):
        return tuple(_from_plain(x) for x in d)
    return d


@dataclasses.dataclass(frozen=True)
class ShearCellSpec:
    """Everything that defines one shear-cell run (the signac state point).

    Attributes:
        gap: normalised gap H / 2a, the wall-to-wall distance over the largest diameter
            (for rough walls measured between the planes through the wall-particle
            surfaces facing the fluid). ``None`` gives a bulk Lees-Edwards box.
        phi: volume fraction of the spheres in the gap (bulk: in the box).
        Lx: box length along the flow [a] (seed: 60).
        Lz: box length along the vorticity [a] (seed: 60).
        species: the sphere species.
        wall: the walls (ignored for bulk).
        lubrication: the lubrication model.
        contact: the contact law.
        protocol: :class:`OscillatoryShear` or :class:`SteadyShear`.
        integrator: :class:`Overdamped` or :class:`Inertial`.
        seed: random seed of the initial configuration.
        replica: replica index (only distinguishes state points).
        frames_per_cycle: GSD frames per cycle (steady shear: per unit strain).
        samples_per_cycle: logged stress samples per cycle (per unit strain).
        normal_load: :class:`NormalLoad` to let the gap follow a normal load (confined,
            overdamped); None (the default) keeps the gap fixed at ``gap``, which is
            then the initial gap.
    """

    _OMIT_AT_DEFAULT = ("normal_load",)

    gap: float | None = 4.0
    phi: float = 0.52
    Lx: float = 20.0
    Lz: float = 20.0
    species: tuple[Species, ...] = (Species(),)
    wall: Wall = Wall()
    lubrication: LubricationModel = LubricationModel()
    contact: ContactModel = ContactModel()
    protocol: OscillatoryShear | SteadyShear = OscillatoryShear()
    integrator: Overdamped | Inertial = Overdamped()
    seed: int = 0
    replica: int = 0
    frames_per_cycle: int = 10
    samples_per_cycle: int = 200
    normal_load: NormalLoad | None = None

    def __post_init__(self):
        object.__setattr__(self, "species", tuple(self.species))
        if not self.species:
            raise ValueError("species: at least one species is needed")
        names = [s.name for s in self.species]
        if len(set(names)) != len(names):
            raise ValueError(f"species: names must be distinct, got {names}")
        _validate.positive("phi", self.phi)
        if self.phi >= 0.64:
            raise ValueError(f"phi: {self.phi} is at or above random close packing (0.64)")
        _validate.positive("Lx", self.Lx)
        _validate.positive("Lz", self.Lz)
        if self.gap is not None:
            _validate.positive("gap", self.gap)
            if self.gap < 1.0:
                raise ValueError(
                    f"gap: H/2a = {self.gap} is smaller than one particle diameter; use gap >= 1"
                )
        if self.normal_load is not None:
            if self.gap is None:
                raise ValueError("normal_load: a bulk box has no walls to load; give a gap")
            if not isinstance(self.integrator, Overdamped):
                raise ValueError("normal_load: the load-controlled gap needs the overdamped "
                                 "integrator")  # fmt: skip
            if not isinstance(self.normal_load, NormalLoad):
                raise ValueError("normal_load: expected a NormalLoad")
        if self.gap is None and float(getattr(self.protocol, "direction", 0.0)) != 0.0:
            raise ValueError(
                "protocol.direction: a bulk Lees-Edwards box shears along x only (the bulk "
                "is isotropic in the x-z plane, so its reference needs no other direction); "
                "use direction 0"
            )
        for name, low in (("frames_per_cycle", 1), ("samples_per_cycle", 4), ("seed", 0),
                          ("replica", 0)):  # fmt: skip
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
                raise ValueError(f"{name}: expected an integer >= {low}, got {value!r}")

    @property
    def bulk(self) -> bool:
        """True for a Lees-Edwards box without walls."""
        return self.gap is None

    def to_dict(self) -> dict:
        """Plain JSON-serialisable dict (the signac state point), with a schema version."""
        d = _to_plain(self)
        d["schema_version"] = SCHEMA_VERSION
        return d

    @classmethod
    def from_dict(cls, d: dict) -> ShearCellSpec:
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        version = d.pop("schema_version", SCHEMA_VERSION)
        if version != SCHEMA_VERSION:
            raise ValueError(f"state point schema version {version} is not {SCHEMA_VERSION}")
        d.pop("type", None)
        return cls(**{k: _from_plain(v) for k, v in d.items()})
