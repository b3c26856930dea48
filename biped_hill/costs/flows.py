"""A phase's flow at one level: force, velocity and power per actuator (the levels, the sign rule).

The levels (:data:`LEVELS`) are the joints (tau, qd), the muscle ends (T, -dx_m/dt) and the
contractile elements (F_h, -dx_a/dt); :class:`PhaseFlow` applies the sign rule once, so that its
power is positive when the actuator does work on the body (MODEL.md section 11).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import ParameterError
from ..quadrature import absolute_work, negative_work, positive_work, signed_work

LEVELS = ("joint", "muscle_end", "contractile")  # today's COT_joint, COT_F, COT_Fh
COT_NAMES = {"joint": "cot_joint", "muscle_end": "cot_f", "contractile": "cot_fh"}
CONVENTIONS = ("physical", "paper")  # the Hill conventions of biped_hill.params


class CostUndefinedError(ParameterError):
    """A cost model is not defined at a level, or under a Hill convention (one line naming both)."""


def check_level(level) -> str:
    """Return ``level`` if it is one of :data:`LEVELS`, else raise ParameterError naming the choices."""
    if not isinstance(level, str) or level not in LEVELS:
        raise ParameterError("level", level, f"must be one of {', '.join(LEVELS)}")
    return level


@dataclass(frozen=True)
class PhaseFlow:
    """One phase at one level: time, force and velocity per actuator.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times, s, increasing.
    force : ndarray, shape (..., n, m)
        tau (N m) at a joint, T (N) at a muscle end, F_h (N) at a contractile element; tension
        positive (time on axis -2, actuators on the last axis, any leading batch axes).
    velocity : ndarray, shape (..., n, m)
        qd (rad/s) at a joint, -dx_m/dt or -dx_a/dt (m/s, shortening positive) at a muscle, so
        that ``power = force * velocity`` is positive when the actuator does work on the body.

    Use :meth:`joint`, :meth:`muscle_end` and :meth:`contractile` to build one from the
    package's arrays: they apply the sign rule once.
    """

    t: np.ndarray
    force: np.ndarray
    velocity: np.ndarray

    def __post_init__(self):
        # the flow's own read-only copies: its integrals are computed once (the properties below),
        # so a caller changing its arrays afterwards must not change the flow
        t, force, velocity = (np.array(x, dtype=float) for x in (self.t, self.force, self.velocity))
        for x in (t, force, velocity):
            x.flags.writeable = False
        if t.ndim != 1 or len(t) < 2:
            raise ParameterError("t", t.shape, "must be one-dimensional with at least 2 samples")
        if force.shape != velocity.shape:
            raise ParameterError("velocity", velocity.shape, f"must have the shape of force {force.shape}")
        if force.ndim < 2 or force.shape[-2] != len(t):
            raise ParameterError("force", force.shape, f"must have shape (..., n, m) with n = len(t) = {len(t)}")
        for name, value in (("t", t), ("force", force), ("velocity", velocity)):
            object.__setattr__(self, name, value)

    @classmethod
    def joint(cls, t, tau, qd) -> PhaseFlow:
        """Joint torques ``tau`` (..., n, k) N m and joint rates ``qd`` (..., n, k) rad/s."""
        return cls(t, tau, qd)

    @classmethod
    def muscle_end(cls, t, tension, dx_m) -> PhaseFlow:
        """Muscle tensions T (..., n, m) N and muscle-length rates dx_m/dt (..., n, m) m/s."""
        return cls(t, tension, -np.asarray(dx_m, dtype=float))

    @classmethod
    def contractile(cls, t, f_h, dx_a) -> PhaseFlow:
        """Contractile forces F_h (..., n, m) N (tension positive: the physical Hill convention;
        the paper's convention gives its own F_h, meaningful for the sign-blind models only) and
        parallel-group length rates dx_a/dt (..., n, m) m/s."""
        return cls(t, f_h, -np.asarray(dx_a, dtype=float))

    @cached_property
    def power(self) -> np.ndarray:
        """force * velocity, W (or N m rad/s at a joint), shape (..., n, m)."""
        return _read_only(self.force * self.velocity)

    # the integrals several cost models share, computed once per flow (the flow is frozen):
    # each (..., m), J per actuator over the phase (quadrature's rules, exact at sign changes)
    @cached_property
    def absolute_work(self) -> np.ndarray:
        """int |P| dt per actuator, J, shape (..., m)."""
        return _read_only(absolute_work(self.t, self.power, axis=-2))

    @cached_property
    def positive_work(self) -> np.ndarray:
        """int max(P, 0) dt per actuator, J, shape (..., m)."""
        return _read_only(positive_work(self.t, self.power, axis=-2))

    @cached_property
    def negative_work(self) -> np.ndarray:
        """int max(-P, 0) dt per actuator (a magnitude, >= 0), J, shape (..., m)."""
        return _read_only(negative_work(self.t, self.power, axis=-2))

    @cached_property
    def signed_work(self) -> np.ndarray:
        """int P dt per actuator (trapezoidal rule), J, shape (..., m)."""
        return _read_only(signed_work(self.t, self.power, axis=-2))

    @property
    def duration(self) -> float:
        """t[-1] - t[0], s."""
        return float(self.t[-1] - self.t[0])


def _read_only(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only (a flow's remembered integrals are shared by the cost models that read
    them: changed in place, they would change every later cost)."""
    a = np.asarray(a)
    a.flags.writeable = False
    return a


def _plain(x):
    """A float as it is, an array as a (nested) list: JSON types."""
    return x if isinstance(x, float) else np.asarray(x, dtype=float).tolist()


def _scalar(x):
    """A 0-d result as a float, arrays as they are."""
    x = np.asarray(x, dtype=float)
    return float(x) if x.ndim == 0 else x
