"""Force sharing: muscle tensions T that produce the joint torques, ``tau = -R^T T``, and their rates.

A sharing rule is a small object chosen by name from :data:`SHARING_RULES` (a registry, as
:data:`~biped_hill.actuation.ARRANGEMENTS` is): ``exact`` (:class:`ExactRule`) is the determined
closed form of arrangements whose joints each have exactly one spanning push-pull muscle
(:func:`single_joint_tensions`: T = -tau / R), the default of the paper's ``single``;
``min-tension2`` (:mod:`biped_hill.actuation.min_tension2`, with a direct QP check of the samples
it leaves) and ``min-work`` (:mod:`biped_hill.actuation.min_work`) apply to any arrangement.
:func:`share_forces` splits the muscles and joints into independent groups and solves each (the
exact solve wherever a group's R is square and invertible, which every rule gives there); the
result is a :class:`Sharing`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..display import compact_repr
from ..errors import ParameterError
from .linalg import _solve
from .min_tension2 import _min_tension2, _min_tension2_rates
from .min_work import _min_work
from .paths import PathKinematics


@dataclass(frozen=True)
class Sharing:
    """Muscle tensions that produce the planned joint torques.

    Attributes
    ----------
    tension, dtension : ndarray (..., n, m)
        T (N, positive pulls) and dT/dt (N/s).
    residual : ndarray (..., n)
        Largest |tau + R^T T| over the joints at each sample, N m.
    feasible : ndarray (..., n) bool
        The rule found tensions within the muscles' limits that produce the torques.
    rule : str
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    tension: np.ndarray
    dtension: np.ndarray
    residual: np.ndarray
    feasible: np.ndarray
    rule: str


RESIDUAL_TOL = 1e-6  # N m, relative to max(1, |tau|)


def _basic_rates(R, dR, tau_rate, tension, active):
    """dT/dt of a basic solution (square or exact solve on the active muscles A): R_A^T T_A = -tau
    differentiated in time, dT_A = pinv(R_A^T) (-dtau - dR_A^T T_A)."""
    Ra = R * active[..., None]
    rhs = -tau_rate - np.einsum("...mk,...m->...k", dR * active[..., None], tension)
    return np.einsum("...mk,...k->...m", np.linalg.pinv(np.swapaxes(Ra, -1, -2)), rhs) * active


def _blocks(spans: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Independent sharing problems: the connected groups of muscles and joints linked by a moment
    arm (``spans`` (m, k) bool). Returns (muscle indices, joint indices) per group; a joint no
    muscle spans forms a group of its own with no muscle."""
    m, k = spans.shape
    group = list(range(m + k))

    def root(i):
        while group[i] != i:
            group[i] = group[group[i]]
            i = group[i]
        return i

    for i, j in np.argwhere(spans):
        group[root(int(i))] = root(m + int(j))
    roots = [root(i) for i in range(m + k)]
    out = []
    for r in dict.fromkeys(roots[m:]):
        out.append(
            (
                np.array([i for i in range(m) if roots[i] == r], dtype=int),
                np.array([j for j in range(k) if roots[m + j] == r], dtype=int),
            )
        )
    return out


def _qp_fallback(R, tau, tension_only):
    """min sum T^2 s.t. R^T T = -tau, T >= 0 (tension-only) for one sample by SLSQP: the check of a
    sample on which the Newton iteration did not converge. Returns T or None (no solution)."""
    from scipy.optimize import minimize

    bounds = [(0.0, None) if t else (None, None) for t in tension_only]
    x0 = np.maximum(np.linalg.lstsq(R.T, -tau, rcond=None)[0], 0.0)
    sol = minimize(
        lambda x: 0.5 * x @ x,
        x0,
        jac=lambda x: x,
        bounds=bounds,
        constraints=[{"type": "eq", "fun": lambda x: R.T @ x + tau, "jac": lambda x: R.T}],
        method="SLSQP",
        options={"maxiter": 500, "ftol": 1e-14},
    )
    scale = max(1.0, float(np.max(np.abs(tau))))
    if sol.success and np.max(np.abs(R.T @ sol.x + tau)) <= RESIDUAL_TOL * scale:
        return np.where(np.asarray(tension_only), np.maximum(sol.x, 0.0), sol.x)
    return None


def single_joint_tensions(arm, darm, tau, dtau) -> tuple[np.ndarray, np.ndarray]:
    """The exact solve of muscles that each span one joint alone (a square, diagonal R):
    T = -tau / R and dT/dt = (-dtau/dt - dR/dt T) / R, elementwise (N, N/s). A zero moment arm
    gives an unbounded tension (inf), which the caller reports."""
    with np.errstate(divide="ignore", invalid="ignore"):
        tension = -tau / arm
        return tension, (-dtau - darm * tension) / arm


def _share_block(R, dR, tau, dtau, tension_only, rule, speed):
    """Tensions and their rates for one independent group of muscles and joints (share_forces)."""
    m, k = R.shape[-2:]
    if m == k and not tension_only.any():  # one solution: both rules give it
        if k == 1:
            return single_joint_tensions(R[..., 0], dR[..., 0], tau, dtau)
        tension = _solve(np.swapaxes(R, -1, -2), -tau)
        return tension, _solve(np.swapaxes(R, -1, -2), -dtau - np.einsum("...mk,...m->...k", dR, tension))
    if rule == "min-tension2":
        tension, active, lam, converged = _min_tension2(R, tau, tension_only)
        dtension = _min_tension2_rates(R, dR, dtau, lam, active)
        for idx in np.argwhere(~converged):  # rare: settle each such sample by a direct QP
            i = tuple(idx)
            t = _qp_fallback(R[i], tau[i], tension_only)
            if t is not None:
                act = (t > 1e-9 * max(1.0, float(np.max(t)))) | ~tension_only
                lam_i = np.linalg.lstsq(R[i][act], t[act], rcond=None)[0]  # T_A = R_A lambda
                tension[i] = t
                dtension[i] = _min_tension2_rates(R[i], dR[i], dtau[i], lam_i, act)
        return tension, dtension
    tension, ok = _min_work(R, tau, tension_only, speed)
    size = np.max(np.abs(tension), axis=-1, keepdims=True)  # finite: unsolved samples hold zeros here
    active = np.abs(tension) > 1e-9 * size
    tension = np.where(ok[..., None], tension, np.nan)
    return tension, _basic_rates(R, dR, dtau, np.nan_to_num(tension), active)


@dataclass(frozen=True)
class SharingRule:
    """A force-sharing rule chosen by name.

    Attributes
    ----------
    name : str
    doc : str
        What it minimizes, in one phrase (for the command line's help).
    can_fail : bool
        Whether the rule can find no admissible tensions at a sample (a rule with one solution
        cannot: a vanishing moment arm is the moment-arm rule's to report).
    shown : str
        How a report's table names it (default: the name).
    needs_hill : bool
        Whether the tensions depend on the Hill parameters (``pull-only``: its constraints hold the
        contractile forces; every other rule shares the torques alone, sample by sample).
    """

    name: str
    doc: str
    can_fail: bool = True
    shown: str = ""
    needs_hill: bool = False

    @property
    def label(self) -> str:
        return self.shown or self.name

    def check(self, spans: np.ndarray, tension_only: np.ndarray, arrangement: str = "") -> None:
        """Refuse an arrangement the rule does not apply to (ParameterError); every rule here but
        :class:`ExactRule` applies to any arrangement."""

    def solve(self, R, dR, tau, dtau, tension_only, speed):
        """Tensions and their rates for one independent group of muscles and joints."""
        return _share_block(R, dR, tau, dtau, tension_only, self.name, speed)

    def share_phases(self, kins, taus, dtaus, times, tension_only, arrangement: str = "", hill=None, mirror=None):
        """The Sharing of each phase of a step (stance first): :func:`share_forces` per phase, sample
        by sample (``times``, ``hill`` and ``mirror`` are for rules that share over a whole phase)."""
        return [
            share_forces(k, tau, dtau, tension_only, self, arrangement)
            for k, tau, dtau in zip(kins, taus, dtaus, strict=True)
        ]


@dataclass(frozen=True)
class ExactRule(SharingRule):
    """The determined closed form: each joint spanned by exactly one push-pull muscle that spans no
    other joint, T = -tau / R (:func:`single_joint_tensions`)."""

    def check(self, spans: np.ndarray, tension_only: np.ndarray, arrangement: str = "") -> None:
        spans = np.asarray(spans, dtype=bool)
        one = np.all(spans.sum(axis=0) == 1) and np.all(spans.sum(axis=1) == 1)
        if not one or np.any(tension_only):
            raise ParameterError(
                "sharing",
                self.name,
                f"needs every joint spanned by exactly one push-pull muscle; arrangement {arrangement or '?'} "
                "is not (choose min-tension2 or min-work)",
            )

    def solve(self, R, dR, tau, dtau, tension_only, speed):
        return single_joint_tensions(R[..., 0], dR[..., 0], tau, dtau)


@dataclass(frozen=True)
class PullOnlyRule(SharingRule):
    """Tensions over each whole phase with every tension-only contractile element pulling (F_h >= 0),
    T >= 0, the torques met at every sample and the time-weighted sum of T^2 least: one sparse QP per
    phase (:mod:`biped_hill.actuation.pull_only`). Depends on the Hill parameters (``needs_hill``);
    dT/dt is the second-order difference of T on the phase's samples. Where no such sharing exists
    the samples that break a constraint are infeasible (the verdict names the first one's time)."""

    def share_phases(self, kins, taus, dtaus, times, tension_only, arrangement: str = "", hill=None, mirror=None):
        from ..params import HillParams
        from .pull_only import FEASIBLE_TOL, pull_only_step

        if not isinstance(hill, HillParams):
            raise ParameterError(
                "sharing",
                self.name,
                "depends on the Hill parameters: it needs one HillParams (not a batch; the optimizer and "
                "Hill sweeps cannot search it)",
            )
        lead = kins[0].x_m.shape[:-2]
        out = [
            {k: np.zeros(kin.x_m.shape) for k in ("tension", "dtension", "f_h")}
            | {"ok": np.zeros(kin.x_m.shape[:-1], bool)}
            for kin in kins
        ]
        for g in np.ndindex(*lead):
            sub = [_take_kin(kin, g) for kin in kins]
            solved = pull_only_step(sub, taus, times, tension_only, hill, mirror)
            for o, kin, tau, (T, dT, f_h, converged) in zip(out, sub, taus, solved, strict=True):
                scale = max(1.0, float(np.max(np.abs(T))))
                residual = np.max(np.abs(tau + np.einsum("nmk,nm->nk", kin.moment_arm, T)), axis=-1)
                only = np.asarray(tension_only, bool)
                ok = (
                    converged
                    & (residual <= RESIDUAL_TOL * np.maximum(1.0, np.max(np.abs(tau), axis=-1)))
                    & np.all((T >= -FEASIBLE_TOL * scale) | ~only, axis=-1)
                    & np.all((f_h >= -FEASIBLE_TOL * scale) | ~only, axis=-1)
                )
                o["tension"][g], o["dtension"][g], o["f_h"][g], o["ok"][g] = T, dT, f_h, ok
        shares = []
        for o, kin, tau in zip(out, kins, taus, strict=True):
            residual = np.max(np.abs(tau + np.einsum("...nmk,...nm->...nk", kin.moment_arm, o["tension"])), axis=-1)
            shares.append(Sharing(o["tension"], o["dtension"], residual, o["ok"], self.name))
        return shares


def _take_kin(kin: PathKinematics, index) -> PathKinematics:
    """One geometry's path kinematics of a batch (``index`` into the leading axes)."""
    from dataclasses import fields, replace

    values = {}
    for f in fields(kin):
        v = getattr(kin, f.name)
        values[f.name] = v[index] if isinstance(v, np.ndarray) and v.ndim >= 3 else v
    return replace(kin, **values)


SHARING_RULES = {
    rule.name: rule
    for rule in (
        ExactRule(
            "exact",
            "the one solution T = -tau / R (each joint spanned by one push-pull muscle)",
            False,
            "exact (square R)",
        ),
        SharingRule("min-tension2", "minimizes sum T_i^2"),
        SharingRule("min-work", "minimizes the muscle-end absolute power sum |T_i dx_m,i/dt|"),
        PullOnlyRule(
            "pull-only",
            "minimizes sum T_i^2 over each whole phase with every tension-only contractile element pulling "
            "(F_h >= 0; depends on the Hill parameters)",
            needs_hill=True,
        ),
    )
}


def sharing_rule(name) -> SharingRule:
    """The rule called ``name`` of :data:`SHARING_RULES` (a SharingRule passes through)."""
    if isinstance(name, SharingRule):
        return name
    if not isinstance(name, str) or name not in SHARING_RULES:
        raise ParameterError("sharing", name, f"must be one of {', '.join(SHARING_RULES)}")
    return SHARING_RULES[name]


def share_forces(
    kin: PathKinematics, tau, dtau, tension_only, rule: str | SharingRule = "min-tension2", arrangement: str = ""
) -> Sharing:
    """Tensions T with tau = -R^T T for every sample (and geometry), and their rates.

    Parameters
    ----------
    kin : PathKinematics
    tau, dtau : ndarray (n, 4)
        Joint torques and their rates (hip_1, knee_1, hip_2, knee_2), N m and N m/s.
    tension_only : ndarray (m,) bool
    rule : str or SharingRule
        A name of :data:`SHARING_RULES`: "exact" (each joint spanned by exactly one push-pull
        muscle; else ParameterError), "min-tension2" minimizes sum T_i^2, "min-work" minimizes
        the muscle-end absolute power sum |T_i dx_m,i/dt|. A square, invertible R of push-pull
        muscles has one solution, which every rule returns.
    arrangement : str
        The arrangement's name, for the message of a rule that does not apply.

    Returns
    -------
    Sharing. Samples where no tensions within the limits produce the torques are marked
    infeasible (their tensions are the rule's best attempt, NaN for min-work), never clipped.
    """
    rule = sharing_rule(rule)
    R, dR = kin.moment_arm, kin.dmoment_arm
    tension_only = np.asarray(tension_only, dtype=bool)
    tau, dtau = np.asarray(tau, dtype=float), np.asarray(dtau, dtype=float)
    if tension_only.shape != R.shape[-2:-1]:
        raise ParameterError("tension_only", tension_only.shape, f"must have one entry per muscle ({R.shape[-2]})")
    for name, value in (("tau", tau), ("dtau", dtau)):
        if value.shape[-1:] != R.shape[-1:] or value.shape[-2:-1] != R.shape[-3:-2]:
            raise ParameterError(
                name, value.shape, f"must have shape (n, {R.shape[-1]}) with n = {R.shape[-3]} samples"
            )
    tau = np.broadcast_to(tau, R.shape[:-2] + tau.shape[-1:])
    dtau = np.broadcast_to(dtau, R.shape[:-2] + dtau.shape[-1:])
    tension, dtension = np.zeros(R.shape[:-1]), np.zeros(R.shape[:-1])
    # muscles and joints fall into independent groups (the legs, the joints of the antagonist
    # pairs): each is its own smaller problem; a muscle with no moment arm carries nothing
    spans = np.any(R != 0.0, axis=tuple(range(R.ndim - 2)))
    rule.check(spans, tension_only, arrangement)
    for mus, jts in _blocks(spans):
        if len(mus) == 0:  # a joint no muscle spans: its torque is the residual
            continue
        Rb, dRb = R[..., mus, :][..., jts], dR[..., mus, :][..., jts]
        tb, dtb, only = tau[..., jts], dtau[..., jts], tension_only[mus]
        tension[..., mus], dtension[..., mus] = rule.solve(Rb, dRb, tb, dtb, only, kin.dx_m[..., mus])
    residual = np.max(np.abs(tau + np.einsum("...mk,...m->...k", R, tension)), axis=-1)
    scale = np.maximum(1.0, np.max(np.abs(tau), axis=-1))
    feasible = np.isfinite(residual) & (residual <= RESIDUAL_TOL * scale)
    if not rule.can_fail:  # one solution: a vanishing moment arm is the moment-arm rule's to report
        feasible = np.ones_like(feasible)
    return Sharing(tension, dtension, residual, feasible, rule.name)
