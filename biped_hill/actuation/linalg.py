"""Batched small linear algebra of the force sharing: solves, matrix-vector products and Gram
matrices over arrays of (muscles x joints) problems, one per sample and geometry."""

from __future__ import annotations

import numpy as np


def _solve(a, b):
    """Batched solve of a x = b with b (..., k) (least squares where a is singular)."""
    try:
        return np.linalg.solve(a, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.einsum("...ij,...j->...i", np.linalg.pinv(a), b)


def _mv(a, x):
    """Batched matrix-vector product a (..., p, q) @ x (..., q) -> (..., p)."""
    return (a @ x[..., None])[..., 0]


def _gram(a, b=None):
    """Batched a^T b (..., q, q) of (..., p, q) matrices (b defaults to a)."""
    return np.swapaxes(a, -1, -2) @ (a if b is None else b)


def _gram_solve(gram, rhs):
    """x = gram^+ rhs for symmetric positive semi-definite (..., k, k) matrices: an LU solve where
    the matrix is of full rank, the pseudo-inverse only where it is not (a rank-deficient active
    set), so that the common case costs no SVD."""
    k = gram.shape[-1]
    g, b = gram.reshape(-1, k, k), rhs.reshape(-1, k)
    size = (np.trace(g, axis1=-2, axis2=-1) / k) ** k
    if k == 1:
        det = g[:, 0, 0]
    elif k == 2:
        det = g[:, 0, 0] * g[:, 1, 1] - g[:, 0, 1] * g[:, 1, 0]
    else:
        det = np.linalg.det(g)
    full = det > 1e-10 * size
    x = np.zeros_like(b)
    if k <= 2:  # Cramer's rule: elementwise over the batch, no per-matrix LAPACK call
        with np.errstate(divide="ignore", invalid="ignore"):
            if k == 1:
                x = b / g[:, 0]
            else:
                x = (
                    np.stack(
                        [g[:, 1, 1] * b[:, 0] - g[:, 0, 1] * b[:, 1], g[:, 0, 0] * b[:, 1] - g[:, 1, 0] * b[:, 0]],
                        axis=-1,
                    )
                    / det[:, None]
                )
        x = np.where(full[:, None], x, 0.0)
    elif full.any():
        x[full] = np.linalg.solve(g[full], b[full][..., None])[..., 0]
    if (~full).any():
        x[~full] = _mv(np.linalg.pinv(g[~full]), b[~full])
    return x.reshape(rhs.shape)
