"""Exact time derivatives by truncated derivative arithmetic ("jets").

A :class:`Jet` of order ``n`` holds a quantity and its first ``n`` time derivatives,
``d[k] = d^k u / dt^k``, each an array over samples. Arithmetic and the elementary
functions propagate all derivatives exactly (Leibniz rule for products; for a function
``f(u)`` whose derivative is algebraic in ``f`` and ``u``, the derivative jet is built
recursively at one order less). This is forward-mode automatic differentiation in time:
the plan's positions, velocities, accelerations and jerks come out analytic, with no
finite differences.
"""

from __future__ import annotations

from math import comb

import numpy as np


class Jet:
    """A value and its time derivatives up to a fixed order.

    Parameters
    ----------
    derivs : array_like, shape (order + 1, ...)
        ``derivs[k]`` is the k-th time derivative; trailing axes are sample axes and
        broadcast like numpy arrays.
    """

    __slots__ = ("d",)
    __array_priority__ = 1000  # so that ndarray op Jet defers to Jet

    def __init__(self, derivs):
        self.d = np.asarray(derivs, dtype=float)
        if self.d.ndim == 0:
            raise ValueError("a Jet needs at least its value: derivs must have a leading axis")

    # ------------------------------------------------------------------ construction
    @classmethod
    def constant(cls, value, order: int) -> Jet:
        """A constant: value with ``order`` zero derivatives."""
        v = np.asarray(value, dtype=float)
        d = np.zeros((order + 1,) + v.shape)
        d[0] = v
        return cls(d)

    @classmethod
    def _from_value_and_rate(cls, value, rate: Jet | None) -> Jet:
        """Jet whose value is ``value`` and whose derivative jet is ``rate``."""
        value = np.asarray(value, dtype=float)
        if rate is None:
            return cls(value[None, ...])
        shape = np.broadcast_shapes(value.shape, rate.d.shape[1:])
        d = np.empty((rate.order + 2,) + shape)
        d[0] = value
        d[1:] = rate.d
        return cls(d)

    # ------------------------------------------------------------------ structure
    @property
    def order(self) -> int:
        return self.d.shape[0] - 1

    @property
    def value(self) -> np.ndarray:
        return self.d[0]

    def truncate(self, order: int) -> Jet:
        """The same quantity with derivatives only up to ``order``."""
        return Jet(self.d[: order + 1])

    def rate(self) -> Jet | None:
        """The derivative as a jet of one order less (None for an order-0 jet)."""
        return Jet(self.d[1:]) if self.order > 0 else None

    def __getitem__(self, index) -> Jet:
        """Index the sample axes: ``jet[i]`` indexes every derivative alike."""
        if not isinstance(index, tuple):
            index = (index,)
        return Jet(self.d[(slice(None),) + index])

    # ------------------------------------------------------------------ arithmetic
    @staticmethod
    def _coerce(other, order: int) -> Jet:
        return other if isinstance(other, Jet) else Jet.constant(other, order)

    def _common(self, other) -> tuple[Jet, Jet]:
        """Both operands at the lower of their orders, sample axes aligned for broadcasting."""
        other = self._coerce(other, self.order)
        n = min(self.order, other.order)
        a, b = self.d[: n + 1], other.d[: n + 1]
        extra = a.ndim - b.ndim
        if extra > 0:
            b = b.reshape((n + 1,) + (1,) * extra + b.shape[1:])
        elif extra < 0:
            a = a.reshape((n + 1,) + (1,) * (-extra) + a.shape[1:])
        return Jet(a), Jet(b)

    def __add__(self, other):
        a, b = self._common(other)
        return Jet(a.d + b.d)

    __radd__ = __add__

    def __sub__(self, other):
        a, b = self._common(other)
        return Jet(a.d - b.d)

    def __rsub__(self, other):
        a, b = self._common(other)
        return Jet(b.d - a.d)

    def __neg__(self):
        return Jet(-self.d)

    def __mul__(self, other):
        if not isinstance(other, Jet):
            return Jet(self.d * np.asarray(other, dtype=float)[None, ...])
        a, b = self._common(other)
        n = a.order
        shape = np.broadcast_shapes(a.d.shape[1:], b.d.shape[1:])
        out = np.zeros((n + 1,) + shape)
        for k in range(n + 1):
            for i in range(k + 1):
                out[k] += comb(k, i) * a.d[i] * b.d[k - i]
        return Jet(out)

    __rmul__ = __mul__

    def __truediv__(self, other):
        if not isinstance(other, Jet):
            return Jet(self.d / np.asarray(other, dtype=float)[None, ...])
        a, b = self._common(other)
        h0 = a.d[0] / b.d[0]
        if a.order == 0:
            return Jet(h0[None, ...])
        a_low, b_low = _lower(a), _lower(b)
        # h' = (a' - h b') / b, every factor at one order less
        rate = (a.rate() - (a_low / b_low) * b.rate()) / b_low
        return Jet._from_value_and_rate(h0, rate)

    def __rtruediv__(self, other):
        return Jet.constant(other, self.order) / self

    def __pow__(self, exponent: int):
        if not (isinstance(exponent, int) and exponent >= 0):
            raise ValueError(f"Jet power needs a non-negative integer exponent, got {exponent!r}")
        out = Jet.constant(np.ones_like(self.d[0]), self.order)
        for _ in range(exponent):
            out = out * self
        return out


def _lower(u: Jet) -> Jet:
    """``u`` at one order less (the order a derivative jet is built at)."""
    return u.truncate(u.order - 1)


def sin(u: Jet) -> Jet:
    """sin(u); d/dt sin u = cos(u) u'."""
    rate = None if u.order == 0 else cos(_lower(u)) * u.rate()
    return Jet._from_value_and_rate(np.sin(u.value), rate)


def cos(u: Jet) -> Jet:
    """cos(u); d/dt cos u = -sin(u) u'."""
    rate = None if u.order == 0 else -sin(_lower(u)) * u.rate()
    return Jet._from_value_and_rate(np.cos(u.value), rate)


def sqrt(u: Jet) -> Jet:
    """sqrt(u); d/dt sqrt u = u' / (2 sqrt u)."""
    rate = None if u.order == 0 else u.rate() / (2.0 * sqrt(_lower(u)))
    return Jet._from_value_and_rate(np.sqrt(u.value), rate)


def arccos(u: Jet) -> Jet:
    """arccos(u); d/dt arccos u = -u' / sqrt(1 - u^2)."""
    rate = None
    if u.order > 0:
        low = _lower(u)
        rate = -u.rate() / sqrt(1.0 - low * low)
    return Jet._from_value_and_rate(np.arccos(u.value), rate)


def arctan2(y: Jet, x: Jet) -> Jet:
    """atan2(y, x); d/dt = (x y' - y x') / (x^2 + y^2)."""
    y, x = y._common(x)
    rate = None
    if y.order > 0:
        yl, xl = _lower(y), _lower(x)
        rate = (xl * y.rate() - yl * x.rate()) / (xl * xl + yl * yl)
    return Jet._from_value_and_rate(np.arctan2(y.value, x.value), rate)


def polyval(coefficients, u: Jet) -> Jet:
    """Polynomial ``sum_k c[k] u^k`` (ascending coefficients) by Horner's rule."""
    last = np.asarray(coefficients[-1], dtype=float)
    out = Jet.constant(np.broadcast_to(last, np.broadcast_shapes(u.value.shape, last.shape)), u.order)
    for c in reversed(coefficients[:-1]):
        out = out * u + c
    return out


def time_polynomial(coefficients: np.ndarray, t: np.ndarray, order: int) -> Jet:
    """Jet of ``p(t) = sum_k c[k] t^k`` in the time variable itself.

    Parameters
    ----------
    coefficients : ndarray, shape (degree + 1, ...)
        Ascending coefficients; trailing axes give independent polynomials.
    t : ndarray, shape (n_samples,)
        Sample times.
    order : int
        Number of derivatives to return.

    Returns
    -------
    Jet with ``d`` of shape (order + 1, n_samples, ...).
    """
    c = np.asarray(coefficients, dtype=float)
    t = np.asarray(t, dtype=float)
    tt = Jet(np.stack([t, np.ones_like(t)] + [np.zeros_like(t)] * (order - 1))[: order + 1])
    # broadcast t over the polynomial axes
    extra = c.shape[1:]
    tt = Jet(tt.d.reshape(tt.d.shape + (1,) * len(extra)))
    return polyval(list(c), tt)
