"""The DMP library of the bimanual paper: one motor primitive per demonstrated phase transition.

Paper: *Towards Learning Hierarchical Skills for Multi-Phase Manipulation Tasks*, Section III
(A: DMPs in task frames, B: learning them with REPS on the multi-phase model) and IV-B (the
three libraries of Fig. 4). One DMP per transition observed in the demonstrations,
``TRANSITIONS``: 1->2 (right hand to the box), 1->5 (left hand), 2->3 (left hand, the right on
the box), 5->3 (right hand, the left on the box), 3->4 (both hands: squeeze and lift). Phases
carry the paper's names (Fig. 3), given to the model's phases by the demonstrations' Viterbi
paths (:func:`name_phases`: right-first runs 1-2-3-4, left-first 1-5-3-4).

**Task frames** (III-A): "the current hand pose was used as the task frame if the hand was
already in contact with the object [...]. Otherwise, the robot computed the task frame by
sampling different hand poses and evaluating them based on their contact features. The hand
pose with the highest likelihood of transitioning to the goal phase was then selected."
Here (:func:`task_frames`): a hand in contact (3->4) keeps its current target pose; an
approaching hand's candidates are palm poses on its face of the box (right: the -y face, left
the +y face, turned to the face, at the grasp height), ``N_CANDIDATES`` offsets along the face;
each candidate is scored by ``p(rho' = rho_g | s, rho)`` with the state ``s`` the current one but
the hand's contact features and fingertip distances those of the demonstrations on entering
the goal phase. (The features hold no positions, so candidates that differ only in position
score alike; ties go to the first, the demonstrations' mean offset.) A DMP is a trajectory of the
moving hands' impedance targets (x, y, z, yaw) in their task frames (position rotated by the
frame's yaw, yaw relative), and for 3->4 also both hands' finger closures; the approaching DMPs
keep the fingers open.

**Learning** (III-B, IV-B): the shape weights' initial mean ``mu_w0`` is imitation of the
demonstrated segments (``baselines.dmp.dmp_imitate``, their mean where two demonstrations show
the transition); the goal's initial mean the task frame's origin (3->4: 10 cm above it), which is
the whole "imitation only" library. REPS (``baselines.reps.REPS``, epsilon = 0.5) then learns the
goal (10 updates of 50 episodes) and the weights (10 updates of 100) of the dimensions whose
effect the model's state shows (:meth:`DMPLibrary.explored`: the positions and closures, not the
hands' yaw, which no state column holds; the yaw keeps the imitation), each episode scored
on the STARHMM as forward model from ``n_starts`` start states (the reward averaged over them),
the reward per step ``p(rho_{t+1} = rho_g | s_{t+1}, rho_t)`` "discounted over time by the
probability of transitioning to a phase other than rho_0 or rho_g", minus a squared cost on the
actions and on the goal's deviation from the frame's origin (:func:`episode_return`).
``variant="stochastic"``: states and phases sampled from the model; ``variant="map"`` (the
paper's third library): "the MAP state transitions and keeping the phase fixed". Start states
of the 1->2 and 1->5 DMPs are reset states with random box poses; those of the later DMPs are
the end states of the learned previous DMP's MAP rollouts in the model ("Once a motor primitive
has been learned, it can be executed using the learned model to get the starting states for the
next phase").

**The fingertip distances in the forward model** (issue 22). The paper's state is the box's
pose, the hands' positions and the contact features; the fingertip-to-box distances are features
``phi(s)`` of it (IV-A). This package's state carries them as columns (``baselines.box_model``)
so that a sampled state has its features, and the STARHMM first rolled them forward like any
column, by linear per-phase dynamics. Those dynamics are fitted on distances that the env caps at
0.1 m, so for most of an approach they predict a steady fall where the real distance does not
move: on the approaches of Fig. 4 the model's nearest fingertip reached 0 (median -7 to -39 mm)
while the palm was still 18-32 cm from its face (the real fingertips: 100 mm, the cap), and the
roll-out ended 140-375 mm "inside" the box. REPS then learned on a contact the model announced
before the hand got there, and the MAP libraries lifted 0 of 50. :func:`rollout_model` therefore
recomputes them after every step from the state it rolled forward (:class:`TipDistances`): the
palm's gap to its side of the object (:func:`palm_gap`: to the face, bounded by the face's
extent, so a palm above the box or beside its end is not touching it) minus a per-fingertip
offset fitted on the demonstrations, clipped to [0, 0.1] m, which reproduces the
demonstrations' distances to 3-4 mm RMS.

**Contact constraints in the forward model** (issue 22, move-left). The paper's state
transitions are linear per phase (II-A), and its conclusion names "explicitly enforcing each
phase's contact constraints" as the model's next step. A linear model cannot hold a one-sided
contact: fitted on demonstrations in which a palm moves the box, its box follows the palm both
ways, and nothing stops a rolled-forward palm from passing into the box. After every step the
roll-out therefore holds the contacts of its phase (:func:`enforce_contacts`, ``PHASE_CONTACTS``:
1 none, 2 the right hand, 5 the left, 3 and 4 both): where a single hand is on the object the
object's step toward that palm is removed (it pushes, it cannot pull), and a palm that would
pass into its side moves the object along the side's normal instead (the smallest palm gap of
the demonstrations, ``min_gap``, is the contact). ``constrain_contacts = False`` turns this off,
for measuring it (``results/boxlift_push``).

Constants where the paper is silent are module constants (exploration scales, costs, DMP
durations). Hand-written: the library logic (the paper's contribution); DMPs, REPS and the
STARHMM are this project's modules.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import groupby
from typing import Any

import numpy as np

from baselines.box_model import PALM_COLUMNS, BoxFeatures
from baselines.dmp import ALPHA_V, BETA_V, dmp_imitate, dmp_rollout
from baselines.reps import REPS

__all__ = [
    "TRANSITIONS",
    "VARIANTS",
    "DMPLibrary",
    "PrimitiveParams",
    "TipDistances",
    "enforce_contacts",
    "episode_return",
    "name_phases",
    "task_frames",
]

#: Demonstrated transitions (paper's phase names) -> the hands that move (0 right, 1 left).
TRANSITIONS: dict[tuple[int, int], tuple[int, ...]] = {
    (1, 2): (0,),
    (1, 5): (1,),
    (2, 3): (1,),
    (5, 3): (0,),
    (3, 4): (0, 1),
}
#: The hands on the object in each phase (Fig. 3's phases are their contacts: 1 none, 2 the
#: right hand, 5 the left, 3 both, 4 both with the object off the table); the forward model's
#: contact constraints act on them (:func:`enforce_contacts`).
PHASE_CONTACTS: dict[int, tuple[int, ...]] = {1: (), 2: (0,), 5: (1,), 3: (0, 1), 4: (0, 1)}
VARIANTS: tuple[str, ...] = ("imitation", "stochastic", "map")
CONTROL_DT = 0.1  # s, the env's decision period (10 Hz)
POSITION_STEP, YAW_STEP = 0.025, 0.05  # the env's action scales (m, rad per step at 1)
LIFT = 0.10  # m: the imitation goal of 3->4 is 10 cm above the task frame (IV-B)
N_CANDIDATES = 5  # task-frame candidates along the face
#: Gaussian basis functions per DMP dimension. The paper gives no number; the apple paper's 10
#: (a 24-sample reach) leave the imitated 1->2 / 1->5 approaches (about 85 samples: stand-off,
#: then the slow contact stage) 14 mm / 8 mm short of the demonstrated end along the approach
#: axis, the axis the contact test is on; 20 overshoot by 3 / 1.4 mm, 30 end within 0.2 mm
#: (``boxlift_fig4.approach_end_error_mm``; issue 22).
N_BASIS = 30
CANDIDATE_SPACING = 0.02  # m between candidates
_SCORE_TIE = 1e-9  # candidate transition probabilities this close count as tied
#: Exploration standard deviations of the goal per dim kind (m, rad, closure).
GOAL_SIGMA = {"pos": 0.02, "yaw": 0.1, "closure": 0.15}
#: Exploration of the weights: the path change a weight's standard deviation makes, per kind.
WEIGHT_PATH_SIGMA = {"pos": 0.01, "yaw": 0.05, "closure": 0.05}
ACTION_COST = 1e-3  # per step, on |a|^2 of the env action
GOAL_COST = 0.01  # on |(g - g0) / GOAL_SIGMA|^2
#: DMP dimension kinds REPS explores (:meth:`DMPLibrary.explored`). Not the hands' yaw (issue
#: 22): the model's state holds the hands' positions (the paper's IV-A) and a yaw turns the hand
#: about its palm centre (0.4 rad moves it about 1 mm, ``results/boxlift_explore``), so no
#: state column shows the yaw; whatever the fitted dynamics make of a yaw step is the share of
#: the position steps it is collinear with in the demonstrations (R^2 = 1 on every approach),
#: and in the lift, which never turns a hand, the model's return is flat in it. REPS's yaw goals
#: walked with its sampling noise and twisted the box out of the palms (the libraries learned
#: with every dimension explored, and with their yaws set back: ``results/boxlift_explore``).
EXPLORED_KINDS: tuple[str, ...] = ("pos", "closure")
GOAL_UPDATES, GOAL_EPISODES = 10, 50  # IV-B
WEIGHT_UPDATES, WEIGHT_EPISODES = 10, 100  # IV-B


def _check_transition(transition: Any) -> tuple[int, int]:
    t = tuple(int(v) for v in transition)
    if t not in TRANSITIONS:
        raise ValueError(f"transition must be one of {tuple(TRANSITIONS)}, got {transition!r}")
    return t  # type: ignore[return-value]


def _dim_kinds(transition: tuple[int, int]) -> list[str]:
    hands = TRANSITIONS[transition]
    kinds = ["pos", "pos", "pos", "yaw"] * len(hands)
    return kinds + (["closure"] * 2 if transition == (3, 4) else [])


def name_phases(predicted: Sequence[np.ndarray], kinds: Sequence[str], min_run: int = 3) -> dict:
    """Name the model's phases by the demonstrations' Viterbi paths (paper's Fig. 3 names).

    The right-first demonstrations run through 1-2-3-4, the left-first through 1-5-3-4: the
    model phase most often first is 1, most often last 4, the one most often before 4 is 3
    (runs shorter than ``min_run`` frames ignored); of the others, the one with the most frames
    in the right-first demonstrations is 2, then the one with the most in the left-first is 5.

    Parameters
    ----------
    predicted : list of arrays of int
        Viterbi phases (0-based) of each demonstration.
    kinds : list of str
        ``"right-first"`` or ``"left-first"`` per demonstration.

    Returns
    -------
    dict
        paper name (1-5) -> model phase (0-based).

    Raises
    ------
    ValueError
        If the runs do not show the demonstrated structure (the model's phases do not map to
        the five contact phases).
    """
    if len(predicted) != len(kinds) or not predicted:
        raise ValueError("predicted and kinds must be non-empty and of the same length")
    seqs: dict[str, list[list[int]]] = {"right-first": [], "left-first": []}
    for p, kind in zip(predicted, kinds, strict=True):
        if kind not in seqs:
            raise ValueError(f"kinds must hold 'right-first' or 'left-first', got {kind!r}")
        runs = [k for k, g in groupby(np.asarray(p).tolist()) if len(list(g)) >= min_run]
        seqs[kind].append([k for k, _ in groupby(runs)])
    every = [s for ss in seqs.values() for s in ss]

    def vote(values: list[int]) -> int:
        return int(np.bincount(values).argmax())

    names = {1: vote([s[0] for s in every]), 4: vote([s[-1] for s in every])}
    names[3] = vote([s[-2] for s in every if len(s) >= 2])
    for kind, name in (("right-first", 2), ("left-first", 5)):
        # the phase (other than 1, 3, 4 and the one named already) with the most frames
        frames = np.zeros(max(int(np.max(p)) for p in predicted) + 1)
        for p, k in zip(predicted, kinds, strict=True):
            if k == kind:
                frames += np.bincount(np.asarray(p), minlength=len(frames))
        frames[list(names.values())] = -1
        if frames.max() <= 0:
            raise ValueError(f"the {kind} demonstrations show no phase of their own (phase {name})")
        names[name] = int(frames.argmax())
    if len(set(names.values())) != 5:
        raise ValueError(f"the demonstrations do not show five distinct phases: {names}")
    return names


@dataclass
class PrimitiveParams:
    """One DMP of the library: a transition's goal and weights (in its task frame).

    Attributes
    ----------
    transition : (int, int)
    goal : array, shape (n_dims,)
    weights : array, shape (n_dims, n_basis)
    n_steps : int
    history : list of float
        Mean model return of the search distribution's samples per REPS update (empty for
        imitation).
    """

    transition: tuple[int, int]
    goal: np.ndarray
    weights: np.ndarray
    n_steps: int
    history: list[float] = field(default_factory=list)

    @property
    def duration(self) -> float:
        """s covered by the DMP's samples."""
        return (self.n_steps - 1) * CONTROL_DT


# ----------------------------------------------------------------------------- geometry
def _rot(yaw: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


def to_frame(poses: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """World poses (..., 4) (x, y, z, yaw) -> task-frame coordinates of ``frame`` (4,)."""
    p = np.asarray(poses, dtype=np.float64)
    out = p - frame
    out[..., :2] = (p[..., :2] - frame[:2]) @ _rot(frame[3])  # R^T (p - o), row form
    return out


def from_frame(coords: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """Task-frame coordinates (..., 4) -> world poses."""
    c = np.asarray(coords, dtype=np.float64)
    out = c + frame
    out[..., :2] = c[..., :2] @ _rot(frame[3]).T + frame[:2]
    return out


def _box_pose(state: np.ndarray) -> tuple[np.ndarray, float]:
    q = state[3:7]
    yaw = math.atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] ** 2 + q[3] ** 2))
    return state[0:3], yaw


def face_pose(state: np.ndarray, hand: int, along: float, geometry: dict[str, float]) -> np.ndarray:
    """Palm pose (x, y, z, yaw) on hand ``hand``'s face of the box in ``state``, ``along`` m
    along the face (box x axis), at the grasp height (``geometry``: ``half_width``,
    ``grasp_z`` = world z of the grasp, ``round``: a round object, approached along world y
    as the teacher does)."""
    centre, yaw = _box_pose(state)
    if geometry.get("round", False):  # a round object has no faces: approach along world y
        yaw = 0.0
    ex = np.array([math.cos(yaw), math.sin(yaw)])
    ey = np.array([-math.sin(yaw), math.cos(yaw)])
    side = -1.0 if hand == 0 else 1.0
    xy = centre[:2] + side * geometry["half_width"] * ey + along * ex
    return np.array([xy[0], xy[1], geometry["grasp_z"], yaw])


def task_frames(
    model: Any,
    names: dict[int, int],
    state: np.ndarray,
    transition: tuple[int, int],
    targets: np.ndarray,
    geometry: dict[str, float],
    contact_template: dict[int, np.ndarray],
) -> np.ndarray:
    """Task frame (x, y, z, yaw) of each moving hand, ``array, shape (n_hands, 4)`` (III-A).

    Parameters
    ----------
    model : STARHMM
    names : dict
        Paper phase -> model phase.
    state : array, shape (45,)
        The current state (``baselines.box_model``).
    transition : (int, int)
    targets : array, shape (2, 4)
        Current impedance targets of both hands (x, y, z, yaw).
    geometry : dict
        ``half_width``, ``grasp_z``, ``along`` (the demonstrations' mean offset along the face).
    contact_template : dict
        hand -> state columns 13-44 (contacts, finger PCA, distances) of the demonstrations on
        entering the goal phase, used to score a candidate pose.
    """
    transition = _check_transition(transition)
    a, b = transition
    frames = []
    for hand in TRANSITIONS[transition]:
        if transition == (3, 4):  # in contact: the current pose
            frames.append(targets[hand].copy())
            continue
        offsets = geometry["along"] + CANDIDATE_SPACING * np.array([0, -1, 1, -2, 2])
        cands = np.array([face_pose(state, hand, u, geometry) for u in offsets[:N_CANDIDATES]])
        s = np.repeat(state[None], len(cands), axis=0)
        s[:, PALM_COLUMNS[3 * hand : 3 * hand + 3]] = cands[:, :3]
        s[:, 13:45] = contact_template[hand]
        p = model.transition_prob(s, np.full(len(s), names[a]))[:, names[b]]
        # ties (to round-off: candidates that differ only in position score alike up to
        # 1e-16, which made argmax pick a candidate 4 cm off the demonstrations' offset for
        # 5->3, issue 22) go to the first, the demonstrations' mean offset
        frames.append(cands[int(np.flatnonzero(p >= p.max() - _SCORE_TIE)[0])])
    return np.array(frames)


def episode_return(
    model: Any,
    states: np.ndarray,
    phases: np.ndarray,
    start_phase: int,
    goal_phase: int,
    actions: np.ndarray,
) -> np.ndarray:
    """Model return of rolled-out episodes (Section III-B), one per episode.

    ``sum_t q_t p(rho_{t+1} = rho_g | s_{t+1}, rho_t) - ACTION_COST sum_t |a_t|^2`` with
    ``q_t = prod_{t' < t} (1 - p(rho_{t'+1} not in {rho_0, rho_g} | s_{t'+1}, rho_{t'}))``.

    Parameters
    ----------
    states : array, shape (n_episodes, T + 1, 45)
    phases : array of int, shape (n_episodes, T)
        Model phases (0-based) governing each step.
    start_phase, goal_phase : int
        Model phases rho_0 and rho_g.
    actions : array, shape (n_episodes, T, 10)
    """
    n, T = phases.shape
    s_next = states[:, 1:].reshape(n * T, -1)
    p = model.transition_prob(s_next, phases.reshape(-1)).reshape(n, T, -1)
    goal = p[:, :, goal_phase]
    keep = p[:, :, start_phase] + (goal if goal_phase != start_phase else 0.0)
    other = np.clip(1.0 - keep, 0.0, 1.0)
    q = np.cumprod(np.concatenate([np.ones((n, 1)), 1.0 - other[:, :-1]], axis=1), axis=1)
    return (q * goal).sum(axis=1) - ACTION_COST * np.square(actions).sum(axis=(1, 2))


#: The env's cap of the fingertip-to-object distances (m; ``BoxLift-v0`` obs 110-119).
DIST_CAP = 0.1
#: State columns of the fingertip distances of each hand (right, left; thumb..little).
TIP_COLUMNS: tuple[tuple[int, ...], tuple[int, ...]] = (tuple(range(34, 39)), tuple(range(39, 44)))


def _face(states: np.ndarray, hand: int, geometry: dict[str, float]):
    """Hand ``hand``'s palm against its side of the object in ``states`` ``(..., 45)``: the
    signed gap to the side's plane (or surface, round) ``normal``, how far the palm is beyond
    the side's extent ``over`` (>= 0; 0: in front of it) and the side's inward normal in the
    world's xy plane ``inward`` ``(..., 2)`` (the direction the palm pushes the object in)."""
    s = np.asarray(states, dtype=np.float64)
    d = s[..., 7 + 3 * hand : 9 + 3 * hand] - s[..., 0:2]
    over_z = np.maximum(np.abs(s[..., 9 + 3 * hand] - s[..., 2])
                        - geometry.get("half_height", np.inf), 0.0)  # fmt: skip
    if geometry.get("round", False):
        r = np.sqrt(np.square(d).sum(axis=-1))
        normal = r - geometry["half_width"]
        inward = -d / np.maximum(r, 1e-9)[..., None]
        return normal, over_z, inward
    q = s[..., 3:7]
    yaw = np.arctan2(2 * (q[..., 0] * q[..., 3] + q[..., 1] * q[..., 2]),
                     1 - 2 * (q[..., 2] ** 2 + q[..., 3] ** 2))  # fmt: skip
    side = -1.0 if hand == 0 else 1.0
    c, sn = np.cos(yaw), np.sin(yaw)
    normal = side * (d[..., 1] * c - d[..., 0] * sn) - geometry["half_width"]
    along = d[..., 0] * c + d[..., 1] * sn
    over_x = np.maximum(np.abs(along) - geometry.get("half_length", np.inf), 0.0)
    inward = -side * np.stack([-sn, c], axis=-1)
    return normal, np.hypot(over_x, over_z), inward


def palm_gap(states: np.ndarray, hand: int, geometry: dict[str, float]) -> np.ndarray:
    """Signed gap (m, > 0 outside) of hand ``hand``'s palm centre to its side of the object in
    ``states`` ``(..., 45)``.

    A box: the gap to its face's plane (the right hand's face is -y of the box frame, the
    left's +y) where the palm is in front of the face, else the distance to the face's nearest
    edge: the face is ``2 half_length`` long (box x) and ``2 half_height`` high about the box
    centre (keys absent: unbounded). A round object (``geometry["round"]``): the radial gap,
    likewise bounded in height. Issue 22: with the plane alone (this package before), a palm
    20 cm above the box or beside its end read as touching it, the model's features (the
    fingertip distances, :class:`TipDistances`) did not change with an approach's height, and
    REPS's height goals walked off the box (a learned 1->5 ended 40 mm from it, 20 cm high).
    """
    normal, over, _ = _face(states, hand, geometry)
    return np.where(over > 0.0, np.hypot(np.maximum(normal, 0.0), over), normal)


def enforce_contacts(
    states: np.ndarray,
    prev: np.ndarray,
    geometry: dict[str, float],
    min_gap: float,
    touching: np.ndarray,
) -> np.ndarray:
    """The contact constraints of a palm on the object, on model states rolled one step
    forward (in place; returns ``states``).

    The paper's model has linear state transitions per phase (Section II-A) and names
    "explicitly enforcing each phase's contact constraints" as its next step (Section V); a
    linear model cannot hold a unilateral contact: fitted on demonstrations in which a palm
    pushes the box, it also lets that palm pull the box back (``results/boxlift_push``: the
    left palm, on the box's +y face, "pulls" it 56 mm left), and it lets a palm move into the
    object. Two constraints, per hand, on the object's xy position (issue 22):

    1. *No pulling*: where exactly one hand is on the object (``touching`` ``(..., 2)``, bool,
       right and left: the contacts of the roll-out's phase, ``PHASE_CONTACTS``), the
       object's step along that palm's outward normal is removed (a single palm pushes, it
       cannot drag; with both hands on it, the grasp, the fitted step stands).
    2. *No penetration*: a palm in front of its side whose gap is below ``min_gap`` (the
       smallest palm gap of the demonstrations: how close a palm centre gets to a surface it
       touches) moves the object along that side's inward normal by the difference.

    The object's orientation and height are the fitted model's (a push off the face's centre
    would turn the box; not modelled).
    """
    step = states[..., 0:2] - prev[..., 0:2]
    touching = np.asarray(touching, dtype=bool)
    for hand in (0, 1):
        alone = touching[..., hand] & ~touching[..., 1 - hand]
        if not alone.any():  # phases 1, 3 and 4: nothing to remove (most roll-out steps)
            continue
        _, _, inward = _face(prev, hand, geometry)
        along = np.einsum("...i,...i->...", step, inward)
        step = step - np.where(alone & (along < 0.0), along, 0.0)[..., None] * inward
    states[..., 0:2] = prev[..., 0:2] + step
    push = np.zeros_like(step)
    for hand in (0, 1):
        normal, over, inward = _face(states, hand, geometry)
        deficit = np.where(over > 0.0, 0.0, np.maximum(min_gap - normal, 0.0))
        push = push + deficit[..., None] * inward
    states[..., 0:2] += push
    return states


class TipDistances:
    """The fingertip distances of a state as a feature of its object pose and palm positions.

    ``d_f = clip(palm_gap - c_f, 0, DIST_CAP)`` per fingertip ``f`` of each hand, ``c_f`` the
    median of ``palm_gap - d_f`` over the demonstrations' samples with ``d_f`` in (5, 95) mm
    (where neither bound holds it; about -5 mm: the fingertips reach past the palm's centre).
    See the module docstring (issue 22) for why the forward model needs it.

    Parameters
    ----------
    offsets : array, shape (2, 5)
        ``c_f`` (m), right and left hand, thumb..little.
    """

    def __init__(self, offsets: np.ndarray) -> None:
        offsets = np.asarray(offsets, dtype=np.float64)
        if offsets.shape != (2, 5) or not np.isfinite(offsets).all():
            raise ValueError(f"offsets must be a finite array of shape (2, 5), got {offsets.shape}")
        self.offsets = offsets

    @classmethod
    def fit(cls, states: np.ndarray, geometry: dict[str, float]) -> TipDistances:
        """Offsets from demonstration states ``(N, 45)`` of the object of ``geometry``."""
        states = np.asarray(states, dtype=np.float64)
        offsets = np.zeros((2, 5))
        for hand in (0, 1):
            gap = palm_gap(states, hand, geometry)
            for f, col in enumerate(TIP_COLUMNS[hand]):
                d = states[:, col]
                inside = (d > 0.005) & (d < DIST_CAP - 0.005)
                if not inside.any():
                    lim = 1000 * DIST_CAP - 5
                    raise ValueError(f"states: no sample with fingertip column {col} between "
                                     f"5 and {lim:.0f} mm to fit its offset")  # fmt: skip
                offsets[hand, f] = np.median(gap[inside] - d[inside])
        return cls(offsets)

    def __call__(self, states: np.ndarray, geometry: dict[str, float]) -> np.ndarray:
        """Overwrite the fingertip columns of ``states`` ``(..., 45)`` in place; return it."""
        for hand in (0, 1):
            gap = palm_gap(states, hand, geometry)[..., None]
            states[..., list(TIP_COLUMNS[hand])] = np.clip(gap - self.offsets[hand], 0.0, DIST_CAP)
        return states


def rollout_model(
    model: Any,
    s0: np.ndarray,
    actions: np.ndarray,
    phase: int,
    *,
    stochastic: bool,
    rng: np.random.Generator,
    derive: Any = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Batched forward model: the STARHMM's ``sample`` for many episodes at once.

    Parameters
    ----------
    s0 : array, shape (n, 45)
    actions : array, shape (n, T, 10)
    phase : int
        rho_0 (model phase) of every episode.
    stochastic : bool
        Sample states and phases (``STARHMM.sample``); else MAP states and the phase fixed.
    derive : callable, optional
        ``derive(states, prev, phases)`` corrects the rolled-forward states ``(n, 45)`` in place
        after each step, given the states ``prev`` they were rolled from in model phases
        ``phases``, before the next phase is drawn from them (:meth:`DMPLibrary.derive`: the
        contact constraints, :func:`enforce_contacts`, then the fingertip distances,
        :class:`TipDistances`).

    Returns
    -------
    states : array, shape (n, T + 1, 45)
    phases : array of int, shape (n, T)
    """
    n, T, _ = actions.shape
    L = np.linalg.cholesky(model.Sigma_)
    states = np.empty((n, T + 1, s0.shape[1]))
    states[:, 0] = s0
    phases = np.empty((n, T), dtype=np.int64)
    rho = np.full(n, int(phase))
    ones = np.ones((n, 1))
    for t in range(T):
        phases[:, t] = rho
        x = np.concatenate([states[:, t], actions[:, t], ones], axis=1)
        mean = model.delta_ * states[:, t] + np.einsum("nij,nj->ni", model.W_[rho], x)
        if stochastic:
            mean = mean + np.einsum("nij,nj->ni", L[rho], rng.standard_normal(mean.shape))
        if derive is not None:
            derive(mean, states[:, t], rho)
        states[:, t + 1] = mean
        if stochastic and t + 1 < T:
            p = model.transition_prob(mean, rho)
            c = np.cumsum(p / p.sum(axis=1, keepdims=True), axis=1)
            rho = np.minimum((rng.random((n, 1)) > c).sum(axis=1), model.n_phases_ - 1)
    return states, phases


# ----------------------------------------------------------------------------- the library
class DMPLibrary:
    """The five transition DMPs, imitated from demonstrations and optionally improved by REPS.

    Parameters
    ----------
    model : STARHMM
        Fitted on the demonstrations (``baselines.box_model.fit_box_model``).
    features : BoxFeatures
        Its observation -> state pipeline.
    demos : list of Demo
        The demonstrations (``BoxLift-v0``, ``supported=True``).
    kinds : list of str
        ``"right-first"`` / ``"left-first"`` per demonstration.
    geometry : dict
        ``half_width`` (m) and ``grasp_z`` (world z of the grasp) of the box.
    seed : int

    Attributes
    ----------
    names : dict
        Paper phase -> model phase.
    primitives : dict
        transition -> :class:`PrimitiveParams` (after :meth:`imitate` / :meth:`learn`).
    """

    def __init__(
        self,
        model: Any,
        features: BoxFeatures,
        demos: Sequence[Any],
        kinds: Sequence[str],
        geometry: dict[str, float],
        *,
        seed: int = 0,
    ) -> None:
        if len(demos) != len(kinds) or not demos:
            raise ValueError("demos and kinds must be non-empty and of the same length")
        if not {"half_width", "grasp_z"} <= set(geometry):
            raise ValueError("geometry must hold 'half_width' and 'grasp_z' (m)")
        self.model, self.features = model, features
        self.demos, self.kinds = list(demos), list(kinds)
        self.geometry = dict(geometry)
        self.seed = int(seed)
        self.rng = np.random.default_rng(seed)
        self.states = [features.state(d.observations) for d in self.demos]
        acts = [np.asarray(d.actions, dtype=np.float64) for d in self.demos]
        self.paths = model.predict(self.states, acts)
        self.names = name_phases(self.paths, self.kinds)
        self._label = {m: k for k, m in self.names.items()}
        self._prepare_templates()
        self.tips = TipDistances.fit(np.concatenate(self.states), self.geometry)
        #: False: the roll-out keeps the model's own linear dynamics of the fingertip
        #: distances (before issue 22), for measuring what :class:`TipDistances` changes.
        self.derive_tips = True
        #: The smallest palm gap (m) of the demonstrations, a palm in front of its side of the
        #: object: how close a touching palm's centre comes (:func:`enforce_contacts`).
        faces = [_face(S, h, self.geometry) for S in self.states for h in (0, 1)]
        self.min_gap = min(float(np.min(np.where(over > 0, np.inf, normal)))
                           for normal, over, _ in faces)  # fmt: skip
        #: False: the roll-out leaves the object where the fitted dynamics put it (before
        #: issue 22's contact constraints), for measuring what :func:`enforce_contacts` changes.
        self.constrain_contacts = True
        self._touching = np.array([[h in PHASE_CONTACTS.get(self._label.get(m, 1), ())
                                    for h in (0, 1)] for m in range(model.n_phases_)])  # fmt: skip
        self.primitives: dict[tuple[int, int], PrimitiveParams] = {}

    def derive(
        self, states: np.ndarray, prev: np.ndarray | None = None, phases: Any = None
    ) -> np.ndarray:
        """Model states ``(n, 45)`` rolled one step forward from ``prev`` in model phases
        ``phases`` ``(n,)``, corrected in place for the object of :attr:`geometry`: the contact
        constraints of the phase (:func:`enforce_contacts`, where ``prev`` and ``phases`` are
        given), then the fingertip distances from the object's pose and the palms
        (:class:`TipDistances`)."""
        if prev is not None and phases is not None and self.constrain_contacts:
            touching = self._touching[np.asarray(phases, dtype=np.int64)]
            enforce_contacts(states, prev, self.geometry, self.min_gap, touching)
        return self.tips(states, self.geometry) if self.derive_tips else states

    # -- demonstrations --------------------------------------------------------------------
    def _labels(self, i: int) -> np.ndarray:
        """Paper phase of each observation of demonstration ``i`` (the first repeats)."""
        p = np.array([self._label.get(int(k), 0) for k in self.paths[i]])
        return np.r_[p[:1], p]

    def _prepare_templates(self) -> None:
        """Features of the demonstrations on entering each single-hand/both-hand phase, and the
        mean grasp offset along the face."""
        self.templates: dict[tuple[int, int], dict[int, np.ndarray]] = {}
        along = []
        for t in TRANSITIONS:
            rows = {}
            for i in range(len(self.demos)):
                lab = self._labels(i)
                hit = np.flatnonzero(lab == t[1])
                if t[0] in lab and hit.size:
                    rows.setdefault("s", []).append(self.states[i][hit[0]])
            if rows:
                mean = np.mean(rows["s"], axis=0)[13:45]
                self.templates[t] = {h: mean for h in (0, 1)}
        for i in range(len(self.demos)):
            obs = self.demos[i].observations
            lab = self._labels(i)
            for hand, phase in ((0, 2), (1, 5), (0, 3), (1, 3)):
                hit = np.flatnonzero(lab == phase)
                if hit.size:
                    s = self.states[i][hit[0]]
                    centre, yaw = _box_pose(s)
                    rel = to_frame(obs[hit[0], 27 + 4 * hand : 31 + 4 * hand],
                                   np.r_[centre, yaw])  # fmt: skip
                    along.append(rel[0])
        self.geometry.setdefault("along", float(np.mean(along)) if along else 0.0)

    def segment_bounds(self, transition: tuple[int, int]) -> list[tuple[int, int, int]]:
        """Where the demonstrated segments of ``transition`` lie: ``(demo, start, stop)``, from
        the moving hands' first motion in the start phase to where they come to rest in the
        goal phase (an approach: on the face, 3->4: at the lift's end); observations
        ``start..stop`` and actions ``start..stop - 1`` of demonstration ``demo``."""
        transition = _check_transition(transition)
        a, b = transition
        hands = TRANSITIONS[transition]
        out = []
        for i, d in enumerate(self.demos):
            lab = self._labels(i)
            obs = d.observations
            in_a = np.flatnonzero(lab == a)
            in_b = np.flatnonzero(lab == b)
            if not in_a.size or not in_b.size or in_b[0] < in_a[0]:
                continue
            cols = [c for h in hands for c in range(27 + 4 * h, 31 + 4 * h)]
            moving = np.abs(np.diff(obs[:, cols], axis=0)).max(axis=1) > 1e-6
            start = int(in_a[0] + np.argmax(moving[in_a[0] : in_b[0]]))
            # to where the moving hands come to rest in the goal phase: a segment cut at the
            # first frame of the goal phase ends in motion (the contact test fires on the
            # approach), which the DMP's vanishing forcing term cannot reproduce (issue 22)
            still = np.flatnonzero(~moving[in_b[0] :])
            stop = int(in_b[0] + (still[0] if still.size else len(obs) - 1 - in_b[0]))
            if stop > start + 2 and lab[start] == a:
                out.append((i, start, stop))
        return out

    def segments(self, transition: tuple[int, int]) -> list[tuple[np.ndarray, np.ndarray]]:
        """The demonstrated segments of ``transition`` (:meth:`segment_bounds`): (observations,
        states)."""
        return [
            (self.demos[i].observations[start : stop + 1], self.states[i][start : stop + 1])
            for i, start, stop in self.segment_bounds(transition)
        ]

    def rollout_error(self) -> dict[tuple[int, int], list[float]]:
        """How well the forward model reproduces the demonstrated primitives (issue 22).

        Per transition and demonstrated segment (:meth:`segment_bounds`): the segment's own
        actions rolled out open-loop in the model from its first state, as REPS uses the model
        with ``variant="map"`` (MAP states, the phase held at rho_0), and the RMS over the
        segment's steps and the state's non-contact columns (box pose, palms, finger PCA,
        distances; the absolute contact columns excluded) of the error in units of each
        column's standard deviation over the demonstrations. 0 is a perfect model; a value
        above 1 is an error larger than the column's whole spread.
        """
        dims = np.r_[0:13, 26:45]
        sd = np.concatenate(self.states).std(axis=0) + 1e-9
        out: dict[tuple[int, int], list[float]] = {}
        for t in TRANSITIONS:
            for i, start, stop in self.segment_bounds(t):
                S = self.states[i]
                acts = np.asarray(self.demos[i].actions, dtype=float)[start:stop]
                s, _ = rollout_model(self.model, S[start][None], acts[None], self.names[t[0]],
                                     stochastic=False, rng=np.random.default_rng(0),
                                     derive=self.derive)  # fmt: skip
                e = (s[0] - S[start : stop + 1])[:, dims] / sd[dims]
                out.setdefault(t, []).append(float(np.sqrt(np.mean(np.square(e)))))
        return out

    def _targets_of(self, obs: np.ndarray) -> np.ndarray:
        return obs[..., 27:35].reshape(*obs.shape[:-1], 2, 4)

    def frames_for(self, transition, state: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Task frames of the moving hands in ``state`` (see :func:`task_frames`)."""
        return task_frames(self.model, self.names, state, transition, targets, self.geometry,
                           self.templates[transition])  # fmt: skip

    def _coords(self, transition, targets: np.ndarray, closure: np.ndarray, frames) -> np.ndarray:
        """DMP coordinates of the moving hands (targets (..., 2, 4), closures (..., 2))."""
        parts = [to_frame(targets[..., h, :], frames[k])
                 for k, h in enumerate(TRANSITIONS[transition])]  # fmt: skip
        if transition == (3, 4):
            parts.append(closure)
        return np.concatenate(parts, axis=-1)

    def imitate(self) -> DMPLibrary:
        """The imitation-only library (IV-B): weights by imitation, goals at the frames' origins
        (3->4: 10 cm above)."""
        for t in TRANSITIONS:
            segs = self.segments(t)
            if not segs:
                raise ValueError(f"no demonstration shows the transition {t[0]}->{t[1]}")
            n = round(float(np.mean([len(obs) for obs, _ in segs])))  # the demonstrated pace
            W = []
            for obs, states in segs:
                frames = self.frames_for(t, states[0], self._targets_of(obs[0]))
                Y = self._coords(t, self._targets_of(obs), obs[:, 35:37], frames)
                u = np.linspace(0.0, 1.0, len(Y))
                Yr = np.column_stack([np.interp(np.linspace(0, 1, n), u, y) for y in Y.T])
                W.append(dmp_imitate(Yr, duration=(n - 1) * CONTROL_DT, n_basis=N_BASIS)[0])
            goal = np.zeros(len(_dim_kinds(t)))
            if t == (3, 4):
                goal[[2, 6]] = LIFT
                goal[8:] = np.mean([s[0][-1, 35:37] for s in segs], axis=0)
            self.primitives[t] = PrimitiveParams(t, goal, np.mean(W, axis=0), n)
        return self

    # -- execution -------------------------------------------------------------------------
    def plan(
        self,
        transition,
        state: np.ndarray,
        targets: np.ndarray,
        closure: np.ndarray,
        goal: np.ndarray | None = None,
        weights: np.ndarray | None = None,
    ) -> np.ndarray:
        """Env actions of one DMP run from the current targets, ``array, shape (n_steps - 1, 10)``
        (batched: ``goal (B, D)``, ``weights (B, D, n_basis)`` give ``(B, n_steps - 1, 10)``).

        The targets of the hands that do not move are held; an approach keeps the fingers open.
        """
        transition = _check_transition(transition)
        prim = self.primitives[transition]
        frames = self.frames_for(transition, state, targets)
        y0 = self._coords(transition, targets, closure, frames)
        g = prim.goal if goal is None else np.asarray(goal)
        w = prim.weights if weights is None else np.asarray(weights)
        batched = g.ndim == 2
        g2 = g if batched else g[None]
        w2 = w if batched else w[None]
        if len(w2) != len(g2):
            w2 = np.broadcast_to(w2, (len(g2), *w2.shape[1:]))
        # Eqs. (1)-(4) are linear in the goal: Y(g) = Y(g_0) + m(t) (g - g_0), m the response
        # to a unit goal from rest at 0 with no forcing (one integration for every goal)
        Y = dmp_rollout(np.ascontiguousarray(w2), y0, g2[0], duration=prim.duration,
                        n_steps=prim.n_steps)[0]  # fmt: skip
        Y = Y if Y.ndim == 3 else Y[None]
        if not np.all(g2 == g2[0]):
            m = dmp_rollout(np.zeros((1, 1)), np.zeros(1), np.ones(1), duration=prim.duration,
                            n_steps=prim.n_steps)[0][:, 0]  # fmt: skip
            Y = Y + m[None, :, None] * (g2 - g2[0])[:, None, :]
        acts = np.zeros((len(Y), prim.n_steps - 1, 10))
        hands = TRANSITIONS[transition]
        scale = np.array([POSITION_STEP] * 3 + [YAW_STEP])
        for k, h in enumerate(hands):
            world = from_frame(Y[..., 4 * k : 4 * k + 4], frames[k])
            cur = np.repeat(targets[h][None], len(Y), axis=0)
            for i in range(prim.n_steps - 1):  # clipped steps catch up later (the env's limit)
                a = np.clip((world[:, i + 1] - cur) / scale, -1.0, 1.0)
                acts[:, i, 5 * h : 5 * h + 4] = a
                cur = cur + a * scale
        for h in (0, 1):
            if transition == (3, 4):
                c = np.clip(Y[:, 1:, 8 + h], 0.0, 1.0)
            elif h in hands:
                c = np.zeros(acts.shape[:2])
            else:
                c = np.full(acts.shape[:2], closure[h])
            acts[..., 5 * h + 4] = 2.0 * c - 1.0
        acts = np.clip(acts, -1.0, 1.0)
        return acts if batched else acts[0]

    # -- learning --------------------------------------------------------------------------
    def _returns(self, t, starts, goals, weights, variant: str) -> np.ndarray:
        """Mean model return over the start states of each (goal, weights) sample."""
        a, b = t
        n = len(goals)
        total = np.zeros(n)
        for s0, targets, closure in starts:
            acts = self.plan(t, s0, targets, closure, goals, weights)
            s, ph = rollout_model(self.model, np.repeat(s0[None], n, axis=0), acts,
                                  self.names[a], stochastic=variant == "stochastic",
                                  rng=self.rng, derive=self.derive)  # fmt: skip
            total += episode_return(self.model, s, ph, self.names[a], self.names[b], acts)
        scale = np.array([GOAL_SIGMA[k] for k in _dim_kinds(t)])
        g0 = self._g0[t]
        return total / len(starts) - GOAL_COST * np.square((goals - g0) / scale).sum(axis=1)

    def explored(self, transition) -> np.ndarray:
        """Which DMP dimensions of ``transition`` REPS explores, ``array of bool``: those of a
        kind in ``EXPLORED_KINDS`` (the hands' positions and the closures; not their yaw, which
        no column of the model's state shows). The others keep the imitated library's values:
        the goal at the task frame's origin, the weights imitated."""
        return np.array([k in EXPLORED_KINDS for k in _dim_kinds(_check_transition(transition))])

    def learn(
        self,
        variant: str,
        start_states: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]],
        *,
        goal_updates: int = GOAL_UPDATES,
        goal_episodes: int = GOAL_EPISODES,
        weight_updates: int = WEIGHT_UPDATES,
        weight_episodes: int = WEIGHT_EPISODES,
        epsilon: float = 0.5,
        on_update: Any = None,
        checkpoint: str | None = None,
        seed: int | None = None,
        explore: str = "state",
    ) -> DMPLibrary:
        """Improve the imitated library by REPS on the model (III-B, IV-B).

        Parameters
        ----------
        variant : {"stochastic", "map"}
        start_states : list of (state (45,), targets (2, 4), closure (2,))
            Starting states of the 1->2 and 1->5 DMPs (reset states); the later DMPs start
            where the learned earlier ones end in the model (MAP rollouts).
        goal_updates, goal_episodes, weight_updates, weight_episodes : int
            REPS schedule (the paper: 10 x 50 for the goal, 10 x 100 for the weights).
        epsilon : float
            REPS KL bound (0.5).
        on_update : callable, optional
            Called after every REPS update (e.g. a progress bar's ``update``).
        checkpoint : str, optional
            An ``.npz`` path: the primitives learned so far are written there after each
            transition, and a transition found there is taken from it instead of relearned (a
            run cut short resumes).
        seed : int, optional
            REPS's seed (its samples and the model's draws), the library's ``seed`` by default:
            one seed is one learning run of the library (``boxlift_fig4`` learns several).
        explore : {"state", "all"}, default "state"
            The DMP dimensions REPS explores (goal and weights): ``"state"``, those whose effect
            the model's state shows (:meth:`explored`), the others keeping the imitated
            library's values; ``"all"``, every dimension (as this package did before issue 22,
            to round-off: REPS amplifies it, so the libraries are not those of then bit for
            bit).
        """
        if variant not in ("stochastic", "map"):
            raise ValueError(f"variant must be 'stochastic' or 'map', got {variant!r}")
        if explore not in ("state", "all"):
            raise ValueError(f"explore must be 'state' or 'all', got {explore!r}")
        if not start_states:
            raise ValueError("start_states must hold at least one (state, targets, closure)")
        for name, v in (("goal_updates", goal_updates), ("weight_updates", weight_updates),
                        ("goal_episodes", goal_episodes),
                        ("weight_episodes", weight_episodes)):  # fmt: skip
            if int(v) != v or v < (0 if name.endswith("updates") else 2):
                raise ValueError(f"{name} must be an int >= {0 if 'updates' in name else 2}")
        if seed is not None and (int(seed) != seed or seed < 0):
            raise ValueError(f"seed must be a non-negative int, got {seed!r}")
        run = self.seed if seed is None else int(seed)
        if not self.primitives:
            self.imitate()
        reps = REPS(epsilon)
        self._g0 = {t: p.goal.copy() for t, p in self.primitives.items()}
        starts: dict[tuple[int, int], list] = {(1, 2): list(start_states),
                                               (1, 5): list(start_states)}  # fmt: skip
        saved: dict[str, np.ndarray] = {}
        if checkpoint is not None and os.path.exists(checkpoint):
            with np.load(checkpoint) as z:
                saved = {k: z[k] for k in z.files}
        for t in ((1, 2), (1, 5), (2, 3), (5, 3), (3, 4)):
            prim = self.primitives[t]
            key = f"{t[0]}{t[1]}"
            if f"goal_{key}" in saved:
                prim.goal, prim.weights = saved[f"goal_{key}"], saved[f"weights_{key}"]
                prim.history = list(saved[f"history_{key}"])
                self._chain(t, starts)
                if on_update:
                    for _ in range(goal_updates + weight_updates):
                        on_update()
                continue
            # one generator per transition and variant: a resumed run draws what a whole one does
            self.rng = np.random.default_rng([run, *t, VARIANTS.index(variant)])
            kinds = _dim_kinds(t)
            free = self.explored(t) if explore == "state" else np.ones(len(kinds), bool)
            gs = np.array([GOAL_SIGMA[k] for k in kinds])[free]
            ws = np.array([WEIGHT_PATH_SIGMA[k] for k in kinds])[free] * ALPHA_V * BETA_V
            mean, cov = prim.goal[free].copy(), np.diag(gs**2)
            for _ in range(goal_updates):
                g = np.repeat(prim.goal[None], goal_episodes, axis=0)
                g[:, free] = self.rng.multivariate_normal(mean, cov, size=goal_episodes)
                r = self._returns(t, starts[t], g, prim.weights[None], variant)
                prim.history.append(float(r.mean()))
                mean, cov = reps.update(g[:, free], r)
                if on_update:
                    on_update()
            prim.goal = prim.goal.copy()
            prim.goal[free] = mean
            shape = prim.weights.shape
            wmean = prim.weights[free].ravel().copy()
            wcov = np.diag(np.repeat(ws**2, shape[1]))
            for _ in range(weight_updates):
                w = np.repeat(prim.weights[None], weight_episodes, axis=0)
                w[:, free] = self.rng.multivariate_normal(
                    wmean, wcov, size=weight_episodes
                ).reshape(-1, int(free.sum()), shape[1])
                r = self._returns(t, starts[t], np.repeat(prim.goal[None], len(w), 0), w,
                                  variant)  # fmt: skip
                prim.history.append(float(r.mean()))
                wmean, wcov = reps.update(w[:, free].reshape(len(w), -1), r)
                if on_update:
                    on_update()
            prim.weights = prim.weights.copy()
            prim.weights[free] = wmean.reshape(int(free.sum()), shape[1])
            self._chain(t, starts)
            if checkpoint is not None:
                self._save(checkpoint, [p for p in self.primitives.values()
                                        if p.history or p.transition == t])  # fmt: skip
        return self

    def _chain(self, t: tuple[int, int], starts: dict) -> None:
        """Add the model end states of DMP ``t`` to the start states of the DMPs after it."""
        ends = [self._end_state(t, *s) for s in starts[t]]
        for nxt in TRANSITIONS:
            if nxt[0] == t[1]:
                starts.setdefault(nxt, []).extend(ends)

    def _end_state(self, t, s0, targets, closure):
        """Where the learned DMP ``t`` ends in the model (MAP rollout, phase fixed): (state,
        targets, closure) to start the next DMP from."""
        acts = self.plan(t, s0, targets, closure)
        s, _ = rollout_model(self.model, s0[None], acts[None], self.names[t[0]],
                             stochastic=False, rng=self.rng, derive=self.derive)  # fmt: skip
        new_targets = targets.copy()
        new_closure = closure.copy()
        for h in (0, 1):
            new_targets[h, :3] += acts[:, 5 * h : 5 * h + 3].sum(axis=0) * POSITION_STEP
            new_targets[h, 3] += acts[:, 5 * h + 3].sum() * YAW_STEP
            new_closure[h] = 0.5 * (acts[-1, 5 * h + 4] + 1.0)
        end = s[0, -1].copy()
        # the features (contacts, finger PCA, distances) as the demonstrations' on entering the
        # goal phase (the template); the model's own extrapolation of them is not kept
        end[13:45] = self.templates[t][0]
        return end, new_targets, new_closure

    def _imitated_goals(self) -> dict[tuple[int, int], np.ndarray]:
        """The goals :meth:`imitate` gives (REPS's start, the centre of its goal cost), without
        touching this library's primitives."""
        saved = dict(self.primitives)
        try:
            return {t: p.goal.copy() for t, p in self.imitate().primitives.items()}
        finally:
            self.primitives = saved

    def model_score(self, variant: str, start_states: Sequence, n_episodes: int = 50) -> dict:
        """Mean model return of each DMP at its parameters, from ``start_states`` (1->2, 1->5)
        or the chained end states, for comparing libraries on the model: the return REPS
        maximised, its goal cost about the imitated goals included (also on a loaded library)."""
        out = {}
        starts = {(1, 2): list(start_states), (1, 5): list(start_states)}
        if not hasattr(self, "_g0"):  # a loaded library: its REPS started from the imitation
            self._g0 = self._imitated_goals()
        for t in ((1, 2), (1, 5), (2, 3), (5, 3), (3, 4)):
            p = self.primitives[t]
            r = self._returns(t, starts[t], np.repeat(p.goal[None], n_episodes, 0),
                              p.weights[None], variant)  # fmt: skip
            out[t] = float(r.mean())
            ends = [self._end_state(t, *s) for s in starts[t]]
            for nxt in TRANSITIONS:
                if nxt[0] == t[1]:
                    starts.setdefault(nxt, []).extend(ends)
        return out

    # -- execution in the env and persistence ----------------------------------------------
    def state_of(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(state, targets (2, 4), closure (2,))`` of a ``BoxLift-v0`` observation."""
        obs = np.asarray(obs, dtype=np.float64)
        return self.features.state(obs[None])[0], obs[27:35].reshape(2, 4), obs[35:37].copy()

    def execute(self, env: Any, obs: np.ndarray, transition) -> tuple[np.ndarray, dict, bool]:
        """Run one DMP in ``env`` (a ``BoxLift-v0``) from observation ``obs``.

        Returns
        -------
        (obs, info, done)
            The last step's observation and info, and whether the episode ended.
        """
        acts = self.plan(transition, *self.state_of(obs))
        info: dict = {}
        for a in acts:
            obs, _, term, trunc, info = env.step(a.astype(np.float32))
            if term or trunc:
                return obs, info, True
        return obs, info, False

    def save(self, path: str) -> None:
        """Write the primitives' goals, weights and learning histories to an ``.npz``."""
        self._save(path, list(self.primitives.values()))

    @staticmethod
    def _save(path: str, primitives: list[PrimitiveParams]) -> None:
        arrays = {}
        for p in primitives:
            a, b = p.transition
            arrays[f"goal_{a}{b}"] = p.goal
            arrays[f"weights_{a}{b}"] = p.weights
            arrays[f"history_{a}{b}"] = np.asarray(p.history, dtype=np.float64)
            arrays[f"n_steps_{a}{b}"] = np.asarray(p.n_steps)
        tmp = f"{path}.tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, path)

    def load_primitives(self, path: str) -> DMPLibrary:
        """Read primitives written by :meth:`save` (same demonstrations and model)."""
        with np.load(path) as z:
            for t in TRANSITIONS:
                key = f"{t[0]}{t[1]}"
                self.primitives[t] = PrimitiveParams(
                    t, z[f"goal_{key}"], z[f"weights_{key}"], int(z[f"n_steps_{key}"]),
                    list(z[f"history_{key}"]),
                )  # fmt: skip
        return self
