"""The README's environment table is checked against the env docstrings (their spec)."""

from pathlib import Path

import navrl.envs.rough_terrain as rough_terrain

README = Path(__file__).resolve().parents[1] / "README.md"


def _table_rows(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if line.strip().startswith("| ``")]


def test_readme_observation_table_matches_the_docstring():
    doc_rows = _table_rows(rough_terrain.__doc__ or "")
    assert len(doc_rows) == len(rough_terrain.SENSING)
    readme_rows = _table_rows(README.read_text())
    for row in doc_rows:
        assert row in readme_rows, f"README lacks the docstring's row: {row}"


def test_readme_lists_every_registered_env():
    import navrl

    text = README.read_text()
    for env_id in navrl.ENV_IDS:
        assert f"| `{env_id}` |" in text


def test_docstring_has_every_spec_section():
    for section in ("## Action Space", "## Observation Space", "## Rewards", "## Starting State",
                    "## Episode End", "## Arguments", "## Version History"):  # fmt: skip
        assert section in (rough_terrain.__doc__ or "")


def test_readme_python_example_runs():
    import re

    text = README.read_text()
    for other in re.findall(r"```python\n(.*?)```", text[: text.index("## Python\n")], re.S):
        exec(compile(other, "README.md", "exec"), {})  # the env sections' snippets run too
    blocks = re.findall(r"```python\n(.*?)```", text[text.index("## Python\n") :], re.S)
    assert blocks, "README's Python section has no example"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert namespace["obs"].shape == (1024, 3)
    assert namespace["rewards"].shape == (1024,)
