"""The point-mass biped (PMB) template: a massless force-actuated leg and a point mass.

In stance the mass (at the hip E, toe at the origin) follows the degree-4 path
``z = f(x) = a2 x^4 + a1 x^2 + a0``. A massless leg carries force only along itself,
which gives the ODE ``x'' = x (f''(x) x'^2 + g) / (f(x) - x f'(x))``; it is integrated from
touch-down (x0 < 0) to the symmetric take-off ``x = -x0``. Flight is ballistic for
``t_f = 2 |zd0| / g``, and the step length is ``L = 2 |x0| + xd0 t_f``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import jets
from .errors import PlanError
from .params import PMB_SAMPLES, TemplateParams
from .quadrature import absolute_work


@dataclass(frozen=True, eq=False, kw_only=True)
class Template:
    """A solved PMB stance and flight.

    Two templates are equal (and hash alike) when they are solved from the same parameters,
    mass and tolerance: the solution is a function of them. Samples of the stance and the
    cost of transport are remembered in ``memo`` (declared, never rebinding an attribute).

    Attributes
    ----------
    params : TemplateParams
    mass : float
        Point mass M, kg (the robot's total mass).
    coefficients : ndarray, shape (3,)
        Path coefficients (a2, a1, a0): z = a2 x^4 + a1 x^2 + a0, m.
    t_stance, t_flight : float
        Stance and flight durations, s.
    step_length : float
        L = 2 |x0| + xd0 t_flight, m.
    rtol : float
        Tolerance the stance ODE was integrated with.
    """

    params: TemplateParams
    mass: float
    coefficients: np.ndarray
    t_stance: float
    t_flight: float
    step_length: float
    _solution: object  # scipy OdeSolution (dense output of (x, xdot))
    rtol: float = 1e-12
    memo: dict = field(default_factory=dict, init=False, repr=False)  # "state" and "cot" tables

    def _key(self) -> tuple:
        return (self.params, self.mass, self.rtol)

    def __eq__(self, other) -> bool:
        return isinstance(other, Template) and self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    # ------------------------------------------------------------------ the path
    def path(self, x: jets.Jet) -> tuple[jets.Jet, jets.Jet, jets.Jet]:
        """f(x), f'(x), f''(x) as jets."""
        a2, a1, a0 = self.coefficients
        return (
            jets.polyval([a0, 0.0, a1, 0.0, a2], x),
            jets.polyval([0.0, 2 * a1, 0.0, 4 * a2], x),
            jets.polyval([2 * a1, 0.0, 12 * a2], x),
        )

    def _xddot(self, x: jets.Jet, xd: jets.Jet) -> jets.Jet:
        f, f1, f2 = self.path(x)
        return x * (f2 * xd * xd + self.params.g) / (f - x * f1)

    # ------------------------------------------------------------------ sampling
    def stance_state(self, t) -> tuple[jets.Jet, jets.Jet]:
        """Hip position (x, z) in stance with derivatives up to jerk, toe at the origin.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times from touch-down, s, within [0, t_stance].

        Returns
        -------
        x, z : Jet of order 3, d of shape (4, n): position, velocity, acceleration, jerk.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        cache = self.memo.setdefault("state", {})
        key = t.tobytes()
        if key not in cache:  # plans sharing this template sample it at the same times
            if len(cache) >= 8:
                cache.pop(next(iter(cache)))
            state = self._stance_state(t)
            for jet in state:
                jet.d.flags.writeable = False  # shared by every caller: read-only
            cache[key] = state
        return cache[key]

    def _stance_state(self, t: np.ndarray) -> tuple[jets.Jet, jets.Jet]:
        dense = self.memo.get("dense")
        if dense is None:
            dense = self.memo["dense"] = _Dense(self._solution)
        x, xd = dense(t)
        x0 = jets.Jet([x, xd])
        xdd0 = self._xddot(jets.Jet([x]), jets.Jet([xd])).value
        # d/dt of x'' = F(x, x') with x' and x'' known: an order-1 jet of F
        xdd = self._xddot(x0, jets.Jet([xd, xdd0]))
        xj = jets.Jet(np.stack([x, xd, xdd.d[0], xdd.d[1]]))
        return xj, self.path(xj)[0]

    def leg_force(self, t) -> np.ndarray:
        """Template leg force F_r = M (z'' + g) r / z, N, shape (n,) (compression positive)."""
        x, z = self.stance_state(t)
        r = np.hypot(x.value, z.value)
        return self.mass * (z.d[2] + self.params.g) * r / z.value

    def leg_length(self, t) -> jets.Jet:
        """Leg length r = |E - toe| with derivatives, m."""
        x, z = self.stance_state(t)
        return jets.sqrt(x * x + z * z)

    def cot(self, samples: int = PMB_SAMPLES) -> float:
        """Template cost of transport W_PMB / (M g L), W_PMB = int |F_r dr/dt| dt over stance.

        Computed once per template and sample count, then remembered (plans that share a
        template share it).
        """
        cache = self.memo.setdefault("cot", {})
        if samples not in cache:
            cache[samples] = self._cot(samples)
        return cache[samples]

    def _cot(self, samples: int) -> float:
        t = np.linspace(0.0, self.t_stance, samples)
        r = self.leg_length(t)
        power = self.leg_force(t) * r.d[1]
        return absolute_work(t, power) / (self.mass * self.params.g * self.step_length)


class _Dense:
    """scipy's DOP853 dense output (an OdeSolution of Dop853DenseOutput segments) evaluated at many
    times in one vectorized pass: each time's segment as OdeSolution picks it, then the segment's
    polynomial by the same operations in the same order, elementwise (so the same bits as
    ``OdeSolution(t)``, without a Python call per segment)."""

    def __init__(self, solution):
        segs = solution.interpolants
        self.ts_sorted, self.side, self.n = solution.ts_sorted, solution.side, solution.n_segments
        if not solution.ascending or any(type(s).__name__ != "Dop853DenseOutput" for s in segs):
            self.solution = solution  # not the layout this pass reproduces: scipy's own evaluation
            return
        self.solution = None
        self.t_old = np.array([s.t_old for s in segs])
        self.h = np.array([s.h for s in segs])
        self.y_old = np.stack([s.y_old for s in segs])  # (segments, 2)
        self.F = np.stack([s.F for s in segs])  # (segments, 7, 2)

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """(x, xdot) at the times ``t`` (1-D), shape (2, n)."""
        if self.solution is not None:
            return self.solution(t)
        seg = np.searchsorted(self.ts_sorted, t, side=self.side) - 1
        np.clip(seg, 0, self.n - 1, out=seg)
        x = ((t - self.t_old[seg]) / self.h[seg])[:, None]
        F = self.F[seg]
        y = np.zeros((len(t), self.y_old.shape[1]))
        for i in range(F.shape[1]):
            y += F[:, F.shape[1] - 1 - i]
            if i % 2 == 0:
                y *= x
            else:
                y *= 1 - x
        y += self.y_old[seg]
        return y.T


def solve_template(params: TemplateParams, mass: float, rtol: float = 1e-12) -> Template:
    """Fit the degree-4 path to the touch-down state and integrate the stance ODE.

    Parameters
    ----------
    params : TemplateParams
    mass : float
        Point mass M, kg.
    rtol : float
        Relative (and absolute, in m and m/s) tolerance of the ODE integration.

    Raises
    ------
    PlanError
        When the path does not carry the mass to the symmetric take-off point.
    """
    # imported here, not at module level: scipy.integrate takes a third of a second to
    # import, which sweep workers then do in parallel with their parent's other imports
    from scipy.integrate import solve_ivp

    p = params
    x0, z0, xd0, zd0, g = p.x0, p.z0, p.xd0, p.zd0, p.g
    # z(x0) = z0, z'(x0) = zd0 / xd0, z''(x0) xd0^2 = -g  (zero leg force at touch-down)
    a = np.array(
        [
            [x0**4, x0**2, 1.0],
            [4 * x0**3, 2 * x0, 0.0],
            [12 * x0**2, 2.0, 0.0],
        ]
    )
    b = np.array([z0, zd0 / xd0, -g / xd0**2])
    coefficients = np.linalg.solve(a, b)
    # Python floats in the right-hand side: the same IEEE operations (and libm's pow) as NumPy's
    # scalars, without their per-operation overhead (the ODE calls it some 400 times)
    a2, a1, a0 = (float(c) for c in coefficients)
    x0, g = float(x0), float(g)
    array = np.array

    def rhs(_t, y):
        x, xd = y.tolist()
        f = a2 * x**4 + a1 * x**2 + a0
        f1 = 4 * a2 * x**3 + 2 * a1 * x
        f2 = 12 * a2 * x**2 + 2 * a1
        return array((xd, x * (f2 * xd * xd + g) / (f - x * f1)))

    def take_off(_t, y):
        return float(y[0]) + x0

    def ground(_t, y):
        x = float(y[0])
        return a2 * x**4 + a1 * x**2 + a0

    take_off.terminal = True
    take_off.direction = 1.0
    ground.terminal = True
    ground.direction = -1.0
    # generous time horizon: the mass crosses 2|x0| at no less than a tenth of its speed
    horizon = 20.0 * abs(x0) / xd0 + 1.0
    sol = solve_ivp(
        rhs,
        (0.0, horizon),
        [x0, xd0],
        method="DOP853",
        rtol=rtol,
        atol=rtol,
        dense_output=True,
        events=(take_off, ground),
    )
    if sol.status == 1 and len(sol.t_events[1]):
        raise PlanError(
            f"template: the hip path reaches the ground at x = {sol.y_events[1][0][0]:.6g} m before take-off"
        )
    if sol.status != 1 or len(sol.t_events[0]) != 1:
        raise PlanError(
            f"template: the path from x0 = {x0:.6g} m with xd0 = {xd0:.6g} m/s never reaches take-off x = {-x0:.6g} m"
        )
    t_stance = float(sol.t_events[0][0])
    t_flight = 2.0 * abs(zd0) / g
    step_length = 2.0 * abs(x0) + xd0 * t_flight
    return Template(
        params=p,
        mass=float(mass),
        coefficients=coefficients,
        t_stance=t_stance,
        t_flight=t_flight,
        step_length=step_length,
        _solution=sol.sol,
        rtol=float(rtol),
    )
