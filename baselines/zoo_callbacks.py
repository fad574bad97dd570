"""rl-zoo3 glue for the demonstration learners: the ``callback`` of ``sac_demo.yml``.

:class:`AddDemonstrations` fills a :class:`baselines.demo_replay.DemoReplayBuffer` when rl-zoo3's
``learn`` starts (see :mod:`baselines.demo_replay` for the sampling, RLPD's symmetric sampling).
It lives above both :mod:`baselines.demo_replay` and :mod:`baselines.sb3` (it needs
``baselines.sb3.DemoShaping``, and ``baselines.sb3`` needs the buffer), so that neither imports
the other in a circle (``tests/baselines/test_layering.py``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from stable_baselines3.common.callbacks import BaseCallback

from baselines.demo_replay import DemoReplayBuffer, add_demonstrations

__all__ = ["AddDemonstrations"]


#: The settings of the training env's ``DemoShaping`` that the replay must share (its
#: ``RecordConstructorArgs``, in the env's ``spec``); ``n_demos`` and ``demo_seed`` choose its
#: reference, so they matter only with a shaping.
_SHAPING_ARGS = ("shaping", "mode", "gamma", "n_demos", "demo_seed")


class AddDemonstrations(BaseCallback):
    """rl-zoo3's ``callback`` of ``sac_demo.yml``: fills the model's :class:`DemoReplayBuffer`
    with the task's action-space demonstrations when ``learn`` starts.

    rl-zoo3 builds a callback from the yml's plain kwargs, so this one makes what
    ``lfd-bench``'s cell is given: ``n_demos`` demonstrations from ``demo_seed``
    (``lfd_gym.demos.action_demos``, the learner's condition), replayed through
    ``DemoShaping(make_traced(env_id), shaping, mode, gamma)`` (:func:`add_demonstrations`), so
    that their rewards are the ones the learner's env gives. A later ``learn`` replaces them with
    the same transitions.

    Parameters
    ----------
    env_id : str, optional
        The task; default the training env's (``spec.id`` of its first sub-env). Given, it must
        be that id.
    n_demos, demo_seed : int
        The demonstrations (an ``lfd-bench`` cell's ``reference.n_demos``, ``demo_seed``), and
        the shaping's reference when ``shaping`` is not ``"none"``.
    shaping, mode : str
        The reward the demonstrations are relabelled with (``baselines.sb3.DemoShaping``): the
        entry's ``env_wrapper`` shaping.
    gamma : float, optional
        The shaping's discount; default the model's ``gamma``.
    env_kwargs : dict, optional
        ``gym.make`` kwargs of the task; default the training env's (those beyond its
        registration, ``render_mode`` aside: rl-zoo3's ``env_kwargs``).
    verbose : int
        1 prints the number of demonstration transitions.

    Attributes
    ----------
    n_transitions : int or None
        The demonstration transitions in the buffer once ``learn`` has started.

    Raises
    ------
    ValueError
        At the start of ``learn``, naming the argument: ``replay_buffer_class`` when the model's
        buffer is not a :class:`DemoReplayBuffer`, ``env_id`` when it is not the training env's,
        or a :data:`_SHAPING_ARGS` name when the training env's ``DemoShaping`` has another
        value (the demonstrations would get rewards the learner never sees).
    """

    def __init__(
        self,
        env_id: str | None = None,
        n_demos: int = 10,
        demo_seed: int = 0,
        shaping: str = "none",
        mode: str = "potential",
        gamma: float | None = None,
        env_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
    ) -> None:
        super().__init__(verbose)
        self.env_id = env_id
        self.n_demos = int(n_demos)
        self.demo_seed = int(demo_seed)
        self.shaping = shaping
        self.mode = mode
        self.gamma = gamma
        self.env_kwargs = env_kwargs
        self.n_transitions: int | None = None

    def _settings(self) -> tuple[str, dict[str, Any], float]:
        """The task id, its kwargs and the shaping's gamma, checked against the training env."""
        spec = self.training_env.get_attr("spec", indices=[0])[0]
        gamma = float(self.model.gamma if self.gamma is None else self.gamma)
        if spec is None:
            if self.env_id is None:
                raise ValueError("env_id: the training env has no spec to take the id from")
            return self.env_id, dict(self.env_kwargs or {}), gamma
        if self.env_id is not None and self.env_id != spec.id:
            raise ValueError(f"env_id: {self.env_id!r}, but the model trains on {spec.id!r}")
        env_kwargs = self.env_kwargs
        if env_kwargs is None:
            registered = gym.spec(spec.id).kwargs
            env_kwargs = {
                k: v for k, v in spec.kwargs.items()
                if k != "render_mode" and (k not in registered or registered[k] != v)
            }  # fmt: skip
        ours = {"shaping": self.shaping, "mode": self.mode, "gamma": gamma,
                "n_demos": self.n_demos, "demo_seed": self.demo_seed}  # fmt: skip
        for wrapper in spec.additional_wrappers:
            if wrapper.entry_point != "baselines.sb3:DemoShaping" or not wrapper.kwargs:
                continue
            for key in _SHAPING_ARGS if self.shaping != "none" else ("shaping",):
                if key in wrapper.kwargs and wrapper.kwargs[key] != ours[key]:
                    raise ValueError(
                        f"{key}: the demonstrations would be relabelled with {key}="
                        f"{ours[key]!r}, but the training env's DemoShaping has "
                        f"{wrapper.kwargs[key]!r}; give the callback the env_wrapper's {key}"
                    )
        return spec.id, dict(env_kwargs), gamma

    def _on_training_start(self) -> None:
        buffer = self.model.replay_buffer
        if not isinstance(buffer, DemoReplayBuffer):
            raise ValueError(
                f"replay_buffer_class: the model's replay buffer is a {type(buffer).__name__}, "
                "not a DemoReplayBuffer; AddDemonstrations needs replay_buffer_class: "
                "\"get_class_by_name('baselines.demo_replay.DemoReplayBuffer')\" in the yml "
                "entry (baselines/hyperparams/sac_demo.yml)"
            )
        from baselines.sb3 import DemoShaping
        from lfd_gym.demos import action_demos
        from lfd_gym.wrappers import make_traced

        env_id, env_kwargs, gamma = self._settings()
        demos = action_demos(env_id, self.n_demos, seed=self.demo_seed, condition="learner",
                             env_kwargs=env_kwargs)  # fmt: skip
        env = DemoShaping(
            make_traced(env_id, None, **env_kwargs), self.shaping, mode=self.mode, gamma=gamma,
            n_demos=self.n_demos, demo_seed=self.demo_seed,
        )  # fmt: skip
        try:
            self.n_transitions = add_demonstrations(self.model, demos, env)
        finally:
            env.close()
        if self.verbose >= 1:
            print(f"AddDemonstrations: {self.n_transitions} transitions of {len(demos)} "
                  f"demonstrations of {env_id} in the replay buffer")  # fmt: skip

    def _on_step(self) -> bool:
        return True
