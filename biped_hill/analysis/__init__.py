"""What the study's numbers say: the paper's trends, statistics over the grid, the study against the
paper, the sign conventions.

Pure functions over a sweep's Dataset, gait results and sensitivity sweeps; each returns a
frozen dataclass of counts and values. The report only renders them, so every verdict it
prints is computed here, from the data, by rules stated in the docstrings:

- :mod:`~biped_hill.analysis.trends`: the paper's trend claims, counted on a sweep;
- :mod:`~biped_hill.analysis.grid`: statistics over the grid, the paper's point, rejection reasons;
- :mod:`~biped_hill.analysis.comparison`: our numbers beside the paper's, the anchors, the physical
  preset, the muscle arrangements;
- :mod:`~biped_hill.analysis.conventions`: the paper's Hill statements under each sign convention.
"""

from .comparison import (
    FREE_LENGTH_RATIO,
    PAPER_MUSCLE,
    AnchorRun,
    ArrangementRow,
    Compared,
    FairRow,
    OurNumbers,
    PhysicalComparison,
    PointNumbers,
    anchor_run,
    largest_magnitude,
    muscle_names,
    our_numbers,
    paper_muscle,
    physical_comparison,
    tendon_energy,
)
from .conventions import (
    NEARLY_ALL,
    ConventionComparison,
    HillFacts,
    Statement,
    StiffnessClaim,
    compare_conventions,
    consistent_convention,
    convention_statements,
    faster_fraction,
    hill_facts,
    stiffness_claim,
)
from .grid import (
    GridConclusions,
    GridStats,
    SliceStats,
    grid_conclusions,
    grid_statistics,
    paper_point,
    rejection_reasons,
)
from .trends import FLAT_TOL, Trend, check_trends, count_steps, feasible, monotone_trend

__all__ = [
    "FREE_LENGTH_RATIO",
    "FLAT_TOL",
    "NEARLY_ALL",
    "PAPER_MUSCLE",
    "AnchorRun",
    "ArrangementRow",
    "FairRow",
    "Compared",
    "ConventionComparison",
    "GridConclusions",
    "GridStats",
    "HillFacts",
    "OurNumbers",
    "PhysicalComparison",
    "PointNumbers",
    "SliceStats",
    "Statement",
    "StiffnessClaim",
    "Trend",
    "anchor_run",
    "check_trends",
    "compare_conventions",
    "consistent_convention",
    "convention_statements",
    "count_steps",
    "faster_fraction",
    "feasible",
    "grid_conclusions",
    "grid_statistics",
    "hill_facts",
    "largest_magnitude",
    "monotone_trend",
    "muscle_names",
    "our_numbers",
    "paper_muscle",
    "paper_point",
    "physical_comparison",
    "rejection_reasons",
    "stiffness_claim",
    "tendon_energy",
]
