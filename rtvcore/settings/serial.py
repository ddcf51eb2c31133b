"""Frozen settings objects to JSON data and back: what a job's config slice file holds.

:func:`to_data` turns a settings dataclass (nested dataclasses, tuples, mappings, numbers,
strings, None) into JSON-ready data; :func:`from_data` rebuilds the object from its type
hints, checking each value's type and naming the key path of the first that does not fit.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any, Union

from rtvcore.errors import ConfigError


def to_data(obj: Any) -> Any:
    """JSON-ready data of a settings object: dataclasses as mappings of their fields, tuples
    as lists, numpy scalars as Python numbers."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_data(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (tuple, list)):
        return [to_data(x) for x in obj]
    if isinstance(obj, dict):
        return {str(k): to_data(v) for k, v in obj.items()}
    if hasattr(obj, "item") and callable(obj.item):    # numpy scalar
        return obj.item()
    return obj


def _fail(where: str, data: Any, wanted: str) -> ConfigError:
    return ConfigError(f"{where}: {data!r} is not {wanted}")


def from_data(tp: Any, data: Any, where: str = "settings") -> Any:
    """The object of type ``tp`` (a settings dataclass or a field's type) that
    :func:`to_data` gave ``data``.

    Raises
    ------
    ConfigError
        ``<where>.<key path>: <value> is not <type>``, or a missing or unknown key.
    """
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(data, dict):
            raise _fail(where, data, f"a mapping ({tp.__name__})")
        hints = typing.get_type_hints(tp)
        names = {f.name for f in dataclasses.fields(tp)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: "
                              f"{', '.join(sorted(names))}")
        kwargs = {}
        for f in dataclasses.fields(tp):
            if f.name in data:
                kwargs[f.name] = from_data(hints[f.name], data[f.name], f"{where}.{f.name}")
            elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(f"{where}: missing key '{f.name}'")
        return tp(**kwargs)
    if origin in (Union, types.UnionType):
        args = typing.get_args(tp)
        if data is None:
            if type(None) in args:
                return None
            raise _fail(where, data, " or ".join(_name(a) for a in args))
        members = [a for a in args if a is not type(None)]
        if len(members) == 1:             # an optional field: the member's own error
            return from_data(members[0], data, where)
        for a in members:
            try:
                return from_data(a, data, where)
            except ConfigError:
                continue
        raise _fail(where, data, " or ".join(_name(a) for a in members))
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(data, (list, tuple)):
            raise _fail(where, data, "a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(from_data(args[0], x, f"{where}[{i}]") for i, x in enumerate(data))
        if len(args) != len(data):
            raise _fail(where, data, f"a list of {len(args)}")
        return tuple(from_data(a, x, f"{where}[{i}]") for i, (a, x) in enumerate(zip(args, data)))
    if origin is dict:
        kt, vt = typing.get_args(tp)
        if not isinstance(data, dict):
            raise _fail(where, data, "a mapping")
        return {from_data(kt, k, where): from_data(vt, v, f"{where}.{k}") for k, v in data.items()}
    if tp is Any:
        return data
    if tp is bool:
        if not isinstance(data, bool):
            raise _fail(where, data, "true or false")
        return data
    if tp is int:
        if isinstance(data, bool) or not isinstance(data, int):
            raise _fail(where, data, "an integer")
        return data
    if tp is float:
        if isinstance(data, bool) or not isinstance(data, (int, float)):
            raise _fail(where, data, "a number")
        return float(data)
    if tp is str:
        if not isinstance(data, str):
            raise _fail(where, data, "a string")
        return data
    raise TypeError(f"{where}: no rule for type {tp!r}")


def _name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))
