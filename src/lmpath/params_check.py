"""Type checks for settings read from TOML: each value against its dataclass field's type hint.

:func:`build_section` turns one TOML table into a stage's settings dataclass, naming the file,
table and key of any value of the wrong type or any unknown key.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any, TypeVar

from lmpath.errors import ConfigError

T = TypeVar("T")


def check(cond: bool, section: str, msg: str) -> None:
    """Raise :class:`ConfigError` ``[section] msg`` unless ``cond``."""
    if not cond:
        raise ConfigError(f"[{section}] {msg}")


_KIND_WORDS = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}


def type_problem(value: Any, hint: Any) -> str | None:
    """What ``value`` (read from TOML) should have been for the field type ``hint``, or None.

    TOML has no null, so ``X | None`` asks for an X. Types this checker does not know pass.

    >>> type_problem(1.5, int)
    'an integer'
    >>> type_problem(True, float)
    'a number'
    >>> type_problem("parking lot", tuple[str, ...])
    'a list of strings'
    >>> type_problem(40, float) is None
    True
    """
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(hint) if a is not type(None)]
        problems = [type_problem(value, a) for a in options]
        return None if None in problems else " or ".join(p for p in problems if p)
    if origin is tuple:
        args = typing.get_args(hint)
        item = args[0] if args else Any
        word = {str: "strings", float: "numbers", int: "integers"}.get(item, "values")
        if not isinstance(value, list | tuple):
            return f"a list of {word}"
        if any(type_problem(v, item) for v in value):
            return f"a list of {word}"
        return None
    if hint is bool:
        return None if isinstance(value, bool) else _KIND_WORDS[bool]
    if hint is int:
        return None if isinstance(value, int) and not isinstance(value, bool) else "an integer"
    if hint is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        return None if ok else "a number"
    if hint is str:
        return None if isinstance(value, str) else "a string"
    return None


def build_section(factory: type[T], table: Any, name: str, source: str) -> T:
    """Build the dataclass ``factory`` from one TOML table, with every key and value type checked."""
    if not isinstance(table, dict):
        raise ConfigError(f"[{name}] must be a table", path=source)
    known = {f.name for f in dataclasses.fields(factory)}  # type: ignore[arg-type]
    unknown = set(table) - known
    if unknown:
        raise ConfigError(
            f"[{name}] unknown key(s) {sorted(unknown)}; known: {sorted(known)}", path=source
        )
    hints = typing.get_type_hints(factory)
    for key, value in table.items():
        problem = type_problem(value, hints.get(key, Any))
        if problem:
            raise ConfigError(f"[{name}] {key} must be {problem}, got {value!r}", path=source)
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}
    try:
        return factory(**values)
    except (TypeError, ValueError) as exc:
        raise ConfigError(str(exc), path=source) from None
    except ConfigError as exc:
        raise ConfigError(exc.message, path=source) from None
