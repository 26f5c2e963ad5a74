"""Bulk steady-shear viscosity of the embedded engine side by side with LF_DEM (issue 19).

Both codes shear the same initial configuration: N bidisperse frictionless spheres of radii
1 and 1.4 (LF_DEM's length unit, the small radius; the engine's is the large radius, so
its lengths are these over 1.4), equal solid volumes of the two sizes, in a cubic
Lees-Edwards box, at unit shear rate to strain ``--strain``, overdamped (forward Euler in
both), and average the stress over the strain window ``--window`` (default 1 to 2.5).

LF_DEM (https://github.com/ryseto/LF_DEM, built separately; not part of this package) is
found through the environment variable ``LF_DEM`` or as ``LF_DEM`` on the PATH; without
it the LF_DEM rows are skipped with a note (``--ours-only`` skips them on purpose). It runs
in its hydrodynamic units (``LF_DEM -8``: shear rate 1, forces in 6 pi eta a^2 gammadot),
frictionless (``friction_model = 0``), without its electrostatic repulsion (no
``repulsion`` parameter), with ``lubrication_model = tangential``.

Matched parameters (``--variants matched``; LF_DEM's defaults where it has one):

=========================  ==================================  =================================
model part                 LF_DEM                              engine
=========================  ==================================  =================================
lubrication range          ``lub_max_gap = 0.5``               ``h_max = 0.5``, mean radius
regularisation             ``1/(xi + 1e-3)``, ``log`` of it    ``h_min = 1e-3``, shifted gap
resistances                XA, YA, YB, YC leading terms        ``form="leading_singular"``
overlapping pairs          dashpot = lubrication at contact    ``overlapping="regularised"``
                           (``contact_relaxation_time = -1``)
contact                    Hookean, ``kn = 1e4`` (F = kn       Hookean, k = 6 pi kn (a_i+a_j)/2
                           (a_i+a_j)/2 delta)                  at the mean pair (1.2), over 1.4
one-body drag              ``sd_coeff = 1``                    ``self_drag = 1``
step                       ``disp_max = 1e-3``, Euler          ``max_displacement = 1e-3``,
                                                               ``max_strain_step = 1e-3``
=========================  ==================================  =================================

Other ``--variants`` switch one engine parameter at a time back to the engine's default
(the seed's model) to measure its effect; ``lfdem_variants`` do the same on the LF_DEM side.

Printed per run: eta_r = 1 + sigma_xy/(eta_f gammadot) (the solvent's 1 included) and its
parts in three bookings, each adding up to eta_r (the solvent's 1 is in the hydrodynamic
part):

* by force (the engine's default, the seed's): lubrication virial / contact virial;
* by cause (the engine's ``stress_xy_hydro_flow_driven`` / ``stress_xy_contact_total``):
  the contact stress with the lubrication stress of the velocities the contacts drive;
* LF_DEM's booking: as by cause, but the lubrication of overlapping pairs (LF_DEM's
  contact "dashpot") is contact stress at the total velocity. The engine's numbers in
  this booking are computed here from its state (the engine does not log them); LF_DEM's
  are its ``Viscosity(contact)`` and ``Viscosity(hydro) + Viscosity(dashpot)``.

Both shear stresses are the symmetric xy part (LF_DEM's stresslets are symmetric; the
engine's logged ``stress_xy`` is the (y, x) component of the pair virial, which differs by
the small antisymmetric part that the rotational drag balances); the table gives the
engine's symmetric part.

Run (one simulation at a time; LF_DEM needs a BLAS such as OpenBLAS to be fast):

    OMP_NUM_THREADS=1 LF_DEM=/path/to/LF_DEM python benchmarks/compare_lf_dem.py \\
        --n 500 --phis 0.45 0.55 --work /tmp/lfdem_runs --json results.json

Runs are cached in ``--work`` (one JSON per run), so a repeated call prints the table
without rerunning.

``--timing --sizes 500 1000 2000`` only times the two codes on the matched model (first
``--phis``) per unit strain, from strain ``--timing-warmup`` over ``--timing-strain``
(no samples on the engine's side; LF_DEM's cost of the window is the difference of two
runs from the same start), with the load average of each:

    OMP_NUM_THREADS=1 LF_DEM=/path/to/LF_DEM python benchmarks/compare_lf_dem.py \\
        --timing --phis 0.5 --sizes 500 1000 2000
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import pathlib
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from hoomd_confsusp.box import Box
from hoomd_confsusp.cell import Cell
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.forces import compute_forces
from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.models import Overdamped, ShearCellSpec, Species, SteadyShear
from hoomd_confsusp.packing import box_for_volume_fraction, random_packing
from hoomd_confsusp.shear import ShearCell, solve_spd_many

try:
    from _common import machine, print_table
except ImportError:  # imported from elsewhere (the tests)
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    from _common import machine, print_table

#: LF_DEM's length unit (the small radius) in the engine's (the large radius): x 1/1.4
SIZE_RATIO = 1.4
#: LF_DEM's normal stiffness kn in its units (force 6 pi eta a^2 gammadot per reduced gap)
KN = 1.0e4

#: The matched parameters (see the module docstring), engine side.
MATCHED = {
    "form": "leading_singular",
    "gap_scale": "mean_radius",
    "h_min": 1e-3,
    "h_max": 0.5,
    "overlapping": "regularised",
    # F = 6 pi kn (a_i + a_j)/2 delta in LF_DEM's lengths; the engine's k is per its
    # length unit (1.4 of LF_DEM's); the mean pair (a_i + a_j)/2 = 1.2 (LF_DEM lengths)
    "stiffness": 6 * math.pi * KN * 1.2 / SIZE_RATIO,
    "self_drag": 1.0,
    "max_displacement": 1e-3 / SIZE_RATIO,
    "max_strain_step": 1e-3,
}

#: One engine parameter at a time back to the engine's default (the seed's model).
VARIANTS = {
    "matched": {},
    # the seed's lubrication range 0.1 a_ij (0.05 (a_i + a_j)/2 for equal spheres),
    # h_min 0.002 a_ij (= 0.001 (a_i + a_j)/2 for equal spheres)
    "range_seed": {"gap_scale": "reduced_radius", "h_max": 0.1, "h_min": 0.002},
    # squeeze and shear only (no coupling and pump): the engine's "leading_order"
    "form_leading_order": {"form": "leading_order"},
    # the seed's resistances (with the O(ln) and O(xi ln) terms), h_eff = max(h, h_min)
    "form_jeffrey_onishi": {"form": "jeffrey_onishi"},
    "hmin_1e-2": {"h_min": 1e-2},
    "stiffness_seed": {"stiffness": 1.0e4},
    "stiffness_small_pair": {"stiffness": 6 * math.pi * KN * 1.0 / SIZE_RATIO},
    "stiffness_large_pair": {"stiffness": 6 * math.pi * KN * 1.4 / SIZE_RATIO},
    "drag_seed": {"self_drag": 0.01},
    "overlap_off": {"overlapping": "off"},
    # a reconstruction of the issue's comparison (CLI flags "as far as they allow"): the
    # seed's resistances and the stiffness given as the number of LF_DEM's kn (1e4, which
    # is 6 pi (a_i + a_j)/2 / 1.4 times softer in the engine's units), the rest matched;
    # compare it with LF_DEM's default dashpot (LF_DEM variant "dashpot_default")
    "issue_reconstruction": {"form": "jeffrey_onishi", "stiffness": 1.0e4},
    # every model parameter at the engine's default (the seed's model), steps matched
    "seed": {
        "form": "jeffrey_onishi",
        "gap_scale": "reduced_radius",
        "h_max": 0.1,
        "h_min": 0.002,
        "stiffness": 1.0e4,
        "self_drag": 0.01,
    },  # fmt: skip
}

#: LF_DEM parameters of the matched run, and the variants on its side.
LF_DEM_MATCHED = {
    "lubrication_model": "tangential",
    "friction_model": "0",
    "kn": f"{KN:g}h",
    "lub_max_gap": "0.5",
    "lub_reduce_parameter": "1e-3",
    "contact_relaxation_time": "-1h",
    "contact_relaxation_time_tan": "-1h",
    "sd_coeff": "1",
    "integration_method": "0",
    "disp_max": "1e-3",
}
LF_DEM_VARIANTS = {
    "matched": {},
    # LF_DEM's default normal dashpot, 4 kn 1e-3 = 40 (6 pi eta a) instead of 1/1e-3
    "dashpot_default": {"contact_relaxation_time": "1e-3h"},
    # kn 20 % higher: the stiffness sensitivity on LF_DEM's side
    "kn_1.2e4": {"kn": f"{1.2 * KN:g}h"},
}


@dataclasses.dataclass
class Configuration:
    """An initial configuration in the engine's units (large radius 1)."""

    positions: np.ndarray
    radii: np.ndarray
    box: Box
    phi: float


def make_configuration(n: int, phi: float, seed: int) -> Configuration:
    """N spheres, radii 1/1.4 and 1, equal solid volumes, random and overlap-free."""
    n_large = int(round(n / (1 + SIZE_RATIO**3)))
    radii = np.concatenate([np.full(n - n_large, 1 / SIZE_RATIO), np.full(n_large, 1.0)])
    box = box_for_volume_fraction(radii, phi)
    pack = random_packing(radii, box, seed=seed)
    return Configuration(pack.positions, radii, box, float(pack.phi))


def write_lf_dem_configuration(conf: Configuration, path: pathlib.Path) -> None:
    """The configuration in LF_DEM's text format and frame.

    LF_DEM shears along x with the gradient along z (the engine: gradient y, vorticity z),
    centres in [0, L); lengths in the small radius.
    """
    s = SIZE_RATIO
    small = conf.radii < 0.5 * (1 + 1 / s)
    vol = conf.box.volume * s**3
    v1 = float(np.sum(4 / 3 * np.pi * (s * conf.radii[small]) ** 3) / vol)
    v2 = float(np.sum(4 / 3 * np.pi * (s * conf.radii[~small]) ** 3) / vol)
    b = conf.box
    lines = ["# np1 np2 vf lx ly lz vf1 vf2 disp",
             f"# {int(small.sum())} {int((~small).sum())} {conf.phi!r} {b.Lx * s!r} "
             f"{b.Lz * s!r} {b.Ly * s!r} {v1!r} {v2!r} 0"]  # fmt: skip
    # small spheres first (LF_DEM's np1), then the large ones
    order = np.concatenate([np.nonzero(small)[0], np.nonzero(~small)[0]])
    for k in order:
        x, y, z = conf.positions[k]
        lines.append(f"{float((x + b.Lx / 2) * s)!r} {float((z + b.Lz / 2) * s)!r} "
                     f"{float((y + b.Ly / 2) * s)!r} {float(conf.radii[k] * s)!r}")  # fmt: skip
    path.write_text("\n".join(lines) + "\n")


def find_lf_dem() -> str | None:
    """The LF_DEM binary: $LF_DEM, else LF_DEM on the PATH."""
    env = os.environ.get("LF_DEM")
    if env:
        return env if os.access(env, os.X_OK) else None
    return shutil.which("LF_DEM")


def window_stats(strain, values, window) -> tuple[float, float]:
    """Mean over the strain window and the standard error of 5 block means."""
    m = (strain >= window[0] - 1e-9) & (strain <= window[1] + 1e-9)
    blocks = [b.mean() for b in np.array_split(np.asarray(values)[m], 5) if len(b)]
    return float(np.mean(np.asarray(values)[m])), float(np.std(blocks) / 2.0)


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def run_lf_dem(
    binary: str, conf: Configuration, params: dict, strain: float, workdir, dt_output: float = 0.01
) -> dict:
    """Run LF_DEM on the configuration; its time series (viscosities include the solvent)."""
    work = pathlib.Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    write_lf_dem_configuration(conf, work / "conf.dat")
    p = dict(params) | {"time_end": f"{strain:g}h", "time_interval_output_data": f"{dt_output:g}h",
                        "time_interval_output_config": f"{10 * strain:g}h",
                        "out_data_particle": "false", "out_data_interaction": "false"}  # fmt: skip
    (work / "params.txt").write_text("".join(f"{k} = {v};\n" for k, v in p.items()))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run([binary, "-8", "-f", "conf.dat", "params.txt"], cwd=work,
                         capture_output=True, text=True)  # fmt: skip
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    (work / "lf_dem.log").write_text(res.stdout + res.stderr)
    if res.returncode != 0:
        raise RuntimeError(f"LF_DEM failed ({res.returncode}); see {work / 'lf_dem.log'}")
    data = next(work.glob("data_*.dat"))
    names, rows = {}, []
    for line in data.read_text().splitlines():
        m = re.match(r"#(\d+)(?:-\d+)?: (.*)", line)
        if m:
            names[m.group(2).strip()] = int(m.group(1)) - 1
        elif line.strip() and not line.startswith("#"):
            rows.append([float(x) for x in line.split()])
    d = np.array(rows)
    col = lambda name: d[:, names[name]]  # noqa: E731
    return {
        "strain": col("cumulated shear strain"),
        "eta_r": col("viscosity"),
        "contact": col("Viscosity(contact)"),
        "dashpot": col("Viscosity(dashpot)"),
        "hydro": col("Viscosity(hydro)"),
        "overlap_max": -col("min gap"),
        "dt": col("dt"),
        "cpu_s": (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime),
        "wall_s": wall,
        "load": _load(),
    }


def engine_spec(conf: Configuration, strain: float, **kw) -> ShearCellSpec:
    """The engine's state point of a run with the matched parameters overridden by kw."""
    p = MATCHED | kw
    lub = LubricationModel(h_min=p["h_min"], h_max=p["h_max"], gap_scale=p["gap_scale"],
                           form=p["form"], overlapping=p["overlapping"])  # fmt: skip
    n_small = int(np.sum(conf.radii < 0.99))
    species = (Species("S", 1 / SIZE_RATIO, float(n_small)),
               Species("L", 1.0, float(len(conf.radii) - n_small)))  # fmt: skip
    return ShearCellSpec(
        gap=None, phi=conf.phi, Lx=conf.box.Lx, Lz=conf.box.Lz, species=species,
        lubrication=lub, contact=ContactModel("hookean", p["stiffness"]),
        protocol=SteadyShear(strain, strain / 2),
        integrator=Overdamped(max_displacement=p["max_displacement"],
                              max_strain_step=p["max_strain_step"], self_drag=p["self_drag"]),
    )  # fmt: skip


def lf_dem_booking(sim: ShearCell) -> dict[str, float]:
    """Symmetric shear stresses of the current state in the three bookings.

    Uses the engine's internals (its overdamped system and solver) to split the velocity
    into the part the contact forces drive and the rest, as ``ShearCell.sample`` does, and
    to evaluate the lubrication of the overlapping pairs alone.
    """
    t = sim.time
    A, ev0, u_inf, w_inf = sim._system(t)
    n = sim.n
    rhs = np.column_stack([ev0.force_hydro + ev0.force_contact, ev0.torque]).ravel()
    rhs_c = np.column_stack([ev0.force_contact, np.zeros((n, 3))]).ravel()
    x, xc = solve_spd_many(A, (rhs, rhs_c), sim.spec.integrator, n=n)
    U, Uc = x.reshape(n, 6), xc.reshape(n, 6)
    vel, omg = u_inf + U[:, :3], w_inf + U[:, 3:]
    V = sim.cell.stress_volume
    box = sim.box_at(t)
    sym = lambda W: -0.5 * (W[1, 0] + W[0, 1]) / V  # noqa: E731
    total = sim.evaluate(vel, omg, t)
    driven = sim.evaluate(u_inf + Uc[:, :3], w_inf + Uc[:, 3:], t)
    # the contact-driven part of the lubrication virial (the affine motion subtracted)
    s_driven = sym(driven.virial_hydro) - sym(ev0.virial_hydro)
    out = {"hydro": sym(total.virial_hydro), "contact": sym(total.virial_contact)}
    out["contact_total"] = out["contact"] + s_driven
    out["hydro_flow"] = out["hydro"] - s_driven
    # overlapping pairs: their lubrication at the flow-driven velocity (total minus the
    # contact-driven non-affine part) is contact stress in LF_DEM's booking
    pi, pj = sim._suspension_pairs(box)
    dist = np.linalg.norm(box.minimum_image(sim.positions[pi] - sim.positions[pj]), axis=1)
    a_sum = sim.radii[pi] + sim.radii[pj]
    over = dist < a_sum
    # the largest overlap over the mean radius of its pair (LF_DEM's "min gap", negated)
    out["overlap_reduced"] = float(np.max((a_sum - dist) / (0.5 * a_sum), initial=0.0))
    s_over = 0.0
    if np.any(over):
        res = compute_forces(sim.positions, sim.radii, box, vel - Uc[:, :3], omg - Uc[:, 3:],
                             sim.lub, sim.con, pairs=(pi[over], pj[over]), volume=V)  # fmt: skip
        s_over = sym(res.virial_hydro)
    out["contact_lf"] = out["contact_total"] + s_over
    out["hydro_lf"] = out["hydro_flow"] - s_over
    return out


def run_engine(conf: Configuration, spec: ShearCellSpec, dt_output: float = 0.01) -> dict:
    """Shear the configuration with the engine; time series of the three bookings."""
    small = conf.radii < 0.99
    cell = Cell(spec, conf.positions.copy(), conf.radii.copy(), (~small).astype(np.int32),
                [s.name for s in spec.species], conf.box, conf.box.Ly, [], conf.phi,
                conf.box.volume)  # fmt: skip
    sim = ShearCell(spec, cell)
    t_cpu, t_wall = time.process_time(), time.perf_counter()
    keys = ("hydro", "contact", "contact_total", "hydro_flow", "contact_lf", "hydro_lf")
    series = {k: [] for k in ("strain", "eta_r", "logged_eta_r", "logged_contact_total",
                              "overlap_max") + keys}  # fmt: skip
    # (overlap_max: the largest overlap over (a_i + a_j)/2, LF_DEM's measure)
    n_out = int(round(spec.protocol.strain_total / dt_output))
    for k in range(n_out + 1):
        sim.advance(k * dt_output)
        logged = sim.sample()
        split = lf_dem_booking(sim)
        series["strain"].append(sim.strain(sim.time))
        series["eta_r"].append(1.0 + split["hydro"] + split["contact"])
        series["logged_eta_r"].append(1.0 + logged["stress_xy"])
        series["logged_contact_total"].append(logged["stress_xy_contact_total"])
        series["overlap_max"].append(split["overlap_reduced"])
        for key in keys:
            series[key].append(split[key])
    out = {k: np.array(v) for k, v in series.items()}
    out |= {"cpu_s": time.process_time() - t_cpu, "wall_s": time.perf_counter() - t_wall,
            "load": _load(), "steps": sim.step}  # fmt: skip
    return out


def summarise(code: str, variant: str, phi: float, n: int, ts: dict, window) -> dict:
    """Window means of one run in the three bookings (parts include the solvent's 1)."""
    s = ts["strain"]
    row = {"code": code, "variant": variant, "phi": phi, "n": n}
    if code == "LF_DEM":
        parts = {"eta_r": ts["eta_r"],
                 "force_hydro": None, "force_contact": None,
                 "cause_hydro": None, "cause_contact": None,
                 "lf_hydro": ts["hydro"] + ts["dashpot"], "lf_contact": ts["contact"]}  # fmt: skip
    else:
        parts = {"eta_r": ts["eta_r"],
                 "force_hydro": 1.0 + ts["hydro"], "force_contact": ts["contact"],
                 "cause_hydro": 1.0 + ts["hydro_flow"], "cause_contact": ts["contact_total"],
                 "lf_hydro": 1.0 + ts["hydro_lf"], "lf_contact": ts["contact_lf"]}  # fmt: skip
        row["eta_r_logged"] = window_stats(s, ts["logged_eta_r"], window)[0]
        row["steps"] = int(ts["steps"])
    for key, v in parts.items():
        if v is None:
            row[key] = None
            continue
        mean, err = window_stats(s, v, window)
        row[key] = mean
        if key == "eta_r":
            row["eta_r_err"] = err
    row["overlap_max"] = float(np.max(ts["overlap_max"]))
    row |= {"cpu_s": float(ts["cpu_s"]), "wall_s": float(ts["wall_s"]), "load": ts["load"]}
    return row


def time_engine(conf: Configuration, strain: float, warmup: float) -> dict:
    """CPU time of the engine's matched model over ``strain`` after ``warmup`` (no samples)."""
    small = conf.radii < 0.99
    spec = engine_spec(conf, warmup + strain)
    cell = Cell(spec, conf.positions.copy(), conf.radii.copy(), (~small).astype(np.int32),
                [s.name for s in spec.species], conf.box, conf.box.Ly, [], conf.phi,
                conf.box.volume)  # fmt: skip
    sim = ShearCell(spec, cell)
    sim.advance(warmup)
    step0, t_cpu = sim.step, time.process_time()
    sim.advance(warmup + strain)
    cpu = time.process_time() - t_cpu
    return {"cpu_s": cpu, "steps": sim.step - step0, "load": _load()}


def time_lf_dem(binary: str, conf: Configuration, strain: float, warmup: float, workdir) -> dict:
    """CPU time of LF_DEM over ``strain`` after ``warmup``: two runs, to warmup and beyond.

    LF_DEM cannot stop and go on within one process as the engine does, so the cost of
    the window is the difference of a run to ``warmup + strain`` and a run to ``warmup``
    (the same start, output once per run).
    """
    cpu = []
    for end in (warmup, warmup + strain):
        ts = run_lf_dem(binary, conf, LF_DEM_MATCHED, end, pathlib.Path(workdir) / f"to{end:g}",
                        dt_output=end)  # fmt: skip
        cpu.append(ts["cpu_s"])
    # LF_DEM's step at the end of the window (adaptive, disp_max): its steps per strain
    return {"cpu_s": cpu[1] - cpu[0], "load": ts["load"], "dt": float(ts["dt"][-1])}


def timing_table(args, binary) -> None:
    """Per-unit-strain CPU time of both codes, N by N (``--timing``)."""
    rows = []
    work = pathlib.Path(args.work or tempfile.mkdtemp(prefix="compare_lf_dem_timing_"))
    for n in args.sizes:
        conf = make_configuration(n, args.phis[0], args.seed)
        ours = time_engine(conf, args.timing_strain, args.timing_warmup)
        row = [n, f"{ours['cpu_s'] / args.timing_strain:.3g}",
               f"{ours['steps'] / args.timing_strain:.0f}",
               f"{1e3 * ours['cpu_s'] / max(ours['steps'], 1):.3g}", ours["load"]]  # fmt: skip
        if binary:
            theirs = time_lf_dem(binary, conf, args.timing_strain, args.timing_warmup,
                                 work / f"timing_n{n}")  # fmt: skip
            row += [f"{theirs['cpu_s'] / args.timing_strain:.3g}", f"{1 / theirs['dt']:.0f}",
                    f"{1e3 * theirs['cpu_s'] * theirs['dt'] / args.timing_strain:.3g}",
                    f"{ours['cpu_s'] / theirs['cpu_s']:.2f}", theirs["load"]]  # fmt: skip
        else:
            row += ["-", "-", "-", "-", "-"]
        rows.append(row)
        print(row, flush=True)
    print_table(["N", "engine CPU s/strain", "steps/strain", "ms/step", "load (engine)",
                 "LF_DEM CPU s/strain", "LF_DEM steps/strain (last dt)", "LF_DEM ms/step",
                 "engine / LF_DEM", "load (LF_DEM)"], rows,
                f"phi = {args.phis[0]:g}, bidisperse 1 : 1.4, matched model, strain "
                f"{args.timing_warmup:g} to {args.timing_warmup + args.timing_strain:g}, one "
                f"thread each; {machine()}")  # fmt: skip


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=500)
    parser.add_argument("--phis", type=float, nargs="+", default=[0.45, 0.55])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--strain", type=float, default=2.5)
    parser.add_argument("--window", type=float, nargs=2, default=[1.0, 2.5])
    parser.add_argument("--variants", nargs="+", default=["matched"], choices=sorted(VARIANTS))
    parser.add_argument("--lfdem-variants", nargs="+", default=["matched"],
                        choices=sorted(LF_DEM_VARIANTS))  # fmt: skip
    parser.add_argument("--ours-only", action="store_true", help="do not run LF_DEM")
    parser.add_argument("--lfdem-only", action="store_true", help="do not run the engine")
    parser.add_argument("--work", help="folder for the runs and their cached results")
    parser.add_argument("--json", help="write the table's rows to this file")
    parser.add_argument(
        "--timing",
        action="store_true",
        help="only time both codes per unit strain at --sizes (first --phis)",
    )
    parser.add_argument("--sizes", type=int, nargs="+", default=[500, 1000, 2000])
    parser.add_argument("--timing-strain", type=float, default=0.2)
    parser.add_argument("--timing-warmup", type=float, default=0.05)
    args = parser.parse_args(argv)
    if args.timing:
        binary = None if args.ours_only else find_lf_dem()
        if binary is None and not args.ours_only:
            print("note: LF_DEM not found ($LF_DEM or LF_DEM on the PATH): its columns are "
                  "skipped", file=sys.stderr)  # fmt: skip
        timing_table(args, binary)
        return
    work = pathlib.Path(args.work or tempfile.mkdtemp(prefix="compare_lf_dem_"))
    work.mkdir(parents=True, exist_ok=True)
    binary = None if args.ours_only else find_lf_dem()
    if binary is None and not args.ours_only:
        print("note: LF_DEM not found ($LF_DEM or LF_DEM on the PATH): its rows are skipped",
              file=sys.stderr)  # fmt: skip
    rows = []
    for phi in args.phis:
        conf = None
        jobs = []
        if binary and not args.ours_only:
            jobs += [("LF_DEM", v) for v in args.lfdem_variants]
        if not args.lfdem_only:
            jobs += [("engine", v) for v in args.variants]
        for code, variant in jobs:
            tag = f"{code}_{variant}_n{args.n}_phi{phi:g}_seed{args.seed}_strain{args.strain:g}"
            cache = work / f"{tag}.json"
            if cache.exists():
                rows.append(json.loads(cache.read_text()))
                continue
            if conf is None:
                conf = make_configuration(args.n, phi, args.seed)
            if code == "LF_DEM":
                params = LF_DEM_MATCHED | LF_DEM_VARIANTS[variant]
                ts = run_lf_dem(binary, conf, params, args.strain, work / tag)
            else:
                ts = run_engine(conf, engine_spec(conf, args.strain, **VARIANTS[variant]))
            np.savez(work / f"{tag}_series.npz", **{k: v for k, v in ts.items()
                                                     if isinstance(v, np.ndarray)})  # fmt: skip
            row = summarise(code, variant, phi, args.n, ts, args.window)
            cache.write_text(json.dumps(row, indent=1))
            rows.append(row)
            print(json.dumps(row), flush=True)
    fmt = lambda x: "-" if x is None else f"{x:.2f}"  # noqa: E731
    table = [[r["phi"], r["code"], r["variant"], f"{r['eta_r']:.2f} +- {r['eta_r_err']:.2f}",
              fmt(r["force_hydro"]), fmt(r["force_contact"]), fmt(r["cause_hydro"]),
              fmt(r["cause_contact"]), fmt(r["lf_hydro"]), fmt(r["lf_contact"]),
              f"{r['overlap_max']:.4f}", f"{r['cpu_s']:.0f}", r["load"]] for r in rows]  # fmt: skip
    print_table(["phi", "code", "variant", "eta_r", "hyd(force)", "con(force)", "hyd(cause)",
                 "con(cause)", "hyd(LF)", "con(LF)", "max ovl", "CPU s", "load avg"], table,
                f"N = {args.n}, seed {args.seed}, strain {args.strain:g}, window "
                f"{args.window[0]:g}-{args.window[1]:g}; {machine()}")  # fmt: skip
    if args.json:
        pathlib.Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
