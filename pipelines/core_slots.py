"""Disjoint CPUs for concurrent timed runs.

Snakemake's ``threads:`` accounting keeps the number of busy threads at or below ``--cores``, but it
does not say *which* CPUs a job may use: two 2-thread runs on a 4-core machine could still have
their threads scheduled on the same core. A run therefore takes ``threads`` CPUs of this process's
affinity set, each held by an exclusive ``flock`` on a per-CPU lock file, and the engine runs with
its affinity restricted to them. The locks live in one directory per user and checkout (keyed by
the checkout's path), so runs of different studies of one checkout (or two ``snakemake``
invocations in it) do not share CPUs either, while another checkout's runs (a second worktree, a
colleague's study) never wait for this one's. A lock is released by the kernel when its holder
exits, even after a crash.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent  # the checkout whose runs share these locks


def lock_dir(root: str | os.PathLike[str] = ROOT) -> Path:
    """The lock directory of the checkout ``root``: under /tmp/sph-arena-cores-<uid> (node-local
    on a cluster, where CPUs are per node; ``ARENA_CORE_LOCKS`` moves it, e.g. in tests), one
    subdirectory per checkout, named by its name and a hash of its resolved path."""
    base = Path(os.environ.get("ARENA_CORE_LOCKS") or f"/tmp/sph-arena-cores-{os.getuid()}")
    checkout = Path(root).resolve()
    return base / f"{checkout.name}-{hashlib.sha256(str(checkout).encode()).hexdigest()[:12]}"


class CoreSlots:
    """``with CoreSlots(n) as cpus:`` holds n CPUs (a sorted list) until the block ends.

    With fewer CPUs available than requested it holds them all: the run then cannot have
    disjoint cores, and `shared` says so.
    """

    def __init__(self, count: int, poll_seconds: float = 0.2, root: str | os.PathLike[str] = ROOT):
        self.count = count
        self.root = root
        self.poll_seconds = poll_seconds
        self.shared = False
        self._files: list[int] = []

    def __enter__(self) -> list[int]:
        available = sorted(os.sched_getaffinity(0))
        want = min(self.count, len(available))
        self.shared = want < self.count
        directory = lock_dir(self.root)
        directory.mkdir(parents=True, exist_ok=True)
        while True:
            held = []
            for cpu in available:
                fd = os.open(directory / f"cpu{cpu}.lock", os.O_RDWR | os.O_CREAT, 0o644)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    os.close(fd)
                    continue
                self._files.append(fd)
                held.append(cpu)
                if len(held) == want:
                    return held
            # Not enough free CPUs (another study holds some): give back what we took and retry,
            # so that two waiting runs cannot each hold half of what the other needs.
            self._release()
            time.sleep(self.poll_seconds)

    def _release(self) -> None:
        for fd in self._files:
            os.close(fd)  # closing drops the flock
        self._files.clear()

    def __exit__(self, *exc) -> None:
        self._release()
