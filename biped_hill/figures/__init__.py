"""Figures. Each function returns a matplotlib Figure and never calls ``plt.show()``.

matplotlib is optional (``pip install biped_hill[plot]``) and imported only here, on use.
"""

from __future__ import annotations

from .gait import fig9_stick, fig10_tensions, fig11_muscle1_forces, fig12_muscle1_velocities, fig_grf, plot_verification
from .grid import fig6_fmax, fig7_cot_f, fig8_cot_fh
from .muscles import fig_arrangements, fig_sensitivity
from .style import JOINT_LABELS, _pyplot  # noqa: F401  (_pyplot: replay's movies and the drawer use it)

__all__ = [
    "JOINT_LABELS",
    "fig6_fmax",
    "fig7_cot_f",
    "fig8_cot_fh",
    "fig9_stick",
    "fig10_tensions",
    "fig11_muscle1_forces",
    "fig12_muscle1_velocities",
    "fig_arrangements",
    "fig_grf",
    "fig_sensitivity",
    "plot_verification",
]
