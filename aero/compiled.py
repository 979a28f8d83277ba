"""How the project's kernels are compiled: numba, one signature each, one per-user cache.

The compiled kernels (:mod:`aero.strip_kernel`, :mod:`lateral.mode_kernel`,
:mod:`studies.simulation.kernel`) are decorated with :func:`compile_kernel`. Where numba
cannot be imported (:data:`HAVE_NUMBA` False) it returns the plain Python function, which
the callers then do not use (each has its numpy route with the same numbers).

Signatures
----------
A kernel given its signatures is compiled for those only, when its module is imported:
an argument of another type is a ``TypeError`` (not a second compilation, which is what
numba does by default for, e.g., a block of a matrix against a whole array: each
compilation of the lattice kernel costs about 2 s of CPU). Arrays a kernel only reads are
declared read-only C arrays (a writable array is accepted for them too), arrays it writes
C arrays (whole arrays: a kernel that fills a block writes it at an offset).

The cache
---------
Compiled code is kept on disk, so that it is compiled once per machine and user, not once
per process: in ``$NUMBA_CACHE_DIR`` if that is set (numba's own rule), else in
:func:`cache_folder` (``~/.cache/windshear/numba`` on Linux, ``~/Library/Caches/windshear/
numba`` on macOS, ``%LOCALAPPDATA%\\windshear\\Cache\\numba`` on Windows), one folder per
module; never beside the installed sources or in the working directory. An entry is keyed by
the SHA-256 of its module's source and of every module of :data:`KERNEL_MODULES`, numba's
version, the Python version and the CPU, so a new install of the same release (another
virtual environment) reuses it, and an edit of any kernel compiles every kernel again: a
kernel carries the kernels it calls compiled into it, from other modules too (the
path-stability loops carried the simulation's rigid-body derivative until issue 25 put
their batch beside it), and numba, which keys an entry on its own module's file alone,
would load such a caller stale after its callee changed. The folder may be
deleted at any time: the kernels are compiled again on their next use (about 3 s of CPU for
the lattice kernel, 5 s for the simulation's). Where no cache folder can be made, the
kernels are compiled in every process that uses them (slower, the same numbers).
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

try:  # optional: the compiled paths
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised where numba is absent
    numba = None
    HAVE_NUMBA = False

#: The application name of the per-user cache folder.
APP_NAME = "windshear"
#: Every module of the packages that compiles kernels (paths relative to the folder that
#: holds the packages): a cache entry is keyed on all their sources (module docstring).
#: ``tests/aero/test_compiled.py`` checks the list against the modules that use
#: :func:`compile_kernel`.
KERNEL_MODULES: tuple[str, ...] = (
    "aero/strip_kernel.py",
    "lateral/mode_kernel.py",
    "studies/simulation/kernel.py",
)
#: The folder that holds the packages (``aero``, ``lateral``, ``studies``).
_PACKAGES_ROOT = Path(__file__).resolve().parents[1]


def cache_folder() -> Path:
    """The per-user folder of the compiled kernels when ``NUMBA_CACHE_DIR`` is not set.

    ``$XDG_CACHE_HOME/windshear/numba`` (default ``~/.cache/windshear/numba``) on Linux and
    other POSIX systems, ``~/Library/Caches/windshear/numba`` on macOS,
    ``%LOCALAPPDATA%\\windshear\\Cache\\numba`` on Windows. It may be deleted at any time.
    """
    import sys

    if sys.platform == "win32":
        root = Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
        return root / APP_NAME / "Cache" / "numba"
    if sys.platform == "darwin":
        return Path.home() / "Library" / "Caches" / APP_NAME / "numba"
    xdg = os.environ.get("XDG_CACHE_HOME")
    root = Path(xdg) if xdg and os.path.isabs(xdg) else Path.home() / ".cache"
    return root / APP_NAME / "numba"


def compile_kernel(*signatures, **options):
    """Decorator: the function as a numba dispatcher (``nopython``, ``nogil``), with the
    project's on-disk cache.

    Parameters
    ----------
    *signatures : numba signatures, optional
        The kernel's only signatures: :func:`prepare` compiles it for these (or loads them
        from the cache) and for no other (see the module docstring). None: compiled for the
        argument types of each new call, at the call (numba's default).
    **options
        numba options (e.g. ``error_model="numpy"``); no fast-math is ever set here.

    Returns
    -------
    callable
        A numba dispatcher, or the function itself where numba is absent.
    """

    def decorate(fn):
        if not HAVE_NUMBA:  # pragma: no cover
            return fn
        dispatcher = numba.njit(nogil=True, **options)(fn)
        _attach_cache(dispatcher)
        if signatures:
            _DECLARED[dispatcher] = tuple(signatures)
        return dispatcher

    return decorate


def prepare(*kernels, compile: bool = True) -> bool:
    """Make kernels of :func:`compile_kernel` with signatures ready for their signatures.

    Each signature is loaded from the on-disk cache if it is there, else compiled (and
    saved) if ``compile``; then the kernel accepts no other signature (an argument of
    another type is a ``TypeError``). A kernel already prepared costs nothing.

    Parameters
    ----------
    *kernels : dispatchers of :func:`compile_kernel` (given signatures)
    compile : bool
        False: load from the cache only, compile nothing (a kernel not found there is left
        as it was).

    Returns
    -------
    bool
        True if every kernel is ready (False without numba).
    """
    if not HAVE_NUMBA:  # pragma: no cover
        return False
    ready = True
    for kernel in kernels:
        sigs = _DECLARED.get(kernel)
        if sigs is None:
            continue  # prepared (or compiled per call)
        probe = getattr(kernel._cache, "probe", None)  # (None: no cache folder, NullCache)
        if not compile and (probe is None or not all(probe(s, kernel.targetctx) for s in sigs)):
            ready = False
            continue
        for sig in sigs:
            kernel.compile(sig)  # (the cache entry just probed, or a compilation)
        kernel.disable_compile()
        del _DECLARED[kernel]
    return ready


#: Kernels given signatures and not yet prepared, with their signatures.
_DECLARED: dict = {}


def _attach_cache(dispatcher) -> None:
    """Give ``dispatcher`` the project's on-disk cache (:func:`_cache_class`), or none."""
    cache_class = _cache_class()
    try:
        dispatcher._cache = cache_class(dispatcher.py_func)
    except RuntimeError:  # no writable folder: compiled in each process (numba's message)
        pass


@functools.cache
def _source_hash(path: str, mtime_ns: int, size: int) -> str:
    """SHA-256 of a source file (memoised per path, modification time and size)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def source_stamp(py_file) -> str:
    """The key of a kernel's cache entries: SHA-256 over the source of its module
    ``py_file`` and of every module of :data:`KERNEL_MODULES` (a missing one counts as
    empty)."""
    h = hashlib.sha256()
    for path in (Path(py_file), *(_PACKAGES_ROOT / m for m in KERNEL_MODULES)):
        try:
            st = os.stat(path)
        except OSError:
            h.update(b"-")
            continue
        h.update(_source_hash(str(path), st.st_mtime_ns, st.st_size).encode())
    return h.hexdigest()


@functools.cache
def _cache_class():
    """numba's function cache with the project's locators: ``$NUMBA_CACHE_DIR`` first
    (numba's rule), then :func:`cache_folder`; an entry is valid for
    :func:`source_stamp` (the sources of its module and of every kernel module, not their
    paths or time stamps: a new install of the same source reuses it). Built once, on
    first use (numba imported)."""
    from numba.core import caching

    class ProjectUserLocator(caching.UserProvidedCacheLocator):
        """numba's ``$NUMBA_CACHE_DIR`` locator, keyed by :func:`source_stamp`."""

        def get_source_stamp(self):
            return source_stamp(self._py_file)

    class ProjectLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        """Cache files of a module in ``cache_folder() / module name``."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            self._cache_path = str(cache_folder() / py_func.__module__)

        def get_cache_path(self):
            return self._cache_path

        def get_source_stamp(self):
            return source_stamp(self._py_file)

    class ProjectImpl(caching.CompileResultCacheImpl):
        _locator_classes = [ProjectUserLocator, ProjectLocator]

    class ProjectCache(caching.FunctionCache):
        """numba's function cache; :meth:`probe` loads an entry without compiling, and
        keeps it for the compilation that follows (loaded once)."""

        _impl_class = ProjectImpl
        _probed = None

        def probe(self, sig, target_context) -> bool:
            cres = super().load_overload(sig, target_context)
            self._probed = None if cres is None else (sig, cres)
            return cres is not None

        def load_overload(self, sig, target_context):
            if self._probed is not None and self._probed[0] == sig:
                cres, self._probed = self._probed[1], None
                return cres
            return super().load_overload(sig, target_context)

    return ProjectCache
