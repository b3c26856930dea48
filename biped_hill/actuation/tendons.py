"""Tendon rules: each muscle's series stiffness k2 of an arrangement, chosen by name.

Table 1 gives every muscle one tendon stiffness (k2 = 3e4 N/m). A muscle of moment arm r
(m/rad) and tendon stiffness k2 gives its joint the rotational stiffness k2 r^2 (N m/rad); with
Table 1's k2 for every arrangement, a muscle of a smaller moment arm (the antagonist knee
extensor's 0.098 m against the paper's knee muscle's 0.148 m) makes a softer joint, stretches
its tendon more under the larger tension it needs, and the arrangements are not compared like
for like. The rule ``equal-joint-stiffness`` gives each muscle the k2 that makes the joint
rotational stiffness the paper's four muscles give (``single``, with the HillParams' k2) at a
reference posture:

    K_j = sum_i k2_i^S (R^S_ij)^2                   (the single arrangement, joint j)
    k2_i = sum_j R_ij^2 K_j / |R_i|^4               (muscle i of the arrangement)

so that a single-joint muscle has k2_i R_ij^2 = K_j exactly, and a bi-articular muscle the
R^2-weighted mean of the joints it spans (k2_i |R_i|^2 = sum_j w_ij K_j, w_ij = R_ij^2 / |R_i|^2).
The single arrangement keeps its own k2 (the rule is the identity there). The reference posture
is the planned step's first instant (the touch-down), where the slack rules also put theirs.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ParameterError
from .arrangements import arrangement
from .paths import path_kinematics

TENDON_RULES = {
    "table1": "every muscle the HillParams' k2 (Table 1: 3e4 N/m)",
    "equal-joint-stiffness": "each muscle the k2 that gives its joints the paper's four muscles' rotational "
    "stiffness k2 r^2 at the step's touch-down posture (a bi-articular muscle: the r^2-weighted mean of its joints')",
}


def check_tendon_rule(name) -> str:
    """Return a tendon rule's name, or raise ParameterError naming the choices."""
    if not isinstance(name, str) or name not in TENDON_RULES:
        raise ParameterError("tendon", name, f"must be one of {', '.join(TENDON_RULES)}")
    return name


def moment_arms(robot, name: str, geometry, q: np.ndarray) -> np.ndarray:
    """R = dx_m/dq of arrangement ``name`` at one configuration ``q`` (nq,), (m, 4) m/rad."""
    q = np.asarray(q, dtype=float)[None]
    kin = path_kinematics(robot, arrangement(name, geometry, robot=robot), q, np.zeros_like(q), np.zeros_like(q))
    return np.asarray(kin.moment_arm)[0]


def joint_stiffness(robot, geometry, q: np.ndarray, k2) -> np.ndarray:
    """The joints' rotational stiffness of the paper's four muscles, K_j = sum_i k2_i R_ij^2,
    (4,) N m/rad (hip_1, knee_1, hip_2, knee_2), at configuration ``q`` with tendon stiffness
    ``k2`` (one number or one per muscle, N/m)."""
    R = moment_arms(robot, "single", geometry, q)
    k2 = np.broadcast_to(np.asarray(k2, dtype=float), (R.shape[0],))
    return np.einsum("i,ij->j", k2, R**2)


def tendon_stiffness(rule: str, robot, name: str, geometry, q: np.ndarray, hill) -> np.ndarray:
    """Each muscle's k2 of arrangement ``name`` under the tendon rule ``rule`` (:data:`TENDON_RULES`),
    (m,) N/m; ``hill.k2`` is the reference: the paper's four muscles' k2 (one number or four) for
    ``equal-joint-stiffness``, every muscle's for ``table1``."""
    check_tendon_rule(rule)
    arr = arrangement(name, geometry, robot=robot)
    if rule == "table1" or name == "single":
        return hill.arrays(len(arr))["k2"]
    ref = np.asarray(hill.k2, dtype=float)  # the paper's four muscles' k2: one number or four
    if ref.ndim and ref.shape != (4,):
        raise ParameterError("k2", hill.k2, "the reference of equal-joint-stiffness: one number or four (muscles 1..4)")
    K = joint_stiffness(robot, geometry, q, ref)
    R = moment_arms(robot, name, geometry, q)
    norm2 = np.sum(R**2, axis=1)
    if np.any(norm2 <= 0.0):
        bad = arr.names[int(np.argmin(norm2))]
        raise ParameterError("tendon", rule, f"muscle {bad} has no moment arm at the reference posture")
    return (R**2 @ K) / norm2**2


def with_tendon_rule(rule: str, *, robot, planned, geometry, hill, arrangement_name: str = "single"):
    """``hill`` with each muscle's k2 by ``rule`` at the planned step's touch-down posture (the
    HillParams of the arrangement's muscles; ``hill`` itself under ``table1`` and for the
    paper's four muscles, where every rule is the identity)."""
    if check_tendon_rule(rule) == "table1" or arrangement_name == "single":
        return hill
    q0 = planned.plan.stance.q[0]
    k2 = tendon_stiffness(rule, robot, arrangement_name, geometry, q0, hill)
    return replace(hill, k2=tuple(float(k) for k in k2))
