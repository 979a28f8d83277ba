"""A command's process keeps the memory it frees for reuse (glibc's ``malloc``).

The lattice's kernel passes (:mod:`aero.influence`) allocate and free a few dozen
chunk-sized numpy temporaries per chunk on each of their threads. With glibc's defaults a
freed block at the top of a heap goes back to the system as soon as more than
``M_TRIM_THRESHOLD`` bytes there are free, and blocks above ``M_MMAP_THRESHOLD`` are fresh
mappings: so the next chunk's temporaries are new pages again, each zeroed by the kernel on
its first touch. In the 2000-panel ``coefficients`` process that was about 40,000 of its
60,000 page faults and 0.06 s of its 0.74 s (``benchmarks/bench_cli.py --coefficients``,
issue 25). :func:`keep_freed_memory` raises both thresholds for the command's process: the
memory a pass frees is kept and reused by the next chunk, and the process's resident size
stays at its peak until it exits (a command is one process, so nothing is held longer).

Only the command's own process does this (:func:`studies.cli.main` called without
arguments, as the ``windshear`` command and ``python -m studies`` call it), never the
library or a program that calls ``main([...])`` with its arguments (the tests do): those
keep their own allocator settings. The report's study children, forked from the command's
process, inherit it. The cost in resident memory (largest process, two runs each): the
2000-panel ``coefficients`` 98.1-99.9 MB without it, 102.6-102.7 MB with it; ``report
--fast`` 271.7-271.9 MB without, 271.5-292.7 MB with. Elsewhere than glibc
(macOS, musl, Windows) nothing is changed.
"""

from __future__ import annotations

import sys

#: ``mallopt`` parameters (glibc's ``malloc.h``).
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
#: Free memory at the top of a heap kept for reuse [bytes].
TRIM_THRESHOLD_BYTES = 256 * 1024 * 1024
#: Blocks below this size come from the heaps, not from their own mappings [bytes]
#: (glibc's largest allowed value on 64-bit systems: half its 64 MB thread heaps).
MMAP_THRESHOLD_BYTES = 32 * 1024 * 1024


def keep_freed_memory() -> bool:
    """Raise glibc's trim and mmap thresholds for this process (module docstring).

    Returns
    -------
    bool
        True if both were set; False elsewhere than Linux with glibc, or where glibc
        refuses the mmap threshold (nothing changed).
    """
    if not sys.platform.startswith("linux"):
        return False
    import ctypes
    import platform

    if platform.libc_ver()[0] != "glibc":
        return False
    mallopt = ctypes.CDLL(None).mallopt
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    # the mmap threshold first: refused (a 32-bit glibc's lower maximum), nothing is changed
    if not mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES):
        return False
    return bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))
