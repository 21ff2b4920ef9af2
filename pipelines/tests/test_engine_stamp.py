"""The study's engine stamp comes from the engine sources' content (toolbox/engine.py): a commit
that changes no engine source leaves it alone, an uncommitted engine edit changes it."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from toolbox import engine

ROOT = Path(__file__).resolve().parents[2]


def _git(repo: Path, *args: str) -> None:
    subprocess.run(["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                   check=True, capture_output=True)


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
