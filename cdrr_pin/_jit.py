"""Compiled kernels for the simulation's hot path: numba's ``njit`` with the project's defaults.

The loop's numerics on 3- and 4-vectors (cable wrenches, the allocation, the OSQP
certificate, the controllers' arithmetic, the RK4 stage combinations) cost far more in numpy
calls than in arithmetic: each numpy call on a tiny array costs ≈ 0.3-1 µs, a compiled kernel
does the whole block in one call of about the same price. The Pinocchio calls stay as they
are. The tests check every kernel against an independent computation (numpy structure matrix,
SVD null space, numpy certificate, textbook RK4, the controllers' equations written out).

Where kernels live: only in the package's *kernel sources* (:func:`kernel_sources`): modules
named ``_kernels.py`` and the modules of packages named ``_kernels``, one or two levels below
``cdrr_pin``. A kernel may call other kernels and read module constants, and it may import
them only from other kernel sources (a test checks it), so that the kernel sources hold
everything compiled code depends on.

The cache:

- compiled on first use after installation, cached on disk, then loaded from there in a
  fraction of a second by every process. :func:`cdrr_pin.sim.loop.warm_up` compiles them
  before a timed run or a pool of workers.
- numba's own cache is keyed on the source file of each function only: a kernel whose callee
  or constant in *another* file changed would load stale machine code. Here the cache
  directory of every kernel is ``numba-<hash>``, with ``<hash>`` a hash of all the kernel
  sources (:func:`kernel_source_hash`), so any change to any of them starts a fresh cache.
  The directory is under ``NUMBA_CACHE_DIR`` when that is set; else ``__pycache__/numba-<hash>``
  beside the source file in a source checkout or an editable install; else (an installed
  copy, whose folder belongs to the installer, or a read-only tree) in numba's per-user cache
  (``~/.cache/numba`` on Linux), in a folder named after the source folder's path. The caches
  of the last :data:`KEEP_CACHES` source versions are kept (switching branches back and forth
  does not recompile), older ones are removed.
- with no writable cache directory at all, the kernels are compiled in every process, and one
  warning says how to give them a cache.
- ``error_model="numpy"``: a division by zero gives inf/NaN as in numpy instead of raising;
  every kernel guards its divisions (rank and length checks) before they can happen.
- no ``fastmath``: the same IEEE arithmetic as the Python code it replaces.
- Set ``NUMBA_DISABLE_JIT=1`` to run the kernels as plain Python (debugging, coverage). Under
  ``NUMBA_OPT=0`` a kernel calling another one has dynamic globals: numba compiles it in every
  process and warns that it cannot cache it.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import re
import stat
import sys
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, ClassVar, TypeVar, cast

import numba
from numba.core import config as _numba_config
from numba.core.caching import (
    CompileResultCacheImpl,
    FunctionCache,
    _CacheLocator,
)

F = TypeVar("F", bound=Callable[..., Any])

PACKAGE_DIR = Path(__file__).resolve().parent
"""The ``cdrr_pin`` package folder."""

KEEP_CACHES = 3
"""Cache directories (``numba-<hash>``) kept per source folder: the current one and the two
most recently used before it."""

_uncached: list[str] = []


def kernel_sources(package_dir: Path = PACKAGE_DIR) -> tuple[Path, ...]:
    """The files that may hold kernels, sorted by path: every ``_kernels.py`` and every module
    of a ``_kernels`` package, in ``package_dir`` or one level below it, and ``_jit.py`` (the
    compile options)."""
    found = {
        *package_dir.glob("_jit.py"),
        *package_dir.glob("_kernels.py"),
        *package_dir.glob("*/_kernels.py"),
        *package_dir.glob("_kernels/*.py"),
        *package_dir.glob("*/_kernels/*.py"),
    }
    return tuple(sorted(p.resolve() for p in found))


def source_hash(paths: tuple[Path, ...], package_dir: Path = PACKAGE_DIR) -> str:
    """Hex digest (16 characters) of files by path (relative to ``package_dir``) and content."""
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.relative_to(package_dir.resolve()).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


@functools.cache
def _package_kernel_sources() -> frozenset[Path]:
    return frozenset(kernel_sources())


@functools.cache
def kernel_source_hash() -> str:
    """:func:`source_hash` of the package's :func:`kernel_sources`: the name of the cache
    directory (see the module docstring). Computed once per process."""
    return source_hash(kernel_sources())


class _HashedLocator(_CacheLocator):
    """numba cache locator: ``<root>/numba-<hash of the kernel sources>``."""

    _pruned: ClassVar[set[str]] = set()  # roots whose older caches this process has pruned

    def __init__(self, py_func: Any, root: Path) -> None:
        # numba's warning "Cannot cache compiled function ..." (a kernel with dynamic globals,
        # e.g. under NUMBA_OPT=0) names the source file and line: both must be here
        self._py_file = py_func.__code__.co_filename
        self._lineno = py_func.__code__.co_firstlineno
        self._root = root
        self._path = root / f"numba-{kernel_source_hash()}"

    def get_cache_path(self) -> str:
        return str(self._path)

    def get_source_stamp(self) -> str:
        return kernel_source_hash()

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    def ensure_cache_path(self) -> None:
        super().ensure_cache_path()
        key = str(self._root)
        if key not in _HashedLocator._pruned:
            _HashedLocator._pruned.add(key)
            _prune(self._root, self._path)

    @classmethod
    def _root_for(cls, py_file: str) -> Path | None:
        raise NotImplementedError

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> _HashedLocator | None:
        root = cls._root_for(py_file)
        if root is None:
            return None
        self = cls(py_func, root)
        try:
            self.ensure_cache_path()
        except OSError:  # not creatable or not writable: the next locator
            return None
        return self


class _UserDirLocator(_HashedLocator):
    """Under ``NUMBA_CACHE_DIR`` when the user set it (as numba's own cache does)."""

    user_dir = ""  # the NUMBA_CACHE_DIR it was made under (for cache_environment)

    def __init__(self, py_func: Any, root: Path) -> None:
        super().__init__(py_func, root)
        self.user_dir = str(getattr(_numba_config, "CACHE_DIR", ""))

    @classmethod
    def _root_for(cls, py_file: str) -> Path | None:
        user_dir = getattr(_numba_config, "CACHE_DIR", "")
        if not user_dir:
            return None
        return Path(user_dir) / cls.get_suitable_cache_subpath(py_file)


def _installed_dirs(package_dir: Path | None = None) -> tuple[Path, ...]:
    """The folders installers own: the environment's, the system's and the user's
    site-packages, and the folder holding ``package_dir`` (this package) when an installer put
    it there, wherever that is (``pip install --target``, ``--prefix``, a system dist-packages
    seen from a virtual environment): an installer writes the package's ``.dist-info`` beside
    it, which a checkout or an editable install does not have."""
    import site
    import sysconfig

    package_dir = PACKAGE_DIR if package_dir is None else package_dir
    found = {sysconfig.get_paths().get(k) for k in ("purelib", "platlib")}
    for getter in ("getusersitepackages", "getsitepackages"):
        try:
            listed = getattr(site, getter)()
        except AttributeError:  # a virtualenv's old site.py
            continue
        found.update([listed] if isinstance(listed, str) else listed)
    parent = package_dir.parent
    if any(parent.glob(package_dir.name + "-*.dist-info")):
        found.add(str(parent))
    return tuple(Path(p).resolve() for p in found if p)


class _InTreeLocator(_HashedLocator):
    """In ``__pycache__`` beside the source file: a source checkout or an editable install,
    never an installed copy (``pip uninstall`` would leave the cache folders behind, and a
    ``cdrr_pin`` folder holding only them is imported as an empty namespace package that hides
    a later editable install)."""

    @classmethod
    def _root_for(cls, py_file: str) -> Path | None:
        source = Path(py_file).resolve()
        if any(source.is_relative_to(d) for d in _installed_dirs()):
            return None
        return source.parent / "__pycache__"


class _UserWideLocator(_HashedLocator):
    """In numba's per-user cache folder (an installed copy, or a read-only source tree)."""

    @classmethod
    def _root_for(cls, py_file: str) -> Path | None:
        from numba.misc.appdirs import AppDirs

        base = AppDirs(appname="numba", appauthor=False).user_cache_dir
        return Path(base) / cls.get_suitable_cache_subpath(py_file)


class _KernelCacheImpl(CompileResultCacheImpl):
    _locator_classes = [  # noqa: RUF012 (numba reads this class attribute)
        _UserDirLocator,
        _InTreeLocator,
        _UserWideLocator,
    ]


COMPILING_NOTICE = "cdrr-pin: compiling kernels, first run only (they are cached afterwards)"
"""Printed once per process on a terminal when a kernel is not in the cache (and compiles)."""

_noticed: list[bool] = []


def notice_compiling() -> None:
    """Say once, on a terminal, that the kernels compile (a cache miss: seconds, not ms)."""
    if _noticed:
        return
    _noticed.append(True)
    stream = sys.stderr
    if getattr(stream, "isatty", lambda: False)():
        print(COMPILING_NOTICE, file=stream, flush=True)


class KernelCache(FunctionCache):
    """numba's function cache, in the directory keyed on the kernel sources' hash."""

    _impl_class = _KernelCacheImpl

    def load_overload(self, sig: Any, target_context: Any) -> Any:
        """The cached machine code for ``sig``; on a miss (numba compiles next), the notice."""
        found = super().load_overload(sig, target_context)
        if found is None:
            notice_compiling()
        return found

    def save_overload(self, sig: Any, data: Any) -> None:
        """numba's save, under an exclusive lock on the cache folder (:data:`SAVE_LOCK`).

        numba reads a kernel's index, names a new data file after the number of entries and
        writes the index back: two processes saving two signatures of one kernel at once (the
        background compile and this one) could both take the same name, and the index would
        then point one signature at the other's machine code.
        """
        with _locked(Path(self.cache_path) / SAVE_LOCK):
            super().save_overload(sig, data)


SAVE_LOCK = "save.lock"
"""The lock file of a cache folder: held while a kernel's index and data are written."""


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    """An exclusive ``flock`` on ``path`` for the block (none where there is no ``fcntl``, or
    when the file cannot be opened: numba's own save then runs unguarded, as without us)."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


_CACHE_DIR = re.compile(r"^numba-[0-9a-f]{16}$")
_CACHE_FILE = re.compile(r"^(?:.+\.(?:nbi|nbc)(?:\.tmp\.[0-9a-f]{16})?|save\.lock)$")


def _remove_cache_dir(path: Path) -> None:
    """Remove one ``numba-<hash>`` cache folder if it holds only numba's cache files (index
    ``.nbi``, data ``.nbc`` and their temporary files) and :data:`SAVE_LOCK`: nothing
    recursive, no other file."""
    try:
        entries = list(path.iterdir())
        if not all(_CACHE_FILE.match(e.name) and stat.S_ISREG(e.lstat().st_mode) for e in entries):
            return
        for e in entries:
            e.unlink()
        path.rmdir()
    except OSError:
        return


def _prune(root: Path, current: Path) -> None:
    """Remove the ``numba-<hash>`` caches of ``root`` beyond the :data:`KEEP_CACHES` most
    recent (best effort: a folder another process is using may stay; one that holds anything
    but numba's cache files is never touched)."""
    try:
        others = [
            p
            for p in root.iterdir()
            if _CACHE_DIR.match(p.name) and p.is_dir() and not p.is_symlink() and p != current
        ]
        others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
    except OSError:
        return
    for old in others[KEEP_CACHES - 1 :]:
        _remove_cache_dir(old)


def _check_source(fn: Callable[..., Any]) -> None:
    """Kernels live in the kernel sources only (their hash keys the cache)."""
    path = Path(fn.__code__.co_filename).resolve()
    if path not in _package_kernel_sources():
        raise ImportError(
            f"kernel {fn.__qualname__} is defined in {path}, which is not a kernel source: "
            "kernels live in modules named _kernels.py or in a _kernels package (one or two "
            "levels below cdrr_pin), whose hash keys the compiled-code cache"
        )


def kernel(fn: F) -> F:
    """Compile ``fn`` lazily with numba (cached, no fastmath: the same IEEE arithmetic).

    Raises:
        ImportError: ``fn`` is not defined in a kernel source (see :func:`kernel_sources`).
    """
    _check_source(fn)
    dispatcher = numba.njit(cache=False, nogil=True, error_model="numpy")(fn)
    if not hasattr(dispatcher, "py_func"):  # NUMBA_DISABLE_JIT=1: a plain Python function
        return cast(F, dispatcher)
    try:
        cast(Any, dispatcher)._cache = KernelCache(fn)  # what Dispatcher.enable_caching does
    except RuntimeError as exc:  # "cannot cache function ...: no locator available"
        if not _uncached:
            warnings.warn(
                f"numba cannot cache cdrr_pin's compiled kernels ({exc}); they are compiled "
                "in every process. Set NUMBA_CACHE_DIR to a writable folder.",
                RuntimeWarning,
                stacklevel=2,
            )
        _uncached.append(fn.__qualname__)
    return cast(F, dispatcher)


def is_cached(fn: Any, *example: Any) -> bool:
    """Whether kernel ``fn``'s machine code for the argument types of ``example`` is compiled in
    this process or in its cache on disk (read from the cache's index only: nothing loaded).
    False for a kernel without a cache; True with ``NUMBA_DISABLE_JIT=1`` (nothing compiles)."""
    if not hasattr(fn, "py_func"):
        return True
    sig = tuple(numba.typeof(a) for a in example)
    if sig in fn.overloads:
        return True
    cache = getattr(fn, "_cache", None)
    if not isinstance(cache, KernelCache):
        return False
    try:  # numba's private cache API: if it changes, say not cached (numba then compiles)
        key = cache._index_key(sig, fn.targetctx.codegen())
        return key in cache._cache_file._load_index()
    except Exception:  # an unreadable index: numba would compile, so say not cached
        return False


def cache_dir(fn: Any) -> str | None:
    """The folder where kernel ``fn`` is cached (None when it is not cached)."""
    cache = getattr(fn, "_cache", None)
    return cache.cache_path if isinstance(cache, KernelCache) else None


def cache_environment(fn: Any) -> dict[str, str]:
    """This process's environment, with ``NUMBA_CACHE_DIR`` as it was when kernel ``fn``'s
    cache folder was chosen: another process started with it (the background compile) caches
    ``fn`` where this one looks for it, also when ``NUMBA_CACHE_DIR`` was set, changed or
    removed since (numba rereads it at each compile; the folder of an imported kernel stays)."""
    env = dict(os.environ)
    cache = getattr(fn, "_cache", None)
    locator = getattr(getattr(cache, "_impl", None), "locator", None)
    if isinstance(locator, _UserDirLocator):
        env["NUMBA_CACHE_DIR"] = locator.user_dir
    elif isinstance(locator, _HashedLocator):
        env.pop("NUMBA_CACHE_DIR", None)
    return env


def compiled_for(fn: F, *example: Any) -> F:
    """``fn``'s machine code for the argument types of ``example``, without numba's dispatch.

    A numba kernel called through its dispatcher resolves the type of every argument on every
    call: about 0.15 µs plus 0.05 µs per array, which on the loop's tiny arrays costs more than
    the arithmetic. The simulation loop calls about ten kernels per step, always with the same
    array objects (its own records and work arrays), so it resolves the types once, here, and
    calls the compiled code directly.

    The returned function does **not** check its arguments: an array of another dtype, number
    of dimensions or layout than the example's is read as if it had the example's (wrong
    numbers, not an error). Use it only where the caller owns the arrays, or after checking
    dtype, shape and contiguity. The example arguments are only typed, not passed to ``fn``.
    With ``NUMBA_DISABLE_JIT=1`` (no dispatcher) ``fn`` itself is returned.
    """
    compile_ = getattr(fn, "compile", None)
    if compile_ is None:  # NUMBA_DISABLE_JIT=1: a plain Python function
        return fn
    return cast(F, compile_(tuple(numba.typeof(a) for a in example)))


if os.environ.get("NUMBA_CACHE_LOCATOR_CLASSES"):  # pragma: no cover
    warnings.warn(
        "NUMBA_CACHE_LOCATOR_CLASSES is set: numba uses those locators for cdrr_pin's kernels "
        "too, and their cache no longer follows changes of the kernel sources",
        RuntimeWarning,
        stacklevel=1,
    )
