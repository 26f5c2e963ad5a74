"""``confsusp evaluate``: forces and stress of the model on a generated configuration."""

from __future__ import annotations

import json
import time

import numpy as np

from hoomd_confsusp.box import Box
from hoomd_confsusp.contact import ContactModel
from hoomd_confsusp.forces import compute_forces
from hoomd_confsusp.lubrication import LubricationModel
from hoomd_confsusp.packing import box_for_volume_fraction, random_packing


def add_parser(subparsers) -> None:
    """Register the ``evaluate`` subcommand."""
    p = subparsers.add_parser(
        "evaluate",
        help="evaluate lubrication + contact forces and the stress on a random packing",
        description=(
            "Build a random packing of N spheres at volume fraction PHI (in a slab of gap "
            "H = 2a * GAP, or a Lees-Edwards box without --gap), impose the affine shear "
            "flow v = gammadot y e_x, w = -gammadot/2 e_z with small random non-affine "
            "velocities, and print the lubrication and contact stresses. Units: radius a, "
            "viscosity eta_f, time 1/gammadot."
        ),
    )
    p.add_argument("--n", type=int, default=2000, help="number of spheres (default 2000)")
    p.add_argument("--phi", type=float, default=0.52, help="volume fraction (default 0.52)")
    p.add_argument(
        "--gap", type=float, default=5.0, help="normalised gap H/2a of the slab (default 5)"
    )
    p.add_argument("--bulk", action="store_true", help="Lees-Edwards box instead of a slab")
    p.add_argument("--h-min", type=float, default=0.002, help="h_min / a_ij (default 0.002)")
    p.add_argument("--h-max", type=float, default=0.1, help="h_max / a_ij (default 0.1)")
    p.add_argument("--stiffness", type=float, default=1e4, help="contact k (default 1e4)")
    p.add_argument("--law", choices=["hookean", "hertzian"], default="hookean")
    p.add_argument("--noise", type=float, default=0.05, help="non-affine velocity rms")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    """Execute ``confsusp evaluate``."""
    if args.n < 2:
        raise ValueError("--n: need at least two spheres")
    radii = np.ones(args.n)
    box = box_for_volume_fraction(radii, args.phi, None if args.bulk else 2.0 * args.gap)
    if box.kind == "lees_edwards":
        box = Box(box.Lx, box.Ly, box.Lz, "lees_edwards", shear_rate=1.0)
    t0 = time.perf_counter()
    packing = random_packing(radii, box, seed=args.seed)
    t_pack = time.perf_counter() - t0
    rng = np.random.default_rng(args.seed)
    pos = packing.positions
    vel = np.zeros_like(pos)
    vel[:, 0] = pos[:, 1]
    vel += args.noise * rng.normal(size=vel.shape)
    omg = np.zeros_like(pos)
    omg[:, 2] = -0.5
    lub = LubricationModel(h_min=args.h_min, h_max=args.h_max)
    con = ContactModel(args.law, args.stiffness)
    t0 = time.perf_counter()
    res = compute_forces(pos, radii, box, vel, omg, lub, con)
    t_force = time.perf_counter() - t0
    out = {
        "n": args.n,
        "phi": packing.phi,
        "box": [box.Lx, box.Ly, box.Lz],
        "kind": box.kind,
        "pairs_in_range": res.n_pairs,
        "lubricated_pairs": res.n_lubricated,
        "contacts": res.n_contacts,
        "overlap_max": res.overlap_max,
        "shear_stress_hydro": res.shear_stress_hydro,
        "shear_stress_contact": res.shear_stress_contact,
        "pressure_hydro": -float(np.trace(res.stress_hydro)) / 3.0,
        "pressure_contact": -float(np.trace(res.stress_contact)) / 3.0,
        "packing_seconds": t_pack,
        "force_seconds": t_force,
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"{args.n} spheres, phi = {packing.phi:.4f}, {box.kind} box "
          f"{box.Lx:.2f} x {box.Ly:.2f} x {box.Lz:.2f} a (packed in {t_pack:.2f} s)")  # fmt: skip
    print(f"pairs in range {res.n_pairs}, lubricated {res.n_lubricated}, "
          f"contacts {res.n_contacts}, max overlap {res.overlap_max:.2e} a")  # fmt: skip
    print("stress [eta_f gammadot]:    hydrodynamic      contact")
    print(f"  sigma_yx               {res.shear_stress_hydro:14.5g} "
          f"{res.shear_stress_contact:12.5g}")  # fmt: skip
    print(f"  pressure               {out['pressure_hydro']:14.5g} "
          f"{out['pressure_contact']:12.5g}")  # fmt: skip
    print(f"force evaluation {t_force * 1e3:.2f} ms")
    return 0
