"""Angles at the package's edges: SI radians inside, the paper's degrees in files and text.

Every angle the library holds is in radians (GaitParams, Geometry, SweepGrid, Optimum,
SearchSpace, MuscleOptimum); the command line, the report and the files users read (the sweep's
NetCDF coordinates and attributes, its CSV, the ``--json`` outputs) show degrees, as the paper
does. The conversion in is :func:`math.radians`; the conversion out is :func:`degrees`, which
gives back the degrees a value was made from, so that ``SweepGrid.from_degrees(theta_knee=(30,))``
labels its files 30, not 30.000000000000004. Nothing here depends on the rest of the package.
"""

from __future__ import annotations

import math


def degrees(rad: float, label: float | None = None) -> float:
    """An angle in degrees: ``label`` if it converts to exactly ``rad`` (the degrees the angle was
    given in), else the shortest decimal whose :func:`math.radians` is exactly ``rad``.

    ``math.degrees(math.radians(d))`` differs from ``d`` in the last bit for about one value in
    eight (30 and 48 among them); this returns ``d`` itself for any ``d`` of up to 15 significant
    digits, so that a value in degrees survives the trip through radians and a file's label
    converts back to the very radians that were computed with. An angle that no decimal maps to
    exactly (one made in radians) gets :func:`math.degrees`.

    Parameters
    ----------
    rad : float
        Angle, rad.
    label : float or None
        The degrees ``rad`` was made from, if known (kept only if it converts to ``rad``), deg.

    Returns
    -------
    float
        The same angle, deg.
    """
    rad = float(rad)
    if label is not None and math.radians(label) == rad:
        return float(label)
    deg = math.degrees(rad)
    if not math.isfinite(deg):
        return deg
    for digits in range(1, 18):
        shortest = float(f"{deg:.{digits}g}")
        if math.radians(shortest) == rad:
            return shortest
    return deg


def degrees_all(values, labels=None) -> tuple[float, ...]:
    """:func:`degrees` of each of ``values`` (rad), with its label from ``labels`` if given, as a
    tuple (deg)."""
    labels = (None,) * len(values) if labels is None or len(labels) != len(values) else labels
    return tuple(degrees(v, label) for v, label in zip(values, labels, strict=True))


def radians_all(values) -> tuple[float, ...]:
    """:func:`math.radians` of each of ``values`` (deg), as a tuple (rad)."""
    return tuple(math.radians(v) for v in values)
