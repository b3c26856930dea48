"""The report's blocks (headings, paragraphs, tables, figures) and their Markdown and HTML forms.

Each block is a small frozen dataclass that writes itself as Markdown (figures linked, relative to
the report's folder) and as HTML (figures embedded as base64 PNG); :func:`to_markdown` and
:func:`to_html` join them into one document.
"""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass
from pathlib import Path

from ..errors import ParameterError


def _md_cell(x) -> str:
    return str(x).replace("|", "\\|").replace("\n", " ")


@dataclass(frozen=True)
class Heading:
    """A heading of ``level`` 1 (the title) to 6."""

    level: int
    text: str

    def __post_init__(self):
        if self.level not in range(1, 7):
            raise ParameterError("level", self.level, "must be 1 to 6")

    def markdown(self, base: Path) -> str:
        return "#" * self.level + " " + self.text

    def html(self) -> str:
        return f"<h{self.level}>{html.escape(self.text)}</h{self.level}>"


@dataclass(frozen=True)
class Paragraph:
    """A paragraph of plain text."""

    text: str

    def markdown(self, base: Path) -> str:
        return self.text

    def html(self) -> str:
        return f"<p>{html.escape(self.text)}</p>"


@dataclass(frozen=True)
class Table:
    """A table: ``header`` (k,) and ``rows`` of k cells each (any value; written with str)."""

    header: tuple
    rows: tuple

    def __post_init__(self):
        object.__setattr__(self, "header", tuple(self.header))
        object.__setattr__(self, "rows", tuple(tuple(r) for r in self.rows))
        for row in self.rows:
            if len(row) != len(self.header):
                raise ParameterError("rows", row, f"must have {len(self.header)} cells, one per column")

    def markdown(self, base: Path) -> str:
        lines = ["| " + " | ".join(_md_cell(h) for h in self.header) + " |", "|" + "---|" * len(self.header)]
        lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in self.rows]
        return "\n".join(lines)

    def html(self) -> str:
        lines = ["<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in self.header) + "</tr>"]
        lines += ["<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>" for row in self.rows]
        lines.append("</table>")
        return "\n".join(lines)


@dataclass(frozen=True)
class Figure:
    """A PNG figure at ``path`` with its ``caption``."""

    path: Path
    caption: str

    def markdown(self, base: Path) -> str:
        path = Path(self.path)
        rel = path.relative_to(base) if path.is_relative_to(base) else path
        return f"![{self.caption}]({rel.as_posix()})\n\n*{self.caption}*"

    def html(self) -> str:
        data = base64.b64encode(Path(self.path).read_bytes()).decode("ascii")
        return (
            f"<figure><img alt='{html.escape(self.caption)}' src='data:image/png;base64,{data}'>"
            f"<figcaption>{html.escape(self.caption)}</figcaption></figure>"
        )


BLOCKS = (Heading, Paragraph, Table, Figure)

_STYLE = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;"
    "vertical-align:top;font-size:0.9em}th{background:#eee}img{max-width:100%}"
)


def to_markdown(blocks, base: Path) -> str:
    """The report as Markdown; figures are linked relative to ``base`` (the report's folder)."""
    return "\n".join(part for b in blocks for part in (b.markdown(base), ""))


def to_html(blocks) -> str:
    """The report as one self-contained HTML page (figures embedded)."""
    head = "<!DOCTYPE html><html><head><meta charset='utf-8'><title>biped_hill report</title>"
    head += f"<style>{_STYLE}</style></head><body>"
    return "\n".join([head, *(b.html() for b in blocks), "</body></html>"])
