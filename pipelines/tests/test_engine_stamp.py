"""The study's engine stamp and the binary's build record come from the engine sources' content
(toolbox/engine.py, scripts/build.sh): a commit that changes no engine source leaves both alone,
an uncommitted engine edit changes the stamp and makes the record stale."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from toolbox import engine

ROOT = Path(__file__).resolve().parents[2]


def _git(repo: Path, *args: str) -> None:
    subprocess.run(["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                   check=True, capture_output=True)


def _head(repo: Path) -> str:
    return subprocess.run(["git", "-C", str(repo), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                          text=True, check=True).stdout.strip()


@pytest.fixture
def repo(tmp_path) -> Path:
    """A small repository laid out as this one: CMake files, engine/src, a README, Python."""
    (tmp_path / "engine" / "src" / "sph").mkdir(parents=True)
    (tmp_path / "engine" / "tests").mkdir()
    (tmp_path / "CMakeLists.txt").write_text("project(arena)\n")
    (tmp_path / "engine" / "CMakeLists.txt").write_text("add_executable(arena main.cpp)\n")
    (tmp_path / "engine" / "src" / "main.cpp").write_text("int main() { return 0; }\n")
    (tmp_path / "engine" / "src" / "sph" / "force.hpp").write_text("// force\n")
    (tmp_path / "engine" / "tests" / "test_force.cpp").write_text("// test\n")
    (tmp_path / "README.md").write_text("# arena\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", "-A")
    _git(tmp_path, "commit", "-qm", "first")
    return tmp_path


def test_a_commit_elsewhere_keeps_the_stamp(repo):
    before = engine.stamp_text(mode="sources", root=repo)
    (repo / "README.md").write_text("# arena, a better README\n")
    (repo / "engine" / "tests" / "test_force.cpp").write_text("// more tests\n")
    _git(repo, "commit", "-qam", "README and tests")
    assert engine.stamp_text(mode="sources", root=repo) == before


def test_an_uncommitted_engine_edit_changes_the_stamp_and_undoing_it_restores_it(repo):
    before = engine.stamp_text(mode="sources", root=repo)
    header = repo / "engine" / "src" / "sph" / "force.hpp"
    header.write_text("// force, edited\n")
    edited = engine.stamp_text(mode="sources", root=repo)
    assert edited != before
    _git(repo, "commit", "-qam", "edit")  # committing the same content changes nothing more
    assert engine.stamp_text(mode="sources", root=repo) == edited
    header.write_text("// force\n")
    assert engine.stamp_text(mode="sources", root=repo) == before


def test_new_and_renamed_sources_count(repo):
    before = engine.stamp_text(mode="sources", root=repo)
    new = repo / "engine" / "src" / "sph" / "limiter.hpp"
    new.write_text("// limiter\n")  # untracked, but compiled once an include names it
    with_new = engine.stamp_text(mode="sources", root=repo)
    assert with_new != before
    new.rename(repo / "engine" / "src" / "limiter.hpp")
    assert engine.stamp_text(mode="sources", root=repo) not in (before, with_new)


def test_hash_mode_adds_the_binary(repo, tmp_path):
    binary = tmp_path / "arena"
    binary.write_bytes(b"\x7fELF one")
    one = engine.stamp_text(binary, "hash", repo)
    assert one.startswith(engine.stamp_text(mode="sources", root=repo)) and "binary sha256" in one
    binary.write_bytes(b"\x7fELF two")
    assert engine.stamp_text(binary, "hash", repo) != one


def test_refresh_rewrites_only_a_changed_stamp(repo, tmp_path):
    stamp = tmp_path / "study" / "engine.version"
    text, written = engine.refresh_stamp(stamp, root=repo)
    assert written and stamp.read_text() == text
    mtime = stamp.stat().st_mtime_ns
    assert engine.refresh_stamp(stamp, root=repo) == (text, False)
    assert stamp.stat().st_mtime_ns == mtime


def test_the_repository_stamp_covers_its_engine_sources():
    sources = {p.relative_to(ROOT).as_posix() for p in engine.engine_sources(ROOT)}
    assert {"CMakeLists.txt", "engine/CMakeLists.txt", "engine/src/main.cpp"} <= sources
    assert not any(s.startswith(("engine/tests/", "docs/", "README")) for s in sources)


def test_a_readme_commit_rewrites_no_stamp_and_an_engine_edit_does_with_its_dirty_flag(repo, tmp_path):
    stamp = tmp_path / "study" / "engine.version"
    text, written = engine.refresh_stamp(stamp, root=repo)
    assert written and text.endswith(f"first stamped at commit {_head(repo)}\n")
    mtime = stamp.stat().st_mtime_ns
    (repo / "README.md").write_text("# arena, reworded\n")
    _git(repo, "commit", "-qam", "README only")
    assert engine.refresh_stamp(stamp, root=repo) == (text, False) and stamp.stat().st_mtime_ns == mtime
    (repo / "engine" / "src" / "main.cpp").write_text("int main() { return 1; }\n")
    edited, written = engine.refresh_stamp(stamp, root=repo)
    assert written and edited != text and edited.endswith(f"first stamped at commit {_head(repo)}-dirty\n")
    # Committing the edit changes no engine content: nothing to rerun, the stamp stays as it is.
    _git(repo, "commit", "-qam", "engine edit")
    assert engine.refresh_stamp(stamp, root=repo) == (edited, False)


def test_a_stamp_without_the_provenance_line_is_kept(repo, tmp_path):
    stamp = tmp_path / "engine.version"
    stamp.write_text(engine.stamp_text(mode="sources", root=repo))  # as written before that line
    assert engine.refresh_stamp(stamp, root=repo)[1] is False


# A stand-in for cmake: `cmake --build DIR` links DIR/bin/arena only if it is missing.
FAKE_CMAKE = """#!/bin/sh
if [ "$1" = "--build" ]; then mkdir -p "$2/bin"; [ -e "$2/bin/arena" ] || echo built > "$2/bin/arena"; fi
"""


def test_build_sh_records_the_sources_it_built_so_only_an_engine_edit_asks_for_a_build(repo, tmp_path):
    (repo / "scripts").mkdir()
    shutil.copy2(ROOT / "scripts" / "build.sh", repo / "scripts" / "build.sh")
    shutil.copytree(ROOT / "toolbox", repo / "toolbox", ignore=shutil.ignore_patterns("__pycache__"))
    fake = tmp_path / "fakebin"
    fake.mkdir()
    (fake / "cmake").write_text(FAKE_CMAKE)
    (fake / "cmake").chmod(0o755)
    env = dict(os.environ, PATH=f"{fake}:{os.environ['PATH']}")
    subprocess.run(["bash", str(repo / "scripts" / "build.sh")], env=env, check=True, capture_output=True)
    binary = repo / "build" / "bin" / "arena"
    assert engine.build_record(binary).read_text().strip() == engine.sources_digest(repo)
    assert engine.built_from_sources(binary, repo)
    # A source no target compiles, newer than the binary: no build (scripts/build.sh used to
    # touch the binary for this); nor after a README commit.
    os.utime(binary, (1, 1))
    (repo / "README.md").write_text("# arena, reworded\n")
    _git(repo, "commit", "-qam", "README only")
    assert engine.built_from_sources(binary, repo)
    (repo / "engine" / "src" / "sph" / "force.hpp").write_text("// force, edited\n")
    assert not engine.built_from_sources(binary, repo)
    subprocess.run(["bash", str(repo / "scripts" / "build.sh")], env=env, check=True, capture_output=True)
    assert engine.built_from_sources(binary, repo) and binary.stat().st_mtime == 1  # no touch
    binary.unlink()
    assert not engine.built_from_sources(binary, repo)
