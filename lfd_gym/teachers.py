"""Teachers: the human assistance of the *supported* condition, as forces in the physics.

In the phase-transfer-sequence paper (Section IV) a person lifts the robot by both lower arms to
teach the sit-up, and holds both arms to teach the walk. Here a teacher is a small stateful
object that an environment calls before each sensor sample; it writes its forces into
``data.qfrc_applied`` with ``mujoco.mj_applyFT``.

A teacher's hands follow a minimum-jerk path and pull the robot's grip points towards them
through a saturating spring-damper (a person's arm is compliant and has finite strength):

    F = clip_norm(K (p_teacher(t) - p_grip) - D v_grip, F_max)

Teachers vary their timing and force from demonstration to demonstration (``sample(rng)``):
that variation is the non-stationarity the paper is about.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

from lfd_gym.envs.child_humanoid import min_jerk

# Ranges of the sit-up teacher's variation between demonstrations.
_SITUP_ONSET = (0.10, 0.20)  # s, start of the lift after the episode start
_SITUP_DURATION = (0.55, 0.80)  # s, duration of the teacher's hand motion
_SITUP_STIFFNESS = (600.0, 1000.0)  # N/m, teacher's arm stiffness
_SITUP_MAX_FORCE = (80.0, 120.0)  # N per hand, teacher's strength
_SITUP_REACH = (0.24, 0.30)  # m, final hand position in front of the hips (towards the feet)
_SITUP_LIFT = (0.27, 0.33)  # m, final hand height above the hips
_SITUP_ARC_HEIGHT = 0.60  # m, height above the hips of the control point of the lifting arc


def _hold(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    state: dict,
    targets: np.ndarray,
    stiffness: float,
    damping: float,
    max_force: float,
    lift_force: float = 0.0,
) -> None:
    """The teachers' grip: F = clip_norm(K (target - p) - D v + lift e_z, F_max) at each grip site.

    ``state`` holds the grip ``sites``, their ``bodies``, the previous positions ``prev`` and time
    ``prev_t`` (the velocity is their finite difference over one sensor period); it is updated.
    """
    t = float(data.time)
    dt = max(t - state["prev_t"], 1e-9)
    torque = np.zeros(3)
    for k, (site, body) in enumerate(zip(state["sites"], state["bodies"], strict=True)):
        p = data.site_xpos[site].copy()
        v = (p - state["prev"][k]) / dt
        f = stiffness * (targets[k] - p) - damping * v
        if lift_force:
            f[2] += lift_force
        norm = float(np.linalg.norm(f))
        if norm > max_force:
            f *= max_force / norm
        mujoco.mj_applyFT(model, data, f, torque, p, body, data.qfrc_applied)
        state["prev"][k] = p
    state["prev_t"] = t


@dataclass
class SitUpTeacher:
    """A person lifting the lying robot to sitting by both lower arms.

    Parameters
    ----------
    onset : float
        Time (s) at which the teacher starts to lift.
    duration : float
        Duration (s) of the teacher's hand motion from the robot's grip points to the final
        hand position.
    stiffness : float
        Stiffness K (N/m) of the teacher's hold.
    damping : float
        Damping D (N s/m) of the teacher's hold.
    max_force : float
        Largest force (N) per hand.
    reach : float
        Final hand position in front of the robot's hips, towards its feet (m).
    lift : float
        Final hand height above the robot's hips (m).
    """

    onset: float = 0.15
    duration: float = 0.65
    stiffness: float = 800.0
    damping: float = 40.0
    max_force: float = 100.0
    reach: float = 0.27
    lift: float = 0.30
    _state: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @classmethod
    def sample(cls, rng: np.random.Generator) -> SitUpTeacher:
        """A teacher with timing and force drawn from the documented ranges."""
        return cls(
            onset=float(rng.uniform(*_SITUP_ONSET)),
            duration=float(rng.uniform(*_SITUP_DURATION)),
            stiffness=float(rng.uniform(*_SITUP_STIFFNESS)),
            damping=40.0,
            max_force=float(rng.uniform(*_SITUP_MAX_FORCE)),
            reach=float(rng.uniform(*_SITUP_REACH)),
            lift=float(rng.uniform(*_SITUP_LIFT)),
        )

    def params(self) -> dict[str, float]:
        """The teacher's parameters as a plain dict (for ``info`` and demonstration metadata)."""
        return {k: v for k, v in asdict(self).items() if not k.startswith("_")}

    @property
    def end_time(self) -> float:
        """Time (s) at which the teacher's hands reach their final position."""
        return self.onset + self.duration

    def begin(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Grab the robot: remember the grip points and the final hand positions."""
        sites = [model.site(f"{s}_grip").id for s in "lr"]
        bodies = [int(model.site_bodyid[i]) for i in sites]
        hips = 0.5 * (data.body("l_thigh").xpos + data.body("r_thigh").xpos)
        start = np.array([data.site_xpos[i] for i in sites])
        goal = np.array([hips + np.array([self.reach, y, self.lift]) for y in (0.11, -0.11)])
        via = np.array([hips + np.array([0.0, y, _SITUP_ARC_HEIGHT]) for y in (0.12, -0.12)])
        self._state = {
            "sites": sites,
            "bodies": bodies,
            "start": start,
            "goal": goal,
            "via": via,
            "prev": start.copy(),
            "prev_t": float(data.time),
        }

    def hand_targets(self, t: float) -> np.ndarray:
        """Teacher hand positions (m), shape (2, 3), at time ``t``.

        The hands move along a quadratic Bezier arc (start, a point 0.6 m above the hips, final
        position) with minimum-jerk timing: first up, then towards the robot's feet.
        """
        st = self._state
        s = min_jerk((t - self.onset) / self.duration) if t > self.onset else 0.0
        return (1 - s) ** 2 * st["start"] + 2 * (1 - s) * s * st["via"] + s**2 * st["goal"]

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Write the teacher's forces for the coming sensor period into ``data.qfrc_applied``."""
        st = self._state
        t = float(data.time)
        data.qfrc_applied[:] = 0.0
        if t < self.onset:
            st["prev"] = np.array([data.site_xpos[i] for i in st["sites"]])
            st["prev_t"] = t
            return
        _hold(model, data, st, self.hand_targets(t), self.stiffness, self.damping, self.max_force)


# Ranges of the walk teacher's variation between demonstrations.
_WALK_ONSET = (0.10, 0.20)  # s, start of the first pull after the episode start
_WALK_PERIOD = (0.38, 0.42)  # s, between two pulls (alternating arms)
_WALK_LIFT = (0.05, 0.07)  # m, how far a pulled hand is raised
_WALK_SWAY = (0.04, 0.05)  # m, how far both hands sway towards the pulled arm's side
_WALK_CARRY = (30.0, 40.0)  # N per hand, part of the robot's weight the teacher carries
_WALK_PULL_DURATION = (0.16, 0.24)  # s, up and down of one pull
_WALK_SPEED = (0.22, 0.25)  # m/s, the teacher's hands lead the robot forward at this speed
_WALK_STIFFNESS = (1000.0, 1500.0)  # N/m, teacher's hold
_WALK_MAX_FORCE = (90.0, 110.0)  # N per hand, teacher's strength
_WALK_LEAD_RAMP = 0.2  # s, the hands accelerate to the walking speed over this time


@dataclass
class WalkTeacher:
    """A person walking the standing robot by both lower arms (Section IV, Figs. 5 and 11a).

    The teacher holds the robot's grip points (``l_grip``/``r_grip``) with compliant hands
    (the saturating spring-damper of this module, plus an upward ``carry`` force per hand: the
    teacher bears part of the robot's weight, as an adult walking a toddler does) that lead the
    robot forward at ``speed`` and steady it. Every ``period`` seconds it pulls one hand up by
    ``lift`` for ``pull_duration``, alternating arms (``first`` arm first), and sways both hands
    by ``sway`` towards the pulled arm's side, moving the robot's weight onto that leg. The
    robot's reactive leg controller (``WalkEnv``) answers each pull by stepping with the
    opposite leg. The hand targets are in ``hand_targets(t)``; ``sample(rng)`` varies timing,
    reach and force between demonstrations.

    Parameters
    ----------
    onset : float
        Time (s) of the first pull; the hands start leading forward at the same time.
    period : float
        Time (s) between the starts of two pulls.
    n_pulls : int
        Number of pulls (steps asked for).
    first : str
        ``"left"`` or ``"right"``: the arm pulled first.
    lift : float
        Height (m) by which a pulled hand is raised.
    sway : float
        Distance (m) by which both hands sway towards the pulled arm's side during a pull and
        stay there until the next pull (shifting the robot's weight onto that side's leg).
    carry : float
        Upward force (N) per hand with which the teacher holds part of the robot's weight.
    pull_duration : float
        Duration (s) of one pull, up and down (a sin^2 bump).
    speed : float
        Forward speed (m/s) of the teacher's hands.
    stiffness : float
        Stiffness K (N/m) of the teacher's hold.
    damping : float
        Damping D (N s/m) of the teacher's hold.
    max_force : float
        Largest force (N) per hand.
    """

    onset: float = 0.15
    period: float = 0.40
    n_pulls: int = 4
    first: str = "left"
    lift: float = 0.06
    sway: float = 0.045
    carry: float = 35.0
    pull_duration: float = 0.20
    speed: float = 0.235
    stiffness: float = 1250.0
    damping: float = 20.0
    max_force: float = 100.0
    _state: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.first not in ("left", "right"):
            raise ValueError(f"first must be 'left' or 'right', got {self.first!r}")

    @classmethod
    def sample(cls, rng: np.random.Generator) -> WalkTeacher:
        """A teacher with timing and force drawn from the documented ranges."""
        return cls(
            onset=float(rng.uniform(*_WALK_ONSET)),
            period=float(rng.uniform(*_WALK_PERIOD)),
            lift=float(rng.uniform(*_WALK_LIFT)),
            sway=float(rng.uniform(*_WALK_SWAY)),
            carry=float(rng.uniform(*_WALK_CARRY)),
            pull_duration=float(rng.uniform(*_WALK_PULL_DURATION)),
            speed=float(rng.uniform(*_WALK_SPEED)),
            stiffness=float(rng.uniform(*_WALK_STIFFNESS)),
            max_force=float(rng.uniform(*_WALK_MAX_FORCE)),
        )

    def params(self) -> dict[str, float | int | str]:
        """The teacher's parameters as a plain dict (for ``info`` and demonstration metadata)."""
        return {k: v for k, v in asdict(self).items() if not k.startswith("_")}

    def pull_times(self) -> list[tuple[float, str]]:
        """Start time (s) and arm of each pull."""
        other = {"left": "right", "right": "left"}
        arms = [self.first if k % 2 == 0 else other[self.first] for k in range(self.n_pulls)]
        return [(self.onset + k * self.period, arm) for k, arm in enumerate(arms)]

    def begin(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Take hold of the robot: remember its grip points."""
        sites = [model.site(f"{s}_grip").id for s in "lr"]
        start = np.array([data.site_xpos[i] for i in sites])
        self._state = {
            "sites": sites,
            "bodies": [int(model.site_bodyid[i]) for i in sites],
            "start": start,
            "prev": start.copy(),
            "prev_t": float(data.time),
        }

    def hand_targets(self, t: float) -> np.ndarray:
        """Teacher hand positions (m), shape (2, 3) (left, right), at time ``t``."""
        targets = self._state["start"].copy()
        u = t - self.onset
        if u > 0.0:
            r = _WALK_LEAD_RAMP
            targets[:, 0] += self.speed * (0.5 * u * u / r if u < r else u - 0.5 * r)
        side = 0.0
        for t_k, arm in self.pull_times():
            tau = (t - t_k) / self.pull_duration
            if tau <= 0.0:
                break
            to = self.sway if arm == "left" else -self.sway
            side += (to - side) * min_jerk(tau)
            if tau < 1.0:
                targets[0 if arm == "left" else 1, 2] += self.lift * np.sin(np.pi * tau) ** 2
        targets[:, 1] += side
        return targets

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Write the teacher's forces for the coming sensor period into ``data.qfrc_applied``."""
        st = self._state
        t = float(data.time)
        data.qfrc_applied[:] = 0.0
        _hold(
            model,
            data,
            st,
            self.hand_targets(t),
            self.stiffness,
            self.damping,
            self.max_force,
            lift_force=self.carry,
        )
