"""How the report writes a gait point, an optimum and a difference to the paper."""

from __future__ import annotations


def fmt_point(point) -> str:
    """A gait point in the paper's units: an Optimum, or (theta_knee deg, L_ex m, theta_ex_knee deg,
    theta_ex_hip deg)."""
    if not isinstance(point, tuple):
        point = point.point
    return "{:g} deg, {:g} m, {:g} deg, {:g} deg".format(*point)


def fmt_gait(o, anchor: str) -> str:
    """An Optimum's gait in the paper's units, with the anchor and the Hill convention."""
    return f"{fmt_point(o)} (optimum, anchor {anchor}, {o.hill_convention} convention)"


def fmt_best(best) -> str:
    """An Optimum with its costs and peak force ("none feasible" for None)."""
    if best is None:
        return "none feasible"
    return f"{fmt_point(best)}: COT_F {best.cot_f:.3f}, COT_Fh {best.cot_fh:.3f}, F_max {best.f_max:.0f} N"


def fmt_pct(compared) -> str:
    """The difference of a :class:`~biped_hill.analysis.Compared` to the paper, in whole %."""
    return f"{compared.percent:+.0f} %"


def trend_verdict(t) -> str:
    """A Trend's verdict in words: "mixed" says how many of the changing pairs go the claim's way."""
    if t.verdict != "mixed":
        return t.verdict
    way = "rise" if t.direction > 0 else "fall"
    return f"mixed ({t.held} of {t.changed} changing pairs {way})"


MODEL_DOC = "docs/model.md"  # the model's description, shipped with the package's source


def anchor(heading: str) -> str:
    """The anchor a Markdown renderer (GitHub's) gives a heading: lower case, code marks and
    punctuation dropped (hyphens and underscores kept), each space a hyphen."""
    text = heading.strip().lower().replace("`", "")
    kept = "".join(c for c in text if c.isalnum() or c in " -_")
    return kept.replace(" ", "-")


def cite_model(heading: str) -> str:
    """A citation of one section of docs/model.md by its heading: ``docs/model.md#the-gait-plan``."""
    return f"{MODEL_DOC}#{anchor(heading)}"
