"""Influence of a lattice's horseshoes at its own points: the matrix A and induced velocities.

Stage 2b of the pipeline (geometry -> lattice -> *influence* -> solution -> coefficients).
The Biot-Savart kernel (:mod:`aero.vortex`) is evaluated here, chunk by chunk, once per
set of target points: the control points (the normal-wash matrix A), the bound midpoints
(velocities for the forces) and, for control derivatives, the control points on the flaps.

Two kernels
-----------
A lattice laid out strip by strip (every lattice of :func:`aero.lattice.build_lattice`,
:attr:`aero.lattice.Lattice.strip_layout`) uses :class:`aero.vortex.StripTerms`, whose
y and z differences are strip-pair arrays; any other lattice uses
:func:`aero.vortex.horseshoe_components`. Both evaluate the same formulas and agree to
round-off (``structured=False`` selects the general one, for tests and benchmarks).

Mirror symmetry
---------------
For a mirror-symmetric lattice (``Lattice.mirror_plane``) only one target of every mirror
pair is evaluated: horseshoe k' (the mirror image of k, a -> b reversed) induces at the
mirror image P' of P the mirror image of what k induces at P, w(P', k') = M w(P, k) with
M = diag(1, -1, 1), so the rows of the mirror targets are M times column-permuted rows.

Memory
------
A is the only n x n array. Every other temporary is a chunk of at most ``max_bytes``
(:data:`aero.vortex.CHUNK_BYTES`) or a strip-pair array (n_strips^2 / n of a chunk).
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from aero.lattice import Lattice
from aero.vortex import CHUNK_BYTES, StripTerms, horseshoe_components, row_chunks

_MIRROR = np.array([1.0, -1.0, 1.0])

#: Which points of the lattice a target set names.
TARGETS = ("control_points", "midpoints")


def beta_pg(mach: float) -> float:
    """Prandtl-Glauert factor sqrt(1 - M^2)."""
    return math.sqrt(1.0 - mach * mach)


def control_rows(
    lattice: Lattice, deflections: np.ndarray | None = None
) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """Per control: (indices of the panels it deflects, their dn/d(control) (m, 3) [1/rad]
    at ``deflections`` (n_controls,) [rad], zero if None)."""
    if deflections is None:
        dn = lattice.normal_derivatives
    else:
        dn = lattice.deflected_normal_derivatives(deflections)
    out = []
    for k in range(lattice.n_controls):
        rows = np.nonzero(lattice.control_gains[k])[0]
        out.append((rows, dn[k, rows]))
    return tuple(out)


def _points(lattice: Lattice, at: str) -> np.ndarray:
    if at not in TARGETS:
        raise ValueError(f"at must be one of {TARGETS}, got {at!r}")
    return lattice.control_points if at == "control_points" else lattice.bound_midpoints


def _primary(lattice: Lattice, symmetric: bool) -> tuple[np.ndarray, bool]:
    """Panels evaluated directly and whether their mirror images are filled from them."""
    n = lattice.n_panels
    if symmetric and lattice.mirror_plane is not None:
        return np.nonzero(lattice.mirror_index > np.arange(n))[0], True
    return np.arange(n), False


#: A lattice of this many panels uses the compiled kernel (when numba is installed) even in
#: a process that has not imported numba, if the kernel is in numba's cache or loaded:
#: importing numba and the first call of compiled code cost about 0.5 s of CPU once per
#: process, what the numpy kernel spends on its two passes at about 4000 panels
#: (docs/performance.md).
COMPILED_MIN_PANELS = 4000
#: In a process that has imported numba already (the simulation's kernel, say), the
#: compiled kernel costs only its own cache load (~20 ms): used from this many panels, if
#: it is in the cache or loaded.
COMPILED_MIN_PANELS_LOADED = 1000
#: Kernel evaluations (targets x horseshoes) of the numpy kernel in this process after
#: which the compiled kernel is used at any size if it is in the cache or loaded: by then
#: the numpy passes have cost about what loading numba does (many solves of one lattice,
#: as a trim's Newton iterations).
COMPILED_AFTER_EVALUATIONS = COMPILED_MIN_PANELS**2
#: Where the compiled kernel is not in the cache, it is compiled (about 4 s of CPU, once
#: per machine and user) for a lattice of this many panels, or after this many squared
#: kernel evaluations of the numpy kernel: what the numpy passes lose to the compiled ones
#: on one solve at about 8000 panels. Below, the numpy kernel runs (the same numbers).
COMPILE_MIN_PANELS = 8000

_numpy_evaluations = [0]  # kernel evaluations done by the numpy kernel in this process


def use_compiled(lattice: Lattice, compiled: bool | None = None):
    """The compiled kernel module :mod:`aero.strip_kernel` if a kernel pass is to use it,
    else None.

    ``compiled`` None (automatic, for a strip-structured lattice when numba is installed):
    the compiled kernel if it is ready in this process or in numba's cache (loaded then,
    :func:`aero.compiled.prepare`) and the lattice has at least :data:`COMPILED_MIN_PANELS`
    panels (:data:`COMPILED_MIN_PANELS_LOADED` if numba is imported already) or the numpy
    kernel has done :data:`COMPILED_AFTER_EVALUATIONS` kernel evaluations in this process;
    compiled first if it is in neither, only from :data:`COMPILE_MIN_PANELS` panels or
    ``COMPILE_MIN_PANELS**2`` evaluations. True: whenever numba is installed (compiled if
    need be; an ImportError if numba is not installed); False: never. Both kernels give
    the same numbers bit for bit, so this is a choice of speed only.
    """
    if compiled is False or lattice.strip_layout is None:
        return None
    n, done = lattice.n_panels, _numpy_evaluations[0]
    pays = n >= COMPILE_MIN_PANELS or done >= COMPILE_MIN_PANELS**2
    if compiled is None:
        worth = (
            n >= COMPILED_MIN_PANELS
            or ("numba" in sys.modules and n >= COMPILED_MIN_PANELS_LOADED)
            or done >= COMPILED_AFTER_EVALUATIONS
            or "aero.strip_kernel" in sys.modules
        )
        if not worth or importlib.util.find_spec("numba") is None:
            return None
    from aero import strip_kernel
    from aero.compiled import prepare

    if not strip_kernel.HAVE_NUMBA:
        if compiled:
            raise ImportError(
                "compiled=True needs numba (a dependency of windshear: pip install numba); "
                "it is not installed"
            )
        return None
    # compiled where that pays (or asked for); elsewhere only what is ready or cached
    if not prepare(*strip_kernel.KERNELS, compile=bool(compiled) or pays):
        return None
    return strip_kernel


def _count_numpy(n_targets: int, n_sources: int) -> None:
    _numpy_evaluations[0] += int(n_targets) * int(n_sources)


def default_workers() -> int:
    """Threads for the kernel passes: the CPUs this process may use, at most 4."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        n = os.cpu_count() or 1
    return max(1, min(4, n))


@contextlib.contextmanager
def one_blas_thread():
    """BLAS held to one thread (threadpoolctl) for the duration, then restored.

    A kernel pass's matrix products are small (a chunk of rows against the 15-30
    circulation columns) and run on the pass's own threads (:func:`_run`): BLAS threads on
    top of them only wait for one another. On a loaded 2-core machine they made a
    2000-panel ``coefficients`` process cost 6-8 s of CPU instead of 1.7-1.9 s, and 17-22 s
    of wall time instead of about 5 (issue 25's profile, ``benchmarks/bench_cli.py``).
    With one thread the products are also the same bits whatever the machine's core count
    (OpenBLAS's threaded products sum in another order: 1e-13 relative at 1000 panels;
    ``tests/aero/test_influence.py``). Without
    threadpoolctl nothing is changed. The limit is process-wide: a factorisation running
    in another thread of this process meanwhile has one BLAS thread too.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a core dependency; kept optional here
        yield
        return
    with threadpool_limits(limits=1, user_api="blas"):
        yield


def _run(fn, chunks, workers: int | None, progress=None, n_columns: int = 0) -> None:
    """``fn(*chunk)`` for every chunk, on ``workers`` threads (chunks write disjoint rows),
    with BLAS at one thread (:func:`one_blas_thread`); after each,
    ``progress(rows * n_columns)`` (kernel evaluations done) if given."""
    workers = default_workers() if workers is None else int(workers)
    with one_blas_thread():
        _run_chunks(fn, chunks, workers, progress, n_columns)


def _run_chunks(fn, chunks, workers: int, progress, n_columns: int) -> None:
    """The chunks of :func:`_run`, in this thread (``workers`` <= 1) or on a pool."""

    def one(c):
        fn(*c)
        if progress is not None:
            progress(int(np.size(c[0])) * n_columns)

    if workers <= 1:
        for c in chunks:
            one(c)
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for future in [pool.submit(one, c) for c in chunks]:
            future.result()


# ------------------------------------------------------------------ strip-structured kernel


def _sources(lattice: Lattice):
    """Per source block: (first panel, end panel, ax, bx, ay, az, by, bz)."""
    lay = lattice.strip_layout
    out = []
    for s0, s1 in lay.blocks:
        k = int(lay.count[s0])
        p0 = int(lay.first[s0])
        p1 = p0 + (s1 - s0) * k
        ax = lattice.bound_a[p0:p1, 0].reshape(s1 - s0, k)
        bx = lattice.bound_b[p0:p1, 0].reshape(s1 - s0, k)
        a_yz, b_yz = lay.a_yz[s0:s1], lay.b_yz[s0:s1]
        # contiguous copies (the same values): one memory layout for the compiled kernel
        arrays = (ax, bx, a_yz[:, 0], a_yz[:, 1], b_yz[:, 0], b_yz[:, 1])
        out.append((p0, p1, *(np.ascontiguousarray(a) for a in arrays)))
    return out


def _widest(lattice: Lattice) -> int:
    lay = lattice.strip_layout
    return max(int(lay.count[s0]) * (s1 - s0) for s0, s1 in lay.blocks)


def _strip_targets(lattice: Lattice, at: str, rows: np.ndarray, max_bytes: int):
    """Target chunks of single panels (groups of m = 1): (rows, tx (T, 1), ty, tz)."""
    lay = lattice.strip_layout
    pts = _points(lattice, at)
    yz = lay.cp_yz if at == "control_points" else lay.mid_yz
    for sl in row_chunks(rows.size, _widest(lattice), max_bytes):
        r = rows[sl]
        s = lattice.strip_index[r]
        yield r, pts[r, 0][:, None], yz[s, 0], yz[s, 1]


def _strip_groups(lattice: Lattice, at: str, primary: np.ndarray, max_bytes: int):
    """Whole-strip target chunks of the ``primary`` panels (whole strips, by construction of
    the mirror pairs): (rows (T*m,), tx (T, m), ty (T,), tz (T,))."""
    lay = lattice.strip_layout
    pts = _points(lattice, at)
    yz = lay.cp_yz if at == "control_points" else lay.mid_yz
    widest = _widest(lattice)
    is_primary = np.zeros(lattice.n_panels, dtype=bool)
    is_primary[primary] = True
    for s0, s1 in lay.blocks:
        m = int(lay.count[s0])
        strips = np.arange(s0, s1)
        strips = strips[is_primary[lay.first[strips]]]
        per = max(1, int(max_bytes) // (8 * m * widest))
        for start in range(0, strips.size, per):
            st = strips[start : start + per]
            rows = (lay.first[st][:, None] + np.arange(m)).reshape(-1)
            yield rows, pts[rows, 0].reshape(st.size, m), yz[st, 0], yz[st, 1]


def _whole_strips(lattice: Lattice, primary: np.ndarray) -> bool:
    """True if ``primary`` is a union of whole strips (then strip grouping applies)."""
    flag = np.zeros(lattice.n_panels, dtype=bool)
    flag[primary] = True
    first = flag[lattice.strip_layout.first][lattice.strip_index]
    return bool(np.array_equal(flag, first))


def _strip_chunks(lattice: Lattice, at: str, rows, symmetric: bool, max_bytes: int):
    """(rows, mirror rows or None, tx, ty, tz) target chunks of the structured kernel."""
    mi = lattice.mirror_index
    if rows is None:
        primary, mirrored = _primary(lattice, symmetric)
        if _whole_strips(lattice, primary):
            for r, tx, ty, tz in _strip_groups(lattice, at, primary, max_bytes):
                yield r, (mi[r] if mirrored else None), tx, ty, tz
            return
        rows = np.arange(lattice.n_panels)
    elif symmetric and mirror_closed(lattice, rows):
        # a set holding the mirror image of each of its panels: half of it evaluated
        for r, tx, ty, tz in _strip_targets(lattice, at, rows[mi[rows] > rows], max_bytes):
            yield r, mi[r], tx, ty, tz
        return
    for r, tx, ty, tz in _strip_targets(lattice, at, rows, max_bytes):
        yield r, None, tx, ty, tz


def mirror_closed(lattice: Lattice, rows: np.ndarray) -> bool:
    """True if the lattice has a mirror plane and the distinct panels ``rows``, none of
    them its own mirror image, hold the mirror image of each of theirs (the flap panels of
    duplicated surfaces, say)."""
    if lattice.mirror_plane is None:
        return False
    mi = lattice.mirror_index
    rows = np.asarray(rows)
    if rows.size == 0 or np.any(mi[rows] == rows) or np.unique(rows).size != rows.size:
        return False
    flag = np.zeros(lattice.n_panels, dtype=bool)
    flag[rows] = True
    return bool(np.all(flag[mi[rows]]))


# ------------------------------------------------------------------------ general kernel


def _general_chunks(lattice: Lattice, rows, symmetric: bool, max_bytes: int):
    """(rows, mirror rows or None) target chunks of the general kernel."""
    n = lattice.n_panels
    if rows is None:
        primary, mirrored = _primary(lattice, symmetric)
    else:
        primary, mirrored = np.asarray(rows), False
    for sl in row_chunks(primary.size, n, max_bytes):
        idx = primary[sl]
        yield idx, (lattice.mirror_index[idx] if mirrored else None)


def _as_slice(rows: np.ndarray):
    """``rows`` as a slice if they are consecutive (a plain copy instead of a scatter)."""
    if rows.size and rows[-1] - rows[0] == rows.size - 1 and np.all(np.diff(rows) == 1):
        return slice(int(rows[0]), int(rows[-1]) + 1)
    return rows


def _normal_rows(vec: np.ndarray, wx, wy, wz) -> np.ndarray:
    """vec[r] . w[r, :] for (m, 3) vectors and three (m, n) velocity components."""
    out = wx * vec[:, 0:1]
    out += wy * vec[:, 1:2]
    out += wz * vec[:, 2:3]
    return out


# ---------------------------------------------------------------------------- public API


def _put_mirror(A, mr, mrows, mcols, p0, p1, block, loc, inside) -> None:
    """Write a block's mirror-image rows ``block`` (rows ``mrows``, slice ``mr`` where
    consecutive) into A's columns ``p0:p1``: as a gather within the block where the mirror
    columns ``mcols`` stay inside it (A[P', mi[j]] = nw[:, j]  <=>  A[P', c] = nw[:, mi[c]]),
    else as a scatter."""
    if inside:
        A[mr, p0:p1] = block[:, loc]
    else:
        A[np.ix_(mrows, mcols)] = block


def influence_matrix(
    lattice: Lattice,
    normals: np.ndarray,
    *,
    mach: float = 0.0,
    symmetric: bool = True,
    structured: bool = True,
    max_bytes: int = CHUNK_BYTES,
    workers: int | None = None,
    progress=None,
    compiled: bool | None = None,
) -> np.ndarray:
    """Normal-wash influence matrix A_ij = n_i . w_ij at the control points.

    Parameters
    ----------
    lattice : Lattice
    normals : (n, 3) array
        Unit normals at the control points (deflected or not).
    mach : float
        Prandtl-Glauert Mach number.
    symmetric : bool
        Use the mirror symmetry of the lattice (if it has one, ``Lattice.mirror_plane``)
        to evaluate the kernel at half the control points. Any normals are allowed
        (deflected controls break the symmetry of A, not that of the kernel).
    structured : bool
        Use the strip-structured kernel when the lattice allows it (else the general one).
    max_bytes : int
        Size of one (rows, columns) temporary of the chunked evaluation.
    workers : int or None
        Threads evaluating chunks side by side (numpy releases the GIL in its loops);
        None: :func:`default_workers`. The results do not depend on it.
    progress : callable or None
        Called after each chunk of the strip-structured kernel with the number of kernel
        evaluations (targets x horseshoes) it did (for a progress bar).
    compiled : bool or None
        Evaluate the strip-structured kernel with the compiled loops of
        :mod:`aero.strip_kernel` (numba) instead of numpy: None chooses (see
        :func:`use_compiled`), True requires numba, False never uses it. The numbers are the
        same bit for bit.

    Returns
    -------
    (n, n) array [1/m]
    """
    n = lattice.n_panels
    bpg = beta_pg(mach)
    normals = np.asarray(normals, dtype=np.float64)
    A = np.empty((n, n))
    if structured and lattice.strip_layout is not None:
        fast = use_compiled(lattice, compiled)
        make = _numpy_matrix_chunk if fast is None else _compiled_matrix_chunk
        chunk = make(A, lattice, normals, bpg, fast)
        chunks = _strip_chunks(lattice, "control_points", None, symmetric, max_bytes)
        _run(chunk, chunks, workers, progress, n)
        if fast is None:
            _count_numpy(n, n)
        return A
    mi = lattice.mirror_index
    cp = lattice.control_points
    for idx, midx in _general_chunks(lattice, None, symmetric, max_bytes):
        w = horseshoe_components(
            cp[idx], lattice.bound_a, lattice.bound_b, core=lattice.core, beta_pg=bpg
        )
        A[idx] = _normal_rows(normals[idx], *w)
        if midx is not None:
            A[midx] = _normal_rows(normals[midx] * _MIRROR, *w)[:, mi]
    return A


def mirror_influence(
    lattice: Lattice,
    normals: np.ndarray,
    *,
    mach: float = 0.0,
    max_bytes: int = CHUNK_BYTES,
    workers: int | None = None,
    progress=None,
    compiled: bool | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The symmetric and antisymmetric halves of A for a mirror-symmetric lattice and
    normals, or None if either is not mirror-symmetric.

    With P the panels of :attr:`Lattice.mirror_index` below their mirror images (h = n / 2
    of them) and P' = mirror_index[P], mirror-symmetric normals (n[P'] = M n[P], M =
    diag(1, -1, 1), bit for bit) make A = [[B, C], [C, B]] in the order (P, P'): the mirror
    images of a target and a horseshoe see what the originals do. A symmetric circulation
    (Gamma[P'] = Gamma[P]) then solves (B + C) Gamma[P] = b[P], an antisymmetric one
    (Gamma[P'] = -Gamma[P]) (B - C) Gamma[P] = b[P]. Only the h rows of P are evaluated (the
    kernel at half the targets, as :func:`influence_matrix` does, but without the mirror
    rows' second normal-wash pass and their copy).

    Parameters
    ----------
    lattice : Lattice
    normals : (n, 3) array
        Unit normals at the control points.
    mach, max_bytes, workers, progress, compiled
        As for :func:`influence_matrix`.

    Returns
    -------
    (primary, A_s, A_a) or None
        ``primary`` (h,) int: the panels P; ``A_s`` = B + C and ``A_a`` = B - C, (h, h)
        [1/m], rows and columns in the order of P. None: the lattice has no mirror plane,
        or the normals are not mirror-symmetric (a deflected aileron, say).
    """
    n = lattice.n_panels
    normals = np.asarray(normals, dtype=np.float64)
    mi = lattice.mirror_index
    if lattice.mirror_plane is None or np.any(mi == np.arange(n)):
        return None
    if not np.array_equal(normals[mi], normals * _MIRROR):
        return None
    primary, _ = _primary(lattice, True)
    args = (lattice, normals, primary, beta_pg(mach), max_bytes, workers, progress, compiled)
    halves = _chunk_halves(*args)
    if halves is not None:
        return primary, *halves
    rows = _primary_rows(*args)
    B, C = rows[:, primary], rows[:, mi[primary]]
    del rows  # (at most n^2 floats held at once, as A is)
    A_s = B + C
    B -= C
    return primary, A_s, B


def _half_columns(lattice: Lattice, primary: np.ndarray):
    """Per source block of the strip layout: (slice of the positions in ``primary`` of its
    primary columns, their block-local columns, the block-local columns of their mirror
    images), or None if a block holds the mirror image of a primary column of another.
    ``primary`` is sorted, so a block's primary columns are one run of it."""
    out = []
    for p0, p1, *_ in _sources(lattice):
        q0, q1 = (int(i) for i in np.searchsorted(primary, (p0, p1)))
        cols = primary[q0:q1]
        mirror = lattice.mirror_index[cols] - p0
        if np.any((mirror < 0) | (mirror >= p1 - p0)):
            return None
        out.append((slice(q0, q1), cols - p0, mirror))
    return out


def _chunk_halves(lattice, normals, primary, bpg, max_bytes, workers, progress, compiled):
    """(A_s, A_a) of :func:`mirror_influence` written chunk by chunk (B + C and B - C of
    each chunk's rows, no (h, n) array of the rows A[P, :]), by the numpy or the compiled
    kernel (:func:`use_compiled`); None where that does not apply (the general kernel,
    targets that are not whole strips, a block holding another block's mirror columns).
    The same numbers bit for bit as the rows gathered afterwards."""
    if lattice.strip_layout is None:
        return None
    cols = _half_columns(lattice, primary)
    if cols is None or not _whole_strips(lattice, primary):
        return None
    fast = use_compiled(lattice, compiled)
    n, h = lattice.n_panels, primary.size
    pos = np.full(n, -1)
    pos[primary] = np.arange(h)
    A_s, A_a = np.empty((h, h)), np.empty((h, h))
    wash = _block_wash(lattice, normals[primary], bpg, fast)

    def chunk(rows, tx, ty, tz):
        r = _as_slice(rows)
        for nw, (q, local, mirror) in zip(wash(rows, tx, ty, tz), cols, strict=True):
            b, c = nw[:, local], nw[:, mirror]
            A_s[r, q] = b + c
            b -= c
            A_a[r, q] = b

    at = "control_points"
    chunks = _strip_chunks(lattice, at, None, True, max_bytes)
    _run(chunk, ((pos[r], tx, ty, tz) for r, _, tx, ty, tz in chunks), workers, progress, n)
    if fast is None:
        _count_numpy(h, n)
    return A_s, A_a


def _block_wash(lattice: Lattice, nrm, bpg: float, fast):
    """``wash(rows, tx, ty, tz)``: per source block, the normal wash (T * m, width) at a
    chunk's targets with unit normals ``nrm[rows]``, by the compiled kernel ``fast`` into a
    block of its own, or by the numpy one if None (the same numbers bit for bit)."""
    sources = _sources(lattice)
    no_rows = np.empty((0, 0))

    def wash(rows, tx, ty, tz):
        normals = nrm[rows].reshape(tx.shape + (3,))
        for p0, p1, *src in sources:
            if fast is None:
                yield StripTerms(tx, ty, tz, *src, core=lattice.core, beta_pg=bpg).normal_wash(
                    normals
                )
                continue
            out = np.empty((rows.size, p1 - p0))
            fast.normal_wash(tx, ty, tz, *src, lattice.core, bpg, normals, normals, out,
                             no_rows, 0, 0)  # fmt: skip
            yield out

    return wash


def _primary_rows(lattice, normals, primary, bpg, max_bytes, workers, progress, compiled):
    """The rows A[P, :] (h, n) of :func:`mirror_influence` (a function of its own, so that
    its chunk closures, which hold the array, are gone when it returns)."""
    n = lattice.n_panels
    pos = np.full(n, -1)
    pos[primary] = np.arange(primary.size)
    rows = np.empty((primary.size, n))
    if lattice.strip_layout is None:
        cp = lattice.control_points
        for idx, _ in _general_chunks(lattice, primary, False, max_bytes):
            w = horseshoe_components(
                cp[idx], lattice.bound_a, lattice.bound_b, core=lattice.core, beta_pg=bpg
            )
            rows[pos[idx]] = _normal_rows(normals[idx], *w)
        return rows
    fast = use_compiled(lattice, compiled)
    make = _numpy_matrix_chunk if fast is None else _compiled_matrix_chunk
    chunk = make(rows, lattice, normals[primary], bpg, fast)
    whole = _whole_strips(lattice, primary)  # (else panel by panel, P only)
    at = "control_points"
    chunks = _strip_chunks(lattice, at, None if whole else primary, whole, max_bytes)
    _run(chunk, ((pos[r], None, tx, ty, tz) for r, _, tx, ty, tz in chunks), workers, progress, n)
    if fast is None:
        _count_numpy(primary.size, n)
    return rows


def _matrix_blocks(lattice: Lattice):
    """The source blocks of :func:`influence_matrix`'s strip-structured passes, with the
    mirror columns of each block local to it, and whether every block's mirror columns lie
    inside it (then the mirror rows are written as a gather, a scatter into A being slow)."""
    mi = lattice.mirror_index
    sources = _sources(lattice)
    local = [mi[p0:p1] - p0 for p0, p1, *_ in sources]
    inside = all(np.all((c >= 0) & (c < c.size)) for c in local)
    return sources, local, inside


def _compiled_matrix_chunk(A, lattice: Lattice, normals, bpg: float, fast):
    """One chunk of A's rows (and their mirror rows) by the compiled kernel ``fast``."""
    mi = lattice.mirror_index
    sources, local, inside = _matrix_blocks(lattice)
    no_rows = np.empty((0, 0))

    def fast_chunk(rows, mrows, tx, ty, tz):
        shape = tx.shape + (3,)
        r = _as_slice(rows)
        mr = None if mrows is None else _as_slice(mrows)
        nrm = normals[rows].reshape(shape)
        mnrm = nrm if mrows is None else (normals[mrows] * _MIRROR).reshape(shape)
        for (p0, p1, *src), loc in zip(sources, local, strict=True):
            # consecutive rows: written in place (A at a row and column offset)
            out, r0, c0 = (A, r.start, p0) if isinstance(r, slice) else (None, 0, 0)
            if out is None:
                out = np.empty((rows.size, p1 - p0))
            mout = no_rows if mrows is None else np.empty((mrows.size, p1 - p0))
            fast.normal_wash(tx, ty, tz, *src, lattice.core, bpg, nrm, mnrm, out, mout, r0, c0)
            if not isinstance(r, slice):
                A[rows, p0:p1] = out
            if mrows is not None:
                _put_mirror(A, mr, mrows, mi[p0:p1], p0, p1, mout, loc, inside)

    return fast_chunk


def _numpy_matrix_chunk(A, lattice: Lattice, normals, bpg: float, fast=None):
    """One chunk of A's rows (and their mirror rows) by the numpy kernel (``fast`` None)."""
    mi = lattice.mirror_index
    sources, local, inside = _matrix_blocks(lattice)

    def chunk(rows, mrows, tx, ty, tz):
        shape = tx.shape + (3,)
        r = _as_slice(rows)
        mr = None if mrows is None else _as_slice(mrows)
        for (p0, p1, *src), loc in zip(sources, local, strict=True):
            terms = StripTerms(tx, ty, tz, *src, core=lattice.core, beta_pg=bpg)
            A[r, p0:p1] = terms.normal_wash(normals[rows].reshape(shape))
            if mrows is not None:
                nw = terms.normal_wash((normals[mrows] * _MIRROR).reshape(shape))
                _put_mirror(A, mr, mrows, mi[p0:p1], p0, p1, nw, loc, inside)

    return chunk


def induced_velocities(
    lattice: Lattice,
    gammas: np.ndarray,
    *,
    at: str = "midpoints",
    rows: np.ndarray | None = None,
    mach: float = 0.0,
    symmetric: bool = True,
    structured: bool = True,
    max_bytes: int = CHUNK_BYTES,
    workers: int | None = None,
    progress=None,
    compiled: bool | None = None,
) -> np.ndarray:
    """Velocities induced at lattice points by circulation columns ``gammas``.

    Parameters
    ----------
    lattice : Lattice
    gammas : (n, K) array [m^2/s]
    at : {"midpoints", "control_points"}
        The target points. At the bound midpoints each panel's own bound segment is left
        out (the Kutta-Joukowski velocity of that segment).
    rows : (m,) int array or None
        Only these panels' points (None: all).
    mach : float
    symmetric, structured, max_bytes, workers, progress, compiled
        As for :func:`influence_matrix`; with ``rows``, ``symmetric`` applies where they
        hold the mirror image of each of theirs (:func:`mirror_closed`), to the
        strip-structured kernel.

    Returns
    -------
    (m, K, 3) array [m/s]
        Per target, per column, computed chunk by chunk as three matrix products (never
        holding an (n, n, 3) array).
    """
    n = lattice.n_panels
    g = np.asarray(gammas, dtype=np.float64).reshape(n, -1)
    K = g.shape[1]
    all_rows = rows is None
    sel = np.arange(n) if all_rows else np.asarray(rows, dtype=np.int64).reshape(-1)
    pos = np.full(n, -1)
    pos[sel] = np.arange(sel.size)
    out = np.empty((sel.size, K, 3))
    mirror = lattice.mirror_plane is not None and symmetric
    structured = structured and lattice.strip_layout is not None
    mirror = mirror and (all_rows or (structured and mirror_closed(lattice, sel)))
    # columns: g for the direct targets, then g at the mirror panels for the mirror targets
    gg = np.concatenate((g, g[lattice.mirror_index]), axis=1) if mirror else g
    bpg = beta_pg(mach)
    if structured:
        fast = use_compiled(lattice, compiled)
        chunk = _velocity_chunk(out, pos, lattice, gg, K, at == "midpoints", bpg, fast)
        chunks = _strip_chunks(lattice, at, None if all_rows else sel, symmetric, max_bytes)
        _run(chunk, chunks, workers, progress, n)
        if fast is None:
            _count_numpy(sel.size, n)
        return out
    skip_own = at == "midpoints"
    pts = _points(lattice, at)
    for idx, midx in _general_chunks(lattice, sel, symmetric and all_rows, max_bytes):
        w = horseshoe_components(
            pts[idx],
            lattice.bound_a,
            lattice.bound_b,
            core=lattice.core,
            beta_pg=bpg,
            skip_bound=idx if skip_own else None,
        )
        for c in range(3):
            out[pos[idx], :, c] = w[c] @ g
        if midx is not None:
            # the mirror of the own bound is the mirror target's own bound: skipped as well
            gm = gg[:, K:]
            for c in range(3):
                out[pos[midx], :, c] = _MIRROR[c] * (w[c] @ gm)
    return out


def _velocity_chunk(out, pos, lattice: Lattice, gg, K: int, skip_own: bool, bpg: float, fast):
    """One chunk of :func:`induced_velocities`' strip-structured pass: the velocities of
    the circulation columns ``gg`` (n, K or 2 K: the direct columns, then those at the
    mirror panels) at the chunk's targets (and their mirror targets) into ``out``."""
    sources = _sources(lattice)
    # the circulation rows of each source block, chord-major like the kernel's columns
    blocks = [StripTerms.chord_major(gg[p0:p1], src[0].shape[1]) for p0, p1, *src in sources]

    def chunk(r, mrows, tx, ty, tz):
        ncol = gg.shape[1] if mrows is not None else K
        acc = np.zeros((r.size, ncol, 3))
        for (p0, p1, *src), block in zip(sources, blocks, strict=True):
            skip = None
            if skip_own:
                skip = np.where((r >= p0) & (r < p1), r - p0, -1)
            comps = _block_components(fast, (tx, ty, tz), src, p1 - p0, skip, lattice.core, bpg)
            for c, w in enumerate(comps):
                acc[:, :, c] += w @ block[:, :ncol]
        out[pos[r]] = acc[:, :K]
        if mrows is not None:
            out[pos[mrows]] = acc[:, K:] * _MIRROR

    return chunk


def _block_components(fast, targets, src, width: int, skip, core: float, bpg: float):
    """The three velocity components (rows, ``width``) of one source block at a chunk's
    ``targets`` (tx, ty, tz), columns chord-major; ``skip`` (rows,): per row the source
    block's row-major column whose bound segment is left out (-1: none), or None. By the
    compiled kernel ``fast``, or the numpy one if None (the same numbers)."""
    tx = targets[0]
    if fast is None:
        return StripTerms(*targets, *src, core=core, beta_pg=bpg, skip=skip).components()
    k = src[0].shape[1]
    zero = np.full(tx.shape[0] * tx.shape[1], -1, dtype=np.int64)
    if skip is not None:  # (S, k) row-major column -> chord-major
        own = skip >= 0
        zero[own] = (skip[own] % k) * src[0].shape[0] + skip[own] // k
    comps = tuple(np.empty((zero.size, width)) for _ in range(3))
    fast.components(*targets, *src, core, bpg, zero, *comps)
    return comps
