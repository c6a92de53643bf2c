"""Keep numba's on-disk cache of the package's kernels consistent with their source.

numba keys a cached function on its own source file only: when a kernel in one module changes,
a cached caller in another module keeps calling the old compiled version (its inlined or linked
copy), silently. So on import the package hashes the source of every module that defines
kernels, compares it with the stamp written beside the cache last time, and when they differ
removes the package's cached kernels (``*.nbi``, ``*.nbc``) before any is loaded: they are
recompiled on first use, all from the same source. An installed package whose source never
changes pays one hash of its kernel modules (a few ms) per process.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

PACKAGE = Path(__file__).parent
STAMP = "rail_env-kernels.sha256"


def _cache_roots(package: Path) -> list[Path]:
    """Where numba puts the package's cache: beside the sources, or under $NUMBA_CACHE_DIR."""
    roots = [package]
    env = os.environ.get("NUMBA_CACHE_DIR")
    if env:
        roots.append(Path(env))
    return roots


def kernel_source_hash(package: Path = PACKAGE) -> str:
    """SHA-256 of the package's modules that define numba kernels (path and text)."""
    h = hashlib.sha256()
    for f in sorted(package.rglob("*.py")):
        text = f.read_bytes()
        if b"njit" in text and f.resolve() != Path(__file__).resolve():  # not this module, which names it
            h.update(str(f.relative_to(package)).encode())
            h.update(text)
    return h.hexdigest()


def is_empty(package: Path = PACKAGE, roots: list[Path] | None = None) -> bool:
    """Whether no kernel of the package is cached yet (a first run, or just cleared by `heal`),
    in the cache numba uses: $NUMBA_CACHE_DIR when set, else beside the sources."""
    roots = _cache_roots(package) if roots is None else roots
    active = roots[-1]
    return not (active.exists() and next(active.rglob("*.nbi"), None) is not None)


def heal(package: Path = PACKAGE, roots: list[Path] | None = None) -> bool:
    """Clear the package's cached kernels in the cache this process uses ($NUMBA_CACHE_DIR when
    set, else beside the sources) if its kernel sources changed since that cache's stamp; returns
    whether it cleared. Never raises for a read-only or missing cache (numba then compiles)."""
    roots = _cache_roots(package) if roots is None else roots
    digest = kernel_source_hash(package)
    stamp = roots[-1] / "__pycache__" / STAMP if roots[-1] == package else roots[-1] / STAMP
    try:
        if stamp.exists() and stamp.read_text().strip() == digest:
            return False
        # only the cache this process uses: the one beside the sources keeps its own stamp and is
        # healed by a process that uses it (clearing it from a NUMBA_CACHE_DIR process would throw
        # away another setup's valid kernels)
        for pattern in ("*.nbi", "*.nbc"):
            for f in roots[-1].rglob(pattern):
                try:
                    f.unlink()
                except OSError:
                    pass
        stamp.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=stamp.parent, prefix=f".{STAMP}.")
        with os.fdopen(fd, "w") as fh:
            fh.write(digest)
        os.replace(tmp, stamp)
    except OSError:
        return False
    return True
