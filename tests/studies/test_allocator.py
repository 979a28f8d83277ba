"""The command's process keeps the memory it frees (studies.cli.allocator).

Counted in page faults, not timed: a fresh page is one minor fault on first touch, so a
loop that allocates and frees the same chunk-sized arrays faults once per page if freed
memory goes back to the system, and about never once it is kept.
"""

from __future__ import annotations

import platform
import subprocess
import sys

import pytest

glibc = pytest.mark.skipif(
    not sys.platform.startswith("linux") or platform.libc_ver()[0] != "glibc",
    reason="mallopt's thresholds are glibc's",
)

#: 40 rounds of a kernel chunk's pattern: 12 temporaries of 1 MB allocated, touched, freed.
CHUNKS = """
import resource, sys
import numpy as np
from studies.cli.allocator import keep_freed_memory
if sys.argv[1] == "kept":
    assert keep_freed_memory()
np.ones(1)
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(40):
    tmp = [np.ones(131072) for _ in range(12)]
    del tmp
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
"""


def _faults(mode: str) -> int:
    out = subprocess.run(
        [sys.executable, "-c", CHUNKS, mode], capture_output=True, text=True, check=True
    )
    return int(out.stdout)


@glibc
def test_freed_chunks_are_reused_not_faulted_in_again():
    given_back, kept = _faults("default"), _faults("kept")
    # 40 x 12 MB of fresh pages is about 120,000 faults when freed memory goes back; kept,
    # only the first round's 3,000 (12 MB). A factor of 10 between them leaves room for
    # either allocator's bookkeeping and still fails if the thresholds are not set.
    assert given_back > 10 * kept, (given_back, kept)


@glibc
def test_both_thresholds_are_accepted():
    # mallopt returns 0 for a value it refuses (an mmap threshold above 32 MB, say); in a
    # child process, so that this test process keeps its allocator as it is
    code = "from studies.cli.allocator import keep_freed_memory as k; print(k())"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True"]


def test_only_the_command_s_own_process_keeps_its_freed_memory(monkeypatch, capsys):
    """``main()`` (the ``windshear`` command, ``python -m studies``) sets it; ``main([...])``
    (a program or a test calling the command line) leaves the caller's allocator alone."""
    import studies.cli.allocator as allocator
    from studies.cli import main

    calls = []
    monkeypatch.setattr(allocator, "keep_freed_memory", lambda: calls.append(1) or True)
    args = ["coefficients", "--n-chord", "2", "--n-span", "4"]
    assert main(args) == 0
    assert calls == []
    monkeypatch.setattr(sys, "argv", ["windshear", *args])
    assert main() == 0
    assert calls == [1]
