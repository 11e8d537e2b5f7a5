"""The documented examples run as written (every python block of each docs page, in order).

A line ``print(expression)  # True`` (or ``# False``) states what it prints: the test
checks that it prints that.
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = sorted(p.name for p in DOCS.glob("*.md"))
STATED = re.compile(r"^(\s*)print\((.*)\)\s+#\s*(True|False)\b.*$")


def checked(block: str) -> tuple[str, int]:
    """The block with each stated print turned into a check of what it prints."""
    lines, count = [], 0
    for line in block.splitlines():
        match = STATED.match(line)
        if match:
            indent, expression, expected = match.groups()
            line = f"{indent}_stated({expression}, {expected!r}, {expression!r})"
            count += 1
        lines.append(line)
    return "\n".join(lines) + "\n", count


def _stated(value: object, expected: str, expression: str) -> None:
    print(value)
    assert str(value) == expected, f"{expression} printed {value}, the page says {expected}"


@pytest.mark.parametrize("page", PAGES)
def test_page_examples_run(page: str, capsys: pytest.CaptureFixture[str]) -> None:
    """Each page's python blocks run in one namespace, top to bottom, and print what they say."""
    blocks = re.findall(r"```python\n(.*?)```", (DOCS / page).read_text(), re.S)
    namespace: dict[str, object] = {"__name__": f"docs_{page}", "_stated": _stated}
    for k, block in enumerate(blocks):
        code, _count = checked(block)
        try:
            exec(compile(code, f"{page}[block {k}]", "exec"), namespace)
        except Exception as exc:  # name the block in the failure
            raise AssertionError(f"{page}, python block {k} failed: {exc!r}") from exc
    capsys.readouterr()


def test_stated_prints_are_found() -> None:
    """The pages state five results, and each is turned into a check."""
    total = 0
    for page in PAGES:
        for block in re.findall(r"```python\n(.*?)```", (DOCS / page).read_text(), re.S):
            total += checked(block)[1]
    assert total >= 5
    code, count = checked("print(1 == 2)  # True\n")
    assert count == 1 and "_stated(1 == 2, 'True', '1 == 2')" in code
    with pytest.raises(AssertionError, match="1 == 2 printed False, the page says True"):
        exec(code, {"_stated": _stated})


def toctree_entries(page: Path) -> set[str]:
    """The pages that a page's ``{toctree}`` blocks list, as paths from it without ``.md``."""
    entries = set()
    for block in re.findall(r"```\{toctree\}\n(.*?)```", page.read_text(), re.S):
        for line in block.splitlines():
            line = line.strip()
            if line and not line.startswith(":"):
                target = re.fullmatch(r".*<(.+)>", line)  # "Title <page>"
                entries.add((target.group(1) if target else line).removesuffix(".md"))
    return entries


@pytest.mark.parametrize("folder", [DOCS, DOCS / "api"], ids=["docs", "docs/api"])
def test_every_page_is_in_the_toctree(folder: Path) -> None:
    """Every page of docs/ (and of docs/api/) is in its index's toctree: none can be forgotten."""
    pages = {p.stem for p in folder.glob("*.md")} - {"index"}
    expected = (pages | {"api/index"}) if folder == DOCS else pages
    listed = toctree_entries(folder / "index.md")
    assert listed == expected, (
        f"{folder.name}/index.md's toctree misses {sorted(expected - listed)}"
        f" and lists {sorted(listed - expected)}, which are no pages"
    )
