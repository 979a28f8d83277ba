"""The compiled kernels' cache (aero.compiled): where it is, what it is keyed by, and the
one-signature contract; the rule that compiles the lattice kernel only where it pays.

The cache tests run a small kernel of their own in fresh processes (numba compiles it in
about a second), with ``HOME``/``XDG_CACHE_HOME``/``NUMBA_CACHE_DIR`` pointed at folders of
the test, so that the user's own cache is never read or written here.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from aero import compiled, influence

needs_numba = pytest.mark.skipif(
    importlib.util.find_spec("numba") is None, reason="numba absent: nothing is compiled"
)

#: A kernel module of the test: one declared signature (a read-only input, a written output).
_KERNEL = """
from numba import types
from aero.compiled import compile_kernel

RO = types.Array(types.float64, 1, "C", readonly=True)
OUT = types.Array(types.float64, 1, "C")


@compile_kernel((RO, OUT))
def twice(x, out):
    for i in range(x.shape[0]):
        out[i] = 2.0 * x[i]


KERNELS = (twice,)
"""

#: Run in the kernel's folder: prepare (compile or load), report whether it was cached.
_RUN = """
import json, sys
import numpy as np
from aero.compiled import prepare
import tinykernel as k
cached = prepare(*k.KERNELS, compile=False)
prepare(*k.KERNELS)
out = np.empty(3)
k.twice(np.arange(3.0), out)
print(json.dumps({"cached": cached, "out": out.tolist(), "path": k.twice._cache.cache_path}))
"""


def _run(folder: Path, env: dict) -> dict:
    """The kernel of ``folder`` run in a fresh process, from the folder ``cwd`` beside it."""
    import json

    root = Path(__file__).resolve().parents[2]
    env = dict(env, PYTHONPATH=os.pathsep.join([str(folder), str(root)]))
    cwd = folder.parent / "cwd"
    cwd.mkdir(exist_ok=True)
    done = subprocess.run(
        [sys.executable, "-c", _RUN],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def _install(folder: Path, source: str = _KERNEL) -> Path:
    folder.mkdir(parents=True)
    (folder / "tinykernel.py").write_text(source)
    return folder


def _env(tmp_path: Path, **extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    env["HOME"] = str(tmp_path / "home")
    return dict(env, **extra)


def _files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.suffix in (".nbi", ".nbc"))


def test_cache_folder_is_per_user(monkeypatch, tmp_path):
    monkeypatch.setattr(sys, "platform", "linux")
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    assert compiled.cache_folder() == tmp_path / ".cache" / "windshear" / "numba"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert compiled.cache_folder() == tmp_path / "xdg" / "windshear" / "numba"
    # a relative XDG_CACHE_HOME is invalid by the XDG specification: ignored, never the CWD
    monkeypatch.setenv("XDG_CACHE_HOME", "relative")
    assert compiled.cache_folder() == tmp_path / ".cache" / "windshear" / "numba"
    monkeypatch.setattr(sys, "platform", "darwin")
    assert compiled.cache_folder() == tmp_path / "Library" / "Caches" / "windshear" / "numba"


@needs_numba
@pytest.mark.slow
def test_the_cache_is_in_the_user_folder_keyed_by_source_not_path(tmp_path):
    env = _env(tmp_path, XDG_CACHE_HOME=str(tmp_path / "xdg"))
    first = _install(tmp_path / "install-1")
    run = _run(first, env)
    assert run == {
        "cached": False,
        "out": [0.0, 2.0, 4.0],
        "path": str(tmp_path / "xdg" / "windshear" / "numba" / "tinykernel"),
    }
    cached = _files(tmp_path / "xdg" / "windshear" / "numba" / "tinykernel")
    assert [n.split(".")[-1] for n in cached] == ["nbc", "nbi"], cached
    # nothing beside the sources (numba's default __pycache__) or in the working directory
    assert _files(first) == []
    assert list((tmp_path / "cwd").iterdir()) == []
    assert _run(first, env)["cached"] is True
    # a new install of the same source elsewhere (another virtual environment) reuses it
    assert _run(_install(tmp_path / "install-2"), env)["cached"] is True
    # another source is another key: compiled again (not the stale code)
    edited = _KERNEL.replace("2.0 * x[i]", "3.0 * x[i]")
    run = _run(_install(tmp_path / "install-3", edited), env)
    assert run["cached"] is False and run["out"] == [0.0, 3.0, 6.0]
    # and the folder may be deleted: compiled again
    import shutil

    shutil.rmtree(tmp_path / "xdg")
    assert _run(first, env)["cached"] is False


@needs_numba
@pytest.mark.slow
def test_numba_cache_dir_takes_precedence(tmp_path):
    env = _env(tmp_path, XDG_CACHE_HOME=str(tmp_path / "xdg"), NUMBA_CACHE_DIR=str(tmp_path / "n"))
    folder = _install(tmp_path / "install")
    assert _run(folder, env)["cached"] is False
    assert _files(tmp_path / "n") and not (tmp_path / "xdg").exists()
    assert _run(folder, env)["cached"] is True


@needs_numba
def test_a_prepared_kernel_has_its_one_signature(tmp_path, monkeypatch):
    from numba.core import config

    monkeypatch.syspath_prepend(str(_install(tmp_path / "k")))
    # (numba read NUMBA_CACHE_DIR when it was imported: its setting is changed instead)
    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path / "cache"))
    import tinykernel

    try:
        assert compiled.prepare(*tinykernel.KERNELS)
        out = np.empty(3)
        x = np.arange(3.0)
        x.flags.writeable = False  # read-only input: the declared type
        tinykernel.twice(x, out)
        tinykernel.twice(np.arange(3.0), out)  # a writable one is accepted for it
        np.testing.assert_array_equal(out, [0.0, 2.0, 4.0])
        assert len(tinykernel.twice.signatures) == 1
        # any other type is refused, not compiled a second time
        with pytest.raises(TypeError):
            tinykernel.twice(np.arange(3), out)
        assert len(tinykernel.twice.signatures) == 1
        assert compiled.prepare(*tinykernel.KERNELS, compile=False)  # ready: nothing to do
    finally:
        sys.modules.pop("tinykernel", None)


def _lattice(n: int):
    return SimpleNamespace(n_panels=n, strip_layout=object())


@needs_numba
def test_lattice_kernel_compiled_only_where_it_pays(monkeypatch):
    """use_compiled asks prepare to compile (an empty cache) only from COMPILE_MIN_PANELS
    panels or when asked; at smaller sizes it takes the kernel only from the cache."""
    import numba  # noqa: F401 - "numba loaded": the 1000-panel threshold applies

    calls = []

    def fake_prepare(*kernels, compile=True):
        calls.append(compile)
        return compile  # an empty cache: ready only if compiled

    monkeypatch.setattr(compiled, "prepare", fake_prepare)
    monkeypatch.setattr(influence, "_numpy_evaluations", [0])
    unstructured = SimpleNamespace(n_panels=20000, strip_layout=None)
    assert influence.use_compiled(unstructured) is None and calls == []
    assert influence.use_compiled(_lattice(1200)) is None and calls == [False]
    assert influence.use_compiled(_lattice(4000)) is None and calls == [False, False]
    assert influence.use_compiled(_lattice(influence.COMPILE_MIN_PANELS)) is not None
    assert influence.use_compiled(_lattice(1200), compiled=True) is not None
    assert calls == [False, False, True, True]
    assert influence.use_compiled(_lattice(20000), compiled=False) is None
    assert len(calls) == 4


#: Two kernel modules of the test: ``tinyuser.apply`` calls ``tinylib.scale`` (numba compiles
#: the callee into the caller, as the path-stability loops carry the rigid-body derivative).
_LIB = """
from aero.compiled import compile_kernel


@compile_kernel()
def scale(x):
    return 2.0 * x
"""
_USER = """
from aero.compiled import compile_kernel
from tinylib import scale


@compile_kernel()
def apply(x):
    return scale(x) + 1.0
"""
#: Run beside them with ``tinylib`` declared a kernel module: the caller's result and whether
#: it came from the cache.
_RUN_USER = """
import json, sys
import aero.compiled as c
c.KERNEL_MODULES = c.KERNEL_MODULES + (sys.argv[1],)
import tinyuser
out = tinyuser.apply(1.0)
print(json.dumps({"out": out, "cached": bool(tinyuser.apply.stats.cache_hits)}))
"""


def _run_user(folder: Path, env: dict) -> dict:
    import json

    root = Path(__file__).resolve().parents[2]
    env = dict(env, PYTHONPATH=os.pathsep.join([str(folder), str(root)]))
    done = subprocess.run(
        [sys.executable, "-c", _RUN_USER, str(folder / "tinylib.py")],
        cwd=folder, env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    return json.loads(done.stdout.strip().splitlines()[-1])


@needs_numba
@pytest.mark.slow
def test_a_kernel_is_compiled_again_when_a_kernel_it_calls_changes(tmp_path):
    """numba keys a cache entry on its own module's source alone, so a caller compiled with
    an old callee would be loaded stale after the callee's module changed (it was: the
    path-stability flights kept a rigid-body derivative without the thrust line's moment).
    Keyed on every kernel module's source, the caller is compiled again."""
    env = _env(tmp_path, XDG_CACHE_HOME=str(tmp_path / "xdg"))
    folder = tmp_path / "pkg"
    folder.mkdir()
    (folder / "tinylib.py").write_text(_LIB)
    (folder / "tinyuser.py").write_text(_USER)
    assert _run_user(folder, env) == {"out": 3.0, "cached": False}
    assert _run_user(folder, env) == {"out": 3.0, "cached": True}
    (folder / "tinylib.py").write_text(_LIB.replace("2.0 * x", "5.0 * x"))
    assert _run_user(folder, env) == {"out": 6.0, "cached": False}


def _defines_kernels(path: Path, root: Path) -> bool:
    """A module of the packages with a compiled kernel of its own: imported, one of its
    attributes is a numba dispatcher of a function defined in it (a module that never
    mentions compile_kernel or a name made from it cannot have one)."""
    import importlib

    text = path.read_text(encoding="utf-8")
    if "compile_kernel" not in text and "import _jit" not in text:
        return False
    name = ".".join(path.relative_to(root).with_suffix("").parts)
    module = importlib.import_module(name)
    return any(
        getattr(getattr(obj, "py_func", None), "__module__", None) == name
        for obj in vars(module).values()
    )


@needs_numba
def test_every_module_with_kernels_is_a_kernel_module():
    """:data:`aero.compiled.KERNEL_MODULES` lists every module of the packages that compiles
    a kernel (a module left out would not invalidate its callers' cache entries)."""
    root = Path(__file__).resolve().parents[2]
    found = sorted(
        str(p.relative_to(root)).replace(os.sep, "/")
        for pkg in ("aero", "lateral", "studies")
        for p in (root / pkg).rglob("*.py")
        if p.name != "compiled.py" and _defines_kernels(p, root)
    )
    assert sorted(compiled.KERNEL_MODULES) == found


#: In a fresh process with an empty cache (a first run): the RK4 block and the
#: path-stability batch prepared, then the signatures the derivative was compiled for.
_ONE_DERIVATIVE = """
import studies.simulation.kernel as k
from aero.compiled import prepare
assert prepare(*k.KERNELS)
print(len(k.plant_derivative.signatures))
"""


@needs_numba
@pytest.mark.slow
def test_the_rk4_block_and_the_batch_derivative_share_one_compiled_derivative(tmp_path):
    """Both kernels call ``plant_derivative`` with the same argument types, so a first run
    compiles it once (issue 25: the path-stability loops passed writable arrays where the
    block passes read-only ones, and the derivative was compiled a second time). About 5 s
    of CPU: everything is compiled (from the cache the derivative is never compiled on its
    own, and the count would be 0)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    out = subprocess.run(
        [sys.executable, "-c", _ONE_DERIVATIVE], capture_output=True, text=True, check=True,
        env=env,
    )  # fmt: skip
    assert out.stdout.split() == ["1"]
