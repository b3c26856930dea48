"""The paper's trend claims, counted on a sweep: adjacent feasible pairs that rise, fall or stay."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..sweep import DIMS

FLAT_TOL = 1e-3  # relative change below which an adjacent pair "stays" (0.1 %)


# ---------------------------------------------------------------------------- trends
@dataclass(frozen=True, kw_only=True)
class Trend:
    """One of the paper's trend claims, counted on the sweep.

    Attributes
    ----------
    claim : str
    direction : int
        +1: the claim says the value rises; -1: it falls.
    rises, falls, flat : int
        Adjacent pairs (both gaits feasible) along the claim's parameter that rise, fall, or
        stay within FLAT_TOL (relative).
    verdict : str
        "holds" when every pair that changes moves in the claimed direction, "does not hold" when
        none does, "mixed" when some pairs rise and others fall (:attr:`held` of
        :attr:`changed` say which way most go), "not testable" when no pair changes.
    detail : str
    """

    claim: str
    direction: int
    rises: int
    falls: int
    flat: int
    verdict: str
    detail: str
    counted: bool = True  # False: a claim decided by another measure than adjacent pairs

    @property
    def held(self) -> int:
        """Pairs that move in the claimed direction."""
        return self.rises if self.direction > 0 else self.falls

    @property
    def against(self) -> int:
        return self.falls if self.direction > 0 else self.rises

    @property
    def unchanged(self) -> int:
        return self.flat

    @property
    def changed(self) -> int:
        """Pairs that rise or fall (beyond FLAT_TOL)."""
        return self.rises + self.falls


def count_steps(values: np.ndarray, ok: np.ndarray | None = None, tol: float = FLAT_TOL, axis: int = 0):
    """Rises, falls and flat steps between neighbours along ``axis`` (both neighbours ``ok``).

    A step is flat when it changes by at most ``tol`` relative to the larger magnitude.
    """
    v = np.asarray(values, dtype=float)
    ok = np.ones(v.shape, dtype=bool) if ok is None else np.asarray(ok, dtype=bool)
    v, ok = np.moveaxis(v, axis, 0), np.moveaxis(ok, axis, 0)
    diff = np.diff(v, axis=0)
    both = ok[1:] & ok[:-1] & np.isfinite(diff)
    flat = np.abs(diff) <= tol * np.maximum(np.abs(v[1:]), np.abs(v[:-1]))
    return (
        int(np.sum((diff > 0) & ~flat & both)),
        int(np.sum((diff < 0) & ~flat & both)),
        int(np.sum(flat & both)),
    )


def _trend(claim: str, direction: int, rises: int, falls: int, flat: int, what: str) -> Trend:
    held, against = (rises, falls) if direction > 0 else (falls, rises)
    if held + against == 0:
        verdict = "not testable"
    elif held and against:
        verdict = "mixed"  # rises and falls both: the claim's direction is not the whole story
    else:
        verdict = "holds" if held else "does not hold"
    detail = f"{what}: {rises} rise, {falls} fall, {flat} within {100 * FLAT_TOL:g} %"
    return Trend(claim=claim, direction=direction, rises=rises, falls=falls, flat=flat, verdict=verdict, detail=detail)


def _untestable(claim: str, direction: int, detail: str, counted: bool = True) -> Trend:
    """A claim the sweep cannot test (no pair to count), with the reason in ``detail``."""
    return Trend(
        claim=claim,
        direction=direction,
        rises=0,
        falls=0,
        flat=0,
        verdict="not testable",
        detail=detail,
        counted=counted,
    )


def feasible(ds):
    """Boolean DataArray over the sweep's dims: feasible, computed without error, finite COT_Fh."""
    return (ds["feasible"] & (ds["error"] == "") & np.isfinite(ds["COT_Fh"])).transpose(*ds["COT_Fh"].dims)


def monotone_trend(ds, var: str, dim: str, direction: int, claim: str) -> Trend:
    """Count adjacent pairs along ``dim`` (other dims fixed, both gaits feasible) where ``var``
    rises, falls or stays (+1: the claim says it rises, -1: falls)."""
    if ds.sizes[dim] < 2:
        return _untestable(claim, direction, f"only one value of {dim}")
    values = ds[var].transpose(dim, ...)
    ok = feasible(ds).transpose(*values.dims).values
    rises, falls, flat = count_steps(values.values, ok)
    n = rises + falls + flat
    return _trend(claim, direction, rises, falls, flat, f"of {n} adjacent feasible pairs along {dim}")


def check_trends(ds) -> list[Trend]:
    """The trends of the paper's section 4, one by one."""
    out = []
    for var in ("F_max", "COT_Fh"):
        out += [
            monotone_trend(ds, var, "theta_knee", -1, f"{var} falls with theta_knee"),
            monotone_trend(ds, var, "L_ex", -1, f"{var} falls with L_ex"),
            monotone_trend(ds, var, "theta_ex_knee", -1, f"{var} falls with theta_ex_knee"),
            monotone_trend(ds, var, "theta_ex_hip", +1, f"{var} rises with theta_ex_hip"),
        ]
    cot = ds["COT_F"].stack(other=[d for d in DIMS if d != "theta_knee"]).transpose("theta_knee", "other").values
    rows = np.any(np.isfinite(cot), axis=1)  # theta_knee values with at least one computed gait
    if not rows.any():
        out.append(_untestable("COT_F depends on theta_knee alone", -1, "no gait computed", counted=False))
        out.append(_untestable("COT_F falls with theta_knee", -1, "no gait computed"))
        return out
    c = cot[rows]
    mean = np.nanmean(c, axis=1)
    spread = float(np.max((np.nanmax(c, axis=1) - np.nanmin(c, axis=1)) / np.abs(mean)))
    alone = spread < 1e-9
    out.append(
        Trend(
            claim="COT_F depends on theta_knee alone",
            direction=-1,
            rises=0,
            falls=0,
            flat=int(alone),
            verdict="holds" if alone else "does not hold",
            detail=f"largest relative spread of COT_F across geometries and muscles at one theta_knee: {spread:.1e}",
            counted=False,
        )
    )
    means = np.full(len(cot), np.nan)
    means[rows] = mean
    rises, falls, flat = count_steps(means)
    values = ", ".join(f"{k:g}: {c:.4f}" for k, c in zip(ds["theta_knee"].values, means, strict=True))
    out.append(_trend("COT_F falls with theta_knee", -1, rises, falls, flat, f"COT_F at theta_knee {values}"))
    return out
