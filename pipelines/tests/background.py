"""Long fixture work started as soon as the session's tests are collected, beside the other tests.

The pipeline tests' studies (the tiny study, its half through SLURM, the tiny stress study) mostly
wait: on Snakemake starting and polling jobs, on the scheduler, on short engine runs. Run one after
another as module fixtures, they were most of the suite's wall time (bench/test_command.md).

A test module registers such work when it is imported (`@early("fixture")`, the name of the fixture
that needs it); conftest.py starts, in its own thread, every piece that a collected test needs once
collection is over, and moves the tests that wait for one after the others. The fixture then waits
(`result(name)`) and gets the work's value or the exception it raised, as if it had run the work
itself. Under pytest-xdist (worker processes) nothing starts early: a piece starts when its fixture
first asks for it. At the end of the session every subprocess still running is terminated and the
registered clean-ups (`at_session_end`) run.
"""

from __future__ import annotations

import os
import subprocess
import threading
from typing import Any, Callable

_WORK: dict[str, "Work"] = {}
_PROCESSES: list[subprocess.Popen] = []
_CLEANUPS: list[Callable[[], Any]] = []
_LOCK = threading.Lock()
# The environment at import: a test's monkeypatch.setenv (in the main thread) must not leak into the
# processes the threads start meanwhile.
ENV = dict(os.environ)


class Work:
    """One piece of work: ``fn(tmp_path_factory)`` run once, in a thread, for the fixture ``fixture``."""

    def __init__(self, fixture: str, fn: Callable[[Any], Any], rank: int):
        self.fixture = fixture
        self.rank = rank
        self.fn = fn
        self.thread: threading.Thread | None = None
        self.value: Any = None
        self.error: BaseException | None = None

    def start(self, tmp_path_factory) -> None:
        with _LOCK:
            if self.thread is not None:
                return
            # The session's base directory, made once here: threads that made it first would each
            # make one (pytest-N and pytest-N+1).
            tmp_path_factory.getbasetemp()
            self.thread = threading.Thread(target=self._run, args=(tmp_path_factory,), daemon=True,
                                           name=f"early-{self.fixture}")
            self.thread.start()

    def _run(self, tmp_path_factory) -> None:
        try:
            self.value = self.fn(tmp_path_factory)
        except BaseException as e:  # handed to the fixture, which raises it in the test
            self.error = e

    def result(self, tmp_path_factory) -> Any:
        self.start(tmp_path_factory)
        self.thread.join()
        if self.error is not None:
            raise self.error
        return self.value


def early(fixture: str, rank: int):
    """Register ``fn(tmp_path_factory)`` as the work the fixture ``fixture`` waits for. ``rank``
    orders the waiting tests: those of a lower rank (work that ends sooner) run first."""
    def register(fn):
        _WORK[fixture] = Work(fixture, fn, rank)
        return fn
    return register


def result(fixture: str, tmp_path_factory) -> Any:
    """The value of the work registered for ``fixture`` (started now if it was not yet)."""
    return _WORK[fixture].result(tmp_path_factory)


def running(fixture: str) -> bool:
    """Whether the work registered for ``fixture`` has started and not ended."""
    thread = _WORK[fixture].thread
    return thread is not None and thread.is_alive()


def fixtures() -> set[str]:
    return set(_WORK)


def rank(names) -> int | None:
    """The highest rank of the work that fixtures ``names`` wait for (None: none)."""
    ranks = [_WORK[n].rank for n in names if n in _WORK]
    return max(ranks) if ranks else None


def start(names: set[str], tmp_path_factory) -> None:
    for name in sorted(names & set(_WORK)):
        _WORK[name].start(tmp_path_factory)


def run(cmd: list[str], timeout: float, **kwargs) -> subprocess.CompletedProcess:
    """subprocess.run(cmd, capture_output=True, text=True, timeout=...), terminated at the session's
    end if it still runs then."""
    proc = popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise
    return subprocess.CompletedProcess(cmd, proc.returncode, out, err)


def popen(cmd: list[str], **kwargs) -> subprocess.Popen:
    """subprocess.Popen (environment: ENV unless given), terminated at the session's end if it still
    runs then."""
    kwargs.setdefault("env", ENV)
    proc = subprocess.Popen(cmd, **kwargs)
    _PROCESSES.append(proc)
    return proc


def at_session_end(fn: Callable[[], Any]) -> None:
    _CLEANUPS.append(fn)


def finish() -> None:
    """Terminate what still runs (a session stopped early), wait for the threads, run the clean-ups."""
    for proc in _PROCESSES:
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
    for work in _WORK.values():
        if work.thread is not None:
            work.thread.join(timeout=60)
    for fn in reversed(_CLEANUPS):
        fn()
    _CLEANUPS.clear()
