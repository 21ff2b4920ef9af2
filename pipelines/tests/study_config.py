"""What the pipeline tests share: a private copy of a study config, and Snakemake on it."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
ARENA = ROOT / "build" / "bin" / "arena"  # scripts/test.sh builds it before the Python suites
SNAKEMAKE = shutil.which("snakemake") or "/usr/bin/snakemake"


def snakemake_cmd(workdir: Path, configfile: Path, *args: str) -> list[str]:
    """The study's Snakefile on ``configfile``, its results and logs in ``workdir``."""
    return [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(workdir),
            "--configfile", str(configfile), *args]


def snakemake(workdir: Path, configfile: Path, *args: str, timeout: int = 900) -> subprocess.CompletedProcess:
    return subprocess.run(snakemake_cmd(workdir, configfile, *args), capture_output=True, text=True,
                          timeout=timeout, cwd=workdir)


def private_config(tmp: Path, name: str, **changes) -> Path:
    """Copy configs/<name>.yaml into ``tmp`` with a private scheme dir and no build rule."""
    schemes = tmp / "schemes"
    if not schemes.exists():
        shutil.copytree(ROOT / "configs" / "schemes", schemes)
    cfg = yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text())
    cfg["scheme_dir"] = str(schemes)
    cfg["engine"] = dict(cfg.get("engine") or {}, build=False)
    cfg.update(changes)
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path
