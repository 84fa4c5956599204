"""Render every measured figure of the docs from the committed, stamped results in bench/results/.

    python bench/render_docs.py           # rewrite docs/*.md (and README.md) in place
    python bench/render_docs.py --check   # exit 1, with a diff, when a page differs from its rendering

A figure in a page sits between two markers; the text between them is what this script writes
there, nothing else (an edit by hand there fails ``--check``, which the tests run):

- a figure in a sentence: ``<!-- fig RESULT PATH FORMAT -->0.710<!-- /fig -->`` (never at the start
  of a line: Markdown would take the line for an HTML block and break the paragraph)
- a table: ``<!-- table RESULT PATH COLUMNS -->`` ... ``<!-- /table -->`` on lines of their own
- a generated block: ``<!-- block NAME -->`` ... ``<!-- /block -->`` (the configuration reference,
  the results' provenance, the cited constants; see ``BLOCKS``)

``RESULT`` is a file of bench/results/ without ``.json``, or ``cited`` for bench/cited.yaml (figures
from elsewhere: the paper's, ACRONYM's, each with its source). ``PATH`` walks the JSON: dotted keys,
list indices (``rows.0``) and selectors of a list of objects (``rows[object=axle,gripper=franka_panda]``
takes the one row with those values; ``rows[gripper=franka_panda]*`` keeps all of them, for a table).
``FORMAT`` is a Python format spec (``.3f``, ``.1%``, ``d``, ``.0f``), ``n`` for a whole number with
thousands separators (247,808), or ``-`` for the value as it is (an object of counts as
``name count, ...``).
A table's ``COLUMNS`` is ``key:format`` items joined by commas, an item ``key:format=Header`` to name
its column; its PATH must give a list of objects (or an object of objects: one row per key, ``_key``
its name).
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import sys
from pathlib import Path

import yaml

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
RESULTS = BENCH / "results"
CITED = BENCH / "cited.yaml"
PAGES = [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]

# a marker's text never runs past another opening marker of its kind: one whose closing marker is
# missing is then refused (below), not closed by the next one's, which would swallow the text between
FIG = re.compile(r"<!-- fig (\S+) (\S+) (\S+) -->((?:(?!<!-- fig ).)*?)<!-- /fig -->", re.S)
TABLE = re.compile(r"(<!-- table (\S+) (\S+) (\S+) -->\n)((?:(?!<!-- table ).)*?)(<!-- /table -->)", re.S)
BLOCK = re.compile(r"(<!-- block (\S+) -->\n)((?:(?!<!-- block ).)*?)(<!-- /block -->)", re.S)
SELECT = re.compile(r"^(\w+)\[([^\]]*)\](\*?)$")


class RenderError(Exception):
    pass


def _load(name: str, cache: dict) -> object:
    if name not in cache:
        if name == "cited":
            cache[name] = yaml.safe_load(CITED.read_text())
        else:
            path = RESULTS / f"{name}.json"
            if not path.exists():
                raise RenderError(f"no committed result bench/results/{name}.json")
            cache[name] = json.loads(path.read_text())
    return cache[name]


def _match(row: dict, conds: list[tuple[str, str]]) -> bool:
    return all(str(row.get(k)) == v for k, v in conds)


def walk(value: object, path: str) -> object:
    """The value at ``path`` (see the module's doc)."""
    for part in path.split("."):
        m = SELECT.match(part)
        if m:
            key, cond, many = m.groups()
            rows = value[key] if isinstance(value, dict) else value
            conds = [tuple(c.split("=", 1)) for c in cond.split(",") if c]
            hits = [r for r in rows if _match(r, conds)]
            if many:
                value = hits
            elif len(hits) != 1:
                raise RenderError(f"{part}: {len(hits)} rows match (one expected)")
            else:
                value = hits[0]
        elif isinstance(value, list):
            value = value[int(part)]
        elif isinstance(value, dict) and part in value:
            value = value[part]
        else:
            raise RenderError(f"no key {part!r} (of {path})")
    return value


def fmt(value: object, spec: str) -> str:
    if isinstance(value, dict) and "value" in value and not isinstance(value["value"], dict):
        value = value["value"]  # a cited constant
    if isinstance(value, dict) and spec == "-":  # counts by name (failures by reason): "name count, ..."
        return ", ".join(f"{k} {v}" for k, v in value.items()) or "none"
    if spec == "-" or value is None or isinstance(value, str):
        return "n/a" if value is None else str(value)
    if isinstance(value, bool):
        return "yes" if value else "no"
    if spec == "n":
        return f"{int(round(value)):,}"
    if spec.endswith("d"):
        value = int(round(value))
    return format(value, spec)


def table(data: object, columns: str) -> str:
    cols = []
    for item in columns.split(","):
        head = None
        if "=" in item:
            item, head = item.split("=", 1)
        key, _, spec = item.partition(":")
        cols.append((key, spec or "-", (head or key).replace("_", " ")))
    if isinstance(data, dict):
        data = [dict(v, _key=k) if isinstance(v, dict) else {"_key": k, "value": v} for k, v in data.items()]
    lines = ["| " + " | ".join(h for _, _, h in cols) + " |", "|" + "---|" * len(cols)]
    for row in data:
        lines.append("| " + " | ".join(fmt(walk(row, k), s) for k, s, _ in cols) + " |")
    return "\n".join(lines) + "\n"


def _provenance(cache: dict) -> str:
    lines = ["| result | bench | commit | tree | date (UTC) | machine | cores | load |",
             "|---|---|---|---|---|---|---|---|"]
    for path in sorted(RESULTS.glob("*.json")):
        st = json.loads(path.read_text())["stamp"]
        m = st["machine"]
        lines.append(f"| `{path.stem}` | `{st['command']}` | {(st['commit'] or 'n/a')[:10]} | "
                     f"{'dirty' if st['dirty'] else 'clean'} | {st['date'][:16].replace('T', ' ')} | "
                     f"{m['processor']}, {m['cpus']} CPUs | {st['cores']} | "
                     f"{' / '.join(str(x) for x in st['load']) if st.get('load') else 'n/a'} |")
    return "\n".join(lines) + "\n"


def _cited(cache: dict) -> str:
    lines = ["| figure | value | source |", "|---|---|---|"]
    for key, c in _load("cited", cache).items():
        lines.append(f"| {c['what']} | {c['value']}{(' ' + c['unit']) if c.get('unit') else ''} | {c['source']} |")
    return "\n".join(lines) + "\n"


def _configuration(cache: dict) -> str:
    sys.path.insert(0, str(BENCH))
    from _config_page import render_configuration  # the configuration reference, from the schema

    return render_configuration()


BLOCKS = {"provenance": _provenance, "cited": _cited, "configuration": _configuration}


def render(text: str, cache: dict, where: str = "") -> str:
    errors = []
    # a marker the grammar above does not take (a space in its columns, a missing closing marker)
    # would otherwise be left as it is, its figure never written
    for kind, grammar in (("fig", FIG), ("table", TABLE), ("block", BLOCK)):
        taken = {m.start() for m in grammar.finditer(text)}
        for m in re.finditer(rf"<!-- {kind} ", text):
            if m.start() not in taken:
                line = text[m.start():].splitlines()[0][:120]
                errors.append(f"{where}: {line}: not a {kind} marker this script reads (see its docstring)")
    if errors:
        raise RenderError("\n".join(errors))

    def guard(fn):
        def inner(m):
            try:
                return fn(m)
            except (RenderError, KeyError, IndexError, TypeError, ValueError) as e:
                errors.append(f"{where}: {m.group(0).splitlines()[0][:120]}: {e}")
                return m.group(0)
        return inner

    text = BLOCK.sub(guard(lambda m: m.group(1) + BLOCKS[m.group(2)](cache) + m.group(4)), text)
    text = TABLE.sub(guard(lambda m: m.group(1) + table(walk(_load(m.group(2), cache), m.group(3)), m.group(4))
                           + m.group(6)), text)
    text = FIG.sub(guard(lambda m: f"<!-- fig {m.group(1)} {m.group(2)} {m.group(3)} -->"
                         f"{fmt(walk(_load(m.group(1), cache), m.group(2)), m.group(3))}<!-- /fig -->"), text)
    if errors:
        raise RenderError("\n".join(errors))
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="change nothing; exit 1 where a page differs")
    args = ap.parse_args(argv)
    cache: dict = {}
    differ, errors = [], []
    for page in PAGES:
        old = page.read_text()
        try:
            new = render(old, cache, str(page.relative_to(REPO)))
        except RenderError as e:
            errors.append(str(e))
            continue
        if new != old:
            differ.append(page)
            if args.check:
                sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), new.splitlines(True),
                                                           str(page.relative_to(REPO)), "rendered"))
            else:
                page.write_text(new)
    if errors:
        print("\n".join(errors), file=sys.stderr)
        print(f"\n{len(errors)} page(s) could not be rendered (nothing written to them)", file=sys.stderr)
        return 1
    if args.check and differ:
        print(f"\n{len(differ)} page(s) differ from what bench/results/ renders: "
              "run python bench/render_docs.py", file=sys.stderr)
        return 1
    print(("checked " if args.check else "rendered ") + f"{len(PAGES)} pages" +
          ("" if args.check else f", {len(differ)} changed"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
