"""A sweep in a child process that a test kills halfway: the case list and the kill, shared by
tests/test_design_space.py (resume after a kill) and tests/test_sweep_store.py (damage, code changes)."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

SLOW = dict(speed=[30.0, 31.0], ballast_stiffness=[30e6, 60e6, 90e6, 120e6, 150e6], chunk_size=1)
"""Ten one-case chunks; with ``Numerics(harmonics=100)`` ~0.1 s a case, slow enough to kill halfway."""


def kill_when_chunks(proc: subprocess.Popen, parts: Path, count: int, timeout: float) -> None:
    """SIGKILL ``proc`` once ``count`` chunk files are in ``parts``; fail if it ends first or after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    try:
        while len(list(parts.glob("chunk-*.nc"))) < count:
            assert proc.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
