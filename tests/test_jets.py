"""Jet arithmetic against closed-form derivatives."""

import numpy as np

from biped_hill import jets

from conftest import assert_close

T = np.linspace(0.2, 0.9, 7)


def _t():
    return jets.Jet([T, np.ones_like(T), 0 * T, 0 * T])


def test_product_quotient_and_power_rules():
    u = _t()
    # f = t^3 / (1 + t^2)
    f = u**3 / (1.0 + u * u)
    d1 = (3 * T**2 * (1 + T**2) - 2 * T**4) / (1 + T**2) ** 2
    assert_close(f.value, T**3 / (1 + T**2), 1e-14, "t^3/(1+t^2)")
    assert_close(f.d[1], d1, 1e-13, "d/dt t^3/(1+t^2)")
    # second and third derivatives of t^3/(1+t^2) = t - t/(1+t^2)
    g = lambda t: -t / (1 + t**2)  # noqa: E731
    g2 = lambda t: -(2 * t * (t**2 - 3)) / (1 + t**2) ** 3  # noqa: E731
    g3 = lambda t: -(-6 * (t**4 - 6 * t**2 + 1)) / (1 + t**2) ** 4  # noqa: E731
    assert_close(f.d[0], T + g(T), 1e-14, "value")
    assert_close(f.d[2], g2(T), 1e-12, "second derivative")
    assert_close(f.d[3], g3(T), 1e-11, "third derivative")


def test_elementary_functions():
    u = _t()
    s = jets.sin(u * 2.0)
    assert_close(s.d[3], -8 * np.cos(2 * T), 1e-13, "d3 sin 2t")
    c = jets.cos(u)
    assert_close(c.d[2], -np.cos(T), 1e-14, "d2 cos t")
    r = jets.sqrt(u)
    assert_close(r.d[3], 3.0 / 8.0 * T**-2.5, 1e-12, "d3 sqrt t")
    a = jets.arccos(u)
    assert_close(a.d[1], -1 / np.sqrt(1 - T**2), 1e-13, "d arccos t")
    assert_close(a.d[2], -T / (1 - T**2) ** 1.5, 1e-12, "d2 arccos t")
    th = jets.arctan2(jets.sin(u), jets.cos(u))  # = t
    assert_close(th.d[0], T, 1e-14, "atan2 value")
    assert_close(th.d[1], 1.0, 1e-13, "atan2 rate")
    assert_close(th.d[2:], 0.0, 1e-12, "atan2 higher derivatives")


def test_time_polynomial_matches_numpy():
    rng = np.random.default_rng(0)
    c = rng.normal(size=(6, 3))
    p = jets.time_polynomial(c, T, 3)
    for k in range(4):
        for m in range(3):
            expected = np.polyval(np.polyder(c[::-1, m], k), T)
            assert_close(p.d[k][:, m], expected, 1e-12, f"derivative {k} of polynomial {m}")
