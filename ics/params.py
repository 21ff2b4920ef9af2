"""Writer of engine parameter files (YAML, SWIFT-like sections; docs/formats.md).

The YAML is emitted by hand (no dependency): sections in block style, one ``key: value``
per line, lists in flow style, strings double-quoted, floats always with a decimal point
(so both yaml-cpp and PyYAML read them as numbers).
"""
from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from typing import Any

from . import DEFAULT_CFL, DEFAULT_ETA, KERNELS, SCHEMES, ICError, __version__
from .atomic import write_text_atomic

Params = dict[str, dict[str, Any]]


def _scalar(value: Any) -> str:
    """Format one YAML scalar or flow list."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ICError(f"non-finite parameter value {value}")
        text = repr(value)
        if "e" in text:
            mantissa, exponent = text.split("e")
            if "." not in mantissa:
                mantissa += ".0"
            if exponent[0] not in "+-":
                exponent = "+" + exponent
            text = f"{mantissa}e{exponent}"
        elif "." not in text:
            text += ".0"
        return text
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_scalar(v) for v in value) + "]"
    raise ICError(f"cannot write parameter value {value!r}")


def to_yaml(params: Params, comment: str = "") -> str:
    """Return the YAML text of ``params`` (section -> key -> value)."""
    lines = [f"# {line}" for line in comment.splitlines()]
    for section, keys in params.items():
        lines.append(f"{section}:")
        for key, value in keys.items():
            lines.append(f"  {key}: {_scalar(value)}")
        lines.append("")
    return "\n".join(lines)


def relative_to_params(target: str | os.PathLike[str], params_path: str | os.PathLike[str]) -> str:
    """Path of ``target`` relative to the directory of the parameter file ``params_path``."""
    base = os.path.dirname(os.path.abspath(os.fspath(params_path)))
    return os.path.relpath(os.path.abspath(os.fspath(target)), base)


def check_scheme_kernel(scheme: str, kernel: str) -> None:
    """Raise ICError unless the scheme and kernel names are known to the engine."""
    if scheme not in SCHEMES:
        raise ICError(f"unknown scheme {scheme!r} (one of {', '.join(SCHEMES)})")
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
    write_text_atomic(path, to_yaml(params, comment))
