"""A sweep's output folder: its identity (``sweep.json``) and one file per finished task (``tasks/``).

:func:`prepare_folder` accepts a new or empty folder, or one that holds this same sweep computed
by the same code (:func:`code_fingerprint`), and refuses anything else saying what differs.
:class:`TaskStore` writes a task's arrays to a temporary file, flushes it and moves it into place
(``os.replace``), so a task file is whole or absent, whatever stops the process; it trusts a
stored file only once verified (:mod:`normlab.sweeps.task_file`).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
import secrets
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..base.atomic import atomic_write_text
from ..base.checks import ArgumentTypeError
from ..run.experiments import ConditionResult
from ..run.training import TrainingRun
from .sweep_config import FORMAT, SweepConfig
from .task_file import RUN_FIELDS, DamagedTask, read_task, write_task
from .tasks import Task

__all__ = [
    "TaskStore",
    "MemoryStore",
    "prepare_folder",
    "code_fingerprint",
    "numeric_platform",
    "condition_of",
    "RUN_FIELDS",
]


_FINGERPRINT: str | None = None


def numeric_platform() -> str:
    """The CPU traits that choose numpy's and OpenBLAS's kernels (recorded per task, see the README)."""
    import platform

    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # pragma: no cover - numpy < 2
        features = {}
    simd = [k for k in ("AVX512_SKX", "AVX512F", "AVX2", "FMA3", "ASIMD", "SVE") if features.get(k)]
    core = os.environ.get("OPENBLAS_CORETYPE", "")
    return " ".join([platform.machine(), *simd] + ([f"OPENBLAS_CORETYPE={core}"] if core else []))


def code_fingerprint() -> str:
    """sha256 of normlab's source and the versions of what computes: equal fingerprints, equal numbers."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        import numba

        h = hashlib.sha256()
        root = Path(__file__).parents[1]  # the normlab package
        for path in sorted(root.rglob("*.py")):
            h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
        h.update(
            f"numpy {np.__version__} numba {numba.__version__} torch {importlib.metadata.version('torch')}".encode()
        )
        _FINGERPRINT = h.hexdigest()[:16]
    return _FINGERPRINT


class TaskStore:
    """The ``tasks/`` folder of a sweep: one ``.npz`` per finished task, written whole or not at all.

    A file is used only once verified (:func:`normlab.sweeps.task_file.read_task`: its digest, its
    metadata, the shapes and ranges of its arrays); a damaged or edited one counts as not stored
    (:meth:`stored` reports why) and is recomputed.
    """

    def __init__(self, folder: Path, digest: str) -> None:
        self.folder, self.digest = Path(folder), digest

    def path(self, task: Task) -> Path:
        return self.folder / f"{task.key}.npz"

    def save(self, task: Task, result: dict) -> None:
        """Write the result with its digest to a temporary file, flush it to disk and move it into place."""
        meta = {**result["meta"], "sweep": self.digest}
        if meta["task"] != task.key or meta["seeds"] != list(task.seeds):
            raise ValueError(f"result of {meta['task']} handed in for task {task.key}")
        tmp = self.folder / f".{task.key}.{secrets.token_hex(4)}.tmp"
        try:
            with open(tmp, "wb") as fh:
                write_task(fh, meta, result["arrays"])
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path(task))
        finally:
            if tmp.exists():
                tmp.unlink()

    def stored(self, task: Task, on_damaged: Callable[[Task, str], None] | None = None) -> bool:
        """Whether the task's file is there and verified; a file that is there but cannot be trusted
        is reported with ``on_damaged(task, why)`` (and counts as not stored)."""
        try:
            read_task(self.path(task), task, self.digest)
        except FileNotFoundError:
            return False
        except DamagedTask as e:
            if on_damaged is not None:
                on_damaged(task, str(e))
            return False
        return True

    def meta(self, task: Task) -> dict | None:
        """The stored task's metadata, or None if it is not stored, not this task's, or unreadable.

        Reads only the metadata (cheap: for counting and ``timing.json``); :meth:`stored` and
        :meth:`load` verify the whole file.
        """
        try:
            with np.load(self.path(task), allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
        except Exception:  # noqa: BLE001 - absent, or whatever a damaged zip raises
            return None
        if not isinstance(meta, dict):
            return None
        ok = meta.get("sweep") == self.digest and meta.get("task") == task.key and meta.get("seeds") == list(task.seeds)
        return meta if ok else None

    def load(self, task: Task) -> ConditionResult:
        """The stored runs of a task as a (partial) ConditionResult, verified; a one-line ValueError if not."""
        try:
            _, arrays = read_task(self.path(task), task, self.digest)
        except FileNotFoundError:
            raise ValueError(f"task {task.key} is not stored in {str(self.folder)!r}") from None
        except DamagedTask as e:
            raise ValueError(f"task {task.key}: {e}") from None
        return condition_of(task, arrays)


def condition_of(task: Task, arrays: dict) -> ConditionResult:
    """A task's runs (arrays named ``"j.field"``) as a ConditionResult of its seeds."""
    n = len(task.seeds)
    runs = tuple(TrainingRun(**{name: arrays[f"{j}.{name}"] for name in RUN_FIELDS}) for j in range(n))
    ground = "0.ground_goal_success" in arrays
    ggs = tuple(arrays[f"{j}.ground_goal_success"] for j in range(n)) if ground else None
    gpv = tuple(arrays[f"{j}.ground_violations"] for j in range(n)) if ground else None
    return ConditionResult(task.world, task.teacher, runs, ggs, gpv)


class MemoryStore:
    """Task results held in memory (``normlab reproduce --scheduler``: the folder is written whole at the end)."""

    def __init__(self) -> None:
        self.results: dict[str, ConditionResult] = {}

    def load(self, task: Task) -> ConditionResult:
        return self.results[task.key]


def prepare_folder(out, sweep: SweepConfig, create: bool = True) -> Path:
    """Check ``out`` for this sweep (new, empty, or holding this same sweep) and set it up.

    A folder holding another sweep (a different ``sweep.json``), files normlab sweep did not write,
    or the tasks of other normlab code is refused with a ValueError that says what differs.
    """
    if not isinstance(out, (str, Path)) or str(out) == "":
        raise ArgumentTypeError(f"out must be a folder path, got {out!r}")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"output folder {str(out)!r} exists and is not a folder")
    record = {**sweep.to_dict(), "digest": sweep.digest, "code": code_fingerprint()}
    entries = sorted(os.listdir(out)) if out.is_dir() else []
    if "sweep.json" in entries:
        try:
            old = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            raise ValueError(f"output folder {str(out)!r} has an unreadable sweep.json; give a new folder") from None
        if not isinstance(old, dict) or old.get("format") != FORMAT:
            raise ValueError(f"output folder {str(out)!r} holds a sweep.json of another format; give a new folder")
        if old.get("digest") != sweep.digest:
            raise ValueError(
                f"output folder {str(out)!r} holds another sweep ({_difference(old, record)}); "
                "give a new --out, or the config it was made with"
            )
        if old.get("code") != record["code"]:
            raise ValueError(
                f"output folder {str(out)!r} was computed by other normlab code or packages "
                f"(fingerprint {old.get('code')}, now {record['code']}); its tasks would not match: give a new folder"
            )
    elif entries:
        foreign = [e for e in entries if not e.startswith(".")]
        raise ValueError(
            f"output folder {str(out)!r} holds files that normlab sweep did not write "
            f"({', '.join(foreign[:5] or entries[:5])}); give a new or empty folder"
        )
    elif not out.exists():
        existing = out.parent
        while not existing.exists():
            existing = existing.parent
        if not existing.is_dir() or not os.access(existing, os.W_OK | os.X_OK):
            raise PermissionError(
                13, f"cannot create the output folder {str(out)!r}: {str(existing)!r} is not writable"
            )
    if create:
        (out / "tasks").mkdir(parents=True, exist_ok=True)
        if "sweep.json" not in entries:
            atomic_write_text(out / "sweep.json", json.dumps(record, indent=1) + "\n")
    return out


def _difference(old: dict, new: dict) -> str:
    """Where two sweep records first differ, e.g. "points[2].beta: 5.0 there, 10.0 here"."""
    if old.get("runs_per_task") != new.get("runs_per_task"):
        return f"runs_per_task: {old.get('runs_per_task')} there, {new['runs_per_task']} here"
    a, b = old.get("points") or [], new["points"]
    if len(a) != len(b):
        return f"{len(a)} points there, {len(b)} here"
    for j, (pa, pb) in enumerate(zip(a, b)):
        for key in sorted(set(pa) | set(pb)):
            if pa.get(key) != pb.get(key):
                return f"points[{j}].{key}: {json.dumps(pa.get(key))} there, {json.dumps(pb.get(key))} here"
    return "its sweep.json differs"
