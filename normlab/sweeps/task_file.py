"""One stored sweep task (``tasks/t000123.npz``): written with a digest, trusted only once verified.

A task file holds ``meta`` (its JSON metadata), the arrays of its runs (``"j.field"`` for run j)
and ``sha256``, the digest of the metadata and of every array (name, dtype, shape and bytes),
computed when it is written. :func:`read_task` trusts a file only if it is a plain ``.npz``
(uncompressed, no larger than its task can be), its digest matches, its metadata names this
task of this sweep, and every array has the shape, dtype and range a run can have: goal success
and violations in [0, 1], finite weights, kinds among :data:`~normlab.run.training.KINDS`, states,
actions and episodes within the world and the config. Anything else raises :class:`DamagedTask`
saying why, in one line (a flipped byte, a missing array, a wrong shape, an edited value).
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..base.checks import is_number
from ..run.training import KINDS

__all__ = ["DamagedTask", "RUN_FIELDS", "GROUND_FIELDS", "task_digest", "write_task", "read_task"]

#: The arrays of a TrainingRun that a task file holds (as ``"j.field"`` for run j of the task).
RUN_FIELDS = ("goal_success", "violations", "weights", "kind", "value", "state", "action", "taught_action", "episode")
#: The arrays of a run learned on an abstraction and measured on the ground world.
GROUND_FIELDS = ("ground_goal_success", "ground_violations")
_FLOATS = ("goal_success", "violations", "weights", "value", *GROUND_FIELDS)
_PROBABILITIES = ("goal_success", "violations", *GROUND_FIELDS)
_SLACK = 1e-9  # a probability computed in float64 may pass 1 by a few ulps


class DamagedTask(ValueError):
    """A task file that cannot be trusted; the message says why (one line)."""


def task_digest(meta_text: str, arrays: dict) -> str:
    """sha256 of the metadata text and of every array: its name, dtype, shape and bytes (in name order)."""
    h = hashlib.sha256(meta_text.encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"\0{name}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def write_task(fh, meta: dict, arrays: dict) -> None:
    """Write a task file (uncompressed ``.npz``) with its digest to the open binary file ``fh``."""
    text = json.dumps(meta)
    np.savez(fh, meta=np.array(text), sha256=np.array(task_digest(text, arrays)), **arrays)


@lru_cache(maxsize=256)
def _world_facts(world: str, ground: str, context: tuple) -> tuple[int, int, int, bool]:
    """(S, A, F, measured on the ground world) of a sweep's world name."""
    from ..core.worlds import named_world
    from ..run.experiments import abstraction_of

    w = named_world(world, context)
    return w.n_states, w.n_actions, w.n_features, abstraction_of(named_world(ground, context), w) is not None


def _max_bytes(task, n_features: int) -> int:
    cfg = task.config
    per_run = (cfg.episodes * cfg.max_steps + 1) * 8 * (n_features + 12) + 4096
    return 65536 + len(task.seeds) * per_run


def read_task(path: Path, task, sweep_digest: str) -> tuple[dict, dict]:
    """The metadata and arrays of the task file ``path`` of ``task``, verified (see the module docstring).

    Raises FileNotFoundError if there is no file and :class:`DamagedTask` if it cannot be trusted.
    """
    cfg = task.config
    n_states, n_actions, n_features, ground = _world_facts(task.world, cfg.ground, tuple(cfg.violating_features))
    try:
        size = Path(path).stat().st_size
    except FileNotFoundError:
        raise  # not stored
    except OSError as e:
        raise DamagedTask(f"cannot be read ({e.strerror or e})") from None
    if size > _max_bytes(task, n_features):
        raise DamagedTask(f"is {size:,} bytes, more than a task of {len(task.seeds)} runs can be")
    try:
        with zipfile.ZipFile(path) as zf:
            for info in zf.infolist():
                if info.compress_type != zipfile.ZIP_STORED or info.file_size > size:
                    raise DamagedTask(f"holds a member normlab does not write ({info.filename!r:.60})")
        with np.load(path, allow_pickle=False) as z:
            arrays = {name: z[name] for name in z.files}
    except DamagedTask:
        raise
    except Exception as e:  # noqa: BLE001 - whatever a damaged zip raises (BadZipFile, ValueError, EOFError, ...)
        raise DamagedTask(f"cannot be read ({type(e).__name__}: {' '.join(str(e).split())[:120]})") from None
    meta_array, digest = arrays.pop("meta", None), arrays.pop("sha256", None)
    for name, a in (("meta", meta_array), ("sha256", digest)):
        if a is None or a.shape != () or a.dtype.kind != "U":
            raise DamagedTask(f"has no {name} entry")
    names = RUN_FIELDS + (GROUND_FIELDS if ground else ())
    _check_names(arrays, len(task.seeds), names)
    text = str(meta_array)
    if task_digest(text, arrays) != str(digest):
        raise DamagedTask("does not match its sha256 digest (changed after it was written)")
    meta = _check_meta(text, task, sweep_digest)
    _check_runs(arrays, task, names, n_states, n_actions, n_features)
    return meta, arrays


def _check_meta(text: str, task, sweep_digest: str) -> dict:
    try:
        meta = json.loads(text)
    except ValueError:
        raise DamagedTask("has metadata that is not JSON") from None
    if not isinstance(meta, dict):
        raise DamagedTask("has metadata that is not a JSON object")
    if meta.get("sweep") != sweep_digest:
        raise DamagedTask("belongs to another sweep")
    expected = {"task": task.key, "seeds": list(task.seeds), "point": task.point, "world": task.world}
    expected.update(teacher=task.teacher, runs=len(task.seeds))
    for key, value in expected.items():
        if meta.get(key) != value or type(meta.get(key)) is not type(value):
            raise DamagedTask(
                f"has metadata {key} = {json.dumps(meta.get(key))[:60]}, expected {json.dumps(value)[:60]}"
            )
    for key in ("steps", "cpu_seconds", "wall_seconds"):
        v = meta.get(key)
        if not is_number(v) or not 0 <= v < float("inf"):
            raise DamagedTask(f"has metadata {key} = {json.dumps(v)[:60]}, expected a number >= 0")
    for key in ("worker", "platform", "fingerprint"):
        if not isinstance(meta.get(key), str):
            raise DamagedTask(f"has metadata {key} = {json.dumps(meta.get(key))[:60]}, expected a string")
    return meta


def _check_names(arrays: dict, n_runs: int, names: tuple[str, ...]) -> None:
    expected = [f"{j}.{name}" for j in range(n_runs) for name in names]
    for name in expected:
        if name not in arrays:
            raise DamagedTask(f"lacks the array {name}")
    extra = sorted(set(arrays) - set(expected))
    if extra:
        raise DamagedTask(f"holds an array normlab does not write ({extra[0]!r:.60})")


def _check_runs(arrays: dict, task, names: tuple[str, ...], n_states: int, n_actions: int, n_features: int) -> None:
    cfg = task.config
    most = cfg.episodes * cfg.max_steps + 1
    limits = {"kind": (0, len(KINDS) - 1), "state": (-1, n_states - 1), "action": (-1, n_actions - 1)}
    limits.update(taught_action=(-1, n_actions - 1), episode=(0, cfg.episodes))
    for j in range(len(task.seeds)):
        first = arrays[f"{j}.goal_success"]
        length = first.shape[0] if first.ndim == 1 else 0
        if not 1 <= length <= most:
            raise DamagedTask(f"has {j}.goal_success of shape {first.shape}, expected (T+1,) with T+1 in 1..{most}")
        for name in names:
            key, a = f"{j}.{name}", arrays[f"{j}.{name}"]
            shape = (length, n_features) if name == "weights" else (length,)
            if a.shape != shape:
                raise DamagedTask(f"has {key} of shape {a.shape}, expected {shape}")
            if name in _FLOATS:
                if a.dtype != np.float64:
                    raise DamagedTask(f"has {key} of dtype {a.dtype}, expected float64")
                bad = ~np.isfinite(a)
                if name == "value":
                    bad &= ~np.isnan(a)  # f is NaN where there was no evaluation
                if name in _PROBABILITIES:
                    bad |= (a < -_SLACK) | (a > 1 + _SLACK)
                what = "outside [0, 1]" if name in _PROBABILITIES else "not finite"
            else:
                if a.dtype.kind not in "iu":
                    raise DamagedTask(f"has {key} of dtype {a.dtype}, expected integers")
                low, high = limits[name]
                bad = (a < low) | (a > high)
                what = f"outside {low}..{high}"
            if bad.any():
                raise DamagedTask(f"has {key} holding {a[bad].flat[0].item()!r}, {what}")
