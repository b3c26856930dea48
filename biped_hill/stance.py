"""The stance phase of the plan: the hip on its anchor, the legs from the hip, the swing clearance.

Toe 1 is pinned at the origin. The hip E follows the template path (anchor "hip") or is
placed so that the multibody centre of mass follows it (anchor "com", Newton's method with
order-by-order implicit derivatives). The stance leg comes from two-link inverse kinematics
between toe and hip with the knee forward; the swing leg holds its knee flexion at
``theta_knee`` and mirrors the stance leg's hip->toe line about the vertical.

With ``GaitParams(clearance=H)`` the swing knee flexes beyond ``theta_knee`` by the least
smooth addition (a non-negative Bernstein polynomial) that keeps its toe H above the ground
(docs/model.md, "Physically consistent gaits"). Every function returns order-3 jets.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import jets
from .errors import ParameterError, PlanError
from .model import KNEE2, Robot, com_jet, frame_jet
from .params import GaitParams, TemplateParams
from .template import Template


def legs_from_hip(
    robot: Robot, x: jets.Jet, z: jets.Jet, theta_knee: float, r0: float | None, extra: jets.Jet | None = None
) -> jets.Jet:
    """Stance configuration (as a jet) for a hip at (x, z) over the stance toe at the origin.

    Stance leg by two-link inverse kinematics with the knee forward; swing leg with knee
    flexion ``theta_knee`` (plus ``extra``, a jet of the same order as ``x``, when given)
    whose hip->toe line mirrors the stance leg's about the vertical. ``r0``: the hip's
    touch-down distance from the toe (checked with the hip's distances against the legs' reach),
    or None where the template's leg is the centre of mass's (anchor "com").
    """
    l = robot.link_length
    r = jets.sqrt(x * x + z * z)
    if r0 is not None and r0 >= 2.0 * l:
        raise ParameterError(
            "r0",
            r0,
            f"template leg reaches {r0:.6g} m, as long as or longer than the leg can reach (2 l = {2 * l:.6g} m)",
        )
    farthest = float(np.max(r.value))
    if farthest >= 2.0 * l:  # not r0 itself: where the stance carries the hip (named as what it is)
        raise ParameterError(
            "stance hip distance",
            farthest,
            f"the stance carries the hip {farthest:.6g} m from the toe, as far as or farther than the leg "
            f"can reach (2 l = {2 * l:.6g} m)",
        )
    psi1 = jets.arctan2(-x, z)  # hip->toe line, from the downward vertical, + toward +x
    beta1 = jets.arccos(r / (2.0 * l)) * 2.0
    phi1 = psi1 + beta1 * 0.5
    if extra is None:
        phi2 = -psi1 + 0.5 * theta_knee
        beta2 = jets.Jet.constant(np.full_like(x.value, theta_knee), x.order)
    else:
        beta2 = extra + theta_knee
        phi2 = -psi1 + beta2 * 0.5
    return jets.Jet(np.stack([x.d, z.d, phi1.d, beta1.d, phi2.d, beta2.d], axis=-1))


NEWTON_TOL = 1e-14  # m
NEWTON_MAX = 30
BERNSTEIN_DEGREE = 16  # degree of the stance added flexion (a polynomial in t / t_s)
END_ORDER = 3  # the addition vanishes with its first END_ORDER derivatives at both ends when it can
CLEARANCE_ITERATIONS = 12
START_REACH = 0.99  # Newton's first hip lies within this fraction of the legs' reach


def com_anchored_hip(
    robot: Robot,
    template: Template,
    theta_knee: float,
    t: np.ndarray,
    extra=None,
    shift=None,
    start=None,
    memo: dict | None = None,
):
    """The hip (x, z) jets that put the multibody COM on the template path (order 3, or the
    order of ``shift``).

    The COM is c(E) = E + offset(legs(E)), the legs following from the hip by the stance
    rules. The value solves c(E) = p(t) by Newton's method with the exact 2x2 Jacobian
    dc/dE (directional jets); each derivative then follows by implicit differentiation,
    order by order: the k-th derivative of c(E(t)) is J E^(k) plus terms of the lower
    derivatives only, so E^(k) = J^-1 (p^(k) - [c^(k) with E^(k) = 0]). ``extra`` (an order-3
    time jet or None) is the swing knee's added flexion; it does not depend on the hip.
    ``shift`` (two time jets of order <= 3, or None): what the legs' centre of mass must leave
    out of the path, the offset a pitching torso adds to the centre of mass
    (:mod:`biped_hill.pitch`); the hip comes to its order. ``start`` (n, 2) or None: Newton's
    first guess of the hip (a solution of a nearby path). ``memo`` (a dict the caller keeps, or
    None): what earlier calls solved, order by order, keyed by the path's derivatives up to that
    order (E^(k) depends on no others): the hip with dc/dE there (order 0) and each E^(k); a
    call on a path already met to some order takes those orders from it, and Newton's method
    reuses dc/dE at a start solved before (``memo["dc/dE"]``, keyed by the hip).
    """
    chain = robot.chain
    px, pz = template.stance_state(t)
    if shift is not None:
        px, pz = px - shift[0], pz - shift[1]
    memo = {} if memo is None else memo

    def com(ex: jets.Jet, ez: jets.Jet, time_jet: bool = False, copies: int = 1):
        """c(E) as jets; ``copies``: the samples of ``ex``, ``ez`` are that many copies of t's."""
        if extra is None:
            add = None
        elif time_jet:  # derivatives in time, to the order of ex
            add = extra.truncate(ex.order)
        else:  # a value, or a direction in E: the added flexion does not move with E
            add = jets.Jet.constant(np.tile(extra.value, copies), ex.order)
        return com_jet(chain, legs_from_hip(robot, ex, ez, theta_knee, None, add))

    def com_and_jacobian(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """c(E) (n, 2) and dc/dE (n, 2, 2) at hips ``e`` (n, 2), from the directional jets along
        x and z (one evaluation of both: the samples twice)."""
        n = len(e)
        ex0, ez0 = np.tile(e[:, 0], 2), np.tile(e[:, 1], 2)
        along_x = np.repeat([1.0, 0.0], n)
        cx, cz = com(jets.Jet([ex0, along_x]), jets.Jet([ez0, 1.0 - along_x]), copies=2)
        rate_x, rate_z = cx.d[1].reshape(2, n), cz.d[1].reshape(2, n)  # (along x, along z)
        jac = np.stack([rate_x.T, rate_z.T], -2)
        return np.stack([cx.value[:n], cz.value[:n]], -1), jac

    def key(k: int) -> bytes:  # the path's derivatives up to order k
        return np.stack([px.d[: k + 1], pz.d[: k + 1]]).tobytes()

    target = np.stack([px.value, pz.value], axis=-1)
    solved = memo.get(key(0))
    if solved is None:
        solved = _newton_hip(robot, target, start, com, com_and_jacobian, memo.setdefault("dc/dE", {}))
        memo[key(0)] = solved
    e, jac = solved
    dx, dz = [e[:, 0]], [e[:, 1]]
    for k in range(1, px.order + 1):
        step = memo.get(key(k))
        if step is None:
            zero = np.zeros_like(e[:, 0])
            cx, cz = com(jets.Jet(dx + [zero]), jets.Jet(dz + [zero]), time_jet=True)
            rhs = np.stack([px.d[k] - cx.d[k], pz.d[k] - cz.d[k]], -1)
            step = memo[key(k)] = np.linalg.solve(jac, rhs[..., None])[..., 0]
        dx.append(step[:, 0])
        dz.append(step[:, 1])
    return jets.Jet(dx), jets.Jet(dz)


def _newton_hip(
    robot: Robot, target: np.ndarray, start, com, com_and_jacobian, jacobians: dict
) -> tuple[np.ndarray, np.ndarray]:
    """The hip (n, 2) whose COM ``com`` puts at ``target`` (n, 2) by Newton's method from
    ``start`` (or, when None, the target shifted by the legs' COM offset), and dc/dE there.

    Each iterate's COM comes with dc/dE (``com_and_jacobian``) unless ``jacobians`` (keyed by
    the hip's bytes, updated in place) already holds it; the last one's is the answer's."""
    if start is None:
        # shift by the COM offset of the legs with the hip on the path (drawn within the legs'
        # reach: with the hip as the leg's reference the COM's path can lie beyond it)
        reach = np.linalg.norm(target, axis=-1, keepdims=True) / (START_REACH * 2.0 * robot.link_length)
        guess = target / np.maximum(reach, 1.0)
        cx, cz = com(jets.Jet([guess[:, 0]]), jets.Jet([guess[:, 1]]))
        e = target - (np.stack([cx.value, cz.value], -1) - guess)
    else:
        e = np.array(start, dtype=float)
    for _ in range(NEWTON_MAX):
        jac = jacobians.get(e.tobytes())
        if jac is None:
            c, jac = com_and_jacobian(e)
            jacobians[e.tobytes()] = jac
        else:
            cx, cz = com(jets.Jet([e[:, 0]]), jets.Jet([e[:, 1]]))
            c = np.stack([cx.value, cz.value], -1)
        residual = c - target
        if np.max(np.abs(residual)) <= NEWTON_TOL:
            break
        e = e - np.linalg.solve(jac, residual[..., None])[..., 0]
    else:
        raise PlanError(
            f"COM-anchored stance: Newton's method did not converge (residual {np.max(np.abs(residual)):.3g} m)"
        )
    return e, jac


def template_params(robot: Robot, params: GaitParams) -> TemplateParams:
    """The template the plan solves: ``params.template``, or with anchor "com" and leg_reference
    "hip" the same template with r0 and theta0 read as the hip's.

    Then the touch-down configuration is the one of a hip at (-r0 sin theta0, r0 cos theta0)
    (stance leg by inverse kinematics, swing leg mirrored with knee flexion theta_knee; the
    swing clearance's addition vanishes at touch-down), and the template's point mass starts
    at that configuration's centre of mass: r0' = |c|, theta0' = atan2(-c_x, c_z), the
    velocities unchanged. The COM-anchored stance then starts with the hip where the
    hip-anchored plan has it.
    """
    tp = params.template
    if not params.template_from_hip:
        return tp
    x, z = jets.Jet([np.array([tp.x0])]), jets.Jet([np.array([tp.z0])])
    cx, cz = com_jet(robot.chain, legs_from_hip(robot, x, z, params.theta_knee, tp.r0))
    c = np.array([cx.value[0], cz.value[0]])
    return replace(tp, r0=float(np.hypot(*c)), theta0=float(np.arctan2(-c[0], c[1])))


def hip_r0(template: Template, params: GaitParams) -> float | None:
    """The r0 :func:`legs_from_hip` checks: the template's with anchor "hip", None with "com"
    (the template's leg is then the centre of mass's; the hip's own distances are checked)."""
    return template.params.r0 if params.anchor == "hip" else None


def stance_hip(robot: Robot, template: Template, params: GaitParams, t: np.ndarray, extra=None):
    """The stance hip (x, z) jets, order 3, for the plan's anchor."""
    if params.anchor == "hip":
        return template.stance_state(t)
    return com_anchored_hip(robot, template, params.theta_knee, t, extra)


def stance_jet(robot: Robot, template: Template, params: GaitParams, t: np.ndarray):
    """Stance configuration jet, d shape (4, n, 6), for the plan's anchor, and the swing
    knee's added flexion (an order-3 jet, or None without a clearance)."""
    if params.clearance is None:
        x, z = stance_hip(robot, template, params, t)
        return legs_from_hip(robot, x, z, params.theta_knee, hip_r0(template, params)), None
    return cleared_stance(robot, template, params, t)


def least_cover(basis: np.ndarray, need: np.ndarray, fixed_zero: np.ndarray) -> np.ndarray | None:
    """Non-negative coefficients c with ``basis @ c >= need`` of least sum (None if none).

    With a partition-of-unity basis the sum is proportional to the integral of the addition.
    ``fixed_zero`` marks coefficients held at zero. Each row is scaled by its need so that
    the solver's absolute tolerance is relative to what each sample asks for.
    """
    from scipy.optimize import linprog

    rows = need > 0.0
    if not np.any(rows):
        return np.zeros(basis.shape[1])
    scale = need[rows]
    bounds = [(0.0, 0.0) if z else (0.0, None) for z in fixed_zero]
    res = linprog(np.ones(basis.shape[1]), A_ub=-basis[rows] / scale[:, None], b_ub=-np.ones(rows.sum()), bounds=bounds)
    return res.x if res.status == 0 else None


def toe_height(robot: Robot, q: np.ndarray, leg: int) -> np.ndarray:
    """Height of leg ``leg``'s toe (0 or 1) at configurations q (n, 6), m."""
    return frame_jet(robot.model, robot.chain, robot.toe_ids[leg], jets.Jet(q[None]))[1].value


def cleared_stance(robot: Robot, template: Template, params: GaitParams, t: np.ndarray):
    """The stance with the swing knee flexed beyond theta_knee so its toe clears H.

    The addition d(t) is a degree-16 polynomial in t / t_s with non-negative Bernstein
    coefficients (so d >= 0), of least integral, covering at every sample the flexion the
    mirrored leg needs for its toe to be H above the ground. Its first and last four
    coefficients are zero (d vanishes with its first three derivatives at touch-down and
    take-off) when that can cover the need; when the mirrored leg is below H at an end of
    the stance (the COM anchor's lower hip), no such addition can, and the end coefficients
    are freed. With the COM anchor the hip depends on the legs, so need and hip are iterated
    until the bound holds at every sample.
    """
    H, l, r0, t_s = params.clearance, robot.link_length, hip_r0(template, params), template.t_stance
    s = t / t_s
    basis = jets.bernstein_basis(BERNSTEIN_DEGREE, s)
    ends = np.zeros(BERNSTEIN_DEGREE + 1, dtype=bool)
    ends[: END_ORDER + 1] = ends[-(END_ORDER + 1) :] = True
    extra, target = None, H
    x, z = stance_hip(robot, template, params, t, extra)  # then the hip of the last addition
    for _ in range(CLEARANCE_ITERATIONS):
        xv, zv = x.value, z.value
        if np.any(zv <= target):
            k = int(np.argmin(zv))
            raise PlanError(f"clearance = {H:g} m: the hip is only {zv[k]:.4g} m high at t = {t[k]:.4f} s")
        r = np.hypot(xv, zv)
        reach = np.clip(r * (1.0 - target / zv) / (2.0 * l), -1.0, 1.0)  # cos(beta/2) of a toe at `target`
        need = np.maximum(2.0 * np.arccos(reach) - params.theta_knee, 0.0)
        coef = least_cover(basis, need, ends)
        if coef is None:
            coef = least_cover(basis, need, np.zeros_like(ends))
        if coef is None:  # pragma: no cover - a non-negative polynomial always covers a bounded need
            raise PlanError(f"clearance = {H:g} m: no added swing-knee flexion covers the need")
        extra = jets.bernstein_jet(coef, t, t_s)
        x, z = stance_hip(robot, template, params, t, extra)
        q = legs_from_hip(robot, x, z, params.theta_knee, r0, extra)
        beta = q.value[:, KNEE2]
        if np.max(beta) >= np.pi:
            raise PlanError(
                f"clearance = {H:g} m needs a swing-knee flexion of {np.degrees(np.max(beta)):.1f} deg (>= 180 deg)"
            )
        lowest = float(np.min(toe_height(robot, q.value, 1)))
        if lowest >= H:
            return q, extra
        target += (H - lowest) + 1e-12
    raise PlanError(f"clearance = {H:g} m: the swing toe reaches only {lowest:.6g} m")
