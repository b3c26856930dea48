"""Wide records are built by keyword: a frozen dataclass of seven or more fields is ``kw_only``.

A record built positionally silently shifts every later field when one is added or reordered;
with ``kw_only=True`` such a construction fails at once. Read from the source (``ast``).
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "biped_hill"
WIDE = 7  # fields

# records not (yet) kw_only, each with its reason
NOT_KW_ONLY = {
    # issue 22 reworks these modules (one muscle layer, one verdict, the cost seam, the
    # parameter space): their records change shape there
    "evaluator.Evaluation": "issue 22 (one verdict)",
    "evaluator.Sensitivity": "issue 22 (one verdict)",
    "optimize.MuscleOptimum": "issue 22 (one verdict)",
    "sweep.tasks._Task": "issue 22 (the parameter space)",
    "sweep.grid.SweepGrid": "issue 22 (the parameter space)",
    "sweep.grid.Optimum": "issue 22 (the parameter space)",
    "sweep.grid.SweepResult": "issue 22 (the parameter space)",
    "search.SearchSpace": "issue 22 (the parameter space)",
    "search.BoxResult": "issue 22 (the parameter space)",
    "space.Axis": "a declaration table: its five leading columns (name, owner, field, unit, bounds) read as a row",
}


def _records():
    """(module.Class, number of init fields, kw_only) of every dataclass of the package."""
    for path in sorted(ROOT.rglob("*.py")):
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ClassDef):
                continue
            for dec in node.decorator_list:
                call = dec if isinstance(dec, ast.Call) else None
                name = ast.unparse(call.func if call else dec)
                if name not in ("dataclass", "dataclasses.dataclass"):
                    continue
                kw_only = any(k.arg == "kw_only" and ast.literal_eval(k.value) for k in (call.keywords if call else ()))
                fields = [
                    s
                    for s in node.body
                    if isinstance(s, ast.AnnAssign)
                    and "ClassVar" not in ast.unparse(s.annotation)
                    and not (
                        isinstance(s.value, ast.Call)
                        and any(
                            k.arg == "init" and isinstance(k.value, ast.Constant) and k.value.value is False
                            for k in s.value.keywords
                        )
                    )
                ]
                yield f"{module}.{node.name}", len(fields), kw_only


def test_the_reader_finds_the_records():
    records = {name: (n, kw) for name, n, kw in _records()}
    assert records["plan.Plan"] == (14, True)
    assert records["params.Sampling"] == (3, False)
    assert records["template.Template"][0] == 8  # memo is init=False: not counted


def test_every_wide_record_is_built_by_keyword():
    positional = [f"{name} ({n} fields)" for name, n, kw in _records() if n >= WIDE and not kw]
    unexplained = [p for p in positional if p.split(" ")[0] not in NOT_KW_ONLY]
    assert not unexplained, "make these kw_only (and build them by keyword): " + ", ".join(unexplained)
