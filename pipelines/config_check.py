"""The study config is checked before Snakemake plans anything: first against
pipelines/config.schema.yaml (``snakemake.utils.validate``, i.e. Debian's python3-jsonschema),
then every scheme and kernel name against what the engine runs (``arena list``). A bad config
fails in well under two seconds with **one** line that names the key and the allowed values
(:class:`ConfigError`; pipelines/common.smk prints it and exits 1), never a traceback and never a
plan of jobs for a scheme that does not exist.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping
from typing import Any

SCHEMA = __file__.rsplit("/", 1)[0] + "/config.schema.yaml"


class ConfigError(ValueError):
    """A bad study config (the message is the one line to print)."""


def _key(path: Iterable[Any]) -> str:
    return ".".join(str(p) for p in path) or "(top level)"


def _allowed(schema: Mapping[str, Any]) -> str:
    """What ``schema`` accepts, in words."""
    if "enum" in schema:
        return "one of " + ", ".join(map(str, schema["enum"]))
    if "description" in schema:
        return schema["description"]
    types = schema.get("type")
    words = " or ".join(types) if isinstance(types, list) else str(types or "a valid value")
    if "minimum" in schema:
        words += f" >= {schema['minimum']}"
    if "exclusiveMinimum" in schema:
        words += f" > {schema['exclusiveMinimum']}"
    if "pattern" in schema:
        words += f" matching {schema['pattern']}"
    return words


def typed(value: Any) -> Any:
    """A `--config` value with YAML types: Snakemake parses nested values with YAML's BaseLoader,
    so `--config 'glass={seed: 1}'` gives the *string* "1". Every string leaf that YAML reads as
    a number, a boolean or null becomes one. (Snakemake merges the config files into the same
    dict, so their strings pass here too; only those that look like numbers change type.)"""
    import yaml

    if isinstance(value, Mapping):
        return {k: typed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [typed(v) for v in value]
    if isinstance(value, str):
        try:
            scalar = yaml.safe_load(value)
        except yaml.YAMLError:
            return value
        return scalar if isinstance(scalar, (bool, int, float, type(None))) and value.strip() else value
    return value


def one_line(error: Any) -> str:
    """One line from a jsonschema ValidationError: the key, what it has, what it may have."""
    key = _key(error.absolute_path)
    schema = error.schema if isinstance(error.schema, Mapping) else {}
    if error.validator == "additionalProperties":
        known = sorted(schema.get("properties") or []) + sorted(schema.get("patternProperties") or [])
        extra = sorted(set(error.instance) - set(schema.get("properties") or {}))
        where = "" if key == "(top level)" else f" under {key}"
        near = difflib.get_close_matches(str(extra[0]), known, n=1) if extra else []
        hint = f"did you mean {near[0]}? " if near else ""
        return f"config: unknown key {', '.join(map(repr, extra))}{where} ({hint}known: {', '.join(known)})"
    if error.validator == "required":
        return f"config {key}: {error.message}"
    if error.validator in ("oneOf", "anyOf") and error.context:
        # The branch that got furthest into the value says most (e.g. a list with a bad item).
        deepest = max(error.context, key=lambda e: len(e.absolute_path))
        if len(deepest.absolute_path) > len(error.absolute_path):
            return one_line(deepest)
    parent = error.parent  # a failed branch of oneOf/anyOf: the alternatives are described above it
    while parent is not None and list(parent.absolute_path) == list(error.absolute_path):
        if isinstance(parent.schema, Mapping) and "description" in parent.schema:
            schema = parent.schema
            break
        parent = parent.parent
    return f"config {key}: {error.instance!r} is not allowed ({_allowed(schema)})"


def validate_schema(config: dict[str, Any], schema: str = SCHEMA) -> None:
    """Check ``config`` against the schema; raise ConfigError with one line."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    try:
        validate(config, schema, set_default=False)
    except WorkflowError as err:
        cause = err.__context__
        if cause is None or not hasattr(cause, "absolute_path"):
            raise ConfigError(f"config: {str(err).splitlines()[-1]}") from None
        raise ConfigError(one_line(cause)) from None


def check_names(cfg: Mapping[str, Any], schemes: Iterable[str], kernels: Iterable[str] | None) -> None:
    """Every scheme and kernel the (merged) config names must be one the engine runs.
    ``kernels`` None: unknown (no engine binary yet); kernels are then not checked."""
    schemes, choices = tuple(schemes), ("available", "all")

    def check(key: str, value: Any, names: tuple[str, ...] | None, extra: tuple[str, ...] = ()) -> None:
        if names is None or value is None or value in extra:
            return
        for i, name in enumerate([value] if isinstance(value, str) else value):
            if name not in names:
                where = key if isinstance(value, str) else f"{key}.{i}"
                allowed = ", ".join(names + extra)
                raise ConfigError(f"config {where}: {name!r} is not one of `arena list`: {allowed}")

    kernels = tuple(kernels) if kernels is not None else None
    check("schemes", cfg.get("schemes"), schemes, choices)
    check("kernels", cfg.get("kernels"), kernels)
    check("glass.scheme", (cfg.get("glass") or {}).get("scheme"), schemes)
    check("report.muted", (cfg.get("report") or {}).get("muted"), schemes)
    scans = cfg.get("scan") or []
    for i, scan in enumerate([scans] if isinstance(scans, Mapping) else scans):
        check(f"scan.{i}.schemes", scan.get("schemes"), schemes, choices)
        check(f"scan.{i}.kernels", scan.get("kernels"), kernels)
    stress = cfg.get("stress") or {}
    check("stress.schemes", stress.get("schemes"), schemes, choices)
    check("stress.kernels", stress.get("kernels"), kernels)
    for scheme, names in (stress.get("kernels_by_scheme") or {}).items():
        check("stress.kernels_by_scheme", [scheme], schemes)
        check(f"stress.kernels_by_scheme.{scheme}", names, kernels)
