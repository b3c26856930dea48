"""matplotlib on use (a headless backend unless one is chosen) and the labels the figures share."""

from __future__ import annotations

from ..errors import BipedHillError

JOINT_LABELS = ("hip 1 (phi_th1)", "knee 1 (beta_1)", "hip 2 (phi_th2)", "knee 2 (beta_2)")


def _pyplot():
    try:
        import matplotlib

        if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - exercised only without matplotlib
        raise BipedHillError(
            "plotting needs matplotlib: pip install 'biped_hill[plot]' (or pip install matplotlib)"
        ) from exc
    return plt
