r"""The seed's Brownian-dynamics protocol: compression with walls, then oscillatory shear.

Seed (Methods, "Stokesian Dynamics"): 2000 spheres placed at random at phi = 0.05,
equilibrated for 100 diffusion times while the box shrinks in the unconfined dimensions
(x, z) to phi = 0.52 with the walls in place, then sheared at strain amplitude 1.3 and
1 Hz for 100 cycles, 10 frames per cycle.

Conventions (units of :mod:`hoomd_confsusp.brownian.integrator`: a = 1, kT, drag
zeta_0 = 6 pi eta_f a, tau_D = zeta_0 a^2 / kT):

* ``gap`` is the normalised gap H / 2a, H measured wall plane to wall plane; the slab box
  has Ly = H and walls at y = -H/2, +H/2. ``gap=None`` is a bulk Lees-Edwards box.
* ``phi`` counts the spheres' volume over Lx H Lz (bulk: Lx Ly Lz).
* The Peclet number is Pe = 6 pi eta_f a^3 omega / kT = omega tau_D, with omega = 2 pi f
  the angular frequency, i.e. the strain-rate amplitude at unit strain (the seed's
  "effective strain rate" 2 pi 1/s; with a = 1 um, eta_f = 0.06 Pa s at 20 C this gives
  Pe ~ 1700). The imposed strain is gamma(t) = gamma0 sin(omega t) with
  omega = Pe / tau_D, and the shear rate amplitude is gamma0 omega.
* The compression changes Lx and Lz linearly in time (as HOOMD's box-resize ramp) from
  the box at phi_initial to the box at phi, over ``compression_time``.
* With a ``reservoir`` (:class:`~hoomd_confsusp.brownian.reservoir.Reservoir`) the cell
  exchanges spheres with it during compression and hold (and shear if
  ``reservoir.during_shear``): ``n_particles``, ``phi_initial`` and ``phi`` then set the
  boxes and the initial filling only, and N (hence the gap's phi) follows the reservoir.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hoomd_confsusp import _validate
from hoomd_confsusp.brownian.reservoir import Reservoir

STAGES = ("compress", "equilibrate", "shear")


@dataclasses.dataclass(frozen=True)
class BrownianProtocol:
    """Every parameter of a Brownian run (sizes, times, drive, numerics).

    Attributes:
        n_particles: number of spheres.
        phi: final volume fraction (in the gap).
        phi_initial: volume fraction of the initial random placement.
        gap: normalised gap H / 2a; None for a bulk Lees-Edwards box.
        aspect: Lx : Lz.
        size_ratio: small-to-large diameter ratio (seed: 1.3 / 2 = 0.65).
        number_ratio: number of small per large sphere r (seed: 0, 1, 3).
        kT: thermal energy.
        drag: zeta_0 = 6 pi eta_f a.
        Pe: Peclet number omega tau_D (seed ~ 1700).
        strain_amplitude: gamma0 (seed BD: 1.3).
        cycles: shear cycles (seed: 100).
        frames_per_cycle: output frames per cycle (seed: 10).
        steps_per_cycle: time steps per cycle (dt_shear = 2 pi / (omega steps_per_cycle)).
        samples_per_frame: stress samples logged per frame.
        compression_time: duration of the compression [tau_D] (seed: 100).
        compression_frames: frames written during compression.
        equilibration_time: hold at the final phi before shearing [tau_D].
        equilibration_frames: frames written during that hold.
        dt: time step of compression and hold [tau_D].
        transient_cycles: cycles discarded before the viscosity is projected.
        implicit_wall: backward-Euler wall force (stable at the seed's eps = kT Pe).
        max_overlap: accepted overlap per step as a fraction of a_i + a_j.
        max_sweeps: Heyes-Melrose sweeps allowed per step (1: the seed's single pass,
            which leaves overlaps of several per cent in dense sheared layers).
        overlap_tolerance: the sweeps stop once no pair overlaps by more than this
            fraction of a_i + a_j.
        seed: random seed.
        reservoir: exchange spheres with this reservoir (grand-canonical moves); None: a
            fixed N. Its species must be the protocol's (radius 1, and ``size_ratio`` if
            bidisperse).
    """

    n_particles: int = 2000
    phi: float = 0.52
    phi_initial: float = 0.05
    gap: float | None = 5.0
    aspect: tuple[float, float] = (1.0, 1.0)
    size_ratio: float = 1.0
    number_ratio: float = 0.0
    kT: float = 1.0
    drag: float = 1.0
    Pe: float = 1700.0
    strain_amplitude: float = 1.3
    cycles: int = 100
    frames_per_cycle: int = 10
    steps_per_cycle: int = 1000
    samples_per_frame: int = 10
    compression_time: float = 100.0
    compression_frames: int = 20
    equilibration_time: float = 0.0
    equilibration_frames: int = 0
    dt: float = 1e-4
    transient_cycles: int = 1
    implicit_wall: bool = True
    max_overlap: float = 0.2
    max_sweeps: int = 100
    overlap_tolerance: float = 1e-3
    seed: int = 0
    reservoir: Reservoir | None = None

    def __post_init__(self):
        n = int(self.n_particles)
        if n < 2 or n != self.n_particles:
            raise ValueError(f"n_particles: expected an integer >= 2, got {self.n_particles!r}")
        for name in ("phi", "phi_initial", "kT", "drag", "Pe", "dt", "max_overlap"):
            _validate.positive(name, getattr(self, name))
        for name in ("phi", "phi_initial"):
            if getattr(self, name) >= 0.64:
                raise ValueError(
                    f"{name}: {getattr(self, name)} is at or above random close packing (0.64)"
                )
        if self.phi_initial > self.phi:
            raise ValueError(
                f"phi_initial: {self.phi_initial} exceeds the final phi {self.phi}; the "
                "protocol compresses"
            )
        if self.gap is not None:
            g = _validate.positive("gap", self.gap)
            if g <= 1.0:
                raise ValueError(
                    f"gap: H/2a = {g} does not hold one sphere diameter between the walls; "
                    "use gap > 1"
                )
        if not 0.0 < self.size_ratio <= 1.0:
            raise ValueError(f"size_ratio: must lie in (0, 1], got {self.size_ratio}")
        _validate.positive("number_ratio", self.number_ratio, allow_zero=True)
        _validate.positive("strain_amplitude", self.strain_amplitude, allow_zero=True)
        _validate.positive("compression_time", self.compression_time, allow_zero=True)
        _validate.positive("equilibration_time", self.equilibration_time, allow_zero=True)
        if int(self.max_sweeps) != self.max_sweeps or self.max_sweeps < 1:
            raise ValueError(f"max_sweeps: expected an integer >= 1, got {self.max_sweeps!r}")
        _validate.positive("overlap_tolerance", self.overlap_tolerance, allow_zero=True)
        for name in ("cycles", "compression_frames", "equilibration_frames", "transient_cycles"):
            if int(getattr(self, name)) < 0:
                raise ValueError(f"{name}: must be a non-negative integer")
        for name in ("frames_per_cycle", "steps_per_cycle", "samples_per_frame"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name}: must be a positive integer")
        if self.steps_per_cycle % (self.frames_per_cycle * self.samples_per_frame):
            raise ValueError(
                "steps_per_cycle: must be a multiple of frames_per_cycle * samples_per_frame "
                f"({self.frames_per_cycle} * {self.samples_per_frame})"
            )
        if self.compression_time > 0 and self.compression_frames < 1:
            raise ValueError("compression_frames: a compression needs at least one frame")
        if self.equilibration_time > 0 and self.equilibration_frames < 1:
            raise ValueError("equilibration_frames: a hold needs at least one frame")
        if self.phi_initial != self.phi and self.compression_time == 0:
            raise ValueError("compression_time: must be positive when phi_initial < phi")
        if isinstance(self.reservoir, dict):
            object.__setattr__(self, "reservoir", Reservoir.from_dict(self.reservoir))
        if self.reservoir is not None:
            if not isinstance(self.reservoir, Reservoir):
                raise ValueError(
                    f"reservoir: expected a Reservoir, got {type(self.reservoir).__name__}"
                )
            species = tuple(sorted(set(self.radii().tolist()), reverse=True))
            if tuple(sorted(self.reservoir.radii, reverse=True)) != species:
                raise ValueError(
                    f"reservoir.radius: the reservoir's species {self.reservoir.radii} must be "
                    f"the protocol's sphere radii {species}"
                )

    # -- derived quantities ---------------------------------------------------------
    @property
    def tau_D(self) -> float:
        """Diffusion time zeta_0 a^2 / kT."""
        return self.drag / self.kT

    @property
    def omega(self) -> float:
        """Angular frequency Pe / tau_D."""
        return self.Pe / self.tau_D

    @property
    def period(self) -> float:
        """Shear period 2 pi / omega."""
        return 2.0 * math.pi / self.omega

    @property
    def dt_shear(self) -> float:
        """Time step during shear."""
        return self.period / self.steps_per_cycle

    @property
    def H(self) -> float | None:
        """Wall-to-wall gap H = 2 a gap."""
        return None if self.gap is None else 2.0 * self.gap

    def radii(self) -> np.ndarray:
        """Radii [a]: the large spheres first (radius 1), then the small ones."""
        n_small = int(round(self.n_particles * self.number_ratio / (1.0 + self.number_ratio)))
        rad = np.ones(self.n_particles)
        if n_small:
            rad[self.n_particles - n_small :] = self.size_ratio
        return rad

    def lengths(self, phi: float) -> tuple[float, float, float]:
        """(Lx, Ly, Lz) of the box holding the spheres at volume fraction phi.

        Only Lx and Lz change with phi (the compression acts in the directions normal to
        the walls' normal): Ly is the gap H, or in a bulk box the edge of the final box at
        ``self.phi`` (so a bulk run ends in the box ``(aspect_x L, L, aspect_z L)``).
        """
        solid = float(np.sum(4.0 / 3.0 * np.pi * self.radii() ** 3))
        vol = solid / phi
        ax, az = self.aspect
        if self.H is None:
            ly = (solid / self.phi / (ax * az)) ** (1.0 / 3.0)
            L = math.sqrt(vol / (ly * ax * az))
            return ax * L, ly, az * L
        L = math.sqrt(vol / (self.H * ax * az))
        return ax * L, self.H, az * L

    def schedule(self) -> list[dict]:
        """The output intervals, in order: stage, steps, dt, samples (one per frame)."""
        out = []
        if self.compression_time > 0:
            n = max(1, round(self.compression_time / self.dt / self.compression_frames))
            dt = self.compression_time / (n * self.compression_frames)
            out += [dict(stage="compress", steps=n, dt=dt, samples=1)] * self.compression_frames
        if self.equilibration_time > 0:
            n = max(1, round(self.equilibration_time / self.dt / self.equilibration_frames))
            dt = self.equilibration_time / (n * self.equilibration_frames)
            out += [dict(stage="equilibrate", steps=n, dt=dt, samples=1)] * (
                self.equilibration_frames
            )
        n = self.steps_per_cycle // self.frames_per_cycle
        out += [dict(stage="shear", steps=n, dt=self.dt_shear, samples=self.samples_per_frame)] * (
            self.cycles * self.frames_per_cycle
        )
        return [dict(d, index=k) for k, d in enumerate(out)]

    def to_dict(self) -> dict:
        """Plain-JSON dictionary of the parameters (``reservoir`` only when set)."""
        d = dataclasses.asdict(self)
        d["aspect"] = list(self.aspect)
        if self.reservoir is None:
            del d["reservoir"]
        else:
            d["reservoir"] = self.reservoir.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> BrownianProtocol:
        """Inverse of :meth:`to_dict`."""
        d = dict(d)
        if "aspect" in d:
            d["aspect"] = tuple(d["aspect"])
        return cls(**d)


#: The seed's protocol at full size (N = 2000, 100 tau_D compression, 100 cycles).
SEED = BrownianProtocol()

#: The same protocol at a size that runs in about a minute on a laptop core.
REDUCED = dataclasses.replace(
    SEED, n_particles=500, compression_time=2.0, compression_frames=10, cycles=5,
    steps_per_cycle=500, transient_cycles=1,
)  # fmt: skip

PRESETS = {"seed": SEED, "reduced": REDUCED}
