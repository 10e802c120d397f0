"""The documentation site: every env id has its page, generated from its docstring (the spec); the
README's table and example; the Python examples of the guides and env notes run.

The pages come from ``docs/hooks/gen_pages.py`` (the MkDocs hook ``make docs`` runs); these tests
call it directly, so they need no MkDocs build.
"""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import navrl
import navrl.envs.rough_terrain as rough_terrain

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"


def _hook():
    spec = importlib.util.spec_from_file_location("gen_pages", DOCS / "hooks" / "gen_pages.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("gen_pages", module)
    spec.loader.exec_module(module)
    return module


def _table_rows(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if line.strip().startswith("| ``")]


def test_every_registered_env_has_its_page_and_nav_entry():
    hook = _hook()
    pages = hook.generated_pages()
    for env_id in navrl.ENV_IDS:
        page = pages[f"envs/{hook.slug(env_id)}.md"]
        assert page.startswith(f"# {env_id}\n")
        for section in ("## Action Space", "## Observation Space", "## Rewards", "## Episode End", "## Options",
                        "## Baselines", "## Shipped agents", "## Results"):  # fmt: skip
            assert section in page, f"{env_id}'s page lacks {section}"
        assert (DOCS / "assets" / "frames" / f"{hook.slug(env_id)}.png").is_file(), f"{env_id} has no frame"
        seed = hook.env_seed(env_id)
        assert seed and f"../envs/{hook.slug(env_id)}.md" in (DOCS / "seeds" / f"{seed}.md").read_text()
    assert sorted(p for p in pages if p.startswith("envs/") and p != "envs/index.md") == sorted(
        f"envs/{hook.slug(e)}.md" for e in navrl.ENV_IDS
    )


def test_env_page_holds_the_docstring_spec_and_every_option():
    hook = _hook()
    page = hook.env_page("navrl/RoughTerrain-v0")
    doc_rows = _table_rows(rough_terrain.__doc__ or "")
    assert len(doc_rows) == len(rough_terrain.SENSING)
    for row in doc_rows:
        assert row in page, f"the page lacks the docstring's row: {row}"
    for option in ("sensing", "goal_tolerance_m", "terrain.cell_m", "patch.size_m", "ring_alpha"):
        assert f"| `{option}` |" in page, option
    assert "| `ring_alpha` | `1.2` | [1.0, 10.0] |" in page  # default and the range __post_init__ checks
    assert "| `ego-graph` |" in page and "| `rainbow-lstm-local-ahead` |" in page
    assert '--8<-- "results/table-i/table_i.md"' in page


def test_docstring_has_every_spec_section():
    for section in ("## Action Space", "## Observation Space", "## Rewards", "## Starting State",
                    "## Episode End", "## Arguments", "## Version History"):  # fmt: skip
        assert section in (rough_terrain.__doc__ or "")


def test_included_result_files_exist():
    for page in [*DOCS.rglob("*.md"), *(_hook().generated_pages().values())]:
        text = page.read_text() if isinstance(page, Path) else page
        for path in re.findall(r'--8<-- "([^"]+)"', text):
            assert (ROOT / path).is_file(), path


def test_cli_page_has_every_subcommand():
    page = _hook().cli_page()
    for sub in ("demo", "envs", "eval", "train", "plot", "testset", "terrain", "export"):
        assert f"## `navrl {sub}`" in page, sub
    assert "usage: navrl" in page


def test_readme_links_every_env_page_and_stays_short():
    text = README.read_text()
    assert len(text.splitlines()) < 150
    for env_id in navrl.ENV_IDS:
        assert f"| [`{env_id}`](docs/envs/{env_id.split('/')[-1]}.md) |" in text, env_id


def test_readme_python_example_runs():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert blocks, "README has no Python example"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert namespace["obs"].shape == (1024, 3)
    assert namespace["rewards"].shape == (1024,)


def test_getting_started_and_env_notes_python_examples_run():
    pages = [DOCS / "guide" / "getting-started.md", *sorted((DOCS / "envs" / "notes").glob("*.md"))]
    for page in pages:
        for block in re.findall(r"```python\n(.*?)```", page.read_text(), re.S):
            exec(compile(block, str(page), "exec"), {})
