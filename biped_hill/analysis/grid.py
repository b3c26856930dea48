"""Statistics over a sweep's grid: COT_Fh against COT_F per L_ex, the paper's point, why gaits fail."""

from __future__ import annotations

import itertools
from collections import Counter
from dataclasses import dataclass

import numpy as np

from ..paper import PAPER
from ..sweep import DIMS, GAIT_DIMS, Optimum, find_optimum
from .trends import feasible


# ---------------------------------------------------------------------------- the grid
@dataclass(frozen=True)
class SliceStats:
    """COT_Fh against COT_F over the feasible gaits of one L_ex value (or of the whole grid).

    Attributes
    ----------
    l_ex : float or None
        m (None: the whole grid).
    n_gaits, n_feasible : int
    n_fh_above_f : int
        Feasible gaits with COT_Fh > COT_F (the Hill muscle costs more than a bare actuator).
    median_ratio : float
        Median of COT_Fh / COT_F over the feasible gaits (NaN when there are none).
    best : Optimum or None
        The feasible gait with the smallest COT_Fh.
    """

    l_ex: float | None
    n_gaits: int
    n_feasible: int
    n_fh_above_f: int
    median_ratio: float
    best: Optimum | None


@dataclass(frozen=True)
class GridStats:
    """:class:`SliceStats` of a sweep, whole and per L_ex, with the sweep's anchor and convention."""

    anchor: str
    hill_convention: str
    whole: SliceStats
    per_l_ex: tuple


def _slice_stats(ds, l_ex) -> SliceStats:
    ok = feasible(ds).values
    ratio = ds["COT_Fh"].values[ok] / ds["COT_F"].transpose(*ds["COT_Fh"].dims).values[ok]
    return SliceStats(
        l_ex=l_ex,
        n_gaits=int(ok.size),
        n_feasible=int(ok.sum()),
        n_fh_above_f=int(np.sum(ratio > 1.0)),
        median_ratio=float(np.median(ratio)) if ratio.size else float("nan"),
        best=find_optimum(ds),
    )


def grid_statistics(ds) -> GridStats:
    """How often, and by how much, the Hill muscle costs more than the bare actuator over a sweep."""
    per = tuple(_slice_stats(ds.sel(L_ex=[v]), float(v)) for v in ds["L_ex"].values)
    return GridStats(
        anchor=ds.attrs.get("anchor", "hip"),
        hill_convention=ds.attrs.get("hill_convention", "physical"),
        whole=_slice_stats(ds, None),
        per_l_ex=per,
    )


def paper_point(ds) -> dict | None:
    """The paper's optimum as a point of this sweep (its first muscle set), or None if off the grid."""
    point = dict(zip(GAIT_DIMS, PAPER["optimum"], strict=True))
    for name, value in point.items():
        if not np.any(np.isclose(ds[name].values, value)):
            return None
    point = {k: float(ds[k].values[np.isclose(ds[k].values, v)][0]) for k, v in point.items()}
    for d in DIMS[len(GAIT_DIMS) :]:
        point[d] = float(ds[d].values[0])
    return point


@dataclass(frozen=True)
class GridConclusions:
    """What the per-L_ex statistics of one sweep say.

    Attributes
    ----------
    ratios : tuple of (L_ex m, median COT_Fh / COT_F)
        The L_ex values with a finite median ratio, ascending.
    grows_as_l_ex_shrinks : bool or None
        The median ratio grows strictly as L_ex shrinks (None: fewer than two finite values).
    edge_l_ex : float or None
        The optimum's L_ex when it is the grid's largest (the paper does not give the limit).
    capped_l_ex : float or None
        The next smaller L_ex value, the limit of ``capped_best``.
    capped_best : Optimum or None
        The best gait with L_ex at most ``capped_l_ex``.
    """

    ratios: tuple
    grows_as_l_ex_shrinks: bool | None
    edge_l_ex: float | None
    capped_l_ex: float | None
    capped_best: Optimum | None


def grid_conclusions(stats: GridStats) -> GridConclusions:
    """Whether the Hill muscle's relative cost grows as L_ex shrinks, and the optimum off the grid's edge."""
    finite = tuple(sorted((sl.l_ex, sl.median_ratio) for sl in stats.per_l_ex if np.isfinite(sl.median_ratio)))
    grows = all(a[1] > b[1] for a, b in itertools.pairwise(finite)) if len(finite) > 1 else None
    best, l_values = stats.whole.best, [sl.l_ex for sl in stats.per_l_ex]
    if best is None or len(l_values) < 2 or best.l_ex != max(l_values):
        return GridConclusions(finite, grows, None, None, None)
    limit = sorted(l_values)[-2]
    capped = [sl.best for sl in stats.per_l_ex if sl.l_ex <= limit and sl.best is not None]
    capped_best = min(capped, key=lambda o: o.cot_fh) if capped else None
    return GridConclusions(finite, grows, best.l_ex, limit, capped_best)


def rejection_reasons(ds) -> tuple:
    """Why the sweep's gaits are infeasible: (reason, number of gaits), most common first."""
    reasons = Counter(r for text in ds["infeasible_reasons"].values.ravel() for r in str(text).split("; ") if r)
    return tuple(reasons.most_common())
