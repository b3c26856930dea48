"""Work integrals of sampled power.

``absolute_work`` integrates |p(t)| exactly for the piecewise-linear interpolant of the
samples: an interval whose ends differ in sign is split at its zero crossing, so a sign
change costs no accuracy beyond the trapezoidal rule's O(h^2).
"""

from __future__ import annotations

import numpy as np


def absolute_work(t: np.ndarray, power: np.ndarray, axis: int = 0) -> np.ndarray:
    """int |p| dt over the samples.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Sample times, s, increasing.
    power : ndarray, shape (n, ...) (sample axis ``axis``)
        Power, W.

    Returns
    -------
    ndarray of the remaining shape, J.
    """
    p = np.moveaxis(np.asarray(power, dtype=float), axis, 0)
    h = np.diff(np.asarray(t, dtype=float)).reshape((-1,) + (1,) * (p.ndim - 1))
    a, b = p[:-1], p[1:]
    same = a * b >= 0.0
    plain = 0.5 * (np.abs(a) + np.abs(b))
    denom = np.where(same, 1.0, np.abs(a) + np.abs(b))
    crossing = 0.5 * (a * a + b * b) / denom
    return np.sum(h * np.where(same, plain, crossing), axis=0)


def signed_work(t: np.ndarray, power: np.ndarray, axis: int = 0) -> np.ndarray:
    """int p dt over the samples (trapezoidal rule), J."""
    p = np.moveaxis(np.asarray(power, dtype=float), axis, 0)
    return np.trapezoid(p, np.asarray(t, dtype=float), axis=0)
