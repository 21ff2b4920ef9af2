"""What the ``ics`` and ``analysis`` command lines share: a usage error is one line and exit
status 1 (as every bad input, in the engine too), and argument types that name the bound."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any, NoReturn

import yaml


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line, ``PROG [COMMAND]: error: MESSAGE``, and exit
    status 1. Give it to ``add_subparsers(parser_class=...)`` too."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog.replace('python3 -m ', '')}: error: {message}\n")
        raise SystemExit(1)


def positive_int(text: str) -> int:
    """An integer >= 1 (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def _finite_float(text: str, above_zero: bool) -> float:
    """A finite number > 0 (``above_zero``) or >= 0; the argparse error says which."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (math.isfinite(value) and (value > 0 if above_zero else value >= 0)):
        raise argparse.ArgumentTypeError(f"must be a finite number {'>' if above_zero else '>='} 0, got {text}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (argparse type)."""
    return _finite_float(text, above_zero=True)


def non_negative_float(text: str) -> float:
    """A finite number >= 0 (argparse type)."""
    return _finite_float(text, above_zero=False)


def read_yaml(path: str | Path) -> Any:
    """A YAML file's content; a file that is not YAML raises ValueError in one line naming it."""
    try:
        return yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except yaml.YAMLError as err:
        raise ValueError(f"{path}: not YAML: {' '.join(str(err).split())}") from None
