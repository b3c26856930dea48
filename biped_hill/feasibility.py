"""The feasibility verdict of a gait's muscles: every rule computed once, vectorized, and rendered once.

:func:`verdict` evaluates the rules over any leading batch axes (geometries, Hill parameter
sets) and returns a :class:`Verdict`: per rule a mask and the numbers that decided it (the
extreme value and its time). :func:`reasons` renders one gait's verdict as text, in a long form
(``detail=True``: with the numbers, for a gait) or a short one (for a sweep's rows). A gait, a
sweep and the optimizer all judge with these two functions.

The rules (MODEL.md section 5):

- ``moment_arm``: a moment arm on a joint the muscle spans changes sign or vanishes over the step;
- ``sharing``: the sharing rule found no tensions within the muscles' limits that make the torques
  (a rule with one solution, ``exact``, cannot fail here);
- ``lift_off``: the stance vertical ground reaction goes negative;
- ``slack``: a tendon slack length is not positive (for arrangements that check it, see
  :class:`~biped_hill.actuation.Arrangement`);
- the plan's strict rules (toes below the ground, a pulling touch-down impulse, friction beyond mu),
  ``strain``: a tendon strain above ``max_strain``, ``fibre``: a fibre strain (x_a - x_a0) / x_a0
  of magnitude above ``max_fibre_strain``, and ``push``: a tension-only muscle's contractile element
  pushing with an impulse above ``max_push_impulse``, and ``jump``: a tension that jumps between
  two samples (a per-sample sharing rule switching solution; its work is in no COT: with c1 > 0
  the jump needs an impulsive contractile force, :mod:`biped_hill.costs.jumps`) (strict rules only);
- ``tension``: a muscle's tension exceeds ``max_tension`` body weights (no muscle could give it: the
  torque is carried on a moment arm close to zero that the sign rule lets through; every rule set);
- the plan's joint limits: a joint outside the limits its URDF declares (every rule set; the
  shipped model's +-3.14159 rad are never reached by the paper's plans);
- ``unphysical``: a result is not finite or a tendon slack length exceeds :data:`SLACK_MAX`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .display import compact_repr

GRF_TOL = 1e-9  # N: a vertical ground reaction above -GRF_TOL is zero to rounding (e.g. at touch-down)
LOADED = 1e-6  # fraction of body weight below which the stance toe counts as unloaded
SLACK_MAX = 10.0  # m: a tendon slack length beyond this (either sign) is no muscle of a biped
GROUND_TOL = 1e-9  # m: a toe above -GROUND_TOL is on or above the ground to rounding
IMPULSE_TOL = 1e-9  # N s: a vertical touch-down impulse above -IMPULSE_TOL does not pull
UNPHYSICAL_REASON = f"a result is not finite or a tendon slack length exceeds {SLACK_MAX:g} m (soft tendon k2)"
SHARING_REASON = "no tensions within the muscles' limits produce the torques at some sample"


def grf_negative(grf_z: np.ndarray) -> np.ndarray:
    """Where the vertical ground reaction is negative beyond rounding (the toe would lift off)."""
    return np.asarray(grf_z) < -GRF_TOL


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


def moment_arm_matrix_fails(moment_arms: np.ndarray) -> np.ndarray:
    """Per muscle and joint, whether the moment arm on a joint the muscle spans (nonzero somewhere)
    changes sign or vanishes over the step: (..., n, m, k) -> (..., m, k) bool. The geometric rule
    of any arrangement (:func:`moment_arm_fails` is its one-joint-per-muscle form)."""
    m = moment_arms
    spans = np.any(m != 0.0, axis=-3)
    return spans & ~(np.all(m > 0.0, axis=-3) | np.all(m < 0.0, axis=-3))


def moment_arm_fails(moment_arms: np.ndarray) -> np.ndarray:
    """Per muscle, whether its moment arm changes sign or vanishes over the step:
    (..., n, m) -> (..., m) bool (one moment arm per muscle)."""
    m = moment_arms
    return np.any(m == 0.0, axis=-2) | (np.any(m > 0.0, axis=-2) & np.any(m < 0.0, axis=-2))


def unphysical(x_b0: np.ndarray, *results: np.ndarray) -> np.ndarray:
    """Gaits whose numbers are meaningless: a non-finite result or a tendon slack beyond SLACK_MAX.

    Parameters
    ----------
    x_b0 : ndarray, shape (..., m)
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


def strain_exceeds(rules, strain: np.ndarray) -> np.ndarray:
    """Per muscle, whether the tendon strain (..., n, m) exceeds ``rules.max_strain`` or is
    undefined (a slack length that is not positive): (..., m) bool; all False unless strict."""
    bad = np.any(np.isnan(strain) | (strain > rules.max_strain), axis=-2)
    return bad & bool(rules.strict)


def fibre_strain_exceeds(rules, fibre: np.ndarray) -> np.ndarray:
    """Per muscle, whether the fibre strain (..., n, m) has a magnitude above
    ``rules.max_fibre_strain`` or is not finite: (..., m) bool; all False unless strict."""
    with np.errstate(invalid="ignore"):
        bad = np.any(~np.isfinite(fibre) | (np.abs(fibre) > rules.max_fibre_strain), axis=-2)
    return bad & bool(rules.strict)


LIMIT_TOL = 1e-9  # rad or m: a joint within LIMIT_TOL of its limit is at it to rounding


def joint_limit_reasons(q: np.ndarray, t: np.ndarray, lower, upper, names, units) -> list[str]:
    """The joints of a plan outside their declared position limits, one reason each (empty: none).

    Parameters
    ----------
    q : (N, nq) joint positions over the step (stance then flight samples), rad or m.
    t : (N,) their times, s.
    lower, upper : (nq,) the limits (non-finite: none).
    names, units : (nq,) the joints' names and units ("rad" or "m").
    """
    q = np.asarray(q, dtype=float)
    reasons = []
    for j, (lo, hi, name, unit) in enumerate(zip(lower, upper, names, units, strict=True)):
        col = q[:, j]
        over = np.where(np.isfinite(hi), col - hi, -np.inf)
        under = np.where(np.isfinite(lo), lo - col, -np.inf)
        k = int(np.argmax(np.maximum(over, under)))
        if max(over[k], under[k]) > LIMIT_TOL:
            shown = f"{col[k]:.4g} rad = {np.degrees(col[k]):.4g} deg" if unit == "rad" else f"{col[k]:.4g} {unit}"
            reasons.append(
                f"joint {name} outside its URDF limits [{lo:.6g}, {hi:.6g}] {unit} ({shown} at t = {t[k]:.4f} s)"
            )
    return reasons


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


@dataclass(frozen=True, kw_only=True)
class Verdict:
    """Every feasibility rule of one gait's muscles, over leading batch axes ``...`` (none for one
    gait): masks (True: the rule fails) and the numbers that decided them.

    Attributes
    ----------
    moment_arm : (..., m, k) bool
        The moment arm of muscle i on spanned joint j changes sign or vanishes.
    arm_min, arm_time : (..., m, k)
        The smallest |moment arm| over the step (m/rad) and its time (s).
    sharing : (...) bool
        The sharing rule found no admissible tensions at some sample.
    sharing_count, sharing_time : (...)
        How many samples, and the first one's time, s.
    lift_off : bool
        The stance vertical ground reaction goes negative (the plan's: no batch axis).
    grf_min, grf_time : float
        The lowest stance vertical ground reaction (N) and its time (s).
    slack : (..., m) bool
        The tendon slack length is not positive (all False for an arrangement that does not check it).
    x_b0, x_m0, x_a0 : (..., m)
        Slack lengths, muscle lengths at the start of the step and x_a0, m.
    plan_reasons : tuple of str
        The plan's strict rules that fail (toes, impulse, friction; the plan's: no batch axis).
    strain : (..., m) bool
        The tendon strain exceeds the strict limit or is undefined (strict rules only).
    strain_max, strain_time : (..., m)
        The largest strain (NaN where undefined) and its time, s.
    max_strain : float
        The strict limit.
    fibre : (..., m) bool
        The fibre strain (x_a - x_a0) / x_a0 has a magnitude above the strict limit (strict rules only).
    fibre_max, fibre_time : (..., m)
        The fibre strain of largest magnitude (signed) and its time, s.
    max_fibre_strain : float
        The strict limit of its magnitude.
    push : (..., m) bool
        A tension-only muscle's contractile element pushes with an impulse above the strict limit.
    push_impulse : (..., m)
        The impulse of its push, N s (integral of max(-F_h, 0) dt; 0 for push-pull muscles).
    max_push_impulse : float
        The strict limit, N s.
    jump : (..., m) bool
        The muscle's tension jumps between two samples (strict rules only).
    jump_size, jump_time, jump_work : (..., m)
        Its largest jump (N, signed), the jump's time (s, NaN: none) and the absolute work of all
        its jumps without the damper (J), from :class:`~biped_hill.costs.TensionJumps`.
    tension : (..., m) bool
        The tension's magnitude exceeds ``tension_limit`` at some sample (every rule set), for a
        muscle whose moment arms pass their rule (one that changes sign explains the tension).
    tension_peak, tension_time : (..., m)
        The tension of largest magnitude (signed, N) and its time, s.
    max_tension : float
        The limit in body weights (``rules.max_tension``).
    tension_limit : float
        The limit in N (``max_tension`` M g).
    unphysical : (...) bool
    sharing_rule : str
        The sharing rule's name (the long reasons name it).
    """

    __repr__ = compact_repr  # the shapes of the arrays, not their values

    moment_arm: np.ndarray
    arm_min: np.ndarray
    arm_time: np.ndarray
    sharing: np.ndarray
    sharing_count: np.ndarray
    sharing_time: np.ndarray
    lift_off: bool
    grf_min: float
    grf_time: float
    slack: np.ndarray
    x_b0: np.ndarray
    x_m0: np.ndarray
    x_a0: np.ndarray
    plan_reasons: tuple
    strain: np.ndarray
    strain_max: np.ndarray
    strain_time: np.ndarray
    max_strain: float
    unphysical: np.ndarray
    sharing_rule: str
    fibre: np.ndarray
    fibre_max: np.ndarray
    fibre_time: np.ndarray
    max_fibre_strain: float
    push: np.ndarray
    push_impulse: np.ndarray
    max_push_impulse: float
    jump: np.ndarray
    jump_size: np.ndarray
    jump_time: np.ndarray
    jump_work: np.ndarray
    tension: np.ndarray
    tension_peak: np.ndarray
    tension_time: np.ndarray
    max_tension: float
    tension_limit: float

    @property
    def feasible(self) -> np.ndarray:
        """(...) bool: no rule fails."""
        per_muscle = (
            np.any(self.moment_arm, axis=-1)
            | self.slack
            | self.strain
            | self.fibre
            | self.push
            | self.jump
            | self.tension
        )
        plan_ok = not self.lift_off and not self.plan_reasons
        return ~np.any(per_muscle, axis=-1) & ~self.sharing & ~self.unphysical & plan_ok

    @property
    def shape(self) -> tuple:
        """The batch axes."""
        return np.shape(self.unphysical)

    def at(self, index) -> Verdict:
        """The verdict of one element (or a sub-batch) of the batch axes."""
        values = {f: getattr(self, f) for f in self.__dataclass_fields__}
        for name, tail in _TAILS.items():
            if np.ndim(values[name]) > tail:
                values[name] = np.asarray(values[name])[index]
        return Verdict(**values)


# the axes of each batched field of a Verdict after its batch axes (the others are the plan's)
_TAILS = {
    "moment_arm": 2,
    "arm_min": 2,
    "arm_time": 2,
    "sharing": 0,
    "sharing_count": 0,
    "sharing_time": 0,
    "slack": 1,
    "x_b0": 1,
    "x_m0": 1,
    "x_a0": 1,
    "strain": 1,
    "strain_max": 1,
    "strain_time": 1,
    "unphysical": 0,
    "fibre": 1,
    "fibre_max": 1,
    "fibre_time": 1,
    "push": 1,
    "push_impulse": 1,
    "jump": 1,
    "jump_size": 1,
    "jump_time": 1,
    "jump_work": 1,
    "tension": 1,
    "tension_peak": 1,
    "tension_time": 1,
}


def join_verdicts(parts, where=None) -> Verdict:
    """Verdicts of consecutive batches (along the first batch axis) as one, indexed by ``where``
    (e.g. spread from distinct site sets to every geometry); fields without a batch axis are the
    first part's."""
    values = {f: getattr(parts[0], f) for f in Verdict.__dataclass_fields__}
    for name, tail in _TAILS.items():
        if np.ndim(values[name]) > tail:
            joined = np.concatenate([np.asarray(getattr(p, name)) for p in parts])
            values[name] = joined if where is None else joined[where]
    return Verdict(**values)


def verdict(
    t: np.ndarray,
    moment_arms: np.ndarray,
    sharing_ok: np.ndarray,
    sharing_rule: str,
    t_stance: np.ndarray,
    grf_z: np.ndarray,
    x_b0: np.ndarray,
    x_m0: np.ndarray,
    x_a0: np.ndarray,
    check_slack: bool,
    plan_reasons,
    rules,
    strain: np.ndarray,
    results: tuple,
    fibre_strain: np.ndarray | None = None,
    push_impulse: np.ndarray | None = None,
    tension_jumps=None,
    tension: np.ndarray | None = None,
    weight: float | None = None,
) -> Verdict:
    """Every rule at once, vectorized over the leading axes ``...`` of the muscle quantities.

    Parameters
    ----------
    t : (N,) sample times of the whole step (stance then flight), s.
    moment_arms : (..., N, m, k) the moment-arm matrices over the step, m/rad.
    sharing_ok : (..., N) bool, the sharing rule's per-sample feasibility (all True for ``exact``).
    sharing_rule : str
    t_stance : (n_s,) s;  grf_z : (n_s,) stance vertical ground reaction, N.
    x_b0, x_m0, x_a0 : (..., m) m.
    check_slack : bool
        The arrangement's slack rule applies (otherwise a slack length that is not positive is
        reported by the strain rule, under strict rules only).
    plan_reasons : list of str, the plan's strict rules that fail.
    rules : FeasibilityRules
    strain : (..., N, m) tendon strain over the step.
    results : tuple of (...) arrays that must be finite (F_max, works).
    fibre_strain : (..., N, m) fibre strain (x_a - x_a0) / x_a0 over the step (None: zero, no rule).
    push_impulse : (..., m) the tension-only contractile elements' push impulses, N s (None: zero).
    tension_jumps : TensionJumps, optional
        The tensions' jumps between samples (:func:`~biped_hill.costs.tension_jumps`; None: none).
    tension : (..., N, m) the muscles' tensions over the step, N (None: zero, no rule).
    weight : float
        M g, N: the unit of ``rules.max_tension`` (needed with ``tension``).
    """
    arms = np.asarray(moment_arms)
    mag = np.abs(arms)
    k = np.argmin(mag, axis=-3)
    arm_min = np.take_along_axis(mag, k[..., None, :, :], axis=-3)[..., 0, :, :]
    ok = np.asarray(sharing_ok, dtype=bool)
    first = np.argmin(ok, axis=-1)
    x_b0 = np.asarray(x_b0, dtype=float)
    slack = (x_b0 <= 0.0) if check_slack else np.zeros(x_b0.shape, dtype=bool)
    strained = strain_exceeds(rules, strain)
    if check_slack:
        strained = strained & (x_b0 > 0.0)
    with np.errstate(invalid="ignore"):
        ks = np.argmax(np.where(np.isnan(strain), -np.inf, strain), axis=-2)
    strain_max = np.take_along_axis(strain, ks[..., None, :], axis=-2)[..., 0, :]
    fibre = np.zeros_like(strain) if fibre_strain is None else np.asarray(fibre_strain, dtype=float)
    with np.errstate(invalid="ignore"):
        kf = np.argmax(np.where(np.isnan(fibre), np.inf, np.abs(fibre)), axis=-2)
    fibre_max = np.take_along_axis(fibre, kf[..., None, :], axis=-2)[..., 0, :]
    push_impulse = np.zeros(x_b0.shape) if push_impulse is None else np.asarray(push_impulse, dtype=float)
    push = ~np.isfinite(push_impulse) | (push_impulse > rules.max_push_impulse)
    if tension_jumps is None:
        jumps = {"size": np.zeros(x_b0.shape), "time": np.full(x_b0.shape, np.nan), "work": np.zeros(x_b0.shape)}
        jumped = np.zeros(x_b0.shape, dtype=bool)
    else:
        jumps = {k: np.asarray(getattr(tension_jumps, k), dtype=float) for k in ("size", "time", "work")}
        jumped = np.asarray(tension_jumps.any, dtype=bool)
    arm_fails = moment_arm_matrix_fails(arms)
    tension_fails, tension_peak, tension_time, limit = _tension_rule(rules, tension, weight, t, strained.shape)
    tension_fails &= ~np.any(arm_fails, axis=-1)  # a moment arm that changes sign explains its tension
    grf_z = np.asarray(grf_z)
    kg = int(np.argmin(grf_z))
    return Verdict(
        moment_arm=arm_fails,
        arm_min=arm_min,
        arm_time=t[k],
        sharing=~np.all(ok, axis=-1),
        sharing_count=np.sum(~ok, axis=-1),
        sharing_time=t[first],
        lift_off=bool(np.any(grf_negative(grf_z))),
        grf_min=float(grf_z[kg]),
        grf_time=float(t_stance[kg]),
        slack=slack,
        x_b0=x_b0,
        x_m0=np.asarray(x_m0, dtype=float),
        x_a0=np.broadcast_to(np.asarray(x_a0, dtype=float), x_b0.shape),
        plan_reasons=tuple(plan_reasons),
        strain=strained,
        strain_max=strain_max,
        strain_time=t[ks],
        max_strain=float(rules.max_strain),
        unphysical=unphysical(x_b0, *results),
        sharing_rule=sharing_rule,
        fibre=fibre_strain_exceeds(rules, fibre),
        fibre_max=fibre_max,
        fibre_time=t[kf],
        max_fibre_strain=float(rules.max_fibre_strain),
        push=push & bool(rules.strict),
        push_impulse=push_impulse,
        max_push_impulse=float(rules.max_push_impulse),
        jump=jumped & bool(rules.strict),
        jump_size=jumps["size"],
        jump_time=jumps["time"],
        jump_work=jumps["work"],
        tension=tension_fails,
        tension_peak=tension_peak,
        tension_time=tension_time,
        max_tension=float(rules.max_tension),
        tension_limit=limit,
    )


def _tension_rule(rules, tension, weight, t, shape) -> tuple:
    """The tension rule's mask, signed peak and its time, each of ``shape`` (..., m), and the limit, N.

    A NaN tension is left to the unphysical rule (not finite), so it is not counted here."""
    if tension is None:
        zero = np.zeros(shape)
        return np.zeros(shape, dtype=bool), zero, zero, float("inf")
    limit = float(rules.max_tension) * float(weight)
    tension = np.asarray(tension, dtype=float)
    mag = np.where(np.isnan(tension), -np.inf, np.abs(tension))
    k = np.argmax(mag, axis=-2)
    peak = np.take_along_axis(tension, k[..., None, :], axis=-2)[..., 0, :]
    with np.errstate(invalid="ignore"):
        fails = np.abs(peak) > limit
    return (
        np.broadcast_to(fails, shape).copy(),
        np.broadcast_to(peak, shape).copy(),
        np.broadcast_to(t[k], shape).copy(),
        limit,
    )


def reasons(v: Verdict, labels, joints, detail: bool = True) -> list[str]:
    """Why one gait is infeasible (empty: feasible), rendered from its verdict (no batch axes).

    Parameters
    ----------
    v : Verdict of one gait (:meth:`Verdict.at`)
    labels : the muscles' labels (muscle i is "muscle {labels[i]}")
    joints : the names of the moment-arm matrix's columns
    detail : bool
        True: the long form of a gait, with the numbers that decided each rule (in the order
        moment arms, sharing, lift-off, slack lengths, the plan's strict rules, strain, fibre
        strain, unphysical); False: the short form of a sweep's row (moment arms, slack lengths,
        lift-off, the plan's strict rules, strain, fibre strain, unphysical, sharing).
    """
    spans_one = np.sum((v.arm_min > 0.0) | v.moment_arm, axis=-1) <= 1  # (m,): no joint to name
    arm, slack, strain = [], [], []
    for i, j in np.argwhere(v.moment_arm):
        if not detail:
            text = f"muscle {labels[i]}: moment arm changes sign or vanishes"
            if not arm or arm[-1] != text:
                arm.append(text)
            continue
        on = "" if spans_one[i] else f" on {joints[j]}"
        arm.append(
            f"muscle {labels[i]}: moment arm{on} changes sign or vanishes "
            f"(|dx_m/dq| = {v.arm_min[i, j]:.3g} m/rad at t = {v.arm_time[i, j]:.4f} s)"
        )
    for i in np.nonzero(v.slack)[0]:
        slack.append(
            f"muscle {labels[i]}: tendon slack length x_b0 = {v.x_b0[i]:.4g} m is not positive (the muscle is "
            f"{v.x_m0[i]:.4g} m long at the start, x_a0 = {v.x_a0[i]:g} m): give this "
            "muscle a shorter x_a0 or its own x_b0"
            if detail
            else f"muscle {labels[i]}: tendon slack length not positive"
        )
    for i in np.nonzero(v.strain)[0]:
        if not detail:
            strain.append(f"muscle {labels[i]}: tendon strain above the limit")
        elif np.isnan(v.strain_max[i]) or v.x_b0[i] <= 0.0:
            strain.append(f"muscle {labels[i]}: tendon slack length not positive (no strain is defined)")
        else:
            strain.append(
                f"muscle {labels[i]}: tendon strain {v.strain_max[i]:.4g} > {v.max_strain:g} "
                f"(at t = {v.strain_time[i]:.4f} s)"
            )
    for i in np.nonzero(v.fibre)[0]:
        strain.append(
            f"muscle {labels[i]}: fibre strain (x_a - x_a0) / x_a0 = {v.fibre_max[i]:.4g} beyond "
            f"+-{v.max_fibre_strain:g} (at t = {v.fibre_time[i]:.4f} s)"
            if detail
            else f"muscle {labels[i]}: fibre strain beyond the limit"
        )
    for i in np.nonzero(v.push)[0]:
        strain.append(
            f"muscle {labels[i]}: the tension-only contractile element pushes (impulse "
            f"{v.push_impulse[i]:.4g} N s > {v.max_push_impulse:g} N s)"
            if detail
            else f"muscle {labels[i]}: contractile element pushes"
        )
    for i in np.nonzero(v.jump)[0]:
        strain.append(
            f"muscle {labels[i]}: tension jumps {v.jump_size[i]:+.4g} N between samples "
            f"(at t = {v.jump_time[i]:.4f} s; {v.sharing_rule} switches solution): COT_Fh does not count its "
            f"work ({v.jump_work[i]:.4g} J at the contractile element without the damper; with c1 > 0 the jump "
            "needs an impulsive contractile force and its damper's work is unbounded)"
            if detail
            else f"muscle {labels[i]}: tension jumps between samples"
        )
    for i in np.nonzero(v.tension)[0]:
        strain.append(
            f"muscle {labels[i]}: tension {v.tension_peak[i]:.4g} N at t = {v.tension_time[i]:.4f} s is beyond "
            f"{v.max_tension:g} body weights ({v.tension_limit:.4g} N): no muscle gives it (a moment arm close "
            "to zero carries the torque)"
            if detail
            else f"muscle {labels[i]}: tension beyond the limit"
        )
    unphys = [UNPHYSICAL_REASON] if v.unphysical else []
    if not detail:
        lift = ["stance vertical ground reaction negative"] if v.lift_off else []
        shared = [SHARING_REASON] if v.sharing else []
        return arm + slack + lift + list(v.plan_reasons) + strain + unphys + shared
    lift = (
        [
            f"stance vertical ground reaction negative ({v.grf_min:.6g} N at t = {v.grf_time:.4f} s): "
            "the toe would lift off"
        ]
        if v.lift_off
        else []
    )
    shared = (
        [
            f"{v.sharing_rule}: no tensions within the muscles' limits produce the torques at "
            f"{int(v.sharing_count)} samples (first at t = {float(v.sharing_time):.4f} s)"
        ]
        if v.sharing
        else []
    )
    return arm + shared + lift + slack + list(v.plan_reasons) + strain + unphys
