"""The per-job operations of the confinement study, as plain functions of a signac job.

``build -> relax -> shear -> rheology -> structure``, and beside them
``brownian -> stokesian`` (the seed's Stokesian-dynamics viscosity of Brownian-dynamics
configurations at the job's gap and phi, see :func:`stokesian_unguarded`); each is
idempotent (its
postcondition is a file, see :mod:`hoomd_confsusp.workflow.jobs`) and can be called
from signac-flow (``projects/confinement/project.py``), row
(``projects/confinement/actions.py``) or a notebook::

    import signac
    from hoomd_confsusp.workflow import operations
    for job in signac.get_project("confsusp-demo"):
        operations.run_job(job)

Each operation raises :class:`~hoomd_confsusp.workflow.jobs.JobError` (naming the
job) when its input is bad. :func:`guarded` turns any exception into an error
record so that a driver goes on with the other jobs.

Each operation runs on one thread of the compiled loops (a study runs many jobs side by
side), unless its caller passes ``threads=`` (project.py passes the operation's
``omp_num_threads`` directive) or row requested ``threads_per_process`` for the action
(``ACTION_THREADS_PER_PROCESS``); see :func:`job_threads`. The results do not depend on it.

The shear engine is ``hoomd_confsusp.shear.run_shear`` unless the environment
variable ``CONFSUSP_SHEAR_ENGINE`` names another callable as ``module:function``
with the same signature (for instance
``hoomd_confsusp.workflow.synthetic:run_shear``, which writes made-up data in
seconds to try a workflow out).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import json
import math
import os
import sys
import time
import warnings

import numpy as np

from hoomd_confsusp.workflow import jobs as J

ENGINE_ENV = "CONFSUSP_SHEAR_ENGINE"
#: The threads per process row gives an action (its ``resources.threads_per_process``).
ROW_THREADS_ENV = "ACTION_THREADS_PER_PROCESS"
DEFAULT_ENGINE = "hoomd_confsusp.shear:run_shear"

#: Keys the rheology operation requires in the engine's summary.
SUMMARY_KEYS = (
    "eta_star", "eta_prime", "eta_double_prime", "phase", "harmonic_ratio_3",
    "eta_star_spread", "eta_star_hydro", "eta_star_contact", "overlap_mean", "overlap_max",
    "n_particles", "phi", "completed", "wall_time_s",
)  # fmt: skip

#: Frames of the trajectory the structure operation averages over.
STRUCTURE_FRAMES = "last:10"


def resolve_engine(engine=None):
    """The shear engine callable.

    Args:
        engine: a callable, a ``"module:function"`` string, or None (the environment
            variable ``CONFSUSP_SHEAR_ENGINE``, else :data:`DEFAULT_ENGINE`).

    Raises:
        ValueError: if the engine cannot be imported.
    """
    if callable(engine):
        return engine
    name = engine or os.environ.get(ENGINE_ENV) or DEFAULT_ENGINE
    module, _, func = name.partition(":")
    try:
        return getattr(importlib.import_module(module), func or "run_shear")
    except (ImportError, AttributeError) as err:
        raise ValueError(
            f"shear engine {name!r} cannot be loaded ({err}); set {ENGINE_ENV} to 'module:function'"
        ) from None


def engine_name(engine=None) -> str:
    """A printable name of the engine :func:`resolve_engine` would return."""
    if callable(engine):
        return f"{engine.__module__}:{engine.__name__}"
    return engine or os.environ.get(ENGINE_ENV) or DEFAULT_ENGINE


def job_threads(threads: int | None = None) -> int:
    """Threads of the compiled loops for one job's operation.

    ``threads`` when given (a directive), else row's ``ACTION_THREADS_PER_PROCESS`` (set
    when the action requests ``threads_per_process``), else 1: the jobs of a study run
    side by side, and ``OMP_NUM_THREADS`` (or all cores, the library's default) is not
    what one of them should take.

    Raises:
        ValueError: if ``threads`` or the environment variable is not a positive integer.
    """
    from hoomd_confsusp.threads import check_threads

    if threads is not None:
        return check_threads("threads", threads)
    text = os.environ.get(ROW_THREADS_ENV, "").strip()
    if text:
        try:
            return check_threads(ROW_THREADS_ENV, int(text))
        except ValueError:
            raise ValueError(
                f"{ROW_THREADS_ENV}={text!r}: expected a positive integer number of threads"
            ) from None
    return 1


def guarded(operation: str):
    """Decorator: on any exception write the job's error record, report it, return None.

    The operation runs on :func:`job_threads` threads (keyword ``threads``; the setting
    is restored afterwards). ``KeyboardInterrupt`` and ``SystemExit`` pass through (an
    interrupted shear resumes on the next run).
    """

    def wrap(func):
        @functools.wraps(func)
        def inner(job, *args, threads: int | None = None, **kwargs):
            from hoomd_confsusp.threads import num_threads

            try:
                with num_threads(job_threads(threads)):
                    return func(job, *args, **kwargs)
            except Exception as err:  # noqa: BLE001 (recorded, the driver goes on)
                rec = J.record_error(job, operation, err)
                print(f"confsusp: FAILED {rec['message']}", file=sys.stderr)
                return None

        inner.unguarded = func
        return inner

    return wrap


# ----------------------------------------------------------------------------------------
# geometry


def cell_geometry(spec) -> dict:
    """Box, gap and particle numbers of a spec (lengths in a; H = 2 a * gap).

    The bulk box is ``Lx x sqrt(Lx Lz) x Lz`` (Lees-Edwards in y), as the engine builds it.
    """
    fr = np.array([s.number_fraction for s in spec.species], float)
    fr = fr / fr.sum()
    # <a^3> of a normal radius distribution: a^3 (1 + 3 p^2) (truncation neglected)
    v_mean = sum(f * 4.0 / 3.0 * math.pi * s.radius**3 * (1.0 + 3.0 * s.polydispersity**2)
                 for f, s in zip(fr, spec.species, strict=True))  # fmt: skip
    Ly = math.sqrt(spec.Lx * spec.Lz) if spec.bulk else 2.0 * spec.gap
    volume = spec.Lx * Ly * spec.Lz
    n = int(round(spec.phi * volume / v_mean))
    return {
        "bulk": spec.bulk, "H": None if spec.bulk else Ly, "Lx": spec.Lx, "Ly": Ly,
        "Lz": spec.Lz, "volume": volume, "n_particles_estimate": n,
    }  # fmt: skip


def _jamming_limit(gap):
    try:
        from hoomd_confsusp.cell import jamming_limit
    except ImportError:  # pragma: no cover (older engine)
        return 0.64
    return jamming_limit(gap)


# ----------------------------------------------------------------------------------------
# operations


def build_unguarded(job) -> dict:
    """Validate the state point; write ``confsusp_build.json`` (state point + geometry).

    Cheap: it only checks that the cell can exist (phi below the jamming limit of the
    gap, the gap wider than the largest sphere, enough spheres, a wide enough box).

    Raises:
        JobError: for an impossible state point.
    """
    spec = J.load_spec(job, "build")
    geo = cell_geometry(spec)
    problems = []
    if geo["n_particles_estimate"] < 2:
        problems.append(f"the cell holds {geo['n_particles_estimate']} spheres at this phi; "
                        "enlarge Lx, Lz or the gap")  # fmt: skip
    a_max = max(s.radius * (1 + 3 * s.polydispersity) for s in spec.species)
    if not spec.bulk and geo["H"] < 2 * a_max:
        problems.append(f"the gap H = {geo['H']:g} a is narrower than the largest sphere")
    limit = _jamming_limit(spec.gap)
    if spec.phi >= limit:
        problems.append(f"phi = {spec.phi} is above the random jamming limit of this gap "
                        f"(about {limit:.3f})")  # fmt: skip
    if min(spec.Lx, spec.Lz) < 4.2 * a_max:
        problems.append("Lx and Lz must be at least 4.2 radii")
    if problems:
        raise J.JobError(job, "build", "impossible state point: " + "; ".join(problems))
    record = {"statepoint": J.statepoint_of(job), "spec": spec.to_dict(), "geometry": geo,
              "engine": engine_name()}  # fmt: skip
    J.set_document(job, "geometry", geo, "build")
    J.write_json(job, J.SPEC_FILE, record)
    return record


def relax_unguarded(job) -> dict:
    """Build the engine's initial cell (random placement, overlaps relaxed); ``init.gsd``.

    This is ``hoomd_confsusp.cell.build_cell(spec)``, the same deterministic
    construction the engine starts from, run on its own so that a state point that
    cannot be packed fails in seconds rather than in a queued shear job, and so that the
    unsheared structure is on disk.

    Raises:
        JobError: if the cell cannot be built.
    """
    from hoomd_confsusp.cell import build_cell

    J.read_json(job, J.SPEC_FILE, "relax")
    spec = J.load_spec(job, "relax")
    t0 = time.perf_counter()
    try:
        cell = build_cell(spec)
    except ValueError as err:
        raise J.JobError(job, "relax", f"cannot build the cell: {err}") from None
    n_wall = _write_cell(J.fn(job, J.INIT_FILE), cell)
    info = {"n_particles": int(len(cell.radii)), "n_wall_particles": n_wall,
            "phi": float(cell.phi), "H": float(cell.H),
            "wall_time_s": time.perf_counter() - t0}  # fmt: skip
    J.set_document(job, "relax", info, "relax")
    return info


def _write_cell(path: str, cell) -> int:
    """Write a :class:`~hoomd_confsusp.cell.Cell` as one GSD frame; return the wall count."""
    import gsd.hoomd

    pos = [np.asarray(cell.positions, float)]
    diam = [2.0 * np.asarray(cell.radii, float)]
    tid = [np.asarray(cell.typeid, np.int64)]
    types = list(cell.types)
    for w in cell.walls:
        pos.append(w.positions())
        diam.append(np.full(w.n, 2.0 * w.radius))
        tid.append(np.full(w.n, types.index(w.type_name)))
    pos = np.concatenate(pos)
    for ax, L in ((0, cell.box.Lx), (2, cell.box.Lz)):
        pos[:, ax] -= L * np.floor(pos[:, ax] / L + 0.5)
    f = gsd.hoomd.Frame()
    f.configuration.step = 0
    f.configuration.box = [cell.box.Lx, cell.box.Ly, cell.box.Lz, 0, 0, 0]
    f.particles.N = len(pos)
    f.particles.types = types
    f.particles.typeid = np.concatenate(tid).astype(np.uint32)
    f.particles.position = pos.astype(np.float32)
    f.particles.diameter = np.concatenate(diam).astype(np.float32)
    if not cell.spec.bulk:
        lo, hi = cell.y_surfaces
        f.log["confsusp/wall_bottom_y"] = np.array([lo])
        f.log["confsusp/wall_top_y"] = np.array([hi])
    tmp = path + ".tmp"
    with gsd.hoomd.open(tmp, mode="w") as traj:
        traj.append(f)
    os.replace(tmp, path)
    return int(sum(w.n for w in cell.walls))


#: environment variables in which MPI launchers (Open MPI, MPICH/PMI, PMIx, Slurm) give
#: a process its rank
MPI_RANK_VARIABLES = ("OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "SLURM_PROCID")


def launched_rank() -> int:
    """This process's MPI rank as the launcher set it (0 when not launched by MPI).

    Read from the environment, so that a shear job launched on several ranks (the HOOMD
    engine under ``mpirun``) writes its records from rank 0 only, without importing MPI.
    """
    for name in MPI_RANK_VARIABLES:
        value = os.environ.get(name, "").strip()
        if value.isdigit():
            return int(value)
    return 0


def shear_unguarded(job, progress: bool = True, engine=None) -> dict:
    """Run (or resume) the engine; write ``shear_complete.json`` when every cycle is done.

    Raises:
        JobError: if a ``summary.json`` from an earlier attempt is corrupted (it is not
            overwritten silently: delete it, or the job directory, to start again), or
            the engine stops without completing.
    """
    spec = J.load_spec(job, "shear")
    if J.isfile(job, J.SUMMARY_FILE):
        J.read_json(job, J.SUMMARY_FILE, "shear")  # raises on corruption
    run = resolve_engine(engine)
    summary = run(spec, J.job_path(job), progress=progress)
    if not isinstance(summary, dict) or not summary.get("completed", False):
        raise J.JobError(job, "shear", "the engine returned without completing the run; "
                         "run shear again to resume")  # fmt: skip
    done = {"completed": True, "engine": engine_name(engine),
            "wall_time_s": summary.get("wall_time_s"),
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S")}  # fmt: skip
    if "mpi_ranks" in summary:
        done["mpi_ranks"] = summary["mpi_ranks"]
    if launched_rank() == 0:  # an engine on several MPI ranks: one record
        J.write_json(job, J.SHEAR_DONE_FILE, done)
    return done


def rheology_unguarded(job) -> dict:
    """Check the engine's ``summary.json``; store the rheology scalars.

    Writes ``rheology.json`` and the job document key ``rheology``, with the effective
    strain and wall slip of the analysed cycles (:func:`effective_strain_of_job`) under
    ``effective_strain`` and the viscosity normalised with it, ``eta_star_effective``.

    Raises:
        JobError: if ``summary.json`` is missing, corrupted, incomplete or not finite.
    """
    summary = J.read_json(job, J.SUMMARY_FILE, "rheology")
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise J.JobError(job, "rheology", f"summary.json lacks {', '.join(missing)}; "
                         "delete it and run shear again")  # fmt: skip
    if not summary["completed"]:
        raise J.JobError(job, "rheology", "summary.json says the run is not complete")
    out = {}
    for k in SUMMARY_KEYS:
        v = summary[k]
        if k in ("completed", "phase") or isinstance(v, str):
            out[k] = v
            continue
        try:
            out[k] = float(v)
        except (TypeError, ValueError):
            raise J.JobError(
                job, "rheology", f"summary.json: {k} = {v!r} is not a number"
            ) from None
    bad = [k for k in ("eta_star", "eta_star_hydro", "eta_star_contact")
           if not math.isfinite(out[k])]  # fmt: skip
    if bad:
        raise J.JobError(job, "rheology", f"summary.json: {', '.join(bad)} not finite")
    for k in ("synthetic", "eta_star_per_cycle", "eta_star_wall", "H", "steps",
              "eta_prime_hydro", "eta_prime_contact", "eta_prime_drag", "cpu_time_s",
              "peak_rss_mb", "n_wall_particles"):  # fmt: skip
        if k in summary:
            out[k] = summary[k]
    # the strain the suspension feels and the wall slip, from the trajectory (issue 18)
    out["effective_strain"] = effective_strain_of_job(job, summary)
    out["eta_star_effective"] = out["effective_strain"].get("eta_star_effective")
    J.set_document(job, "rheology", {k: v for k, v in out.items() if k != "eta_star_per_cycle"},
                   "rheology")  # fmt: skip
    J.write_json(job, J.RHEOLOGY_FILE, out)
    return out


def effective_strain_of_job(job, summary: dict | None = None) -> dict:
    """Effective strain and wall slip of a job's shear run over its analysed cycles.

    :func:`hoomd_confsusp.analysis.strain.run_record` of ``trajectory.gsd``: the strain
    amplitude and phase the suspension feels (whole gap), the imposed one (from the wall
    particles' motion), the slip at each wall, the effective strain rate and
    ``eta_star_effective = eta_star gamma0 / gamma_eff``. Never raises: a bulk box, the
    synthetic engine's output, a missing trajectory or too few frames give
    ``{"available": False, "reason": ...}``.

    Args:
        job: a signac job.
        summary: the engine's ``summary.json`` (read if None).
    """
    if J.is_bulk(job):
        return {"available": False, "reason": "bulk box: no walls"}
    from hoomd_confsusp.analysis.strain import run_record

    return run_record(J.fn(job, J.TRAJECTORY_FILE), summary)


def structure_unguarded(job, progress: bool = False, figure: bool = True) -> dict:
    """Layering, layers, bridges and regime over the last frames; ``structure.json``.

    Bulk jobs get a record marked ``applicable: False`` (no walls, no layering).
    Also draws ``profile.png`` (the mean y-histogram) for the dashboard.

    Raises:
        JobError: if the trajectory is missing or unreadable.
    """
    if J.is_bulk(job):
        rec = {"applicable": False, "reason": "bulk box: no walls"}
        J.set_document(job, "structure", rec, "structure")
        J.write_json(job, J.STRUCTURE_FILE, rec)
        return rec
    from hoomd_confsusp.analysis.trajectory import AnalysisOptions, analyze_trajectory

    path = J.fn(job, J.TRAJECTORY_FILE)
    if not os.path.isfile(path):
        raise J.JobError(job, "structure", f"{J.TRAJECTORY_FILE} is missing; run shear")
    # stripe angles relative to the job's shear direction
    direction = float(getattr(J.load_spec(job, "structure").protocol, "direction", 0.0))
    options = AnalysisOptions(shear_direction=direction) if direction else None
    try:
        ta = analyze_trajectory(path, frames=STRUCTURE_FRAMES, options=options,
                                progress=progress)  # fmt: skip
    except (ValueError, OSError, RuntimeError) as err:
        raise J.JobError(job, "structure", f"cannot analyse {J.TRAJECTORY_FILE}: {err}") from None
    av = ta.averages()

    def ms(key):
        v = av.get(key) or {}
        return v.get("mean"), v.get("std")

    xi_frame, _ = ms("xi")
    pooled = pooled_layering(path)
    xi, xi_std, nl = pooled["xi"], pooled["xi_err"], pooled["n_layers"]
    nb, nb_std = ms("n_bridges")
    psi6, _ = ms("psi6_mean")
    psi4, _ = ms("psi4_mean")
    amp, _ = ms("max_stripe_amplitude")
    scalars = {
        "applicable": True, "frames": ta.frames, "xi": xi, "xi_std": xi_std,
        "xi_frame_mean": xi_frame,
        "n_bridges": nb, "n_bridges_std": nb_std, "n_layers": nl, "psi6": psi6, "psi4": psi4,
        "max_stripe_amplitude": amp, "regime": av.get("regime"),
        "regime_counts": av.get("regime_counts"),
        "reference_diameter": ta.last.reference_diameter, "gap": ta.last.gap,
    }  # fmt: skip
    J.set_document(job, "structure", scalars, "structure")
    rec = dict(scalars, mean_profile=ta.mean_profile, pooled_profile=pooled["profile"])
    if figure:
        try:
            from hoomd_confsusp.analysis.figures import plot_profile

            # the histogram pooled over the frames, whose peaks give the layers and xi
            note = f"pooled over {len(ta.frames)} frames" if len(ta.frames) > 1 else None
            plot_profile(ta.pooled.profile, ta.pooled, J.fn(job, J.PROFILE_FIGURE), note=note)
        except Exception as err:  # noqa: BLE001 (a figure never fails the analysis)
            rec["figure_error"] = str(err)
    J.write_json(job, J.STRUCTURE_FILE, rec)
    return rec


def pooled_layering(path: str, frames=STRUCTURE_FRAMES) -> dict:
    """Xi of the y-histogram pooled over frames (and of each half of them).

    A small cell holds too few spheres per frame for the per-frame peaks to pass the
    significance test, so the per-frame xi is 0 even where the pooled histogram shows
    clear layers; the seed's histograms are likewise accumulated over time.

    Returns:
        ``xi`` (all frames pooled), ``xi_err`` (half the difference between the pooled xi
        of the first and the second half of the frames), ``n_layers`` and ``frames``.
    """
    from hoomd_confsusp.analysis.frames import from_frame, open_trajectory
    from hoomd_confsusp.analysis.layering import layering_order
    from hoomd_confsusp.analysis.profiles import density_profile, pool_profiles
    from hoomd_confsusp.analysis.trajectory import select_frames

    with open_trajectory(path) as traj:
        idx = select_frames(frames, len(traj))
        profs = [density_profile(from_frame(traj[i])) for i in idx]

    pool = pool_profiles

    whole = layering_order(pool(profs))
    out = {"xi": whole.xi, "n_layers": whole.n_layers, "frames": idx, "xi_err": None,
           "profile": pool(profs).to_dict()}  # fmt: skip
    if len(profs) >= 4:
        h = len(profs) // 2
        a, b = layering_order(pool(profs[:h])).xi, layering_order(pool(profs[h:])).xi
        out["xi_err"] = 0.5 * abs(a - b)
    return out


# ----------------------------------------------------------------------------------------
# Brownian dynamics + Stokesian dynamics (seed, Methods "Stokesian Dynamics")

#: Environment variable that overrides the Stokesian ``method`` of every job.
STOKESIAN_METHOD_ENV = "CONFSUSP_STOKESIAN_METHOD"
#: Per-frame viscosities summarised (mean, standard error) in ``stokesian.json``.
STOKESIAN_KEYS = (
    "eta_stresslet",
    "eta_wall",
    "eta_lubrication_repulsion",
    "eta_stresslet_plane",
    "eta_wall_plane",
    "eta_lubrication_repulsion_plane",
)


def stokesian_settings_of(job):
    """The :class:`~hoomd_confsusp.workflow.presets.StokesianSettings` of a job's study.

    Read from the signac project document (key ``"stokesian"``, written by
    :func:`hoomd_confsusp.workflow.runner.init_study`); a project without the key gets
    the reduced preset's settings.

    Raises:
        JobError: if the stored settings are invalid.
    """
    from hoomd_confsusp.workflow.presets import StokesianSettings, stokesian_settings

    stored = None
    try:
        stored = job.project.doc.get("stokesian")
    except Exception:  # noqa: BLE001 (a plain directory, or an unreadable project document)
        stored = None
    try:
        if stored is None:
            return stokesian_settings("reduced")
        doc = stored() if callable(stored) else stored
        return StokesianSettings.from_dict(json.loads(json.dumps(dict(doc))))
    except (TypeError, ValueError) as err:
        raise J.JobError(job, "stokesian", f"bad Stokesian settings in the project document: "
                         f"{err}") from None  # fmt: skip


def stokesian_applicable(job, settings) -> tuple[bool, str]:
    """Whether a job gets Brownian + Stokesian dynamics under ``settings``, and why not."""
    if not settings.enabled:
        return False, "Stokesian dynamics is switched off for this study"
    sp = J.statepoint_of(job)
    if sp.get("gap") is None and not settings.bulk:
        return False, "bulk box: the study evaluates confined jobs only"
    if settings.phis is not None and not any(abs(sp["phi"] - p) < 1e-9 for p in settings.phis):
        return False, f"phi = {sp['phi']} is not among the study's SD volume fractions"
    if settings.monodisperse_only and len(sp.get("species") or []) > 1:
        return False, "bidisperse series: the study evaluates monodisperse suspensions only"
    return True, ""


def brownian_protocol(job, settings):
    """The :class:`~hoomd_confsusp.brownian.protocol.BrownianProtocol` of a job.

    The study's base protocol with its overrides; gap, phi and the random seed come
    from the state point, a bidisperse species list gives ``size_ratio`` and
    ``number_ratio`` (large spheres of radius 1).

    Raises:
        JobError: if the protocol cannot be built (for instance a phi that the
            protocol's initial dilute placement exceeds).
    """
    from hoomd_confsusp.brownian.protocol import PRESETS as BD_PRESETS

    spec = J.load_spec(job, "brownian")
    try:
        base = BD_PRESETS[settings.base]
    except KeyError:
        raise J.JobError(job, "brownian", f"unknown Brownian protocol {settings.base!r}; "
                         f"choose one of {', '.join(sorted(BD_PRESETS))}") from None  # fmt: skip
    radii = sorted((s.radius, s.number_fraction) for s in spec.species)
    kw = {"gap": None if spec.bulk else float(spec.gap), "phi": float(spec.phi),
          "seed": int(spec.seed)}  # fmt: skip
    if len(radii) == 2:
        (rs, fs), (rl, fl) = radii
        kw.update(size_ratio=rs / rl, number_ratio=fs / fl)
    elif len(radii) > 2:
        raise J.JobError(job, "brownian", "more than two species: the Brownian protocol "
                         "knows one size ratio")  # fmt: skip
    if spec.bulk:
        # The bulk reference is placed at phi directly and held for the compression
        # time: the protocol's x-z compression of a bulk box needs an initial box 3.2x
        # longer in x and z at phi = 0.05, and in the small boxes of the reduced study
        # it leaves overlaps that the Stokesian far field refuses.
        merged = {**settings.brownian, **kw}
        t = merged.get("compression_time", base.compression_time)
        frames = merged.get("compression_frames", base.compression_frames)
        kw.update(phi_initial=float(spec.phi), compression_time=0.0,
                  equilibration_time=float(t), equilibration_frames=int(frames))  # fmt: skip
    try:
        return dataclasses.replace(base, **{**settings.brownian, **kw})
    except (TypeError, ValueError) as err:
        raise J.JobError(job, "brownian", f"impossible Brownian protocol: {err}") from None


def brownian_unguarded(job, settings=None, progress: bool = False) -> dict:
    """Brownian dynamics of the job's state point; ``brownian/`` + ``brownian_complete.json``.

    The seed's configuration generator (hard spheres by Heyes-Melrose, repulsive LJ
    walls, compression then oscillatory shear; :func:`hoomd_confsusp.brownian.run_protocol`)
    at the job's gap and phi, with the study's protocol (:func:`brownian_protocol`). The
    run checkpoints every frame and resumes after an interruption. Jobs the study does
    not evaluate (:func:`stokesian_applicable`) get a record marked ``applicable: False``.

    Raises:
        JobError: if the run cannot start, stops early, or an earlier run in
            ``brownian/`` used another protocol.
    """
    from hoomd_confsusp.brownian import run_protocol
    from hoomd_confsusp.brownian.integrator import OverlapError

    settings = settings or stokesian_settings_of(job)
    ok, why = stokesian_applicable(job, settings)
    if not ok:
        rec = {"applicable": False, "reason": why}
        J.write_json(job, J.BROWNIAN_DONE_FILE, rec)
        return rec
    protocol = brownian_protocol(job, settings)
    out = J.fn(job, J.BROWNIAN_DIR)
    try:
        summary = run_protocol(protocol, out, resume=True, progress=progress)
    except (ValueError, OverlapError) as err:
        raise J.JobError(job, "brownian", f"Brownian dynamics failed ({err}); delete "
                         f"{J.BROWNIAN_DIR}/ to start it afresh") from None  # fmt: skip
    if summary.get("status") != "complete":
        raise J.JobError(job, "brownian", f"the Brownian run stopped ({summary.get('status')}, "
                         f"{summary.get('intervals_done')} of {summary.get('intervals_total')} "
                         "frames); run brownian again to resume")  # fmt: skip
    rec = {"applicable": True, "protocol": protocol.to_dict(),
           "trajectory": f"{J.BROWNIAN_DIR}/trajectory.gsd",
           "wall_time_s": summary.get("wall_time_s"),
           "frames": summary.get("intervals_total"),
           "overlap_max": summary.get("overlap_max"),
           "finished": time.strftime("%Y-%m-%dT%H:%M:%S")}  # fmt: skip
    J.write_json(job, J.BROWNIAN_DONE_FILE, rec)
    return rec


def shear_frames(path: str, count: int, stride: int) -> list[int]:
    """Indices of ``count`` shear-stage frames of a Brownian trajectory, ``stride`` apart.

    Counted back from the last frame; fewer if the shear stage is shorter.

    Raises:
        ValueError: if the file holds no shear-stage frame.
    """
    import gsd.hoomd

    from hoomd_confsusp.brownian.io import STAGE_CODES

    key = "log/confsusp/stage"
    try:
        log = gsd.hoomd.read_log(path, scalar_only=True)
    except Exception as err:  # noqa: BLE001 (gsd raises several kinds)
        raise ValueError(f"{path} cannot be read ({err})") from None
    if key not in log:
        raise ValueError(f"{path} logs no {key}: not a Brownian-dynamics trajectory")
    stage = np.asarray(log[key]).ravel()
    idx = np.flatnonzero(stage == STAGE_CODES["shear"])
    if idx.size == 0:
        raise ValueError(f"{path} has no shear-stage frame")
    picked = idx[::-1][:: int(stride)][: int(count)]
    return sorted(int(i) for i in picked)


def _evaluate_frame(conf, settings, method):
    """:func:`hoomd_confsusp.stokesian.evaluate.evaluate_configuration` of one slab frame."""
    from hoomd_confsusp.stokesian.evaluate import evaluate_configuration

    tol = {} if settings.tol is None else {"tol": settings.tol}
    return evaluate_configuration(
        conf,
        lubrication=True,
        wall_radius=settings.wall_radius,
        wall_spacing=settings.wall_spacing,
        compare_lubrication_repulsion=settings.compare_lubrication_repulsion,
        method=method,
        **tol,
    )


def _evaluate_bulk_frame(path: str, index: int, settings, method: str) -> dict:
    """Stokesian viscosity of one bulk (Lees-Edwards) Brownian frame.

    :func:`hoomd_confsusp.analysis.frames.read_frame` refuses tilted boxes, so the frame
    is read with gsd and passed to
    :func:`hoomd_confsusp.stokesian.viscosity.high_frequency_viscosity` with the
    project's Lees-Edwards box (strain = the GSD tilt xy); the lubrication-repulsion
    comparison uses
    :func:`hoomd_confsusp.stokesian.evaluate.lubrication_repulsion_viscosity_bulk`.
    """
    import gsd.hoomd

    from hoomd_confsusp.box import Box as ProjectBox
    from hoomd_confsusp.stokesian.viscosity import high_frequency_viscosity

    with gsd.hoomd.open(path, "r") as traj:
        f = traj[index]
    lx, ly, lz, xy = (float(v) for v in f.configuration.box[:4])
    d = np.asarray(f.particles.diameter, float)
    if d.size == 0 or not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError("the frame's diameters must be positive")
    x = np.asarray(f.particles.position, float)
    from hoomd_confsusp.stokesian.evaluate import choose_method

    # auto picks by size; an explicit dense is refused (ValueError) when it cannot fit
    method = choose_method(x.shape[0], method)
    box = ProjectBox(lx, ly, lz, kind="lees_edwards", strain=xy)
    tol = {} if settings.tol is None else {"tol": settings.tol}
    r = high_frequency_viscosity(x, 0.5 * d, box, lubrication=True, method=method, **tol)
    lub = r.info.get("lubrication", {}) if isinstance(getattr(r, "info", None), dict) else {}
    extra = {}
    if settings.compare_lubrication_repulsion:
        from hoomd_confsusp.stokesian.evaluate import lubrication_repulsion_viscosity_bulk

        lr = lubrication_repulsion_viscosity_bulk(x, 0.5 * d, box)["eta"]
        extra = {"eta_lubrication_repulsion": lr, "eta_lubrication_repulsion_plane": lr}
    return {
        **extra,
        "eta_stresslet": float(r.eta),
        "eta_stresslet_plane": float(r.eta),
        "S_xy": np.asarray(r.stresslets)[:, 0, 1],
        "n": int(x.shape[0]),
        "n_wall": 0,
        "wall_source": "none (bulk)",
        "box": [lx, ly, lz, xy],
        "step": int(f.configuration.step),
        "phi": float(np.sum(np.pi / 6 * d**3) / (lx * ly * lz)),
        "lubrication_pairs": lub.get("n_pairs"),
        "regularised_pairs": lub.get("n_regularised"),
        "method": method,
    }


def _plane_normalised(res: dict) -> None:
    """Add ``*_plane`` viscosities: the excess over the wall-plane gap H, not the centre gap.

    The SD estimators (and the frozen lubrication-repulsion one) divide the excess
    stress by the distance between the wall spheres' centre planes,
    ``gap_wall_centres = H + 2 a_w``; the lubrication-repulsion shear runs divide by the
    gap H between the wall planes. ``eta_plane = 1 + (eta - 1) gap_wall_centres / H``
    puts both on the stress per volume ``A H``.
    """
    hc, h = res.get("gap_wall_centres"), res.get("gap")
    if not hc or not h:
        return
    for k in ("eta_stresslet", "eta_wall", "eta_lubrication_repulsion"):
        if res.get(k) is not None:
            res[k + "_plane"] = 1.0 + (float(res[k]) - 1.0) * float(hc) / float(h)


def summarise_frames(frames: list[dict]) -> dict:
    """Mean, standard error (``std / sqrt(n)``, None for one frame) and n of each viscosity."""
    out = {}
    for k in STOKESIAN_KEYS:
        v = np.array([f[k] for f in frames if f.get(k) is not None], float)
        if v.size:
            err = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else None
            out[k] = {"mean": float(v.mean()), "stderr": err, "n_frames": int(v.size)}
    return out


def stokesian_unguarded(job, method: str | None = None, settings=None, log=None) -> dict:
    """Stokesian-dynamics viscosity of the job's Brownian frames; ``stokesian.json``.

    For each selected shear-stage frame of ``brownian/trajectory.gsd``
    (:func:`shear_frames`) the confined high-frequency viscosity by Stokesian dynamics
    (:func:`hoomd_confsusp.stokesian.evaluate.evaluate_configuration`: RPY far field,
    exact two-body lubrication, smooth walls replaced by touching lattices of wall
    spheres), and optionally the lubrication-repulsion model's hydrodynamic viscosity of
    the same frozen frame. After every frame the results so far are written atomically
    to ``stokesian_partial.json``, so an interrupted operation resumes with the next
    frame; when all are done ``stokesian.json`` (per-frame values, mean and standard
    error) replaces it.

    Args:
        job: a signac job.
        method: ``"dense"``, ``"matrix_free"``, ``"matrix_free_direct"`` or ``"auto"``;
            None: the environment variable
            ``CONFSUSP_STOKESIAN_METHOD``, else the study's setting.
        settings: :class:`~hoomd_confsusp.workflow.presets.StokesianSettings` (default:
            the study's, :func:`stokesian_settings_of`).
        log: callable for one line per frame (default: silent).

    Raises:
        JobError: if the job has no Brownian frames (run ``brownian`` first), the
            trajectory is unreadable, or a frame cannot be evaluated.
    """
    from hoomd_confsusp.analysis.frames import read_frame
    from hoomd_confsusp.workflow.presets import SD_METHODS

    settings = settings or stokesian_settings_of(job)
    method = method or os.environ.get(STOKESIAN_METHOD_ENV) or settings.method
    if method not in SD_METHODS:
        raise J.JobError(job, "stokesian", f"method must be one of {', '.join(SD_METHODS)}; "
                         f"got {method!r}")  # fmt: skip
    if not J.has_brownian(job):
        raise J.JobError(job, "stokesian", f"the job has no Brownian-dynamics frames "
                         f"({J.BROWNIAN_DONE_FILE} is missing); run the brownian "
                         "operation first")  # fmt: skip
    done = J.read_json(job, J.BROWNIAN_DONE_FILE, "stokesian")
    if not done.get("applicable", True):
        rec = {"applicable": False, "reason": done.get("reason", "not applicable")}
        J.write_json(job, J.STOKESIAN_FILE, rec)
        return rec
    path = J.fn(job, done.get("trajectory", f"{J.BROWNIAN_DIR}/trajectory.gsd"))
    if not os.path.isfile(path):
        raise J.JobError(job, "stokesian", f"the job has no Brownian-dynamics frames "
                         f"({os.path.relpath(path, J.job_path(job))} is missing); delete "
                         f"{J.BROWNIAN_DONE_FILE} and run brownian again")  # fmt: skip
    try:
        idx = shear_frames(path, settings.frames, settings.frame_stride)
    except ValueError as err:
        raise J.JobError(job, "stokesian", f"no Brownian frames to evaluate: {err}") from None
    options = {"method": method, "frames": idx, "wall_radius": settings.wall_radius,
               "wall_spacing": settings.wall_spacing, "tol": settings.tol,
               "compare_lubrication_repulsion": settings.compare_lubrication_repulsion,
               "brownian_protocol": done.get("protocol")}  # fmt: skip
    results = {}
    if J.isfile(job, J.STOKESIAN_PARTIAL_FILE):
        try:
            part = J.read_json(job, J.STOKESIAN_PARTIAL_FILE, "stokesian")
        except J.JobError:
            part = {}  # a torn file from a crash: start the frames again
        same = {k: v for k, v in (part.get("options") or {}).items() if k != "method"} == {
            k: v for k, v in options.items() if k != "method"}  # fmt: skip
        if same:  # the method changes the speed, not the answer (dense = matrix-free to 1e-6)
            results = {int(f["frame"]): f for f in part.get("frames", [])}
    t_all = time.perf_counter()
    warnings_seen = []
    bulk = J.is_bulk(job)
    for i in idx:
        if i in results:
            continue
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                if bulk:
                    res = _evaluate_bulk_frame(path, i, settings, method)
                else:
                    conf = read_frame(path, i)
                    if any("particles/diameter" in str(w.message) for w in caught):
                        raise ValueError("the frame stores no diameters (radii set the physics)")
                    res = _evaluate_frame(conf, settings, method)
            warnings_seen += [str(w.message) for w in caught]
        except (ValueError, np.linalg.LinAlgError, RuntimeError) as err:
            raise J.JobError(job, "stokesian", f"frame {i} of {os.path.basename(path)}: "
                             f"{err}") from None  # fmt: skip
        res = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in res.items()}
        _plane_normalised(res)
        res.setdefault("method", method)  # the solver reports the one it used ("auto")
        res.update(frame=int(i), method_requested=method, wall_time_s=time.perf_counter() - t0)
        results[int(i)] = res
        frames = [results[k] for k in sorted(results)]
        partial = {"options": options, "frames": frames, "summary": summarise_frames(frames)}
        J.write_json(job, J.STOKESIAN_PARTIAL_FILE, partial)
        if log is not None:
            log(f"{J.describe(job)}: stokesian frame {i}: eta_SD = {res['eta_stresslet']:.4f}"
                f" ({res['wall_time_s']:.1f} s)")  # fmt: skip
    frames = [results[k] for k in idx]
    rec = {"applicable": True, "options": options, "frames": frames,
           "summary": summarise_frames(frames), "n": frames[0].get("n"),
           "n_wall": frames[0].get("n_wall"), "gap_H": frames[0].get("gap"),
           "gap_wall_centres": frames[0].get("gap_wall_centres"),
           "warnings": sorted(set(warnings_seen)),
           "wall_time_s": sum(f.get("wall_time_s", 0.0) for f in frames),
           "wall_time_this_call_s": time.perf_counter() - t_all}  # fmt: skip
    J.set_document(job, "stokesian", {k: rec[k] for k in ("summary", "n", "n_wall", "gap_H")},
                   "stokesian")  # fmt: skip
    J.write_json(job, J.STOKESIAN_FILE, rec)
    if J.isfile(job, J.STOKESIAN_PARTIAL_FILE):
        os.unlink(J.fn(job, J.STOKESIAN_PARTIAL_FILE))
    return rec


build = guarded("build")(build_unguarded)
relax = guarded("relax")(relax_unguarded)
shear = guarded("shear")(shear_unguarded)
rheology = guarded("rheology")(rheology_unguarded)
structure = guarded("structure")(structure_unguarded)
brownian = guarded("brownian")(brownian_unguarded)
stokesian = guarded("stokesian")(stokesian_unguarded)

#: (name, operation, postcondition, cost class) in order.
OPERATIONS = (
    ("build", build, J.is_built),
    ("relax", relax, J.is_relaxed),
    ("shear", shear, J.is_sheared),
    ("rheology", rheology, J.has_rheology),
    ("structure", structure, J.has_structure),
    ("brownian", brownian, J.has_brownian),
    ("stokesian", stokesian, J.has_stokesian),
)


#: Names of the operations, in order.
OPERATION_NAMES = tuple(name for name, _, _ in OPERATIONS)


def _selected(operations) -> tuple[str, ...]:
    """The operations to run: all, or the named ones (checked) in their order."""
    if operations is None:
        return OPERATION_NAMES
    unknown = sorted(set(operations) - set(OPERATION_NAMES))
    if unknown:
        raise ValueError(f"unknown operation(s) {', '.join(unknown)}; choose from "
                         f"{', '.join(OPERATION_NAMES)}")  # fmt: skip
    return tuple(n for n in OPERATION_NAMES if n in set(operations))


def pending_operations(job, operations=None) -> list[str]:
    """Names of the operations a job still needs (empty if complete or failed).

    Args:
        job: a signac job.
        operations: consider only these operation names (None: all).
    """
    if J.failed(job):
        return []
    keep = _selected(operations)
    return [name for name, _, done in OPERATIONS if name in keep and not done(job)]


def run_job(job, progress: bool = True, engine=None, on_operation=None, operations=None,
            threads: int | None = None) -> bool:  # fmt: skip
    """Run every pending operation of one job in order; stop at the first failure.

    Args:
        job: a signac job.
        progress: show the engine's progress bar.
        engine: the shear engine (see :func:`resolve_engine`).
        threads: threads of the compiled loops (None: :func:`job_threads`, one unless
            row says otherwise).
        on_operation: called as ``on_operation(job, name)`` after each operation.
        operations: run only these operation names (None: all); each still needs the
            products of the earlier ones, so name those too (``shear`` needs ``build``
            and ``relax``). The others stay pending for a later call.

    Returns:
        True if the job is complete afterwards (with ``operations``: if those are done),
        False if an operation failed.
    """
    keep = _selected(operations)
    for name, op, done in OPERATIONS:
        if J.failed(job):
            return False
        if done(job) or name not in keep:
            continue
        if name == "shear":
            op(job, progress=progress, engine=engine, threads=threads)
        else:
            op(job, threads=threads)
        if on_operation is not None:
            on_operation(job, name)
    if J.failed(job):
        return False
    if operations is not None:
        return not pending_operations(job, operations)
    return J.is_complete(job)
