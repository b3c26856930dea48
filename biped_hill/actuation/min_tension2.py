"""The ``min-tension2`` sharing rule: min sum T^2 subject to R^T T = -tau and T_i >= 0 for the
tension-only muscles, at every sample: the primal-dual active-set iteration (:func:`_min_tension2`),
its damped Newton fallback (:func:`_min_tension2_newton`) and the tension rates on the active set
(:func:`_min_tension2_rates`). :func:`biped_hill.actuation.sharing.share_forces` calls them."""

from __future__ import annotations

import numpy as np

from .linalg import _gram, _gram_solve, _mv, _solve


def _min_tension2_rates(R, dR, tau_rate, lam, active):
    """dT/dt of min-tension2 on its active set: T_A = R_A lambda with H lambda = -tau, H = R_A^T R_A,
    so H dlambda = -dtau - dH lambda and dT_A = dR_A lambda + R_A dlambda."""
    Ra, dRa = R * active[..., None], dR * active[..., None]
    dgram = _gram(dRa, Ra)
    dgram = dgram + np.swapaxes(dgram, -1, -2)
    dlam = -_gram_solve(_gram(Ra), tau_rate + _mv(dgram, lam))
    return _mv(dRa, lam) + _mv(Ra, dlam)


def _project(force, free):
    """The tensions allowed for the multipliers' forces: max(0, .) for tension-only muscles."""
    return np.where(free, force, np.maximum(force, 0.0))


def _min_tension2_newton(R, tau, tension_only, iterations: int = 60, tol: float = 1e-11):
    """min sum T^2 subject to R^T T = -tau and T_i >= 0 for tension-only muscles, by damped Newton
    (the fallback of :func:`_min_tension2` where its active-set iteration does not settle).

    The dual: T = D(R lambda) with D the projection onto the allowed signs; lambda minimizes the
    convex, piecewise-quadratic f(lambda) = |D(R lambda)|^2 / 2 + tau . lambda, whose gradient is
    the torque residual R^T T + tau. Newton's method on f with an Armijo backtracking line search
    (generalized Hessian R_A^T R_A on the active set A), run only on the samples not yet
    converged. Returns T, the active set, lambda and a converged mask (False: the residual did not
    reach ``tol`` relative to |tau| within ``iterations``; the primal problem is then infeasible,
    or the caller checks it another way).
    """
    free = ~np.asarray(tension_only)
    shape, (m, k) = R.shape[:-2], R.shape[-2:]
    Rf, tf = R.reshape(-1, m, k), tau.reshape(-1, k)
    lam = -_solve(_gram(Rf), tf)
    scale = np.maximum(1.0, np.max(np.abs(tf), axis=-1))
    reg = 1e-12 * np.einsum("smk,smk->s", Rf, Rf)[:, None, None] * np.eye(k)  # a Hessian with no active muscle

    def value(Rs, ts, lams):
        t = _project(_mv(Rs, lams), free)
        return 0.5 * np.sum(t * t, axis=-1) + np.sum(ts * lams, axis=-1)

    todo = np.arange(len(Rf))
    for _ in range(iterations):
        Rs, ts, ls = Rf[todo], tf[todo], lam[todo]
        force = _mv(Rs, ls)
        grad = _mv(np.swapaxes(Rs, -1, -2), _project(force, free)) + ts
        done = np.max(np.abs(grad), axis=-1) <= tol * scale[todo]
        todo, Rs, ts, ls, force, grad = todo[~done], Rs[~done], ts[~done], ls[~done], force[~done], grad[~done]
        if len(todo) == 0:
            break
        active = free | (force > 0.0)
        Ra = Rs * active[..., None]
        hess = _gram(Ra) + reg[todo]
        step = -_solve(hess, grad)
        f0, slope, alpha = value(Rs, ts, ls), np.sum(grad * step, axis=-1), np.ones(len(todo))
        for _ in range(30):  # Armijo: f(l + a d) <= f(l) + 1e-4 a grad . d
            # (with a rounding allowance: near the optimum f changes below its own precision)
            bad = value(Rs, ts, ls + alpha[:, None] * step) > f0 + 1e-4 * alpha * slope + 1e-13 * np.abs(f0)
            if not bad.any():
                break
            alpha = np.where(bad, alpha / 2, alpha)
        lam[todo] = ls + alpha[:, None] * step
    converged = np.ones(len(Rf), dtype=bool)
    converged[todo] = False
    force = _mv(Rf, lam)
    active = free | (force > 0.0)
    # the minimum-norm multipliers of the final active set (unique T; lambda is not when R_A is rank
    # deficient, and the rates need the minimum-norm one), kept where they leave the active set as it is
    Ra = Rf * active[..., None]
    polished = -_gram_solve(_gram(Ra), tf)
    pforce = _mv(Rf, polished)
    same = converged & np.all((free | (pforce > 0.0)) == active, axis=-1)
    lam = np.where(same[:, None], polished, lam)
    force = np.where(same[:, None], pforce, force)
    out = (_project(force, free), active, lam, converged)
    return tuple(a.reshape(shape + a.shape[1:]) for a in out)


def _min_tension2(R, tau, tension_only, iterations: int = 30, tol: float = 1e-11, stride: int = 8):
    """min sum T^2 subject to R^T T = -tau and T_i >= 0 for tension-only muscles, R (..., n, m, k).

    The optimum is T = D(R lambda) with D the projection onto the allowed signs and lambda the
    multipliers of the torques (KKT). On the right active set A (free muscles and those with
    R_i lambda > 0), lambda solves the k x k system R_A^T R_A lambda = -tau: the primal-dual
    active-set iteration (semismooth Newton without damping) solves it, takes the new active set
    from lambda, and stops where the set repeats and the torque residual is at rounding level.
    The active set changes rarely from one sample to the next, so it is first settled on every
    ``stride``-th sample of the time axis (the second-last leading axis), from all muscles
    active, and each sample then starts from its nearest settled neighbour's set: most samples
    settle in one solve. Samples that do not settle in ``iterations`` (a cycle, a singular set,
    an infeasible torque) go to the damped Newton iteration :func:`_min_tension2_newton`.

    Returns T, the active set, lambda and a converged mask, as :func:`_min_tension2_newton`.
    """
    free = ~np.asarray(tension_only)
    shape, (m, k) = R.shape[:-2], R.shape[-2:]
    n = shape[-1] if shape else 1
    Rf, tf = R.reshape(-1, m, k), tau.reshape(-1, k)
    scale = np.maximum(1.0, np.max(np.abs(tf), axis=-1))
    lam, active = np.zeros((len(Rf), k)), np.ones((len(Rf), m), dtype=bool)
    converged = np.zeros(len(Rf), dtype=bool)

    def settle(todo):
        for _ in range(iterations):
            Rs = Rf[todo]
            ls = -_gram_solve(_gram(Rs * active[todo][..., None]), tf[todo])
            force = _mv(Rs, ls)
            new = free | (force > 0.0)
            lam[todo], repeat = ls, np.all(new == active[todo], axis=-1)
            active[todo] = new
            if repeat.any():
                t = todo[repeat]
                resid = _mv(np.swapaxes(Rf[t], -1, -2), _project(force[repeat], free)) + tf[t]
                converged[t] = np.max(np.abs(resid), axis=-1) <= tol * scale[t]
            todo = todo[~repeat]
            if len(todo) == 0:
                break

    index = np.arange(len(Rf)).reshape(-1, n)
    coarse = np.unique(np.r_[np.arange(0, n, stride), n - 1])
    settle(index[:, coarse].ravel())
    near = coarse[np.clip(np.searchsorted(coarse, np.arange(n) - stride / 2), 0, len(coarse) - 1)]
    rest = np.setdiff1d(np.arange(n), coarse)
    active.reshape(-1, n, m)[:, rest] = active.reshape(-1, n, m)[:, near[rest]]
    settle(index[:, rest].ravel())
    # what the active-set iteration left: the damped Newton iteration from scratch
    left = np.nonzero(~converged)[0]
    if len(left):
        t, a, lam_l, conv = _min_tension2_newton(Rf[left], tf[left], tension_only, tol=tol)
        lam[left], active[left], converged[left] = lam_l, a, conv
    tension = _project(_mv(Rf, lam), free)
    if len(left):
        tension[left] = t
    out = (tension, active, lam, converged)
    return tuple(a.reshape(shape + a.shape[1:]) for a in out)
