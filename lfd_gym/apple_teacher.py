"""The apple task's demonstrator in action space: a human wrist path turned into arm commands.

``lfd_gym/AppleReach-v0`` has no physical teacher (``supported=True`` only steadies the apple);
its demonstrations are the human wrist paths of :mod:`lfd_gym.human_demos`. The apple paper
("LfD phase") moves them to the robot: "the start and goal points of each axis were defined
based on robot position", so a path keeps its shape but starts at the robot's grasp site at home
and ends at the apple's centre (the grasp position). :class:`WristPathFollower` is the robot's
via-point controller of ``baselines.apple_stages.ArmExecutor`` (the Motoman's role), run in the
env's own 10 s episode: it plays such a path as ``AppleReach-v0``'s Cartesian commands, closed
loop on the observation, so the (observation, action) pairs it produces are the demonstration in
the id's action space.

* **Retargeting** (:func:`retarget_path`): d'(i) = d(i) + (1 − u_i)(y0 − d(0)) + u_i (g − d(N−1)),
  u_i = i / (N − 1): the demonstrated displacement from the straight start-goal line is kept and
  the ends move to the robot's start y0 and goal g (the DMP of Eqs. (1)-(4) without a
  (g − y0) factor in f does the same to a path: a moved goal shifts it, ``baselines.dmp``).
* **Timing**: the 24 via points are due every ``duration / 23`` s (5.75 s in all, 0.25 s per
  via point, so the peak speed of a human reach profile stays under the arm's 0.25 m/s at
  action 1 for the paths of ``human_demos``); between via points the reference moves linearly.
* **Command** per control step: the segment's velocity plus ``track_gain`` times the position
  error; the gripper turns from its home orientation to the grasp orientation
  (:func:`grasp_rotation`: up axis on the stem, approach axis the demonstration's approach made
  perpendicular to the stem) along a minimum-jerk profile over the first half of the movement,
  tracked with ``orient_gain``; after the last via point it holds it and closes the gripper.
  Commands beyond the action box are clipped to it (the arm's speed limit; documented, as the
  env itself clips nothing).

Written by hand: the paper's procedure (the follower is ArmExecutor's law, a few lines).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lfd_gym.human_demos import (
    HumanDemo,
    _matrix_to_rotvec,
    _min_jerk,
    _rotvec_to_matrix,
    human_demonstrations,
)

__all__ = ["WristPathFollower", "grasp_rotation", "retarget_path"]

FOLLOW_DURATION = 5.75  # s, the 24 via points of a path (0.25 s apart)
TRACK_GAIN = 2.0  # 1/s, position feedback (baselines.apple_stages.TRACK_GAIN)
ORIENT_GAIN = 2.0  # 1/s, orientation feedback
ORIENT_FRACTION = 0.5  # the grasp orientation is reached by this fraction of the movement


def grasp_rotation(stem_direction: np.ndarray, approach: np.ndarray) -> np.ndarray:
    """Gripper frame for a grasp: columns up (the stem), closing, approach.

    Parameters
    ----------
    stem_direction : array, shape (3,)
        Stem direction (apple -> branch).
    approach : array, shape (3,)
        Desired approach direction; its component along the stem is removed.

    Returns
    -------
    R : array, shape (3, 3)
        Columns x = up, y = closing = z × x, z = approach (the ``grasp`` site's axes).
    """
    up = np.asarray(stem_direction, dtype=float)
    up = up / np.linalg.norm(up)
    a = np.asarray(approach, dtype=float)
    a = a - (a @ up) * up
    norm = np.linalg.norm(a)
    if not np.isfinite(norm) or norm < 1e-6:
        raise ValueError(f"approach must not be parallel to the stem, got {approach}")
    a /= norm
    return np.column_stack([up, np.cross(a, up), a])


def retarget_path(path: np.ndarray, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """A demonstrated path moved to start at ``start`` and end at ``goal`` (module docstring).

    Parameters
    ----------
    path : array, shape (n_points, 3)
        The demonstration d(i) (any length unit).
    start, goal : array, shape (3,)
        The robot's start y0 and goal g, in the path's unit.

    Returns
    -------
    array, shape (n_points, 3)
        d(i) + (1 − u_i)(y0 − d(0)) + u_i (g − d(N−1)), u_i = i / (N − 1).
    """
    d = np.asarray(path, dtype=float)
    if d.ndim != 2 or d.shape[1] != 3 or len(d) < 2 or not np.all(np.isfinite(d)):
        raise ValueError(f"path must be a finite array of shape (n_points >= 2, 3), got {d.shape}")
    u = np.linspace(0.0, 1.0, len(d))[:, None]
    return d + (1.0 - u) * (np.asarray(start) - d[0]) + u * (np.asarray(goal) - d[-1])


class WristPathFollower:
    """``policy(obs, info) -> action`` of ``AppleReach-v0`` following one human demonstration.

    At the episode's first step (``info`` is then ``reset``'s, with ``apple_position`` and
    ``stem_direction``) it records the six demonstrations of :func:`human_demonstrations`
    (``demo_seed``) for this apple, takes number ``index``, and moves its 24 points to the
    grasp site's position at reset and the apple centre (:func:`retarget_path`). Every step it
    reads the grasp site and the gripper axes from the observation (indices 12-20).

    Parameters
    ----------
    index : int
        Which of the six demonstrations (A-side, A-front, B-side, B-front, C-side, C-front).
    demo_seed : int
        Seed of :func:`human_demonstrations`.
    control_dt, max_linear_speed, max_angular_speed : float
        The env's (``env.unwrapped``).
    duration : float
        s over which the via points are played (``FOLLOW_DURATION``); a multiple of
        ``23 control_dt``.

    Attributes
    ----------
    demo : HumanDemo or None
        The demonstration followed (after the first step).
    reference : array, shape (n_steps + 1, 3) or None
        The reference position (m) at the reset and after each control step (the retargeted
        path, then its end): the trajectory a faithful replay passes through.
    """

    def __init__(
        self,
        index: int,
        demo_seed: int,
        *,
        control_dt: float,
        max_linear_speed: float,
        max_angular_speed: float,
        duration: float = FOLLOW_DURATION,
    ) -> None:
        self.index = int(index) % 6
        self.demo_seed = int(demo_seed)
        self.dt = float(control_dt)
        per_via = duration / 23 / self.dt
        if abs(per_via - round(per_via)) > 1e-9 or round(per_via) < 1:
            raise ValueError(f"duration / 23 must be a multiple of control_dt, got {duration}")
        self.duration = float(duration)
        self._per_via = round(per_via)
        self._scale = np.array([max_linear_speed] * 3 + [max_angular_speed] * 3)
        self.demo: HumanDemo | None = None
        self._via: np.ndarray | None = None
        self.reference: np.ndarray | None = None

    @staticmethod
    def _frame(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grasp-site position and gripper frame (columns up, closing, approach) from ``obs``."""
        approach, up = obs[15:18], obs[18:21]
        return obs[12:15], np.column_stack([up, np.cross(approach, up), approach])

    def _begin(self, obs: np.ndarray, info: dict[str, Any]) -> None:
        apple = np.asarray(info["apple_position"], dtype=float)
        stem = np.asarray(info["stem_direction"], dtype=float)
        self.demo = human_demonstrations(self.demo_seed, apple_position=apple)[self.index]
        p0, self._R_home = self._frame(obs)
        self._via = retarget_path(self.demo.trajectory / 1000.0, p0, apple)
        R_goal = grasp_rotation(stem, self.demo.approach)
        self._turn = _matrix_to_rotvec((R_goal @ self._R_home.T)[None])[0]
        t = np.arange(self._per_via * 23 + 1) / self._per_via
        i = np.minimum(t.astype(int), 22)
        self.reference = self._via[i] + (t - i)[:, None] * (self._via[i + 1] - self._via[i])

    def __call__(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        k = int(info.get("_step", 0))
        if k == 0 or self._via is None:
            self._begin(obs, info)
        via, n_move, h = self._via, self._per_via * 23, self.duration / 23
        p, R = self._frame(obs)
        if k < n_move:
            i = k // self._per_via
            frac = (k - i * self._per_via) / self._per_via
            ref = via[i] + frac * (via[i + 1] - via[i])
            v = (via[i + 1] - via[i]) / h + TRACK_GAIN * (ref - p)
            s = float(
                _min_jerk(np.array(min(1.0, (k + 1) * self.dt / (ORIENT_FRACTION * self.duration))))
            )
            grip = -1.0
        else:
            v, s, grip = TRACK_GAIN * (via[-1] - p), 1.0, 1.0
        R_ref = _rotvec_to_matrix((s * self._turn)[None])[0] @ self._R_home
        w = ORIENT_GAIN * _matrix_to_rotvec((R_ref @ R.T)[None])[0]
        a = np.clip(np.concatenate([v, w]) / self._scale, -1.0, 1.0)
        return np.append(a, grip).astype(np.float32)
