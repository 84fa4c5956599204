"""The config schema as the reference of every setting: each has a unit and a source, the
descriptions say what a setting does (no commit hashes, no issue numbers, no paths that are gone),
config.yaml's values are the defaults (one deliberate exception), and the generated
configuration page (bench/_config_page.py) covers every setting."""

from __future__ import annotations

import re
import sys

import pytest
import yaml
from conftest import REPO, bench_module
from graspfactory.config import CONFIG_SCHEMA, load_config, load_schema, validate

SCHEMA = load_schema(CONFIG_SCHEMA)

#: config.yaml values that differ from the schema's default on purpose (and why). Any other
#: difference is a default written twice that has drifted.
OVERRIDES = {
    # fewer evaluated grasps than the schema's default, to keep the default run within its time
    ("evaluate", "max_grasps"),
}


def _settings(node: dict, path: tuple[str, ...] = ()):
    """(dotted path, node) of every setting: every key under ``properties`` that is not a section
    (an object of further settings, whose default is ``{}``)."""
    for key, sub in node.get("properties", {}).items():
        p = path + (key,)
        if "properties" in sub and sub.get("default", {}) == {}:
            yield from _settings(sub, p)
        else:
            yield p, sub


SETTINGS = list(_settings(SCHEMA))
IDS = [".".join(p) for p, _ in SETTINGS]


def _texts(node, path=()):
    """Every description and x- text of the schema, with where it is."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k in ("description", "x-source", "x-unit") and isinstance(v, str):
                yield "/".join(path + (k,)), v
            else:
                yield from _texts(v, path + (str(k),))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _texts(v, path + (str(i),))


TEXTS = list(_texts(SCHEMA))


def test_the_schema_has_its_settings():
    assert len(SETTINGS) > 100
    assert {"seed", "repair.max_offset_mm", "evaluate.friction", "evaluate.robust.trials",
            "evaluate.mujoco.solimp", "evaluate.protocols", "split.fractions"} <= set(IDS)


@pytest.mark.parametrize("path,node", SETTINGS, ids=IDS)
def test_every_setting_has_a_default_a_unit_a_source_and_a_description(path, node):
    assert "default" in node, "validation fills every setting"
    for key in ("x-unit", "x-source", "description"):
        assert isinstance(node.get(key), str) and node[key].strip(), f"{key} missing or empty"


@pytest.mark.parametrize("path,node", SETTINGS, ids=IDS)
def test_a_unit_in_the_name_is_the_unit(path, node):
    name = path[-1]
    if name.endswith("_mm"):
        assert node["x-unit"] == "mm"
    elif name.endswith("_deg"):
        assert node["x-unit"] == "deg"


def test_no_text_carries_a_commit_hash_an_issue_number_or_a_stale_path():
    hashlike = re.compile(r"(?<![\w.])[0-9a-f]{7,40}(?![\w.])")
    history = re.compile(r"\bcommit\b|\bissue\s*#?\d+|#\d+\b", re.IGNORECASE)
    for where, text in TEXTS:
        assert not hashlike.search(text), f"{where}: {hashlike.search(text).group(0)!r}"
        assert not history.search(text), f"{where}: {history.search(text).group(0)!r}"
        for p in re.findall(r"\b((?:bench|tests|workflow)/[\w/]+\.py)\b", text):
            assert (REPO / p).is_file(), f"{where}: {p} does not exist"


def _get(cfg: dict, path: tuple[str, ...]):
    for k in path:
        if not isinstance(cfg, dict) or k not in cfg:
            return KeyError
        cfg = cfg[k]
    return cfg


def test_config_yaml_sets_the_schema_defaults():
    cfg = yaml.safe_load((REPO / "config.yaml").read_text())
    checked, differ = 0, set()
    for path, node in SETTINGS:
        value = _get(cfg, path)
        if value is KeyError:
            continue
        checked += 1
        if value != node["default"]:
            differ.add(path)
    assert checked > 20
    assert differ == OVERRIDES, "config.yaml and the schema's defaults differ (update one, or OVERRIDES with why)"


@pytest.mark.parametrize("name", ["config.yaml", "config.paper.yaml"])
def test_the_shipped_configs_validate(name):
    cfg = load_config(REPO / name)
    assert cfg["evaluate"]["robust"]["trials"] >= 1


def test_extension_keywords_do_not_change_validation():
    """The schema is valid JSON Schema, and the config it fills is the same with the x- keywords
    and the descriptions taken out."""
    from graspfactory.config import DefaultFillingValidator
    from jsonschema import Draft202012Validator

    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in ("description", "x-unit", "x-source")}
        return [strip(v) for v in x] if isinstance(x, list) else x

    Draft202012Validator.check_schema(SCHEMA)
    for name in ("config.yaml", "config.paper.yaml"):
        filled = validate(yaml.safe_load((REPO / name).read_text()), CONFIG_SCHEMA, name)
        bare = yaml.safe_load((REPO / name).read_text())
        DefaultFillingValidator(strip(SCHEMA)).validate(bare)
        assert filled == bare


def test_the_configuration_page_covers_every_setting():
    try:
        page = bench_module("_config_page.py").render_configuration()
    finally:
        sys.modules.pop("benchmod__config_page", None)
    anchors = re.findall(r"^### `([\w.]+)` \{ #([\w.]+) \}$", page, re.MULTILINE)
    assert [a for a, _ in anchors] == [b for _, b in anchors]
    assert sorted(a for a, _ in anchors) == sorted(IDS)
    for dotted in IDS:
        entry = page.split(f"{{ #{dotted} }}\n", 1)[1].split("\n### ", 1)[0]
        assert "Source: " in entry and "Unit: " in entry, dotted
