"""Muscle arrangements as data: straight muscles between sites fixed on bodies, and force sharing.

A *site* is a point fixed in a body (the torso, a thigh or a shin), given in the frame of the
body's parent joint of the Pinocchio model; a *muscle* is the straight line between two sites,
push-pull (its tension T may have either sign) or tension-only (T >= 0); an *arrangement* is a
named tuple of muscles. Lengths, rates and the moment-arm matrix ``R = dx_m/dq`` (muscles x
joints) and its time derivative come from the model's planar kinematic chain
(:func:`biped_hill.model.joint_kinematics`, built from the Pinocchio model) with exact time
derivatives (jets), and positions alone (a forward simulation's right-hand side) from
Pinocchio's forward kinematics, not from per-joint closed forms: :class:`PathModel` is the one
implementation, for the paper's four muscles too (:mod:`biped_hill.muscle` keeps their
per-muscle view).

Three arrangements ship (see :data:`ARRANGEMENTS`):

``single``
    The paper's four push-pull muscles of MODEL.md section 3 (bone extensions B, D, P).
``antagonist``
    A tension-only extensor and flexor at each of the four joints (eight muscles).
``biarticular``
    The antagonist pairs plus, per leg, two tension-only muscles spanning hip and knee: one
    that extends the hip and flexes the knee (hamstrings), one that flexes the hip and extends
    the knee (rectus femoris): twelve muscles.

Force sharing maps the joint torques to tensions, ``tau = -R^T T`` (:func:`share_forces`), by a
rule chosen by name from the registry :data:`SHARING_RULES` (``exact``, the paper's muscles' default;
``min-tension2``; ``min-work``).

Muscle order of each arrangement, and the joint order of ``R``'s columns, are those of
:attr:`Arrangement.names` and :data:`JOINT_NAMES` (hip_1, knee_1, hip_2, knee_2).

The package, in the order the data flows: :mod:`~biped_hill.actuation.arrangements` (sites,
muscles, the shipped arrangements), :mod:`~biped_hill.actuation.paths` (path kinematics,
:class:`PathModel`), :mod:`~biped_hill.actuation.sharing` (:func:`share_forces`), with the
rules' solvers in :mod:`~biped_hill.actuation.min_tension2` and
:mod:`~biped_hill.actuation.min_work` and their batched linear algebra in
:mod:`~biped_hill.actuation.linalg`. Every name is importable from ``biped_hill.actuation``.
"""

from .arrangements import (
    ARRANGEMENTS,
    BODIES,
    JOINT_NAMES,
    Arrangement,
    Muscle,
    Site,
    SiteParams,
    antagonist,
    arrangement,
    biarticular,
    distinct_sites,
    inert_geometry_fields,
    single,
)
from .min_work import MAX_BASES
from .min_work import _min_work_bases as _min_work_bases  # noqa: F401 (tests check the two routes)
from .min_work import _min_work_highs as _min_work_highs  # noqa: F401
from .paths import PathKinematics, PathModel, path_kinematics, site_positions
from .sharing import (
    RESIDUAL_TOL,
    SHARING_RULES,
    ExactRule,
    Sharing,
    SharingRule,
    share_forces,
    sharing_rule,
    single_joint_tensions,
)
from .tendons import TENDON_RULES, joint_stiffness, tendon_stiffness, with_tendon_rule

__all__ = [
    "ARRANGEMENTS",
    "BODIES",
    "JOINT_NAMES",
    "MAX_BASES",
    "RESIDUAL_TOL",
    "SHARING_RULES",
    "TENDON_RULES",
    "Arrangement",
    "ExactRule",
    "Muscle",
    "PathKinematics",
    "PathModel",
    "Sharing",
    "SharingRule",
    "Site",
    "SiteParams",
    "antagonist",
    "arrangement",
    "biarticular",
    "distinct_sites",
    "inert_geometry_fields",
    "joint_stiffness",
    "path_kinematics",
    "share_forces",
    "sharing_rule",
    "single",
    "single_joint_tensions",
    "site_positions",
    "tendon_stiffness",
    "with_tendon_rule",
]
