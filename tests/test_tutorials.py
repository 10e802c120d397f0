"""Every tutorial of the documentation site runs: its Python blocks, in order, in one namespace.

The tutorials (``docs/tutorials/*.md``) are kept tiny (a thousand training steps, a few test cases)
so that the suite can execute them; a tutorial whose code breaks fails here.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

TUTORIALS = Path(__file__).resolve().parents[1] / "docs" / "tutorials"


def python_blocks(page: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(), re.S)


def test_every_tutorial_in_the_nav_has_code():
    pages = sorted(p.name for p in TUTORIALS.glob("*.md") if p.name != "index.md")
    nav = (TUTORIALS.parents[1] / "mkdocs.yml").read_text()
    assert len(pages) == 5
    for name in pages:
        assert f"tutorials/{name}" in nav, f"{name} is not in mkdocs.yml's nav"
        assert python_blocks(TUTORIALS / name), f"{name} has no python block to run"


@pytest.mark.parametrize("name", sorted(p.name for p in TUTORIALS.glob("*.md") if p.name != "index.md"))
def test_tutorial_runs(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the tutorials write under runs/
    namespace: dict = {}
    for i, block in enumerate(python_blocks(TUTORIALS / name)):
        exec(compile(block, f"{name} (block {i + 1})", "exec"), namespace)
