r"""Overdamped Brownian dynamics of hard spheres with the Heyes-Melrose rule.

Equation of motion of sphere i (radius :math:`a_i`, Stokes drag
:math:`\zeta_i = \zeta_0 a_i / a`), Euler-Maruyama over a step :math:`\Delta t`:

.. math::

    \mathbf{x}_i^* = \mathbf{x}_i + \Delta\gamma\, y_i\, \mathbf{e}_x
        + \sqrt{2 k_B T \Delta t / \zeta_i}\; \mathbf{W}_i
        + \frac{\Delta t}{\zeta_i} \mathbf{F}^{\rm wall}_i ,

with :math:`\mathbf{W}_i` standard normal, :math:`\Delta\gamma` the strain increment of
the background flow :math:`u_\infty = \dot\gamma(t)\, y\, \mathbf{e}_x` (y from the box
centre), and the wall force taken implicitly (backward Euler; see
``plugin_src/core/brownian_physics.hpp``). Then every pair that overlaps at
:math:`\mathbf{x}^*` (overlap :math:`\delta = a_i + a_j - r_{ij} > 0`) is separated
along its line of centres, sphere i by :math:`\delta\, \zeta_i^{-1} / (\zeta_i^{-1} +
\zeta_j^{-1})` (half the overlap for equal spheres): the Heyes-Melrose rule. It is the
displacement an equivalent pair force :math:`F_{ij} = \delta / [\Delta t (\zeta_i^{-1} +
\zeta_j^{-1})]` would cause in one step, and the interparticle (hard-sphere) stress is the
virial of those forces. All pairs are corrected from the same configuration (a Jacobi
sweep); a sphere pushed out of several overlaps at once can be pushed into others, so
the sweep is repeated (at most ``max_sweeps`` times) until no pair overlaps by more than
``overlap_tolerance`` (a_i + a_j), every sweep's forces adding to the virial. One sweep
is the seed's rule (``max_sweeps=1``); it leaves overlaps of up to 0.09 (a_i + a_j) in
the configurations of a sheared slab at phi = 0.52 (README recipe), the repeated sweeps
under 0.002, and they bring the equilibrium pressure closer to Carnahan-Starling at
every time step,

.. math::

    \sigma^{\rm HS} = -\frac{1}{V} \sum_{\rm pairs} \mathbf{r}_{ij} \otimes \mathbf{F}_{ij},
    \qquad \Pi = n k_B T + \frac{1}{3V} \sum_{\rm pairs} \mathbf{r}_{ij}\cdot\mathbf{F}_{ij},

with V the volume the suspension can reach (slab: :math:`L_x H L_z`, H wall-to-wall).

With a :class:`~hoomd_confsusp.brownian.reservoir.Reservoir`, grand-canonical insertion
and deletion attempts run between the steps (every ``reservoir.interval`` steps,
``reservoir.attempts`` each time, or on demand with :meth:`BrownianSimulation.exchange`),
so that N follows the reservoir's chemical potential; the particle arrays then change
length and order, and :attr:`BrownianSimulation.tags` follows each sphere.

Units: lengths in the reference radius a (the radii are given in a), energies in the
``kT`` you pass, drag in ``drag`` = :math:`\zeta_0 = 6\pi\eta_f a`. The diffusion time is
:math:`\tau_D = \zeta_0 a^2 / k_BT`; with the defaults (kT = drag = 1) times are in
:math:`\tau_D` and stresses in :math:`k_BT/a^3`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from hoomd_confsusp import _core, _validate
from hoomd_confsusp.box import Box
from hoomd_confsusp.brownian.reservoir import Reservoir
from hoomd_confsusp.contact import WallLJ


class OverlapError(ValueError):
    """The time step produced overlaps larger than the accepted fraction of contact."""


@dataclasses.dataclass(frozen=True)
class BrownianWalls:
    """The seed's two flat, purely repulsive walls of the confined slab.

    The walls are the planes ``y = -H/2`` and ``y = +H/2`` (H = the slab box's ``Ly``,
    measured wall plane to wall plane; the normalised gap is H / 2a). A sphere centre at
    distance r < r_cut from a plane feels the force-shifted LJ repulsion of
    :class:`hoomd_confsusp.contact.WallLJ` (seed: alpha = 0, sigma = a, r_cut = a,
    epsilon = kT Pe), so sphere surfaces touch the planes at contact.

    Attributes:
        potential: the wall potential (epsilon in the same energy unit as kT).
        implicit: integrate the wall force by backward Euler (stable at any dt; the
            default) or explicitly (forward Euler, needs dt < 2 zeta / V'').
    """

    potential: WallLJ
    implicit: bool = True

    @classmethod
    def seed(cls, kT: float = 1.0, Pe: float = 1700.0, implicit: bool = True) -> BrownianWalls:
        """The seed's wall: epsilon = kT Pe, sigma = r_cut = a, alpha = 0."""
        kT = _validate.positive("kT", kT)
        Pe = _validate.positive("Pe", Pe)
        return cls(WallLJ(epsilon=kT * Pe, sigma=1.0, alpha=0.0, r_cut=1.0), implicit)


@dataclasses.dataclass
class StepAverages:
    """Averages over the steps since the previous call of ``BrownianSimulation.averages``.

    Attributes:
        steps: number of steps averaged.
        stress_hard_sphere: (3, 3) mean interparticle stress sigma^HS [kT/a^3 with the
            default units]; negative diagonal = compressive.
        pressure_hard_sphere: -tr(sigma^HS)/3, the virial part of the osmotic pressure.
        pressure_ideal: mean n kT.
        wall_force_bottom: mean normal force per area the suspension exerts on the
            bottom wall (positive pushes the wall outward) [kT/a^3].
        wall_force_top: the same for the top wall.
        overlap_mean: mean overlap of the pairs the rule corrected [a] (first sweep).
        overlap_max: largest overlap over (a_i + a_j) that a free step created (first
            sweep; set by the time step, removed by the sweeps).
        sweeps_per_step: mean Heyes-Melrose sweeps per step.
        sweeps_max: most sweeps in one step.
        unconverged_steps: steps that ended with an overlap above ``overlap_tolerance``
            (``max_sweeps`` reached).
        overlaps_per_step: corrected pairs per step.
        wall_contacts_per_step: sphere-wall interactions per step.
        rebuilds: pair-list rebuilds.
        n_mean: mean number of spheres over the steps.
        phi_mean: mean volume fraction over the steps.
        insert_attempts: grand-canonical insertion attempts (with a reservoir).
        insert_accepted: accepted insertions.
        delete_attempts: deletion attempts.
        delete_accepted: accepted deletions.
    """

    steps: int
    stress_hard_sphere: np.ndarray
    pressure_hard_sphere: float
    pressure_ideal: float
    wall_force_bottom: float
    wall_force_top: float
    overlap_mean: float
    overlap_max: float
    overlaps_per_step: float
    wall_contacts_per_step: float
    rebuilds: int
    sweeps_per_step: float = 1.0
    sweeps_max: int = 1
    unconverged_steps: int = 0
    n_mean: float = 0.0
    phi_mean: float = 0.0
    insert_attempts: int = 0
    insert_accepted: int = 0
    delete_attempts: int = 0
    delete_accepted: int = 0

    @property
    def pressure(self) -> float:
        """Osmotic pressure n kT + virial part."""
        return self.pressure_ideal + self.pressure_hard_sphere


class BrownianSimulation:
    """Heyes-Melrose Brownian dynamics of spheres in a slab or a Lees-Edwards box.

    Args:
        positions: (N, 3) initial centres [a], overlap-free (or nearly).
        radii: (N,) radii [a].
        box: ``"slab"`` (needs ``walls``; Ly = H) or ``"lees_edwards"`` (no walls).
        walls: the wall model of a slab.
        kT: thermal energy (> 0).
        drag: Stokes drag zeta_0 = 6 pi eta_f a of a sphere of radius a (> 0).
        seed: random seed (numpy ``default_rng``); see :meth:`reseed`.
        skin: pair-list skin [a] (default 0.4 a_min).
        max_overlap: largest overlap accepted in one step, as a fraction of the contact
            distance a_i + a_j (default 0.2); larger means dt is too large and raises
            :class:`OverlapError`.
        max_sweeps: Heyes-Melrose sweeps allowed per step (1: the seed's single pass).
        overlap_tolerance: the sweeps stop once no pair overlaps by more than this
            fraction of a_i + a_j.
        reservoir: exchange spheres with this reservoir (grand-canonical moves); then
            ``positions`` may be empty, shape (0, 3).

    Raises:
        ValueError: on bad input (non-positive kT or drag, a slab without walls, spheres
            outside the gap, ...).
    """

    def __init__(
        self,
        positions,
        radii,
        box: Box,
        walls: BrownianWalls | None = None,
        kT: float = 1.0,
        drag: float = 1.0,
        seed: int = 0,
        skin: float | None = None,
        max_overlap: float = 0.2,
        max_sweeps: int = 100,
        overlap_tolerance: float = 1e-3,
        reservoir: Reservoir | None = None,
    ):
        pos = _validate.as_vectors("positions", positions)
        rad = _validate.as_radii("radii", radii, pos.shape[0])
        if reservoir is not None and not isinstance(reservoir, Reservoir):
            raise ValueError(
                f"reservoir: expected a hoomd_confsusp.brownian.Reservoir, got "
                f"{type(reservoir).__name__}"
            )
        if pos.shape[0] == 0 and reservoir is None:
            raise ValueError("positions: no spheres (an empty cell needs a reservoir)")
        sizes = np.concatenate([rad, reservoir.radii if reservoir is not None else []])
        self.kT = _validate.positive("kT", kT)
        self.drag = _validate.positive("drag", drag)
        self.max_overlap = _validate.positive("max_overlap", max_overlap)
        if self.max_overlap >= 1.0:
            raise ValueError(
                f"max_overlap: must be below 1 (a fraction of a_i + a_j), got {max_overlap}"
            )
        if int(max_sweeps) != max_sweeps or max_sweeps < 1:
            raise ValueError(f"max_sweeps: expected an integer >= 1, got {max_sweeps!r}")
        self.max_sweeps = int(max_sweeps)
        self.overlap_tolerance = _validate.positive("overlap_tolerance", overlap_tolerance,
                                                    allow_zero=True)  # fmt: skip
        if not isinstance(box, Box):
            raise ValueError(f"box: expected a hoomd_confsusp.box.Box, got {type(box).__name__}")
        if box.kind == "slab" and walls is None:
            raise ValueError("walls: a slab box needs walls (BrownianWalls.seed(kT, Pe))")
        if box.kind == "lees_edwards" and walls is not None:
            raise ValueError("walls: a Lees-Edwards box is periodic in y and takes no walls")
        if box.kind == "slab":
            if box.Ly <= 2.0 * sizes.max():
                raise ValueError(
                    f"box.Ly: the gap H = {box.Ly} is not wider than the largest sphere "
                    f"diameter {2 * sizes.max()}"
                )
            outside = np.abs(pos[:, 1]) > box.Ly / 2
            if np.any(outside):
                raise ValueError(
                    f"positions: {int(outside.sum())} centres lie outside the gap |y| <= H/2"
                )
        self.radii = rad
        self.zeta = self.drag * rad
        self.walls = walls
        self.reservoir = reservoir
        self.skin = (0.4 * float(sizes.min()) if skin is None
                     else _validate.positive("skin", skin))  # fmt: skip
        self._box = box
        self.engine = _core.BrownianEngine(
            pos, rad, self.zeta, box.kind_code, box.Lx, box.Ly, box.Lz, self.skin
        )
        self.engine.set_hard_sphere_sweeps(self.max_sweeps, self.overlap_tolerance)
        if walls is not None:
            p = walls.potential
            self.engine.set_walls(
                True, -box.Ly / 2, box.Ly / 2, p.epsilon, p.sigma, p.alpha, p.r_cut, walls.implicit
            )
        self.engine.set_strain(box.strain)
        if reservoir is not None:
            r = np.array(reservoir.radii)
            self.engine.set_reservoir(r, self.drag * r, reservoir.activities(), self.kT)
        self.time = 0.0
        self.strain = float(box.strain)
        self.step_count = 0
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self._amp = np.sqrt(2.0 * self.kT / self.zeta)[:, None]

    # -- state --------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of spheres."""
        return self.radii.size

    @property
    def box(self) -> Box:
        """The current box (lengths follow compression, strain follows the shear)."""
        Lx, Ly, Lz = self.engine.lengths
        return Box(Lx, Ly, Lz, self._box.kind, strain=self.strain)

    @property
    def positions(self) -> np.ndarray:
        """(N, 3) wrapped centres [a] (a copy)."""
        return self.engine.positions()

    @property
    def tags(self) -> np.ndarray:
        """(N,) int64 identity of each sphere, unique over the run.

        Insertions get new tags; a deletion moves the last sphere into the freed slot.
        """
        return self.engine.tags()

    @property
    def images(self) -> np.ndarray:
        """(N, 3) int32 periodic image counters."""
        return self.engine.images()

    @property
    def displacement(self) -> np.ndarray:
        """(N, 3) total displacement since the start, unwrapped (affine flow included)."""
        return self.engine.total_displacement()

    @property
    def volume(self) -> float:
        """Volume the suspension can reach (slab: Lx H Lz) [a^3]."""
        return self.engine.volume

    @property
    def phi(self) -> float:
        """Volume fraction in that volume."""
        return float(np.sum(4.0 / 3.0 * np.pi * self.radii**3) / self.volume)

    @property
    def tau_D(self) -> float:
        """Diffusion time zeta_0 a^2 / kT of a reference sphere (a = 1)."""
        return self.drag / self.kT

    def largest_overlap(self) -> float:
        """Largest overlap of the current configuration over (a_i + a_j) (0 if none)."""
        return max(float(self.engine.largest_overlap()), 0.0)

    def reseed(self, *key: int) -> None:
        """Restart the noise from ``SeedSequence([seed, *key])``.

        Drivers call this at the start of every output interval, keyed by stage and frame,
        so that a run resumed from a checkpoint draws exactly the noise it would have.
        """
        self.rng = np.random.default_rng(np.random.SeedSequence([self.seed, *map(int, key)]))

    def restore(self, positions, images, displacement, time: float, strain: float, step: int,
                lengths: tuple[float, float] | None = None, radii=None, tags=None,
                next_tag: int | None = None) -> None:  # fmt: skip
        """Set the state from a checkpoint (float64 positions, images, counters).

        ``radii``, ``tags`` and ``next_tag`` (all three or none) replace the particle set,
        for a run whose N changed by exchange with a reservoir.
        """
        if lengths is not None:
            self.engine.rescale(float(lengths[0]), float(lengths[1]))
        if radii is not None:
            rad = _validate.as_radii("radii", radii)
            self.engine.set_particles(
                _validate.as_vectors("positions", positions, rad.size), rad, self.drag * rad,
                np.ascontiguousarray(tags, dtype=np.int64), int(next_tag),
            )  # fmt: skip
            self._sync()
        self.engine.set_positions(_validate.as_vectors("positions", positions, self.n))
        self.engine.set_images(np.ascontiguousarray(images, dtype=np.int32))
        self.engine.set_total_displacement(
            _validate.as_vectors("displacement", displacement, self.n)
        )
        self.time, self.strain, self.step_count = float(time), float(strain), int(step)
        self.engine.set_strain(self.strain)

    def _sync(self) -> None:
        """Refresh the per-sphere arrays after the engine's particle set changed."""
        self.radii = self.engine.radii()
        self.zeta = self.drag * self.radii
        self._amp = np.sqrt(2.0 * self.kT / self.zeta)[:, None]

    # -- exchange with the reservoir ----------------------------------------------
    def exchange(self, attempts: int | None = None) -> int:
        """One round of grand-canonical insertion/deletion attempts (no Brownian step).

        Called between steps by :meth:`run`; called alone in a loop it is a pure Monte
        Carlo sampler of the grand-canonical hard-sphere (+ wall) ensemble.

        Args:
            attempts: number of attempts (default ``reservoir.attempts``).

        Returns:
            The number of accepted moves (counted in :meth:`averages` as well).
        """
        if self.reservoir is None:
            raise ValueError("exchange: this simulation has no reservoir (reservoir=...)")
        m = self.reservoir.attempts if attempts is None else attempts
        if isinstance(m, bool) or int(m) != m or m < 0:
            raise ValueError(f"attempts: expected a non-negative integer, got {attempts!r}")
        accepted = int(self.engine.exchange(self.rng.random((int(m), 6))))
        if accepted:
            self._sync()
        return accepted

    # -- dynamics -----------------------------------------------------------------
    def run(
        self,
        n_steps: int,
        dt: float,
        strain_of_time: Callable[[float], float] | None = None,
        lengths_of_time: Callable[[float], tuple[float, float]] | None = None,
        exchange: bool = True,
    ) -> None:
        """Advance ``n_steps`` steps of length ``dt``.

        Args:
            n_steps: number of steps.
            dt: time step [tau_D with the default units].
            strain_of_time: imposed strain gamma(t) of the background flow; each step
                advects sphere i by [gamma(t + dt) - gamma(t)] y_i along x, and moves
                the Lees-Edwards images with gamma. None: no flow.
            lengths_of_time: (Lx(t), Lz(t)) of an affine compression in the periodic
                directions, applied at the end of each step. None: fixed box.
            exchange: with a reservoir, run an exchange round after every step whose
                count is a multiple of ``reservoir.interval`` (False: none in this call).

        Raises:
            OverlapError: if a step produced an overlap above ``max_overlap``.
        """
        dt = _validate.positive("dt", dt)
        n_steps = int(n_steps)
        if n_steps < 0:
            raise ValueError(f"n_steps: must be non-negative, got {n_steps}")
        eng = self.engine
        every = self.reservoir.interval if (exchange and self.reservoir is not None) else 0
        amp = self._amp * math.sqrt(dt)
        for _ in range(n_steps):
            t_next = self.time + dt
            dgamma = 0.0
            if strain_of_time is not None:
                g_next = float(strain_of_time(t_next))
                dgamma = g_next - self.strain
            dx = self.rng.standard_normal((self.n, 3))
            dx *= amp
            worst = eng.step(dx, dt, dgamma)
            if strain_of_time is not None:
                self.strain = g_next
                eng.set_strain(g_next)
            if lengths_of_time is not None:
                Lx, Lz = lengths_of_time(t_next)
                eng.rescale(float(Lx), float(Lz))
            self.time = t_next
            self.step_count += 1
            if every and self.step_count % every == 0 and self.exchange():
                amp = self._amp * math.sqrt(dt)
            if worst > self.max_overlap:
                raise OverlapError(
                    f"dt: the time step {dt:g} is too large: at step {self.step_count} a pair "
                    f"overlapped by {worst:.3f} of its contact distance a_i + a_j, above the "
                    f"accepted {self.max_overlap:g}; reduce dt (Brownian rms step "
                    f"sqrt(2 kT dt / zeta) = {math.sqrt(2 * self.kT * dt / self.zeta.min()):.3g} a)"
                )

    def averages(self) -> StepAverages:
        """Averages since the previous call (and reset); see :class:`StepAverages`."""
        acc = self.engine.take_accumulators()
        steps = int(acc["steps"])
        norm = 1.0 / max(steps, 1)
        # sigma = -(1/V) sum r (x) F
        stress = -np.asarray(acc["stress_sum"], dtype=float).reshape(3, 3) * norm
        n_over = int(acc["overlaps"])
        # sum of N / V; without exchange N is constant (kept as N sum(1/V), as before)
        density = acc["density_sum"] if self.reservoir else self.n * acc["inv_volume_sum"]
        return StepAverages(
            steps=steps,
            stress_hard_sphere=stress,
            pressure_hard_sphere=float(-np.trace(stress) / 3.0),
            pressure_ideal=float(self.kT * norm * density),
            wall_force_bottom=float(acc["wall_bottom_sum"] * norm),
            wall_force_top=float(acc["wall_top_sum"] * norm),
            overlap_mean=float(acc["overlap_sum"] / n_over) if n_over else 0.0,
            overlap_max=float(acc["overlap_max"]),
            overlaps_per_step=n_over * norm,
            wall_contacts_per_step=int(acc["wall_contacts"]) * norm,
            rebuilds=int(acc["rebuilds"]),
            sweeps_per_step=int(acc["sweeps"]) * norm,
            sweeps_max=int(acc["sweeps_max"]),
            unconverged_steps=int(acc["unconverged_steps"]),
            n_mean=float(acc["n_sum"]) * norm if steps else float(self.n),
            phi_mean=float(acc["phi_sum"]) * norm if steps else self.phi,
            insert_attempts=int(acc["insert_attempts"]),
            insert_accepted=int(acc["insert_accepted"]),
            delete_attempts=int(acc["delete_attempts"]),
            delete_accepted=int(acc["delete_accepted"]),
        )
