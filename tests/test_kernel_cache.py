"""The compiled kernels' cache: keyed on a hash of every kernel source, kernels only there.

numba's own cache checks only the source file of each function; a kernel whose callee or
constant in another file changed would load stale machine code. These tests check the
pieces that prevent it: which files are kernel sources, that the hash follows their contents
(and only theirs), that kernels live nowhere else and import only from kernel sources, that
each kernel's cache folder is named after the hash, and that old caches are pruned.
"""

from __future__ import annotations

import ast
import os
import time
from pathlib import Path

import pytest

from cdrr_pin import _jit
from cdrr_pin.allocation._kernels import exact as exact_kernels


def _tree(root: Path) -> None:
    for rel, text in {
        "_jit.py": "OPTIONS = 1\n",
        "a/_kernels.py": "X = 1\n",
        "b/_kernels/__init__.py": "",
        "b/_kernels/x.py": "Y = 2\n",
        "c/other.py": "Z = 3\n",
        "c/deep/_kernels.py": "W = 4\n",  # two levels down: not a kernel source
    }.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_kernel_sources_are_the_kernels_modules_and_packages(tmp_path: Path) -> None:
    _tree(tmp_path)
    found = [p.relative_to(tmp_path.resolve()).as_posix() for p in _jit.kernel_sources(tmp_path)]
    assert found == ["_jit.py", "a/_kernels.py", "b/_kernels/__init__.py", "b/_kernels/x.py"]


def test_the_hash_follows_kernel_sources_and_only_them(tmp_path: Path) -> None:
    _tree(tmp_path)
    first = _jit.source_hash(_jit.kernel_sources(tmp_path), tmp_path)
    (tmp_path / "c/other.py").write_text("Z = 30\n")  # not a kernel source
    assert _jit.source_hash(_jit.kernel_sources(tmp_path), tmp_path) == first
    (tmp_path / "b/_kernels/x.py").write_text("Y = 3\n")  # a callee's module changes
    changed = _jit.source_hash(_jit.kernel_sources(tmp_path), tmp_path)
    assert changed != first and len(changed) == 16
    (tmp_path / "a/_kernels2.py").write_text("")  # ignored; a new kernels module counts
    (tmp_path / "d/_kernels").mkdir(parents=True)
    (tmp_path / "d/_kernels/new.py").write_text("")
    assert _jit.source_hash(_jit.kernel_sources(tmp_path), tmp_path) != changed


def test_every_kernel_source_imports_only_kernel_sources() -> None:
    """Constants and callees compiled into a kernel must come from files the hash covers."""
    sources = set(_jit.kernel_sources())
    assert len(sources) >= 8
    package = _jit.PACKAGE_DIR
    for path in sources:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("cdrr_pin"):
                module = node.module or ""
                rel = Path(*module.split(".")[1:])
                candidates = {package / rel.with_suffix(".py"), package / rel / "__init__.py"}
                assert candidates & sources, f"{path.name} imports {module}, not a kernel source"
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    assert not alias.name.startswith("cdrr_pin"), f"{path.name}: {alias.name}"


def test_a_kernel_outside_the_kernel_sources_is_refused() -> None:
    def stray(x: float) -> float:
        return x

    with pytest.raises(ImportError, match="not a kernel source: kernels live in modules"):
        _jit.kernel(stray)


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="no dispatcher")
def test_a_kernels_cache_folder_is_named_after_the_hash() -> None:
    folder = _jit.cache_dir(exact_kernels.exact_into)
    assert folder is not None
    assert Path(folder).name == f"numba-{_jit.kernel_source_hash()}"
    assert _jit.kernel_source_hash() == _jit.source_hash(_jit.kernel_sources())


def test_old_caches_are_pruned_to_the_most_recent(tmp_path: Path) -> None:
    now = time.time()
    names = [f"numba-{c * 16}" for c in "0abcd"]  # numba-<16 hex digits>, newest first
    for age, name in enumerate(names):
        (tmp_path / name).mkdir()
        (tmp_path / name / "kernels.py1.nbi").write_bytes(b"index")
        (tmp_path / name / "kernels.py1.0.nbc").write_bytes(b"data")
        os.utime(tmp_path / name, (now - 100 * age, now - 100 * age))
    (tmp_path / "unrelated").mkdir()
    (tmp_path / "numba-old").mkdir()  # not a hash: not one of ours
    os.utime(tmp_path / "numba-old", (now - 1000, now - 1000))
    _jit._prune(tmp_path, tmp_path / names[0])
    left = sorted(p.name for p in tmp_path.iterdir())
    # the current one and the KEEP_CACHES - 1 most recent others
    assert left == sorted([*names[:3], "unrelated", "numba-old"])
    assert _jit.KEEP_CACHES == 3


def test_pruning_never_removes_a_file_numba_did_not_write(tmp_path: Path) -> None:
    now = time.time()
    names = [f"numba-{c * 16}" for c in "01234"]
    for age, name in enumerate(names):
        (tmp_path / name).mkdir()
        os.utime(tmp_path / name, (now - 100 * age, now - 100 * age))
    mine = tmp_path / names[-1] / "notes.txt"  # a user's file in an old cache folder
    mine.write_text("keep")
    os.utime(tmp_path / names[-1], (now - 400, now - 400))
    _jit._prune(tmp_path, tmp_path / names[0])
    assert mine.read_text() == "keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([*names[:3], names[-1]])


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="no dispatcher")
def test_an_installed_copy_is_cached_outside_its_folder(monkeypatch, tmp_path: Path) -> None:
    """Never in site-packages: pip uninstall would leave the cache folders, and a cdrr_pin
    folder holding only them is imported as an empty namespace package."""
    from numba.core.caching import _CacheLocator

    from cdrr_pin._jit import KernelCache

    fn = exact_kernels.exact_into.py_func
    source = Path(fn.__code__.co_filename).resolve()
    monkeypatch.setattr(_jit._numba_config, "CACHE_DIR", "")  # no NUMBA_CACHE_DIR
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))  # numba's per-user cache (Linux)
    # this test runs on a checkout or on an installed copy: both cases are set here (the
    # folder is only named, not created, for the checkout)
    monkeypatch.setattr(_jit, "_installed_dirs", lambda: ())  # a checkout: nothing installed
    assert _jit._InTreeLocator._root_for(str(source)) == source.parent / "__pycache__"
    monkeypatch.setattr(_jit, "_installed_dirs", lambda: (_jit.PACKAGE_DIR.parent,))
    assert _jit._InTreeLocator._root_for(str(source)) is None
    installed = Path(KernelCache(fn).cache_path)
    assert installed.name == f"numba-{_jit.kernel_source_hash()}"
    assert installed.is_relative_to(tmp_path) and not installed.is_relative_to(source.parent)
    assert installed.parent.name == Path(_CacheLocator.get_suitable_cache_subpath(str(source))).name


def test_a_copy_installed_anywhere_is_known_by_its_dist_info(monkeypatch, tmp_path: Path) -> None:
    """pip install --target DIR (or --prefix, or a system dist-packages seen from a venv) puts
    the package outside every site-packages folder Python reports; the installer's .dist-info
    beside it says it is an installed copy, which a checkout never has."""
    target = tmp_path / "target"
    package = target / "cdrr_pin"
    source = package / "allocation" / "_kernels" / "exact.py"
    source.parent.mkdir(parents=True)
    source.write_text("")
    monkeypatch.setattr(_jit, "PACKAGE_DIR", package)
    assert target.resolve() not in _jit._installed_dirs()  # a checkout: beside the sources
    assert _jit._InTreeLocator._root_for(str(source)) == source.parent / "__pycache__"
    (target / "cdrr_pin-0.1.0.dist-info").mkdir()  # what pip install --target DIR writes
    assert target.resolve() in _jit._installed_dirs()
    assert _jit._InTreeLocator._root_for(str(source)) is None  # numba's per-user folder
    (tmp_path / "checkout").mkdir()  # a dist-info of another folder's package does not count
    (tmp_path / "checkout" / "other-1.0.dist-info").mkdir()
    assert (tmp_path / "checkout").resolve() not in _jit._installed_dirs(
        tmp_path / "checkout" / "cdrr_pin"
    )


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="no dispatcher")
def test_a_save_waits_for_the_folder_lock(monkeypatch, tmp_path: Path) -> None:
    """Two processes saving two signatures of one kernel at once could give both the same
    data file: a save holds the cache folder's lock (here held by the test first)."""
    import fcntl
    import threading

    from numba.core.caching import FunctionCache

    from cdrr_pin._jit import SAVE_LOCK, KernelCache

    monkeypatch.setattr(_jit._numba_config, "CACHE_DIR", str(tmp_path))
    cache = KernelCache(exact_kernels.exact_into.py_func)
    saved = threading.Event()
    monkeypatch.setattr(FunctionCache, "save_overload", lambda self, sig, data: saved.set())
    with open(Path(cache.cache_path) / SAVE_LOCK, "a") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        saver = threading.Thread(target=cache.save_overload, args=(None, None))
        saver.start()
        assert not saved.wait(0.5)  # blocked behind the lock
    saver.join(10.0)
    assert saved.is_set()
    _jit._remove_cache_dir(Path(cache.cache_path))  # the lock file is the cache's own
    assert not Path(cache.cache_path).exists()


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="no dispatcher")
def test_a_kernel_numba_cannot_cache_warns_and_runs(tmp_path: Path) -> None:
    """Under NUMBA_OPT=0 (numba's own setting, for debugging) a kernel calling another one has
    dynamic globals, and numba refuses to cache it with a warning naming its source file and
    line: the cache gives both, instead of failing with an AttributeError inside numba."""
    import subprocess
    import sys

    program = (
        "import numpy as np\n"
        "from cdrr_pin.allocation._kernels import interval\n"
        "xi = np.array([3.0, -4.0])\n"
        "interval._sign_and_normalise(xi)\n"  # calls norm (another kernel)
        "print(repr(xi.tolist()))\n"
    )
    env = {**os.environ, "NUMBA_OPT": "0", "NUMBA_CACHE_DIR": str(tmp_path)}
    done = subprocess.run(
        [sys.executable, "-W", "always", "-c", program],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    # signed so that its sum is >= 0, of unit norm
    assert ast.literal_eval(done.stdout.strip()) == pytest.approx([-0.6, 0.8], abs=1e-15)
    assert 'Cannot cache compiled function "_sign_and_normalise"' in done.stderr
    assert "interval.py" in done.stderr  # the warning names the kernel's source file
