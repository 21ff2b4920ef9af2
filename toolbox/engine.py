"""The engine as the Python side sees it: its binary, the schemes and kernels it runs
(``arena list``), and the study's engine stamp.

The stamp (results/<study>/engine.version, the input every engine-running rule depends on) is
made from the *content* of the engine sources (:func:`engine_sources`), not from the git commit:
a commit that touches only the README, the docs or the Python side changes nothing in it, so it
reruns nothing, while an uncommitted edit of an engine source changes it at once, so it reruns
every run the engine affects. With ``mode="hash"`` the SHA-256 of the binary is added (for a
binary built elsewhere, or with other compiler flags, than the sources say).
"""

from __future__ import annotations

import functools
import hashlib
import os
import subprocess
from pathlib import Path

from toolbox.atomic import write_text

ROOT = Path(__file__).resolve().parent.parent
# "version" is the former name of "sources" (the stamp was `arena --version`); still accepted.
STAMP_MODES = ("sources", "hash", "version")


class EngineError(RuntimeError):
    """The engine binary is missing or does not answer ``arena list``."""


def arena_binary() -> Path:
    """The engine binary: ``$ARENA_BINARY`` if set, else build/bin/arena of this repository."""
    return Path(os.environ.get("ARENA_BINARY") or ROOT / "build" / "bin" / "arena")


@functools.lru_cache(maxsize=None)
def _listing(binary: str) -> dict[str, tuple[str, ...]]:
    try:
        text = subprocess.run([binary, "list"], capture_output=True, text=True, timeout=30,
                              check=True).stdout
    except (OSError, subprocess.SubprocessError) as err:
        raise EngineError(f"{binary} list: {err}") from err
    sections: dict[str, list[str]] = {}
    current = None
    for line in text.splitlines():
        if line and not line[0].isspace() and line.rstrip().endswith(":"):
            current = sections.setdefault(line.strip()[:-1], [])
        elif current is not None and line.split():
            current.append(line.split()[0])
    return {k: tuple(v) for k, v in sections.items()}


def listing(section: str, binary: str | os.PathLike[str] | None = None) -> tuple[str, ...]:
    """The names of one section ("schemes" or "kernels") of ``arena list``, in its order."""
    names = _listing(str(binary or arena_binary())).get(section, ())
    if not names:
        raise EngineError(f"{binary or arena_binary()} list: no {section}")
    return names


def schemes(binary: str | os.PathLike[str] | None = None) -> tuple[str, ...]:
    """The schemes the engine runs, in ``arena list`` order. Without a working binary (a fresh
    checkout, or analysis on a machine without the engine): the repository's scheme parameter
    files, configs/schemes/<scheme>.yaml, in alphabetical order."""
    try:
        return listing("schemes", binary)
    except EngineError:
        files = sorted(p.stem for p in (ROOT / "configs" / "schemes").glob("*.yaml"))
        if not files:
            raise
        return tuple(files)


def scheme_rank(scheme: str) -> int:
    """Sort key of a scheme: its place in :func:`schemes` (unknown ones last)."""
    order = schemes()
    return order.index(scheme) if scheme in order else len(order)


# ---------------------------------------------------------------------------------- the stamp
def engine_sources(root: str | os.PathLike[str] = ROOT) -> list[Path]:
    """Every file the engine binary is built from: the CMake files and everything under
    engine/src (headers, sources, templates of generated files), sorted."""
    root = Path(root)
    files = [root / "CMakeLists.txt", root / "engine" / "CMakeLists.txt"]
    files += [p for p in (root / "engine" / "src").rglob("*")
              if p.is_file() and not p.name.startswith(".") and "__pycache__" not in p.parts]
    if (root / "engine" / "cmake").is_dir():
        files += [p for p in (root / "engine" / "cmake").rglob("*") if p.is_file()]
    return sorted(p for p in files if p.exists())


def sources_digest(root: str | os.PathLike[str] = ROOT) -> str:
    """SHA-256 over the engine sources' relative paths and contents (working tree, committed or
    not: an uncommitted edit changes it, a commit of other files does not)."""
    root = Path(root)
    digest = hashlib.sha256()
    for path in engine_sources(root):
        data = path.read_bytes()
        digest.update(f"{path.relative_to(root)}\0{len(data)}\0".encode())
        digest.update(data)
    return digest.hexdigest()


def stamp_text(binary: str | os.PathLike[str] | None = None, mode: str = "sources",
               root: str | os.PathLike[str] = ROOT) -> str:
    """The study's engine stamp: the sources' digest (and, mode "hash", the binary's SHA-256)."""
    if mode not in STAMP_MODES:
        raise ValueError(f"engine.stamp: {mode!r} (one of {', '.join(STAMP_MODES)})")
    text = f"engine sources sha256 {sources_digest(root)}\n"
    if mode == "hash":
        binary = Path(binary or arena_binary())
        text += f"binary sha256 {hashlib.sha256(binary.read_bytes()).hexdigest()}\n"
    return text


def refresh_stamp(path: str | os.PathLike[str], binary: str | os.PathLike[str] | None = None,
                  mode: str = "sources", root: str | os.PathLike[str] = ROOT) -> tuple[str, bool]:
    """Rewrite the stamp file only if its text changed (its mtime then moves only when the
    engine does); returns (text, whether it was written)."""
    text = stamp_text(binary, mode, root)
    stamp = Path(path)
    if stamp.exists() and stamp.read_text(encoding="utf-8") == text:
        return text, False
    write_text(stamp, text)
    return text, True
