"""The on-disk cache of precomputed arrays (modal bases, contact tables): one small module for all.

An entry is an ``.npz`` of named arrays in the cache directory (``$RAIL_ENV_CACHE`` or
``~/.cache/rail_env``), named ``<kind>-<key>.npz``. The key is a hash of everything the arrays
depend on: the inputs given (numbers, strings, arrays by their bytes) and the source text of the
package modules that compute them, so editing that code invalidates the entry instead of
serving stale results. An entry is written atomically (temporary file in the same directory,
then ``os.replace``) with a SHA-256 of its arrays inside, loaded without pickle, and verified:
a file that does not read or does not match is rebuilt with a warning that names it.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import warnings
import zipfile
from pathlib import Path
from typing import Callable

import numpy as np

from rail_env import _progress

PACKAGE = Path(__file__).parent
_CHECKSUM = "__sha256__"
_SOURCE_HASHES: dict = {}


def cache_dir() -> Path:
    """The cache directory: ``$RAIL_ENV_CACHE`` or ``~/.cache/rail_env``."""
    env = os.environ.get("RAIL_ENV_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "rail_env"


def source_hash(*subpaths: str) -> str:
    """SHA-256 of the source text of the package's ``.py`` files under the given subpaths
    (files or folders relative to the package, e.g. "contact", "mbs/forces/wheel_rail_table.py")."""
    key = tuple(sorted(subpaths))
    if key not in _SOURCE_HASHES:
        h = hashlib.sha256()
        for sub in key:
            p = PACKAGE / sub
            for f in sorted(p.rglob("*.py")) if p.is_dir() else [p]:
                h.update(str(f.relative_to(PACKAGE)).encode())
                h.update(f.read_bytes())
        _SOURCE_HASHES[key] = h.hexdigest()
    return _SOURCE_HASHES[key]


def _hash_array(h, name: str, a) -> None:
    """Feed a named array (its dtype, shape and bytes) into the hash ``h``."""
    a = np.ascontiguousarray(a)
    h.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
    h.update(a.tobytes())


def content_key(parts: dict) -> str:
    """A hash of ``parts`` (str → number, string, bool, None, sequence or ndarray)."""
    h = hashlib.sha256()
    plain = {}
    for name in sorted(parts):
        value = parts[name]
        if isinstance(value, np.ndarray):
            _hash_array(h, name, value)
        else:
            plain[name] = value
    h.update(json.dumps(plain, sort_keys=True, default=repr).encode())
    return h.hexdigest()[:24]


def _checksum(arrays: dict) -> np.ndarray:
    h = hashlib.sha256()
    for name in sorted(arrays):
        _hash_array(h, name, arrays[name])
    return np.frombuffer(h.digest(), dtype=np.uint8).copy()


def _load(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    stored = arrays.pop(_CHECKSUM, None)
    if stored is None or not np.array_equal(stored, _checksum(arrays)):
        raise ValueError("checksum mismatch")
    return arrays


def save(path: Path, arrays: dict) -> Path:
    """Write ``arrays`` (str → ndarray) with their checksum to ``path``, atomically."""
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {k: np.asarray(v) for k, v in arrays.items()}
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f"{path.stem}.", suffix=".tmp.npz")
    os.close(fd)
    try:
        np.savez(tmp, **data, **{_CHECKSUM: _checksum(data)})
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def load_or_build(kind: str, parts: dict, build: Callable[[], dict], *, sources: tuple = ()) -> dict:
    """The arrays of the entry for (kind, parts, the source of ``sources``): loaded and verified
    if present, else ``build()`` (str → ndarray), saved and returned. A corrupt or unreadable
    entry is rebuilt with a warning naming its file; a cache directory that cannot be written
    only costs the rebuild next time (warned)."""
    key = content_key({**parts, "__sources__": source_hash(*sources) if sources else ""})
    path = cache_dir() / f"{kind}-{key}.npz"
    if path.exists():
        try:
            return _load(path)
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as exc:
            warnings.warn(f"{path}: corrupt cache entry ({type(exc).__name__}: {exc}); rebuilding it",
                          RuntimeWarning, stacklevel=2)
    with _progress.first_time(kind.replace("_", " "), path.parent):
        arrays = {k: np.asarray(v) for k, v in build().items()}
    try:
        save(path, arrays)
    except OSError as exc:
        warnings.warn(f"{path}: cannot write the cache ({exc}); the entry will be rebuilt next time",
                      RuntimeWarning, stacklevel=2)
    return arrays


__all__ = ["cache_dir", "content_key", "source_hash", "load_or_build", "save"]
