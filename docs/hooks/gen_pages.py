"""MkDocs hook: pages generated at build time from the code, so they never drift from it.

- ``envs/<Name>-v0.md`` for every id in ``navrl.ENV_IDS``: the env module's docstring (its spec),
  every option of its config dataclass with the range its ``__post_init__`` checks, the seed it
  implements, the baselines that declare it (``reads``), the shipped agents and test sets made for
  it, its committed result tables (included by file) and a rendered frame;
- ``cli.md``: ``navrl --help`` and every subcommand's help;
- ``api/<module>.md``: one mkdocstrings page per module of :data:`API_MODULES`.

The navigation entries ``Environments`` and ``API reference`` of ``mkdocs.yml`` are filled in here.
``tests/test_docs.py`` calls :func:`env_page` and :func:`cli_page` directly.
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import dataclasses
import importlib
import inspect
import io
import json
import os
import re
import sys
import typing
import zipfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT / "src") not in sys.path:  # the checkout's navrl, also when another one is installed
    sys.path.insert(0, str(ROOT / "src"))

API_MODULES = (
    "navrl",
    "navrl.core.composed",
    "navrl.core.parts",
    "navrl.core.terms",
    "navrl.core.batched_env",
    "navrl.core.config",
    "navrl.worlds.terrain",
    "navrl.worlds.generators",
    "navrl.worlds.sources",
    "navrl.worlds.office_monitors",
    "navrl.robots.grid_yaw",
    "navrl.sensors.state",
    "navrl.sensors.rgb_camera",
    "navrl.sensors.object_detection",
    "navrl.tasks.navigation",
    "navrl.tasks.spawn",
    "navrl.mapping",
    "navrl.planners.registry",
    "navrl.planners.reads",
    "navrl.policies",
    "navrl.agents.train",
    "navrl.agents.commands",
    "navrl.agents.algorithms",
    "navrl.agents.agent_file",
    "navrl.agents.rainbow",
    "navrl.agents.rainbow_lstm",
    "navrl.agents.extractors",
    "navrl.eval.test_sets",
    "navrl.eval.evaluate",
    "navrl.eval.stats",
    "navrl.eval.tables",
    "navrl.eval.attention",
    "navrl.eval.object_search",
)
"""Modules with an API reference page (the public ones a user imports)."""

SEED_PAGES = {"000": "000", "001": "001", "002": "002", "003": "003", "004": "004"}
"""Seed number -> page under ``seeds/``."""

_ROLE = re.compile(r":(?:class|func|mod|meth|attr|data|obj):`~?([^`]+)`")


_REF = re.compile(r"\] \[(?=[^\]`]*\])")


def plain_roles(text: str) -> str:
    """Sphinx roles (``:class:`~a.b.C` ``) as inline code (`` `C` ``): the docstrings are read as Markdown.

    ``cell [0, 0] [m]`` would read as a reference link: the second bracket is escaped."""
    return _REF.sub("] \\[", _ROLE.sub(lambda m: f"`{m.group(1)}`", text))


def slug(env_id: str) -> str:
    """``navrl/RoughTerrain-v0`` -> ``RoughTerrain-v0`` (its page is ``envs/RoughTerrain-v0.md``)."""
    return env_id.split("/")[-1]


def env_module(env_id: str) -> Any:
    import gymnasium as gym

    import navrl  # noqa: F401  (registers the ids)

    return importlib.import_module(str(gym.spec(env_id).vector_entry_point).partition(":")[0])


def env_seed(env_id: str) -> str | None:
    """The seed an env implements, as its docstring's first line names it (``(seed 000)``)."""
    match = re.search(r"\(seed (\d{3})", (env_module(env_id).__doc__ or "").splitlines()[0])
    return match.group(1) if match else None


# -- options ---------------------------------------------------------------------------------------


def _field_docs(cls: type) -> dict[str, str]:
    """Field name -> the docstring under it (the codebase's convention for config dataclasses)."""
    tree = ast.parse(inspect.getsource(cls))
    body = tree.body[0].body  # type: ignore[attr-defined]
    docs = {}
    for node, nxt in zip(body, [*body[1:], None], strict=True):
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            if isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str):
                docs[node.target.id] = " ".join(nxt.value.value.split())
    return docs


def _fstring_field(node: ast.AST) -> str | None:
    """``f"{name}.goal_tolerance_m"`` -> ``goal_tolerance_m`` (the field a check names)."""
    if isinstance(node, ast.JoinedStr) and node.values:
        last = node.values[-1] if len(node.values) > 1 else None
        if isinstance(last, ast.Constant) and isinstance(last.value, str) and last.value.startswith("."):
            return last.value[1:].split(" ")[0]
    return None


def _ranges(cls: type) -> dict[str, str]:
    """Field -> the range ``__post_init__`` checks, as written there (``[0, 90]``, ``one of ...``)."""
    post = getattr(cls, "__post_init__", None)
    if post is None:
        return {}
    try:
        tree = ast.parse(inspect.cleandoc("\n" + inspect.getsource(post)))
    except (OSError, TypeError):
        return {}
    module = sys.modules[cls.__module__]
    out: dict[str, str] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.args:
            field = _fstring_field(node.args[0])
            if field is None:
                continue
            args = [ast.unparse(a).replace("self.", "") for a in node.args[2:]]
            kw = {k.arg: ast.unparse(k.value) for k in node.keywords}
            if node.func.id == "check_range":
                low = args[0] if args else "-inf"
                high = args[1] if len(args) > 1 else "inf"
                left = "(" if kw.get("low_open") == "True" or low == "-inf" else "["
                right = ")" if kw.get("high_open") == "True" or high == "inf" else "]"
                out[field] = f"{left}{low}, {high}{right}"
            elif node.func.id == "check_choice" and len(node.args) > 2:
                choices = node.args[2]
                value = getattr(module, choices.id, None) if isinstance(choices, ast.Name) else None
                shown = ", ".join(f"`{c}`" for c in value) if isinstance(value, tuple) else ast.unparse(choices)
                out[field] = f"one of {shown}"
            elif node.func.id == "check_interval" and len(args) >= 2:
                out[field] = f"pair in [{args[0]}, {args[1]}]"
        elif isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call) and node.exc.args:
            text = node.exc.args[0]
            if isinstance(text, ast.JoinedStr) and len(text.values) > 1:
                piece = text.values[1]
                if isinstance(piece, ast.Constant) and isinstance(piece.value, str) and piece.value.startswith("."):
                    name, _, rest = piece.value[1:].partition(" must be ")
                    if rest and " " not in name:
                        out.setdefault(name, rest.split(";")[0])
    return out


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def option_rows(cls: type, prefix: str = "", depth: int = 0, value: Any = None) -> list[tuple[str, str, str, str]]:
    """(option, default, range, description) for every field of config ``cls``, nested configs dotted.

    Defaults are read from ``value`` (the default instance: an env's default ``terrain`` is its own)."""
    hints = typing.get_type_hints(cls)
    docs, ranges = _field_docs(cls), _ranges(cls)
    value = cls() if value is None else value
    rows = []
    for f in dataclasses.fields(cls):
        kind, default, name = hints[f.name], getattr(value, f.name), prefix + f.name
        if dataclasses.is_dataclass(default) and isinstance(kind, type) and depth < 3:
            rows.append((name, f"`{type(default).__name__}`", "", docs.get(f.name, "")))
            rows += option_rows(type(default), name + ".", depth + 1, default)
            continue
        rows.append((name, f"`{_short(default)}`", ranges.get(f.name, ""), docs.get(f.name, "")))
    return rows


def _config_class(env_id: str) -> type | None:
    module = env_module(env_id)
    configs: list[type] = [
        obj
        for name, obj in vars(module).items()
        if name.endswith("Config")
        and isinstance(obj, type)
        and dataclasses.is_dataclass(obj)
        and obj.__module__ == module.__name__
    ]
    env_name = slug(env_id).split("-")[0]
    named = [c for c in configs if c.__name__ == f"{env_name}Config"]
    return (named or configs)[0] if configs else None


def _cell(text: str) -> str:
    return plain_roles(text).replace("|", "\\|")


# -- what else belongs to an env -------------------------------------------------------------------


def planners_of(env_id: str) -> list[tuple[str, Any, Any]]:
    """(spec name, planner class, its ``Reads`` for this env) of every registered planner made for ``env_id``."""
    from navrl.planners.registry import PLANNERS, make_planner

    out = []
    for name in PLANNERS:
        cls = type(make_planner(name)[0])
        for reads in cls.reads:
            if reads.env_id == env_id:
                out.append((name, cls, reads))
    return out


def shipped_agents_of(env_id: str) -> list[dict[str, Any]]:
    """The ``navrl.json`` of every shipped agent trained in ``env_id``."""
    out = []
    for path in sorted((ROOT / "src/navrl/agents/shipped").glob("*.zip")):
        with zipfile.ZipFile(path) as z:
            member = next(n for n in z.namelist() if n.endswith("navrl.json"))
            meta = json.loads(z.read(member))
        if meta.get("env_id") == env_id:
            out.append({"name": path.stem, **meta})
    return out


def test_sets_of(env_id: str) -> list[dict[str, Any]]:
    """Name, purpose and size of every shipped test set of ``env_id``."""
    out = []
    for path in sorted((ROOT / "src/navrl/eval/test_sets").glob("*.json")):
        data = json.loads(path.read_text())
        if data.get("env_id") == env_id:
            out.append({"name": path.stem, "purpose": data.get("purpose", ""), "cases": len(data.get("cases", []))})
    return out


EXTRA_RESULTS = {"navrl/WaypointExplore-v0": ("results/waypoint-explore/table.md",)}
"""Committed result tables not written by ``navrl eval`` (no ``results.json`` names their env)."""


def result_tables_of(env_id: str) -> list[str]:
    """Repository paths of the committed result tables of ``env_id``: for each ``results/*/`` whose
    ``results.json`` names one of its test sets, ``table_i.md`` or ``table.md`` if there, else the
    summary in the format of the seed the env implements."""
    sets = {t["name"] for t in test_sets_of(env_id)}
    seed = env_seed(env_id)
    out = []
    for folder in sorted((ROOT / "results").iterdir()):
        meta = folder / "results.json"
        if not meta.is_file() or json.loads(meta.read_text()).get("test_set") not in sets:
            continue
        for name in ("table_i.md", "table.md", f"summary_seed{seed}.md", "summary_seed000.md"):
            if (folder / name).is_file():
                out.append(f"results/{folder.name}/{name}")
                break
    return out + [p for p in EXTRA_RESULTS.get(env_id, ()) if (ROOT / p).is_file()]


def env_page(env_id: str) -> str:
    """The Markdown page of ``env_id``, built from its module docstring and the repository."""
    module = env_module(env_id)
    doc = plain_roles(inspect.cleandoc(module.__doc__ or ""))
    first, _, body = doc.partition("\n")
    summary = first.split(":", 1)[-1].strip() if first.startswith("``") else first
    name, seed = slug(env_id), env_seed(env_id)
    lines = [f"# {env_id}", "", summary, ""]
    lines += [f"![A frame of {env_id}](../assets/frames/{name}.png)", ""]
    lines += [
        f'*`render()` of `gym.make("{env_id}", render_mode="rgb_array")` after 40 random actions; '
        f"regenerate with `python docs/scripts/render_frames.py {env_id}`.*",
        "",
    ]
    if seed:
        lines += [f"Implements [seed {seed}](../seeds/{SEED_PAGES[seed]}.md). "
                  f"Full spec: `python -c \"import {module.__name__} as m; help(m)\"`.", ""]  # fmt: skip
    lines += [body.strip(), ""]
    config = _config_class(env_id)
    if config is not None:
        lines += [
            "## Options",
            "",
            f"Every field of `{config.__name__}` is a keyword of `gym.make` / `navrl.make_vec` (nested "
            "configs as dicts); a value outside its range raises a `ValueError` naming the field. Ranges are "
            "those `__post_init__` checks, as written there.",
            "",
            "| option | default | range | description |",
            "|---|---|---|---|",
        ]
        lines += [f"| `{o}` | {_cell(d)} | {_cell(r)} | {_cell(t)} |" for o, d, r, t in option_rows(config)]
        lines.append("")
    lines += ["## Baselines", ""]
    planners = planners_of(env_id)
    if planners:
        lines += [
            "Declared by the planners themselves (`reads`, `privileged`; see [Baselines](../guide/baselines.md)).",
            "",
        ]
        lines += [
            "| spec | class | sees the whole map | observation fields | `planner_info` keys |",
            "|---|---|---|---|---|",
        ]
        for spec, cls, reads in planners:
            obs = ", ".join(f"`{o}`" for o in reads.obs) or "—"
            info = ", ".join(f"`{k}`" for k in reads.info) or "—"
            note = f" ({_cell(reads.note)})" if reads.note else ""
            lines.append(f"| `{spec}` | `{cls.__module__}.{cls.__name__}` | {'yes' if cls.privileged else 'no'} | "
                         f"{obs} | {info}{note} |")  # fmt: skip
    else:
        lines.append("No planner declares this env yet.")
    lines += ["", "## Shipped agents", ""]
    agents = shipped_agents_of(env_id)
    if agents:
        lines += ["Load with `--policy agent:NAME` (`src/navrl/agents/shipped/NAME.zip`).", ""]
        lines += ["| agent | algorithm | sensing | timesteps | selected on |", "|---|---|---|---|---|"]
        for a in agents:
            steps = f"{a['timesteps']:,}" if isinstance(a.get("timesteps"), int) else "—"
            lines.append(f"| `{a['name']}` | `{a['algo']}` | `{a['sensing']}` | {steps} | "
                         f"{a.get('selected_on') or '—'} |")  # fmt: skip
    else:
        lines.append("No agent is shipped for this env yet.")
    lines += ["", "## Test sets", ""]
    sets = test_sets_of(env_id)
    if sets:
        lines += ["| set | purpose | cases |", "|---|---|---|"]
        lines += [f"| `{t['name']}` | {t['purpose']} | {t['cases']} |" for t in sets]
    else:
        lines.append("No test set is shipped for this env yet.")
    lines += ["", "## Results", ""]
    tables = result_tables_of(env_id)
    if tables:
        for path in tables:
            lines += [f"### `{path}`", "", f'--8<-- "{path}"', ""]
    else:
        lines.append("No committed result table yet.")
    notes = ROOT / "docs" / "envs" / "notes" / f"{name}.md"
    if notes.is_file():
        lines += ["", "## Notes", "", f'--8<-- "docs/envs/notes/{name}.md"', ""]
    return "\n".join(lines) + "\n"


def envs_index() -> str:
    import navrl

    lines = [
        "# Environments",
        "",
        "One page per registered id (`navrl.ENV_IDS`), generated from the env's docstring.",
        "",
    ]
    lines += ["| id | what | seed |", "|---|---|---|"]
    for env_id in navrl.ENV_IDS:
        first = plain_roles((env_module(env_id).__doc__ or "").splitlines()[0])
        seed = env_seed(env_id)
        seed_link = f"[{seed}](../seeds/{seed}.md)" if seed else "—"
        lines.append(f"| [`{env_id}`]({slug(env_id)}.md) | {first.split(':', 1)[-1].strip()} | {seed_link} |")
    return "\n".join(lines) + "\n"


# -- CLI -------------------------------------------------------------------------------------------


class _Captured(Exception):
    pass


def _navrl_parser() -> argparse.ArgumentParser:
    """The parser ``navrl.cli.main`` builds (caught at its ``parse_args``, nothing runs)."""
    from navrl import cli

    grabbed: list[argparse.ArgumentParser] = []
    original = argparse.ArgumentParser.parse_args

    def grab(self: argparse.ArgumentParser, *args: Any, **kwargs: Any) -> Any:
        grabbed.append(self)
        raise _Captured

    argparse.ArgumentParser.parse_args = grab  # type: ignore[method-assign]
    try:
        with contextlib.suppress(_Captured):
            cli.main([])
    finally:
        argparse.ArgumentParser.parse_args = original  # type: ignore[method-assign]
    return grabbed[0]


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def cli_page() -> str:
    os.environ["COLUMNS"] = "110"  # argparse wraps to the terminal: fix it, the page is the same everywhere
    parser = _navrl_parser()
    lines = [
        "# Command line",
        "",
        "Generated from `navrl.cli` at build time: `navrl --help` and every subcommand's.",
        "",
    ]

    def add(title: str, p: argparse.ArgumentParser, level: int) -> None:
        lines.extend([f"{'#' * level} `{title}`", "", "```text", p.format_help().rstrip(), "```", ""])
        for name, sub in _subcommands(p).items():
            add(f"{title} {name}", sub, min(level + 1, 4))

    with contextlib.redirect_stdout(io.StringIO()):
        add("navrl", parser, 2)
    return "\n".join(lines) + "\n"


# -- MkDocs events ---------------------------------------------------------------------------------


def api_page(module: str) -> str:
    return f"# `{module}`\n\n::: {module}\n"


def generated_pages() -> dict[str, str]:
    """Every generated page: path under ``docs/`` -> Markdown."""
    import navrl

    pages = {"envs/index.md": envs_index(), "cli.md": cli_page()}
    pages |= {f"envs/{slug(e)}.md": env_page(e) for e in navrl.ENV_IDS}
    pages |= {f"api/{m}.md": api_page(m) for m in API_MODULES}
    return pages


def on_config(config: Any) -> Any:
    import navrl

    for entry in config["nav"] or []:
        if isinstance(entry, dict) and "Environments" in entry:
            entry["Environments"] = ["envs/index.md", *(f"envs/{slug(e)}.md" for e in navrl.ENV_IDS)]
        if isinstance(entry, dict) and "API reference" in entry:
            entry["API reference"] = [*entry["API reference"], *(f"api/{m}.md" for m in API_MODULES)]
    return config


def on_files(files: Any, config: Any) -> Any:
    from mkdocs.structure.files import File

    for path, content in generated_pages().items():
        files.append(File.generated(config, path, content=content))
    for png in sorted((ROOT / "results").rglob("*.png")):  # the committed figures, shown by the seed pages
        files.append(File.generated(config, png.relative_to(ROOT).as_posix(), abs_src_path=str(png)))
    return files
