"""Contact dynamics through Pinocchio, for any model and any named contact frame.

Everything here is written for a generic ``pin.Model`` whose first ``n_base`` velocity
coordinates are unactuated (a floating or translating base) and a point contact at a
frame: pinned-contact inverse dynamics, free-flight inverse dynamics (``frame_id=None``),
their time derivatives (for the rate of change of joint torques), the plastic impact map
and its inverse. The equations of motion themselves come from Pinocchio (RNEA, CRBA,
impulse dynamics); nothing is derived by hand.

Equations, with ``b = rnea(q, v, a) = M a + h`` and ``J`` the contact rows of the frame's
linear Jacobian in LOCAL_WORLD_ALIGNED::

    b = S^T tau + J^T lam          (stance, contact force lam on the robot)
    M (v+ - v-) = J^T Lambda,  J v+ = 0       (plastic impact)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
PLANAR_XZ = (0, 2)  # contact rows for a planar x-z model
SPATIAL_XYZ = (0, 1, 2)


def contact_jacobian(model, data, q, frame_id: int, axes=PLANAR_XZ) -> np.ndarray:
    """Rows ``axes`` of the frame's linear Jacobian (LOCAL_WORLD_ALIGNED), shape (k, nv)."""
    jac = pin.computeFrameJacobian(model, data, q, frame_id, LWA)
    return jac[list(axes), :]


@dataclass(frozen=True)
class InverseDynamics:
    """Inverse dynamics along sampled motion.

    Attributes
    ----------
    tau : ndarray, shape (n, nv - n_base)
        Actuated generalized forces (joint torques, N m), one row per sample.
    force : ndarray, shape (n, k)
        Contact force on the robot at the contact frame, N, world axes ``axes``
        (all zero-width, k = 0, in free flight).
    base_residual : ndarray, shape (n, n_base)
        Unactuated rows not balanced by the contact force: ``b_base - J_base^T lam``.
        Zero (to rounding) for a dynamically consistent motion.
    dtau, dforce : ndarray or None
        Time derivatives of ``tau`` and ``force`` (given the jerk), same shapes.
    """

    tau: np.ndarray
    force: np.ndarray
    base_residual: np.ndarray
    dtau: np.ndarray | None = None
    dforce: np.ndarray | None = None


def inverse_dynamics(
    model,
    data,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    j: np.ndarray | None = None,
    *,
    frame_id: int | None = None,
    n_base: int,
    axes=PLANAR_XZ,
) -> InverseDynamics:
    """Pinned-contact (or, with ``frame_id=None``, free) inverse dynamics.

    The contact force comes from the unactuated rows, ``J_base^T lam = b_base`` (least
    squares when the contact has fewer rows than the base), and the torques from the
    actuated rows, ``tau = b_act - J_act^T lam``. With the jerk ``j`` the time derivatives
    follow exactly from ``db/dt = dRNEA/dq v + dRNEA/dv a + M j`` and ``dJ/dt``.

    Parameters
    ----------
    model, data : pin.Model, pin.Data
        ``data`` is reused for every sample.
    q : ndarray, shape (n, nq)
    v, a, j : ndarray, shape (n, nv)
        Velocities, accelerations and (optional) jerks.
    frame_id : int or None
        Contact frame (held fixed in the world), or None for no contact.
    n_base : int
        Number of leading unactuated velocity coordinates.
    axes : tuple of int
        World axes (0 = x, 1 = y, 2 = z) the contact constrains.
    """
    q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
    n, nv = v.shape
    with_rate = j is not None
    rows = list(axes)
    # Pinocchio, one call per quantity and sample, into preallocated arrays (it has no
    # batched RNEA derivatives or frame Jacobians); then the linear algebra for all
    # samples at once
    b = np.empty((n, nv))
    jac = np.empty((n, 6, nv))
    if with_rate:
        j = np.atleast_2d(np.asarray(j, dtype=float))
        dtau_dq = np.empty((n, nv, nv))
        dtau_dv = np.empty((n, nv, nv))
        mass = np.empty((n, nv, nv))
        djac = np.empty((n, 6, nv))
    tau_view = data.tau  # a view of data's torques, updated by every call (reading data.tau makes a new view)
    for i in range(n):
        if with_rate:
            # the three returned matrices are views of data's, overwritten by the next call
            dtau_dq[i], dtau_dv[i], mass[i] = pin.computeRNEADerivatives(model, data, q[i], v[i], a[i])
            b[i] = tau_view
            if frame_id is not None:  # the RNEA derivatives' forward pass has set data.J and data.dJ
                jac[i] = pin.getFrameJacobian(model, data, frame_id, LWA)
                djac[i] = pin.getFrameJacobianTimeVariation(model, data, frame_id, LWA)
        else:
            b[i] = pin.rnea(model, data, q[i], v[i], a[i])
            if frame_id is not None:
                jac[i] = pin.computeFrameJacobian(model, data, q[i], frame_id, LWA)
    if with_rate:
        db = (
            np.einsum("nij,nj->ni", dtau_dq, v) + np.einsum("nij,nj->ni", dtau_dv, a) + np.einsum("nij,nj->ni", mass, j)
        )
        djac = djac[:, rows, :]
    jac = jac[:, rows, :]
    if frame_id is None:
        force = np.zeros((n, 0))
        out = InverseDynamics(b[:, n_base:].copy(), force, b[:, :n_base].copy())
        if with_rate:
            out = InverseDynamics(out.tau, force, out.base_residual, db[:, n_base:].copy(), np.zeros((n, 0)))
        return out
    jb_t = np.swapaxes(jac[:, :, :n_base], 1, 2)  # (n, n_base, k): J_base^T
    ja = jac[:, :, n_base:]
    pinv = np.linalg.pinv(jb_t)  # (n, k, n_base): least squares, exact for a consistent motion
    lam = np.einsum("nkb,nb->nk", pinv, b[:, :n_base])
    residual = b[:, :n_base] - np.einsum("nbk,nk->nb", jb_t, lam)
    tau = b[:, n_base:] - np.einsum("nka,nk->na", ja, lam)
    if not with_rate:
        return InverseDynamics(tau, lam, residual)
    djb_t = np.swapaxes(djac[:, :, :n_base], 1, 2)
    dlam = np.einsum("nkb,nb->nk", pinv, db[:, :n_base] - np.einsum("nbk,nk->nb", djb_t, lam))
    dtau = db[:, n_base:] - np.einsum("nka,nk->na", djac[:, :, n_base:], lam) - np.einsum("nka,nk->na", ja, dlam)
    return InverseDynamics(tau, lam, residual, dtau, dlam)


@dataclass(frozen=True)
class Impact:
    """A plastic impact at a contact frame.

    Attributes
    ----------
    v_minus, v_plus : ndarray, shape (nv,)
        Generalized velocity just before and just after.
    impulse : ndarray, shape (k,)
        Impulse of the ground on the robot, N s (world axes of the contact).
    energy_loss : float
        Kinetic energy lost, J (>= 0 for a plastic impact).
    """

    v_minus: np.ndarray
    v_plus: np.ndarray
    impulse: np.ndarray
    energy_loss: float


def _kinetic(model, data, q, v) -> float:
    return float(pin.computeKineticEnergy(model, data, q, v))


def impact_map(model, data, q, v_minus, frame_id: int, axes=PLANAR_XZ) -> Impact:
    """Plastic impact: ``M (v+ - v-) = J^T Lambda`` with ``J v+ = 0`` (pin.impulseDynamics)."""
    q = np.asarray(q, dtype=float)
    v_minus = np.asarray(v_minus, dtype=float)
    jac = contact_jacobian(model, data, q, frame_id, axes)
    v_plus = np.array(pin.impulseDynamics(model, data, q, v_minus, jac, 0.0, 0.0))
    impulse = np.array(data.impulse_c).copy()
    loss = _kinetic(model, data, q, v_minus) - _kinetic(model, data, q, v_plus)
    return Impact(v_minus, v_plus, impulse, loss)


def inverse_impact_map(model, data, q, v_plus, impulse, frame_id: int, axes=PLANAR_XZ) -> Impact:
    """The pre-impact velocity whose plastic impact gives ``v_plus`` with ``impulse``.

    ``v- = v+ - M^-1 J^T Lambda``; requires ``J v+ = 0``.
    """
    q = np.asarray(q, dtype=float)
    v_plus = np.asarray(v_plus, dtype=float)
    impulse = np.asarray(impulse, dtype=float)
    jac = contact_jacobian(model, data, q, frame_id, axes)
    mass_matrix = pin.crba(model, data, q)
    v_minus = v_plus - np.linalg.solve(mass_matrix, jac.T @ impulse)
    loss = _kinetic(model, data, q, v_minus) - _kinetic(model, data, q, v_plus)
    return Impact(v_minus, v_plus, impulse, loss)


def com_state(model, data, q, v, a=None):
    """Centre of mass position, velocity (and acceleration), each shape (3,)."""
    if a is None:
        pin.centerOfMass(model, data, q, v)
        return data.com[0].copy(), data.vcom[0].copy()
    pin.centerOfMass(model, data, q, v, a)
    return data.com[0].copy(), data.vcom[0].copy(), data.acom[0].copy()
