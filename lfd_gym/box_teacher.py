"""Kinesthetic teacher of the bimanual box lift (``lfd_gym/BoxLift-v0``, ``supported=True``).

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section IV-A:
"The robot was given two demonstrations of a bimanual grasping task using kinaesthetic
teaching. In the first demonstration, the robot's right hand made contact with the box first.
In the second demonstration, the left hand made the first contact with the object. In both
demonstrations, the object was subsequently grasped with both hands and lifted up from the
table. The trajectories were sampled at 10 Hz."

In kinesthetic teaching a person moves the arms while the impedance controller holds them
compliantly; what the robot records is the change of its desired trajectory (the paper's
action). Here the teacher is that person: it looks at the object once per segment and moves
each hand's impedance target (position and yaw of the palm) along minimum-jerk segments,

1. the first hand from home to a stand-off pose ``standoff`` (m) outside the object's face on
   its side, turned to the face (yaw = object yaw), then to ``contact_gap`` (m) from the face
   (within the paper's 1 cm contact distance: phase 2 or 5);
2. after ``dwell`` seconds the second hand does the same (phase 3); with ``push`` > 0 the
   first hand's target goes ``push`` (m) into its face first (over ``contact_duration``), so it
   pushes the object toward the other hand before the dwell (the object slides about
   ``push - contact_gap``; 0, the default, only touches);
3. both targets go ``squeeze_depth`` (m) into the faces while the fingers close to
   ``closure``: the impedance springs squeeze the object (K x (gap + depth), about 40 N);
4. both targets rise by ``lift_height`` over ``lift_duration`` seconds (phase 4) and hold.

Segment durations follow from the distance and the teacher's peak hand speed ``peak_speed``
(m/s; a minimum-jerk segment of length L and duration T peaks at 1.875 L / T), never faster
than the action's limits, so no action is clipped. ``BoxLiftTeacher.sample(demonstration,
rng)`` draws one demonstration's variation (timing, speed, grasp offsets, squeeze, closure,
lift), the paper's demonstrations differing as two people's would.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

#: The paper's two demonstrations: which hand touches the object first.
DEMONSTRATIONS: tuple[str, ...] = ("right-first", "left-first")

# Ranges of the variation between demonstrations (uniform).
_ONSET = (0.3, 0.8)  # s, the teacher starts moving after the reset
_PEAK_SPEED = (0.12, 0.18)  # m/s, peak hand speed on the approach
_CONTACT_DURATION = (0.8, 1.1)  # s, stand-off to contact
_DWELL = (0.5, 1.0)  # s, one hand on the object before the other moves
_SQUEEZE_DEPTH = (0.02, 0.03)  # m, impedance target inside the face
_SQUEEZE_DURATION = (0.6, 1.0)  # s
_CLOSURE = (0.10, 0.25)  # finger closure while squeezing (0 open .. 1 closed)
_LIFT_HEIGHT = (0.10, 0.14)  # m
_LIFT_DURATION = (1.2, 1.8)  # s
_HEIGHT_OFFSET = (-0.01, 0.01)  # m, palm height about the object's grasp height
_ALONG_OFFSET = (-0.07, -0.03)  # m, palm centre along the face (towards the robot: < 0)
_STANDOFF = 0.08  # m, stand-off distance outside the face
_CONTACT_GAP = 0.004  # m, palm-to-face distance at "contact" (< 1 cm)
_PAUSE = 0.3  # s, both hands on the object before the squeeze


def min_jerk(tau: float) -> float:
    """Minimum-jerk progress s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau clipped to [0, 1]."""
    tau = min(max(tau, 0.0), 1.0)
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


@dataclass
class TeachingScene:
    """What the teacher sees at a decision: the object and the robot's impedance targets.

    Attributes
    ----------
    time : float
        s since the reset.
    object_position : array, shape (3,)
        Object centre (m, world).
    object_yaw : float
        Object yaw (rad, about world z).
    half_width : float
        Half the object's width along its grasp axis (its y axis), m.
    grasp_height : float
        Height of the grasp above the table top (m).
    table_height : float
        m, world z of the table top.
    round_object : bool
        The object is round about z (the hands approach along world y, yaw 0).
    desired : array, shape (2, 4)
        Current impedance targets (x, y, z, yaw) of the right and left palm.
    home : array, shape (2, 4)
        Home targets of the right and left palm.
    """

    time: float
    object_position: np.ndarray
    object_yaw: float
    half_width: float
    grasp_height: float
    table_height: float
    round_object: bool
    desired: np.ndarray
    home: np.ndarray


@dataclass
class _Segment:
    start_time: float
    kind: str  # "standoff", "contact", "push", "squeeze", "lift"
    duration: float | None = None
    start: np.ndarray | None = None
    end: np.ndarray | None = None


@dataclass
class BoxLiftTeacher:
    """A person guiding both arms through the bimanual grasp and lift (see the module doc).

    Parameters
    ----------
    first_hand : int
        0: the right hand touches first ("right-first", phases 1-2-3-4); 1: the left
        ("left-first", phases 1-5-3-4).
    onset, peak_speed, contact_duration, dwell, squeeze_depth, squeeze_duration : float
        The demonstration's variation (units in the module constants), with:
    closure, lift_height, lift_duration, height_offset, along_offset : float
        The rest of it.
    max_speed, max_yaw_rate : float
        The robot's target-speed limits (m/s, rad/s; the environment sets them to 90 % of its
        action's limits): segments are slowed down to respect them, so no action is clipped.
    push : float
        m the first hand's target goes into its face after contact (step 2 of the module doc;
        the environment's ``demonstration_push``; not drawn by :meth:`sample`).
    """

    first_hand: int
    onset: float
    peak_speed: float
    contact_duration: float
    dwell: float
    squeeze_depth: float
    squeeze_duration: float
    closure: float
    lift_height: float
    lift_duration: float
    height_offset: float
    along_offset: float
    max_speed: float = 0.225
    max_yaw_rate: float = 0.45
    push: float = 0.0
    _plan: list[list[_Segment]] = field(default_factory=list, repr=False)
    _squeeze_time: float = field(default=math.inf, repr=False)

    @classmethod
    def sample(cls, demonstration: str, rng: np.random.Generator) -> BoxLiftTeacher:
        """One demonstration's teacher; ``demonstration`` is one of ``DEMONSTRATIONS``."""
        if demonstration not in DEMONSTRATIONS:
            raise ValueError(
                f"demonstration must be one of {DEMONSTRATIONS}, got {demonstration!r}"
            )

        def u(r: tuple[float, float]) -> float:
            return float(rng.uniform(*r))

        return cls(
            first_hand=DEMONSTRATIONS.index(demonstration),
            onset=u(_ONSET),
            peak_speed=u(_PEAK_SPEED),
            contact_duration=u(_CONTACT_DURATION),
            dwell=u(_DWELL),
            squeeze_depth=u(_SQUEEZE_DEPTH),
            squeeze_duration=u(_SQUEEZE_DURATION),
            closure=u(_CLOSURE),
            lift_height=u(_LIFT_HEIGHT),
            lift_duration=u(_LIFT_DURATION),
            height_offset=u(_HEIGHT_OFFSET),
            along_offset=u(_ALONG_OFFSET),
        )

    def params(self) -> dict[str, float]:
        """The teacher's parameters (numbers only, for ``Demo.teacher``)."""
        return {k: float(v) for k, v in asdict(self).items() if not k.startswith("_")}

    # ------------------------------------------------------------------ geometry
    def face_target(self, scene: TeachingScene, hand: int, inset: float) -> np.ndarray:
        """Palm target (x, y, z, yaw) ``inset`` m inside hand ``hand``'s face (< 0: outside).

        The right hand (0) takes the face at -y of the object frame, the left (1) the face at
        +y; the palm normal points into the object.
        """
        yaw = 0.0 if scene.round_object else scene.object_yaw
        c, s = math.cos(yaw), math.sin(yaw)
        ey = np.array([-s, c, 0.0])  # object y axis (world)
        ex = np.array([c, s, 0.0])
        side = -1.0 if hand == 0 else 1.0
        into = -side * ey
        p = scene.object_position + side * scene.half_width * ey + inset * into
        p = p + self.along_offset * ex
        p[2] = scene.table_height + scene.grasp_height + self.height_offset
        return np.array([p[0], p[1], p[2], yaw])

    # ------------------------------------------------------------------ plan
    def _start_plan(self) -> None:
        self._plan = [[], []]
        first, second = self.first_hand, 1 - self.first_hand
        self._plan[first] = [_Segment(self.onset, "standoff")]
        self._plan[second] = []
        self._squeeze_time = math.inf

    def _segment_end(self, seg: _Segment, scene: TeachingScene, hand: int) -> np.ndarray:
        if seg.kind == "standoff":
            return self.face_target(scene, hand, -_STANDOFF)
        if seg.kind == "contact":
            return self.face_target(scene, hand, -_CONTACT_GAP)
        if seg.kind == "squeeze":
            return self.face_target(scene, hand, self.squeeze_depth)
        if seg.kind == "push":
            return self.face_target(scene, hand, self.push)
        if seg.kind == "lift":
            return scene.desired[hand] + np.array([0.0, 0.0, self.lift_height, 0.0])
        raise AssertionError(seg.kind)

    def _duration(self, seg: _Segment) -> float:
        """Segment duration (s): the demonstration's, but never faster than ``max_speed`` and
        ``max_yaw_rate`` at the minimum-jerk peak (1.875 x the mean rate)."""
        dist = float(np.linalg.norm(seg.end[:3] - seg.start[:3]))
        turn = abs(float(seg.end[3] - seg.start[3]))
        if seg.kind == "standoff":
            own = max(0.5, 1.875 * dist / self.peak_speed)
        else:
            own = {
                "contact": self.contact_duration,
                "push": self.contact_duration,
                "squeeze": self.squeeze_duration,
                "lift": self.lift_duration,
            }[seg.kind]
        return max(own, 1.875 * dist / self.max_speed, 1.875 * turn / self.max_yaw_rate)

    def _next(self, seg: _Segment, hand: int, end_time: float) -> None:
        """Append what follows ``seg`` of ``hand`` (ending at ``end_time``) to the plan."""
        first = hand == self.first_hand
        if seg.kind == "standoff":
            self._plan[hand].append(_Segment(end_time, "contact"))
        elif seg.kind == "contact" and first and self.push > 0.0:
            self._plan[hand].append(_Segment(end_time, "push"))
        elif (seg.kind == "contact" and first) or seg.kind == "push":
            self._plan[1 - hand].append(_Segment(end_time + self.dwell, "standoff"))
        elif seg.kind == "contact":
            self._squeeze_time = end_time + _PAUSE
            for h in (0, 1):
                self._plan[h].append(_Segment(self._squeeze_time, "squeeze"))
        elif seg.kind == "squeeze":
            self._plan[hand].append(_Segment(end_time, "lift"))

    def targets(self, scene: TeachingScene) -> np.ndarray:
        """Impedance targets (2, 4) at ``scene.time``; starts segments that begin by then."""
        if scene.time <= 0.0 or not self._plan:
            self._start_plan()
        out = scene.desired.copy()
        for hand in (0, 1):
            for seg in list(self._plan[hand]):
                if seg.start_time > scene.time + 1e-9:
                    continue
                if seg.start is None:
                    seg.start = scene.desired[hand].copy()
                    seg.end = self._segment_end(seg, scene, hand)
                    seg.duration = self._duration(seg)
                    self._next(seg, hand, seg.start_time + seg.duration)
                tau = (scene.time - seg.start_time) / seg.duration
                out[hand] = seg.start + min_jerk(tau) * (seg.end - seg.start)
        return out

    @property
    def lift_time(self) -> float:
        """s after the reset at which the lift starts (inf until the squeeze is planned)."""
        return self._squeeze_time + self.squeeze_duration

    def closure_at(self, time: float) -> float:
        """Finger closure (0 open .. 1 closed) at ``time``: ramps up during the squeeze."""
        return self.closure * min_jerk((time - self._squeeze_time) / self.squeeze_duration)

    def action(
        self, scene: TeachingScene, control_dt: float, position_step: float, yaw_step: float
    ) -> np.ndarray:
        """The env action moving the targets to where the teacher has them one step later.

        Returns an array of shape (10,): per hand (right, left) the target change
        ``(dx, dy, dz) / position_step``, ``dyaw / yaw_step`` and the closure ``2 c - 1``.
        """
        later = TeachingScene(**{**scene.__dict__, "time": scene.time + control_dt})
        nxt = self.targets(later)
        a = np.zeros(10)
        for hand in (0, 1):
            delta = nxt[hand] - scene.desired[hand]
            a[5 * hand : 5 * hand + 3] = delta[:3] / position_step
            a[5 * hand + 3] = delta[3] / yaw_step
            a[5 * hand + 4] = 2.0 * self.closure_at(later.time) - 1.0
        if np.abs(a).max() > 1.0 + 1e-9:
            raise RuntimeError(f"the teacher moved faster than the action allows: {a}")
        return np.clip(a, -1.0, 1.0)  # rounding only (checked above)
