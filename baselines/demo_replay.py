"""RL with demonstrations: demonstration transitions kept in an off-policy learner's replay buffer.

The sampling is RLPD's *symmetric sampling* (Ball, Smith, Kostrikov and Levine, "Efficient
Online Reinforcement Learning with Offline Data", ICML 2023, Section 4.1): every mini-batch is
half demonstration transitions and half online transitions (``demo_fraction = 0.5``), each half
drawn uniformly from its own buffer, so the demonstrations keep their weight however much
online data accumulates and are never overwritten. Only the sampling is taken from RLPD; its
other ingredients (LayerNorm critics, ensembles, a high update-to-data ratio) are not, so that
the row differs from plain SAC in the demonstrations alone. DDPGfD's alternative (Vecerik et
al. 2017: demonstrations kept forever in one buffer, prioritised replay, n-step returns) is not
what this implements.

The transitions need the reward the cell's learner sees, shaped or not. :func:`demo_transitions`
therefore *replays* each demonstration's actions, from the demonstration's reset seed, through
the env the learner trains on (the same wrapper chain: shaping, sensor trace), and keeps what
that env returns (observation, next observation, reward, termination, truncation): the rewards
are relabelled by the cell's own shaping, and every transition is one the learner's env
produces. The demonstrations' recorded observations are not used here.

Everything is SB3's: :class:`DemoReplayBuffer` is a ``ReplayBuffer`` (``replay_buffer_class``)
holding a second ``ReplayBuffer`` of demonstrations; nothing of SAC is re-implemented.

rl-zoo3 trains the same learner from ``baselines/hyperparams/sac_demo.yml``::

    python -m rl_zoo3.train --algo sac --env lfd_gym/SitUpJoint-v0 --gym-packages lfd_gym \\
        --conf-file baselines/hyperparams/sac_demo.yml

Each of its entries is the id's ``sac.yml`` entry (which ``lfd-bench`` reads for ``sac-demo``)
plus ``replay_buffer_class`` (:class:`DemoReplayBuffer`, written as rl-zoo3's own
``get_class_by_name`` call, which its ``eval`` has in scope), ``replay_buffer_kwargs``
(``demo_fraction: 0.5``, RLPD's symmetric sampling) and the ``callback``
:class:`baselines.zoo_callbacks.AddDemonstrations` (a module above this one and
``baselines.sb3``, whose ``DemoShaping`` it uses): rl-zoo3 constructs it from the entry's plain
kwargs, and at the start of ``learn`` it makes the id's action-space demonstrations
(``lfd_gym.demos.action_demos``, the learner's condition, as an ``lfd-bench`` cell does) and
fills the buffer with
:func:`add_demonstrations`, replayed through the entry's shaping (``DemoShaping``, checked
against the training env's ``env_wrapper``) for the rewards the learner sees.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from baselines.bc import demo_pairs

__all__ = ["DemoReplayBuffer", "add_demonstrations", "demo_transitions"]


def demo_transitions(demos: Sequence[Any], env: gym.Env) -> dict[str, np.ndarray]:
    """The demonstrations' actions replayed through ``env``, as replay-buffer transitions.

    Parameters
    ----------
    demos : DemoSet
        Checked by :func:`baselines.bc.demo_pairs` against ``env``'s spaces; each episode is
        replayed from ``env.reset(seed=demo.seed)``, until its actions end or the env ends it.
    env : gymnasium.Env
        The learner's env (its shaping included), not closed here.

    Returns
    -------
    dict of arrays
        ``obs`` (n, obs_dim), ``next_obs`` (n, obs_dim), ``actions`` ``(n, *action_shape)``, the
        env's ``rewards`` (n,), ``terminated`` (n,) and ``truncated`` (n,).
    """
    demo_pairs(demos, env.observation_space, env.action_space)  # ValueError names the problem
    out: dict[str, list[Any]] = {
        k: [] for k in ("obs", "next_obs", "actions", "rewards", "terminated", "truncated")
    }
    for demo in demos:
        obs, _ = env.reset(seed=int(demo.seed))
        for action in np.asarray(demo.actions):
            next_obs, reward, terminated, truncated, _ = env.step(action)
            for k, v in zip(
                out, (obs, next_obs, action, reward, terminated, truncated), strict=True
            ):
                out[k].append(v)
            obs = next_obs
            if terminated or truncated:
                break
    arrays = {k: np.asarray(v) for k, v in out.items()}
    arrays["rewards"] = arrays["rewards"].astype(np.float32)
    return arrays


def _cat(a: Any, b: Any) -> Any:
    import torch

    if a is None or b is None:
        return None if a is None and b is None else (a if b is None else b)
    return torch.cat([a, b])


class DemoReplayBuffer(ReplayBuffer):
    """SB3's ``ReplayBuffer`` plus a demonstration buffer, sampled symmetrically (RLPD).

    Parameters
    ----------
    demo_fraction : float
        The share of every mini-batch drawn from the demonstrations (RLPD: 0.5), once
        :meth:`add_demos` has filled them; before, batches are online only.
    Other parameters
        Those of ``stable_baselines3.common.buffers.ReplayBuffer``.
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: gym.Space,
        action_space: gym.Space,
        device: Any = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        demo_fraction: float = 0.5,
    ) -> None:
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=handle_timeout_termination,
        )
        if not 0.0 <= demo_fraction <= 1.0:
            raise ValueError(f"demo_fraction must be in [0, 1], got {demo_fraction!r}")
        self.demo_fraction = float(demo_fraction)
        self.demos: ReplayBuffer | None = None

    def add_demos(self, transitions: dict[str, np.ndarray], scaled_actions: np.ndarray) -> None:
        """Keep ``transitions`` (:func:`demo_transitions`) as the demonstration buffer.

        ``scaled_actions`` are the transitions' actions as the learner stores its own (SAC:
        ``policy.scale_action``, in [-1, 1]).
        """
        n = len(transitions["rewards"])
        if n == 0:
            raise ValueError("transitions: no demonstration transitions to add")
        if len(scaled_actions) != n:
            raise ValueError(f"scaled_actions: {len(scaled_actions)} actions for {n} transitions")
        self.demos = ReplayBuffer(
            n, self.observation_space, self.action_space, device=self.device, n_envs=1,
            handle_timeout_termination=self.handle_timeout_termination,
        )  # fmt: skip
        for i in range(n):
            truncated = bool(transitions["truncated"][i])
            self.demos.add(
                transitions["obs"][i][None],
                transitions["next_obs"][i][None],
                np.asarray(scaled_actions[i])[None],
                np.array([transitions["rewards"][i]]),
                np.array([bool(transitions["terminated"][i]) or truncated]),
                [{"TimeLimit.truncated": truncated and not transitions["terminated"][i]}],
            )

    def sample(self, batch_size: int, env: Any = None) -> ReplayBufferSamples:
        """A mini-batch: ``round(demo_fraction * batch_size)`` demonstration transitions, the
        rest online (all demonstrations while the online buffer is empty)."""
        if self.demos is None or self.demos.size() == 0 or self.demo_fraction == 0.0:
            return super().sample(batch_size, env=env)
        n_demo = batch_size if self.size() == 0 else round(self.demo_fraction * batch_size)
        demo = self.demos.sample(n_demo, env=env)
        if n_demo == batch_size:
            return demo
        online = super().sample(batch_size - n_demo, env=env)
        return ReplayBufferSamples(*(_cat(a, b) for a, b in zip(online, demo, strict=True)))


def add_demonstrations(model: Any, demos: Sequence[Any], env: gym.Env) -> int:
    """Replay ``demos`` through ``env`` (:func:`demo_transitions`) into ``model``'s
    :class:`DemoReplayBuffer`; return the number of transitions kept.

    ``model`` is an off-policy SB3 model made with ``replay_buffer_class=DemoReplayBuffer``
    (``baselines.sb3.make_model("sac-demo", ...)``); its actions are stored scaled, as SB3
    stores its own (``policy.scale_action``).
    """
    buffer = model.replay_buffer
    if not isinstance(buffer, DemoReplayBuffer):
        raise ValueError(
            f"model.replay_buffer is a {type(buffer).__name__}, not a DemoReplayBuffer: make "
            "the model with replay_buffer_class=DemoReplayBuffer (make_model('sac-demo', ...))"
        )
    transitions = demo_transitions(demos, env)
    actions = transitions["actions"].reshape(len(transitions["actions"]), -1)
    buffer.add_demos(transitions, model.policy.scale_action(actions))
    return len(actions)
