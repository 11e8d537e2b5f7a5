"""The documented examples run as written (every python block of each docs page, in order)."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = sorted(p.name for p in DOCS.glob("*.md"))


@pytest.mark.parametrize("page", PAGES)
def test_page_examples_run(page: str, capsys: pytest.CaptureFixture[str]) -> None:
    """Each page's python blocks run in one namespace, top to bottom, without error."""
    blocks = re.findall(r"```python\n(.*?)```", (DOCS / page).read_text(), re.S)
    namespace: dict[str, object] = {"__name__": f"docs_{page}"}
    for k, block in enumerate(blocks):
        try:
            exec(compile(block, f"{page}[block {k}]", "exec"), namespace)
        except Exception as exc:  # name the block in the failure
            raise AssertionError(f"{page}, python block {k} failed: {exc!r}") from exc
    capsys.readouterr()
