"""`sweep`: a function over a grid of parameters, one Ray task per point, resumable.

A grid maps parameter names to value lists; its points are their Cartesian product, the first
name varying slowest. Each point is one Ray task sized to ``cpus_per_point`` cores (default one,
so a 2-core machine runs two points at once and a cluster as many as it has cores).

Files of a study directory ``out``:

- ``study.json``: what the study is (the function's name and fixed keywords, the grid). A resumed
  study must match it, so results of another study are never mixed in.
- ``points/<key>.json``: one per finished point, written atomically by the task that computed it
  as soon as it finishes: the parameters, ``result``, ``error`` and ``seconds``. The key is a hash
  of the parameters, so a resume finds the finished points whatever order they ran in; a killed
  study loses at most the points that were running.
- ``table.csv``: every point, one row each (grid order), written when the sweep ends.

A point whose function raises is recorded with ``error`` = "ExceptionType: message" and
``result`` None, and the sweep goes on; a resume does not retry it (delete its file to retry).
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import json
import sys
import time
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from rail_env import _ray
from rail_env.training.files import atomic_write_csv, atomic_write_text

#: keys every record has besides the grid's parameters
RECORD_KEYS = ("result", "error", "seconds")


class StudyPointError(RuntimeError):
    """A point's computation failed in a way that is a result, not a bug (e.g. a diverged run);
    raise it from ``fn`` to have the point recorded with this message."""


def _plain(value):
    """``value`` as JSON-friendly Python (numpy scalars and arrays to numbers and lists)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def grid_points(grid: Mapping[str, Any]) -> list[dict]:
    """The points of ``grid`` (name → sequence of values, or one scalar), first name slowest."""
    axes = _axes(grid)
    return [dict(zip(axes, combo)) for combo in itertools.product(*axes.values())]


def _axes(grid: Mapping[str, Any]) -> dict[str, list]:
    """``grid`` checked, each axis a list of JSON-friendly values."""
    if not isinstance(grid, Mapping) or not grid:
        raise ValueError(f"grid: must be a non-empty mapping of parameter name -> list of values, got {grid!r}")
    axes = {}
    for name, values in grid.items():
        if not isinstance(name, str) or not name.isidentifier():
            raise ValueError(f"grid: parameter names must be identifiers (fn's keywords), got {name!r}")
        if name in RECORD_KEYS:
            raise ValueError(f"grid: {name!r} is reserved for the record; rename the parameter")
        vals = list(values) if isinstance(values, (list, tuple, np.ndarray, range)) else [values]
        if not vals:
            raise ValueError(f"grid[{name!r}]: needs at least one value")
        vals = [_plain(v) for v in vals]
        for v in vals:
            try:
                json.dumps(v)
            except (TypeError, ValueError):
                raise ValueError(f"grid[{name!r}]: values must be numbers, strings, booleans or lists "
                                 f"of them (they are written to the study files), got {v!r}") from None
        if len({json.dumps(v) for v in vals}) != len(vals):
            raise ValueError(f"grid[{name!r}]: values repeat: {vals}")
        axes[name] = vals
    return axes


def point_key(params: dict) -> str:
    """File key of a point: a hash of its parameters (order of the names does not matter)."""
    return hashlib.sha256(json.dumps(params, sort_keys=True).encode()).hexdigest()[:16]


def _describe(fn: Callable) -> dict:
    """What identifies the study's function in ``study.json``."""
    if isinstance(fn, functools.partial):
        inner = _describe(fn.func)
        return {**inner, "args": _plain(list(fn.args)), "keywords": _plain(dict(fn.keywords))}
    return {"function": f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"}


def _compute(fn: Callable, params: dict, path: str | None) -> dict:
    """Run one point (inside a Ray task); write its file atomically before returning."""
    t0 = time.perf_counter()
    try:
        result, error = _plain(fn(**params)), None
        json.dumps(result)
    except Exception as exc:  # a failing point is a result of the study, not its end
        result, error = None, f"{type(exc).__name__}: {exc}"
    record = {"parameters": params, "result": result, "error": error, "seconds": time.perf_counter() - t0}
    if path is not None:
        atomic_write_text(Path(path), json.dumps(record, indent=1))
    return record


def _flat(record: dict) -> dict:
    return {**record["parameters"], **{k: record[k] for k in RECORD_KEYS}}


def read_points(out) -> dict[str, dict]:
    """The finished points of the study in ``out``: {key: record} (records as `sweep` returns)."""
    found = {}
    for path in sorted((Path(out) / "points").glob("*.json")):
        try:
            record = json.loads(path.read_text())
        except ValueError:  # cannot happen with atomic writes; a hand-edited file is redone
            print(f"sweep: {path} is unreadable; the point is computed again", file=sys.stderr)
            continue
        found[path.stem] = _flat(record)
    return found


def _open_study(out: Path, description: dict, resume: bool) -> dict[str, dict]:
    """Create or check ``out/study.json``; the finished points when resuming."""
    manifest = out / "study.json"
    text = json.dumps(description, indent=1, sort_keys=True)
    if manifest.exists():
        if not resume:
            raise FileExistsError(f"out: {out} already holds a study; pass resume=True (--resume) to continue "
                                  f"it, or choose another directory")
        old = json.loads(manifest.read_text())
        if old != json.loads(text):
            diff = sorted(k for k in set(old) | set(description) if old.get(k) != description.get(k))
            raise ValueError(f"out: {out} holds another study (differs in {diff}); resume it with the same "
                             f"function and grid, or choose another directory")
        return read_points(out)
    atomic_write_text(manifest, text)
    return {}


class _Progress:
    """A progress bar (tqdm when installed) or one line per finished point."""

    def __init__(self, total: int, done: int, enabled: bool):
        self.enabled, self.total, self.done, self.failed = enabled, total, done, 0
        self._bar = None
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                pass
            else:
                self._bar = tqdm(total=total, initial=done, unit="point", desc="sweep", file=sys.stderr)

    def update(self, record: dict) -> None:
        self.done += 1
        self.failed += record["error"] is not None
        if self._bar is not None:
            self._bar.set_postfix(failed=self.failed)
            self._bar.update(1)
        elif self.enabled:
            print(f"sweep: {self.done}/{self.total} points ({self.failed} failed)", file=sys.stderr)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def sweep(fn: Callable, grid: Mapping[str, Any], *, address: str | None = None, out=None, resume: bool = False,
          num_cpus: int | None = None, cpus_per_point: float = 1.0, progress: bool = True) -> list[dict]:
    """``fn(**point)`` for every point of ``grid``, as Ray tasks; one record per point, grid order.

    A record holds the point's parameters under the grid's names, ``result`` (fn's return, as
    JSON-friendly Python: numpy values become numbers and lists), ``error`` (None, or
    "ExceptionType: message" when fn raised; the sweep goes on) and ``seconds`` (the point's wall
    time). ``fn`` must be importable or picklable by Ray (a module-level function or a
    ``functools.partial`` of one; its return must be JSON-serialisable after that conversion).

    address: None starts Ray embedded in this process (``num_cpus`` cores, default all); a Ray
    address (e.g. "auto", "ray://head:10001") runs the points on that cluster.
    out: study directory (module docstring); finished points are written there as they complete.
    resume: continue the study in ``out``, computing only the points that have no file yet.
    cpus_per_point: cores reserved per task (1: the dynamics of one coach runs on one core).
    progress: a progress bar on stderr.
    """
    if not callable(fn):
        raise TypeError(f"fn: must be callable, got {fn!r}")
    axes = _axes(grid)
    points = grid_points(axes)
    if not (isinstance(cpus_per_point, (int, float)) and 0 < cpus_per_point <= 1024):
        raise ValueError(f"cpus_per_point: must lie in (0, 1024], got {cpus_per_point!r}")
    keys = [point_key(p) for p in points]
    done: dict[str, dict] = {}
    point_dir = None
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        wanted = set(keys)
        done = {k: r for k, r in _open_study(out, {**_describe(fn), "grid": axes}, resume).items() if k in wanted}
        point_dir = out / "points"
    todo = [(k, p) for k, p in zip(keys, points) if k not in done]
    bar = _Progress(len(points), len(done), progress)
    try:
        if todo:
            ray = _ray.init(address, num_cpus=num_cpus)
            task = ray.remote(_compute).options(num_cpus=cpus_per_point, max_retries=0)
            pending = {task.remote(fn, p, None if point_dir is None else str(point_dir / f"{k}.json")): k
                       for k, p in todo}
            try:
                while pending:
                    ready, _ = ray.wait(list(pending), num_returns=1)
                    for ref in ready:
                        key = pending.pop(ref)
                        done[key] = _flat(ray.get(ref))
                        bar.update(done[key])
            except BaseException:
                for ref in pending:  # interrupted: the finished points are on disk already
                    ray.cancel(ref, force=True)
                raise
    finally:
        bar.close()
    records = [done[k] for k in keys]
    if out is not None:
        write_table(records, out / "table.csv")
    return records


def write_table(records: list[dict], path) -> Path:
    """``records`` as CSV at ``path``, atomically; a dict ``result`` is spread over
    ``result.<key>`` columns."""
    rows = []
    for rec in records:
        row = {k: v for k, v in rec.items() if k != "result"}
        res = rec.get("result")
        if isinstance(res, dict):
            row.update({f"result.{k}": v for k, v in res.items()})
        else:
            row["result"] = res
        rows.append(row)
    return atomic_write_csv(path, rows)
