"""A private copy of a study config for the pipeline tests (shared by test_pipeline and test_slurm)."""

from __future__ import annotations

import shutil
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]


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
