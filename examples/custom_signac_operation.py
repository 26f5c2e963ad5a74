"""An operation of one's own in the confinement project: the order of the middle layer.

The confinement project (``projects/confinement/project.py``) measures layering, psi_6
averaged over all layers, bridges and the regime in its ``structure`` operation. This
example adds a measure of its own, ``middle_layer``: for the layer nearest the mid-plane
between the walls, the mean in-layer coordination number and the mean local
bond-orientational order ``<|psi_6|>``, over the last ten frames of the job's
``trajectory.gsd``. It shows the pattern every new operation follows:

1. a plain function of a job that reads the job's trajectory through the analysis API
   (:mod:`hoomd_confsusp.analysis`; freud is called directly where the API has no
   function for the measure) and writes a result file, here ``middle_layer.json``, plus
   a key of the job document;
2. a post-condition that is that file (so ``run`` is idempotent and ``status`` shows
   what is left), and a pre-condition on the operation whose product it reads
   (``shear``);
3. the operation registered on a subclass of the project's ``Confinement`` class, so that
   this file is a complete entry point with every operation of the project plus the new
   one (``submit`` writes job scripts that call this file). To make the operation part of
   the project itself, paste the function and the decorated operation into
   ``project.py`` and decorate with ``@Confinement`` instead.

Definitions (lengths in units of the reference radius a; d_max is the diameter of the
largest species):

* layers: the significant peaks of the height histogram pooled over the chosen frames
  (:func:`~hoomd_confsusp.analysis.layering.layering_order` of
  :func:`~hoomd_confsusp.analysis.profiles.pool_profiles`), each frame's particles
  assigned to them with :func:`~hoomd_confsusp.analysis.layering.assign_layers`, as the
  ``structure`` operation does;
* the middle layer: the layer whose peak height lies nearest ``H / 2`` (for an even
  number of layers, one of the two central layers);
* coordination number of a sphere: the number of other spheres of the same layer whose
  centre lies within ``r_c = 1.4 d_max`` in the x-z plane (minimum image, periodic in x
  and z); 1.4 d_max lies between the first (d_max) and second (sqrt(3) d_max) neighbour
  distances of a triangular layer. Reported: its mean over the layer, per frame, and the
  mean of that over the frames;
* ``<|psi_6|>``: the mean modulus of ``psi_6(j) = (1/6) sum_l exp(6 i theta_jl)`` over the
  six nearest in-layer neighbours l
  (:func:`~hoomd_confsusp.analysis.bond_order.psi_k`), per frame, and its mean over the
  frames (NaN for a layer of fewer than 7 spheres).

Usage, once the project has sheared jobs (``python init.py && python project.py run`` in
``projects/confinement``, or ``confsusp demo``)::

    python examples/custom_signac_operation.py status -d       # middle_layer eligible?
    python examples/custom_signac_operation.py run -o middle_layer
    CONFSUSP_PROJECT=confsusp-demo python examples/custom_signac_operation.py run -o middle_layer

Like ``project.py``, it works on ``projects/confinement`` unless ``CONFSUSP_PROJECT``
names another project folder. Bulk jobs get a record marked ``applicable: false``.
"""

import importlib.util
import os
import pathlib
import sys

import numpy as np

from hoomd_confsusp.analysis import (
    assign_layers,
    density_profile,
    from_frame,
    layering_order,
    open_trajectory,
    psi_k,
    select_frames,
)
from hoomd_confsusp.analysis.frames import layer_freud_box
from hoomd_confsusp.analysis.profiles import pool_profiles
from hoomd_confsusp.workflow import jobs as J
from hoomd_confsusp.workflow import operations as ops

PROJECT_DIR = pathlib.Path(__file__).resolve().parents[1] / "projects" / "confinement"
OPERATION = "middle_layer"
RESULT_FILE = "middle_layer.json"
#: The frames analysed, as in the ``structure`` operation (the last ten).
FRAMES = ops.STRUCTURE_FRAMES
#: Neighbour cutoff of the coordination number, in units of d_max.
CUTOFF = 1.4


def _load_project_module():
    """Import ``projects/confinement/project.py`` (a script, not a package module)."""
    spec = importlib.util.spec_from_file_location("confinement_project", PROJECT_DIR / "project.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def coordination_numbers(points, box, r_cut: float) -> np.ndarray:
    """In-plane coordination number of every point of one layer.

    Args:
        points: ``(n, 3)`` positions of the layer's spheres (x and z are used).
        box: ``(Lx, Ly, Lz)`` of the frame.
        r_cut: neighbour cutoff in the x-z plane (length), below ``min(Lx, Lz) / 2``.

    Returns:
        ``(n,)`` number of other points of the layer closer than ``r_cut``.
    """
    import freud

    fbox, pts = layer_freud_box(np.asarray(points, float), box)  # 2D periodic x-z box
    nlist = (
        freud.locality.AABBQuery(fbox, pts)
        .query(pts, {"r_max": r_cut, "exclude_ii": True})
        .toNeighborList()
    )
    return np.bincount(nlist.query_point_indices, minlength=len(pts))


def middle_layer_order(path, frames=FRAMES, cutoff: float = CUTOFF) -> dict:
    """Coordination number and ``<|psi_6|>`` of the middle layer over chosen frames.

    Args:
        path: a confined trajectory (GSD, HOOMD schema, wall planes logged or wall
            particles present).
        frames: frame selection (see
            :func:`~hoomd_confsusp.analysis.trajectory.select_frames`).
        cutoff: coordination cutoff in units of d_max.

    Returns:
        A JSON-ready record: ``coordination`` and ``psi6`` (means over the frames),
        their per-frame values, the layer's size per frame, its index and peak height,
        the number of layers, the frames and the cutoff. Without significant layers,
        ``coordination`` and ``psi6`` are None.

    Raises:
        ValueError: if the file is missing, unreadable, or not a confined cell.
    """
    traj = open_trajectory(path)
    try:
        index = select_frames(frames, len(traj))
        confs = [from_frame(traj[i]) for i in index]
    finally:
        traj.close()
    # the layers from the height histogram pooled over the frames (small cells hold too
    # few spheres per frame for significant peaks)
    pooled = layering_order(pool_profiles([density_profile(c) for c in confs]))
    rec = {
        "applicable": True,
        "frames": index,
        "n_layers": pooled.n_layers,
        "cutoff_over_d": cutoff,
        "coordination": None,
        "psi6": None,
    }
    if pooled.n_layers == 0:
        rec["reason"] = "no significant layers in the pooled height histogram"
        return rec
    middle = int(np.argmin(np.abs(pooled.peak_heights - 0.5 * pooled.profile.gap)))
    z_frames, psi_frames, n_frames = [], [], []
    for conf in confs:
        labels = assign_layers(conf, layering=pooled)
        points = conf.suspension_positions()[labels == middle]
        n = len(points)
        n_frames.append(n)
        if n == 0:
            z_frames.append(float("nan"))
            psi_frames.append(float("nan"))
            continue
        z = coordination_numbers(points, conf.box, cutoff * conf.reference_diameter)
        z_frames.append(float(z.mean()))
        psi_frames.append(
            float(np.mean(np.abs(psi_k(points, conf.box, 6)))) if n >= 7 else float("nan")
        )

    def mean(values):
        v = np.asarray(values, float)
        return float(np.nanmean(v)) if np.isfinite(v).any() else None

    rec.update(
        layer=middle,
        layer_height=float(pooled.peak_heights[middle]),
        gap=float(pooled.profile.gap),
        coordination=mean(z_frames),
        psi6=mean(psi_frames),
        coordination_per_frame=z_frames,
        psi6_per_frame=psi_frames,
        n_per_frame=n_frames,
    )
    return rec


def measure_middle_layer(job) -> dict:
    """The operation's work on one job: ``middle_layer.json`` and the document key.

    Raises:
        hoomd_confsusp.workflow.jobs.JobError: if the trajectory is missing or cannot
            be analysed (the message names the job).
    """
    if J.is_bulk(job):
        rec = {"applicable": False, "reason": "bulk box: no walls, no layers"}
    else:
        path = J.fn(job, J.TRAJECTORY_FILE)
        if not os.path.isfile(path):
            raise J.JobError(job, OPERATION, f"{J.TRAJECTORY_FILE} is missing; run shear")
        try:
            rec = middle_layer_order(path)
        except (ValueError, OSError, RuntimeError) as err:
            raise J.JobError(job, OPERATION, f"cannot analyse {J.TRAJECTORY_FILE}: {err}") from None
    J.set_document(job, OPERATION, {k: v for k, v in rec.items() if "per_frame" not in k},
                   OPERATION)  # fmt: skip
    J.write_json(job, RESULT_FILE, rec)
    return rec


def has_middle_layer(job) -> bool:
    """Post-condition: ``middle_layer.json`` exists."""
    return J.isfile(job, RESULT_FILE)


confinement = _load_project_module()


class MyConfinement(confinement.Confinement):
    """The confinement project with the ``middle_layer`` operation added."""


@MyConfinement.pre(confinement.not_failed)
@MyConfinement.pre.after(confinement.shear)
@MyConfinement.post(has_middle_layer)
@MyConfinement.operation(directives={"np": 1, "walltime": 0.2})
def middle_layer(job):
    """Coordination number and <|psi_6|> of the middle layer; middle_layer.json."""
    # guarded: a failure is recorded in confsusp_error.json and the other jobs go on
    ops.guarded(OPERATION)(measure_middle_layer)(job)


def main():
    """Run signac-flow's command line on the project (``CONFSUSP_PROJECT`` or the folder)."""
    root = os.environ.get("CONFSUSP_PROJECT", str(PROJECT_DIR))
    try:
        project = MyConfinement.get_project(root, search=False)
    except LookupError:
        sys.exit(
            f"custom_signac_operation.py: no signac project in {root}: run `python init.py` "
            "in projects/confinement first (or set CONFSUSP_PROJECT to a project folder)"
        )
    project.main()


if __name__ == "__main__":
    main()
