"""What a replay shows, sampled in wall-clock time: configurations, muscle ends and colours, ground reaction.

Pure NumPy and Pinocchio (no meshcat): the live viewer, the HTML export and the movies all
draw these frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import jets
from ..actuation import PathModel
from ..errors import ParameterError
from ..gait import GaitResult
from ..model import Robot, com_jet
from ..params import check_type
from ..plan import swap_legs

FPS = 60
LEVELS = 5  # colour intensity levels per sign of the tension
PULL = np.array([0.85, 0.1, 0.1])  # tension
PUSH = np.array([0.1, 0.25, 0.9])  # compression
GRF_SCALE = 0.5 / 650.0  # metres of arrow per newton (half a metre per body weight)
VIEW_AHEAD = 0.15  # m: the view centre is this far ahead of the hip ...
VIEW_HEIGHT = 0.5  # m: ... and at this height


@dataclass(frozen=True, kw_only=True)
class ReplayFrames:
    """The animation, sampled at FPS frames per second of wall-clock time.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Gait time of each frame, s (from the start of the first step).
    q : ndarray, shape (n, 6)
        Configurations with the physical leg order (legs swapped on odd steps), m, rad.
    muscle_ends : ndarray, shape (n, 4, 2, 2)
        Both ends (x, z) of muscles 1..4 (roles of the step they belong to), m.
    tension : ndarray, shape (n, 4)
        Muscle tensions, N.
    grf : ndarray, shape (n, 2)
        Ground reaction (x, z), N (zero in flight).
    toe : ndarray, shape (n, 2)
        Where the ground reaction acts (the stance toe), m.
    stance : ndarray of bool, shape (n,)
    com_path : ndarray, shape (m, 2)
        The planned centre of mass over all steps, m.
    duration : float
        Wall-clock length of the animation, s.
    """

    t: np.ndarray
    q: np.ndarray
    muscle_ends: np.ndarray
    tension: np.ndarray
    grf: np.ndarray
    toe: np.ndarray
    stance: np.ndarray
    com_path: np.ndarray
    duration: float


def _check_playback(speed, steps, name: str = "speed") -> None:
    """The playback rate ``speed`` (named ``name`` in the error: the functions' ``speed``, the
    command's --playback) and the step count."""
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ParameterError("steps", steps, "must be a positive integer")
    if isinstance(speed, bool) or not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
        raise ParameterError(name, speed, "must be a finite number > 0")


MAX_FRAMES = 200_000  # about 55 min at 60 frames per second


def _check_frames(result, steps: int, speed: float, fps: int = FPS) -> int:
    """Frames per step; ParameterError when the whole animation would exceed MAX_FRAMES."""
    check_type("result", result, GaitResult, optional=False)
    t_step = float(result.plan.flight.t[-1])
    per_step = t_step / speed * fps
    total = steps * per_step
    if not total <= MAX_FRAMES:
        raise ParameterError(
            "steps / speed",
            (steps, speed),
            f"{total:.3g} frames at {fps} fps; at most {MAX_FRAMES} can be shown",
            f"{steps} / {speed:g}",
        )
    return max(2, int(math.ceil(per_step)))


def replay_frames(result, robot: Robot, steps: int = 1, speed: float = 1.0, fps: int = FPS) -> ReplayFrames:
    """Sample ``steps`` consecutive steps of a gait for display.

    Step k is the planned step moved forward by k step lengths, with the legs swapped on
    odd k. Between samples of the plan, positions are interpolated linearly.
    """
    _check_playback(speed, steps)
    if isinstance(fps, bool) or not isinstance(fps, int) or fps < 1:
        raise ParameterError("fps", fps, "must be a positive integer")
    n_step = _check_frames(result, steps, speed, fps)
    plan = result.plan
    L = plan.template.step_length
    t_plan = np.concatenate([plan.stance.t, plan.flight.t[1:]])
    q_plan = np.concatenate([plan.stance.q, plan.flight.q[1:]])
    tension_plan = np.concatenate([result.stance.forces.tension, result.flight.forces.tension[1:]])
    t_step = float(plan.flight.t[-1])
    local = np.linspace(0.0, t_step, n_step, endpoint=False)
    interp = lambda x: np.stack([np.interp(local, t_plan, x[:, k]) for k in range(x.shape[1])], axis=1)  # noqa: E731
    q_role = interp(q_plan)
    tension = interp(tension_plan)
    stance = local <= plan.stance.t[-1]
    grf = np.where(
        stance[:, None], interp(np.concatenate([result.dynamics.grf, np.zeros((len(plan.flight.t) - 1, 2))])), 0.0
    )
    ends_role = PathModel(robot, result.arrangement).sites(q_role)  # every muscle between its two sites
    qs, ends, toes, ts = [], [], [], []
    for k in range(steps):
        shift = np.zeros(6)
        shift[0] = k * L
        q_k = q_role + shift
        qs.append(swap_legs(q_k) if k % 2 else q_k)
        e = ends_role.copy()
        e[..., 0] += k * L
        ends.append(e)
        toes.append(np.tile([k * L, 0.0], (len(local), 1)))
        ts.append(local + k * t_step)
    cx, cz = com_jet(robot.chain, jets.Jet(q_plan[None]))  # the planned COM, all samples at once
    one = np.stack([cx.value, cz.value], axis=1)
    com = np.concatenate([one + np.array([k * L, 0.0]) for k in range(steps)])
    return ReplayFrames(
        t=np.concatenate(ts),
        q=np.concatenate(qs),
        muscle_ends=np.concatenate(ends),
        tension=np.tile(tension, (steps, 1)),
        grf=np.tile(grf, (steps, 1)),
        toe=np.concatenate(toes),
        stance=np.tile(stance, steps),
        com_path=com,
        duration=steps * n_step / fps,
    )


def tension_levels(tension: np.ndarray, scale: float) -> np.ndarray:
    """Colour level of each tension: 0..LEVELS-1 pulling, LEVELS..2 LEVELS-1 pushing."""
    mag = np.clip(np.abs(tension) / scale, 0.0, 1.0) if scale > 0 else np.zeros_like(tension)
    level = np.minimum((mag * LEVELS).astype(int), LEVELS - 1)
    return np.where(tension >= 0.0, level, LEVELS + level)


def level_colour(level: int) -> np.ndarray:
    """RGB in [0, 1]: the base colour lightened for small magnitudes, darkened for large.

    Every level keeps a contrast of at least 5:1 against white (WCAG relative luminance), so
    low tensions show on the white background of the viewer, the GIF and printed slides.
    """
    base = PULL if level < LEVELS else PUSH
    u = ((level % LEVELS) + 1) / LEVELS
    light, dark = 0.8 * base + 0.2, 0.5 * base
    return (1.0 - u) * light + u * dark
