"""Files of a run directory, every one written atomically.

A model, its VecNormalize statistics, ``config.json``, the evaluation report and the figures go
through a temporary file in the target directory and an atomic rename (:func:`atomic_save`,
:func:`atomic_write_text`; figures through ``rail_env.viz._figure.save_figure``), so an
interrupted run never leaves a broken checkpoint or a truncated file behind, nor a stray temporary
file; the renamed file gets ordinary permissions (``_publish``). Also the
naming of the files beside a model (:func:`norm_path_of`, :func:`save_run`) and reading a run's
``config.json`` back (:func:`read_config`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from pathlib import Path


def atomic_save(obj, path: Path) -> None:
    """``obj.save(path)`` through a temporary file in the same directory and an atomic rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        obj.save(tmp)  # the temp name already ends in the suffix, so SB3 appends nothing
        _publish(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same directory and an atomic
    rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        _publish(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def atomic_write_csv(path: Path, rows: list[dict], *, columns: list[str] | None = None) -> Path:
    """``rows`` (flat dicts) as CSV at ``path``, atomically: the columns are the union of the rows'
    keys in first-seen order (``columns`` when there are no rows); None is an empty cell, a NaN
    "nan", a list or dict its JSON."""
    names = list(dict.fromkeys(k for row in rows for k in row)) or list(columns or [])
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in names])
    atomic_write_text(Path(path), buf.getvalue())
    return Path(path)


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


def _publish(tmp: str, path: Path) -> None:
    """Rename ``tmp`` onto ``path`` with ordinary file permissions (mkstemp makes them 0600)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


def norm_path_of(model_path: Path) -> Path:
    """The VecNormalize statistics saved beside a model: ``X.zip`` → ``X_vecnormalize.npz``
    (arrays, no pickle: `normalization`)."""
    return Path(str(model_path).removesuffix(".zip") + "_vecnormalize.npz")


def save_run(model, out: Path, name: str) -> tuple[Path, Path]:
    """Save the model and its VecNormalize statistics atomically; returns both paths."""
    model_path = Path(out) / f"{name}.zip"
    atomic_save(model, model_path)
    venv = model.get_vec_normalize_env()
    if venv is not None:
        from rail_env.training import normalization

        normalization.save(venv, norm_path_of(model_path))
    return model_path, norm_path_of(model_path)


def read_config(run_dir: Path) -> dict:
    """``config.json`` of a run directory (algo, env_kwargs, ...)."""
    return json.loads((Path(run_dir) / "config.json").read_text())
