"""The package's YAML reader: YAML's safe loader, stricter where YAML 1.1 surprises.

Presets, search spaces and scene files are read with :func:`load_yaml`:

* a key given twice in one mapping is an error (YAML keeps the last silently);
* numbers in exponent form without a dot (``1e-3``, ``5E4``) are numbers, as in YAML 1.2
  and Python (YAML 1.1, PyYAML's default, reads them as strings).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import yaml

_EXPONENT_FLOAT = re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")
"""``1e-3``, ``-2E+4``, ``3.e5``: exponent forms YAML 1.1 leaves as strings."""


class StrictLoader(yaml.SafeLoader):
    """:class:`yaml.SafeLoader`, refusing duplicate keys, reading ``1e-3`` as a number."""

    def construct_mapping(self, node, deep=False):  # noqa: D102
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                mark = key_node.start_mark
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice", mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


# The resolvers are the safe loader's, copied (add_implicit_resolver would append to the
# lists it shares with yaml.SafeLoader), with exponent floats tried first.
StrictLoader.yaml_implicit_resolvers = {
    first: list(resolvers) for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
for _first in "-+0123456789":
    StrictLoader.yaml_implicit_resolvers.setdefault(_first, []).insert(
        0, ("tag:yaml.org,2002:float", _EXPONENT_FLOAT)
    )


def load_yaml(text: str) -> Any:
    """Parse ``text`` with :class:`StrictLoader` (``yaml.YAMLError`` on bad YAML)."""
    return yaml.load(text, Loader=StrictLoader)  # noqa: S506 - a safe loader


def yaml_problem(exc: yaml.YAMLError) -> str:
    """A one-line account of ``exc`` for an error message: ``" (line L, column C): what"``."""
    mark = getattr(exc, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    return f"{where}: {problem}"


__all__ = ["StrictLoader", "load_yaml", "yaml_problem"]


def read_yaml_file(path: str | os.PathLike[str], what: str, empty: str) -> Any:
    """The YAML document of the file ``path`` (not None).

    Args:
        path: The file.
        what: What the file is, for the messages (``"scene file"``).
        empty: What to write instead of an empty file (``"write 'obstacles: []' ..."``).

    Raises:
        ValueError: One line naming ``path``: missing or unreadable (``cannot read the
            {what}``), invalid YAML (with its line), or empty (``the {what} is empty``).
    """
    source = os.fspath(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise ValueError(f"{source}: cannot read the {what} ({reason})") from None
    try:
        data = load_yaml(text)
    except yaml.YAMLError as exc:
        raise ValueError(f"{source}: invalid YAML{yaml_problem(exc)}") from None
    if data is None:
        raise ValueError(f"{source}: the {what} is empty ({empty})")
    return data
