"""Job files, error records and conditions shared by every workflow front end.

A job's progress is read from files in its directory (never only from the job
document), so that a corrupted document cannot stop ``status`` and so that row,
which judges completion by products, sees the same state as signac-flow:

======================= ===========  =============================================
file                    written by   meaning
======================= ===========  =============================================
``confsusp_build.json`` build        the validated state point and its geometry
``init.gsd``            relax        the engine's initial cell (packing + walls)
``trajectory.gsd``      shear        the engine's trajectory (HOOMD schema)
``summary.json``        shear        the engine's summary (rheology scalars)
``shear_complete.json`` shear        the engine finished every cycle
``rheology.json``       rheology     |eta*|, eta', eta'', parts, spread, overlaps
``structure.json``      structure    xi, layers, bridges, regime, mean profile
``brownian/``           brownian     Brownian-dynamics run (trajectory.gsd, summary)
``brownian_complete..`` brownian     ``brownian_complete.json``: the BD run finished
``stokesian_partial..`` stokesian    frames evaluated so far (resume point)
``stokesian.json``      stokesian    SD viscosity per frame, mean and standard error
``confsusp_error.json`` any          the operation that failed, and why
======================= ===========  =============================================

A failed operation writes ``confsusp_error.json``; every operation's
precondition excludes failed jobs, so ``project.py run`` goes on with the other
jobs and does not retry the failed one until the record is cleared
(``python init.py --clear-errors`` or :func:`clear_error`).
"""

from __future__ import annotations

import json
import os
import tempfile
import time
import traceback
from pathlib import Path

from hoomd_confsusp.models import ShearCellSpec

SPEC_FILE = "confsusp_build.json"
INIT_FILE = "init.gsd"
TRAJECTORY_FILE = "trajectory.gsd"
SUMMARY_FILE = "summary.json"
SHEAR_DONE_FILE = "shear_complete.json"
RHEOLOGY_FILE = "rheology.json"
STRUCTURE_FILE = "structure.json"
PROFILE_FIGURE = "profile.png"
BROWNIAN_DIR = "brownian"
BROWNIAN_DONE_FILE = "brownian_complete.json"
STOKESIAN_FILE = "stokesian.json"
STOKESIAN_PARTIAL_FILE = "stokesian_partial.json"
ERROR_FILE = "confsusp_error.json"


class JobError(Exception):
    """An operation on a job cannot proceed; the message names the job.

    Attributes:
        job_id: the signac job id.
        operation: the operation that failed.
    """

    def __init__(self, job, operation: str, message: str):
        self.job_id = job_id(job)
        self.operation = operation
        super().__init__(f"{describe(job)}: {operation}: {message}")


def job_id(job) -> str:
    """The id of a signac job (or the name of a plain directory)."""
    return getattr(job, "id", None) or Path(job_path(job)).name


def job_path(job) -> str:
    """The directory of a job (a signac job or a path)."""
    return str(getattr(job, "path", job))


def fn(job, name: str) -> str:
    """Path of a file in the job directory."""
    return os.path.join(job_path(job), name)


def isfile(job, name: str) -> bool:
    """Whether a file exists in the job directory."""
    return os.path.isfile(fn(job, name))


def describe(job) -> str:
    """A short label: ``job <id> (H/2a 4, phi 0.52, r 0, replica 0)``.

    Never raises: with an unreadable state point it gives the id alone.
    """
    jid = job_id(job)
    try:
        sp = statepoint_of(job)
        gap = sp.get("gap")
        species = sp.get("species") or []
        r = number_ratio_of(species)
        where = "bulk" if gap is None else f"H/2a {gap:g}"
        return f"job {jid} ({where}, phi {sp.get('phi')}, r {r:g}, replica {sp.get('replica')})"
    except Exception:  # noqa: BLE001 (a label must never fail)
        return f"job {jid}"


def statepoint_of(job) -> dict:
    """The state point of a job as a plain (deep-copied) dict."""
    sp = job.statepoint
    return sp() if callable(sp) else json.loads(json.dumps(dict(sp)))


def number_ratio_of(species) -> float:
    """Small-to-large number ratio r from a species list (state point or objects)."""
    fr = []
    for s in species:
        radius = s["radius"] if isinstance(s, dict) else s.radius
        frac = s["number_fraction"] if isinstance(s, dict) else s.number_fraction
        fr.append((float(radius), float(frac)))
    if len(fr) < 2:
        return 0.0
    fr.sort()
    large = fr[-1][1]
    return sum(f for _, f in fr[:-1]) / large


def read_json(job, name: str, operation: str) -> dict:
    """Read a JSON file of a job.

    Raises:
        JobError: if the file is missing or not valid JSON (the message says which file
            and how to recover).
    """
    path = fn(job, name)
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except FileNotFoundError:
        raise JobError(job, operation, f"{name} is missing") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise JobError(
            job, operation,
            f"{name} is corrupted ({err}); delete it to let the operation that writes it "
            "run again",
        ) from None  # fmt: skip
    if not isinstance(data, dict):
        raise JobError(job, operation, f"{name} does not hold a JSON object")
    return data


def write_json(job, name: str, data: dict) -> str:
    """Write a JSON file into the job directory atomically (temporary file + rename)."""
    path = fn(job, name)
    fd, tmp = tempfile.mkstemp(dir=job_path(job), prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=2, sort_keys=True, default=_json_default)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _json_default(obj):
    try:
        import numpy as np

        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def load_spec(job, operation: str = "build") -> ShearCellSpec:
    """The :class:`ShearCellSpec` of a job's state point.

    Raises:
        JobError: if the state point cannot be read or describes an impossible cell.
    """
    try:
        sp = statepoint_of(job)
    except Exception as err:  # noqa: BLE001 (signac raises several kinds)
        raise JobError(job, operation, f"the state point cannot be read ({err})") from None
    try:
        return ShearCellSpec.from_dict(sp)
    except (TypeError, ValueError, KeyError) as err:
        raise JobError(job, operation, f"impossible state point: {err}") from None


def set_document(job, key: str, value: dict, operation: str) -> None:
    """Store ``value`` under ``key`` in the job document.

    Raises:
        JobError: if the job document is unreadable (corrupted JSON).
    """
    try:
        job.document[key] = value
    except Exception as err:  # noqa: BLE001 (signac wraps JSON errors differently)
        raise JobError(
            job, operation,
            f"the job document {getattr(job.document, 'filename', 'signac_job_document.json')}"
            f" cannot be read or written ({type(err).__name__}: {err}); repair or delete it",
        ) from None  # fmt: skip


# ----------------------------------------------------------------------------------------
# error records


def record_error(job, operation: str, err: BaseException) -> dict:
    """Add a failed operation to ``confsusp_error.json``; return this failure's record.

    The file keeps every failure of the job (until :func:`clear_error`) under
    ``"failures"``, oldest first; its top-level ``operation``, ``message``, ``type`` and
    ``time`` are those of the first failure, usually the cause of the others.
    """
    message = (
        str(err)
        if isinstance(err, JobError)
        else f"{describe(job)}: {operation}: {type(err).__name__}: {err}"
    )
    rec = {
        "operation": operation,
        "message": message,
        "type": type(err).__name__,
        "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    if not isinstance(err, JobError):
        rec["traceback"] = traceback.format_exception(type(err), err, err.__traceback__)
    earlier = read_error(job)
    failures = [*error_failures(earlier), rec] if earlier else [rec]
    first = {k: v for k, v in failures[0].items() if k != "failures"}
    try:
        write_json(job, ERROR_FILE, {**first, "failures": failures})
    except OSError:  # the directory itself is broken; the message is still returned
        pass
    return rec


def error_failures(rec: dict | None) -> list[dict]:
    """Every failure of an error record (:func:`read_error`), oldest first."""
    if not rec:
        return []
    failures = rec.get("failures")
    if isinstance(failures, list) and failures:
        return [f for f in failures if isinstance(f, dict)]
    return [{k: v for k, v in rec.items() if k != "failures"}]


def read_error(job) -> dict | None:
    """The error record of a job, or None."""
    path = fn(job, ERROR_FILE)
    if not os.path.isfile(path):
        return None
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return {"operation": "?", "message": f"{describe(job)}: unreadable {ERROR_FILE}"}


def clear_error(job) -> bool:
    """Remove a job's error record (so its operations become eligible again)."""
    path = fn(job, ERROR_FILE)
    if os.path.isfile(path):
        os.unlink(path)
        return True
    return False


# ----------------------------------------------------------------------------------------
# conditions (plain functions of a job; signac-flow uses them as pre/post conditions)


def failed(job) -> bool:
    """The job has an error record."""
    return isfile(job, ERROR_FILE)


def is_bulk(job) -> bool:
    """The state point is a bulk (wall-free) box; False if it cannot be read."""
    try:
        return statepoint_of(job).get("gap") is None
    except Exception:  # noqa: BLE001
        return False


def is_built(job) -> bool:
    """``build`` has run."""
    return isfile(job, SPEC_FILE)


def is_relaxed(job) -> bool:
    """``relax`` has run."""
    return isfile(job, INIT_FILE)


def is_sheared(job) -> bool:
    """The engine finished every cycle."""
    return isfile(job, SHEAR_DONE_FILE)


def has_rheology(job) -> bool:
    """``rheology`` has run."""
    return isfile(job, RHEOLOGY_FILE)


def has_structure(job) -> bool:
    """``structure`` has run (bulk jobs also get a record, marked not applicable)."""
    return isfile(job, STRUCTURE_FILE)


def has_brownian(job) -> bool:
    """``brownian`` has run (or recorded that the job gets no Brownian dynamics)."""
    return isfile(job, BROWNIAN_DONE_FILE)


def has_stokesian(job) -> bool:
    """``stokesian`` has evaluated every selected frame (or recorded not applicable)."""
    return isfile(job, STOKESIAN_FILE)


def is_complete(job) -> bool:
    """Every per-job operation has run."""
    return has_rheology(job) and has_structure(job) and has_stokesian(job)


def is_settled(job) -> bool:
    """Complete or failed: nothing more will happen without intervention."""
    return failed(job) or is_complete(job)
