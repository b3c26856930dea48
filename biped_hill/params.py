"""Frozen, validated parameter sets.

Angles are radians everywhere in the library. The paper quotes its gait parameters in
degrees; :meth:`GaitParams.from_degrees` and :meth:`Geometry.from_degrees` convert at the
boundary, and nowhere else in the package converts units.

Every ``__post_init__`` checks that each value is a finite real number inside its
physical range and raises :class:`~biped_hill.errors.ParameterError` (a ``ValueError``)
naming the parameter and the value otherwise (with the helpers of :mod:`biped_hill.checks`,
re-exported here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# the validation helpers live in .checks; imported (and re-exported) from here as before
from .checks import _fmt as _fmt
from .checks import _set, check_range, check_real
from .checks import check_type as check_type
from .errors import ParameterError
from .jsonio import OMIT_DEFAULT

N_MUSCLES = 4
ANCHORS = ("hip", "com")
LEG_REFERENCES = ("anchor", "hip")
TORSOS = ("held", "free")  # the torso held level by the world (the paper's) or its pitch free
L_EX_MAX = 10.0  # m
# N/m: a softer tendon stretches kilometres under the model's kilonewton tensions (63 km at
# 1e-3); the optimizer searches from 1e3, the paper uses 3e4. Between K2_MIN and a stiffness
# that keeps the tendon slack within energetics.SLACK_MAX a gait is scored but infeasible.
K2_MIN = 1.0


@dataclass(frozen=True)
class HillConvention:
    """Which muscle force the Hill equations (paper eqs. 7-9) are fed.

    The Hill law acts on the force ``F = sign * T``: ``x_a = x_m - x_b0 - F / k2``,
    ``F_h = F - k1 (x_a - x_a0) - c1 dx_a/dt``, ``x_b0 = x_m(0) - x_a0 - F(0) / k2``, where T is
    the muscle tension (positive pulls). The contractile state (x_a, dx_a/dt, F_h) is reported
    in that convention's own sign.

    Attributes
    ----------
    name : str
    sign : {+1.0, -1.0}
    description : str
    """

    name: str
    sign: float
    description: str


HILL_CONVENTIONS = {
    c.name: c
    for c in (
        HillConvention(
            "physical",
            1.0,
            "tension-positive (MODEL.md section 4): the tendon is stretched by a pulling muscle, F_h > 0 pulls",
        ),
        HillConvention(
            "paper",
            -1.0,
            "the paper's eqs. (7)-(9) fed its compression-positive F = -T of eq. (2), literally as printed",
        ),
    )
}


# the rules of the default tendon slack lengths (HillParams.slack; docs/model.md "Tendon slack")
SLACK_RULES = {
    "role": "per muscle number of the planned step: the parallel spring at its free length at the step's start",
    "muscle": "one per physical muscle over the two-step stride: the mean of the role rule over its two roles",
    "strain": "from the tendon strain at the muscle's peak force: x_b0 = max |F| / (k2 tendon_strain)",
}


def check_slack_rule(name, parameter: str = "slack") -> str:
    """Return a slack rule's name, or raise ParameterError naming the parameter and the choices."""
    if not isinstance(name, str) or name not in SLACK_RULES:
        raise ParameterError(parameter, name, f"must be one of {', '.join(SLACK_RULES)}")
    return name


def check_convention(name, parameter: str = "convention") -> str:
    """Return a Hill convention's name, or raise ParameterError naming the parameter and the choices."""
    if not isinstance(name, str) or name not in HILL_CONVENTIONS:
        raise ParameterError(parameter, name, f"must be one of {', '.join(HILL_CONVENTIONS)}")
    return name


@dataclass(frozen=True)
class TemplateParams:
    """The point-mass-biped (PMB) template at touch-down.

    Parameters
    ----------
    r0 : float
        Leg length at touch-down, m (toe to hip). Default 0.823.
    theta0 : float
        Leg angle from the vertical at touch-down, rad, toe ahead of the hip. Default 0.360.
    xd0, zd0 : float
        Hip velocity at touch-down, m/s; forward speed > 0, vertical speed < 0.
        Defaults 3.0 and -0.5.
    g : float
        Gravity, m/s^2, acting along -z. Default 9.81.
    """

    r0: float = 0.823
    theta0: float = 0.360
    xd0: float = 3.0
    zd0: float = -0.5
    g: float = 9.81

    def __post_init__(self):
        # upper and lower bounds are physical ranges wide enough for any running robot; they
        # keep the template's ODE and the flight quintics well conditioned
        _set(self, "r0", check_range("r0", self.r0, 0.0, None, unit="m"))
        _set(self, "theta0", check_range("theta0", self.theta0, 0.0, math.pi / 2, unit="rad"))
        _set(self, "xd0", check_range("xd0", self.xd0, 0.01, 100.0, lo_open=False, hi_open=False, unit="m/s"))
        _set(self, "zd0", check_range("zd0", self.zd0, -100.0, -0.001, lo_open=False, hi_open=False, unit="m/s"))
        _set(self, "g", check_range("g", self.g, 0.0, 1000.0, hi_open=False, unit="m/s^2"))

    @property
    def x0(self) -> float:
        """Initial hip x relative to the stance toe, m (negative: toe ahead)."""
        return -self.r0 * math.sin(self.theta0)

    @property
    def z0(self) -> float:
        """Initial hip height, m."""
        return self.r0 * math.cos(self.theta0)


@dataclass(frozen=True)
class GaitParams:
    """Gait-planning choices that shape the multibody motion.

    Parameters
    ----------
    theta_knee : float
        Swing-leg knee flexion held through stance, rad, in (0, pi). Default 84 deg.
    template : TemplateParams
        The point-mass template.
    anchor : {"hip", "com"}
        What follows the template in stance: "hip" (the paper's choice, default) puts the
        hip E on the template path, treating it as the whole mass; "com" puts the
        multibody centre of mass there and solves for the hip.
    clearance : float or None
        Swing-toe clearance H, m, >= 0. None (default) is the paper's mirrored swing leg,
        which may go through the ground. A number makes the swing knee flex beyond
        ``theta_knee`` in stance, by a smooth addition, so that the swing toe stays at least
        H above the ground; with an impact-free touch-down (anchor "com") the flight also
        keeps both toes above the ground until the planned touch-down (docs/model.md).
    leg_reference : {"anchor", "hip"}
        What the template's touch-down leg (``r0``, ``theta0``) measures: "anchor" (default)
        the toe to the anchored point (the hip, or with anchor "com" the centre of mass, as
        the template's point mass); "hip" the toe to the hip whatever the anchor, so that with
        anchor "com" the touch-down hip and knee flexion are the hip-anchored plan's (the
        template then starts its point mass at the centre of mass of that configuration).
        With anchor "hip" both read the same.
    torso : {"held", "free"}
        "held" (default, the paper's theta_5 = 0): the torso is kept level by a torque the
        world exerts on it (reported, :mod:`biped_hill.torso`); "free": its pitch is a degree
        of freedom planned so that the whole body keeps its angular momentum about its centre
        of mass (:mod:`biped_hill.pitch`; anchor "com" only).
    """

    theta_knee: float = math.radians(84.0)
    template: TemplateParams = field(default_factory=TemplateParams)
    anchor: str = "hip"
    clearance: float | None = None
    leg_reference: str = "anchor"
    torso: str = "held"

    def __post_init__(self):
        _set(self, "theta_knee", check_range("theta_knee", self.theta_knee, 0.0, math.pi, unit="rad"))
        if not isinstance(self.template, TemplateParams):
            raise ParameterError("template", self.template, "must be a TemplateParams")
        if self.anchor not in ANCHORS:
            raise ParameterError("anchor", self.anchor, f"must be one of {', '.join(ANCHORS)}")
        if self.leg_reference not in LEG_REFERENCES:
            raise ParameterError("leg_reference", self.leg_reference, f"must be one of {', '.join(LEG_REFERENCES)}")
        if self.torso not in TORSOS:
            raise ParameterError("torso", self.torso, f"must be one of {', '.join(TORSOS)}")
        if self.torso == "free" and self.anchor != "com":
            raise ParameterError(
                "torso",
                self.torso,
                "plans the pitch with anchor 'com' only (with the hip anchored the ground reaction's moment "
                "about the centre of mass changes H_com in stance); use anchor 'com' (--anchor com or --physical)",
            )
        if self.clearance is not None:
            # a clearance above the hip's height could never be met; 1 m bounds it generously
            _set(self, "clearance", check_range("clearance", self.clearance, 0.0, 1.0, lo_open=False, unit="m"))

    @property
    def template_from_hip(self) -> bool:
        """The template's leg is read as the hip's with the COM anchor, so the template the plan
        solves starts at the centre of mass of the touch-down configuration, which depends on
        ``theta_knee`` (:func:`biped_hill.stance.template_params`)."""
        return self.anchor == "com" and self.leg_reference == "hip"

    @classmethod
    def from_degrees(cls, theta_knee: float = 84.0, **kwargs) -> GaitParams:
        """Build from the paper's units: ``theta_knee``, the swing-knee flexion, in degrees (by
        position or by name, as :meth:`biped_hill.sweep.SweepGrid.from_degrees` names it); every
        other field as in the constructor."""
        check_real("theta_knee", theta_knee, "deg")
        return cls(theta_knee=math.radians(theta_knee), **kwargs)


@dataclass(frozen=True)
class FeasibilityRules:
    """Which rules make a gait infeasible.

    The paper's two rules (a moment arm that changes sign or vanishes, a negative stance
    vertical ground reaction) always apply. ``strict`` adds the rules of a gait that could
    happen on a real robot.

    Parameters
    ----------
    strict : bool
        Default False (the paper's rules only). True also rejects a toe below the ground
        before its planned contact, a pulling touch-down impulse (Lambda_z < 0), a stance
        friction ratio |GRF_x| / GRF_z above ``mu``, a tendon strain
        (x_m - x_a - x_b0) / x_b0 above ``max_strain``, a fibre strain (x_a - x_a0) / x_a0 of
        magnitude above ``max_fibre_strain`` and a tension-only contractile element that pushes with
        an impulse above ``max_push_impulse``.
    mu : float
        Friction coefficient available, > 0. Default 1.0.
    max_strain : float
        Largest tendon strain, > 0 (dimensionless). Default 0.10 (real tendons fail near 10 %).
    max_fibre_strain : float
        Largest magnitude of the fibre strain (x_a - x_a0) / x_a0 of a contractile element, > 0.
        Default 0.5: a fibre's active force-length curve (Gordon, Huxley and Julian 1966) falls to
        zero near 0.5 and 1.6 times its optimal length, so beyond +-50 % the contractile element
        could not produce the force the Hill model asks of it.
    max_push_impulse : float
        Largest impulse, N s, >= 0, with which a tension-only muscle's contractile element may push
        (the integral of max(-F_h, 0) dt over the step). Default 1e-3 N s: round-off of a sharing
        that keeps F_h >= 0 (``pull-only``) is far below it, any real push (the bi-articular
        min-work gait's hamstring pushes with tens of N s) far above.
    max_tension : float
        Largest tension magnitude |T| a muscle may carry, in body weights M g, > 0 (applies under
        every rule set, strict or not). Default 3000 (1.94 MN for the shipped 66 kg robot): no
        muscle gives that (the strongest human tendons carry about 12 body weights in sprinting),
        so a gait that needs it carries a torque on a moment arm close to zero, which the sign rule
        lets through when the arm does not change sign. The default sits between the largest
        tension of any feasible row of the paper's reference sweeps (175 body weights, in the
        COM-anchored sweep with the paper's Hill convention) and the smallest such tension of a
        near-vanishing moment arm in ``sweep --theta-knee 30:84:16`` (62800 body weights at
        theta_knee 37.2 deg), a factor of about 20 from each, so the paper's sweeps do not move.
    """

    strict: bool = False
    mu: float = 1.0
    max_strain: float = 0.10
    # recorded only when changed (jsonio.OMIT_DEFAULT): the paper's records stay as they were
    max_fibre_strain: float = field(default=0.5, metadata={OMIT_DEFAULT: True})
    max_push_impulse: float = field(default=1e-3, metadata={OMIT_DEFAULT: True})
    max_tension: float = field(default=3000.0, metadata={OMIT_DEFAULT: True})

    def __post_init__(self):
        if not isinstance(self.strict, bool | np.bool_):
            raise ParameterError("strict", self.strict, "must be True or False")
        _set(self, "strict", bool(self.strict))
        _set(self, "mu", check_range("mu", self.mu, 0.0, 1e6))
        _set(self, "max_strain", check_range("max_strain", self.max_strain, 0.0, 1e6))
        _set(self, "max_fibre_strain", check_range("max_fibre_strain", self.max_fibre_strain, 0.0, 1e6))
        _set(
            self,
            "max_push_impulse",
            check_range("max_push_impulse", self.max_push_impulse, 0.0, 1e6, lo_open=False, unit="N s"),
        )
        _set(self, "max_tension", check_range("max_tension", self.max_tension, 0.0, 1e12, unit="body weights"))


# the --physical preset: the COM anchor (exactly periodic, impact-free), a 2 cm swing-toe
# clearance and the strict feasibility rules
PHYSICAL = {"anchor": "com", "clearance": 0.02, "strict": True}
# ... and the upright posture (r0 read as the hip's) with the torso's pitch free (issue 25)
PHYSICAL_BODY = {"leg_reference": "hip", "torso": "free"}
# ... and, for the commands of one gait (gait, verify, replay, optimize), one tendon slack length per
# physical muscle (HillParams.slack), which makes the Hill state periodic over the stride
PHYSICAL_SLACK = "muscle"


@dataclass(frozen=True)
class Geometry:
    """Bone extensions that give the muscles their moment arms.

    Parameters
    ----------
    l_ex : float
        Length of each of the three extensions, m, > 0. Default 0.15.
    theta_ex_knee : float
        Angle between a thigh's knee extension and the knee->hip thigh axis, rad,
        in (0, pi]. Default 175 deg.
    theta_ex_hip : float
        Angle between the torso's hip extension and the upward torso axis, rad,
        in (0, pi]. Default 155 deg.
    """

    l_ex: float = 0.15
    theta_ex_knee: float = math.radians(175.0)
    theta_ex_hip: float = math.radians(155.0)

    def __post_init__(self):
        # no geometric limit is applied (the paper gives none); 10 m bounds the arithmetic
        _set(self, "l_ex", check_range("l_ex", self.l_ex, 0.0, L_EX_MAX, hi_open=False, unit="m"))
        for name in ("theta_ex_knee", "theta_ex_hip"):
            _set(self, name, check_range(name, getattr(self, name), 0.0, math.pi, hi_open=False, unit="rad"))

    @classmethod
    def from_degrees(cls, l_ex: float = 0.15, theta_ex_knee: float = 175.0, theta_ex_hip: float = 155.0) -> Geometry:
        """Build from the paper's units: ``l_ex`` in m, the extension angles ``theta_ex_knee`` and
        ``theta_ex_hip`` in degrees (by position or by the fields' names)."""
        check_real("theta_ex_knee", theta_ex_knee, "deg")
        check_real("theta_ex_hip", theta_ex_hip, "deg")
        return cls(l_ex, math.radians(theta_ex_knee), math.radians(theta_ex_hip))

    @property
    def delta_k(self) -> float:
        """Backward rotation of the knee extension from the thigh's distal axis, rad."""
        return math.pi - self.theta_ex_knee

    @property
    def delta_h(self) -> float:
        """Backward rotation of the hip extension from the downward vertical, rad."""
        return math.pi - self.theta_ex_hip


def _per_muscle(name: str, value, lo, lo_open: bool, unit: str, hi=None):
    """A scalar shared by every muscle, or a sequence of per-muscle values (four for the paper's
    arrangement; an arrangement of m muscles takes m, checked by :meth:`HillParams.arrays`)."""
    if np.ndim(value) == 0:
        return check_range(name, value, lo, hi, lo_open=lo_open, hi_open=False, unit=unit)
    values = tuple(value)
    if not values:
        raise ParameterError(name, value, "must be one number or one number per muscle")
    return tuple(
        check_range(f"{name}[{i}]", v, lo, hi, lo_open=lo_open, hi_open=False, unit=unit) for i, v in enumerate(values)
    )


@dataclass(frozen=True, kw_only=True)
class HillParams:
    """Hill-type muscle: tendon k2 in series with (contractile element || k1 || c1).

    Each field is one number shared by the four muscles or a sequence of four
    (muscles 1..4). Defaults are the paper's Table 1.

    Parameters
    ----------
    k1 : float
        Parallel spring stiffness, N/m, >= 0. Default 1e3.
    k2 : float
        Series (tendon) stiffness, N/m, >= K2_MIN (1). Default 3e4.
    c1 : float
        Parallel damping, N s/m, >= 0. Default 10.
    x_a0 : float
        Free length of the parallel spring, m, > 0. Default 0.25.
    x_b0 : None or float or sequence of 4
        Tendon slack length, m. None (default) sets each muscle's slack length by the rule
        ``slack``.
    convention : {"physical", "paper"}
        The force the Hill equations are fed (see :class:`HillConvention`): "physical"
        (default) the tension T, "paper" the paper's F = -T.
    slack : {"role", "muscle", "strain"}
        The rule of the default slack lengths (:data:`SLACK_RULES`, docs/model.md "Tendon slack"):
        "role" (default, MODEL.md section 4) puts the parallel spring of each muscle *number* of the
        planned step at its free length at the step's first instant, ``x_b0 = x_m(0) - x_a0 -
        F(0) / k2``; "muscle" gives each physical muscle one slack length over the two-step stride,
        the mean of that rule over the two roles it plays (its own and its mirror's), which makes
        x_a continuous at the step boundary; "strain" makes the tendon strain at the muscle's peak
        force over the step equal ``tendon_strain``, ``x_b0 = max |F| / (k2 tendon_strain)``
        (independent of x_a0, so that x_a0 changes the contractile state and the costs).
    tendon_strain : float
        The tendon strain at peak force of the "strain" rule, in (0, 1]. Default 0.03 (real tendons
        work at 3-5 %; Uchida et al. 2016 find 2-3 % at maximum isometric force cheapest).
    """

    k1: float | tuple = 1.0e3
    k2: float | tuple = 3.0e4
    c1: float | tuple = 10.0
    x_a0: float | tuple = 0.25
    x_b0: float | tuple | None = None
    convention: str = "physical"
    # recorded only when changed (jsonio.OMIT_DEFAULT): the paper's records stay as they were
    slack: str = field(default="role", metadata={OMIT_DEFAULT: True})
    tendon_strain: float = field(default=0.03, metadata={OMIT_DEFAULT: True})

    def __post_init__(self):
        # upper bounds far beyond any muscle or actuator keep the Hill arithmetic finite
        _set(self, "k1", _per_muscle("k1", self.k1, 0.0, False, "N/m", 1e12))
        _set(self, "k2", _per_muscle("k2", self.k2, K2_MIN, False, "N/m", 1e15))
        _set(self, "c1", _per_muscle("c1", self.c1, 0.0, False, "N s/m", 1e9))
        _set(self, "x_a0", _per_muscle("x_a0", self.x_a0, 0.0, True, "m", 100.0))
        if self.x_b0 is not None:
            _set(self, "x_b0", _per_muscle("x_b0", self.x_b0, -100.0, False, "m", 100.0))
        check_convention(self.convention)
        check_slack_rule(self.slack)
        _set(self, "tendon_strain", check_range("tendon_strain", self.tendon_strain, 0.0, 1.0, hi_open=False))

    @property
    def force_sign(self) -> float:
        """The Hill law's force per unit tension: F = force_sign * T."""
        return HILL_CONVENTIONS[self.convention].sign

    def arrays(self, n: int = N_MUSCLES) -> dict[str, np.ndarray]:
        """Each parameter as a shape-(n,) array (one per muscle; default the four muscles of the
        paper's arrangement); x_b0 omitted when None. Shared values broadcast to any n; a
        per-muscle sequence must have n entries."""
        out = {}
        for name in ("k1", "k2", "c1", "x_a0", "x_b0"):
            value = getattr(self, name)
            if value is None:
                continue
            if np.ndim(value) and len(value) != n:
                raise ParameterError(name, value, f"has {len(value)} per-muscle values for {n} muscles")
            out[name] = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
        return out


# s: how long a live replay waits for a browser to open its URL (biped_hill.replay's
# ``wait_for_viewer`` and the command's --wait default; here so that the command line reads it
# without importing the replay)
WAIT_FOR_VIEWER = 30.0
PMB_SAMPLES = 2001  # samples of the template stance for COT_PMB unless told otherwise


@dataclass(frozen=True)
class Sampling:
    """Time discretisation and integrator tolerances.

    Parameters
    ----------
    samples : int
        Samples per phase (stance and flight each), endpoints included, >= 8. Default 400.
    ode_rtol : float
        Relative tolerance of the template ODE integration, in (0, 1e-3]. Default 1e-12.
    pmb_samples : int or None
        Samples of the template's stance for its cost of transport COT_PMB, >= 8. Default
        2001 (:data:`PMB_SAMPLES`), whatever ``samples`` is, so that the default COT_PMB
        does not move with ``samples``; None: the same as ``samples``.
    """

    samples: int = 400
    ode_rtol: float = 1e-12
    pmb_samples: int | None = PMB_SAMPLES

    def __post_init__(self):
        if isinstance(self.samples, bool) or not isinstance(self.samples, int | np.integer):
            raise ParameterError("samples", self.samples, "must be an integer")
        if not 8 <= self.samples <= 1_000_000:
            raise ParameterError("samples", self.samples, "must lie in [8, 1000000]")
        _set(self, "samples", int(self.samples))
        _set(self, "ode_rtol", check_range("ode_rtol", self.ode_rtol, 0.0, 1e-3, hi_open=False))
        if self.pmb_samples is not None:
            n = self.pmb_samples
            if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 8 <= n <= 1_000_000:
                raise ParameterError("pmb_samples", n, "must be None or an integer in [8, 1000000]")
            _set(self, "pmb_samples", int(n))

    @property
    def pmb_count(self) -> int:
        """The number of samples COT_PMB is computed with."""
        return self.samples if self.pmb_samples is None else self.pmb_samples
