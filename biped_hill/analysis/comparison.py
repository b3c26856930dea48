"""The study against the paper: its numbers beside ours, the two anchors, the physical preset, the
muscle arrangements.

Pure functions over sweeps and gait summaries; each returns a frozen dataclass the report renders.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..paper import PAPER
from .grid import paper_point, rejection_reasons
from .trends import check_trends

PAPER_MUSCLE = "knee_1_extensor"  # in an arrangement, the muscle doing the paper's muscle 1's job


def muscle_names(result) -> tuple:
    """The muscles of a GaitResult by their labels ("1".."4" for the paper's, else their names)."""
    return tuple(str(x) for x in result.arrangement.muscle_labels)


def paper_muscle(names) -> int:
    """Index of the paper's muscle 1 (the stance knee's extensor) among ``names``: the first muscle
    of the paper's arrangement, :data:`PAPER_MUSCLE` in the others."""
    names = [str(n) for n in names]
    return names.index(PAPER_MUSCLE) if PAPER_MUSCLE in names else 0


@dataclass(frozen=True)
class Compared:
    """One of our numbers beside the paper's.

    Attributes
    ----------
    value, paper : float
    magnitude : bool
        Compare |value| with the paper's (the paper writes forces with the opposite sign).
    """

    value: float
    paper: float
    magnitude: bool = False

    @property
    def percent(self) -> float:
        """100 (ours - paper) / paper, %."""
        ours = abs(self.value) if self.magnitude else self.value
        return 100.0 * (ours - self.paper) / self.paper


@dataclass(frozen=True)
class PointNumbers:
    """The sweep's numbers at the paper's optimum point (its first muscle set)."""

    feasible: bool
    cot_f: Compared
    cot_fh: Compared
    peak_t1: Compared
    peak_fh1: Compared


@dataclass(frozen=True, kw_only=True)
class OurNumbers:
    """One run's numbers for the side-by-side table (muscle 1: the paper's, see :func:`paper_muscle`).

    Attributes
    ----------
    cot_pmb, cot_f, cot_fh, peak_t1, peak_fh1 : Compared
        At the run's optimum (peak forces in N).
    optimum : tuple of 4 float
        theta_knee deg, L_ex m, theta_ex_knee deg, theta_ex_hip deg.
    same_optimum : bool
        The optimum is the paper's.
    fh1_excess : float
        100 (|peak F_h,1| / |peak T_1| - 1), %.
    k2_1 : float
        The tendon stiffness of muscle 1, N/m.
    stretch_1 : float
        The tendon stretch of muscle 1 at its peak tension, m.
    at_paper_point : PointNumbers or None
        None when the paper's optimum is off the grid.
    """

    cot_pmb: Compared
    optimum: tuple
    same_optimum: bool
    cot_f: Compared
    cot_fh: Compared
    peak_t1: Compared
    peak_fh1: Compared
    fh1_excess: float
    k2_1: float
    stretch_1: float
    at_paper_point: PointNumbers | None


def _point_numbers(ds, muscle: int) -> PointNumbers | None:
    point = paper_point(ds)
    if point is None:
        return None
    name = ds["muscle"].values[muscle]
    at = ds.sel(point)
    return PointNumbers(
        feasible=bool(at["feasible"].values.item()),
        cot_f=Compared(float(at["COT_F"].values.item()), PAPER["cot_f"]),
        cot_fh=Compared(float(at["COT_Fh"].values.item()), PAPER["cot_fh"]),
        peak_t1=Compared(float(at["peak_tension"].sel(muscle=name)), PAPER["peak_t1"]),
        peak_fh1=Compared(float(at["peak_Fh"].sel(muscle=name)), PAPER["peak_fh1"], magnitude=True),
    )


def our_numbers(sweep, summary, hill, muscle: int = 0) -> OurNumbers:
    """Our numbers beside the paper's: the sweep's optimum, its gait's ``summary`` (muscle ``muscle``
    is the paper's muscle 1) with ``hill`` (its k2 for the tendon stretch), the paper's point."""
    opt, s, k = sweep.optimum, summary, muscle
    k2 = hill.arrays(len(s.peak_tension))["k2"][k]
    point = opt.point
    return OurNumbers(
        cot_pmb=Compared(s.cot_pmb, PAPER["cot_pmb"]),
        optimum=point,
        same_optimum=point == PAPER["optimum"],
        cot_f=Compared(opt.cot_f, PAPER["cot_f"]),
        cot_fh=Compared(opt.cot_fh, PAPER["cot_fh"]),
        peak_t1=Compared(s.peak_tension[k], PAPER["peak_t1"]),
        peak_fh1=Compared(s.peak_fh[k], PAPER["peak_fh1"], magnitude=True),
        fh1_excess=100 * (abs(s.peak_fh[k]) / abs(s.peak_tension[k]) - 1),
        k2_1=k2,
        stretch_1=s.peak_tension[k] / k2,
        at_paper_point=_point_numbers(sweep.dataset, k),
    )


@dataclass(frozen=True, kw_only=True)
class AnchorRun:
    """One anchor's sweep: COT_F along theta_knee and the touch-down it needs.

    Attributes
    ----------
    anchor : str
    theta_knee, cot_f : tuple of float
        deg, and COT_F at the first geometry and muscle set.
    cot_f_falls : bool
        COT_F falls strictly with theta_knee.
    max_impulse_z, max_energy_loss, max_hip_residual : float
        Over the grid: N s, J, m.
    f_max, cot_fh : float
        Of the optimum gait, N, and of the sweep's optimum.
    """

    anchor: str
    theta_knee: tuple
    cot_f: tuple
    cot_f_falls: bool
    max_impulse_z: float
    max_energy_loss: float
    max_hip_residual: float
    f_max: float
    cot_fh: float


def anchor_run(sweep, summary) -> AnchorRun:
    """:class:`AnchorRun` of a sweep and its optimum gait's ``summary``."""
    ds = sweep.dataset
    cot = ds["COT_F"].isel(L_ex=0, theta_ex_knee=0, theta_ex_hip=0, k1=0, k2=0, c1=0, x_a0=0)
    hip = np.hypot(ds["touchdown_hip_error_x"].values, ds["touchdown_hip_error_z"].values)
    return AnchorRun(
        anchor=ds.attrs.get("anchor", "hip"),
        theta_knee=tuple(float(k) for k in cot["theta_knee"].values),
        cot_f=tuple(float(c) for c in cot.values),
        cot_f_falls=bool(np.all(np.diff(cot.values) < 0)),
        max_impulse_z=float(np.max(np.abs(ds["touchdown_impulse_z"].values))),
        max_energy_loss=float(np.max(ds["impact_energy_loss"].values)),
        max_hip_residual=float(np.max(hip)),
        f_max=summary.f_max,
        cot_fh=sweep.optimum.cot_fh,
    )


@dataclass(frozen=True, kw_only=True)
class PhysicalComparison:
    """The study's sweep beside the same grid under the physical preset.

    Attributes
    ----------
    study, physical : Optimum or None
    n_gaits, n_feasible, n_feasible_physical : int
    reasons : tuple of (str, int)
        Why the physical sweep rejects gaits, most common first.
    trends : tuple of (Trend, Trend)
        Each of the paper's trends on the study and on the physical sweep.
    """

    study: object
    physical: object
    n_gaits: int
    n_feasible: int
    n_feasible_physical: int
    reasons: tuple
    trends: tuple


def physical_comparison(sweep, physical) -> PhysicalComparison:
    """:class:`PhysicalComparison` of two SweepResults of one grid."""
    trends = zip(check_trends(sweep.dataset), check_trends(physical.dataset), strict=True)
    return PhysicalComparison(
        study=sweep.optimum,
        physical=physical.optimum,
        n_gaits=sweep.n_gaits,
        n_feasible=sweep.n_feasible,
        n_feasible_physical=physical.n_feasible,
        reasons=rejection_reasons(physical.dataset),
        trends=tuple(trends),
    )


def tendon_energy(force: float, k2: float) -> float:
    """Elastic energy of a tendon of stiffness ``k2`` (N/m) under ``force`` (N), J."""
    return force**2 / (2 * k2)


# ---------------------------------------------------------------------------- muscle arrangements
FREE_LENGTH_RATIO = 0.5  # the paper's x_a0 = 0.25 m is about half its muscles' length


@dataclass(frozen=True)
class ArrangementRow:
    """One arrangement and sharing rule at one gait (for the report's comparison)."""

    gait: str
    arrangement: str
    n_muscles: int
    sharing: str
    summary: object  # the gait layer's Summary

    @property
    def pays_off(self) -> bool:
        """The Hill muscle costs less than the bare actuator (COT_Fh < COT_F)."""
        return self.summary.cot_fh < self.summary.cot_f

    @property
    def below_joint(self) -> bool:
        """COT_F below the joint-level COT (energy moved between joints)."""
        return self.summary.cot_f < self.summary.cot_joint * (1 - 1e-6)


def largest_magnitude(values) -> float | None:
    """The entry of largest magnitude, ignoring undefined (NaN) ones (None if none is defined)."""
    v = np.asarray(values, dtype=float)
    if not np.isfinite(v).any():
        return None
    return float(v[np.nanargmax(np.abs(v))])


# ---------------------------------------------------------------------------- the fair comparison
PARAMETER_SETS = {
    "Table 1": "the paper's Table 1 (k1 1e3 N/m, k2 3e4 N/m, c1 10 N s/m)",
    "equal joint stiffness": "Table 1's k1 and c1, each muscle's k2 by the tendon rule equal-joint-stiffness",
    "optimized": "k1, k2 and c1 (one set for all muscles) searched under the strict rules",
}


@dataclass(frozen=True, kw_only=True)
class FairRow:
    """One arrangement at one gait with one parameter set, in the fair comparison.

    Attributes
    ----------
    gait : str
        Which gait (a label: the paper's gait, this study's optimum).
    arrangement : str
    n_muscles : int
    parameters : str
        Which parameter set (a key of :data:`PARAMETER_SETS`).
    sharing : str
        The sharing rule the row is scored with (the one that suits the arrangement: ``exact`` for
        the paper's push-pull muscles, ``pull-only`` for tension-only ones).
    hill : HillParams
        The parameters scored.
    summary : Summary
        The gait layer's, with its verdict under the strict rules.
    searched_with : str or None
        The sharing rule of the parameter search (None: not searched). The search scores a whole
        population at once, which a rule that depends on the Hill parameters (``pull-only``) cannot;
        it searches with the arrangement's per-sample rule and the row is scored with ``sharing``.
    evaluations : int
        Parameter sets the search scored (0: not searched).
    """

    gait: str
    arrangement: str
    n_muscles: int
    parameters: str
    sharing: str
    hill: object
    summary: object
    searched_with: str | None = None
    evaluations: int = 0

    def __post_init__(self):
        from ..errors import ParameterError

        if self.parameters not in PARAMETER_SETS:
            raise ParameterError("parameters", self.parameters, f"must be one of {', '.join(PARAMETER_SETS)}")

    @property
    def feasible(self) -> bool:
        """The package's verdict (the only source of the word)."""
        return bool(self.summary.feasible)

    @property
    def pays_off(self) -> bool:
        """COT_Fh < COT_F."""
        return self.summary.cot_fh < self.summary.cot_f

    @property
    def tendon_strain(self) -> float | None:
        """The largest-magnitude tendon strain over the muscles and the step."""
        return largest_magnitude(self.summary.peak_strain)

    @property
    def fibre_strain(self) -> float | None:
        """The largest-magnitude fibre strain (x_a - x_a0) / x_a0."""
        return largest_magnitude(self.summary.peak_fibre_strain)

    @property
    def push_impulse(self) -> float:
        """The largest impulse with which a tension-only contractile element pushes, N s (0: none)."""
        values = [float(x) for x in self.summary.fh_push_impulse]
        return max(values, default=0.0)
