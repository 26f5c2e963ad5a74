"""``confsusp analyze``: structure analysis of a GSD trajectory.

Writes ``structure.json`` (per-frame measurements, time series, averages over
the chosen frames, the options used) and PNG figures into ``--out``:
``profile.png`` (height histogram), ``layers.png`` (layer maps coloured by
out-of-plane displacement), ``bridges.png`` (x-y projection of the spanning
contact clusters), ``rdf.png`` and, for several frames, ``series.png``. The
figures show the last selected frame; with several frames ``profile.png`` shows the
histogram pooled over them.

xi: with several frames, the peaks are found in the height histogram pooled over them
(single frames of a small cell hold too few spheres for significant peaks, so their own
xi is 0); every frame's layers, psi_4/psi_6, stripes and regime label come from those
peaks. The printed line and ``structure.json["layering"]`` give that xi, its source, and
the per-frame mean beside it.

Effective strain: where the frames log their times and the drive's frequency is known
(the shear engine's runs, ``confsusp import-tracks`` output), ``structure.json`` also
holds ``effective_strain`` (:func:`hoomd_confsusp.analysis.strain.effective_strain` over
the same frames: the strain amplitude and phase the suspension feels, the slip at each
wall, the effective strain rate) and a line is printed; otherwise the record says why
not. ``--no-strain`` skips it.
"""

from __future__ import annotations

import json
import math
import os
import sys

from hoomd_confsusp.io import json_safe


def add_parser(subparsers) -> None:
    """Register the ``analyze`` subcommand."""
    p = subparsers.add_parser(
        "analyze",
        help="structure analysis of a GSD trajectory (layers, xi, psi_6/psi_4, stripes, bridges)",
        description="Structure analysis of a confined-suspension GSD trajectory with freud.",
    )
    p.add_argument("trajectory", help="GSD file (HOOMD schema)")
    p.add_argument("--out", required=True, help="output directory (created if missing)")
    p.add_argument(
        "--frames",
        default=None,
        help="frames to analyse: 'start:stop:step', 'last:N' or an index (default: all)",
    )
    p.add_argument(
        "--bin-width",
        type=float,
        default=None,
        help="profile bin width in the frame's length unit (default 0.0675 d_max)",
    )
    p.add_argument(
        "--contact-tolerance",
        type=float,
        default=None,
        help="contact gap tolerance in the frame's length unit (default 0.01 d_max)",
    )
    p.add_argument(
        "--n-sigma",
        type=float,
        default=5.0,
        help="significance of a profile peak in Poisson sigmas (default 5)",
    )
    p.add_argument(
        "--xi-layered", type=float, default=0.5, help="smallest xi labelled 'layered' (default 0.5)"
    )
    p.add_argument("--shear-direction", type=float, default=None, metavar="DEG",
                   help="direction of the wall motion (degrees from x towards z) that the "
                   "stripe angles refer to (default: the run's spec.json beside the "
                   "trajectory, else 0)")  # fmt: skip
    p.add_argument("--no-rdf", action="store_true", help="skip the g(r) curves")
    p.add_argument(
        "--no-strain", action="store_true", help="skip the effective strain and wall slip"
    )
    p.add_argument("--no-figures", action="store_true", help="write structure.json only")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    p.set_defaults(func=run)


def _shear_direction(args) -> float:
    """--shear-direction, else the protocol's direction in the run's spec.json, else 0."""
    if args.shear_direction is not None:
        if not math.isfinite(args.shear_direction):
            raise ValueError(f"--shear-direction must be a finite angle, got "
                             f"{args.shear_direction}")  # fmt: skip
        return float(args.shear_direction)
    spec = os.path.join(os.path.dirname(os.path.abspath(args.trajectory)), "spec.json")
    try:
        with open(spec, encoding="utf-8") as fh:
            return float(json.load(fh).get("protocol", {}).get("direction", 0.0))
    except (OSError, ValueError, TypeError, AttributeError):
        return 0.0


def run(args) -> int:
    """Run the analysis described by the parsed arguments."""
    import freud

    from hoomd_confsusp.analysis import figures
    from hoomd_confsusp.analysis.regime import RegimeThresholds
    from hoomd_confsusp.analysis.trajectory import AnalysisOptions, analyze_trajectory

    for name in ("bin_width", "contact_tolerance"):
        v = getattr(args, name)
        if v is not None and not (math.isfinite(v) and v > 0):
            raise ValueError(f"--{name.replace('_', '-')} must be a positive number, got {v}")
    opts = AnalysisOptions(
        shear_direction=_shear_direction(args),
        bin_width=args.bin_width,
        contact_tolerance=args.contact_tolerance,
        n_sigma=args.n_sigma,
        compute_rdf=not args.no_rdf,
        thresholds=RegimeThresholds(xi_layered=args.xi_layered),
    )
    result = analyze_trajectory(
        args.trajectory, frames=args.frames, options=opts, progress=not args.no_progress
    )
    strain_rec = None
    if not args.no_strain:
        strain_rec = _strain_record(args.trajectory, args.frames, args.shear_direction)
    os.makedirs(args.out, exist_ok=True)
    doc = {
        "schema": "hoomd_confsusp.structure/1",
        "trajectory": os.path.abspath(args.trajectory),
        "freud_version": freud.__version__,
        "options": opts.to_dict(),
        **result.to_dict(),
    }
    if strain_rec is not None:
        doc["effective_strain"] = strain_rec
    path = os.path.join(args.out, "structure.json")
    with open(path, "w") as fh:
        json.dump(json_safe(doc), fh, indent=1, allow_nan=False)
    written = [path]
    if not args.no_figures:
        from hoomd_confsusp.analysis.frames import read_frame

        last = result.last
        conf = read_frame(args.trajectory, result.frames[-1])
        pooled = result.pooled
        note = f"pooled over {len(result.frames)} frames" if len(result.frames) > 1 else None
        written.append(
            figures.plot_profile(
                pooled.profile, pooled, os.path.join(args.out, "profile.png"), note=note
            )
        )
        written.append(
            figures.plot_layer_maps(
                conf, last.labels, last.stripes, os.path.join(args.out, "layers.png")
            )
        )
        written.append(
            figures.plot_bridges(conf, last.bridges, os.path.join(args.out, "bridges.png"))
        )
        if last.rdf is not None:
            written.append(
                figures.plot_rdf(
                    last.rdf, last.reference_diameter, os.path.join(args.out, "rdf.png")
                )
            )
        if len(result.frames) > 1:
            written.append(
                figures.plot_series(
                    result.series,
                    result.frames,
                    os.path.join(args.out, "series.png"),
                    xi_pooled=pooled.xi,
                )
            )
    av = result.averages()
    lay = result.layering_summary()
    if lay["n_frames"] > 1:
        xi_text = (
            f"xi = {lay['xi']:.3f} ({lay['n_layers']} layers; {lay['source']}; per-frame "
            f"mean {lay['xi_frame_mean']:.3f})"
        )
    else:
        xi_text = f"xi = {lay['xi']:.3f} ({lay['n_layers']} layers; single frame)"
    print(
        f"analysed {len(result.frames)} frames: {xi_text}, "
        f"bridges = {av['n_bridges']['mean']:.2f}, regime = {av['regime']}",
        file=sys.stdout,
    )
    if lay["n_layers"] == 0 and lay["n_frames"] < 10:
        print(
            "note: no significant layer peaks; a small cell needs the histogram of several "
            "frames (e.g. --frames last:10) for the 5-sigma peak test",
            file=sys.stdout,
        )
    if strain_rec is not None:
        if strain_rec["available"]:
            imp = strain_rec["gamma_imposed"]
            slip = [strain_rec[f"slip_{k}_fraction"] for k in ("bottom", "top")]
            print(
                f"effective strain = {strain_rec['gamma_eff']:.4g} (phase "
                f"{strain_rec['gamma_eff_phase']:+.3f} rad"
                + ("" if imp is None else f", imposed {imp:.4g}")
                + ")"
                + ("" if None in slip else f", slip {100 * slip[0]:.1f} % (bottom), "
                   f"{100 * slip[1]:.1f} % (top) of the wall displacement"),
                file=sys.stdout,
            )  # fmt: skip
        else:
            print(f"effective strain: not computed ({strain_rec['reason']})", file=sys.stdout)
    for w in written:
        print(f"wrote {w}")
    return 0


def _strain_record(path, frames, direction=None) -> dict:
    """Effective strain over the analysed frames, or why it cannot be computed.

    ``direction`` (degrees) overrides the flow direction of the run's spec.json.
    """
    import warnings

    from hoomd_confsusp.analysis.strain import effective_strain

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            r = effective_strain(path, frames=frames, direction=direction)
    except ValueError as err:
        return {"available": False, "reason": str(err)}
    return {"available": True, **r.to_dict()}
