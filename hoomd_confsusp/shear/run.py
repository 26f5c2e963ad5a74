"""Running a shear-cell simulation into its folder, and the summary of what it wrote.

:func:`run_shear` runs (or resumes) a run; :func:`step_warnings` flags overdamped steps
beyond the measured accuracy; :func:`rheology_summary` gives the viscosities of a stress
log; :func:`bulk_normal_stress` reads the normal stress of a finished bulk run.
"""

from __future__ import annotations

import io
import json
import pathlib
import sys
import time
import zipfile

import gsd.hoomd
import numpy as np

from hoomd_confsusp import __version__
from hoomd_confsusp.io import atomic_write_bytes, atomic_write_json
from hoomd_confsusp.models import (
    ACCURATE_MAX_DISPLACEMENT,
    ACCURATE_MAX_STRAIN_STEP,
    OscillatoryShear,
    Overdamped,
    ShearCellSpec,
    shear_direction,
)
from hoomd_confsusp.rheology import complex_viscosity
from hoomd_confsusp.shear.cell import ShearCell
from hoomd_confsusp.shear.sampling import _gsd_length, _log_frame, _read_log, _truncate_gsd


def bulk_normal_stress(run_dir) -> float:
    """The normal stress -sigma_yy a bulk reference run's particles carry (the reservoir).

    The mean of ``-(normal_stress_yy_hydro + normal_stress_yy_contact)`` over the run's
    analysed cycles (or strain): the load per area that holds a confined gap at the
    reservoir's normal stress (``NormalLoad(pressure=bulk_normal_stress(...))``).

    Args:
        run_dir: folder of a finished bulk run (``spec.json`` and ``log.gsd``).

    Raises:
        ValueError: if the folder holds no finished bulk run.
    """
    run_dir = pathlib.Path(run_dir)
    try:
        spec = ShearCellSpec.from_dict(json.loads((run_dir / "spec.json").read_text()))
    except (OSError, ValueError, TypeError, KeyError) as err:
        raise ValueError(f"{run_dir}: no readable spec.json of a shear run ({err})") from None
    if not spec.bulk:
        raise ValueError(f"{run_dir}: holds a confined run; the reference is a bulk run")
    log = _read_log(run_dir / "log.gsd")
    if "normal_stress_yy_contact" not in log or len(log.get("time", [])) == 0:
        raise ValueError(f"{run_dir}: no stress log (log.gsd); run it first")
    p = spec.protocol
    if isinstance(p, OscillatoryShear):
        start = p.duration - p.analysed_cycles * p.period
    else:
        start = p.duration - p.analysed_strain
    m = log["time"] >= start - 1e-9
    if not np.any(m) or log["time"][-1] < p.duration - 1e-6:
        raise ValueError(f"{run_dir}: the run has not finished its analysed part")
    s_yy = log["normal_stress_yy_hydro"][m] + log["normal_stress_yy_contact"][m]
    return float(-np.mean(s_yy))


def _peak_rss_mb() -> float | None:
    """Peak resident memory of this process [MB] (None where the OS does not say)."""
    try:
        import resource
    except ImportError:  # not on Windows
        return None
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux


def rheology_summary(spec: ShearCellSpec, log: dict[str, np.ndarray]) -> dict:
    """Complex viscosities (total, split, wall) from a stress log."""
    p = spec.protocol
    t = log["time"]
    out = {}
    d = shear_direction(p)
    along_x = d[2] == 0.0 and d[0] > 0.0

    def along(suffix):
        # the stress along the shear direction d: sigma_yx d_x + sigma_yz d_z
        xy = log["stress_xy" + suffix]
        return xy if along_x else d[0] * xy + d[2] * log["stress_zy" + suffix]

    parts = {s: along(s) for s in ("", "_hydro", "_contact", "_drag", "_wall")}
    # the contacts-with-their-hydrodynamic-response split (overdamped runs since 0.2)
    for suffix in ("_contact_total", "_hydro_flow_driven"):
        if "stress_xy" + suffix in log and (along_x or "stress_zy" + suffix in log):
            parts[suffix] = along(suffix)
    if "stress_zy" in log:
        # the in-plane viscosity tensor's components for this drive, and the response
        # across it (-d_z sigma_yx + d_x sigma_yz)
        parts["_xy"] = log["stress_xy"]
        parts["_zy"] = log["stress_zy"]
        parts["_transverse"] = -d[2] * log["stress_xy"] + d[0] * log["stress_zy"]
    if isinstance(p, OscillatoryShear):
        for suffix, s in parts.items():
            cv = complex_viscosity(t, s, p.gamma0, p.omega, p.analysed_cycles,
                                   t_end=p.duration)  # fmt: skip
            out["eta_star" + suffix] = cv.eta_star
            out["eta_prime" + suffix] = cv.eta_prime
            out["eta_double_prime" + suffix] = cv.eta_double_prime
            if suffix == "":
                out["phase"] = cv.phase
                out["harmonic_ratio_3"] = cv.harmonic_ratio_3
                out["eta_star_spread"] = cv.spread
                out["eta_star_per_cycle"] = list(cv.per_cycle)
    else:
        m = t >= p.duration - p.analysed_strain - 1e-12
        for suffix, s in parts.items():
            out["eta" + suffix] = float(np.mean(s[m]))
            out["eta_star" + suffix] = out["eta" + suffix]
        # standard error from 5 block means (the samples themselves are correlated)
        blocks = [b.mean() for b in np.array_split(parts[""][m], 5) if len(b)]
        out["eta_star_spread"] = float(np.std(blocks) / np.sqrt(max(1, len(blocks) - 1)))
    return out


def step_warnings(spec: ShearCellSpec) -> list[str]:
    """Warnings for overdamped steps beyond what the accuracy check allows.

    Args:
        spec: the state point.

    Returns:
        One message per step parameter above :data:`~hoomd_confsusp.models.
        ACCURATE_MAX_STRAIN_STEP` or :data:`~hoomd_confsusp.models.ACCURATE_MAX_DISPLACEMENT`
        (empty for the inertial integrator, whose step follows from its stability).
    """
    integ = spec.integrator
    if not isinstance(integ, Overdamped):
        return []
    out = []
    if integ.max_strain_step > ACCURATE_MAX_STRAIN_STEP:
        out.append(
            f"integrator.max_strain_step = {integ.max_strain_step:g} exceeds "
            f"{ACCURATE_MAX_STRAIN_STEP:g}, the largest step the accuracy check allows: on a "
            "22-sphere cell at H/2a = 2.5, |eta*| was within 3.1 % of a 1e-3-step reference up "
            "to 0.01 and 11 to 19 % low at 0.02 to 0.1; use --max-strain-step "
            f"{ACCURATE_MAX_STRAIN_STEP:g} or less (default 0.001)"
        )
    if integ.max_displacement > ACCURATE_MAX_DISPLACEMENT:
        out.append(
            f"integrator.max_displacement = {integ.max_displacement:g} a exceeds "
            f"{ACCURATE_MAX_DISPLACEMENT:g} a, a fifth of the lubrication range (0.05 a "
            "between equal spheres): one step can jump through the near field; the accuracy "
            "check covers steps up to 0.01 a; use --max-displacement "
            f"{ACCURATE_MAX_DISPLACEMENT:g} or less (default 0.001)"
        )
    return out


def run_shear(spec: ShearCellSpec, out_dir, progress: bool = True, max_wall_time=None,
              threads: int | None = None) -> dict:  # fmt: skip
    """Run (or resume) one shear-cell simulation and write its outputs to ``out_dir``.

    Args:
        spec: the state point.
        out_dir: folder for trajectory.gsd, log.gsd, checkpoint.npz and summary.json.
        progress: show a tqdm progress bar (strain and ETA).
        max_wall_time: stop cleanly (resumable) after this many seconds.
        threads: threads of the compiled loops for this run (None: the process's
            setting, :func:`~hoomd_confsusp.threads.get_num_threads`); the results do
            not depend on it. The summary records it.

    Returns:
        The summary dict (also written to ``summary.json``); ``completed`` is False if the
        run stopped early; ``warnings`` lists steps beyond the measured accuracy
        (:func:`step_warnings`), which are also printed to stderr.
    """
    from hoomd_confsusp.threads import num_threads

    with num_threads(threads) as used:  # checks the count
        return _run_shear(spec, out_dir, progress, max_wall_time, used)


def _run_shear(spec: ShearCellSpec, out_dir, progress: bool, max_wall_time, threads: int) -> dict:
    from tqdm.auto import tqdm

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    spec_path = out / "spec.json"
    if spec_path.exists():
        try:
            old = json.loads(spec_path.read_text())
        except json.JSONDecodeError as err:
            raise ValueError(f"{spec_path}: unreadable ({err}); remove it to start over") from None
        if old != spec.to_dict():
            raise ValueError(f"{out}: holds a run of a different state point; use another folder")
    t_wall0 = time.perf_counter()
    # build (and so validate) the cell before the folder records the state point: a
    # refused geometry leaves the folder free for the corrected request
    sim = ShearCell(spec)
    if not spec_path.exists():
        atomic_write_json(spec_path, spec.to_dict())
    warnings = step_warnings(spec)
    for message in warnings:
        print(f"confsusp shear: warning: {message}", file=sys.stderr)
    traj, logf, ckpt = out / "trajectory.gsd", out / "log.gsd", out / "checkpoint.npz"
    n_frames = n_samples = 0
    # wall-clock seconds of the earlier segments of a resumed run (up to their checkpoint)
    wall_time_before = cpu_time_before = 0.0
    t_cpu0 = time.process_time()
    if ckpt.exists():
        try:
            with np.load(ckpt, allow_pickle=False) as st:
                sim.restore(st)
                n_frames, n_samples = int(st["n_frames"]), int(st["n_samples"])
                if "wall_time_s" in st.files:
                    wall_time_before = float(st["wall_time_s"])
                if "cpu_time_s" in st.files:
                    cpu_time_before = float(st["cpu_time_s"])
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as err:
            raise ValueError(
                f"{ckpt}: cannot resume ({err}); move the folder aside to start over"
            ) from None
        for path, count, what in ((traj, n_frames, "frames"), (logf, n_samples, "samples")):
            on_disk = _gsd_length(path)
            if on_disk < count:
                raise ValueError(
                    f"{ckpt}: records {count} {what} but {path.name} holds {on_disk}; the "
                    "folder is inconsistent: move it aside to start over"
                )
            _truncate_gsd(path, count)
    elif traj.exists() or logf.exists():
        traj.unlink(missing_ok=True)
        logf.unlink(missing_ok=True)
    p = spec.protocol
    period = p.period if isinstance(p, OscillatoryShear) else 1.0
    dt_sample = period / spec.samples_per_cycle
    dt_frame = period / spec.frames_per_cycle
    total = p.duration
    events = np.union1d(np.arange(0, total + 1e-9 * period, dt_sample),
                        np.arange(0, total + 1e-9 * period, dt_frame))  # fmt: skip
    bar = tqdm(total=round(abs(total), 6), disable=not progress, unit="t", desc="shear",
               initial=round(sim.time, 6))  # fmt: skip
    stopped = False
    with gsd.hoomd.open(str(traj), "a") as ftraj, gsd.hoomd.open(str(logf), "a") as flog:
        for t_ev in events:
            if t_ev < sim.time - 1e-12 * period:
                continue
            sim.advance(t_ev)
            bar.update(max(0.0, min(round(sim.time, 6), bar.total) - bar.n))
            bar.set_postfix(strain=f"{sim.strain(sim.time):+.3f}")
            k_sample = round(t_ev / dt_sample, 6)
            k_frame = round(t_ev / dt_frame, 6)
            is_sample = abs(k_sample - round(k_sample)) < 1e-6 and round(k_sample) >= n_samples
            is_frame = abs(k_frame - round(k_frame)) < 1e-6 and round(k_frame) >= n_frames
            if not (is_sample or is_frame):
                continue
            log = sim.sample()
            if is_sample:
                flog.append(_log_frame(sim.step, log))
                n_samples += 1
            if is_frame:
                ftraj.append(sim.frame(log))
                n_frames += 1
                ftraj.flush()
                flog.flush()
                wall_time = wall_time_before + time.perf_counter() - t_wall0
                cpu_time = cpu_time_before + time.process_time() - t_cpu0
                st = sim.state() | {"n_frames": np.array(n_frames),
                                    "n_samples": np.array(n_samples),
                                    "wall_time_s": np.array(wall_time),
                                    "cpu_time_s": np.array(cpu_time)}  # fmt: skip
                buf = io.BytesIO()
                np.savez(buf, **st)
                atomic_write_bytes(ckpt, buf.getvalue())
                # identical neighbour lists after a resume and in a continuous run
                sim.refresh_neighbors()
                if max_wall_time is not None and time.perf_counter() - t_wall0 > max_wall_time:
                    stopped = True
                    break
    bar.close()
    log = _read_log(logf, n_samples)
    completed = bool(not stopped and abs(sim.time - total) < 1e-9 * period)
    segment = time.perf_counter() - t_wall0  # one reading: total = earlier + this segment
    summary = {
        "spec": spec.to_dict(),
        "version": __version__,
        # the one-body drag fraction the run used (the API and CLI default is 0.01)
        "self_drag": spec.integrator.self_drag,
        "warnings": warnings,
        "completed": completed,
        "n_particles": sim.n,
        "n_wall_particles": int(sum(w.n for w in sim.cell.walls)),
        "phi": sim.cell.phi,
        "H": sim.cell.H,
        "steps": sim.step,
        "time": sim.time,
        "time_step": getattr(sim, "dt_inertial", None),
        "wall_time_s": wall_time_before + segment,
        "wall_time_segment_s": segment,
        # CPU seconds of this process (all its threads), all segments: what a job costs
        "cpu_time_s": cpu_time_before + time.process_time() - t_cpu0,
        # threads of the compiled loops in this segment (the results do not depend on it)
        "threads": threads,
        "peak_rss_mb": _peak_rss_mb(),
    }
    if getattr(spec.integrator, "squeeze", "explicit") == "implicit":
        # conjugate-gradient iterations of the implicit squeeze (this segment's steps)
        summary["squeeze_iterations_max"] = sim.squeeze_max_iterations
    if "overlap_max" in log:
        summary["overlap_mean"] = float(np.mean(log["overlap_mean"]))
        summary["overlap_max"] = float(np.max(log["overlap_max"]))
    covered = (p.cycles >= p.analysed_cycles if isinstance(p, OscillatoryShear)
               else p.strain_total >= p.analysed_strain)  # fmt: skip
    if completed and covered:
        summary.update(rheology_summary(spec, log))
        summary["eta_star_source"] = (
            "volume-averaged pair stress (hydrodynamic + contact), as in the seed; "
            "eta_star_wall is the walls' traction; both exclude the solvent's eta_f"
        )
        if "eta_prime" in summary:
            # add the solvent: eta_r* = (1 + eta') - i eta''
            summary["eta_star_relative"] = float(
                np.hypot(1.0 + summary["eta_prime"], summary["eta_double_prime"])
            )
        wall, pair = summary.get("eta_star_wall"), summary.get("eta_star")
        if not spec.bulk and wall is not None and pair and abs(wall - pair) > 0.1 * abs(pair):
            summary["stress_balance_warning"] = (
                f"the wall traction (|eta*| = {wall:.4g}) differs from the pair stress "
                f"({pair:.4g}): the one-body drag carries the rest (eta_star_drag); walls "
                "that do not lubricate pass little shear in this model"
            )
        if not spec.bulk:
            summary["effective_strain"] = _effective_strain_record(traj, summary)
            summary["eta_star_effective"] = summary["effective_strain"].get(
                "eta_star_effective")  # fmt: skip
    elif completed:
        summary["rheology"] = "skipped: the run is shorter than the analysed window"
    atomic_write_json(out / "summary.json", summary)
    return summary


def _effective_strain_record(traj, summary: dict) -> dict:
    """The strain the suspension feels over the analysed cycles, and |eta*| with it.

    The walls slip, so the suspension feels less than the imposed strain
    (:func:`hoomd_confsusp.analysis.strain.run_record`); never raises.
    """
    from hoomd_confsusp.analysis.strain import run_record

    try:
        return run_record(traj, summary)
    except Exception as err:  # noqa: BLE001 (a diagnostic must not fail a finished run)
        return {"available": False, "reason": f"{type(err).__name__}: {err}"}
