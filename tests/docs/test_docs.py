"""The README is a door and the docs are the truth: the README's size and first commands, the site
builds strictly, every measured figure is what bench/results/ renders (an edit by hand fails), no
commit hash outside the decisions page and the results' provenance, every bench indexed and smoked."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from conftest import REPO, bench_module

HASH = re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b")


def _render_docs():
    return bench_module("render_docs.py")


def test_readme_is_a_door():
    text = (REPO / "README.md").read_text()
    assert len(text.splitlines()) <= 200 and len(text) <= 15_000
    commands = re.search(r"```bash\n(.*?)```", text, re.S).group(1).splitlines()
    assert commands == [
        'python3 -m venv .venv && . .venv/bin/activate && pip install -q -e . && snakemake --cores all',
        'python3 -m venv .venv && . .venv/bin/activate && pip install -q -e ".[test]" && pytest -q',
    ]
    ci = (REPO / ".ci" / "run").read_text()
    assert commands[1] in ci, "CI must run the README's test command"
    for link in re.findall(r"\]\((docs/[^)#]+)", text):
        assert (REPO / link).exists(), f"README links to a missing {link}"


def test_no_commit_hash_outside_the_decisions_and_the_provenance():
    for page in [REPO / "README.md", *(REPO / "docs").rglob("*.md")]:
        if page.name == "decisions.md":
            continue
        text = re.sub(r"<!-- block provenance -->.*?<!-- /block -->", "", page.read_text(), flags=re.S)
        text = re.sub(r"```.*?```", "", text, flags=re.S)  # code: sha256 examples, paths
        hits = [h for h in HASH.findall(text) if not h.isdigit()]
        assert not hits, f"{page.relative_to(REPO)} names commits {hits[:5]}"


def test_every_figure_is_what_the_results_render():
    rd = _render_docs()
    assert rd.main(["--check"]) == 0, "run python bench/render_docs.py (and commit bench/results/)"
    figures = tables = 0
    for page in rd.PAGES:
        text = page.read_text()
        figures += len(rd.FIG.findall(text))
        tables += len(rd.TABLE.findall(text))
    assert figures >= 20 and tables >= 5, (figures, tables)


def test_no_line_starts_with_a_figure():
    """Markdown (Python-Markdown and GitHub's) takes a line that starts with an HTML comment for an
    HTML block, which breaks the paragraph in two: a figure's marker goes after a word."""
    rd = _render_docs()
    for page in rd.PAGES:
        for i, line in enumerate(page.read_text().splitlines(), 1):
            assert not line.lstrip().startswith("<!-- fig "), f"{page.relative_to(REPO)}:{i} starts with a figure"


def test_a_figure_changed_by_hand_fails(tmp_path):
    """One figure in a sentence and one cell of a table, changed by hand: the check finds both."""
    rd = _render_docs()
    sentence = table = None
    for page in rd.PAGES:
        text = page.read_text()
        if sentence is None and rd.FIG.search(text):
            sentence = text
        if table is None and rd.TABLE.search(text):
            table = text
    m = rd.FIG.search(sentence)
    edited = sentence[:m.start(4)] + m.group(4) + "1" + sentence[m.end(4):]
    assert rd.render(edited, {}) != edited and rd.render(sentence, {}) == sentence
    m = rd.TABLE.search(table)
    body = m.group(5)
    last = body.rstrip("\n").splitlines()[-1]
    cells = last.split("|")
    cells[-2] = " 12345 "
    edited = table[:m.start(5)] + body.replace(last, "|".join(cells)) + table[m.end(5):]
    assert rd.render(edited, {}) != edited and rd.render(table, {}) == table


def test_a_marker_the_script_cannot_read_is_an_error():
    """A table marker with a space in its columns, and a figure without its closing marker, are
    errors naming the page, not text left as it is with its figure never written."""
    rd = _render_docs()
    for text in ("x\n<!-- table anchors rows case:-=the case -->\n<!-- /table -->\n",
                 "a <!-- fig anchors rows.0.load_N d -->70 b\n",
                 # the first has no closing marker: the second's must not close it over the text between
                 "a <!-- fig anchors mu .2f -->0.1 prose b <!-- fig anchors ramp_s .1f -->9<!-- /fig --> end\n"):
        with pytest.raises(rd.RenderError, match="page.md: .*not a (table|fig) marker"):
            rd.render(text, {}, "page.md")


def test_every_result_is_stamped_and_used():
    import json

    rd = _render_docs()
    text = "".join(p.read_text() for p in rd.PAGES)
    for path in sorted((REPO / "bench" / "results").glob("*.json")):
        st = json.loads(path.read_text())["stamp"]
        assert st["smoke"] is False and len(st["commit"]) == 40 and st["command"].startswith("python bench/")
        assert re.search(rf"<!-- (fig|table) {path.stem} ", text), f"bench/results/{path.name} backs no figure"


def test_every_bench_is_indexed_and_smoked():
    index = (REPO / "docs" / "benchmarks.md").read_text()
    smoke = "".join(p.read_text() for p in (REPO / "tests").rglob("test_*.py"))
    for bench in sorted((REPO / "bench").glob("*/bench_*.py")):
        rel = bench.relative_to(REPO / "bench").as_posix()
        assert f"bench/{rel}" in index, f"docs/benchmarks.md does not say what bench/{rel} answers"
        assert f'"{rel}"' in smoke, f"no test runs bench/{rel}'s smoke mode"


@pytest.mark.slow
def test_the_site_builds_strictly(tmp_path):
    p = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(tmp_path / "site")],
                       cwd=REPO, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    for page in ("index.html", "protocol/index.html", "configuration/index.html", "decisions/index.html"):
        assert (tmp_path / "site" / page).exists(), page
