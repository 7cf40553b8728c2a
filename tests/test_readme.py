"""The README's quick start runs and prints what the README says it prints."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def _blocks() -> tuple[str, str]:
    text = README.read_text(encoding="utf-8")
    section = text.split("## Quick start", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S)
    output = re.search(r"```text\n(.*?)```", section, re.S)
    assert code and output, "the quick start needs a python block and a text block"
    return code.group(1), output.group(1)


def test_quick_start_output_is_current():
    code, expected = _blocks()
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(compile(code, str(README), "exec"), {"__name__": "readme"})
    assert buf.getvalue() == expected


ROOT = README.parent


def test_readme_links_resolve():
    """Every relative link and image of the front page points at a file of the repository."""
    text = README.read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    local = [t for t in targets if not t.startswith(("http://", "https://", "mailto:"))]
    assert local, "the README links to the docs pages"
    missing = [t for t in local if not (ROOT / t).is_file()]
    assert not missing, f"README links to files that do not exist: {missing}"


def test_readme_results_are_the_reproduction_pages_output():
    """The front page's Tables III/IV are an excerpt of the reproduction page's output, not a
    second copy that can drift."""
    text = README.read_text(encoding="utf-8")
    section = text.split("## Results", 1)[1]
    table = re.search(r"```text\n(.*?)```", section, re.S)
    page = (ROOT / "docs" / "reproduction.md").read_text(encoding="utf-8")
    block = re.search(r"```text\n(.*?)```", page, re.S)
    assert table and block
    assert "Table III" in table.group(1) and "Table IV" in table.group(1)
    assert block.group(1).startswith(table.group(1).rstrip("\n"))


def test_no_citation_of_notes_outside_the_repository():
    """Code and docs cite only what ships: no design-notes file outside the repository."""
    needle = "DESIGN" + ".md"
    short = "DESIGN" + " §"
    offenders = []
    for folder in ("cdrr_pin", "docs", "tests", "benchmarks", "urdf"):
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in {".py", ".md", ".toml", ".txt"} and path.is_file():
                if needle in path.read_text(encoding="utf-8") or short in path.read_text(
                    encoding="utf-8"
                ):
                    offenders.append(str(path.relative_to(ROOT)))
    if needle in README.read_text(encoding="utf-8"):
        offenders.append("README.md")
    assert not offenders, offenders


def test_readme_human_arm_table_is_the_study_pages_output():
    """The front page's human-arm table is the one the study page records, not a second copy
    that can drift."""
    text = README.read_text(encoding="utf-8")
    section = text.split("**A second arm.**", 1)[1].split("**A run in the browser.**", 1)[0]
    table = re.search(r"```text\n(.*?)```", section, re.S)
    page = (ROOT / "docs" / "human_arm.md").read_text(encoding="utf-8")
    block = re.search(r"```\n(case .*?)```", page, re.S)
    assert table and block, "both pages hold the run's table"
    assert table.group(1) == block.group(1)
