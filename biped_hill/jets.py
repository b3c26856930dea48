"""Exact time derivatives by truncated derivative arithmetic ("jets").

A :class:`Jet` of order ``n`` holds a quantity and its first ``n`` time derivatives,
``d[k] = d^k u / dt^k``, each an array over samples. Arithmetic and the elementary
functions propagate all derivatives exactly: the Leibniz rule for products, a recursion
at one order less for quotients and atan2, and Faa di Bruno's formula (to order 3) for
sin, cos, sqrt and arccos. This is forward-mode automatic differentiation in time:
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
        # an array of floats as it is (the arithmetic's results; asarray would return it too)
        d = derivs if type(derivs) is np.ndarray and derivs.dtype is _FLOAT else np.asarray(derivs, dtype=float)
        if d.ndim == 0:
            raise ValueError("a Jet needs at least its value: derivs must have a leading axis")
        self.d = d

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
        shape = _broadcast(value.shape, rate.d.shape[1:])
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
        return _jet(self.d[: order + 1])

    def rate(self) -> Jet | None:
        """The derivative as a jet of one order less (None for an order-0 jet)."""
        return _jet(self.d[1:]) if self.order > 0 else None

    def __getitem__(self, index) -> Jet:
        """Index the sample axes: ``jet[i]`` indexes every derivative alike."""
        if not isinstance(index, tuple):
            index = (index,)
        return Jet(self.d[(slice(None),) + index])

    # ------------------------------------------------------------------ arithmetic
    @staticmethod
    def _coerce(other, order: int) -> Jet:
        return other if isinstance(other, Jet) else Jet.constant(other, order)

    def _common(self, other) -> tuple[np.ndarray, np.ndarray]:
        """Both operands' derivative arrays at the lower of their orders, sample axes aligned."""
        other = self._coerce(other, self.order)
        a, b = self.d, other.d
        if a.shape == b.shape:
            return a, b
        if a.shape[0] != b.shape[0]:
            n = min(a.shape[0], b.shape[0])
            a, b = a[:n], b[:n]
        extra = a.ndim - b.ndim
        if extra > 0:
            b = b.reshape(b.shape[:1] + (1,) * extra + b.shape[1:])
        elif extra < 0:
            a = a.reshape(a.shape[:1] + (1,) * (-extra) + a.shape[1:])
        return a, b

    def __add__(self, other):
        if type(other) is Jet and self.d.shape == other.d.shape:  # the common case, at once
            return _jet(self.d + other.d)
        if not isinstance(other, Jet):  # a constant changes the value only
            d = self.d.copy()
            d[0] = d[0] + other
            return Jet(d)
        a, b = self._common(other)
        return _jet(a + b)

    __radd__ = __add__

    def __sub__(self, other):
        if type(other) is Jet and self.d.shape == other.d.shape:
            return _jet(self.d - other.d)
        if not isinstance(other, Jet):
            return self + (-np.asarray(other, dtype=float))
        a, b = self._common(other)
        return _jet(a - b)

    def __rsub__(self, other):
        return (-self) + other

    def __neg__(self):
        return _jet(-self.d)

    def __mul__(self, other):
        if type(other) in _SCALARS:  # a number scales every derivative
            return _jet(self.d * other)
        if not isinstance(other, Jet):
            return Jet(self.d * np.asarray(other, dtype=float)[None, ...])
        a, b = self._common(other)
        n = a.shape[0] - 1
        if n <= 3:  # the Leibniz rule written out, from every product a[i] b[j] at once
            ab = a[:, None] * b[None, :]
            out = np.empty((n + 1,) + ab.shape[2:])
            out[0] = ab[0, 0]
            if n == 3:
                np.add(ab[1, 0], ab[0, 1], out=out[1])
                np.add(ab[2, 0], 2.0 * ab[1, 1], out=out[2])  # 2 (a1 b1) = (2 a1) b1: a power of two
                out[2] += ab[0, 2]
                np.add(ab[3, 0], 3.0 * (ab[2, 1] + ab[1, 2]), out=out[3])
                out[3] += ab[0, 3]
            elif n >= 1:  # the terms summed in the order of the general rule below
                np.add(ab[0, 1], ab[1, 0], out=out[1])
                if n == 2:
                    np.add(ab[0, 2], 2.0 * ab[1, 1], out=out[2])
                    out[2] += ab[2, 0]
            return _jet(out)
        shape = _broadcast(a.shape[1:], b.shape[1:])
        out = np.zeros((n + 1,) + shape)
        for k in range(n + 1):
            for i in range(k + 1):
                out[k] += comb(k, i) * a[i] * b[k - i]
        return Jet(out)

    __rmul__ = __mul__

    def __truediv__(self, other):
        if not isinstance(other, Jet):
            return Jet(self.d / np.asarray(other, dtype=float)[None, ...])
        a, b = (Jet(x) for x in self._common(other))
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


_FLOAT = np.dtype(float)


def _jet(d: np.ndarray) -> Jet:
    """A Jet of ``d``, an array of floats with a leading axis (the arithmetic's results, unchecked)."""
    jet = object.__new__(Jet)
    jet.d = d
    return jet


_SCALARS = (float, np.float64)


def _broadcast(a: tuple, b: tuple) -> tuple:
    """np.broadcast_shapes of two shapes (at once when they are equal)."""
    return a if a == b else np.broadcast_shapes(a, b)


def _lower(u: Jet) -> Jet:
    """``u`` at one order less (the order a derivative jet is built at)."""
    return u.truncate(u.order - 1)


def compose(u: Jet, f: list) -> Jet:
    """phi(u) from phi and its first three derivatives at u's value (Faa di Bruno).

    Parameters
    ----------
    u : Jet of order <= 3
    f : list of 4 arrays: phi, and its first, second and third derivatives, at u.value
    """
    n = u.order
    if n > 3:
        raise ValueError("compose supports jets up to order 3")
    d = u.d
    out = np.empty((n + 1,) + _broadcast(d.shape[1:], np.shape(f[0])))
    out[0] = f[0]
    if n >= 1:
        out[1] = f[1] * d[1]
    if n >= 2:
        out[2] = f[2] * d[1] * d[1] + f[1] * d[2]
    if n >= 3:
        out[3] = f[3] * d[1] ** 3 + 3.0 * f[2] * d[1] * d[2] + f[1] * d[3]
    return Jet(out)


def sincos(u: Jet) -> tuple[Jet, Jet]:
    """sin(u) and cos(u) together (one evaluation of each)."""
    s, c = np.sin(u.value), np.cos(u.value)
    return compose(u, [s, c, -s, -c]), compose(u, [c, -s, -c, s])


def sin(u: Jet) -> Jet:
    """sin(u)."""
    s, c = np.sin(u.value), np.cos(u.value)
    return compose(u, [s, c, -s, -c])


def cos(u: Jet) -> Jet:
    """cos(u)."""
    s, c = np.sin(u.value), np.cos(u.value)
    return compose(u, [c, -s, -c, s])


def sqrt(u: Jet) -> Jet:
    """sqrt(u): derivatives x^(1/2), x^(-1/2)/2, -x^(-3/2)/4, 3 x^(-5/2)/8."""
    x = u.value
    r = np.sqrt(x)
    return compose(u, [r, 0.5 / r, -0.25 / (r * x), 0.375 / (r * x * x)])


def arccos(u: Jet) -> Jet:
    """arccos(u): derivatives -w, -x w^3, -(1 + 2 x^2) w^5 with w = (1 - x^2)^(-1/2)."""
    x = u.value
    w = 1.0 / np.sqrt(1.0 - x * x)
    return compose(u, [np.arccos(x), -w, -x * w**3, -(1.0 + 2.0 * x * x) * w**5])


def arctan2(y: Jet, x: Jet) -> Jet:
    """atan2(y, x); d/dt = (x y' - y x') / (x^2 + y^2)."""
    y, x = (Jet(a) for a in y._common(x))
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


def bernstein_jet(coefficients: np.ndarray, t: np.ndarray, duration: float, order: int = 3) -> Jet:
    """Jet of ``sum_k c_k B_k^N(t / duration)`` (Bernstein basis of degree N = len(c) - 1).

    Each derivative is a Bernstein polynomial of the differenced coefficients (the stable
    form), ``d/dt sum c_k B_k^N = (N / duration) sum (c_{k+1} - c_k) B_k^{N-1}``.

    Parameters
    ----------
    coefficients : ndarray, shape (N + 1,)
    t : ndarray, shape (n,), s;  duration : float, s
    order : int

    Returns
    -------
    Jet, d of shape (order + 1, n)
    """
    s = np.asarray(t, dtype=float) / duration
    c = np.asarray(coefficients, dtype=float)
    out, scale = [], 1.0
    for _ in range(order + 1):
        out.append(scale * (bernstein_basis(len(c) - 1, s) @ c) if len(c) else np.zeros_like(s))
        n = len(c) - 1
        scale *= n / duration if n > 0 else 0.0
        c = np.diff(c)
    return Jet(np.stack(out))


def bernstein_basis(degree: int, s: np.ndarray) -> np.ndarray:
    """B_k^degree(s) for k = 0..degree, shape (n, degree + 1)."""
    k = np.arange(degree + 1)
    binom = np.array([comb(degree, int(i)) for i in k], dtype=float)
    return binom * s[:, None] ** k * (1.0 - s[:, None]) ** (degree - k)
