"""Typed parsing of plain mappings (YAML) into the frozen configuration dataclasses.

:func:`parse` walks a dataclass's fields with their type hints: nested dataclasses,
``tuple[...]``, ``list[...]``, ``dict[str, Any]`` (passed through, checked finite),
``Literal`` choices, optionals, and strict ``bool`` / ``int`` / ``float`` / ``str``
(no silent conversion: ``true`` is not 1, ``"5"`` is not 5, ``.inf`` is refused).
An unknown key, a wrong type or a value the dataclass refuses is one ``ValueError``
whose message starts with the key path, e.g. ``eval.frequency must be an integer >=
1, got 0``. The dataclasses validate their own ranges in ``__post_init__`` with
messages that start with the field name, which this module prefixes with the path.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, Literal, TypeVar, Union

T = TypeVar("T")


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _prefixed(path: str, exc: ValueError) -> ValueError:
    """``exc`` with its message prefixed by ``path.`` (unless it already names the path)."""
    msg = str(exc)
    if not path or msg.startswith(path):
        return exc
    return ValueError(f"{path}.{msg}")


def parse(cls: type[T], data: Any, path: str = "") -> T:
    """Build the dataclass ``cls`` from the mapping ``data``.

    Args:
        cls: A (frozen) dataclass type.
        data: A mapping of field names to values (missing fields take their defaults).
        path: Key path of ``data`` in the enclosing document, for error messages.

    Raises:
        ValueError: For a non-mapping, an unknown key, a value of the wrong type or one
            the dataclass refuses; the message starts with the key path.
    """
    if not isinstance(data, Mapping):
        where = f"{path} " if path else ""
        raise ValueError(f"{where}must be a mapping, got {data!r}")
    known = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = [k for k in data if k not in known]
    if unknown:
        raise ValueError(
            f"{_join(path, str(unknown[0]))}: unknown key; known keys: {sorted(known)}"
        )
    hints = typing.get_type_hints(cls)
    kwargs = {key: convert(hints[key], value, _join(path, key)) for key, value in data.items()}
    try:
        return cls(**kwargs)
    except ValueError as exc:
        raise _prefixed(path, exc) from None


def _describe(hint: Any) -> str:
    if hint is float:
        return "a finite number"
    if hint is int:
        return "an integer"
    if hint is bool:
        return "true or false"
    if hint is str:
        return "a string"
    return str(hint)


def check_finite_tree(value: Any, path: str) -> Any:
    """Raise if ``value`` (nested mappings and lists) holds a NaN or infinite number."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{path} must be a finite number, got {value!r}")
    if isinstance(value, Mapping):
        for k, v in value.items():
            check_finite_tree(v, _join(path, str(k)))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            check_finite_tree(v, f"{path}[{i}]")
    return value


def convert(hint: Any, value: Any, path: str) -> Any:
    """``value`` converted to the type ``hint`` (see the module docstring)."""
    if hint is Any:
        return check_finite_tree(value, path)
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        options = [a for a in args if a is not type(None)]
        errors = []
        for option in options:
            try:
                return convert(option, value, path)
            except ValueError as exc:
                errors.append(str(exc))
        if len(options) == 1:
            raise ValueError(errors[0])
        raise ValueError(f"{path} must be one of {[_describe(o) for o in options]}, got {value!r}")
    if origin is Literal:
        if value not in args:
            raise ValueError(f"{path} must be one of {list(args)}, got {value!r}")
        return value
    if dataclasses.is_dataclass(hint):
        from_value = getattr(hint, "from_value", None)
        if from_value is not None and not isinstance(value, Mapping):
            try:
                return from_value(value)
            except ValueError as exc:
                raise ValueError(f"{path}: {exc}") from None
        return parse(hint, value, path)
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise ValueError(f"{path} must be a list, got {value!r}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ValueError(f"{path} must be a list of {len(args)} items, got {value!r}")
            items = [
                convert(a, v, f"{path}[{i}]")
                for i, (a, v) in enumerate(zip(args, value, strict=True))
            ]
        else:
            item = args[0] if args else Any
            items = [convert(item, v, f"{path}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict or hint is dict:
        if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
            raise ValueError(f"{path} must be a mapping with string keys, got {value!r}")
        return {k: check_finite_tree(v, _join(path, k)) for k, v in value.items()}
    if hint is bool:
        if not isinstance(value, bool):
            raise ValueError(f"{path} must be true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{path} must be an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{path} must be a finite number, got {value!r}")
        if not math.isfinite(value):
            raise ValueError(f"{path} must be a finite number, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ValueError(f"{path} must be a string, got {value!r}")
        return value
    raise TypeError(f"{path}: no conversion to {hint!r}")  # a schema bug, not user input
