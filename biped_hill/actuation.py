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

Force sharing maps the joint torques to tensions, ``tau = -R^T T`` (:func:`share_forces`).

Muscle order of each arrangement, and the joint order of ``R``'s columns, are those of
:attr:`Arrangement.names` and :data:`JOINT_NAMES` (hip_1, knee_1, hip_2, knee_2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import jets
from .errors import ParameterError
from .model import Robot, joint_kinematics
from .params import Geometry, check_range

JOINT_NAMES = ("hip_1", "knee_1", "hip_2", "knee_2")
BODIES = {"torso": "base_z", "thigh_1": "hip_1", "shin_1": "knee_1", "thigh_2": "hip_2", "shin_2": "knee_2"}
SHARING_RULES = ("min-tension2", "min-work")


# ---------------------------------------------------------------------------- data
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
    """A named set of muscles."""

    name: str
    muscles: tuple

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.muscles)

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
        return Arrangement(
            self.name, tuple(Muscle(m.name, site(m.origin), site(m.insertion), m.tension_only) for m in self.muscles)
        )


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
    """The paper's four push-pull single-joint muscles on bone extensions (MODEL.md section 3)."""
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


def arrangement(name: str, robot: Robot, geometry: Geometry | None = None, sites: SiteParams | None = None):
    """The arrangement called ``name`` for a geometry (a Geometry or a GeometryBatch)."""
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


# ---------------------------------------------------------------------------- kinematics
@dataclass(frozen=True)
class PathKinematics:
    """Muscle lengths and moment arms along a phase (m muscles, k joints).

    Attributes
    ----------
    x_m, dx_m, ddx_m : ndarray (..., n, m)
        Length (m), its rate (m/s) and second derivative (m/s^2).
    moment_arm : ndarray (..., n, m, k)
        R = dx_m/dq over the joint coordinates (hip_1, knee_1, hip_2, knee_2), m/rad.
    dmoment_arm : ndarray (..., n, m, k)
        dR/dt, m/(rad s).
    """

    x_m: np.ndarray
    dx_m: np.ndarray
    ddx_m: np.ndarray
    moment_arm: np.ndarray
    dmoment_arm: np.ndarray


def _ancestors(robot: Robot, body: str) -> frozenset:
    """Joint indices from the body's parent joint up to the root."""
    out, j = set(), robot.model.getJointId(BODIES[body])
    while j > 0:
        out.add(j)
        j = robot.model.parents[j]
    return frozenset(out)


class PathModel:
    """An arrangement compiled for fast evaluation, built once; :meth:`kinematics` and
    :meth:`geometry` then cost a handful of array operations over all muscles, samples and
    geometries together.

    The bodies' motion (origin and angle of each body's joint frame with their time derivatives)
    depends on the plan only and comes from :func:`biped_hill.model.joint_kinematics` once per call,
    not once per site or geometry. Each muscle is evaluated once per distinct pair of its own sites
    over a geometry batch (a knee muscle of the paper depends on L_ex and theta_ex_knee only), as
    one row of a (samples, rows) array; the rows are then spread to (geometries, samples,
    muscles). A muscle's end moves with ``d(end)/dq_j = sign_j perp(end - joint_j)`` for each
    revolute joint above it; a joint above both ends moves the muscle rigidly and has no moment
    arm (exactly zero, not a rounding residue).

    Parameters
    ----------
    robot : Robot
    arr : Arrangement
        Site coordinates may be floats or arrays (G,) (a geometry batch).
    """

    def __init__(self, robot: Robot, arr: Arrangement):
        self.robot, self.arrangement = robot, arr
        model, chain = robot.model, robot.chain
        self._body_joint = [model.getJointId(BODIES[b]) for b in BODIES]
        index = {b: i for i, b in enumerate(BODIES)}
        coords = [
            np.asarray(c, dtype=float) for mu in arr.muscles for st in (mu.origin, mu.insertion) for c in (st.x, st.z)
        ]
        self.batch = np.broadcast_shapes(*(c.shape for c in coords))  # () or (G,)
        n_geo = self.batch[0] if self.batch else 1
        joints = [model.getJointId(n) for n in JOINT_NAMES]
        body_of_joint = {jid: i for i, jid in enumerate(self._body_joint)}
        rows, row_of = [], np.zeros((n_geo, len(arr)), dtype=int)  # rows: (muscle, coordinates (4,))
        pairs, pair_rows = [], []  # muscle-level (muscle, joint column); per row: (row, coef, end, joint body)
        for i, mu in enumerate(arr.muscles):
            table = np.stack(
                [
                    np.broadcast_to(np.asarray(c, dtype=float), (n_geo,))
                    for c in (mu.origin.x, mu.origin.z, mu.insertion.x, mu.insertion.z)
                ],
                axis=-1,
            )
            distinct, inverse = np.unique(table, axis=0, return_inverse=True)
            row_of[:, i] = len(rows) + inverse.ravel()
            rows += [(i, d) for d in distinct]
            up = [_ancestors(robot, st.body) for st in (mu.origin, mu.insertion)]
            for c, j in enumerate(joints):
                for e, sgn in ((0, -1.0), (1, 1.0)):
                    if j in up[e] and j not in up[1 - e]:
                        pairs.append((i, c))
                        pair_rows.append((sgn * chain.sign[j], e, body_of_joint[j]))
        self._row_body = np.array(
            [[index[arr.muscles[i].origin.body], index[arr.muscles[i].insertion.body]] for i, _ in rows], dtype=int
        ).reshape(-1, 2)
        xz = np.array([d for _, d in rows]).reshape(-1, 4)  # (rows, 4): origin x, z, insertion x, z
        self._row_site = xz[:, [0, 2]] + 1j * xz[:, [1, 3]]  # (rows, 2 ends): x + i z in the body's frame
        self._row_of = row_of if self.batch else row_of[0]  # (G, m) or (m,)
        self._pairs = np.array(pairs, dtype=int).reshape(-1, 2)  # (P, 2): (muscle, joint column) spanned
        # the pairs of every row: each muscle's pairs repeated over its rows
        row_muscle = np.array([i for i, _ in rows], dtype=int)
        pr = [(r, p) for r in range(len(rows)) for p in range(len(pairs)) if pairs[p][0] == row_muscle[r]]
        self._pr_row = np.array([r for r, _ in pr], dtype=int)
        self._pr_coef = np.array([pair_rows[p][0] for _, p in pr])
        self._pr_end = np.array([pair_rows[p][1] for _, p in pr], dtype=int)
        self._pr_joint = np.array([pair_rows[p][2] for _, p in pr], dtype=int)
        lookup = {(r, p): k for k, (r, p) in enumerate(pr)}
        pair_of = np.array(
            [[lookup[(row_of[g, i], p)] for p, (i, _) in enumerate(pairs)] for g in range(n_geo)], dtype=int
        )
        self._pair_of = (pair_of if self.batch else pair_of[0]).reshape(
            row_of.shape[: 1 if self.batch else 0] + (len(pairs),)
        )
        self.spans = np.zeros((len(arr), len(joints)), dtype=bool)
        self.spans[self._pairs[:, 0], self._pairs[:, 1]] = True

    @property
    def pairs(self) -> np.ndarray:
        """(P, 2) int: the (muscle, joint column) pairs with a moment arm, muscle by muscle."""
        return self._pairs

    def _bodies(self, q, v=None, a=None) -> tuple:
        """Origin ``x + i z`` and orientation ``cos + i sin`` of each body's frame: two complex arrays
        (order + 1, n, bodies) (a point b = bx + i bz fixed in a body is at origin + b orientation).
        Positions only (``v`` None): Pinocchio's forward kinematics, sample by sample (what a
        right-hand side needs, one configuration at a time); with rates: the planar chain's jets."""
        if v is None:
            import pinocchio as pin

            model, data = self.robot.model, self.robot.data
            t, r = [], []
            for qk in q:
                pin.forwardKinematics(model, data, qk)
                frames = [data.oMi[j] for j in self._body_joint]
                t.append(np.array([f.translation for f in frames]))  # copies: data changes with the next sample
                r.append(np.array([f.rotation[:, 0] for f in frames]))
            t, r = np.array(t), np.array(r)  # (n, bodies, 3)
            return (t[..., 0] + 1j * t[..., 2])[None], (r[..., 0] + 1j * r[..., 2])[None]
        derivs = [q] + [x for x in (v, a) if x is not None]
        pos, _, trig = joint_kinematics(self.robot.chain, jets.Jet(np.stack(derivs)))
        n_out = (len(derivs), q.shape[0])

        def arr(x):
            if isinstance(x, jets.Jet):
                return np.broadcast_to(x.d, n_out)
            out = np.zeros(n_out)
            out[0] = x
            return out

        def plane(pair):
            return arr(pair[0]) + 1j * arr(pair[1])

        return (
            np.stack([plane(pos[j]) for j in self._body_joint], axis=-1),
            np.stack([plane(trig[j][::-1]) for j in self._body_joint], axis=-1),
        )

    def _ends(self, bodies) -> np.ndarray:
        """World ``x + i z`` of the origin and the insertion of every row with derivatives, complex
        (order + 1, n, 2 rows): origins, then insertions (each derivative is linear in the site)."""
        pos, rot = bodies
        index = np.concatenate([self._row_body[:, 0], self._row_body[:, 1]])
        site = np.concatenate([self._row_site[:, 0], self._row_site[:, 1]])
        return pos.take(index, axis=-1) + site * rot.take(index, axis=-1)

    def _spread(self, rows: np.ndarray, index: np.ndarray) -> np.ndarray:
        """Row values (n, rows) spread to (..., n, m or P) by ``index`` ((G, m or P) or (m or P,))."""
        if not self.batch:
            return rows.take(index, axis=-1)
        return np.ascontiguousarray(np.moveaxis(rows.take(index, axis=-1), 0, -2))  # (G, n, .)

    def _pair_arms(self, bodies, ends, u, order: int) -> list:
        """R = dx_m/dq (and dR/dt for order 1) on the rows' spanned pairs, spread to (..., n, P):
        R = coef u . perp(end - joint) = coef Im(u conj(end - joint)) with u the unit vector
        origin -> insertion (complex, (order + 1, n, rows))."""
        rows = len(self._row_site)
        end = ends[: order + 1].take(self._pr_row + rows * self._pr_end, axis=-1)
        r = end - bodies[0][: order + 1].take(self._pr_joint, axis=-1)  # (o + 1, n, row pairs)
        a = u.take(self._pr_row, axis=-1)
        out = [self._pr_coef * (a[0] * r[0].conj()).imag]
        if order:
            out.append(self._pr_coef * (a[1] * r[0].conj() + a[0] * r[1].conj()).imag)
        return [self._spread(x, self._pair_of) for x in out]

    def _matrix(self, pairs: np.ndarray) -> np.ndarray:
        """Pair values (..., P) scattered into the moment-arm layout (..., m, 4), zeros elsewhere."""
        r = np.zeros(pairs.shape[:-1] + (len(self.arrangement), len(JOINT_NAMES)))
        r[..., self._pairs[:, 0], self._pairs[:, 1]] = pairs
        return r

    def pair_kinematics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> PathKinematics:
        """:meth:`kinematics` with the moment arms and their rates on the spanned (muscle, joint)
        pairs only, (..., n, P) in the order of :attr:`pairs`: for the paper's arrangement, one
        moment arm per muscle."""
        bodies = self._bodies(np.asarray(q, float), np.asarray(v, float), np.asarray(a, float))
        ends = self._ends(bodies)
        rows = len(self._row_site)
        e = ends[..., rows:] - ends[..., :rows]  # insertion - origin, (3, n, rows)
        length = np.abs(e[0])
        rate = (e[0].conj() * e[1]).real / length
        accel = (e[1].real ** 2 + e[1].imag ** 2 + (e[0].conj() * e[2]).real - rate * rate) / length
        u = e[0] / length
        arm, darm = self._pair_arms(bodies, ends, np.stack([u, (e[1] - u * rate) / length]), 1)
        x_m, dx_m, ddx_m = (self._spread(x, self._row_of) for x in (length, rate, accel))
        return PathKinematics(x_m, dx_m, ddx_m, arm, darm)

    def kinematics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> PathKinematics:
        """Lengths, rates and the moment-arm matrix with its rate; see :func:`path_kinematics`."""
        kin = self.pair_kinematics(q, v, a)
        return PathKinematics(kin.x_m, kin.dx_m, kin.ddx_m, self._matrix(kin.moment_arm), self._matrix(kin.dmoment_arm))

    def geometry(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lengths (..., n, m) and moment arms (..., n, m, 4) at configurations q (n, 6), positions
        only (no time derivatives): what a forward simulation's right-hand side needs."""
        bodies = self._bodies(np.atleast_2d(np.asarray(q, float)))
        ends = self._ends(bodies)
        rows = len(self._row_site)
        e = ends[0, :, rows:] - ends[0, :, :rows]
        length = np.abs(e)
        (arm,) = self._pair_arms(bodies, ends, (e / length)[None], 0)
        return self._spread(length, self._row_of), self._matrix(arm)

    def sites(self, q: np.ndarray) -> np.ndarray:
        """World (x, z) of both sites of every muscle, (..., n, m, 2 ends, 2), m."""
        w = self._ends(self._bodies(np.atleast_2d(np.asarray(q, float))))[0]  # (n, 2 rows)
        rows = len(self._row_site)
        xz = [
            np.stack([self._spread(p.real, self._row_of), self._spread(p.imag, self._row_of)], axis=-1)
            for p in (w[:, :rows], w[:, rows:])
        ]
        return np.stack(xz, axis=-2)


def path_kinematics(robot: Robot, arr: Arrangement, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> PathKinematics:
    """Lengths, rates and the moment-arm matrix with its rate, for every muscle of ``arr``.

    Parameters
    ----------
    q, v, a : ndarray (n, 6)
        Configuration, velocity and acceleration, layout of :mod:`biped_hill.model`.

    Returns
    -------
    PathKinematics; a GeometryBatch arrangement (site coordinates of shape (G,)) adds a
    leading axis G.
    """
    return PathModel(robot, arr).kinematics(q, v, a)


# ---------------------------------------------------------------------------- force sharing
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

    tension: np.ndarray
    dtension: np.ndarray
    residual: np.ndarray
    feasible: np.ndarray
    rule: str


RESIDUAL_TOL = 1e-6  # N m, relative to max(1, |tau|)


def _solve(a, b):
    """Batched solve of a x = b with b (..., k) (least squares where a is singular)."""
    try:
        return np.linalg.solve(a, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.einsum("...ij,...j->...i", np.linalg.pinv(a), b)


def _basic_rates(R, dR, tau_rate, tension, active):
    """dT/dt of a basic solution (square or exact solve on the active muscles A): R_A^T T_A = -tau
    differentiated in time, dT_A = pinv(R_A^T) (-dtau - dR_A^T T_A)."""
    Ra = R * active[..., None]
    rhs = -tau_rate - np.einsum("...mk,...m->...k", dR * active[..., None], tension)
    return np.einsum("...mk,...k->...m", np.linalg.pinv(np.swapaxes(Ra, -1, -2)), rhs) * active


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


def share_forces(kin: PathKinematics, tau, dtau, tension_only, rule: str = "min-tension2") -> Sharing:
    """Tensions T with tau = -R^T T for every sample (and geometry), and their rates.

    Parameters
    ----------
    kin : PathKinematics
    tau, dtau : ndarray (n, 4)
        Joint torques and their rates (hip_1, knee_1, hip_2, knee_2), N m and N m/s.
    tension_only : ndarray (m,) bool
    rule : {"min-tension2", "min-work"}
        "min-tension2" minimizes sum T_i^2; "min-work" minimizes the muscle-end absolute power
        sum |T_i dx_m,i/dt|. A square, invertible R of push-pull muscles has one solution,
        which both rules return.

    Returns
    -------
    Sharing. Samples where no tensions within the limits produce the torques are marked
    infeasible (their tensions are the rule's best attempt, NaN for min-work), never clipped.
    """
    if rule not in SHARING_RULES:
        raise ParameterError("sharing", rule, f"must be one of {', '.join(SHARING_RULES)}")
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
    for mus, jts in _blocks(np.any(R != 0.0, axis=tuple(range(R.ndim - 2)))):
        if len(mus) == 0:  # a joint no muscle spans: its torque is the residual
            continue
        Rb, dRb = R[..., mus, :][..., jts], dR[..., mus, :][..., jts]
        tb, dtb, only = tau[..., jts], dtau[..., jts], tension_only[mus]
        tension[..., mus], dtension[..., mus] = _share_block(Rb, dRb, tb, dtb, only, rule, kin.dx_m[..., mus])
    residual = np.max(np.abs(tau + np.einsum("...mk,...m->...k", R, tension)), axis=-1)
    scale = np.maximum(1.0, np.max(np.abs(tau), axis=-1))
    feasible = np.isfinite(residual) & (residual <= RESIDUAL_TOL * scale)
    return Sharing(tension, dtension, residual, feasible, rule)


def site_positions(robot: Robot, arr: Arrangement | None, q: np.ndarray):
    """World (x, z) of every muscle's two sites at one configuration, shape (m, 2, 2), m; with
    ``arr`` None, the joints and toes instead: dict hip, knee_1, toe_1, knee_2, toe_2 -> (2,)."""
    if arr is None:
        l = robot.link_length
        points = [Site("torso", 0.0, 0.0)] + [Site(f"shin_{leg}", 0.0, z) for leg in (1, 2) for z in (0.0, -l)]
        joints = Arrangement("joints", tuple(Muscle(f"p{i}", p, p, False) for i, p in enumerate(points)))
        ends = PathModel(robot, joints).sites(q)[0, :, 0]
        return dict(zip(("hip", "knee_1", "toe_1", "knee_2", "toe_2"), ends, strict=True))
    return PathModel(robot, arr).sites(q)[..., 0, :, :, :]
