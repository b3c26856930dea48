"""Parameter validation: every bad value is a one-line ParameterError naming it."""

import math

import pytest

from biped_hill.errors import BipedHillError, ParameterError
from biped_hill.gait import run_gait
from biped_hill.params import GaitParams, Geometry, HillParams, Sampling, TemplateParams

BAD = [
    (lambda: GaitParams.from_degrees(0.0), "theta_knee"),
    (lambda: GaitParams.from_degrees(180.0), "theta_knee"),
    (lambda: GaitParams.from_degrees(float("nan")), "theta_knee"),
    (lambda: GaitParams(theta_knee="84"), "theta_knee"),
    (lambda: Geometry(l_ex=0.0), "l_ex"),
    (lambda: Geometry(l_ex=float("inf")), "l_ex"),
    (lambda: Geometry.from_degrees(0.15, 181.0, 155.0), "theta_ex_knee"),
    (lambda: Geometry.from_degrees(0.15, 175.0, -1.0), "theta_ex_hip"),
    (lambda: HillParams(k1=-1.0), "k1"),
    (lambda: HillParams(k2=0.0), "k2"),
    (lambda: HillParams(c1=-0.1), "c1"),
    (lambda: HillParams(x_a0=0.0), "x_a0"),
    (lambda: HillParams(k2=()), "k2"),
    (lambda: run_gait(hill=HillParams(k2=(3e4, 3e4))), "k2"),  # two values for four muscles, before planning
    (lambda: HillParams(k2=(1.0, 2.0, -3.0, 4.0)), "k2[2]"),
    (lambda: Sampling(samples=2), "samples"),
    (lambda: Sampling(samples=10.5), "samples"),
    (lambda: TemplateParams(r0=-0.1), "r0"),
    (lambda: TemplateParams(theta0=2.0), "theta0"),
    (lambda: TemplateParams(zd0=0.5), "zd0"),
    (lambda: TemplateParams(xd0=True), "xd0"),
]


@pytest.mark.parametrize("make, name", BAD)
def test_bad_parameter_raises_one_line_error_naming_it(make, name):
    with pytest.raises(ParameterError) as info:
        make()
    msg = str(info.value)
    assert msg.startswith(f"{name} = "), msg
    assert "\n" not in msg
    assert isinstance(info.value, BipedHillError) and isinstance(info.value, ValueError)


def test_degrees_convert_once():
    g = GaitParams.from_degrees(84.0)
    assert g.theta_knee == pytest.approx(math.radians(84.0))
    geo = Geometry.from_degrees(0.15, 175.0, 155.0)
    assert geo.delta_k == pytest.approx(math.radians(5.0))
    assert geo.delta_h == pytest.approx(math.radians(25.0))
    assert Geometry() == geo and GaitParams() == g


def test_angle_error_quotes_degrees():
    with pytest.raises(ParameterError, match=r"theta_knee = 200 deg \(3.49066 rad\): must lie in \(0, 180\) deg"):
        GaitParams.from_degrees(200.0)


def test_defaults_are_the_papers():
    h = HillParams()
    assert (h.k1, h.k2, h.c1, h.x_a0, h.x_b0) == (1e3, 3e4, 10.0, 0.25, None)
    t = TemplateParams()
    assert (t.r0, t.theta0, t.xd0, t.zd0, t.g) == (0.823, 0.360, 3.0, -0.5, 9.81)


def test_frozen():
    with pytest.raises(AttributeError):
        Geometry().l_ex = 1.0
