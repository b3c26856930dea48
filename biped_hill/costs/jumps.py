"""Tension jumps between samples: the work the sampled works of the contractile elements miss.

A per-sample sharing rule (``min-work``: an LP whose optimal vertex can switch from one sample
to the next) can give a tension that jumps between two samples while the torques stay met. The
sampled works (COT_F, COT_Fh: the trapezoidal rule of the sampled powers) never see the jump.
:func:`tension_jumps` finds them and prices them (docs/model.md, "Tension jumps").

Detection, per muscle and sampling interval [t_k, t_k+1] of a phase: the change of T that its
exact rates do not explain, ``e = T_k+1 - T_k - h (dT_k + dT_k+1) / 2``, beyond what a kink (a
continuous T whose rate switches inside the interval, as at an active-set change of
``min-tension2``) can give, ``h |dT_k+1 - dT_k| / 2``, by more than :data:`JUMP_TOL` of the step's
peak |T|. A smooth T leaves O(h^3) there, a kink at most the bound, a jump its size at any h.

What a jump costs: x_m is continuous, so x_a = x_m - x_b0 - F / k2 (F = s T, the Hill
convention's force) jumps by -dF / k2 with it: the tendon's energy changes by
dF (F_before + F_after) / (2 k2), the parallel spring's by k1 (s_after^2 - s_before^2) / 2
(s = x_a - x_a0), and the contractile element supplies the sum, since the muscle end does not
move. Without the damper (c1 = 0) it does so with the finite force F_h = F - k1 s along the jump,
and the absolute work int |F_h| |dx_a| is :attr:`TensionJumps.work`. With c1 > 0 an instantaneous
jump of x_a needs an impulsive force (impulse c1 |dF| / k2, :attr:`TensionJumps.impulse`) and
dissipates c1 (dF / k2)^2 / tau in a jump of duration tau, unbounded as tau -> 0: its work cannot
be counted, and ``work`` is what the elastic elements alone would take. The jump is placed at the
middle of its interval (T, F and x_a extrapolated there by their rates from each side).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..quadrature import absolute_work

JUMP_TOL = 0.01  # a jump is an unexplained change of T above this fraction of the step's peak |T|


@dataclass(frozen=True, kw_only=True)
class TensionJumps:
    """The tension jumps of a step's phases, per muscle (leading batch axes ``...``).

    Attributes
    ----------
    size : ndarray, shape (..., m)
        The signed tension jump of largest magnitude, N (0: no jump).
    time : ndarray, shape (..., m)
        The middle of the sampling interval it falls in, s (NaN: no jump).
    count : ndarray of int, shape (..., m)
        How many intervals hold a jump.
    work : ndarray, shape (..., m)
        Sum over the muscle's jumps of the contractile element's absolute work int |F_h| |dx_a|
        without the damper (c1 = 0), J: what the jumps would add to W_Fh without the damper
        (counted in no COT; with c1 > 0 the damper's work is unbounded).
    stored : ndarray, shape (..., m)
        Sum over the jumps of the springs' change of stored energy (tendon and parallel spring),
        J: the signed work the contractile element does on them without the damper.
    impulse : ndarray, shape (..., m)
        c1 |dF| / k2 of the largest jump: the impulse its contractile element needs with c1 > 0,
        N s (0 when c1 = 0).
    """

    size: np.ndarray
    time: np.ndarray
    count: np.ndarray
    work: np.ndarray
    stored: np.ndarray
    impulse: np.ndarray

    @property
    def any(self) -> np.ndarray:
        """(..., m) bool: the muscle's tension jumps somewhere."""
        return self.count > 0


def _phase_jumps(t, force, dforce, x_a, dx_a, p, tol):
    """One phase's jumps in the Hill convention's force F: (e, where, mid-interval times,
    absolute work, stored energy), e and the rest of shape (..., n - 1, m)."""
    h = np.diff(t)[:, None]
    e = np.diff(force, axis=-2) - h * (dforce[..., 1:, :] + dforce[..., :-1, :]) / 2.0
    kink = h * np.abs(np.diff(dforce, axis=-2)) / 2.0
    with np.errstate(invalid="ignore"):
        where = (np.abs(e) - kink) > tol[..., None, None]
    f_before = force[..., :-1, :] + h / 2.0 * dforce[..., :-1, :]
    s_before = x_a[..., :-1, :] - p["x_a0"] + h / 2.0 * dx_a[..., :-1, :]
    f_after, s_after = f_before + e, s_before - e / p["k2"]
    # along the jump dx_a = -dF / k2 and F_h = F - k1 s is linear in F: |work| = int |F_h| |dF| / k2
    width = np.abs(e) / p["k2"]
    ends = np.stack([width * (f_before - p["k1"] * s_before), width * (f_after - p["k1"] * s_after)])
    work = absolute_work(np.array([0.0, 1.0]), ends, axis=0)
    stored = (f_after**2 - f_before**2) / (2.0 * p["k2"]) + 0.5 * p["k1"] * (s_after**2 - s_before**2)
    shape = np.broadcast_shapes(e.shape, where.shape, work.shape, stored.shape)  # with a HillBatch's axes
    mid = (t[:-1] + t[1:])[:, None] / 2.0
    return tuple(np.broadcast_to(x, shape) for x in (e, where, mid, work, stored))


def tension_jumps(phases, times, hill) -> TensionJumps:
    """The tension jumps of a step within each phase (the take-off jump between the phases is
    the stance's end against the flight's start, not sought here).

    Parameters
    ----------
    phases : (stance, flight) :class:`~biped_hill.gait.PhaseMuscles`
        With ``forces`` (tension, dtension: (..., n, m)) and ``contractile`` (x_a, dx_a).
    times : (stance t, flight t), each shape (n,), s.
    hill : HillParams or HillBatch
        k1, k2, c1, x_a0 and the convention's sign.

    Returns
    -------
    TensionJumps
    """
    m = phases[0].forces.tension.shape[-1]
    p = {k: np.asarray(v, dtype=float)[..., None, :] for k, v in hill.arrays(m).items()}  # (..., 1, m)
    sign = float(hill.force_sign)
    peak = np.max([np.nanmax(np.abs(pm.forces.tension), axis=(-2, -1)) for pm in phases], axis=0)
    tol = JUMP_TOL * np.asarray(peak, dtype=float)
    parts = [
        _phase_jumps(
            t,
            sign * np.nan_to_num(pm.forces.tension),
            sign * np.nan_to_num(pm.forces.dtension),
            pm.contractile.x_a,
            pm.contractile.dx_a,
            p,
            tol,
        )
        for pm, t in zip(phases, times, strict=True)
    ]
    e, where, mid, work, stored = (np.concatenate(x, axis=-2) for x in zip(*parts, strict=True))
    jump = np.where(where, e, 0.0)
    k = np.argmax(np.abs(jump), axis=-2)[..., None, :]
    largest = np.take_along_axis(jump, k, axis=-2)[..., 0, :]
    found = np.any(where, axis=-2)
    c1, k2 = (p[name][..., 0, :] for name in ("c1", "k2"))
    return TensionJumps(
        size=sign * largest,
        time=np.where(found, np.take_along_axis(mid, k, axis=-2)[..., 0, :], np.nan),
        count=np.sum(where, axis=-2),
        work=np.sum(np.where(where, work, 0.0), axis=-2),
        stored=np.sum(np.where(where, stored, 0.0), axis=-2),
        impulse=np.broadcast_to(c1 * np.abs(largest) / k2, largest.shape),
    )
