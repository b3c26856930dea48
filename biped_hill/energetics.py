"""Energetics and the scalar summary of a gait.

COT = W / (M g L) with L the template step length and M the total mass. Muscle-end work
``W_F = sum_i int |T_i dx_m,i/dt| dt`` and contractile work
``W_Fh = sum_i int |F_h,i dx_a,i/dt| dt``, each integrated per phase (stance, flight) so
that jumps at take-off carry no work. The joint-level work ``sum_j int |tau_j qd_j| dt``
equals W_F exactly because each muscle spans one joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import N_BASE
from .quadrature import absolute_work


def muscle_work(t: np.ndarray, force: np.ndarray, rate: np.ndarray) -> np.ndarray:
    """Absolute work of each muscle over one phase, shape (..., 4), J.

    Parameters
    ----------
    t : (n,) s;  force : (..., n, 4) N;  rate : (..., n, 4) m/s (time on the second-last axis).
    """
    return absolute_work(t, force * rate, axis=-2)


def joint_work(t: np.ndarray, tau: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Absolute work of each joint torque over one phase, shape (4,), J.

    ``tau`` (n, 4) joint torques; ``v`` (n, 6) generalized velocities.
    """
    return absolute_work(t, tau * v[:, N_BASE:])


def cost_of_transport(work, mass: float, g: float, step_length: float):
    """W / (M g L), dimensionless: a float for a scalar work, an array for an array of works (J)."""
    cot = np.asarray(work, dtype=float) / (mass * g * step_length)
    return float(cot) if cot.ndim == 0 else cot


def signed_peak(*arrays: np.ndarray) -> np.ndarray:
    """Per column, the value of largest magnitude over the time axis (second-last) of all
    arrays together: (..., n, k) -> (..., k). NaN only if a column is all NaN."""
    x = np.concatenate(arrays, axis=-2)
    mag = np.where(np.isnan(x), -np.inf, np.abs(x))
    idx = np.argmax(mag, axis=-2)
    return np.take_along_axis(x, idx[..., None, :], axis=-2)[..., 0, :]


def moment_arm_matrix_fails(moment_arms: np.ndarray) -> np.ndarray:
    """Per muscle and joint, whether the moment arm on a joint the muscle spans (nonzero somewhere)
    changes sign or vanishes over the step: (..., n, m, k) -> (..., m, k) bool. The geometric rule
    of any arrangement (:func:`moment_arm_fails` is the paper's one-joint-per-muscle case)."""
    m = moment_arms
    spans = np.any(m != 0.0, axis=-3)
    return spans & ~(np.all(m > 0.0, axis=-3) | np.all(m < 0.0, axis=-3))


def moment_arm_fails(moment_arms: np.ndarray) -> np.ndarray:
    """Per muscle, whether its moment arm changes sign or vanishes over the step:
    (..., n, 4) -> (..., 4) bool. This is the geometric infeasibility rule."""
    m = moment_arms
    return np.any(m == 0.0, axis=-2) | (np.any(m > 0.0, axis=-2) & np.any(m < 0.0, axis=-2))


@dataclass(frozen=True)
class Summary:
    """The scalar results of one gait (SI units; times from the start of the step).

    Attributes
    ----------
    cot_pmb, cot_f, cot_fh, cot_joint : float
        Template, muscle-end, contractile-element and joint-level costs of transport.
    work_f, work_fh, work_joint : float
        The corresponding absolute works, J.
    f_max : float
        max over muscles and time of |T|, N.
    peak_tension, peak_fh : tuple of 4 float
        Each muscle's signed T and F_h of largest magnitude, N (tension positive).
    t_stance, t_flight, step_length : float
        s, s, m (template).
    min_swing_toe_height, min_swing_toe_height_time, min_flight_toe1_height : float
        m, s, m.
    min_grf_z : float
        Lowest vertical ground reaction in stance, N.
    max_friction_ratio : float
        max |GRF_x| / GRF_z over stance (inf if GRF_z <= 0 somewhere).
    takeoff_grf, touchdown_grf : tuple of 2 float
        Ground reaction (x, z) at the last and first stance sample, N.
    touchdown_hip_error, touchdown_toe_error : tuple of 2 float
        Flight end minus the next step's planned hip and toe, m.
    touchdown_impulse : tuple of 2 float
        Ground impulse the planned touch-down needs, N s.
    impact_energy_loss : float
        Kinetic energy lost at the planned touch-down, J.
    max_flight_base_residual : float
        Largest unbalanced base force in flight, N (zero for a ballistic hip).
    feasible : bool
    infeasible_reasons : tuple of str
    min_stance_swing_toe_height : float
        Lowest height of leg 2's toe in stance, m: the clearance bound (the whole-step
        minimum includes the flight, which ends with the toe on the ground at touch-down).
    """

    cot_pmb: float
    cot_f: float
    cot_fh: float
    cot_joint: float
    work_f: float
    work_fh: float
    work_joint: float
    f_max: float
    peak_tension: tuple
    peak_fh: tuple
    t_stance: float
    t_flight: float
    step_length: float
    min_swing_toe_height: float
    min_swing_toe_height_time: float
    min_flight_toe1_height: float
    min_grf_z: float
    max_friction_ratio: float
    takeoff_grf: tuple
    touchdown_grf: tuple
    touchdown_hip_error: tuple
    touchdown_toe_error: tuple
    touchdown_impulse: tuple
    impact_energy_loss: float
    max_flight_base_residual: float
    feasible: bool
    infeasible_reasons: tuple
    min_stance_swing_toe_height: float


GRF_TOL = 1e-9  # N: a vertical ground reaction above -GRF_TOL is zero to rounding (e.g. at touch-down)


def grf_negative(grf_z: np.ndarray) -> np.ndarray:
    """Where the vertical ground reaction is negative beyond rounding (the toe would lift off)."""
    return np.asarray(grf_z) < -GRF_TOL


LOADED = 1e-6  # fraction of body weight below which the stance toe counts as unloaded


def friction_ratio(grf: np.ndarray, weight: float) -> np.ndarray:
    """|GRF_x| / GRF_z per stance sample, shape (n,).

    At an unloaded instant (GRF_z <= LOADED x weight, e.g. the impact-free touch-down of
    the COM-anchored plan, where both components are zero to rounding) the ratio is
    undefined and given as 0 when GRF_x is unloaded too; a sideways force on an unloaded or
    pulling toe gives inf.
    """
    fx, fz = np.abs(grf[:, 0]), grf[:, 1]
    unloaded = fz <= LOADED * weight
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(unloaded, np.where(fx <= LOADED * weight, 0.0, np.inf), fx / fz)
    return ratio


SLACK_MAX = 10.0  # m: a tendon slack length beyond this (either sign) is no muscle of a biped


def unphysical(x_b0: np.ndarray, *results: np.ndarray) -> np.ndarray:
    """Gaits whose numbers are meaningless: a non-finite result or a tendon slack beyond SLACK_MAX.

    Parameters
    ----------
    x_b0 : ndarray, shape (..., 4)
        Tendon slack lengths, m.
    results : ndarrays, shape (...)
        F_max, COT_F, COT_Fh (any results that must be finite).

    Returns
    -------
    ndarray of bool, shape (...)
    """
    bad = ~np.all(np.abs(np.asarray(x_b0)) <= SLACK_MAX, axis=-1)
    for r in results:
        bad = bad | ~np.isfinite(r)
    return bad


UNPHYSICAL_REASON = f"a result is not finite or a tendon slack length exceeds {SLACK_MAX:g} m (soft tendon k2)"


def infeasibility(t: np.ndarray, moment_arms: np.ndarray, t_stance: np.ndarray, grf_z: np.ndarray) -> list[str]:
    """The reasons a gait is infeasible; these two rules are the only ones.

    Parameters
    ----------
    t : (n,) sample times of the whole step (stance then flight), s.
    moment_arms : (n, 4) moment arms over the whole step, m/rad.
    t_stance : (n_s,) stance sample times, s.
    grf_z : (n_s,) vertical ground reaction in stance, N.
    """
    reasons = []
    fails = moment_arm_fails(moment_arms)
    for i in np.nonzero(fails)[0]:
        m = moment_arms[:, i]
        k = int(np.argmin(np.abs(m)))
        reasons.append(
            f"muscle {i + 1}: moment arm changes sign or vanishes "
            f"(|dx_m/dq| = {abs(m[k]):.3g} m/rad at t = {t[k]:.4f} s)"
        )
    if np.any(grf_negative(grf_z)):
        k = int(np.argmin(grf_z))
        reasons.append(
            f"stance vertical ground reaction negative ({grf_z[k]:.6g} N at t = {t_stance[k]:.4f} s): "
            "the toe would lift off"
        )
    return reasons


GROUND_TOL = 1e-9  # m: a toe above -GROUND_TOL is on or above the ground to rounding
IMPULSE_TOL = 1e-9  # N s: a vertical touch-down impulse above -IMPULSE_TOL does not pull


def strict_plan_reasons(
    rules,
    swing_toe_heights: np.ndarray,
    step_times: np.ndarray,
    flight_toe1_heights: np.ndarray,
    flight_times: np.ndarray,
    touchdown_impulse: np.ndarray,
    friction: np.ndarray,
    stance_times: np.ndarray,
) -> list[str]:
    """The strict rules that depend on the plan only (empty unless ``rules.strict``).

    Parameters
    ----------
    rules : FeasibilityRules
    swing_toe_heights : (2 n,) leg 2's toe height at the stance then flight samples, m; the
        last sample is the planned touch-down, its contact.
    step_times : (2 n,) their times, s.
    flight_toe1_heights : (n,) leg 1's toe height in flight, m; the first sample is the take-off.
    flight_times : (n,) s.
    touchdown_impulse : (2,) planned ground impulse (x, z), N s.
    friction : (n_s,) |GRF_x| / GRF_z per stance sample.
    stance_times : (n_s,) s.
    """
    if not rules.strict:
        return []
    reasons = []
    for heights, times, who in (
        (swing_toe_heights[:-1], step_times[:-1], "swing toe (leg 2) before the planned touch-down"),
        (flight_toe1_heights[1:], flight_times[1:], "stance toe (leg 1) after take-off"),
    ):
        k = int(np.argmin(heights))
        if heights[k] < -GROUND_TOL:
            reasons.append(f"{who} below the ground ({heights[k]:.4g} m at t = {times[k]:.4f} s)")
    if touchdown_impulse[1] < -IMPULSE_TOL:
        reasons.append(f"touch-down impulse pulls (Lambda_z = {touchdown_impulse[1]:.4g} N s < 0)")
    k = int(np.argmax(friction))
    if friction[k] > rules.mu:
        reasons.append(f"friction ratio {friction[k]:.4g} > mu = {rules.mu:g} (at t = {stance_times[k]:.4f} s)")
    return reasons


def strain_exceeds(rules, strain: np.ndarray) -> np.ndarray:
    """Per muscle, whether the tendon strain (..., n, 4) exceeds ``rules.max_strain`` or is
    undefined (a slack length that is not positive): (..., 4) bool; all False unless strict."""
    bad = np.any(np.isnan(strain) | (strain > rules.max_strain), axis=-2)
    return bad & bool(rules.strict)


def strain_reasons(rules, strain: np.ndarray, times: np.ndarray) -> list[str]:
    """The tendon-strain rule, one reason per muscle (empty unless ``rules.strict``).

    ``strain`` (n, 4) over the step, ``times`` (n,) s.
    """
    reasons = []
    for i in np.nonzero(strain_exceeds(rules, strain))[0]:
        col = strain[:, i]
        if np.any(np.isnan(col)):
            reasons.append(f"muscle {i + 1}: tendon slack length not positive (no strain is defined)")
            continue
        k = int(np.argmax(col))
        reasons.append(f"muscle {i + 1}: tendon strain {col[k]:.4g} > {rules.max_strain:g} (at t = {times[k]:.4f} s)")
    return reasons
