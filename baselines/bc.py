"""Behaviour cloning: an MLP policy fitted by supervised learning on action-space demonstrations.

The policy maps an observation to an action of the task's action space: for a ``Box`` space a
regression (mean squared error) whose prediction is clipped to the space's bounds (documented:
a demonstrated action is always inside them, so only an extrapolation is clipped); for a
``Discrete`` space a classification (cross-entropy) whose prediction is the most probable
action. Observations are standardised with the demonstrations' mean and standard deviation.
The budget is gradient steps (mini-batches drawn with replacement from the demonstrated
(observation, action) pairs, seeded); no environment step is taken.

Hand-written rather than taken from a library: ``imitation`` (1.0) and ``d3rlpy`` (2.8) pin
Gymnasium versions this package cannot use, and behaviour cloning is a small supervised loop in
torch (robomimic's ``BC`` baseline is the same: an MLP, MSE on the actions). Its input is a
:class:`lfd_gym.demos.DemoSet` only; how the demonstrations were made is not its business.
:func:`demo_pairs` also checks demonstrations for the replay buffer of
:mod:`baselines.demo_replay`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["BehaviourCloning", "demo_pairs"]


def demo_pairs(
    demos: Sequence[Any], observation_space: gym.Space, action_space: gym.Space
) -> tuple[np.ndarray, np.ndarray]:
    """The demonstrated (observation, action) pairs of every episode, checked.

    Parameters
    ----------
    demos : DemoSet
        Episodes with ``observations`` (n_steps + 1, obs_dim) and ``actions`` (n_steps, ...)
        (``lfd_gym.demos.action_demos``).
    observation_space, action_space : gymnasium.Space
        The task's spaces (``Box`` observations; ``Box`` or ``Discrete`` actions).

    Returns
    -------
    obs : array, shape (n_pairs, obs_dim)
        The observation each action was taken in (an episode's last observation is dropped).
    actions : array, shape (n_pairs, *action_shape) (float32), or (n_pairs,) (int64)

    Raises
    ------
    ValueError
        Naming ``demos`` if it is empty, or ``demos[i].actions`` / ``demos[i].observations`` if
        their shape does not fit the spaces, they hold NaN or inf, or an action is outside the
        space (``lfd_gym.demos.check_action_demos``, and the observations' shape here).
    """
    from lfd_gym.demos import check_action_demos

    check_action_demos(demos, action_space, "demos")  # empty set, action shape, NaN, range
    obs_shape = tuple(observation_space.shape or ())
    for i, demo in enumerate(demos):
        shape = np.shape(demo.observations)
        if shape != (demo.n_steps + 1, *obs_shape):
            raise ValueError(
                f"demos[{i}].observations has shape {shape}; with {demo.n_steps} actions and "
                f"the observation shape {obs_shape} it needs {(demo.n_steps + 1, *obs_shape)}"
            )
    obs = np.concatenate([np.asarray(d.observations, dtype=np.float64)[:-1] for d in demos])
    actions = np.concatenate([np.asarray(d.actions) for d in demos])
    if isinstance(action_space, gym.spaces.Discrete):
        return obs, actions.astype(np.int64)
    return obs, actions.astype(np.float32)


class BehaviourCloning:
    """An MLP policy fitted to demonstrations by supervised learning (see the module docstring).

    Parameters
    ----------
    demos : DemoSet
        The demonstrations (checked by :func:`demo_pairs`).
    observation_space, action_space : gymnasium.Space
        The task's spaces.
    seed : int
        Seeds the network's initialisation and the mini-batches.
    hidden : sequence of int
        Widths of the hidden layers (ReLU), default (256, 256) as robomimic's BC.
    lr : float
        Adam's learning rate.
    batch_size : int
        Pairs per gradient step (drawn with replacement).

    Examples
    --------
    >>> spaces = env.observation_space, env.action_space  # doctest: +SKIP
    >>> bc = BehaviourCloning(demos, *spaces, seed=0)  # doctest: +SKIP
    >>> bc.train(2000)  # gradient steps  # doctest: +SKIP
    >>> action = bc.predict(obs)  # doctest: +SKIP
    """

    def __init__(
        self,
        demos: Sequence[Any],
        observation_space: gym.Space,
        action_space: gym.Space,
        *,
        seed: int,
        hidden: Sequence[int] = (256, 256),
        lr: float = 1e-3,
        batch_size: int = 256,
    ) -> None:
        import torch
        from torch import nn

        if not isinstance(batch_size, int) or batch_size < 1:
            raise ValueError(f"batch_size must be a positive int, got {batch_size!r}")
        if not (isinstance(lr, int | float) and lr > 0):
            raise ValueError(f"lr must be a positive number, got {lr!r}")
        if not hidden or any(not isinstance(h, int) or h < 1 for h in hidden):
            raise ValueError(f"hidden must be a non-empty list of positive ints, got {hidden!r}")
        obs, actions = demo_pairs(demos, observation_space, action_space)
        self.action_space = action_space
        self.discrete = isinstance(action_space, gym.spaces.Discrete)
        self._mean = obs.mean(axis=0)
        self._std = np.where(obs.std(axis=0) > 1e-8, obs.std(axis=0), 1.0)
        torch.manual_seed(seed)
        self._rng = np.random.default_rng(seed)
        n_out = int(action_space.n) if self.discrete else int(np.prod(action_space.shape))
        layers: list[nn.Module] = []
        width = obs.shape[1]
        for h in hidden:
            layers += [nn.Linear(width, h), nn.ReLU()]
            width = h
        layers.append(nn.Linear(width, n_out))
        self.net = nn.Sequential(*layers)
        self._opt = torch.optim.Adam(self.net.parameters(), lr=lr)
        self._x = torch.as_tensor(self._normalise(obs), dtype=torch.float32)
        y = torch.as_tensor(actions)
        self._y = y if self.discrete else y.reshape(len(y), -1)
        self.batch_size = batch_size
        self.gradient_steps = 0

    @property
    def n_pairs(self) -> int:
        """Number of demonstrated (observation, action) pairs."""
        return len(self._x)

    def _normalise(self, obs: np.ndarray) -> np.ndarray:
        return (np.asarray(obs, dtype=np.float64) - self._mean) / self._std

    def _loss(self, x: Any, y: Any) -> Any:
        from torch.nn import functional as F

        out = self.net(x)
        return F.cross_entropy(out, y) if self.discrete else F.mse_loss(out, y)

    def train(self, gradient_steps: int) -> float:
        """Take ``gradient_steps`` Adam steps on mini-batches; return the last batch's loss."""
        loss = float("nan")
        for _ in range(int(gradient_steps)):
            idx = self._rng.integers(0, self.n_pairs, size=self.batch_size)
            value = self._loss(self._x[idx], self._y[idx])
            self._opt.zero_grad()
            value.backward()
            self._opt.step()
            self.gradient_steps += 1
            loss = float(value.detach())
        return loss

    def training_loss(self) -> float:
        """The loss on every demonstrated pair (MSE of the actions, or cross-entropy)."""
        import torch

        with torch.no_grad():
            return float(self._loss(self._x, self._y))

    def predict(self, obs: np.ndarray) -> Any:
        """The action for one observation: an int (Discrete) or an array in the space's bounds."""
        import torch

        with torch.no_grad():
            x = torch.as_tensor(self._normalise(obs)[None], dtype=torch.float32)
            out = self.net(x)[0].numpy()
        if self.discrete:
            return int(np.argmax(out))
        space = self.action_space
        return np.clip(out.reshape(space.shape), space.low, space.high).astype(space.dtype)

    def __call__(self, obs: np.ndarray, info: dict[str, Any] | None = None) -> Any:
        """``policy(obs, info) -> action``, as the runner evaluates every learner."""
        return self.predict(obs)
