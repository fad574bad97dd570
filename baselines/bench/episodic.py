"""PI² and REPS as learners of the ``lfd-bench`` grid: episodic search over an open-loop DMP policy.

**The policy.** One DMP per action dimension (Eqs. (1)-(4) of the apple paper,
``baselines.dmp``) produces the pre-squash action path y_d(t) over the episode's horizon H
(``env.spec.max_episode_steps``), sampled at the H decision steps over a normalised duration T = 1
(τ = 1, so the path's shape does not depend on H). The action is the path squashed into the
action space, a_t = low + (high − low) (tanh(y(t)) + 1) / 2 (plain ``tanh`` for the [−1, 1]
boxes of the lfd-gym ids): nothing is clipped, a path far outside the box saturates smoothly at
its bound, and the tanh is invertible so no two paths inside the box give one action. (A float32
rounding of a saturated tanh is the only case ``numpy.clip`` could touch; it is applied to keep
the env's action check happy and documented here.)

**The parameters** of axis d are the n_basis forcing-term weights w of Eq. (3) *and* the goal g of
Eq. (1), as the multi-phase paper's REPS learns both (Section III-B), so that a learned policy
can end away from the neutral action. They are in *path units*: parameter b is the DMP weight
divided by the peak ``|Δy|`` a unit change of it produces, so θ_b = 1 moves the pre-squash
path by at most 1 (the ``"displacement"`` reading of ``baselines.pi2.noise_scale``, here in
action units); the exploration noise σ (``noise_std``) is therefore in the units of y. The path
is affine in θ, y_d = X θ_d with X the exact weights → path map of
``baselines.dmp.dmp_linear_map`` (start 0, zero start velocity), computed once per cell.

**The start** (``init``): ``"demo"`` (the default, the papers' procedure) imitates a DMP from a
demonstration in the id's action space (``lfd_gym.demos.action_demos``): the demonstration's
actions, held at their last value up to H steps, are unsquashed, y = artanh(u) with u the
action scaled to [−1, 1] and clipped to ±tanh(3) (a saturated command, as the apple follower's
at its speed limit, would otherwise ask for an infinite path), and the forcing weights of
Eq. (3) are fitted to that path by ``baselines.dmp.dmp_imitate`` (the apple paper's "LfD
phase": regression of the forcing term, start and goal the demonstration's first and last
samples); the start y_0 is then fixed at the demonstration's (the path adds y_0 times the DMP's
response to its start, not a parameter: the apple paper defines the start by the robot's
position), the goal and the weights are θ. The multi-phase paper initialises its REPS-learned
DMPs from the demonstrations the same way (Section III-B). ``"zero"``: θ = 0 and y_0 = 0, a zero
forcing term with start and goal at the neutral action a = 0 (the centre of every lfd-gym
action box), the start of the leaderboard before issue 20.

**Iterations.** Each iteration draws K parameter vectors, runs each for one training episode of
the (shaped) env from a fresh reset seed, and updates:

* ``pi2``: PI² of Theodorou et al. (2010), Table 2 (``baselines.pi2.PI2``, K = 10 as the apple
  paper), θ_k = θ + ε_k with ε_k ~ N(0, σ² I); the per-step cost is q_k(i) = −r_k(i), the shaped
  reward (cost-to-go S_k(i) = Σ_{j≥i} q_k(j)); the projection uses the DMP basis vector g_i
  (f = g_iᵀ w) and, for the goal, its constant gain α_v β_v in Eq. (1), both divided by the
  path scale of their parameter; the goal's time average weights every step by 1. A roll-out
  that ends before H is padded to H steps by the early-end rule below.
  The noise is annealed, σ_n = σ_0 · decay^n after n updates (``noise_decay``, default 0.9), as
  PI² implementations usually do (Stulp & Sigaud 2012): with a constant σ the update, a
  weighted mean of the noise, keeps the mean jittering by about σ per iteration (on the
  toy target-tracking task of the tests the return of the mean first improves, then drifts
  back). The apple paper's constant σ = 20 on the weights moves a path by under a millimetre,
  where that jitter does not show; ``noise_decay=1`` keeps σ constant.
* ``reps``: episodic REPS (``baselines.reps.REPS``, KL bound ε = 0.5 as the multi-phase paper,
  Section IV-B) on the episode returns Σ_i r_k(i), with a Gaussian N(μ, diag(s²)) over the
  flattened parameters, started at μ = 0, s = σ. The update is the weighted maximum-likelihood
  Gaussian of ``REPS.update``; its covariance is reduced to its diagonal (the ML Gaussian with
  independent parameters), because K = 20 samples of up to 11 x 11 = 121 parameters
  (WalkJoint-v0) give a full covariance of rank at most 19, which would freeze exploration in
  the other directions after one update (the diagonal is not inflated either: s may shrink
  towards 0 over many iterations, as REPS's does). K = 20 by default: twice PI²'s, since
  REPS's update uses only the episode return (no per-step credit assignment) and its KL bound
  needs samples to be meaningful.

**Roll-outs that end early** (``early_end``). PI² (Theodorou et al. 2010, Table 2: the
cost-to-go S(τ_i) sums q over a fixed duration t_i ... t_N) and episodic REPS (Peters et al.
2010: the return of a fixed-length episode) assume every roll-out lasts the whole horizon; an
env that terminates leaves the steps after the end to the learner. ``"worst"`` (the default):
a roll-out that *failed* (``lfd_gym.exploits.is_failure``: terminated, not truncated, without
``info["is_success"]``; a fall, a knock-over, a lost fruit) scores, at each of its missing
steps, the worst per-step reward of the batch, min(0, min_k,i r_k(i)) over every step every
roll-out of the iteration took, so ending early
is never better than any step the batch saw, and on a task with negative rewards a fall is
not a way to stop paying them. A roll-out that succeeded, or that was truncated, scores 0 at
its missing steps (the absorbing state after the task is done: the env's own terminal value,
which a success bonus such as the v1 ids' already prices in). ``"absorbing"``: 0 after every
end, the only rule before ``early_end`` existed: the PI²/REPS cells of ``results/`` whose cell
kwargs do not name ``early_end`` were computed with it (a config that sets ``early_end:
absorbing`` reproduces their numbers; their cell keys, without the kwarg, differ).

The deterministic policy evaluated at the grid's checkpoints is the current mean (PI²'s θ,
REPS's μ), without noise; a checkpoint reached by the episode that completes an iteration is
evaluated after that iteration's update. Everything random (exploration noise, training reset
seeds) derives from the cell's seed. The budget is in environment steps: an iteration stops
when the budget is spent (the running episode finishes, as Q-learning's does) and an
unfinished iteration makes no update.

What is hand-written here: the open-loop policy and the loop (a few lines around ``baselines.pi2``
and ``baselines.reps``, which no library provides for Gymnasium envs).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from threadpoolctl import threadpool_limits

from baselines.dmp import ALPHA_V, BETA_V, DMP, N_BASIS, dmp_imitate, dmp_linear_map
from baselines.pi2 import PI2, H
from baselines.reps import REPS
from lfd_gym.exploits import is_failure

__all__ = [
    "DEFAULTS",
    "EARLY_ENDS",
    "EPISODIC_LEARNERS",
    "EpisodicSearch",
    "OpenLoopDMP",
    "Rollout",
    "check_kwargs",
    "pad_rollouts",
    "run_episode",
    "space_reason",
]

EPISODIC_LEARNERS = ("pi2", "reps")
#: The learners' starts (module docstring); the first is the default.
INITS = ("demo", "zero")
_UNSQUASH_LIMIT = 3.0  # pre-squash units: an imitated path stays within tanh(3) = 0.995 of a bound
#: Default kwargs of each learner; a config may set any of these keys (and only these).
DEFAULTS: dict[str, dict[str, float]] = {
    # K = 10 as the apple paper; σ in pre-squash action units (module docstring)
    "pi2": {"n_rollouts": 10, "noise_std": 0.5, "noise_decay": 0.9, "h": H, "n_basis": N_BASIS},
    # K = 20 (module docstring); ε = 0.5 as the multi-phase paper, Section IV-B
    "reps": {"n_rollouts": 20, "noise_std": 0.5, "epsilon": 0.5, "n_basis": N_BASIS},
}
#: Kwargs of both learners that are not numbers: the start.
#: What a failed roll-out scores after its end (module docstring); the first is the default.
EARLY_ENDS = ("worst", "absorbing")
_CHOICES = {"init": INITS, "early_end": EARLY_ENDS}
_INT_KEYS = ("n_rollouts", "n_basis")


def check_kwargs(name: str, kwargs: dict[str, Any]) -> dict[str, Any]:
    """The learner's kwargs with defaults filled in; ``ValueError`` naming a bad key or value.

    Parameters
    ----------
    name : {"pi2", "reps"}
    kwargs : dict
        Any of ``DEFAULTS[name]``'s keys: ``n_rollouts`` (int >= 2), ``n_basis`` (int >= 1),
        ``noise_std`` (> 0), ``noise_decay`` (PI², in (0, 1]), ``h`` (PI², >= 0), ``epsilon``
        (REPS, > 0), ``init`` (``"demo"`` or ``"zero"``; not filled in: the grid's cells
        always name it, ``baselines.bench.config``, and :class:`EpisodicSearch` starts from
        the demonstration it is given, or from zero without one), ``early_end``
        (``"worst"``, the default, or ``"absorbing"``: the score of a failed roll-out's
        missing steps, module docstring; filled in).
    """
    if name not in DEFAULTS:
        raise ValueError(f"unknown episodic learner {name!r}; allowed: {', '.join(DEFAULTS)}")
    allowed = set(DEFAULTS[name]) | set(_CHOICES)
    bad = sorted(set(kwargs) - allowed)
    if bad:
        raise ValueError(f"{name} takes no kwargs {bad}; allowed: {', '.join(sorted(allowed))}")
    out = {**DEFAULTS[name], "early_end": EARLY_ENDS[0], **kwargs}
    for key, choices in _CHOICES.items():
        if key in out and out[key] not in choices:
            raise ValueError(f"{name} kwarg {key} must be one of {choices}, got {out[key]!r}")
    for key, value in out.items():
        if key in _CHOICES:
            continue
        if key in _INT_KEYS:
            low = 2 if key == "n_rollouts" else 1
            if isinstance(value, bool) or not isinstance(value, int) or value < low:
                raise ValueError(f"{name} kwarg {key} must be an int >= {low}, got {value!r}")
            continue
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise ValueError(f"{name} kwarg {key} must be a finite number, got {value!r}")
        if value < 0 or (value == 0 and key != "h"):
            form = ">= 0" if key == "h" else "> 0"
            raise ValueError(f"{name} kwarg {key} must be {form}, got {value!r}")
    if out.get("noise_decay", 1.0) > 1:
        raise ValueError(f"{name} kwarg noise_decay must be in (0, 1], got {out['noise_decay']!r}")
    return out


def space_reason(name: str, space: gym.Space) -> str | None:
    """Why ``name`` does not apply to an action space, or None if it does."""
    kind = type(space).__name__
    if not isinstance(space, gym.spaces.Box):
        return f"{name.upper()} (open-loop DMP policy) needs a Box action space, not {kind}"
    if not (np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))):
        return f"{name.upper()} squashes its DMP paths into the action box, which must be bounded"
    return None


class OpenLoopDMP:
    """θ → action sequence: one DMP per action dimension, squashed by tanh (module docstring).

    Parameters
    ----------
    space : gymnasium.spaces.Box
        Bounded action space, shape (n_dims,).
    horizon : int
        Number of decision steps H (>= 2).
    n_basis : int
        Gaussians per DMP.

    Attributes
    ----------
    X : array, shape (horizon, n_basis + 1)
        Path of one axis per unit parameter (forcing weights, then the goal), each column
        scaled to peak ``|value|`` 1.
    phi, psi : array, shape (horizon, n_basis + 1)
        PI²'s basis vectors g_i (in the same parameter units) and time-average activations.

    Examples
    --------
    >>> import gymnasium as gym
    >>> policy = OpenLoopDMP(gym.spaces.Box(-1.0, 1.0, (2,)), horizon=50, n_basis=10)
    >>> policy.actions(np.zeros(policy.shape)).shape
    (50, 2)
    >>> bool(np.all(policy.actions(np.zeros(policy.shape)) == 0.0))
    True
    """

    def __init__(self, space: gym.spaces.Box, horizon: int, n_basis: int = N_BASIS) -> None:
        reason = space_reason("policy", space)
        if reason is not None:
            raise ValueError(f"space: {reason}")
        if isinstance(horizon, bool) or int(horizon) != horizon or horizon < 2:
            raise ValueError(
                f"horizon must be an int >= 2 (env.spec.max_episode_steps), got {horizon!r}"
            )
        self.space = space
        self.horizon = int(horizon)
        n_dims = int(np.prod(space.shape))
        dmp = DMP(1, n_basis, duration=1.0, n_steps=self.horizon)
        forcing = dmp.linear_map().position  # (H, n_basis), start = goal = 0
        goal = dmp_linear_map(
            np.zeros(1), np.ones(1), duration=1.0, n_steps=self.horizon, n_basis=n_basis
        ).position_offset  # (H, 1): the path's response to a unit goal
        X = np.concatenate([forcing, goal], axis=1)
        scale = np.abs(X).max(axis=0)
        self.X = X / scale
        psi, phi = dmp.features()
        self.phi = np.concatenate([phi, np.full((self.horizon, 1), ALPHA_V * BETA_V)], 1) / scale
        self.psi = np.concatenate([psi, np.ones((self.horizon, 1))], axis=1)
        self.shape = (n_dims, n_basis + 1)
        self._low = space.low.reshape(-1).astype(np.float64)
        self._high = space.high.reshape(-1).astype(np.float64)
        self.n_basis = int(n_basis)
        self._scale = scale
        # the path's response to a unit start (goal and weights 0): y_0 enters as y_0 * this
        self._start_response = dmp_linear_map(
            np.ones(1), np.zeros(1), duration=1.0, n_steps=self.horizon, n_basis=n_basis
        ).position_offset[:, 0]
        #: Start y_0 of each axis's path (pre-squash units), fixed; 0 unless :meth:`imitate` set it.
        self.start = np.zeros(n_dims)

    def unsquash(self, actions: np.ndarray) -> np.ndarray:
        """Pre-squash path of ``actions : array, shape (n, n_dims)``, held at the last action up
        to ``horizon`` steps: artanh of the action scaled to [−1, 1], clipped to ±tanh(3).

        Returns
        -------
        array, shape (horizon, n_dims)
        """
        a = np.asarray(actions, dtype=np.float64).reshape(len(actions), -1)
        if a.shape[1] != len(self._low) or len(a) == 0:
            raise ValueError(
                f"actions must have shape (n_steps >= 1, {len(self._low)}), got {a.shape}"
            )
        a = np.concatenate([a, np.repeat(a[-1:], max(0, self.horizon - len(a)), 0)])
        u = 2.0 * (a[: self.horizon] - self._low) / (self._high - self._low) - 1.0
        limit = np.tanh(_UNSQUASH_LIMIT)
        return np.arctanh(np.clip(u, -limit, limit))

    def imitate(self, actions: np.ndarray) -> np.ndarray:
        """θ of the DMP imitated from a demonstration's actions; sets :attr:`start`.

        The apple paper's LfD phase on the pre-squash path of :meth:`unsquash`
        (``baselines.dmp.dmp_imitate``: forcing-term regression, Eqs. (1)-(3), start and goal
        the path's first and last samples), in this policy's parameter units.

        Returns
        -------
        theta : array, shape (n_dims, n_basis + 1)
            Forcing weights and goal of each axis.
        """
        Y = self.unsquash(actions)
        weights, y0, goal = dmp_imitate(Y, duration=1.0, n_basis=self.n_basis)
        self.start = y0
        return np.concatenate([weights, goal[:, None]], axis=1) * self._scale

    def actions(self, theta: np.ndarray) -> np.ndarray:
        """Action sequence(s) for ``theta : array, shape (..., n_dims, n_basis + 1)``.

        Returns
        -------
        actions : array, shape (..., horizon, n_dims), dtype of the action space
            low + (high − low) (tanh(y) + 1) / 2, y = X θ + y_0 r per axis (r the path's
            response to its start).
        """
        y = np.swapaxes(np.asarray(theta, dtype=np.float64) @ self.X.T, -1, -2)
        if self.start.any():
            y = y + self._start_response[:, None] * self.start
        a = self._low + (self._high - self._low) * (np.tanh(y) + 1.0) / 2.0
        return np.clip(a, self._low, self._high).astype(self.space.dtype)


class Rollout(NamedTuple):
    """One open-loop roll-out (:func:`run_episode`)."""

    #: One reward per step taken, shape (n_steps,) (n_steps <= horizon).
    rewards: np.ndarray
    #: ``info["is_success"]`` at the end.
    success: bool
    #: Ended in a failure (``lfd_gym.exploits.is_failure``: ``info["failure"]`` where the env
    #: reports one, else terminated, not truncated, without success): the steps after its end
    #: score the batch's worst under ``early_end="worst"`` (module docstring).
    failed: bool


def run_episode(env: gym.Env, actions: np.ndarray, seed: int) -> Rollout:
    """Play ``actions : array, shape (horizon, n_dims)`` open loop from ``env.reset(seed=seed)``."""
    env.reset(seed=seed)
    shape = env.action_space.shape
    rewards, info, terminated, truncated = [], {}, False, False
    for a in actions:
        _, r, terminated, truncated, info = env.step(a.reshape(shape))
        rewards.append(float(r))
        if terminated or truncated:
            break
    success = bool(info.get("is_success", False))
    return Rollout(np.asarray(rewards), success, is_failure(info, terminated, truncated))


def pad_rollouts(
    rewards: list[np.ndarray], failed: list[bool] | None, horizon: int, early_end: str = "worst"
) -> np.ndarray:
    """The batch's per-step rewards padded to ``horizon`` steps, shape (K, horizon).

    ``early_end="worst"``: a failed roll-out's missing steps score min(0, the lowest reward of
    any step of the batch); every other roll-out's 0. ``"absorbing"``: 0 for all (module
    docstring, "Roll-outs that end early").
    """
    if early_end not in EARLY_ENDS:
        raise ValueError(f"early_end must be one of {EARLY_ENDS}, got {early_end!r}")
    failed = [False] * len(rewards) if failed is None else list(failed)
    if len(failed) != len(rewards):
        raise ValueError(
            f"failed must hold one flag per roll-out ({len(rewards)}), got {len(failed)}"
        )
    padded = np.zeros((len(rewards), horizon))
    for k, r in enumerate(rewards):
        if len(r) > horizon:
            raise ValueError(f"rewards[{k}] has {len(r)} steps, more than the horizon {horizon}")
        padded[k, : len(r)] = r
    if early_end == "worst" and any(failed):
        worst = min(0.0, min((float(np.min(r)) for r in rewards if len(r)), default=0.0))
        for k, r in enumerate(rewards):
            if failed[k]:
                padded[k, len(r) :] = worst
    return padded


class EpisodicSearch:
    """PI² or REPS over the parameters of an :class:`OpenLoopDMP` (ask/tell; module docstring).

    Parameters
    ----------
    name : {"pi2", "reps"}
    space : gymnasium.spaces.Box
    horizon : int
    kwargs : dict
        See :func:`check_kwargs`.
    seed : int
        Seed of the exploration noise.
    demo_actions : array, shape (n_steps, n_dims), optional
        The demonstration ``init="demo"`` imitates (required then, ignored with ``"zero"``);
        without ``init`` in ``kwargs`` the start is ``"demo"`` if it is given, else ``"zero"``.

    Examples
    --------
    >>> import gymnasium as gym
    >>> search = EpisodicSearch("reps", gym.spaces.Box(-1.0, 1.0, (1,)), 20, {}, seed=0)
    >>> target = 0.5
    >>> for _ in range(30):
    ...     batch = search.ask()  # (K, horizon, n_dims)
    ...     search.tell([-((a - target) ** 2).sum(axis=1) for a in batch])
    >>> bool(np.abs(search.mean_actions() - target).mean() < 0.1)
    True
    """

    def __init__(
        self,
        name: str,
        space: gym.spaces.Box,
        horizon: int,
        kwargs: dict[str, Any],
        seed: int,
        demo_actions: np.ndarray | None = None,
    ) -> None:
        kw = check_kwargs(name, kwargs)
        self.name = name
        self.init = kw.get("init", "zero" if demo_actions is None else "demo")
        self.policy = OpenLoopDMP(space, horizon, int(kw["n_basis"]))
        self.n_rollouts = int(kw["n_rollouts"])
        self.noise_decay = float(kw.get("noise_decay", 1.0))
        self.early_end = str(kw["early_end"])
        rng = np.random.default_rng(seed)
        if self.init == "demo":
            if demo_actions is None:
                raise ValueError(f"{name} with init='demo' needs demo_actions (a demonstration)")
            theta0 = self.policy.imitate(demo_actions)
        else:
            theta0 = np.zeros(self.policy.shape)
        if name == "pi2":
            self._pi2 = PI2(
                theta0, seed=rng, phi=self.policy.phi, psi=self.policy.psi,
                n_rollouts=self.n_rollouts, noise_std=kw["noise_std"], h=kw["h"],
            )  # fmt: skip
        else:
            self._reps = REPS(kw["epsilon"])
            self._rng = rng
            self._mean = theta0.reshape(-1)
            self._std = np.full(theta0.size, float(kw["noise_std"]))
            self._samples: np.ndarray | None = None

    @property
    def theta(self) -> np.ndarray:
        """The current mean parameters, shape (n_dims, n_basis + 1)."""
        if self.name == "pi2":
            return self._pi2.theta
        return self._mean.reshape(self.policy.shape).copy()

    def mean_actions(self) -> np.ndarray:
        """The deterministic policy's actions, shape (horizon, n_dims)."""
        return self.policy.actions(self.theta)

    def ask(self) -> np.ndarray:
        """This iteration's roll-outs' action sequences, shape (n_rollouts, horizon, n_dims)."""
        if self.name == "pi2":
            return self.policy.actions(self._pi2.ask())
        z = self._rng.standard_normal((self.n_rollouts, self._mean.size))
        self._samples = self._mean + self._std * z
        return self.policy.actions(self._samples.reshape(-1, *self.policy.shape))

    def tell(self, rewards: list[np.ndarray], failed: list[bool] | None = None) -> None:
        """Update from each roll-out's per-step rewards (length <= horizon).

        ``failed[k]``: roll-out k terminated without success (:class:`Rollout`); its missing
        steps score the batch's worst step under ``early_end="worst"``, the others' 0 (module
        docstring). None: no roll-out failed.
        """
        if len(rewards) != self.n_rollouts:
            raise ValueError(
                f"rewards must hold n_rollouts = {self.n_rollouts} arrays, got {len(rewards)}"
            )
        padded = pad_rollouts(rewards, failed, self.policy.horizon, self.early_end)
        if self.name == "pi2":
            self._pi2.tell(-padded)  # per-step cost q = −r (Theodorou et al. 2010, Table 2)
            self._pi2.noise_std *= self.noise_decay
            return
        if self._samples is None:
            raise RuntimeError("tell() needs a preceding ask()")
        with threadpool_limits(1):  # scipy's L-BFGS-B on 1 variable: 60x slower with BLAS threads
            mean, cov = self._reps.update(self._samples, padded.sum(axis=1))
        self._mean, self._std = mean, np.sqrt(np.clip(np.diag(cov), 0.0, None))
        self._samples = None
