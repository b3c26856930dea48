"""The energy budget of a step: where the actuators' work goes (:func:`energy_budget`).

State functions (the body's energy, the springs' energies, the impact's loss, M g dz) come from
the sampled states, path integrals (dissipation, gross works) from the trapezoidal rule of the
sampled powers; the net works follow from the energy theorem, so the balance closes to rounding,
and the sampled powers' net is reported beside it with its quadrature error
(:class:`EnergyBudget`; docs/model.md, "The energy budget of a step").
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np

from ..display import compact_repr
from ..errors import ParameterError
from ..params import check_convention
from ..quadrature import negative_work, positive_work, signed_work
from .flows import LEVELS, CostUndefinedError, PhaseFlow, _plain, _scalar


@dataclass(frozen=True, kw_only=True)
class EnergyBudget:
    """Where a step's energy goes (J; float, or arrays for a batch).

    The balance: net actuator work at the contractile elements = impact loss + damper dissipation
    + touch-down height residual + change of the springs' stored energy (+ :attr:`residual`, zero
    to rounding); at the muscle ends and the joints, net work = impact loss + height residual
    (+ :attr:`muscle_end_residual`). Stored energies change per phase (the take-off jump of T,
    and with it of x_a, carries no work; its energy is :attr:`takeoff_jump`, outside the balance).

    One discrete rule defines every term (docs/model.md, "The energy budget of a step"): what is
    a state function is taken from the sampled states -- the body's kinetic + potential energy
    (Pinocchio), each tendon's T^2 / (2 k2) and parallel spring's k1 (x_a - x_a0)^2 / 2 at the
    phase ends, the impact's loss of kinetic energy and M g dz -- and what is a path integral --
    the dissipation, the gross positive and negative works and what the springs store and return
    -- is the trapezoidal rule of the sampled power (the rule of the COTs). The net works follow
    from the energy theorem (:attr:`net`); the trapezoidal rule's net of the sampled powers is
    :attr:`sampled_net`, and their difference, the rule's O(h^2) error, is :attr:`quadrature`.

    Attributes
    ----------
    positive, negative : mapping level -> J
        int max(P, 0) dt and int max(-P, 0) dt over the step (summed over actuators), >= 0: the
        trapezoidal rule of the sampled power, whose sum is the model ``work``'s int |P| dt.
    impact_loss : float
        Kinetic energy lost at the planned touch-down.
    height_residual : float
        M g dz, dz the flight's hip height at t_f minus the next step's planned hip height.
    dissipation : float
        int c1 (dx_a/dt)^2 dt, the dampers.
    tendon_stored, tendon_returned : float
        int max(P_t, 0) dt and int max(-P_t, 0) dt, P_t = T (dx_m - dx_a)/dt the power the tendons
        absorb (d/dt T^2 / (2 k2)).
    spring_stored, spring_returned : float
        The same for the parallel springs, P_p = k1 (x_a - x_a0) dx_a/dt.
    tendon_change, spring_change : float
        Stored energy at the end minus the start of each phase, summed over phases (from the states).
    takeoff_jump : float
        Stored elastic energy at the first flight sample minus the last stance sample.
    body_change : float
        The body's mechanical energy (kinetic + potential) at the end minus the start of each
        phase, summed (from the states: :func:`body_energies`).
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    positive: Mapping[str, float | np.ndarray]
    negative: Mapping[str, float | np.ndarray]
    impact_loss: float
    height_residual: float
    dissipation: float | np.ndarray
    tendon_stored: float | np.ndarray
    tendon_returned: float | np.ndarray
    tendon_change: float | np.ndarray
    spring_stored: float | np.ndarray
    spring_returned: float | np.ndarray
    spring_change: float | np.ndarray
    takeoff_jump: float | np.ndarray
    body_change: float

    @property
    def net(self) -> dict:
        """The signed work the actuators do on the body per level, J, by the energy theorem: at the
        joints and the muscle ends the body's change of mechanical energy (:attr:`body_change`;
        the pinned toe and the level torso's constraint do no work, and tau = -R^T T), at the
        contractile elements that plus the springs' change of stored energy and the dissipation."""
        return {
            "joint": self.body_change,
            "muscle_end": self.body_change,
            "contractile": self.body_change + self.elastic_change + self.dissipation,
        }

    @property
    def sampled_net(self) -> dict:
        """positive - negative per level: the trapezoidal rule's net of the sampled powers, J."""
        return {level: self.positive[level] - self.negative[level] for level in self.positive}

    @property
    def quadrature(self) -> dict:
        """sampled_net - net per level: the trapezoidal rule's error of the sampled powers' net
        work, J, O(h^2) for powers smooth within a phase (:attr:`parts` splits the contractile
        one); a tension that jumps between samples (min-work) adds the work the samples miss."""
        sampled, net = self.sampled_net, self.net
        return {level: sampled[level] - net[level] for level in sampled}

    @property
    def work(self) -> dict:
        """positive + negative per level: the model ``work``'s int |P| dt, J."""
        return {level: self.positive[level] + self.negative[level] for level in self.positive}

    @property
    def elastic_change(self):
        """tendon_change + spring_change, J."""
        return self.tendon_change + self.spring_change

    @property
    def tendon_share(self):
        """The tendons' returned energy over the muscle-end positive work (humans: 0.3-0.6 at
        3-4.5 m/s)."""
        return self.tendon_returned / self.positive["muscle_end"]

    @property
    def residual(self):
        """net contractile work - (impact loss + dissipation + height residual + elastic change), J:
        what the plan's impact loss and height residual leave of the body's energy change (zero
        to rounding when the step is periodic but for dz)."""
        return self.net["contractile"] - (
            self.impact_loss + self.dissipation + self.height_residual + self.elastic_change
        )

    @property
    def muscle_end_residual(self):
        """net muscle-end work - (impact loss + height residual), J."""
        return self.net["muscle_end"] - (self.impact_loss + self.height_residual)

    def to_dict(self) -> dict:
        """The record as plain JSON types (J): every field, then ``net``, ``sampled_net``,
        ``quadrature``, ``work``, ``elastic_change``, ``tendon_share``, ``residual``,
        ``muscle_end_residual`` and ``parts``."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out.update(
            net=self.net,
            sampled_net=self.sampled_net,
            quadrature=self.quadrature,
            work=self.work,
            elastic_change=self.elastic_change,
            tendon_share=self.tendon_share,
            residual=self.residual,
            muscle_end_residual=self.muscle_end_residual,
            parts=self.parts,
        )

        def plain(x):
            return {k: plain(v) for k, v in x.items()} if isinstance(x, Mapping) else (None if x is None else _plain(x))

        return plain(out)

    @property
    def parts(self) -> dict:
        """``quadrature["contractile"]`` split: the identities, zero to rounding ("contractile -
        muscle end", the Hill law sample by sample; "muscle end - joint", tau = -R^T T), and the
        trapezoidal rule's errors against the states' energies ("body quadrature", the joints'
        sampled net against :attr:`body_change`; "elastic quadrature", the springs' sampled
        absorbed energy against their change). The parts sum to ``quadrature["contractile"]``."""
        elastic_rate = (self.tendon_stored - self.tendon_returned) + (self.spring_stored - self.spring_returned)
        sampled = self.sampled_net
        return {
            "contractile - muscle end": sampled["contractile"]
            - sampled["muscle_end"]
            - self.dissipation
            - elastic_rate,
            "muscle end - joint": sampled["muscle_end"] - sampled["joint"],
            "body quadrature": sampled["joint"] - self.body_change,
            "elastic quadrature": elastic_rate - self.elastic_change,
        }


def body_energies(robot, plan) -> np.ndarray:
    """The body's kinetic + potential energy (Pinocchio) at the (start, end) of the plan's
    (stance, flight), shape (2, 2), J: the ``body_energy`` of :func:`energy_budget`."""
    import pinocchio as pin

    model, data = robot.model, robot.data
    phases = (plan.stance, plan.flight)
    if plan.pitch is not None:  # a free torso: the free model's motion (its joint angles are relative)
        model, data, phases = plan.pitch.free.model, plan.pitch.free.data, (plan.pitch.stance, plan.pitch.flight)
    return np.array(
        [
            [
                pin.computeKineticEnergy(model, data, tr.q[k], tr.v[k])
                + pin.computePotentialEnergy(model, data, tr.q[k])
                for k in (0, -1)
            ]
            for tr in phases
        ]
    )


def energy_budget(
    flows: Mapping[str, tuple[PhaseFlow, PhaseFlow]],
    x_a: tuple[np.ndarray, np.ndarray],
    hill,
    impact_loss: float,
    touchdown_dz: float,
    mass: float,
    g: float,
    body_energy,
) -> EnergyBudget:
    """The energy budget of one step (physical Hill convention).

    Parameters
    ----------
    flows : mapping level -> (stance PhaseFlow, flight PhaseFlow)
        All three :data:`LEVELS` (contractile flows in the physical convention).
    x_a : (stance, flight) ndarrays, shape (..., n, m)
        Parallel-group lengths, m.
    hill : HillParams (or HillBatch)
        k1, k2, c1, x_a0 per muscle; its convention must be "physical" (the paper's convention
        feeds F = -T to the Hill law, whose springs then do not carry the tension's energy).
    impact_loss : float
        Kinetic energy lost at the planned touch-down, J (``plan.impact_energy_loss``).
    touchdown_dz : float
        The flight's hip height at t_f minus the next step's planned one, m
        (``plan.residuals.touchdown_hip_error[1]``).
    mass, g : float
        kg, m/s^2.
    body_energy : array_like, shape (2, 2)
        The body's kinetic + potential energy at the (start, end) of (stance, flight), J
        (:func:`body_energies`): the net works follow from it (:attr:`EnergyBudget.net`).
    """
    missing = [level for level in LEVELS if level not in flows]
    if missing:
        raise ParameterError(
            "flows", sorted(flows), f"the energy budget needs every level (missing {', '.join(missing)})"
        )
    if check_convention(hill.convention, "hill.convention") != "physical":
        raise CostUndefinedError(
            "hill.convention", hill.convention, "the energy budget holds in the physical Hill convention only"
        )
    m = flows["muscle_end"][0].force.shape[-1]
    p = {k: np.asarray(v, dtype=float)[..., None, :] for k, v in hill.arrays(m).items()}  # (..., 1, m)
    positive, negative = {}, {}
    for level in LEVELS:
        parts = [(f.t, f.power) for f in flows[level]]
        positive[level] = _scalar(sum(positive_work(t, pw, axis=-2).sum(axis=-1) for t, pw in parts))
        negative[level] = _scalar(sum(negative_work(t, pw, axis=-2).sum(axis=-1) for t, pw in parts))
    totals = dict.fromkeys(("diss", "t+", "t-", "s+", "s-", "dt", "ds"), 0.0)
    ends = []
    for end, con, xa in zip(flows["muscle_end"], flows["contractile"], x_a, strict=True):
        t, tension, dx_m, dx_a = end.t, end.force, -end.velocity, -con.velocity
        stretch = xa - p["x_a0"]
        tendon_power = tension * (dx_m - dx_a)
        spring_power = p["k1"] * stretch * dx_a
        totals["diss"] = totals["diss"] + signed_work(t, p["c1"] * dx_a**2, axis=-2).sum(axis=-1)
        totals["t+"] = totals["t+"] + positive_work(t, tendon_power, axis=-2).sum(axis=-1)
        totals["t-"] = totals["t-"] + negative_work(t, tendon_power, axis=-2).sum(axis=-1)
        totals["s+"] = totals["s+"] + positive_work(t, spring_power, axis=-2).sum(axis=-1)
        totals["s-"] = totals["s-"] + negative_work(t, spring_power, axis=-2).sum(axis=-1)
        tendon = np.sum(tension**2 / (2.0 * p["k2"]), axis=-1)  # (..., n)
        spring = np.sum(0.5 * p["k1"] * stretch**2, axis=-1)
        totals["dt"] = totals["dt"] + tendon[..., -1] - tendon[..., 0]
        totals["ds"] = totals["ds"] + spring[..., -1] - spring[..., 0]
        ends.append((tendon + spring)[..., [0, -1]])
    e = np.asarray(body_energy, dtype=float)
    if e.shape != (2, 2) or not np.all(np.isfinite(e)):
        raise ParameterError(
            "body_energy", e.shape, "must be finite with shape (2, 2): (stance, flight) x (start, end)"
        )
    body_change = float((e[0, 1] - e[0, 0]) + (e[1, 1] - e[1, 0]))
    return EnergyBudget(
        positive=positive,
        negative=negative,
        impact_loss=float(impact_loss),
        height_residual=float(mass * g * touchdown_dz),
        dissipation=_scalar(totals["diss"]),
        tendon_stored=_scalar(totals["t+"]),
        tendon_returned=_scalar(totals["t-"]),
        tendon_change=_scalar(totals["dt"]),
        spring_stored=_scalar(totals["s+"]),
        spring_returned=_scalar(totals["s-"]),
        spring_change=_scalar(totals["ds"]),
        takeoff_jump=_scalar(ends[1][..., 0] - ends[0][..., 1]),
        body_change=body_change,
    )
