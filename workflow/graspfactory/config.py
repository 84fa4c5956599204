"""Loading and validating the configuration and the specs (config, gripper, manifest schemas).

The schemas are package data: their one source is ``workflow/graspfactory/schemas/*.yaml``, read
with :mod:`importlib.resources`, so that an installed wheel validates exactly as a checkout does
(the Snakefile validates its config with :func:`validate` against the same file).
"""

from __future__ import annotations

import copy
import os
from importlib.resources import files
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import yaml
from jsonschema import Draft202012Validator, validators

from .errors import ConfigError

SCHEMA_DIR: Traversable = files("graspfactory") / "schemas"
CONFIG_SCHEMA = SCHEMA_DIR / "config.schema.yaml"
GRIPPER_SCHEMA = SCHEMA_DIR / "gripper.schema.yaml"
MANIFEST_SCHEMA = SCHEMA_DIR / "manifest.schema.yaml"


def _with_defaults(cls):
    validate_props = cls.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, sub in properties.items():
                if "default" in sub and name not in instance:
                    instance[name] = _copy(sub["default"])
        yield from validate_props(validator, properties, instance, schema)

    return validators.extend(cls, {"properties": set_defaults})


def _copy(x):
    return copy.deepcopy(x)  # a default is plain YAML data: lists, dicts, scalars


DefaultFillingValidator = _with_defaults(Draft202012Validator)


def load_schema(path: str | os.PathLike | Traversable) -> dict:
    """A schema, from a path or a package resource (:data:`CONFIG_SCHEMA`, ...)."""
    text = path.read_text() if isinstance(path, Traversable) else Path(path).read_text()
    return _yaml_load(text)


#: libyaml's safe loader where PyYAML was built with it (the wheels are): the same documents, read
#: about ten times faster than by the pure-Python loader (the config schema: 0.3 CPU-s in every job)
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _yaml_load(text):
    return yaml.load(text, Loader=_SAFE_LOADER)


def _violation(e) -> str:
    """One schema violation as ``key: what is wrong (schema: the constraint)``."""
    path = [str(p) for p in e.absolute_path]
    if e.validator == "additionalProperties" and isinstance(e.instance, dict):
        known = e.schema.get("properties", {})
        extra = sorted(str(k) for k in e.instance if k not in known)
        return f"{'/'.join(path + [', '.join(extra)])}: not a key of this section (schema: additionalProperties false)"
    if e.validator == "required":
        missing = [k for k in e.validator_value if isinstance(e.instance, dict) and k not in e.instance]
        return f"{'/'.join(path + missing[:1]) or '<top level>'}: required, missing (schema: required)"
    return f"{'/'.join(path) or '<top level>'}: {e.message} (schema: {e.validator})"


#: One validator per schema file (by its path), made once per process: the manifest validates each
#: of its rows, and reading the schema again for each row took 4.7 ms (104 s for 33,710 objects, at
#: every Snakemake start and in every import job). The schema files are package data, fixed for the
#: process's life.
_VALIDATORS: dict[str, Any] = {}


def _validator(schema_path: str | os.PathLike | Traversable):
    key = str(schema_path)
    if key not in _VALIDATORS:
        _VALIDATORS[key] = DefaultFillingValidator(load_schema(schema_path))
    return _VALIDATORS[key]


def validate(instance: Any, schema_path: str | os.PathLike | Traversable, what: str) -> Any:
    """Validate ``instance`` in place against a schema, filling defaults. Raises a
    :class:`~graspfactory.errors.ConfigError` whose message is one line: the first violation (by
    key) and how many more there are; ``errors`` lists them all."""
    v = _validator(schema_path)
    errors = [_violation(e) for e in sorted(v.iter_errors(instance), key=lambda e: [str(p) for p in e.absolute_path])]
    if errors:
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        raise ConfigError(f"invalid {what}: {errors[0]}{more}", [f"{what}: {x}" for x in errors])
    return instance


def load_config(path: str | os.PathLike | None = None, overrides: dict | None = None) -> dict:
    """Read a config file (or an empty one), apply overrides, validate and fill defaults."""
    cfg: dict = {}
    if path is not None:
        with open(path) as f:
            cfg = _yaml_load(f.read()) or {}
    if overrides:
        cfg.update(overrides)
    return validate(cfg, CONFIG_SCHEMA, f"config {path or '<defaults>'}")
