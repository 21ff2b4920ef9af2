"""Continuing an engine run that was stopped before its end (arena exit 3 after SIGTERM).

On SIGTERM arena finishes the current step, writes ``OUTPUT_DIR/restart/restart.bin`` and exits 3;
``arena run --restart DIR`` continues it and ends with the same snapshots and statistics.txt, bit
for bit, as an uninterrupted run at the same thread count (docs/parameters.md, Restarts). The
engine runner (``tools.py run-engine``) uses this module for three things:

1. ``RestartPoint``: start with ``--restart`` when the run directory holds a restart file of the
   *same* run, and afresh otherwise. "Same" is the run's identity, written next to the restart
   file when a fresh run starts: the engine binary (size and mtime), the parameter file's
   content, the IC file it names (size and mtime), the ``--set`` overrides and the thread count.
   A rerun that Snakemake starts because an input changed therefore never continues a stale run.
2. What a continuation needs that Snakemake would delete: a failed job's declared outputs are
   removed, and ``statistics.txt`` is one for the glass rule; the engine appends to it when it
   continues, so a copy is kept in the restart directory and put back.
3. ``EngineControl``: a SIGTERM to the runner goes to the engine; and the handshake with a batch job script (``profiles/slurm/jobscript.sh``) through
   the directory named by ``ARENA_ENGINE_CONTROL``: ``engine.pid`` while the engine runs (the
   script forwards the scheduler's SIGTERM to that process alone), ``exit_code`` when it ends, and a
   ``terminate`` flag the script leaves if the signal came before the engine started.

Nothing here knows about a scheduler. A success, a real failure (exit 1 bad input, 2 numerical
failure) or a timeout discards the restart point: a real failure is never continued.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
from contextlib import contextmanager
from pathlib import Path

import yaml

from toolbox.atomic import write_text

INTERRUPTED = 3  # arena's exit code after SIGTERM, once the restart file is written
IDENTITY = "run-engine.identity.json"
STATISTICS = "statistics.txt"


def _stat(path: str | Path) -> list[int] | None:
    try:
        st = Path(path).stat()
    except OSError:
        return None
    return [st.st_size, st.st_mtime_ns]


class RestartPoint:
    """The restart files of one run directory and whether they belong to this run."""

    def __init__(self, run_dir: Path, arena: str, params: str, sets: list[str], threads: int):
        self.run_dir = Path(run_dir)
        self.restart_dir = self.run_dir / "restart"
        self.arena, self.params, self.sets, self.threads = arena, Path(params), list(sets), threads

    def identity(self) -> dict:
        text = self.params.read_bytes()
        ic = (yaml.safe_load(text) or {}).get("InitialConditions", {}).get("file_name")
        ic_path = (self.params.parent / ic) if ic else None
        return {"arena": [str(Path(self.arena).resolve()), _stat(self.arena)],
                "params_sha256": hashlib.sha256(text).hexdigest(),
                "ic": [str(ic_path), _stat(ic_path)] if ic_path else None,
                "sets": self.sets, "threads": self.threads}

    def resumable(self) -> bool:
        """A restart file exists and was written by this run."""
        have_file = any((self.restart_dir / f).exists() for f in ("restart.bin", "restart.prev.bin"))
        try:
            recorded = json.loads((self.restart_dir / IDENTITY).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return False
        return have_file and recorded == json.loads(json.dumps(self.identity()))

    def prepare(self) -> list[str]:
        """Arguments to add to ``arena run``: ``--restart DIR`` to continue, [] for a fresh start.

        A fresh start removes whatever restart directory is there and records this run's
        identity in a new one (the engine writes its restart files next to it)."""
        if self.resumable():
            stash = self.restart_dir / STATISTICS
            target = self.run_dir / STATISTICS
            if stash.exists() and not target.exists():
                shutil.copy2(stash, target)
            return ["--restart", str(self.restart_dir)]
        shutil.rmtree(self.restart_dir, ignore_errors=True)
        self.restart_dir.mkdir(parents=True)
        (self.restart_dir / IDENTITY).write_text(json.dumps(self.identity(), indent=1) + "\n", encoding="utf-8")
        return []

    def stopped(self) -> None:
        """After exit 3: keep statistics.txt with the restart file (see the module doc, 2)."""
        source = self.run_dir / STATISTICS
        if source.exists():
            shutil.copy2(source, self.restart_dir / STATISTICS)

    def discard(self) -> None:
        """After success (the engine removed its files) or a real failure: nothing to continue."""
        shutil.rmtree(self.restart_dir, ignore_errors=True)


class EngineControl:
    """SIGTERM handling around one engine process, and the job-script handshake (module doc, 3).

    Without ARENA_ENGINE_CONTROL only the signal part applies: a SIGTERM to the runner is passed
    on to the engine, which then stops with a restart file, so the runner lives to report exit 3."""

    def __init__(self) -> None:
        control = os.environ.get("ARENA_ENGINE_CONTROL")
        self.folder = Path(control) if control else None

    def stop_requested(self) -> bool:
        """The job script got its SIGTERM before the engine started (nothing to save yet)."""
        return self.folder is not None and (self.folder / "terminate").exists()

    @contextmanager
    def running(self, proc: subprocess.Popen):
        previous = signal.signal(signal.SIGTERM, lambda *_: proc.send_signal(signal.SIGTERM))
        pid_file = self.folder / "engine.pid" if self.folder is not None else None
        try:
            if pid_file is not None:
                write_text(pid_file, f"{proc.pid}\n")
                if self.stop_requested():  # the signal came while the engine was starting
                    proc.send_signal(signal.SIGTERM)
            yield
        finally:
            signal.signal(signal.SIGTERM, previous)
            if pid_file is not None:
                pid_file.unlink(missing_ok=True)

    def finish(self, code: int | None) -> int | None:
        """The exit code to act on: a death by SIGTERM (before arena installed its handler) is an
        interruption, continued from the last restart file if there is one. Recorded for the
        job script."""
        if code == -signal.SIGTERM:
            code = INTERRUPTED
        if self.folder is not None:
            (self.folder / "exit_code").write_text(f"{code}\n", encoding="utf-8")
        return code
