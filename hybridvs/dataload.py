"""Typed loading of nested dictionaries (parsed TOML) into frozen dataclasses.

A dataclass field may be annotated with ``bool``, ``int``, ``float``, ``str``, a
``Literal[...]`` of strings, ``tuple[float, ...]`` / ``tuple[float, float, float]``,
``tuple[tuple[float, float, float], ...]``, another dataclass, or ``X | None``. Unknown keys,
missing required keys and wrong types raise :class:`~hybridvs.errors.ScenarioError` naming the
dotted path of the field, so every message tells the user exactly what to fix.

After a dataclass is built, its ``validate()`` method (if any) is called; it raises
``ScenarioError`` for value errors (ranges, consistency), naming fields relative to its own table
(the loader prefixes the table's path).
"""

from __future__ import annotations

import dataclasses
import difflib
import types
import typing
from typing import Any, Literal, TypeVar, get_args, get_origin, get_type_hints

from hybridvs.errors import ScenarioError

T = TypeVar("T")


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _type_name(tp: Any) -> str:
    origin = get_origin(tp)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in get_args(tp))
    if origin is tuple:
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"a list of {_type_name(args[0])}"
        return f"a list of {len(args)} numbers"
    if dataclasses.is_dataclass(tp):
        return "a table"
    return {bool: "true or false", int: "an integer", float: "a number", str: "a string"}.get(
        tp, str(tp)
    )


def _convert(value: Any, tp: Any, path: str) -> Any:
    origin = get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _convert(value, args[0], path)
    if origin is Literal:
        choices = get_args(tp)
        if value not in choices:
            hint = difflib.get_close_matches(str(value), [str(c) for c in choices], n=1)
            extra = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise ScenarioError(path, f"must be {_type_name(tp)}, got {value!r}{extra}")
        return value
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(value, list | tuple):
            raise ScenarioError(path, f"must be {_type_name(tp)}, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(v, args[0], f"{path}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ScenarioError(path, f"must have {len(args)} entries, got {len(value)}")
        return tuple(
            _convert(v, a, f"{path}[{i}]") for i, (v, a) in enumerate(zip(value, args, strict=True))
        )
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ScenarioError(path, f"must be a table, got {value!r}")
        return from_dict(tp, value, path)
    if tp is bool:
        if not isinstance(value, bool):
            raise ScenarioError(path, f"must be true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(path, f"must be an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ScenarioError(path, f"must be a number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ScenarioError(path, f"must be a string, got {value!r}")
        return value
    raise TypeError(f"unsupported field type {tp!r} at {path}")  # programming error


def from_dict(cls: type[T], data: dict[str, Any], path: str = "") -> T:
    """Build dataclass ``cls`` from ``data``, checking keys and types recursively.

    Args:
        cls: A dataclass type.
        data: Parsed TOML table.
        path: Dotted path of ``data`` inside the document, used in error messages.

    Returns:
        The validated instance.

    Raises:
        ScenarioError: unknown / missing key, wrong type, or a failed ``validate()``.
    """
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]
    for key in data:
        if key not in fields:
            hint = difflib.get_close_matches(key, list(fields), n=1)
            extra = f"; did you mean {hint[0]!r}?" if hint else ""
            raise ScenarioError(
                _join(path, key), f"unknown field{extra} (known: {', '.join(fields)})"
            )
    kwargs = {}
    for name, f in fields.items():
        if name in data:
            value = data[name]
            if isinstance(value, dict) and f.default_factory is not dataclasses.MISSING:
                value = _over_default(f.default_factory(), value)
            kwargs[name] = _convert(value, hints[name], _join(path, name))
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ScenarioError(
                _join(path, name), f"missing required field ({_type_name(hints[name])})"
            )
    obj = cls(**kwargs)
    validate = getattr(obj, "validate", None)
    if callable(validate):
        try:
            validate()
        except ScenarioError as err:
            # validate() names fields relative to its own table.
            raise ScenarioError(_join(path, err.field), err.message) from None
    return obj


def require_positive(obj: Any, *names: str) -> None:
    """Raise :class:`ScenarioError` naming the first of the fields ``names`` of ``obj`` that is
    not ``> 0`` (NaN included), for use in ``validate()``."""
    for name in names:
        value = getattr(obj, name)
        if not value > 0:
            raise ScenarioError(name, f"must be > 0, got {value}")


def _over_default(default: Any, given: dict[str, Any]) -> dict[str, Any]:
    """A partial table laid over a field's default: the default's entries, then the given ones.

    So ``--set mujoco.target_in_world.translation_m=[...]`` moves the default target and keeps
    its default orientation. Entries of one of the default class's ``EXCLUSIVE_FIELDS`` groups
    (e.g. a pose's rotation parametrisations) are all dropped from the default when the table
    gives one of them.
    """
    if not dataclasses.is_dataclass(default):
        return given
    base = to_dict(default)
    for group in getattr(type(default), "EXCLUSIVE_FIELDS", ()):
        if any(k in given for k in group):
            for k in group:
                base.pop(k, None)
    return {**base, **given}


def to_dict(obj: Any) -> Any:
    """Inverse of :func:`from_dict`: a TOML-ready structure (tuples to lists, ``None`` dropped)."""
    if dataclasses.is_dataclass(obj):
        out = {}
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            if v is not None:
                out[f.name] = to_dict(v)
        return out
    if isinstance(obj, tuple | list):
        return [to_dict(v) for v in obj]
    return obj
