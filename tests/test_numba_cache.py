"""The numba cache of the package's kernels follows their source (`rail_env._numba_cache`,
issue #21): a change to any kernel module clears every cached kernel, since numba alone would
keep a caller compiled against an old callee of another module."""

from __future__ import annotations

from rail_env import _numba_cache as N


def _tree(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub" / "__pycache__").mkdir(parents=True)
    (pkg / "a.py").write_text("from numba import njit\n@njit(cache=True)\ndef f(x):\n    return x\n")
    (pkg / "sub" / "b.py").write_text("from numba import njit\n")
    (pkg / "plain.py").write_text("x = 1\n")
    return pkg


def _cached(pkg, names=("a.f-3.py311.nbi", "a.f-3.py311.1.nbc")):
    for n in names:
        (pkg / "sub" / "__pycache__" / n).write_bytes(b"x")


def test_a_changed_kernel_module_clears_every_cached_kernel(tmp_path):
    pkg = _tree(tmp_path)
    _cached(pkg)
    assert N.heal(pkg, [pkg])  # no stamp yet: cleared, stamped
    assert not list(pkg.rglob("*.nbi")) and not list(pkg.rglob("*.nbc"))
    _cached(pkg)
    assert not N.heal(pkg, [pkg])  # same source: the cache is kept
    assert len(list(pkg.rglob("*.nb*"))) == 2
    (pkg / "plain.py").write_text("x = 2\n")  # not a kernel module: kept
    assert not N.heal(pkg, [pkg])
    (pkg / "sub" / "b.py").write_text("from numba import njit  # changed\n")
    assert N.heal(pkg, [pkg]) and not list(pkg.rglob("*.nb*"))


def test_a_separate_numba_cache_dir_is_cleared_too(tmp_path):
    pkg = _tree(tmp_path)
    other = tmp_path / "numba_cache"
    (other / "deep").mkdir(parents=True)
    (other / "deep" / "k.nbi").write_bytes(b"x")
    assert N.heal(pkg, [pkg, other]) and not list(other.rglob("*.nbi"))
    assert (other / N.STAMP).exists()


def test_the_package_is_stamped_with_its_current_source():
    import rail_env  # noqa: F401  (heals on import)

    stamp = N.PACKAGE / "__pycache__" / N.STAMP
    assert stamp.read_text().strip() == N.kernel_source_hash()


def test_an_empty_cache_is_recognised_for_the_first_run_note(tmp_path):
    pkg = _tree(tmp_path)
    assert N.is_empty(pkg, [pkg])
    _cached(pkg)
    assert not N.is_empty(pkg, [pkg])
    assert N.heal(pkg, [pkg]) and N.is_empty(pkg, [pkg])  # cleared: the next run compiles


def test_this_module_is_not_a_kernel_module():
    """It names njit in its code; editing it must not clear the compiled kernels."""
    import hashlib

    assert N.kernel_source_hash() == N.kernel_source_hash()
    text = N.Path(N.__file__).read_bytes()
    assert b"njit" in text
    h = hashlib.sha256()
    for f in sorted(N.PACKAGE.rglob("*.py")):
        body = f.read_bytes()
        if b"njit" in body and f.name != "_numba_cache.py":
            h.update(str(f.relative_to(N.PACKAGE)).encode())
            h.update(body)
    assert h.hexdigest() == N.kernel_source_hash()


def test_a_numba_cache_dir_process_leaves_the_cache_beside_the_sources_alone(tmp_path):
    """A process with NUMBA_CACHE_DIR heals that cache only: the kernels beside the sources belong
    to other processes, which check them against their own stamp."""
    pkg = _tree(tmp_path)
    _cached(pkg)
    assert N.heal(pkg, [pkg])  # the package's own cache, stamped
    _cached(pkg)
    other = tmp_path / "numba_cache"
    other.mkdir()
    (other / "k.nbi").write_bytes(b"x")
    assert N.heal(pkg, [pkg, other]) and not list(other.rglob("*.nbi"))
    assert len(list(pkg.rglob("*.nbi"))) == 1 and not N.heal(pkg, [pkg])
