"""Muscles: geometry (lengths, moment arms, attachment points) and the Hill-type model.

The paper's muscles: one massless muscle spans each joint (the ``single`` arrangement of
:mod:`biped_hill.actuation`, muscles numbered 1..4):

====== ============ ============================
muscle spans        ends
====== ============ ============================
1      stance knee  toe A - thigh-1 tip B
2      stance hip   knee C - torso tip D
3      swing hip    torso tip D - knee F
4      swing knee   thigh-2 tip P - toe S
====== ============ ============================

Their geometry (lengths, rates, moment arms, attachment points) is that of any arrangement:
:class:`biped_hill.actuation.PathModel`, from the model's kinematic chain; this module keeps
the paper's per-muscle view of it (:func:`muscle_geometry`: one moment arm per muscle, on the
joint it spans, and :func:`attachment_points` for drawing) and the Hill model of any muscle. Tension
T > 0 pulls the ends together; the joint torque is ``tau_j = -T dx_m/dq_j``.

Hill model on the force ``F = s T`` of the chosen convention (:class:`~biped_hill.params.HillConvention`:
s = +1 "physical", tension positive, the default; s = -1 "paper", the paper's F = -T fed to its
eqs. 7-9 as printed): ``F = k2 (x_m - x_a - x_b0)``, ``F_h = F - k1 (x_a - x_a0) - c1 dx_a/dt``,
``dF/dt = k2 (dx_m/dt - dx_a/dt)``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .actuation import PathModel, single
from .display import compact_repr
from .errors import ParameterError
from .model import HIP1, HIP2, KNEE1, KNEE2, Robot
from .params import (
    HILL_CONVENTIONS,
    L_EX_MAX,
    Geometry,
    HillParams,
    check_convention,
    check_range,
    check_slack_rule,
)


@dataclass(frozen=True)
class GeometryBatch:
    """Many extension geometries at once (for sweeps), arrays of shape (G,).

    Every function of this module that takes a :class:`Geometry` also takes a batch; its
    results then gain a leading axis of size G.

    Attributes
    ----------
    l_ex : m;  theta_ex_knee, theta_ex_hip : rad (the same ranges as Geometry).
    """

    l_ex: np.ndarray
    theta_ex_knee: np.ndarray
    theta_ex_hip: np.ndarray

    def __post_init__(self):
        names = ("l_ex", "theta_ex_knee", "theta_ex_hip")
        arrays = [np.atleast_1d(np.asarray(getattr(self, n), dtype=float)) for n in names]
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
        if len(shape) != 1:
            raise ParameterError("geometries", shape, "must be one-dimensional arrays")
        limits = {"l_ex": (L_EX_MAX, "m"), "theta_ex_knee": (np.pi, "rad"), "theta_ex_hip": (np.pi, "rad")}
        for name, a in zip(names, arrays, strict=True):
            a = np.broadcast_to(a, shape)
            hi, unit = limits[name]
            bad = ~np.isfinite(a) | (a <= 0.0) | (a > hi)
            if np.any(bad):  # the first offending value, with the scalar check's message
                i = int(np.argmax(bad))
                check_range(f"{name}[{i}]", float(a[i]), 0.0, hi, hi_open=False, unit=unit)
            object.__setattr__(self, name, np.array(a))

    def __len__(self) -> int:
        return len(self.l_ex)

    def __getitem__(self, index) -> GeometryBatch:
        return GeometryBatch(self.l_ex[index], self.theta_ex_knee[index], self.theta_ex_hip[index])

    def geometry(self, i: int) -> Geometry:
        return Geometry(float(self.l_ex[i]), float(self.theta_ex_knee[i]), float(self.theta_ex_hip[i]))

    @property
    def delta_k(self) -> np.ndarray:
        return np.pi - self.theta_ex_knee

    @property
    def delta_h(self) -> np.ndarray:
        return np.pi - self.theta_ex_hip


def _single(robot: Robot, geometry) -> PathModel:
    """The paper's arrangement compiled (each call compiles it: no cache outlives the call)."""
    return PathModel(robot, single(robot, geometry))


def muscle_geometry(robot: Robot, geometry: Geometry, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Length, moment arm and its derivative for the paper's four muscles at configurations ``q``,
    each muscle on the one joint it spans (the per-muscle view of :class:`~biped_hill.actuation.PathModel`).

    Parameters
    ----------
    q : ndarray, shape (n, 6) or (6,)

    Returns
    -------
    x_m : (n, 4) m;  moment_arm dx_m/dq : (n, 4) m/rad;  d2x_m/dq2 : (n, 4) m/rad^2 ((4,) each for
    one configuration; a batch of G geometries adds a leading axis).
    """
    model = _single(robot, geometry)
    one = np.ndim(q) == 1
    q = np.atleast_2d(q)
    ones = np.zeros_like(q)
    # each muscle spans one joint: d2x_m/dt2 at unit joint rates is d2x_m/dq2
    ones[:, np.array([HIP1, KNEE1, HIP2, KNEE2])[model.pairs[:, 1]]] = 1.0
    kin = model.pair_kinematics(q, ones, np.zeros_like(q))
    out = (kin.x_m, kin.moment_arm, kin.ddx_m)
    return tuple(x[..., 0, :] for x in out) if one else out


def attachment_points(robot: Robot, geometry: Geometry, q: np.ndarray) -> np.ndarray:
    """Both ends of each of the paper's muscles in the world (x, z), shape (n, 4, 2, 2), m.

    ``[:, i, 0]`` and ``[:, i, 1]`` are the ends of muscle i+1 in the order of the module
    table (A-B, C-D, D-F, P-S).
    """
    return _single(robot, geometry).sites(np.atleast_2d(q))


@dataclass(frozen=True)
class MuscleForces:
    """Muscle-end forces along one phase, arrays of shape (n, m).

    Attributes
    ----------
    kinematics : PathKinematics
        Lengths, rates (n, m) and the moment-arm matrix (n, m, 4) of the arrangement's muscles
    tension : T, N (positive pulls the ends together)
    dtension : dT/dt, N/s (exact, from the torque rates)
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    kinematics: object  # PathKinematics
    tension: np.ndarray
    dtension: np.ndarray


@dataclass(frozen=True)
class Contractile:
    """Hill-model state along one phase, arrays of shape (n, 4).

    Attributes
    ----------
    x_a : length of the parallel group (contractile element || k1 || c1), m
    dx_a : its rate, m/s
    f_h : contractile element force F_h, N, in the sign of the Hill convention's force
        (physical: positive pulls; paper: positive pushes, as the paper's F)
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    x_a: np.ndarray
    dx_a: np.ndarray
    f_h: np.ndarray


def hill_force(hill, tension):
    """The force the Hill law is fed, F = s T (s: the convention's sign), same shape as ``tension``.

    Exactly ``tension`` in the physical convention and ``-tension`` in the paper's.
    """
    return tension if hill.force_sign > 0 else -tension


def slack_lengths(forces, hill: HillParams, mirror=None) -> np.ndarray:
    """Tendon slack lengths x_b0, shape (m,) (or (..., m)), m: Hill's value, or the default of its
    rule ``hill.slack`` (:data:`~biped_hill.params.SLACK_RULES`; docs/model.md "Tendon slack").

    Parameters
    ----------
    forces : MuscleForces or sequence of MuscleForces
        The step's phases (stance first; one MuscleForces: the stance alone). "role" and "muscle"
        read the first sample of the first phase, "strain" the peak force over all of them.
    hill : HillParams or HillBatch
    mirror : sequence of int, optional
        The arrangement's mirror map (:attr:`~biped_hill.actuation.Arrangement.mirror`): after
        touch-down muscle i plays the role muscle ``mirror[i]`` played; needed by "muscle".

    The rules, with F = s T the convention's force and each muscle's own k2, x_a0:

    - "role": ``x_b0,i = x_m,i(0) - x_a0,i - F_i(0) / k2,i`` (the parallel spring of each muscle
      number at its free length at the step's first instant);
    - "muscle": the mean of the role rule over the two roles the physical muscle plays in a stride,
      ``x_b0,i = x_m,i(0)/2 + x_m,j(0)/2 - x_a0,i - (F_i(0) + F_j(0)) / (2 k2,i)`` with
      j = mirror[i]: one slack per physical muscle, so that x_a = x_m - x_b0 - F/k2 at the end of
      a step equals the mirrored muscle's at the start of the next wherever x_m and T are continuous
      at touch-down;
    - "strain": ``x_b0,i = max_t |F_i| / (k2,i tendon_strain)``: the tendon strain at the muscle's
      peak force is ``tendon_strain``.
    """
    phases = (forces,) if isinstance(forces, MuscleForces) else tuple(forces)
    first = phases[0]
    p = hill.arrays(first.tension.shape[-1])
    if "x_b0" in p:
        return np.broadcast_to(p["x_b0"], np.broadcast_shapes(first.tension[..., 0, :].shape, p["x_b0"].shape)).copy()
    rule = getattr(hill, "slack", "role")
    x_m0, f0 = first.kinematics.x_m[..., 0, :], hill_force(hill, first.tension[..., 0, :])
    if rule == "role":
        return x_m0 - p["x_a0"] - f0 / p["k2"]
    if rule == "muscle":
        if mirror is None:
            raise ParameterError("slack", rule, "needs the arrangement's mirror map (which muscle takes whose role)")
        j = np.asarray(mirror, dtype=int)
        return 0.5 * (x_m0 + x_m0[..., j]) - p["x_a0"] - 0.5 * (f0 + f0[..., j]) / p["k2"]
    peak = np.max(np.stack([np.max(np.abs(f.tension), axis=-2) for f in phases]), axis=0)  # |F| = |T|
    return peak / (p["k2"] * hill.tendon_strain)


def stride_jump(phases, x_b0: np.ndarray, hill, mirror) -> np.ndarray:
    """Per physical muscle, the jump of x_a at the step boundary of a stride, m, shape (..., m):
    the x_a it has at the start of the next step minus its x_a at the end of this one.

    The next step repeats this one with the legs swapped: muscle i takes the role of
    j = ``mirror[i]``, ``x_a = x_m,j(0) - x_b0' - F_j(0) / k2,i`` with its own k2, where x_b0' is
    its own slack length under a per-muscle rule ("muscle", "strain", a given x_b0) and role j's,
    ``x_b0[j]``, under "role" (the slack length belongs to the muscle number). ``phases``: the
    step's (stance, flight) with ``forces`` and ``contractile`` (:class:`~biped_hill.gait.PhaseMuscles`).
    """
    st, fl = phases
    j = np.asarray(mirror, dtype=int)
    x_b0 = np.asarray(x_b0, dtype=float)
    per_role = getattr(hill, "slack", "role") == "role" and getattr(hill, "x_b0", None) is None
    x_b0_next = x_b0[..., j] if per_role else x_b0
    k2 = hill.arrays(st.forces.tension.shape[-1])["k2"]
    x_m0, f0 = st.forces.kinematics.x_m[..., 0, :], hill_force(hill, st.forces.tension[..., 0, :])
    start = x_m0[..., j] - x_b0_next - f0[..., j] / k2
    return start - fl.contractile.x_a[..., -1, :]


def hill_contractile(forces: MuscleForces, hill, x_b0: np.ndarray) -> Contractile:
    """Solve the Hill model algebraically for x_a, dx_a/dt and F_h (the inverse form).

    ``x_a = x_m - x_b0 - F / k2``, ``dx_a/dt = dx_m/dt - (dF/dt) / k2``,
    ``F_h = F - k1 (x_a - x_a0) - c1 dx_a/dt`` with F = s T of ``hill.convention``.
    ``hill`` is a HillParams, or a HillBatch of P parameter sets (then ``x_b0`` is (P, 4)
    and every result gains a leading axis of size P).
    """
    p = {k: np.asarray(v)[..., None, :] for k, v in hill.arrays(forces.tension.shape[-1]).items()}  # (..., 1, m)
    kin = forces.kinematics
    force, dforce = hill_force(hill, forces.tension), hill_force(hill, forces.dtension)
    x_a = kin.x_m - np.asarray(x_b0)[..., None, :] - force / p["k2"]
    dx_a = kin.dx_m - dforce / p["k2"]
    f_h = force - p["k1"] * (x_a - p["x_a0"]) - p["c1"] * dx_a
    return Contractile(x_a, dx_a, f_h)


def hill_rate(hill, x_m, x_a, x_b0, f_h) -> tuple[np.ndarray, np.ndarray]:
    """The forward form of the Hill law: the tension of a muscle state and dx_a/dt.

    Parameters
    ----------
    hill : HillParams
    x_m, x_a, x_b0, f_h : (..., 4) muscle length, parallel-group length, slack length (m) and
        contractile force (N, in the convention's sign).

    Returns
    -------
    tension : (..., 4) N, T = s F with F = k2 (x_m - x_a - x_b0)
    dx_a : (..., 4) m/s, from c1 dx_a/dt = F - k1 (x_a - x_a0) - F_h
    """
    p = hill.arrays(np.shape(x_m)[-1])
    force = p["k2"] * (x_m - x_a - x_b0)
    return hill_force(hill, force), (force - p["k1"] * (x_a - p["x_a0"]) - f_h) / p["c1"]


def tendon_strain(x_m: np.ndarray, x_a: np.ndarray, x_b0: np.ndarray) -> np.ndarray:
    """Tendon strain (x_m - x_a - x_b0) / x_b0, shape of ``x_m`` (..., n, 4); ``x_b0`` (..., 4).

    Positive: the tendon is stretched beyond its slack length. A slack length that is not
    positive has no strain: NaN there.
    """
    x_b0 = np.asarray(x_b0, dtype=float)[..., None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(x_b0 > 0.0, (x_m - x_a - x_b0) / x_b0, np.nan)


def fibre_strain(x_a: np.ndarray, x_a0) -> np.ndarray:
    """Fibre strain (x_a - x_a0) / x_a0 of the contractile element, shape of ``x_a`` (..., n, m);
    ``x_a0`` (..., m) its rest (fibre) length, > 0. Negative: the fibre is shorter than at rest."""
    x_a0 = np.asarray(x_a0, dtype=float)[..., None, :]
    return (x_a - x_a0) / x_a0


@dataclass(frozen=True, kw_only=True)
class HillBatch:
    """P Hill parameter sets for m muscles at once (for optimization), arrays of shape (P, m).

    Same meaning, units and ranges as HillParams; ``x_b0`` None means the default slack
    lengths of each set (by the rule ``slack``); one ``convention``, ``slack`` and
    ``tendon_strain`` for all sets. A field of shape (P, 1) is shared by
    the muscles of each set and broadcasts to the others' m (to any m when every field is
    (P, 1)), as a scalar of HillParams does.
    """

    k1: np.ndarray
    k2: np.ndarray
    c1: np.ndarray
    x_a0: np.ndarray
    x_b0: np.ndarray | None = None
    convention: str = "physical"
    slack: str = "role"
    tendon_strain: float = 0.03

    def __post_init__(self):
        check_convention(self.convention)
        check_slack_rule(self.slack)
        check_range("tendon_strain", self.tendon_strain, 0.0, 1.0, hi_open=False)
        ranges = {
            "k1": (0.0, False, 1e12),
            "k2": (0.0, True, 1e15),
            "c1": (0.0, False, 1e9),
            "x_a0": (0.0, True, 100.0),
            "x_b0": (-100.0, False, 100.0),
        }
        arrays = {}
        for name in ranges:
            value = getattr(self, name)
            if value is not None:
                arrays[name] = a = np.atleast_2d(np.asarray(value, dtype=float))
                if a.ndim != 2:
                    raise ParameterError(name, a.shape, "must have shape (P, m) or (P, 1)")
        widths = {a.shape[-1] for a in arrays.values()} - {1}
        if len(widths) > 1:
            shapes = ", ".join(f"{n} {a.shape}" for n, a in arrays.items())
            raise ParameterError("muscles", shapes, "every field must have the same number of muscles m (or 1)")
        m = widths.pop() if widths else 1
        sets = {a.shape[0] for a in arrays.values()}
        if len(sets) > 1:
            raise ParameterError("sets", sorted(sets), "every field must have the same number of sets P")
        for name, a in arrays.items():
            lo, lo_open, hi = ranges[name]
            a = np.broadcast_to(a, (a.shape[0], m))
            bad = ~np.isfinite(a) | ((a <= lo) if lo_open else (a < lo)) | (a > hi)
            if np.any(bad):
                i, j = np.argwhere(bad)[0]
                check_range(f"{name}[{i}, {j}]", float(a[i, j]), lo, hi, lo_open=lo_open, hi_open=False)
            object.__setattr__(self, name, np.array(a))

    def __len__(self) -> int:
        return self.k1.shape[0]

    @property
    def muscles(self) -> int:
        """m, the number of muscles of each set (1: one set shared by any number of muscles)."""
        return self.k1.shape[-1]

    @property
    def force_sign(self) -> float:
        return HILL_CONVENTIONS[self.convention].sign

    def arrays(self, n: int | None = None) -> dict[str, np.ndarray]:
        """The (P, n) arrays for n muscles (default: the batch's own m); a batch of shared sets
        (m = 1) broadcasts to any n, a per-muscle batch needs n = m."""
        n = self.muscles if n is None else n
        if self.muscles not in (1, n):
            raise ParameterError("muscles", n, f"this HillBatch holds parameter sets for {self.muscles} muscles")
        out = {"k1": self.k1, "k2": self.k2, "c1": self.c1, "x_a0": self.x_a0}
        if self.x_b0 is not None:
            out["x_b0"] = self.x_b0
        return {k: np.broadcast_to(v, (len(self), n)) for k, v in out.items()}

    def select(self, index) -> HillBatch:
        """The sets at ``index`` (a slice or an index array) as a HillBatch."""
        pick = lambda a: None if a is None else a[index]  # noqa: E731
        return replace(
            self, k1=pick(self.k1), k2=pick(self.k2), c1=pick(self.c1), x_a0=pick(self.x_a0), x_b0=pick(self.x_b0)
        )

    def params(self, i: int) -> HillParams:
        """Set i as a HillParams (per-muscle tuples; floats for a batch of shared sets)."""
        if self.muscles == 1:
            pick = lambda a: float(a[i, 0])  # noqa: E731
        else:
            pick = lambda a: tuple(float(x) for x in a[i])  # noqa: E731
        return HillParams(
            k1=pick(self.k1),
            k2=pick(self.k2),
            c1=pick(self.c1),
            x_a0=pick(self.x_a0),
            x_b0=None if self.x_b0 is None else pick(self.x_b0),
            convention=self.convention,
            slack=self.slack,
            tendon_strain=self.tendon_strain,
        )
