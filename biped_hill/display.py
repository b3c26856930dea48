"""Short text and HTML views of results (``repr`` and notebooks' ``_repr_html_``).

A result holds whole trajectories; its ``repr`` shows only what identifies it and its
headline numbers, and ``_repr_html_`` the same as a small table.
"""

from __future__ import annotations

import html


def short_repr(name: str, rows: list[tuple[str, str]]) -> str:
    """``Name(key=value, ...)`` from (key, formatted value) rows."""
    return f"{name}(" + ", ".join(f"{k}={v}" for k, v in rows) + ")"


def html_table(name: str, rows: list[tuple[str, str]]) -> str:
    """A two-column HTML table titled ``name``."""
    body = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in rows
    )
    return f"<table><caption style='text-align:left'><b>{html.escape(name)}</b></caption>{body}</table>"


MAX_FIELDS = 8  # fields a compact repr shows before it counts the rest


def value_text(value) -> str:
    """A field's value in a few characters: arrays by shape, numbers short, records by class name."""
    if value is None or isinstance(value, bool | int):
        return repr(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return repr(value) if len(value) <= 40 else repr(value[:37] + "...")
    shape = getattr(value, "shape", None)
    if shape is not None and hasattr(value, "dtype"):
        if len(shape) == 0:
            return value_text(value.item())
        if len(shape) == 1 and shape[0] <= 4 and value.dtype.kind in "fiub":
            return "[" + ", ".join(value_text(x.item()) for x in value) + "]"
        return "array(" + ", ".join(str(n) for n in shape) + ")"
    if isinstance(value, tuple | list):
        if len(value) <= 4 and all(v is None or isinstance(v, bool | int | float | str) for v in value):
            inner = ", ".join(value_text(v) for v in value)
            return f"({inner}{',' if len(value) == 1 else ''})" if isinstance(value, tuple) else f"[{inner}]"
        return f"<{len(value)} items>"
    if isinstance(value, dict):
        return f"<{len(value)} keys>"
    return f"{type(value).__name__}(...)"


def compact_repr(obj, names=None, limit: int = MAX_FIELDS) -> str:
    """``Name(field=value, ...)`` of a dataclass: ``names`` (default: its fields, the first
    ``limit`` of them, the rest counted), each value by :func:`value_text`; arrays show their shape.

    A record assigns it in its class body (``__repr__ = compact_repr``), where ``dataclass`` keeps it.
    """
    import dataclasses

    fields = [f.name for f in dataclasses.fields(obj) if f.repr]
    shown = list(names) if names is not None else fields[:limit]
    text = short_repr(type(obj).__name__, [(n, value_text(getattr(obj, n))) for n in shown])
    hidden = len([f for f in fields if f not in shown])
    return text if hidden == 0 else f"{text[:-1]}, ... {hidden} more)"
