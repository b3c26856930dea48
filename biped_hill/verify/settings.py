"""Settings of the forward verification: the levels, the tolerances and VerifySettings, and the
budget of right-hand-side evaluations every integration of a level counts against (SolverError)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import BipedHillError, ParameterError
from ..params import check_range

LEVELS = ("muscle-end", "contractile")
DEFAULT_TARGET = 1e-3  # rad: largest joint-angle error over the step for a pass
TANGENTIAL_TOL = 1e-6  # m: a toe this close to the ground at the planned touch-down has landed
EARLY_TOL = 1e-4  # s: a simulated touch-down this much before the planned one is early
RTOL_MIN = 100 * np.finfo(float).eps  # scipy's solve_ivp raises a smaller rtol to this silently
ATOL_MIN = 1e-15  # below the float resolution of the states (metres and radians of order 1)
MAX_EVALUATIONS = 200_000  # per level; the defaults take about 12,500 at the contractile level
LANDING_TIME_TOL = 1e-3  # s: a simulated touch-down this close to the planned one lands on time
LANDING_FOOTHOLD_TOL = 5e-3  # m: a simulated foothold this close to the planned one lands on the plan


class SolverError(BipedHillError):
    """The forward integration failed or exceeded its budget of right-hand-side evaluations."""


@dataclass(frozen=True, kw_only=True)
class VerifySettings:
    """Integrator settings of the verification.

    Parameters
    ----------
    rtol, atol : float
        Tolerances of scipy's solve_ivp, in (0, 1e-2]. Defaults 1e-10 and 1e-11.
    method : str
        solve_ivp method. Default "DOP853" (explicit); use "Radau" for very stiff muscles.
    target : float
        Joint-angle error (rad) below which a level passes. Default 1e-3.
    tension_scale : float
        Factor on every planned input (1 = the plan). A value other than 1 deliberately
        perturbs the inputs, to show that the check can fail.
    max_evaluations : int
        Budget of right-hand-side evaluations per level (stiff muscles or tight tolerances
        would otherwise run for minutes); exceeding it raises SolverError. Default 200000.
    takeoff_jump : bool
        Contractile level only. The planned tension jumps at take-off (the multibody ground
        reaction is not zero there), so the plan's x_a jumps by -dT/k2, which takes an
        impulsive contractile force of -c1 dx_a. True (default) applies that impulse: x_a
        jumps as planned. False keeps x_a continuous, and the simulated tension then cannot
        follow the planned jump.
    landing_time_tol, landing_foothold_tol : float
        A level "lands on the plan" when its touch-down comes within ``landing_time_tol`` s of
        the planned one and its swing toe within ``landing_foothold_tol`` m of the planned
        foothold. Defaults 1e-3 s and 5e-3 m.
    """

    rtol: float = 1e-10
    atol: float = 1e-11
    method: str = "DOP853"
    target: float = DEFAULT_TARGET
    tension_scale: float = 1.0
    takeoff_jump: bool = True
    max_evaluations: int = MAX_EVALUATIONS
    landing_time_tol: float = LANDING_TIME_TOL
    landing_foothold_tol: float = LANDING_FOOTHOLD_TOL

    def __post_init__(self):
        for name in ("landing_time_tol", "landing_foothold_tol"):
            object.__setattr__(
                self, name, check_range(name, getattr(self, name), 0.0, None, unit="s" if "time" in name else "m")
            )
        object.__setattr__(self, "rtol", check_range("rtol", self.rtol, RTOL_MIN, 1e-2, lo_open=False, hi_open=False))
        object.__setattr__(self, "atol", check_range("atol", self.atol, ATOL_MIN, 1e-2, lo_open=False, hi_open=False))
        n = self.max_evaluations
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 100 <= n <= 10**9:
            raise ParameterError("max_evaluations", n, "must be an integer in [100, 1000000000]")
        object.__setattr__(self, "target", check_range("target", self.target, 0.0, None, unit="rad"))
        object.__setattr__(self, "tension_scale", check_range("tension_scale", self.tension_scale, None, None))
        if self.method not in ("RK45", "DOP853", "Radau", "BDF", "LSODA"):
            raise ParameterError("method", self.method, "must be one of RK45, DOP853, Radau, BDF, LSODA")


class _OverBudget(Exception):
    pass


class _Budget:
    """Counts right-hand-side evaluations over a level's integrations and checks each result.

    A trial stage of the integrator can diverge: on stiff muscles (a stiff tendon, c1 / k2 of
    1e-8 s) an explicit method's too-long trial step reaches states of order 1e30, where a
    muscle's two sites round to one point (its path length 0, its direction 0 / 0) and the
    right-hand side is not finite. The step's error estimate is then not finite and solve_ivp
    rejects the step, so such a value never enters the solution; it is counted here (``diverged``,
    from ``first_diverged`` s), not left to numpy's warnings, and named when the integration fails.
    A solution with a value that is not finite is refused (SolverError)."""

    def __init__(self, settings: VerifySettings, level: str):
        self.settings, self.level, self.used = settings, level, 0
        self.diverged, self.first_diverged = 0, None

    def solve(self, fun, *args, **kwargs):
        def counted(t, y):
            self.used += 1
            if self.used > self.settings.max_evaluations:
                raise _OverBudget
            with np.errstate(invalid="ignore", over="ignore", divide="ignore"):  # counted below instead
                out = fun(t, y)
            if not np.all(np.isfinite(out)):  # a diverged trial stage: its step is rejected
                self.diverged += 1
                if self.first_diverged is None:
                    self.first_diverged = float(t)
            return out

        st = self.settings
        try:
            sol = solve_ivp(counted, *args, **kwargs)
        except _OverBudget:
            raise SolverError(
                f"verify, level {self.level}: the integrator needed more than max_evaluations = "
                f"{st.max_evaluations} evaluations (method {st.method}, rtol {st.rtol:g}, atol {st.atol:g}"
                f"{self._divergence()}); loosen the tolerances or use --method Radau for stiff muscles"
            ) from None
        if sol.status < 0:
            raise SolverError(
                f"verify, level {self.level}: solve_ivp failed ({sol.message}; method {st.method}, "
                f"rtol {st.rtol:g}, atol {st.atol:g}{self._divergence()})"
            )
        if not np.all(np.isfinite(sol.y)):
            raise SolverError(
                f"verify, level {self.level}: the simulated state is not finite (method {st.method}, "
                f"rtol {st.rtol:g}, atol {st.atol:g}{self._divergence()})"
            )
        return sol

    def _divergence(self) -> str:
        """The diverged trial stages, for a message (empty when none)."""
        if not self.diverged:
            return ""
        n = self.diverged
        return (
            f"; {n} trial stage{'' if n == 1 else 's'} diverged to a right-hand side that is not finite, "
            f"the first at t = {self.first_diverged:.6g} s: the muscles are too stiff for this method"
        )
