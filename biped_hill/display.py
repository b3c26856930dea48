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
