"""Build the API reference of biped_hill from its docstrings (numpydoc) with pdoc.

    python scripts/build_docs.py [--out docs/api]

Writes one HTML page per module, subpackages' modules included, and ``index.html``, a landing
page that lists every module with the first line of its docstring. Three adjustments to pdoc:

- a package's page lists all its submodules (pdoc lists only those its ``__all__`` names, and
  the package's ``__all__`` names its public API, not its modules);
- Sphinx's ``~`` (``:func:`~biped_hill.gait.run_gait```, "show the last name only") is dropped
  before pdoc reads the role, which would otherwise render a literal ``~biped_hill...``;
- a record's field without a docstring of its own takes its entry of the class docstring's
  numpydoc ``Attributes`` (or ``Parameters``) section, so no field is listed without a description.

The reference is checked in (docs/api) and the test suite builds it afresh (tests/test_docs.py).
"""

from __future__ import annotations

import argparse
import functools
import html
import inspect
import pkgutil
import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import biped_hill  # noqa: E402


def _skipped(name: str) -> bool:
    """A module not documented: ``__main__`` (importing it runs the command) and private ones."""
    return any(part.startswith("_") for part in name.split(".")[1:])


def all_modules() -> list[str]:
    """The package and every module in it, subpackages' included, parents before children."""
    names = [m.name for m in pkgutil.walk_packages(biped_hill.__path__, "biped_hill.")]
    return ["biped_hill", *sorted(n for n in names if not _skipped(n))]


def modules() -> list[str]:
    """The specifications to hand pdoc: every module, less those pdoc already adds from an earlier
    one (it follows a package's ``__all__``: ``biped_hill`` adds ``biped_hill.replay``), since a
    module given twice is a warning."""
    from pdoc import extract

    covered, specs = set(), []
    for name in all_modules():
        if name not in covered:
            specs.append(name)
            covered.update(extract.walk_specs([name]))
    return specs


_ROLE = re.compile(r"(:py)?:(mod|func|data|const|class|meth|attr|exc|obj):`~")


def _strip_tilde(rst):
    """pdoc's reST conversion, with Sphinx's ``~`` shortening dropped first (pdoc keeps it literally)."""

    @functools.wraps(rst)
    def convert(contents, source_file):
        return rst(_ROLE.sub(lambda m: f"{m.group(1) or ''}:{m.group(2)}:`", contents), source_file)

    return convert


_SECTION = re.compile(r"^(Attributes|Parameters)\n-+\n(.*?)(?=^\S[^\n]*\n-+\n|\Z)", re.M | re.S)


def attribute_docs(docstring: str) -> dict[str, str]:
    """Field name -> its description, from a numpydoc class docstring's ``Attributes`` section, then
    its ``Parameters`` section (``a, b : type`` entries give each name the same text, as do the names
    after "with" in ``free_c1 : bool, with c1 : (lo, hi)``; an entry with no text below gives its type)."""
    out: dict[str, str] = {}
    for _, body in sorted(_SECTION.findall(inspect.cleandoc(docstring or "")), key=lambda m: m[0] != "Attributes"):
        entry, text = None, []
        for line in [*body.splitlines(), "END"]:
            if line and not line[0].isspace():
                for part in [] if entry is None else entry.split(";"):  # "a : float, rad;  b : Geometry"
                    names, _, kind = part.partition(" : ")
                    described = " ".join(t.strip() for t in text).strip() or kind.strip()
                    # "free_c1 : bool, with c1 : (lo, hi) N s/m": the bounds named after "with" too
                    paired = (
                        re.findall(r"(\w+)(?= \(|,| bounds| :|$)", kind.split(", with ", 1)[1])
                        if ", with " in kind
                        else []
                    )
                    for name in [*(n.strip() for n in names.split(",")), *paired]:
                        if name.isidentifier() and described:
                            out.setdefault(name, described)
                entry, text = line, []
            elif entry is not None:
                text.append(line)
    return out


def _patch_pdoc() -> None:
    """The three adjustments of the module docstring (pdoc's own functions wrapped, once)."""
    import pdoc.doc
    import pdoc.docstrings

    if getattr(pdoc.doc, "_biped_hill_patched", False):
        return
    pdoc.docstrings.rst = _strip_tilde(pdoc.docstrings.rst)

    fields = pdoc.doc.Class._var_docstrings.func

    def var_docstrings(self):
        out = dict(fields(self))
        declared = set(self._var_annotations) | set(vars(self.obj))  # not instance attributes: pdoc would add them
        for name, text in attribute_docs(self.obj.__doc__).items():
            if name in declared and not out.get(name):
                out[name] = text
        return out

    listed = pdoc.doc.Module.submodules.func

    def submodules(self):
        if not self.is_package:
            return listed(self)
        names = [m.name for m in pkgutil.iter_modules(self.obj.__path__, f"{self.modulename}.")]
        return [pdoc.doc.Module.from_name(n) for n in sorted(names) if not _skipped(n)]

    for cls, name, func in (
        (pdoc.doc.Class, "_var_docstrings", var_docstrings),
        (pdoc.doc.Module, "submodules", submodules),
    ):
        prop = functools.cached_property(func)
        prop.__set_name__(cls, name)
        setattr(cls, name, prop)
    pdoc.doc._biped_hill_patched = True


def _landing_page(out: Path, names: list[str]) -> None:
    """``index.html``: every module, linked, with the first line of its docstring."""
    import importlib

    rows = []
    for name in names:
        doc = inspect.getdoc(importlib.import_module(name)) or ""
        first = doc.strip().split("\n\n")[0].replace("\n", " ")
        first = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", first).replace("``", "")
        href = name.replace(".", "/") + ".html"
        depth = name.count(".")
        rows.append(
            f'<li style="margin-left:{1.5 * depth:g}em"><a href="{href}"><code>{html.escape(name)}</code></a>'
            f" &mdash; {html.escape(first)}</li>"
        )
    page = (
        '<!doctype html>\n<html>\n<head>\n<meta charset="utf-8">\n<title>biped_hill API reference</title>\n'
        "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.5}li{margin:.2em 0}"
        "</style>\n</head>\n<body>\n<h1>biped_hill API reference</h1>\n"
        f"<p>Every module of the package ({len(names)}), each package's modules below it; the public API "
        'is <a href="biped_hill.html">biped_hill</a> (its <code>__all__</code>).</p>\n'
        '<ul style="list-style:none;padding:0">\n' + "\n".join(rows) + "\n</ul>\n</body>\n</html>\n"
    )
    (out / "index.html").write_text(page, encoding="utf-8")


def build(out: Path) -> list[Path]:
    """Render the reference into ``out`` (emptied first); the pages written."""
    import warnings

    import pdoc
    import pdoc.render

    # Optimum's axis fields are generated from biped_hill.space.AXES (no line of source declares
    # them): pdoc says so and documents them with the class, which is where they belong
    warnings.filterwarnings(
        "ignore", r"Cannot determine where biped_hill\.sweep(\.grid)?\.(_OptimumAxes|Optimum)\.\w+ is taken from"
    )
    for name in biped_hill.__all__:  # resolve the lazy names (replay: the function, not the module)
        getattr(biped_hill, name)
    out = Path(out)
    if out.exists():
        shutil.rmtree(out)
    _patch_pdoc()
    pdoc.render.configure(docformat="numpy", show_source=False, search=False)
    pdoc.pdoc(*modules(), output_directory=out)
    _landing_page(out, all_modules())
    return sorted(out.rglob("*.html"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "api", help="output folder (emptied first)")
    args = p.parse_args(argv)
    pages = build(args.out)
    print(f"{len(pages)} pages written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
