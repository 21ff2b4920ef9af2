"""The engine as the Python side sees it: its binary, the schemes and kernels it runs
(``arena list``), the study's engine stamp and the binary's build record.

The stamp (results/<study>/engine.version, the input every engine-running rule depends on) is
made from the *content* of the engine sources (:func:`engine_sources`), not from the git commit:
a commit that touches only the README, the docs or the Python side changes nothing in it, so it
reruns nothing, while an uncommitted edit of an engine source changes it at once, so it reruns
every run the engine affects. With ``mode="hash"`` the SHA-256 of the binary is added (for a
binary built elsewhere, or with other compiler flags, than the sources say). The file also says
at which commit that content was first stamped, with ``-dirty`` if the engine's sources differed
from it (as ``arena --version`` says); that line is provenance and reruns nothing.

The build record (``<binary>.sources``, written by scripts/build.sh and the pipeline's build
rule) holds the digest of the sources a successful build started from, so the pipeline plans a
build only when the sources' content has changed since (:func:`built_from_sources`).

    /usr/bin/python3 -m toolbox.engine digest            # the sources' digest
    /usr/bin/python3 -m toolbox.engine record --binary build/bin/arena --digest D
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import os
import subprocess
import sys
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


FIRST_STAMPED = "first stamped at commit "


def engine_commit(root: str | os.PathLike[str] = ROOT) -> str:
    """The commit as ``arena --version`` names it (engine/cmake/write_version.cmake): 12 hex
    digits, ``-dirty`` when engine/ or CMakeLists.txt differ from it; "unknown" outside git."""
    def git(*args: str) -> str:
        try:
            return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                                  timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    commit = git("rev-parse", "--short=12", "HEAD")
    if not commit:
        return "unknown"
    return commit + ("-dirty" if git("status", "--porcelain", "--", "engine", "CMakeLists.txt") else "")


def refresh_stamp(path: str | os.PathLike[str], binary: str | os.PathLike[str] | None = None,
                  mode: str = "sources", root: str | os.PathLike[str] = ROOT) -> tuple[str, bool]:
    """Rewrite the stamp file only if its :func:`stamp_text` changed (its mtime then moves only
    when the engine does), adding the commit it was first stamped at; returns (the file's text,
    whether it was written)."""
    key = stamp_text(binary, mode, root)
    stamp = Path(path)
    if stamp.exists():
        old = stamp.read_text(encoding="utf-8")
        if "".join(line for line in old.splitlines(keepends=True) if not line.startswith(FIRST_STAMPED)) == key:
            return old, False
    text = f"{key}{FIRST_STAMPED}{engine_commit(root)}\n"
    write_text(stamp, text)
    return text, True


# --------------------------------------------------------------------------- the build record
def build_record(binary: str | os.PathLike[str]) -> Path:
    """Where the digest of the sources ``binary`` was built from is kept: ``<binary>.sources``."""
    return Path(f"{os.fspath(binary)}.sources")


def record_build(binary: str | os.PathLike[str], digest: str) -> None:
    """After a successful build: ``binary`` holds the sources whose digest (taken before the
    build started, so that an edit during the build counts as not built) is ``digest``."""
    write_text(build_record(binary), f"{digest}\n")


def built_from_sources(binary: str | os.PathLike[str], root: str | os.PathLike[str] = ROOT) -> bool:
    """Whether ``binary`` exists and its build record names the current sources' digest."""
    record = build_record(binary)
    return (Path(binary).exists() and record.exists()
            and record.read_text(encoding="utf-8").strip() == sources_digest(root))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python3 -m toolbox.engine", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("digest", help="print the engine sources' digest")
    p.add_argument("--root", default=str(ROOT), help="the repository (default: this one)")
    p = sub.add_parser("record", help="write the build record of a binary just built")
    p.add_argument("--binary", required=True)
    p.add_argument("--digest", required=True, help="the digest printed before the build started")
    args = parser.parse_args(argv)
    if args.command == "digest":
        print(sources_digest(args.root))
    else:
        record_build(args.binary, args.digest)
    return 0


if __name__ == "__main__":
    sys.exit(main())
