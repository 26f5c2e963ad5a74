"""Run a :class:`~hoomd_confsusp.brownian.protocol.BrownianProtocol` to an output folder.

The run is a sequence of output intervals (``protocol.schedule()``); after each one the
state is checkpointed and a GSD frame appended (see :mod:`hoomd_confsusp.brownian.io`).
The noise of interval k is drawn from ``SeedSequence([seed, k])``, so an interrupted and
resumed run is identical to an uninterrupted one. Ctrl-C (or SIGTERM) stops after the
current step; the state of the last completed interval is kept and ``summary.json``
says ``"status": "interrupted"``.

With a reservoir (``protocol.reservoir``) N changes between frames: each frame holds the
spheres present at its end, ``particles/velocity`` is 0 for those inserted during the
interval, ``log/particles/confsusp/tag`` names every sphere, and the summary's
``reservoir`` block gives the mean N, the gap's mean phi and the acceptance rates against
the reservoir's volume fraction and pressure.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import platform
import signal
import time

import numpy as np

from hoomd_confsusp.box import Box
from hoomd_confsusp.brownian import io
from hoomd_confsusp.brownian.integrator import BrownianSimulation, BrownianWalls
from hoomd_confsusp.brownian.protocol import BrownianProtocol
from hoomd_confsusp.contact import WallLJ
from hoomd_confsusp.packing import random_packing

SUMMARY_SCHEMA = "hoomd_confsusp.brownian_summary/1"


def _types(radii: np.ndarray) -> tuple[list[str], np.ndarray]:
    sizes = np.unique(radii)[::-1]  # large first
    names = [chr(ord("A") + k) for k in range(len(sizes))]
    typeid = np.searchsorted(-sizes, -radii)
    return names, typeid


def _typeid(p: BrownianProtocol, radii: np.ndarray) -> np.ndarray:
    """Type of each sphere, numbered as the protocol's species (large first)."""
    sizes = np.unique(p.radii())[::-1]
    return np.searchsorted(-sizes, -radii)


def _interval_velocity(sim, tags0, disp0, t0) -> np.ndarray:
    """Mean velocity over the interval of the spheres present throughout (others: 0)."""
    vel = np.zeros((sim.n, 3))
    tags, disp = sim.tags, sim.displacement
    order = np.argsort(tags0)
    k = np.minimum(np.searchsorted(tags0[order], tags), max(tags0.size - 1, 0))
    found = tags0[order][k] == tags if tags0.size else np.zeros(sim.n, dtype=bool)
    vel[found] = (disp[found] - disp0[order[k[found]]]) / (sim.time - t0)
    return vel


@contextlib.contextmanager
def _sigterm_as_interrupt():
    def handler(signum, frame):
        raise KeyboardInterrupt

    try:
        old = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not in the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def build_simulation(protocol: BrownianProtocol) -> BrownianSimulation:
    """The initial state: random overlap-free placement at ``phi_initial``."""
    p = protocol
    rad = p.radii()
    Lx, Ly, Lz = p.lengths(p.phi_initial)
    kind = "lees_edwards" if p.gap is None else "slab"
    box = Box(Lx, Ly, Lz, kind)
    pk = random_packing(rad, box, seed=p.seed)
    walls = None
    if kind == "slab":
        walls = BrownianWalls(WallLJ(epsilon=p.kT * p.Pe, sigma=1.0, alpha=0.0, r_cut=1.0),
                              implicit=p.implicit_wall)  # fmt: skip
    return BrownianSimulation(pk.positions, rad, box, walls, kT=p.kT, drag=p.drag, seed=p.seed,
                              max_overlap=p.max_overlap, max_sweeps=p.max_sweeps,
                              overlap_tolerance=p.overlap_tolerance,
                              reservoir=p.reservoir)  # fmt: skip


def run_protocol(
    protocol: BrownianProtocol,
    out: str,
    resume: bool = True,
    progress: bool = True,
    max_intervals: int | None = None,
) -> dict:
    """Run (or resume) a protocol, writing ``trajectory.gsd`` and ``summary.json``.

    Args:
        protocol: the run's parameters.
        out: output folder (created if missing).
        resume: continue from ``checkpoint.npz`` if present (its protocol must match);
            otherwise start afresh, replacing earlier output.
        progress: show a tqdm bar.
        max_intervals: stop after this many intervals in this call (for tests of
            interruption); the run is then reported as ``"interrupted"``.

    Returns:
        The summary dictionary also written to ``summary.json``.
    """
    from tqdm.auto import tqdm

    p = protocol
    os.makedirs(out, exist_ok=True)
    gsd_path = os.path.join(out, "trajectory.gsd")
    ckpt_path = os.path.join(out, "checkpoint.npz")
    summary_path = os.path.join(out, "summary.json")
    schedule = p.schedule()
    sim = build_simulation(p)
    names, _ = _types(p.radii())
    L_start = p.lengths(p.phi_initial)
    L_end = p.lengths(p.phi)
    H = p.H

    ckpt = io.load_checkpoint(ckpt_path) if resume else None
    if ckpt is not None:
        saved = json.loads(str(ckpt["protocol"]))
        if saved != json.loads(json.dumps(p.to_dict())):
            raise ValueError(
                f"resume: {ckpt_path} was written by a different protocol; use a new --out "
                "or start afresh (--restart)"
            )
        particles = {}
        if "radii" in ckpt:  # N may have changed (exchange with a reservoir)
            particles = dict(radii=ckpt["radii"], tags=ckpt["tags"],
                             next_tag=int(ckpt["next_tag"]))  # fmt: skip
        sim.restore(ckpt["positions"], ckpt["images"], ckpt["displacement"],
                    float(ckpt["time"]), float(ckpt["strain"]), int(ckpt["step"]),
                    lengths=(float(ckpt["lengths"][0]), float(ckpt["lengths"][2])),
                    **particles)  # fmt: skip
        done = int(ckpt["interval"]) + 1
        t_shear0 = float(ckpt["t_shear0"])
        frame_log = json.loads(str(ckpt["frame_log"]))
        n_frames = io.gsd_frame_count(gsd_path)
        if n_frames > done + 1:
            io.truncate_gsd(gsd_path, done + 1)
        elif n_frames < done + 1:  # interrupted between checkpoint and frame
            if n_frames < done:
                raise ValueError(f"resume: {gsd_path} has {n_frames} frames, expected {done + 1}")
            _append(gsd_path, sim, p, names, np.asarray(ckpt["velocity"]), frame_log)
        wall_time0 = float(ckpt["wall_time"])
    else:
        for path in (gsd_path, ckpt_path, summary_path):
            if os.path.exists(path):
                os.remove(path)
        done, t_shear0, wall_time0 = 0, math.nan, 0.0
        frame_log = _frame_log(sim, "initial", None, p, H, shear_rate=0.0)
        vel0 = np.zeros((sim.n, 3))
        _checkpoint(ckpt_path, sim, p, -1, t_shear0, frame_log, vel0, 0.0)
        _append(gsd_path, sim, p, names, vel0, frame_log)

    omega, g0 = p.omega, p.strain_amplitude

    def lengths_of_time(t):
        s = min(max(t / p.compression_time, 0.0), 1.0) if p.compression_time > 0 else 1.0
        return (L_start[0] + s * (L_end[0] - L_start[0]), L_start[2] + s * (L_end[2] - L_start[2]))

    status = "complete"
    t_wall = time.perf_counter()
    steps0 = sim.step_count
    todo = schedule[done:]
    if max_intervals is not None:
        todo = todo[: int(max_intervals)]
    bar = tqdm(total=len(schedule), initial=done, disable=not progress, unit="frame",
               desc="brownian", dynamic_ncols=True)  # fmt: skip
    try:
        with _sigterm_as_interrupt():
            for item in todo:
                k, stage = item["index"], item["stage"]
                if stage == "shear" and not math.isfinite(t_shear0):
                    t_shear0 = sim.time

                def strain_of_time(t, t0=t_shear0):
                    return g0 * math.sin(omega * (t - t0))

                sim.reseed(k)
                sim.engine.invalidate_pairs()  # same summation order after a resume
                disp0, tags0 = sim.displacement, sim.tags
                t0 = sim.time
                exchange = p.reservoir is not None and (stage != "shear" or
                                                        p.reservoir.during_shear)  # fmt: skip
                per = item["steps"] // item["samples"]
                samples, sample_t, avgs = [], [], []
                for s in range(item["samples"]):
                    n = per if s < item["samples"] - 1 else item["steps"] - per * s
                    ts = sim.time
                    sim.run(
                        n,
                        item["dt"],
                        strain_of_time=strain_of_time if stage == "shear" else None,
                        lengths_of_time=lengths_of_time if stage == "compress" else None,
                        exchange=exchange,
                    )
                    a = sim.averages()
                    avgs.append(a)
                    samples.append(a.stress_hard_sphere[0, 1])
                    sample_t.append(0.5 * (ts + sim.time))
                if stage == "compress" and k == len([s for s in schedule if s["stage"] ==
                                                     "compress"]) - 1:  # fmt: skip
                    sim.engine.rescale(L_end[0], L_end[2])  # land exactly on phi
                rate = (
                    g0 * omega * math.cos(omega * (sim.time - t_shear0))
                    if stage == "shear"
                    else 0.0
                )
                frame_log = _frame_log(sim, stage, avgs, p, H, shear_rate=rate,
                                       samples=samples, sample_time=sample_t)  # fmt: skip
                vel = _interval_velocity(sim, tags0, disp0, t0)
                _checkpoint(ckpt_path, sim, p, k, t_shear0, frame_log, vel,
                            wall_time0 + time.perf_counter() - t_wall)  # fmt: skip
                _append(gsd_path, sim, p, names, vel, frame_log)
                bar.update(1)
                bar.set_postfix(stage=stage, phi=f"{sim.phi:.3f}", strain=f"{sim.strain:+.2f}",
                                refresh=False)  # fmt: skip
                done = k + 1
    except KeyboardInterrupt:
        status = "interrupted"
    finally:
        bar.close()
    if done < len(schedule):
        status = "interrupted"
    elapsed = time.perf_counter() - t_wall
    summary = summarize(gsd_path, p)
    summary.update(
        status=status,
        intervals_done=done,
        intervals_total=len(schedule),
        steps=sim.step_count,
        wall_time_s=wall_time0 + elapsed,
        steps_per_second_this_call=(sim.step_count - steps0) / elapsed if elapsed > 0 else None,
        machine=platform.platform(),
    )
    io.write_json(summary_path, summary)
    return summary


def _frame_log(sim, stage, avgs, p, H, shear_rate, samples=(), sample_time=()) -> dict:
    if avgs:
        w = np.array([a.steps for a in avgs], dtype=float)
        w /= w.sum()
        stress = sum(wi * a.stress_hard_sphere for wi, a in zip(w, avgs, strict=False))
        p_hs = float(sum(wi * a.pressure_hard_sphere for wi, a in zip(w, avgs, strict=False)))
        p_id = float(sum(wi * a.pressure_ideal for wi, a in zip(w, avgs, strict=False)))
        wb = float(sum(wi * a.wall_force_bottom for wi, a in zip(w, avgs, strict=False)))
        wt = float(sum(wi * a.wall_force_top for wi, a in zip(w, avgs, strict=False)))
        n_over = sum(a.overlaps_per_step * a.steps for a in avgs)
        ov_mean = sum(a.overlap_mean * a.overlaps_per_step * a.steps for a in avgs) / max(n_over, 1)
        ov_max = max(a.overlap_max for a in avgs)
        ops = float(sum(wi * a.overlaps_per_step for wi, a in zip(w, avgs, strict=False)))
        sweeps = float(sum(wi * a.sweeps_per_step for wi, a in zip(w, avgs, strict=False)))
        unconverged = float(sum(a.unconverged_steps for a in avgs))
    else:
        stress, p_hs, p_id = np.zeros((3, 3)), 0.0, sim.n * sim.kT / sim.volume
        wb = wt = ov_mean = ov_max = ops = sweeps = unconverged = 0.0
    s6 = [stress[0, 0], stress[0, 1], stress[0, 2], stress[1, 1], stress[1, 2], stress[2, 2]]
    log = {
        "time": sim.time,
        "strain": sim.strain,
        "shear_rate": shear_rate,
        "stage": io.STAGE_CODES[stage],
        "phi": sim.phi,
        "stress_hard_sphere": s6,
        "stress_xy_hard_sphere": stress[0, 1],
        "stress_xy_hard_sphere_samples": list(samples) or [0.0],
        "sample_time": list(sample_time) or [sim.time],
        "pressure_hard_sphere": p_hs,
        "pressure_osmotic": p_id + p_hs,
        "wall_force_bottom": wb,
        "wall_force_top": wt,
        "overlap_mean": ov_mean,
        "overlap_max": ov_max,
        "overlaps_per_step": ops,
        "overlap_residual": sim.largest_overlap(),
        "sweeps_per_step": sweeps,
        "unconverged_steps": unconverged,
    }
    if H is not None:
        log.update(wall_bottom_y=-H / 2, wall_top_y=H / 2, wall_displacement=sim.strain * H)
    if p.reservoir is not None:
        w = [a.steps for a in avgs] if avgs else []
        log.update(
            n_particles=sim.n,
            n_mean=float(np.average([a.n_mean for a in avgs], weights=w)) if avgs else sim.n,
            phi_mean=float(np.average([a.phi_mean for a in avgs], weights=w)) if avgs
            else sim.phi,
            **{name: sum(getattr(a, name) for a in avgs or ()) for name in io.EXCHANGE_COUNTS},
        )  # fmt: skip
    return {k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v) for k, v in log.items()}


def _checkpoint(path, sim, p, interval, t_shear0, frame_log, vel, wall_time) -> None:
    particles = {}
    if p.reservoir is not None:
        particles = dict(radii=sim.radii, tags=sim.tags, next_tag=np.int64(sim.engine.next_tag))
    io.save_checkpoint(
        path,
        **particles,
        positions=sim.positions,
        images=sim.images,
        displacement=sim.displacement,
        velocity=np.asarray(vel, dtype=float),
        time=np.float64(sim.time),
        strain=np.float64(sim.strain),
        step=np.int64(sim.step_count),
        lengths=np.array(sim.engine.lengths),
        interval=np.int64(interval),
        t_shear0=np.float64(t_shear0),
        wall_time=np.float64(wall_time),
        protocol=np.array(json.dumps(p.to_dict())),
        frame_log=np.array(json.dumps(io.json_safe(frame_log))),
    )


def _append(gsd_path, sim, p, names, vel, frame_log) -> None:
    import gsd.hoomd

    frame = io.make_frame(sim.step_count, sim.engine.lengths, sim.engine.x_offset, sim.positions,
                          sim.images, vel, sim.radii, names, _typeid(p, sim.radii), frame_log,
                          tags=sim.tags if p.reservoir is not None else None)  # fmt: skip
    mode = "r+" if os.path.exists(gsd_path) else "w"
    with gsd.hoomd.open(gsd_path, mode) as t:
        t.append(frame)
        t.flush()


def summarize(gsd_path: str, p: BrownianProtocol) -> dict:
    """Scalar results from the logged frames of a trajectory.

    Shear: the hard-sphere stress samples of the cycles after ``transient_cycles`` are
    projected onto the drive, sigma_xy(t) ~ gamma0 omega [eta' cos(omega t) +
    eta'' sin(omega t)], each sample being a mean over a sub-interval of width Delta
    (the projection is divided by sinc(omega Delta / 2) to undo that averaging).
    Viscosities are given in kT tau_D / a^3 and relative to the solvent,
    eta_f = drag / (6 pi a).

    Reservoir: the ``reservoir`` block gives the reservoir's phi, activity and
    Carnahan-Starling pressure and, for each stage with exchange (its second half; the
    first is taken as a transient), the mean N and phi, the acceptance of insertions and
    deletions and (slab) the mean normal force per area on each wall, which equals the
    reservoir's pressure in a wide gap at equilibrium.
    """
    import gsd.hoomd

    with gsd.hoomd.open(gsd_path, "r") as t:
        frames = [f.log for f in t]
    keys = {**io.LOG_KEYS, **(io.RESERVOIR_LOG_KEYS if p.reservoir else {})}
    doc = {"schema": SUMMARY_SCHEMA, "protocol": p.to_dict(), "frames": len(frames),
           "log_keys": keys, "units": {"length": "a (radius of the large spheres)",
           "energy": "kT", "time": "tau_D = drag a^2 / kT", "stress": "kT / a^3"}}  # fmt: skip

    def col(name, stage=None):
        out = []
        for f in frames:
            if stage is None or int(f["confsusp/stage"][0]) == io.STAGE_CODES[stage]:
                out.append(f[f"confsusp/{name}"])
        return out

    def stats(vals):
        v = np.asarray(vals, dtype=float)
        if v.size == 0:
            return None
        err = float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else None
        return {"mean": float(v.mean()), "stderr": err, "n": int(v.size)}

    phi = col("phi")
    doc["phi_final"] = float(phi[-1][0]) if phi else None
    doc["overlap_max"] = float(max(x[0] for x in col("overlap_max"))) if frames else None
    # trajectories written before the repeated sweeps have no residual column
    residual = col("overlap_residual") if frames and "confsusp/overlap_residual" in frames[
        0] else []  # fmt: skip
    doc["overlap_residual_max"] = float(max(x[0] for x in residual)) if residual else None
    unconverged = col("unconverged_steps") if residual else []
    doc["unconverged_steps"] = int(sum(x[0] for x in unconverged)) if residual else None
    comp = col("pressure_osmotic", "compress")
    if comp:
        doc["compression"] = {"pressure_osmotic_last_frame": float(comp[-1][0]),
                              "phi_last_frame": float(col("phi", "compress")[-1][0])}  # fmt: skip
    eq = col("pressure_osmotic", "equilibrate")
    if eq:
        doc["equilibration"] = {"pressure_osmotic": stats([x[0] for x in eq])}
    n_shear = len(col("time", "shear"))
    fpc = p.frames_per_cycle
    cycles_done = n_shear // fpc
    if cycles_done > p.transient_cycles:
        keep = slice(p.transient_cycles * fpc, cycles_done * fpc)
        samples = np.concatenate(col("stress_xy_hard_sphere_samples", "shear")[keep])
        st = np.concatenate(col("sample_time", "shear")[keep])
        t_first = col("time", "shear")[0][0]
        dt_int = p.period / fpc
        t0 = t_first - dt_int  # the shear stage starts one interval before its first frame
        width = p.period / (fpc * p.samples_per_frame)
        corr = math.sin(p.omega * width / 2) / (p.omega * width / 2)
        ph = p.omega * (st - t0)
        rate = p.strain_amplitude * p.omega
        if rate > 0:
            eta1 = 2.0 * np.mean(samples * np.cos(ph)) / corr / rate
            eta2 = 2.0 * np.mean(samples * np.sin(ph)) / corr / rate
        else:
            eta1 = eta2 = math.nan
        eta_f = p.drag / (6.0 * math.pi)
        # cycle-to-cycle spread of |eta*|
        per_cycle = []
        spc = fpc * p.samples_per_frame
        for c in range(samples.size // spc):
            s, q = samples[c * spc : (c + 1) * spc], ph[c * spc : (c + 1) * spc]
            a1 = 2 * np.mean(s * np.cos(q)) / corr / rate if rate > 0 else math.nan
            a2 = 2 * np.mean(s * np.sin(q)) / corr / rate if rate > 0 else math.nan
            per_cycle.append(math.hypot(a1, a2))
        sh = {
            "cycles_analysed": cycles_done - p.transient_cycles,
            "eta_prime_hard_sphere": eta1,
            "eta_double_prime_hard_sphere": eta2,
            "eta_star_hard_sphere": math.hypot(eta1, eta2),
            "eta_star_hard_sphere_cycle_spread": float(np.std(per_cycle)) if per_cycle else None,
            "eta_star_hard_sphere_over_eta_f": math.hypot(eta1, eta2) / eta_f,
            "pressure_osmotic": stats([x[0] for x in col("pressure_osmotic", "shear")[keep]]),
            "pressure_hard_sphere": stats(
                [x[0] for x in col("pressure_hard_sphere", "shear")[keep]]
            ),
        }
        if p.gap is not None:
            sh["wall_force_bottom"] = stats([x[0] for x in col("wall_force_bottom", "shear")[keep]])
            sh["wall_force_top"] = stats([x[0] for x in col("wall_force_top", "shear")[keep]])
        doc["shear"] = sh
    if p.reservoir is not None:
        doc["reservoir"] = _reservoir_summary(frames, p, stats)
    return doc


def _reservoir_summary(frames, p: BrownianProtocol, stats) -> dict:
    res = p.reservoir
    doc = {
        "parameters": res.to_dict(),
        "activities": res.activities().tolist(),
        "phi_reservoir": res.reservoir_phi(),
        "pressure_reservoir_carnahan_starling": res.pressure(p.kT),
    }
    for stage in ("compress", "equilibrate", "shear"):
        if stage == "shear" and not res.during_shear:
            continue
        rows = [f for f in frames if int(f["confsusp/stage"][0]) == io.STAGE_CODES[stage]]
        rows = rows[len(rows) // 2 :]  # the first half of the stage: a transient
        if not rows:
            continue

        def col(name, rows=rows):
            return [float(f[f"confsusp/{name}"][0]) for f in rows]

        counts = {k: int(sum(col(k))) for k in io.EXCHANGE_COUNTS}
        st = {
            "frames_averaged": len(rows),
            "n_mean": stats(col("n_mean")),
            "phi_mean": stats(col("phi_mean")),
            "insert_acceptance": counts["insert_accepted"] / counts["insert_attempts"]
            if counts["insert_attempts"] else None,
            "delete_acceptance": counts["delete_accepted"] / counts["delete_attempts"]
            if counts["delete_attempts"] else None,
            **counts,
        }  # fmt: skip
        if p.gap is not None:
            st["wall_force_bottom"] = stats(col("wall_force_bottom"))
            st["wall_force_top"] = stats(col("wall_force_top"))
        doc[stage] = st
    return doc
