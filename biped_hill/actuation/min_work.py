"""The ``min-work`` sharing rule: min sum |T_i| |dx_m,i/dt| subject to R^T T = -tau and the sign
limits, at every sample, a linear program: by enumerating its bases where it is small
(:func:`_min_work_bases`), else by HiGHS (:func:`_min_work_highs`); :func:`_min_work` chooses.
:func:`biped_hill.actuation.sharing.share_forces` calls it."""

from __future__ import annotations

import numpy as np

MAX_BASES = 64  # min-work by enumerating the bases of each sample's LP up to this many, else HiGHS


def _min_work_bases(R, tau, tension_only, speed):
    """min-work (see :func:`_min_work_highs`) by enumeration: an LP in standard form with k
    equality rows of full rank attains its minimum, when feasible, at a basic solution with at
    most k nonzero variables, so every choice of k columns (pulling parts of all muscles, pushing
    parts of the push-pull ones) is solved as a k x k system at every sample at once, the
    non-negative ones kept and the cheapest taken (the same cost, plus the same 1e-9 per unit
    tension that picks one optimum among equal ones, as the HiGHS route). Returns T, a solved mask,
    and a mask of the samples with no basis of full rank (the caller hands those to HiGHS)."""
    from itertools import combinations

    m, k = R.shape[-2:]
    Rf, tf, sf = R.reshape(-1, m, k), tau.reshape(-1, k), np.abs(speed).reshape(-1, m)
    free = ~np.asarray(tension_only)
    cols = np.concatenate([np.arange(m), np.nonzero(free)[0]])  # variable -> muscle
    sign = np.concatenate([np.ones(m), -np.ones(int(free.sum()))])
    a = np.swapaxes(Rf[:, cols], -1, -2) * sign[:, None].T  # (N, k, variables)
    cost = sf[:, cols] + 1e-9
    bases = np.array(list(combinations(range(len(cols)), k)), dtype=int)  # (B, k)
    ab = np.moveaxis(a[:, :, bases], 2, 1)  # (N, B, k rows, k basic columns)
    rhs = np.broadcast_to(-tf[:, None, :], ab.shape[:-1])
    size = np.max(np.abs(ab), axis=(-2, -1)) ** k
    if k == 1:
        det = ab[..., 0, 0]
    elif k == 2:
        det = ab[..., 0, 0] * ab[..., 1, 1] - ab[..., 0, 1] * ab[..., 1, 0]
    else:
        det = np.linalg.det(ab)
    regular = np.abs(det) > 1e-12 * size
    with np.errstate(divide="ignore", invalid="ignore"):
        if k == 1:
            x = rhs / ab[..., 0]
        elif k == 2:
            x = (
                np.stack(
                    [
                        ab[..., 1, 1] * rhs[..., 0] - ab[..., 0, 1] * rhs[..., 1],
                        ab[..., 0, 0] * rhs[..., 1] - ab[..., 1, 0] * rhs[..., 0],
                    ],
                    axis=-1,
                )
                / det[..., None]
            )
        else:
            x = np.zeros(rhs.shape)
            x[regular] = np.linalg.solve(ab[regular], rhs[regular][..., None])[..., 0]
    ok = regular & np.all(
        x >= -1e-12 * np.maximum(1.0, np.max(np.abs(np.where(regular[..., None], x, 0.0)), axis=-1, keepdims=True)),
        axis=-1,
    )
    value = np.where(ok, np.sum(cost[:, bases] * x, axis=-1), np.inf)
    best = np.argmin(value, axis=-1)
    solved = np.isfinite(value[np.arange(len(value)), best])
    xb = x[np.arange(len(x)), best]  # (N, k)
    var = np.zeros((len(Rf), len(cols)))
    np.put_along_axis(var, bases[best], np.where(solved[:, None], xb, 0.0), axis=-1)
    t = var[:, :m].copy()
    t[:, free] -= var[:, m:]
    return t, solved, ~np.any(regular, axis=-1)


def _min_work(R, tau, tension_only, speed):
    """min sum |T_i| |dx_m,i/dt| subject to R^T T = -tau and the sign limits, at every sample:
    by basis enumeration (:func:`_min_work_bases`) where the LP is small, else (and for samples
    with no basis of full rank) by HiGHS (:func:`_min_work_highs`). Returns T and a solved mask."""
    from math import comb

    m, k = R.shape[-2:]
    shape = R.shape[:-2]
    n_var = m + int((~np.asarray(tension_only)).sum())
    if comb(n_var, k) > MAX_BASES:
        return _min_work_highs(R, tau, tension_only, speed)
    t, ok, rankless = _min_work_bases(R, tau, tension_only, speed)
    if rankless.any():
        idx = np.nonzero(rankless)[0]
        t[idx], ok[idx] = _min_work_highs(
            R.reshape(-1, m, k)[idx], tau.reshape(-1, k)[idx], tension_only, speed.reshape(-1, m)[idx]
        )
    return t.reshape(shape + (m,)), ok.reshape(shape)


def _min_work_highs(R, tau, tension_only, speed, block: int = 512):
    """min sum |T_i| |dx_m,i/dt| subject to R^T T = -tau and the sign limits, at every sample.

    The samples' LPs are independent, so ``block`` of them are solved as one block-diagonal LP
    (scipy's HiGHS; the sum of separable objectives is minimal where each is). Push-pull muscles
    are split into a pulling and a pushing part. Returns the tensions and, per sample, whether
    the LP was solved (False for every sample of a block that is infeasible: then each of its
    samples is solved alone to tell which).
    """
    from scipy.optimize import linprog
    from scipy.sparse import block_diag, csr_matrix

    shape = R.shape[:-2]
    m, k = R.shape[-2:]
    Rf, tf, sf = R.reshape(-1, m, k), tau.reshape(-1, k), np.abs(speed).reshape(-1, m)
    free = ~np.asarray(tension_only)
    n_var = m + int(free.sum())
    out = np.zeros((len(Rf), m))
    ok = np.zeros(len(Rf), dtype=bool)

    def solve(idx):
        a_eq = block_diag([csr_matrix(np.concatenate([Rf[i].T, -Rf[i][free].T], axis=1)) for i in idx], format="csr")
        cost = np.concatenate([np.concatenate([sf[i], sf[i][free]]) for i in idx]) + 1e-9  # picks one optimum
        sol = linprog(cost, A_eq=a_eq, b_eq=-tf[idx].ravel(), bounds=(0, None), method="highs")
        if sol.status != 0:
            return False
        x = sol.x.reshape(len(idx), n_var)
        t = x[:, :m].copy()
        t[:, free] -= x[:, m:]
        out[idx], ok[idx] = t, True
        return True

    for start in range(0, len(Rf), block):
        idx = np.arange(start, min(start + block, len(Rf)))
        if not solve(idx) and len(idx) > 1:
            for i in idx:
                solve(np.array([i]))
    return out.reshape(shape + (m,)), ok.reshape(shape)
