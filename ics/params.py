"""Writer of engine parameter files (YAML, SWIFT-like sections; docs/formats.md).

Written with PyYAML (Debian's python3-yaml); yaml-cpp in the engine and PyYAML read every value
back as written.
"""
from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import yaml

from toolbox.atomic import write_text
from toolbox.engine import schemes

from . import DEFAULT_CFL, DEFAULT_ETA, KERNELS, ICError, __version__

Params = dict[str, dict[str, Any]]


def _plain(value: Any) -> Any:
    """``value`` as the plain Python type PyYAML's safe dumper writes (numpy scalars are floats
    and ints subclasses or not; a non-finite number is an error, not ``.inf`` in the file)."""
    if isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)) or hasattr(value, "dtype"):
        number = value.item() if hasattr(value, "item") else value
        if isinstance(number, float) and not math.isfinite(number):
            raise ICError(f"non-finite parameter value {value}")
        return number
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    raise ICError(f"cannot write parameter value {value!r}")


def to_yaml(params: Params, comment: str = "") -> str:
    """Return the YAML text of ``params`` (section -> key -> value): sections in block style,
    lists of numbers in flow style, floats always with a decimal point or exponent (PyYAML
    writes ``repr``, so every float reads back exactly)."""
    header = "".join(f"# {line}\n" for line in comment.splitlines())
    return header + yaml.safe_dump(_plain(params), sort_keys=False, default_flow_style=None, width=1000)


def relative_to_params(target: str | os.PathLike[str], params_path: str | os.PathLike[str]) -> str:
    """Path of ``target`` relative to the directory of the parameter file ``params_path``."""
    base = os.path.dirname(os.path.abspath(os.fspath(params_path)))
    return os.path.relpath(os.path.abspath(os.fspath(target)), base)


def check_scheme_kernel(scheme: str, kernel: str) -> None:
    """Raise ICError unless the scheme and kernel names are known to the engine."""
    if scheme not in schemes():
        raise ICError(f"unknown scheme {scheme!r} (one of {', '.join(schemes())})")
    if kernel not in KERNELS:
        raise ICError(f"unknown kernel {kernel!r} (one of {', '.join(KERNELS)})")


def build_params(
    *,
    params_path: str | os.PathLike[str],
    ic_path: str | os.PathLike[str],
    scheme: str,
    kernel: str,
    basename: str,
    output_dir: str,
    time_end: float,
    dt_min: float,
    dt_max: float,
    limiter: bool,
    periodic: bool,
    stats_dt: float,
    output_list: Sequence[float] = (),
    eta: float = DEFAULT_ETA,
    cfl: float = DEFAULT_CFL,
    damping_time: float = 0.0,
    gravity: bool = False,
    grav_constant: float = 1.0,
    softening: float = 0.001,
    h_max: float | None = None,
) -> Params:
    """Assemble the parameter sections of docs/formats.md.

    Times are in code time units, lengths in code length units. ``ic_path`` is written
    relative to the parameter file's directory; ``output_dir`` is written verbatim (the
    engine resolves a relative one against the parameter file's directory).
    """
    check_scheme_kernel(scheme, kernel)
    if not (time_end > 0 and 0 < dt_min <= dt_max and stats_dt > 0 and eta > 0 and cfl > 0):
        raise ICError("need time_end > 0, 0 < dt_min <= dt_max, stats_dt > 0, eta > 0, cfl > 0")
    if not output_dir:
        raise ICError("empty output directory")
    sph: dict[str, Any] = {"resolution_eta": float(eta), "CFL_condition": float(cfl)}
    if h_max is not None:
        sph["h_max"] = float(h_max)
    return {
        "Scheme": {"name": scheme, "kernel": kernel},
        "SPH": sph,
        "TimeIntegration": {
            "time_begin": 0.0,
            "time_end": float(time_end),
            "dt_min": float(dt_min),
            "dt_max": float(dt_max),
            "timestep_limiter": bool(limiter),
        },
        "InitialConditions": {"file_name": relative_to_params(ic_path, params_path),
                              "periodic": bool(periodic)},
        "Snapshots": {"basename": basename, "output_dir": output_dir,
                      "output_list": [float(t) for t in output_list]},
        "Statistics": {"delta_time": float(stats_dt)},
        "Relaxation": {"damping_time": float(damping_time)},
        "Gravity": {"enabled": bool(gravity), "G": float(grav_constant), "softening": float(softening)},
    }


def write_params(path: str | os.PathLike[str], params: Params, what: str) -> None:
    """Write ``params`` as YAML to ``path`` atomically; ``what`` goes into the header comment."""
    comment = f"SPH Arena parameter file written by ics {__version__}: {what}"
    write_text(path, to_yaml(params, comment))
