"""Muscle arrangements as data: sites fixed on bodies, muscles between them, the shipped arrangements.

A *site* is a point fixed in a body (the torso, a thigh or a shin), given in the frame of the
body's parent joint of the Pinocchio model; a *muscle* is the straight line between two sites,
push-pull (its tension T may have either sign) or tension-only (T >= 0); an *arrangement* is a
named tuple of muscles. This module holds :class:`Site`, :class:`Muscle`, :class:`Arrangement`,
where the antagonist and bi-articular muscles attach (:class:`SiteParams`), the three
arrangements that ship (:data:`ARRANGEMENTS`, built by :func:`arrangement`) and
:func:`distinct_sites` (the site sets of a geometry batch). Their kinematics are in
:mod:`biped_hill.actuation.paths`, the force sharing in :mod:`biped_hill.actuation.sharing`.

Muscle order of each arrangement, and the joint order of the moment-arm matrix's columns, are
those of :attr:`Arrangement.names` and :data:`JOINT_NAMES` (hip_1, knee_1, hip_2, knee_2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..display import compact_repr
from ..errors import ParameterError
from ..model import Robot, robot_or_shipped
from ..params import Geometry, check_range

JOINT_NAMES = ("hip_1", "knee_1", "hip_2", "knee_2")
BODIES = {"torso": "base_z", "thigh_1": "hip_1", "shin_1": "knee_1", "thigh_2": "hip_2", "shin_2": "knee_2"}


@dataclass(frozen=True)
class Site:
    """A point fixed in a body.

    Attributes
    ----------
    body : str
        One of :data:`BODIES` (torso, thigh_1, shin_1, thigh_2, shin_2).
    x, z : float or ndarray (G,)
        Coordinates in the frame of the body's parent joint, m (arrays: one per geometry).
    """

    body: str
    x: float | np.ndarray
    z: float | np.ndarray

    def __post_init__(self):
        if self.body not in BODIES:
            raise ParameterError("body", self.body, f"must be one of {', '.join(BODIES)}")


@dataclass(frozen=True)
class Muscle:
    """A straight massless muscle from ``origin`` to ``insertion``.

    Attributes
    ----------
    name : str
    origin, insertion : Site
    tension_only : bool
        True: the muscle can only pull (T >= 0); False: push-pull.
    """

    name: str
    origin: Site
    insertion: Site
    tension_only: bool


@dataclass(frozen=True)
class Arrangement:
    """A named set of muscles, with what the gait layer needs to know of it as data.

    Attributes
    ----------
    name : str
    muscles : tuple of Muscle
    labels : tuple
        What reasons, figures and a sweep's ``muscle`` coordinate call the muscles ("muscle 1"):
        empty for the muscles' names; the paper's numbers 1..4 for ``single``.
    sharing : str
        The default sharing rule (:data:`~biped_hill.actuation.SHARING_RULES`).
    check_slack : bool
        Whether a tendon slack length that is not positive is a rule of the verdict of its own
        (:mod:`biped_hill.feasibility`); the paper's muscles leave it to the strict strain rule.
    levers : tuple of str
        Per muscle, the Geometry field that sets its lever (named when one geometry puts a
        muscle's extension exactly along its link); empty where none does.

    The mirror map of the stride, :attr:`mirror`, is the muscles' names' (their leg suffixes).
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    name: str
    muscles: tuple
    labels: tuple = ()
    sharing: str = "min-tension2"
    check_slack: bool = True
    levers: tuple = ()

    @property
    def mirror(self) -> tuple[int, ...]:
        """The mirror map of the two-step stride: after touch-down muscle i takes the role muscle
        ``mirror[i]`` had (the paper's 1 <-> 4, 2 <-> 3; leg 1's muscle <-> leg 2's of the same
        name), from the muscles' leg suffixes (:func:`leg_mirror`)."""
        return leg_mirror(self.names)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.muscles)

    @property
    def muscle_labels(self) -> tuple:
        """:attr:`labels`, or the names where there are none."""
        return self.labels or self.names

    @property
    def columns(self) -> tuple[str, ...]:
        """The muscles' names as data columns (a time series): a numbered label N is ``muscle_N``."""
        return tuple(x if isinstance(x, str) else f"muscle_{x}" for x in self.muscle_labels)

    @property
    def tension_only(self) -> np.ndarray:
        """(m,) bool."""
        return np.array([m.tension_only for m in self.muscles])

    def __len__(self) -> int:
        return len(self.muscles)

    def take(self, index) -> Arrangement:
        """The arrangement of the geometries ``index`` of one built for a geometry batch (site
        coordinates that are arrays indexed, floats kept)."""
        pick = lambda c: np.asarray(c)[index] if np.ndim(c) else c  # noqa: E731
        site = lambda st: Site(st.body, pick(st.x), pick(st.z))  # noqa: E731
        return replace(
            self, muscles=tuple(Muscle(m.name, site(m.origin), site(m.insertion), m.tension_only) for m in self.muscles)
        )


def leg_mirror(names) -> tuple[int, ...]:
    """The mirror map of muscles named by leg: the muscle whose name has leg 1's ``_1`` where this
    one has leg 2's ``_2`` (and back), e.g. hip_1_extensor <-> hip_2_extensor, hamstring_1 <->
    hamstring_2; a name of neither leg maps to itself."""
    names = list(names)

    def other(name: str) -> str:
        for a, b in (("_1", "_2"), ("_2", "_1")):
            if a in name:
                k = name.rindex(a)
                return name[:k] + b + name[k + len(a) :]
        return name

    try:
        return tuple(names.index(other(n)) for n in names)
    except ValueError as e:
        raise ParameterError("mirror", names, "a muscle of one leg has no counterpart on the other") from e


@dataclass(frozen=True)
class SiteParams:
    """Where the antagonist and bi-articular muscles attach (the bone extension L_ex of the
    :class:`~biped_hill.params.Geometry` is their lever length).

    Parameters
    ----------
    reach : float
        Distance of the proximal sites from the joint they span, m, in (0, 0.5]: on the thigh
        above the knee for the knee muscles, on the torso for the hip muscles. Default 0.25.
    knee_lever_angle : float
        The knee levers on the shin: the extensor's points along the shin's proximal
        continuation rotated anterior, the flexor's along the shin rotated posterior, by this
        angle, rad, in [0, pi/2). Default 30 deg: their moment arms keep one sign for knee
        flexions in (-30, 150) deg.
    hip_extensor_angle : float
        The hip extensor's torso site points down and backward at this angle from the downward
        vertical, rad, in (0, pi). Default 60 deg: extensor for thigh angles above -60 deg.
    hip_flexor_angle : float
        The hip flexor's torso site points down and forward at this angle from the downward
        vertical, rad, in (0, pi). Default 100 deg: flexor for thigh angles below 100 deg.
    """

    reach: float = 0.25
    knee_lever_angle: float = math.radians(30.0)
    hip_extensor_angle: float = math.radians(60.0)
    hip_flexor_angle: float = math.radians(100.0)

    def __post_init__(self):
        object.__setattr__(self, "reach", check_range("reach", self.reach, 0.0, 0.5, hi_open=False, unit="m"))
        object.__setattr__(
            self,
            "knee_lever_angle",
            check_range("knee_lever_angle", self.knee_lever_angle, 0.0, math.pi / 2, lo_open=False, unit="rad"),
        )
        for name in ("hip_extensor_angle", "hip_flexor_angle"):
            object.__setattr__(self, name, check_range(name, getattr(self, name), 0.0, math.pi, unit="rad"))


def _up(angle, length) -> tuple:
    """A vector of ``length`` at ``angle`` from the upward vertical, toward +x (in a body frame
    at the reference configuration q = 0, where every frame is aligned with the world)."""
    return length * np.sin(angle), length * np.cos(angle)


def _geometry_arrays(geometry) -> tuple:
    return (
        np.asarray(geometry.l_ex, dtype=float),
        np.pi - np.asarray(geometry.theta_ex_knee, dtype=float),
        np.pi - np.asarray(geometry.theta_ex_hip, dtype=float),
    )


def single(robot: Robot, geometry: Geometry, sites: SiteParams | None = None) -> Arrangement:
    """The paper's four push-pull single-joint muscles on bone extensions (MODEL.md section 3),
    numbered 1..4 as in the paper, shared exactly (T = -tau / R)."""
    l = robot.link_length
    le, dk, dh = _geometry_arrays(geometry)
    knee_tip = (-le * np.sin(dk), -l - le * np.cos(dk))  # K->B: the thigh's distal axis rotated back by delta_k
    hip_tip = (-le * np.sin(dh), -le * np.cos(dh))  # E->D: downward rotated back by delta_h
    return Arrangement(
        "single",
        (
            Muscle("knee_1", Site("shin_1", 0.0, -l), Site("thigh_1", *knee_tip), False),
            Muscle("hip_1", Site("thigh_1", 0.0, -l), Site("torso", *hip_tip), False),
            Muscle("hip_2", Site("torso", *hip_tip), Site("thigh_2", 0.0, -l), False),
            Muscle("knee_2", Site("thigh_2", *knee_tip), Site("shin_2", 0.0, -l), False),
        ),
        labels=(1, 2, 3, 4),
        sharing="exact",
        check_slack=False,
        levers=("theta_ex_knee", "theta_ex_hip", "theta_ex_hip", "theta_ex_knee"),
    )


def _antagonist_muscles(robot: Robot, geometry: Geometry, p: SiteParams, leg: int) -> tuple:
    l = robot.link_length
    le = np.asarray(geometry.l_ex, dtype=float)
    a = p.knee_lever_angle
    thigh, shin = f"thigh_{leg}", f"shin_{leg}"
    above_knee = (0.0, -l + p.reach)
    return (
        Muscle(
            f"hip_{leg}_extensor",
            Site("torso", *_up(math.pi + p.hip_extensor_angle, p.reach)),
            Site(thigh, *_up(math.pi, le)),
            True,
        ),
        Muscle(
            f"hip_{leg}_flexor",
            Site("torso", *_up(math.pi - p.hip_flexor_angle, p.reach)),
            Site(thigh, *_up(math.pi, le)),
            True,
        ),
        Muscle(f"knee_{leg}_extensor", Site(thigh, *above_knee), Site(shin, *_up(a, le)), True),
        Muscle(f"knee_{leg}_flexor", Site(thigh, *above_knee), Site(shin, *_up(math.pi + a, le)), True),
    )


def antagonist(robot: Robot, geometry: Geometry, sites: SiteParams | None = None) -> Arrangement:
    """A tension-only extensor and flexor at each joint (eight muscles)."""
    p = sites or SiteParams()
    return Arrangement(
        "antagonist", _antagonist_muscles(robot, geometry, p, 1) + _antagonist_muscles(robot, geometry, p, 2)
    )


def biarticular(robot: Robot, geometry: Geometry, sites: SiteParams | None = None) -> Arrangement:
    """The antagonist pairs plus, per leg, a hip-extensor/knee-flexor and a hip-flexor/knee-extensor
    spanning both joints (twelve muscles)."""
    p = sites or SiteParams()
    le = np.asarray(geometry.l_ex, dtype=float)
    a = p.knee_lever_angle
    muscles = []
    for leg in (1, 2):
        shin = f"shin_{leg}"
        muscles += _antagonist_muscles(robot, geometry, p, leg)
        muscles += [
            Muscle(
                f"hamstring_{leg}",
                Site("torso", *_up(math.pi + p.hip_extensor_angle, p.reach)),
                Site(shin, *_up(math.pi + a, le)),
                True,
            ),
            Muscle(
                f"rectus_{leg}",
                Site("torso", *_up(math.pi - p.hip_flexor_angle, p.reach)),
                Site(shin, *_up(a, le)),
                True,
            ),
        ]
    return Arrangement("biarticular", tuple(muscles))


ARRANGEMENTS = {"single": single, "antagonist": antagonist, "biarticular": biarticular}


def arrangement(
    name: str, geometry: Geometry | None = None, sites: SiteParams | None = None, *, robot: Robot | None = None
):
    """The arrangement called ``name`` for a geometry (a Geometry or a GeometryBatch) on ``robot``
    (default: the shipped biped5)."""
    robot = robot_or_shipped(robot)
    if not isinstance(name, str) or name not in ARRANGEMENTS:
        raise ParameterError("arrangement", name, f"must be one of {', '.join(ARRANGEMENTS)}")
    geometry = Geometry() if geometry is None else geometry
    if not all(hasattr(geometry, a) for a in ("l_ex", "theta_ex_knee", "theta_ex_hip")):
        raise ParameterError("geometry", geometry, "must be a Geometry or a GeometryBatch")
    if sites is not None and not isinstance(sites, SiteParams):
        raise ParameterError("sites", sites, "must be a SiteParams")
    return ARRANGEMENTS[name](robot, geometry, sites)


def distinct_sites(arr: Arrangement) -> tuple[Arrangement, np.ndarray | None]:
    """The distinct site sets of an arrangement built for a geometry batch, and per geometry the
    index of its set (None for an arrangement of one geometry). Sites that do not depend on some
    geometry parameter (the antagonist and bi-articular sites do not depend on the extension
    angles) make many geometries share one set, whose kinematics and sharing are then computed
    once."""
    coords = [
        np.asarray(c, dtype=float) for mu in arr.muscles for st in (mu.origin, mu.insertion) for c in (st.x, st.z)
    ]
    shape = np.broadcast_shapes(*(c.shape for c in coords))
    if not shape:
        return arr, None
    table = np.stack([np.broadcast_to(c, shape) for c in coords], axis=-1)  # (G, coordinates)
    _, first, inverse = np.unique(table, axis=0, return_index=True, return_inverse=True)
    return arr.take(first), inverse.ravel()


GEOMETRY_FIELDS = ("l_ex", "theta_ex_knee", "theta_ex_hip")
_PROBES = (0.9, 0.8)  # each field scaled by these (two probes: a site that moves cannot stay put at both)


def _site_table(arr: Arrangement) -> np.ndarray:
    return np.array([float(c) for mu in arr.muscles for st in (mu.origin, mu.insertion) for c in (st.x, st.z)])


def inert_geometry_fields(
    name: str, robot: Robot, geometry: Geometry | None = None, sites: SiteParams | None = None
) -> tuple[str, ...]:
    """The Geometry fields (of :data:`GEOMETRY_FIELDS`) that move no site of the arrangement
    ``name``: its sites built at ``geometry`` (default Geometry()) and at the field scaled by
    each of two probes are equal, bit for bit. The antagonist and bi-articular arrangements'
    sites do not depend on the extension angles (theta_ex_knee, theta_ex_hip), so a sweep or a
    search along them counts one gait many times; the paper's four muscles move with every field.
    """
    geometry = Geometry() if geometry is None else geometry
    base = _site_table(arrangement(name, geometry, sites, robot=robot))
    out = []
    for f in GEOMETRY_FIELDS:
        probes = [replace(geometry, **{f: s * getattr(geometry, f)}) for s in _PROBES]
        if all(np.array_equal(_site_table(arrangement(name, g, sites, robot=robot)), base) for g in probes):
            out.append(f)
    return tuple(out)
