"""Study presets: lists of :class:`~hoomd_confsusp.models.ShearCellSpec` state points.

A preset is a function returning the state points of one study. Two ship here:

* ``"seed"``: the seed paper's lubrication-repulsion study at full size
  (60a x 60a walls, inertial velocity Verlet at Re = St = 0.01, 10 cycles at
  gamma0 = 1 with the last one analysed). Monodisperse phi = 0.52 over
  H/2a = 2 ... 20, phi = 0.38 over a coarser set, bidisperse 2 um / 1.3 um
  spheres at r = 1 and 3, each with a bulk Lees-Edwards reference. This is a
  cluster-sized study (up to ~18000 spheres per job).
* ``"reduced"``: the same design shrunk to run on a laptop (small box, the
  overdamped integrator, a few cycles, a handful of gaps); ``confsusp demo``
  runs it.

Every state point is ``spec.to_dict()``, so ``ShearCellSpec.from_dict`` gives the
spec back. The normalised gap is H/2a measured wall plane to wall plane (see
:class:`~hoomd_confsusp.models.ShearCellSpec`); ``gap=None`` is the bulk box.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable

from hoomd_confsusp.models import (
    DEFAULT_SELF_DRAG,
    Inertial,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    Wall,
    seed_bidisperse,
)

#: The walls of both presets: the seed's rough walls of 0.1-diameter particles, with
#: lubrication between wall particles and spheres switched on. With repulsion only, the
#: frictionless contacts with the tiny wall particles carry almost no tangential force:
#: in the reduced study the suspension then slides as a plug and |eta*| came out 1e-5 of
#: the bulk value, while the seed's confined viscosity is close to the bulk one at large
#: gaps, so its walls must transmit traction (in LAMMPS its frozen wall particles share
#: the pair style of the spheres).
SEED_WALL = Wall("rough", 0.1, lubrication=True)

#: Gaps H/2a of the seed's phi = 0.52 monodisperse sweep (dense where the viscosity
#: oscillates, 3 < H/2a < 6, and rises, H/2a < 3).
SEED_GAPS = (2.0, 2.25, 2.5, 2.75, 3.0, 3.25, 3.5, 3.75, 3.9, 4.0, 4.25, 4.5, 4.75, 5.0,
             5.5, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0, 20.0)  # fmt: skip
#: Coarser gaps for the phi = 0.38 and bidisperse sweeps.
SEED_GAPS_COARSE = (2.0, 2.5, 3.0, 3.5, 3.9, 4.5, 5.0, 6.0, 8.0, 10.0, 15.0, 20.0)

#: Gaps of the reduced study.
REDUCED_GAPS = (2.0, 2.25, 3.0, 3.5, 4.0, 6.0)
#: Gaps of the reduced study's phi = 0.38 and bidisperse side sweeps.
REDUCED_SIDE_GAPS = (2.0, 4.0)


def _sweep(
    base: ShearCellSpec, gaps: Iterable[float], replicas: int, bulk: dict | None, **changes
) -> list[ShearCellSpec]:
    """Specs for every gap (and the bulk reference) and replica."""
    out = []
    for rep in range(replicas):
        for gap in gaps:
            out.append(
                base.__class__(
                    **{**base.__dict__, **changes, "gap": float(gap), "seed": rep, "replica": rep}
                )
            )
        if bulk is not None:
            out.append(
                base.__class__(
                    **{**base.__dict__, **changes, **bulk, "gap": None, "seed": rep, "replica": rep}
                )
            )
    return out


def seed_study(replicas: int = 3, lubrication: str = "explicit") -> list[ShearCellSpec]:
    """The seed paper's full lubrication-repulsion study (cluster-sized).

    Args:
        replicas: independent initial configurations per state point (the seed does not
            say; 3 gives an error bar from the spread between replicas).
        lubrication: ``"implicit"`` takes the whole pair lubrication implicitly as well
            (``Inertial(lubrication="implicit")``; the ``seed_all_implicit`` preset).

    The model is the seed's: inertial, St = 0.01, pair forces only (no one-body drag,
    which the seed does not mention and which doubles the confined pair stress; see
    projects/confinement/convergence/). The seed integrates it by velocity Verlet; here
    the squeeze lubrication is taken implicitly in each half kick
    (``Inertial(squeeze="implicit")``: the same forces, a 22 times longer stable step,
    stresses within 0.3 % of the explicit step; about 0.21 CPU hours per cycle at
    H/2a = 3, 2,681 spheres and 180,000 wall particles, against 11.4 explicit). The non-default
    integrator gives these state points new ids: no earlier explicit results match them.

    Returns:
        The state points: phi = 0.52 monodisperse over :data:`SEED_GAPS`, phi = 0.38
        and the bidisperse r = 1, 3 suspensions over :data:`SEED_GAPS_COARSE`, each with
        a bulk reference (a 20a Lees-Edwards box: the viscosity is intensive, and a 60a
        cube would hold ~100000 spheres).
    """
    base = ShearCellSpec(
        gap=4.0, phi=0.52, Lx=60.0, Lz=60.0, wall=SEED_WALL,
        protocol=OscillatoryShear(gamma0=1.0, cycles=10, analysed_cycles=1),
        integrator=Inertial(stokes_number=0.01, self_drag=0.0, squeeze="implicit",
                            lubrication=lubrication),
        frames_per_cycle=10, samples_per_cycle=200,
    )  # fmt: skip
    bulk = {"Lx": 20.0, "Lz": 20.0}
    specs = _sweep(base, SEED_GAPS, replicas, bulk)
    specs += _sweep(base, SEED_GAPS_COARSE, replicas, bulk, phi=0.38)
    for r in (1, 3):
        specs += _sweep(base, SEED_GAPS_COARSE, replicas, bulk, species=seed_bidisperse(r))
    return specs


def seed_all_implicit_study(replicas: int = 3) -> list[ShearCellSpec]:
    """The seed's study with the whole pair lubrication implicit (2.2-2.4 times cheaper).

    The state points of :func:`seed_study` with ``Inertial(squeeze="implicit",
    lubrication="implicit")``: every lubrication mode backward-Euler in each half kick, a
    step 21 times the implicit squeeze's, 2.2-2.4 times less CPU per unit strain on the
    seed's 60a cell (docs/benchmarks.md, "All lubrication implicit"; in bulk the
    hydrodynamic stress is 1.5 +- 0.9 % below the implicit squeeze's). New ids: its jobs
    are not the ``seed`` preset's, so a project can hold both and compare them.
    """
    return seed_study(replicas, lubrication="implicit")


def reduced_study(
    replicas: int = 1,
    L: float = 8.0,
    cycles: float = 3,
    gaps: Iterable[float] = REDUCED_GAPS,
    side_gaps: Iterable[float] = REDUCED_SIDE_GAPS,
    frames_per_cycle: int = 10,
    samples_per_cycle: int = 100,
    max_step: float = 4e-3,
) -> list[ShearCellSpec]:
    """The seed's design shrunk to a laptop (the demo).

    Args:
        replicas: replicas per state point.
        L: wall size Lx = Lz [a] (the bulk box is L x L x L).
        cycles: shear cycles; the last ``cycles - 1`` are analysed so that the cycle
            spread gives an uncertainty.
        gaps: H/2a of the phi = 0.52 monodisperse sweep.
        side_gaps: H/2a of the phi = 0.38 and bidisperse (r = 1, 3) sweeps.
        frames_per_cycle: GSD frames per cycle.
        samples_per_cycle: stress samples per cycle.
        max_step: the overdamped integrator's largest displacement [a] and strain per
            step (the engine's default is 1e-3; 4e-3 is four times faster and keeps the
            largest overlap near 0.02 a in the bulk box).

    Returns:
        The state points, each sweep with its bulk reference.
    """
    cycles = float(cycles)
    analysed = max(1, int(cycles) - 1)
    base = ShearCellSpec(
        gap=4.0, phi=0.52, Lx=float(L), Lz=float(L), wall=SEED_WALL,
        protocol=OscillatoryShear(gamma0=1.0, cycles=cycles, analysed_cycles=analysed),
        integrator=Overdamped(max_displacement=max_step, max_strain_step=max_step,
                              self_drag=DEFAULT_SELF_DRAG),
        frames_per_cycle=frames_per_cycle,
        samples_per_cycle=samples_per_cycle,
    )  # fmt: skip
    specs = _sweep(base, gaps, replicas, {})
    side = list(side_gaps)
    if side:
        specs += _sweep(base, side, replicas, {}, phi=0.38)
        for r in (1, 3):
            specs += _sweep(base, side, replicas, {}, species=seed_bidisperse(r))
    return specs


#: Gaps H/2a of the medium study's phi = 0.52 sweep: the oscillating and rising range in
#: steps of a quarter diameter, then the approach to the bulk.
MEDIUM_GAPS = tuple(2.0 + 0.25 * k for k in range(17)) + (7.0, 8.0, 10.0, 12.0)
#: Gaps of the medium study that get a second replica (the range the seed's findings
#: hinge on).
MEDIUM_REPLICATED_GAPS = tuple(g for g in MEDIUM_GAPS if g <= 6.0)
#: Gaps of the medium study's phi = 0.38 sweep.
MEDIUM_GAPS_LOW_PHI = (2.5, 3.0, 3.5, 4.0, 5.0)
#: Gaps of the medium study's bidisperse (r = 1, 3) sweeps.
MEDIUM_GAPS_BIDISPERSE = (2.5, 3.0, 4.0, 6.0)
#: Wall edge Lx = Lz [a] of the medium study, from the finite-size check
#: (projects/confinement/convergence/): see :func:`medium_study`.
MEDIUM_L = 16.0
#: Edge of the medium study's bulk Lees-Edwards boxes [a].
MEDIUM_BULK_L = 12.0
#: Cycles of the medium study (the last one analysed): the seed's protocol. The protocol
#: check found no cycle count at which |eta*| settles: at H/2a = 3 on 16a walls it falls
#: from 2.8 in cycle 1 to 1.1 in cycle 10 as the layers order under shear, so only the
#: seed's own count makes the comparison like for like.
MEDIUM_CYCLES = 10
#: One-body drag fraction of the medium study's overdamped integrator: the engine's
#: default, which the model-fidelity check chose (it matches the seed's inertial,
#: drag-free model; the full drag doubles the confined pair stress).
MEDIUM_SELF_DRAG = DEFAULT_SELF_DRAG


def medium_study(
    replicas: int = 2,
    L: float = MEDIUM_L,
    bulk_L: float = MEDIUM_BULK_L,
    cycles: float = MEDIUM_CYCLES,
    self_drag: float = MEDIUM_SELF_DRAG,
    max_step: float = 4e-3,
) -> list[ShearCellSpec]:
    """The seed's study at the smallest size and protocol that the convergence checks pass.

    Issue 12's design: phi = 0.52 monodisperse over :data:`MEDIUM_GAPS` (``replicas``
    replicas at H/2a <= 6, one above), phi = 0.38 over :data:`MEDIUM_GAPS_LOW_PHI` and
    the seed's bidisperse 2 um / 1.3 um suspensions at r = 1 and 3 over
    :data:`MEDIUM_GAPS_BIDISPERSE`, each series with a bulk Lees-Edwards reference per
    replica. The overdamped integrator with a weak one-body drag stands in for the
    seed's inertial velocity Verlet at St = 0.01 without drag (the fidelity check in
    ``projects/confinement/convergence/`` measures how far the two are apart).

    Args:
        replicas: replicas of the phi = 0.52 series at H/2a <= 6 (and of its bulk).
        L: wall edge Lx = Lz [a].
        bulk_L: edge of the bulk boxes [a].
        cycles: shear cycles at gamma0 = 1; the last one is analysed, as in the seed.
        self_drag: fraction of the isolated-sphere Stokes drag.
        max_step: the integrator's largest displacement [a] and strain per step.

    Returns:
        The state points.
    """
    base = ShearCellSpec(
        gap=4.0, phi=0.52, Lx=float(L), Lz=float(L), wall=SEED_WALL,
        protocol=OscillatoryShear(gamma0=1.0, cycles=float(cycles), analysed_cycles=1),
        integrator=Overdamped(max_displacement=max_step, max_strain_step=max_step,
                              self_drag=self_drag),
        frames_per_cycle=10, samples_per_cycle=100,
    )  # fmt: skip
    bulk = {"Lx": float(bulk_L), "Lz": float(bulk_L)}
    specs = _sweep(base, MEDIUM_REPLICATED_GAPS, replicas, bulk)
    specs += _sweep(base, [g for g in MEDIUM_GAPS if g not in MEDIUM_REPLICATED_GAPS], 1, None)
    specs += _sweep(base, MEDIUM_GAPS_LOW_PHI, 1, bulk, phi=0.38)
    for r in (1, 3):
        specs += _sweep(base, MEDIUM_GAPS_BIDISPERSE, 1, bulk, species=seed_bidisperse(r))
    return specs


#: Gaps H/2a of the smooth-wall control series: the range where the medium study
#: oscillates, in quarter diameters.
MEDIUM_SMOOTH_GAPS = tuple(2.0 + 0.25 * k for k in range(13))
#: Smooth walls that lubricate: a sphere near the wall feels the sphere-plane squeeze and
#: shear resistances, which carry the wall's motion into the suspension (no slip layer).
SMOOTH_LUBRICATING_WALL = Wall("smooth", lubrication=True)


def medium_smooth_walls(replicas: int = 1, gaps: Iterable[float] = None,
                        **medium_kwargs) -> list[ShearCellSpec]:  # fmt: skip
    """The medium study's phi = 0.52 series between smooth lubricating walls.

    A control series for the medium study: the seed's walls of fixed 0.1-diameter
    particles pass little tangential stress, so the suspension slips at them and feels
    0.08-0.16 of the imposed strain (``results-medium/``). Smooth walls that lubricate
    impose nearly the whole strain (about 0.9 of it), so comparing the two series
    separates what confinement does to the suspension from what the slip does to the
    measured stress. Everything but the wall is the medium preset's (16a walls, 10
    cycles, self_drag 0.01, the bulk reference).

    Args:
        replicas: replicas per gap (and of the bulk job).
        gaps: H/2a of the series (default :data:`MEDIUM_SMOOTH_GAPS`; e.g. larger gaps to
            follow the approach to the bulk).
        **medium_kwargs: passed to :func:`medium_study` (``L``, ``bulk_L``, ``cycles``,
            ``self_drag``, ``max_step``).

    Returns:
        The state points: :data:`MEDIUM_SMOOTH_GAPS` per replica and the medium study's
        phi = 0.52 bulk jobs.
    """
    medium = medium_study(replicas=replicas, **medium_kwargs)
    smooth = dataclasses.replace(medium[0], wall=SMOOTH_LUBRICATING_WALL)
    # the bulk jobs are the medium study's own (same state point, so a finished one can
    # be copied over): a bulk box has no walls, and the series ignores the wall model
    bulk = [s for s in medium if s.bulk and s.phi == smooth.phi and s.species == smooth.species]
    gaps = MEDIUM_SMOOTH_GAPS if gaps is None else tuple(float(g) for g in gaps)
    return _sweep(smooth, gaps, replicas, None) + bulk


# ----------------------------------------------------------------------------------------
# Stokesian dynamics on Brownian-dynamics frames (seed, Methods "Stokesian Dynamics")


#: Solvers of :mod:`hoomd_confsusp.stokesian` the operation passes through.
SD_METHODS = ("dense", "matrix_free", "matrix_free_direct", "auto")


@dataclasses.dataclass
class StokesianSettings:
    """How the ``brownian`` and ``stokesian`` operations treat the jobs of a study.

    The seed evaluates the full hydrodynamic (high-frequency) viscosity by Stokesian
    dynamics on configurations from Brownian dynamics with hard spheres and repulsive
    walls (its own protocol, independent of the lubrication-repulsion runs), at the
    state points' gap and volume fraction. A study stores these settings in its signac
    project document (key ``"stokesian"``); the operations read them from there.

    Attributes:
        enabled: run Brownian dynamics and Stokesian dynamics at all.
        phis: volume fractions that get them (None: every one); seed: 0.52.
        monodisperse_only: skip the bidisperse series (the seed's SD is monodisperse).
        bulk: also the series' bulk (Lees-Edwards) job, for the bulk SD reference.
        base: the :data:`hoomd_confsusp.brownian.protocol.PRESETS` protocol to start from.
        brownian: overrides of that protocol (``n_particles``, ``cycles``, ...); the gap,
            phi and seed always come from the job.
        frames: shear-stage frames evaluated per job, counted back from the last one.
        frame_stride: frames between two evaluated ones (the BD writes
            ``frames_per_cycle`` frames per cycle; a stride that does not divide it
            samples different phases of the cycle).
        method: ``"dense"``, ``"matrix_free"``, ``"matrix_free_direct"`` or ``"auto"``
            (the solver picks by size; :mod:`hoomd_confsusp.stokesian`).
        wall_radius: radius of the generated wall spheres (None: the largest sphere).
        wall_spacing: their lattice spacing (None: touching, ``2 wall_radius``).
        compare_lubrication_repulsion: also the lubrication-repulsion model's
            hydrodynamic viscosity of the same frozen frames.
        tol: Ewald accuracy (None: the solver's default for its method).
    """

    enabled: bool = True
    phis: tuple | None = (0.52,)
    monodisperse_only: bool = True
    bulk: bool = True
    base: str = "reduced"
    brownian: dict = dataclasses.field(default_factory=dict)
    frames: int = 3
    frame_stride: int = 3
    method: str = "dense"
    wall_radius: float | None = None
    wall_spacing: float | None = None
    compare_lubrication_repulsion: bool = True
    tol: float | None = None

    def __post_init__(self):
        if self.method not in SD_METHODS:
            raise ValueError(f"method: one of {', '.join(SD_METHODS)}, got {self.method!r}")
        if int(self.frames) < 1 or int(self.frame_stride) < 1:
            raise ValueError("frames and frame_stride must be positive integers")
        if self.phis is not None:
            self.phis = tuple(float(p) for p in self.phis)
        self.brownian = dict(self.brownian)

    def to_dict(self) -> dict:
        """Plain-JSON dictionary."""
        d = dataclasses.asdict(self)
        d["phis"] = None if self.phis is None else list(self.phis)
        return d

    @classmethod
    def from_dict(cls, d: dict | None) -> StokesianSettings:
        """Inverse of :meth:`to_dict` (unknown keys are an error)."""
        d = dict(d or {})
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise ValueError(f"unknown Stokesian setting(s): {', '.join(unknown)}")
        return cls(**d)


#: The seed's SD study: its BD protocol at full size (2000 spheres, 100 tau_D
#: compression, 100 cycles, 10 frames per cycle), 20 frames spread over the last 60
#: cycles, on the matrix-free path (the dense one does not fit 2000 spheres + walls).
SEED_STOKESIAN = StokesianSettings(base="seed", frames=20, frame_stride=31,
                                   method="matrix_free")  # fmt: skip

#: The demo's: 100 spheres, 2 tau_D compression, 3 short cycles, the last cycle's
#: frames at three phases (dense path, ~3-7 s per frame on one core).
REDUCED_STOKESIAN = StokesianSettings(
    base="reduced",
    brownian={"n_particles": 100, "compression_time": 2.0, "compression_frames": 10,
              "cycles": 3, "steps_per_cycle": 500},
    frames=3, frame_stride=3, method="dense",
)  # fmt: skip

#: The medium study's: 500 spheres per Brownian configuration (the reduced Brownian
#: protocol: 2 tau_D compression, 5 cycles at gamma0 = 1.3), 10 frames of its last three
#: cycles, matrix-free.
MEDIUM_STOKESIAN = StokesianSettings(
    base="reduced", brownian={"n_particles": 500}, frames=10, frame_stride=3,
    method="matrix_free",
)  # fmt: skip

STOKESIAN_PRESETS = {"seed": SEED_STOKESIAN, "seed_all_implicit": SEED_STOKESIAN,
                     "medium": MEDIUM_STOKESIAN, "reduced": REDUCED_STOKESIAN}  # fmt: skip


def stokesian_settings(preset: str = "reduced", **overrides) -> StokesianSettings:
    """The Stokesian settings of a study preset, with overrides.

    Args:
        preset: a key of :data:`STOKESIAN_PRESETS` (other presets get the reduced ones).
        **overrides: fields of :class:`StokesianSettings`; ``brownian`` is merged into
            the preset's protocol overrides.

    Raises:
        ValueError: for an unknown field or a bad value.
    """
    base = STOKESIAN_PRESETS.get(preset, REDUCED_STOKESIAN).to_dict()
    overrides = dict(overrides)
    if "brownian" in overrides:
        base["brownian"] = {**base["brownian"], **(overrides.pop("brownian") or {})}
    return StokesianSettings.from_dict({**base, **overrides})


PRESETS: dict[str, Callable[..., list[ShearCellSpec]]] = {
    "seed": seed_study,
    "seed_all_implicit": seed_all_implicit_study,
    "medium": medium_study,
    "medium_smooth_walls": medium_smooth_walls,
    "reduced": reduced_study,
}


def stokesian_overrides_from_args(args) -> dict:
    """Overrides of :class:`StokesianSettings` from the command-line options.

    ``--no-stokesian``, ``--sd-method``, ``--sd-frames`` and ``--sd-particles`` (the
    Brownian run's sphere count) of ``confsusp demo`` and ``projects/confinement/init.py``.
    """
    sd = {}
    if args.no_stokesian:
        sd["enabled"] = False
    if args.sd_method:
        sd["method"] = args.sd_method
    if args.sd_frames is not None:
        sd["frames"] = args.sd_frames
    if args.sd_particles is not None:
        sd["brownian"] = {"n_particles": args.sd_particles}
    return sd


def get_preset(name: str, **kwargs) -> list[ShearCellSpec]:
    """The state points of a named preset.

    Args:
        name: a key of :data:`PRESETS`.
        **kwargs: passed to the preset function (e.g. ``replicas``).

    Raises:
        ValueError: for an unknown preset name (the message lists the known ones).
    """
    try:
        fn = PRESETS[name]
    except KeyError:
        raise ValueError(
            f"unknown preset {name!r}; choose one of: {', '.join(sorted(PRESETS))}"
        ) from None
    return fn(**kwargs)


def state_points(specs: Iterable[ShearCellSpec]) -> list[dict]:
    """``to_dict()`` of each spec (the signac state points)."""
    return [s.to_dict() for s in specs]
