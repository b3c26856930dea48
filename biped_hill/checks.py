"""Validation helpers: a value checked at its edge, or one line naming the parameter and the value.

Every parameter dataclass (:mod:`biped_hill.params`) checks its fields with them in
``__post_init__``, and public functions check their arguments with them at their edge; each
raises :class:`~biped_hill.errors.ParameterError` (a ``ValueError``). They are re-exported
from :mod:`biped_hill.params`, where they lived first.
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

from .errors import ParameterError


def _fmt(value: float, unit: str) -> str:
    """The value with its unit (angles also in degrees)."""
    if unit == "rad" and math.isfinite(value):
        return f"{math.degrees(value):.6g} deg ({value:.6g} rad)"
    return f"{value:.6g} {unit}".rstrip()


def check_real(name: str, value, unit: str = "") -> float:
    """Return ``value`` as a float, or raise ParameterError if it is not a finite real."""
    if isinstance(value, bool) or not isinstance(value, Real | np.floating | np.integer):
        raise ParameterError(name, value, "must be a real number")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(name, value, "must be finite", _fmt(value, unit))
    return value


def check_range(
    name: str,
    value,
    lo: float | None = None,
    hi: float | None = None,
    *,
    lo_open: bool = True,
    hi_open: bool = True,
    unit: str = "",
) -> float:
    """Check that a finite real lies in the interval given by ``lo``, ``hi``.

    The message names the parameter and states the interval in the parameter's unit
    (angles in degrees as well as radians).
    """
    value = check_real(name, value, unit)
    bad = (lo is not None and (value <= lo if lo_open else value < lo)) or (
        hi is not None and (value >= hi if hi_open else value > hi)
    )
    if bad:
        scale, shown_unit = (180.0 / math.pi, "deg") if unit == "rad" else (1.0, unit)
        left = "-inf" if lo is None else f"{lo * scale:.6g}"
        right = "inf" if hi is None else f"{hi * scale:.6g}"
        interval = (
            ("(" if lo_open or lo is None else "[") + f"{left}, {right}" + (")" if hi_open or hi is None else "]")
        )
        raise ParameterError(name, value, f"must lie in {interval} {shown_unit}".rstrip(), _fmt(value, unit)) from None
    return value


def check_type(name: str, value, cls, optional: bool = True):
    """Return ``value`` if it is a ``cls`` (or None when ``optional``), else raise ParameterError.

    Public functions call it at their edge, so that a wrong type is one line naming the
    argument instead of an AttributeError deep inside.
    """
    if (value is None and optional) or isinstance(value, cls):
        return value
    names = " or ".join(c.__name__ for c in (cls if isinstance(cls, tuple) else (cls,)))
    text = repr(value)
    shown = f"{text[:60]}..." if len(text) > 60 else text
    raise ParameterError(name, value, f"must be a {names}, not {type(value).__name__}", shown)


def _set(obj, name, value):
    """Set a field of a frozen dataclass, from its own ``__post_init__`` (a checked value)."""
    object.__setattr__(obj, name, value)
