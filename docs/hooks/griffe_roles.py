"""Griffe extension for the API reference: Sphinx roles in docstrings (``:class:`~a.B` ``) become inline code.

navrl's docstrings are Markdown with Sphinx-style cross-reference roles; mkdocstrings reads Markdown,
so the roles are rewritten as code spans (``B``) before rendering, the same way the env pages do it.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:class|func|mod|meth|attr|data|obj):`~?([^`]+)`")
_REF = re.compile(r"\] \[(?=[^\]`]*\])")  # ``cell [0, 0] [m]`` is no reference link: escape the second bracket


class PlainRoles(griffe.Extension):
    def on_object(self, *, obj: Any, **kwargs: Any) -> None:  # griffe >= 1.x: every object once loaded
        if obj.docstring is not None:
            text = _ROLE.sub(lambda m: f"`{m.group(1)}`", obj.docstring.value)
            obj.docstring.value = _REF.sub("] \\\\[", text)
