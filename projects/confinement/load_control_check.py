"""Where does a load-controlled gap settle? Against the fixed-gap normal stress at constant N.

Issue 17, item 1. The medium preset's model (rough lubricating walls, overdamped,
self_drag 0.01, 4e-3 steps) in 8a x 8a cells with the number of spheres of phi = 0.45 at
H/2a = 3.5 (48 spheres), 4 cycles, the last 2 analysed:

* ``fixed``: fixed gaps H/2a = 3, 3.25, 3.5, 3.75 at that N (phi = 0.45 * 3.5 / gap):
  the suspension's mean push on the walls Q/A over the analysed cycles;
* ``loaded``: the same cell under a normal load P_N (``NormalLoad``), started from a
  given gap: where H settles.

A load-controlled gap is stable where Q/A falls with H and settles where Q/A = P_N.

    python load_control_check.py fixed --out load-check
    python load_control_check.py loaded --start 3.0 --pressure 0.6 --out load-check
    python load_control_check.py loaded --start 3.5 --pressure 0.6 --out load-check
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import pathlib

import numpy as np

from hoomd_confsusp.models import NormalLoad
from hoomd_confsusp.shear import _read_log, run_shear
from hoomd_confsusp.workflow.presets import medium_study

REFERENCE_GAP, REFERENCE_PHI = 3.5, 0.45


def medium_cell(gap: float, phi: float, L: float = 8.0, cycles: float = 4.0,
                analysed_cycles: int = 2):  # fmt: skip
    """The medium preset's phi = 0.52 replica-0 monodisperse model at another gap, phi,
    wall size L (Lx = Lz) and cycle count: same walls, lubrication, integrator, sampling."""
    spec = next(s for s in medium_study() if s.gap == REFERENCE_GAP and s.phi == 0.52
                and s.replica == 0
                and sum(1 for x in s.species if x.number_fraction > 0) == 1)  # fmt: skip
    protocol = dataclasses.replace(spec.protocol, cycles=float(cycles),
                                   analysed_cycles=int(analysed_cycles))  # fmt: skip
    return dataclasses.replace(spec, Lx=float(L), Lz=float(L), gap=float(gap),
                               protocol=protocol, phi=float(phi))  # fmt: skip


def base_spec(gap: float):
    """The medium preset's phi = 0.52 replica-0 spec at 8a and 4 cycles, at constant N."""
    return medium_cell(gap, REFERENCE_PHI * REFERENCE_GAP / gap)


def analysed(run_dir: pathlib.Path, spec, window_cycles: int = 2) -> dict:
    """Q/A and the gap over the last ``window_cycles`` cycles of a run's log.

    The error of Q/A counts 10 independent samples per cycle.
    """
    log = _read_log(run_dir / "log.gsd")
    t = log["time"]
    m = t >= t[-1] - window_cycles * spec.protocol.period - 1e-9
    q = log["normal_stress_walls"][m]
    out = {"Q_over_A": float(q.mean()),
           "Q_over_A_err": float(q.std() / np.sqrt(10 * window_cycles)),
           "H_over_2a": float(log["gap_H"][m].mean() / 2),
           "H_over_2a_std": float(log["gap_H"][m].std() / 2),
           "H_over_2a_end": float(log["gap_H"][-1] / 2)}  # fmt: skip
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("what", choices=["fixed", "loaded"])
    p.add_argument("--out", default="load-check")
    p.add_argument("--start", type=float, default=3.5, help="initial H/2a (loaded)")
    p.add_argument("--pressure", type=float, default=0.6, help="P_N (loaded)")
    p.add_argument("--drag-per-area", type=float, default=1.0)
    args = p.parse_args(argv)
    out = pathlib.Path(args.out)
    if args.what == "fixed":
        for gap in (3.0, 3.25, 3.5, 3.75):
            spec = base_spec(gap)
            d = out / f"fixed_{gap}"
            s = run_shear(spec, d, progress=False)
            print(json.dumps({"gap": gap, "N": s["n_particles"], **analysed(d, spec)}))
    else:
        spec = dataclasses.replace(base_spec(args.start), normal_load=NormalLoad(
            args.pressure, args.drag_per_area))  # fmt: skip
        d = out / f"loaded_{args.start}_{args.pressure}"
        s = run_shear(spec, d, progress=False)
        print(json.dumps({"start": args.start, "P_N": args.pressure, "N": s["n_particles"],
                          **analysed(d, spec)}))  # fmt: skip


if __name__ == "__main__":
    main()
