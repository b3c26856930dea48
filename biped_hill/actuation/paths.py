"""Path kinematics of an arrangement: muscle lengths, rates and the moment-arm matrix with its rate.

Lengths, rates and the moment-arm matrix ``R = dx_m/dq`` (muscles x joints) and its time
derivative come from the model's planar kinematic chain (:func:`biped_hill.model.joint_kinematics`,
built from the Pinocchio model) with exact time derivatives (jets), and positions alone (a forward
simulation's right-hand side) from Pinocchio's forward kinematics, not from per-joint closed forms:
:class:`PathModel` is the one implementation, for the paper's four muscles too
(:mod:`biped_hill.muscle` keeps their per-muscle view). :func:`path_kinematics` is its one-call
form, :class:`PathKinematics` the result, :func:`site_positions` the world positions of the sites
(or of the joints and toes) at one configuration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import jets
from ..display import compact_repr
from ..model import Robot, joint_kinematics
from .arrangements import BODIES, JOINT_NAMES, Arrangement, Muscle, Site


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

    __repr__ = compact_repr  # the shapes of the arrays, not their values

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
