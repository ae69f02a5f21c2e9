"""Argument checks of the pure-Python functions (issue 21, class 13): a value of the wrong
type raises ``TypeError`` naming the argument and what it must be, as the Rust functions do
(``dt must be a number, got str 'fast'``)."""

from __future__ import annotations

import os
from typing import Any, Optional


def _shown(value: Any) -> str:
    r = repr(value)
    return r if len(r) <= 60 else r[:57] + "..."


def type_error(name: str, expected: str, value: Any) -> TypeError:
    """The ``TypeError`` of argument ``name``: what it must be and what it got."""
    return TypeError(f"{name} must be {expected}, got {type(value).__name__} {_shown(value)}")


def path_arg(name: str, value: Any) -> str:
    """A str or os.PathLike argument as a str."""
    try:
        return os.fspath(value)
    except TypeError:
        raise type_error(name, "a path (str or os.PathLike)", value) from None


def int_arg(name: str, value: Any) -> Optional[int]:
    """An optional integer argument (a bool is not one)."""
    if value is None:
        return None
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise type_error(name, "an integer", value)
    return value.__index__()


def bool_arg(name: str, value: Any) -> bool:
    """A True/False argument (numpy booleans too)."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return bool(value)
    raise type_error(name, "True or False", value)


def iterable_arg(name: str, value: Any, expected: str) -> list:
    """An iterable argument as a list."""
    try:
        return list(value)
    except TypeError:
        raise type_error(name, expected, value) from None
