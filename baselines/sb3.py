"""Stable-Baselines3 agents on the lfd-gym tasks, from hyperparameters in rl-zoo3's format.

``baselines/hyperparams/<algo>.yml`` holds one entry per env id in rl-zoo3's format (``policy``,
``n_timesteps``, ``n_envs``, ``normalize``, ``env_wrapper``, ``monitor_kwargs``, the algorithm's
own arguments), so that::

    python -m rl_zoo3.train --algo ppo --env lfd_gym/SitUpJoint-v0 --gym-packages lfd_gym \\
        --conf-file baselines/hyperparams/ppo.yml

trains. :class:`DemoShaping` is the ``env_wrapper`` entry: it wraps the env in a
``reward_shaping`` wrapper whose reference is built from the task's supported demonstrations
(:func:`baselines.references.cached_reference`). :func:`train` is what ``lfd-bench`` runs
per cell: the same hyperparameters, the cell's shaping, its budget and seed. Nothing here
re-implements SB3: it only reads the yml the way rl-zoo3 does (``normalize``, ``noise_type``,
``policy_kwargs`` strings, ``lin_`` schedules) so that rl-zoo3 is not needed at run time, except
that the strings rl-zoo3 passes to ``eval`` are read as data here (:func:`read_expressions`,
:mod:`baselines.safe_literal`): nothing in a yml or a config is ever executed.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import os
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = [
    "ALGOS",
    "DEMO_ALGOS",
    "EXPRESSION_KEYS",
    "DemoShaping",
    "DeterministicPolicy",
    "action_space_reason",
    "check_kwargs",
    "load_hyperparams",
    "make_model",
    "read_expressions",
]

#: SB3 learners of the grid and the action spaces they support.
ALGOS: dict[str, tuple[str, tuple[str, ...]]] = {
    "ppo": ("PPO", ("Box", "Discrete")),
    "a2c": ("A2C", ("Box", "Discrete")),
    "sac": ("SAC", ("Box",)),
    "td3": ("TD3", ("Box",)),
    "dqn": ("DQN", ("Discrete",)),
    "sac-demo": ("SAC", ("Box",)),
}
#: Learners that are an SB3 algorithm with demonstrations in its replay buffer
#: (:mod:`baselines.demo_replay`): name -> the algorithm whose yml entry they read, so that the
#: row differs from that algorithm's in the demonstrations alone.
DEMO_ALGOS: dict[str, str] = {"sac-demo": "sac"}
#: Keyword arguments a demonstration learner takes beyond its algorithm's constructor's.
_DEMO_KWARGS = ("demo_fraction",)
HYPERPARAMS_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "hyperparams")
#: Keys of an rl-zoo3 entry that are not the algorithm's constructor arguments.
_ZOO_KEYS = (
    "n_timesteps", "policy", "n_envs", "normalize", "env_wrapper", "monitor_kwargs",
    "noise_type", "noise_std", "frame_stack", "callback", "vec_env_wrapper", "env_kwargs",
)  # fmt: skip
#: Entries that rl-zoo3 writes as Python expressions (and passes to ``eval``), with the types
#: they must stand for; :func:`read_expressions` reads them as data.
EXPRESSION_KEYS: dict[str, tuple[type, ...]] = {
    "policy_kwargs": (dict,),
    "replay_buffer_class": (type,),
    "replay_buffer_kwargs": (dict,),
    "monitor_kwargs": (dict,),
    "normalize": (bool, dict),
}


def _algo_class(algo: str) -> type:
    if algo not in ALGOS:
        raise ValueError(f"unknown SB3 algorithm {algo!r}; allowed: {', '.join(ALGOS)}")
    sb3 = importlib.import_module("stable_baselines3")
    return getattr(sb3, ALGOS[algo][0])


def check_kwargs(algo: str, kwargs: dict[str, Any]) -> None:
    """Raise ``ValueError`` naming the keys of ``kwargs`` that ``algo``'s constructor lacks."""
    params = set(inspect.signature(_algo_class(algo).__init__).parameters) - {"self", "env"}
    if algo in DEMO_ALGOS:
        params |= set(_DEMO_KWARGS)
    bad = sorted(set(kwargs) - params - {"n_envs", "normalize"})
    if bad:
        raise ValueError(
            f"{algo} takes no kwargs {bad}; allowed: n_envs, normalize, {', '.join(sorted(params))}"
        )


def action_space_reason(algo: str, space: gym.Space) -> str | None:
    """Why ``algo`` does not apply to an action space, or None if it does."""
    kind = type(space).__name__
    if kind not in ALGOS[algo][1]:
        return f"{algo.upper()} needs a {' or '.join(ALGOS[algo][1])} action space, not {kind}"
    return None


@functools.lru_cache(maxsize=32)
def _read_yml(path: str) -> dict[str, Any]:
    import yaml

    with open(path) as f:
        return yaml.safe_load(f)


def load_hyperparams(algo: str, env_id: str, path: str | None = None) -> dict[str, Any]:
    """The rl-zoo3 entry of ``env_id`` in ``baselines/hyperparams/<algo>.yml`` (a copy).

    Raises
    ------
    KeyError
        If the file has no entry for ``env_id`` (the message lists the ids it has).
    """
    path = path or os.path.join(HYPERPARAMS_DIR, f"{DEMO_ALGOS.get(algo, algo)}.yml")
    table = _read_yml(path)
    if env_id not in table:
        raise KeyError(
            f"{path} has no entry for {env_id!r}; it has {', '.join(table)}. Add one in "
            "rl-zoo3's format, saying where each setting came from"
        )
    return dict(table[env_id])


def _schedule(value: Any) -> Any:
    """rl-zoo3's ``lin_<x>`` strings: a linear schedule from x to 0."""
    if isinstance(value, str) and value.startswith("lin_"):
        start = float(value[4:])
        return lambda progress: progress * start
    return value


def read_expressions(hp: dict[str, Any], where: str) -> dict[str, Any]:
    """A copy of ``hp`` whose :data:`EXPRESSION_KEYS` are the objects they stand for.

    rl-zoo3 passes these strings to ``eval``; here they are read as data
    (:func:`baselines.safe_literal.resolve`: literals, ``dict(...)``, ``nn.ReLU``-like names),
    and a YAML mapping is accepted as well as a string.

    Raises
    ------
    ValueError
        Naming ``<where>.<key>`` and what is allowed, if a value holds anything else or does not
        stand for the key's type (``normalize``: a bool or a mapping; ``*_kwargs``: a mapping).
    """
    from baselines.safe_literal import resolve

    out = dict(hp)
    for key, kinds in EXPRESSION_KEYS.items():
        if out.get(key) is None:
            continue
        value = resolve(out[key], f"{where}.{key}")
        if not isinstance(value, kinds):
            names = " or ".join("a mapping" if k is dict else f"a {k.__name__}" for k in kinds)
            raise ValueError(f"{where}.{key} must stand for {names}, got {value!r}")
        out[key] = value
    return out


class DemoShaping(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """A ``reward_shaping`` wrapper whose reference is the task's supported-demo medoid.

    For rl-zoo3's ``env_wrapper`` (which can pass only plain kwargs): the reference and c^E, c^T
    come from :func:`baselines.references.cached_reference` (built once per process).

    Parameters
    ----------
    env : gymnasium.Env
        An lfd-gym task (``env.spec.id`` names it).
    shaping : str
        A ``reward_shaping.SHAPINGS`` name.
    mode : {"paper", "potential"}
        The shaping's mode.
    gamma : float
        The learner's discount (the potential mode needs it).
    n_demos, demo_seed : int
        The supported demonstrations the reference is chosen from.
    reference, scales : optional
        Pass them to skip the demonstrations (``lfd-bench`` does, from its cache). For
        ``"phase-likelihood"`` the default reference is not the medoid but the supported
        demonstrations' whole episodes
        (:func:`baselines.references.cached_phase_traces`): the STARHMM is fitted on all of
        them; a ``reference`` given (traces, demonstrations or a fitted STARHMM) replaces them.
    """

    def __init__(
        self,
        env: gym.Env,
        shaping: str = "none",
        mode: str = "paper",
        gamma: float = 0.99,
        n_demos: int = 10,
        demo_seed: int = 0,
        reference: np.ndarray | None = None,
        scales: dict[str, float] | None = None,
        **shaping_kwargs: Any,
    ) -> None:
        import reward_shaping

        gym.utils.RecordConstructorArgs.__init__(
            self, shaping=shaping, mode=mode, gamma=gamma, n_demos=n_demos, demo_seed=demo_seed
        )
        if shaping == "phase-likelihood" and reference is None:
            from baselines.references import cached_phase_traces

            reference = cached_phase_traces(env.spec.id, n_demos, demo_seed)
        elif shaping != "none" and reference is None:
            from baselines.references import cached_reference

            built = cached_reference(env.spec.id, n_demos, demo_seed)
            if built["reference"] is None:
                raise ValueError(built["reason"])
            reference, scales = built["reference"], built["scales"]
        kwargs = dict(shaping_kwargs)
        if shaping in ("euclidean", "time-warping") and "c" not in kwargs and scales:
            kwargs["c"] = scales["c_euclidean" if shaping == "euclidean" else "c_time_warping"]
        shaped = reward_shaping.make(
            shaping,
            env,
            reference=None if shaping == "none" else reference,
            mode=mode,
            gamma=gamma,
            **kwargs,
        )
        super().__init__(shaped)


def make_model(
    algo: str,
    env_id: str,
    *,
    seed: int,
    env_kwargs: dict[str, Any] | None = None,
    wrap: Callable[[gym.Env, float], gym.Env] | None = None,
    overrides: dict[str, Any] | None = None,
    tensorboard_log: str | None = None,
    hyperparams_path: str | None = None,
    sensors: Any = None,
) -> Any:
    """An SB3 model on a seeded ``DummyVecEnv`` of ``env_id``, hyperparameters from the yml.

    Parameters
    ----------
    algo : str
        A key of :data:`ALGOS`. A :data:`DEMO_ALGOS` learner (``sac-demo``) reads its
        algorithm's yml entry and gets a :class:`baselines.demo_replay.DemoReplayBuffer`
        (kwarg ``demo_fraction``, default 0.5: RLPD's symmetric sampling); fill it with
        :func:`baselines.demo_replay.add_demonstrations` before ``learn``.
    env_id : str
        The task.
    seed : int
        Seeds the model (``set_random_seed``) and the VecEnv (sub-env i resets first with
        ``seed + i``; later resets continue each sub-env's own generator).
    env_kwargs : dict, optional
        ``gym.make`` kwargs.
    wrap : callable ``(env, gamma) -> env``, optional
        Applied to every sub-env before ``Monitor`` (the cell's shaping), with the model's gamma.
    overrides : dict, optional
        Replace yml entries (``n_steps``, ``learning_starts``, ``n_envs``, ``normalize``, ...).
    tensorboard_log : str, optional
        Handed to SB3's logger.
    sensors : list of str, optional
        ``SensorTrace`` specs of a Gymnasium MuJoCo id (which is wrapped in ``SensorTrace``
        always: ``lfd_gym.wrappers.make_traced``).

    Returns
    -------
    stable_baselines3 model
        ``model.get_vec_normalize_env()`` is the ``VecNormalize`` when ``normalize`` is set.
    """
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    import lfd_gym  # noqa: F401
    from lfd_gym.wrappers import make_traced

    entry = load_hyperparams(algo, env_id, hyperparams_path)
    given = dict(overrides or {})
    if not {**entry, **given}.get("monitor_kwargs"):
        given["monitor_kwargs"] = {"info_keywords": ("is_success",)}
    yml = os.path.basename(hyperparams_path or f"{DEMO_ALGOS.get(algo, algo)}.yml")
    hp = read_expressions(entry, f"{yml}[{env_id}]")
    hp.update(read_expressions(given, f"{algo}.kwargs"))
    for key in ("n_timesteps", "env_wrapper", "frame_stack", "callback", "vec_env_wrapper"):
        hp.pop(key, None)
    policy = hp.pop("policy", "MlpPolicy")
    n_envs = int(hp.pop("n_envs", 1))
    normalize = hp.pop("normalize", False)
    monitor_kwargs = hp.pop("monitor_kwargs")
    noise_type, noise_std = hp.pop("noise_type", None), hp.pop("noise_std", 0.1)
    for key in ("learning_rate", "clip_range"):
        if key in hp:
            hp[key] = _schedule(hp[key])
    gamma = float(hp.get("gamma", 0.99))
    kwargs = dict(env_kwargs or {})

    def make_one() -> gym.Env:
        env = make_traced(env_id, sensors, **kwargs)
        if wrap is not None:
            env = wrap(env, gamma)
        return Monitor(env, **monitor_kwargs)

    venv = DummyVecEnv([make_one] * n_envs)
    venv.seed(seed)
    if normalize:
        norm = {} if normalize is True else normalize
        venv = VecNormalize(venv, gamma=gamma, **norm)
    if noise_type == "normal":
        n = venv.action_space.shape[0]
        hp["action_noise"] = NormalActionNoise(np.zeros(n), noise_std * np.ones(n))
    elif noise_type is not None:
        raise ValueError(f"noise_type {noise_type!r} is not supported; use 'normal'")
    if algo in DEMO_ALGOS:
        from baselines.demo_replay import DemoReplayBuffer

        hp["replay_buffer_kwargs"] = {
            **(hp.get("replay_buffer_kwargs") or {}),
            "demo_fraction": float(hp.pop("demo_fraction", 0.5)),
        }
        hp["replay_buffer_class"] = DemoReplayBuffer
    cls = _algo_class(algo)
    return cls(policy, venv, seed=seed, verbose=0, tensorboard_log=tensorboard_log, **hp)


class DeterministicPolicy:
    """``policy(obs) -> action``: ``model.predict(obs, deterministic=True)`` for one observation
    of a ``Box`` observation space, bit for bit, at a fraction of its cost per call.

    ``BasePolicy.predict`` sets the network's training mode, checks and converts the observation
    and reshapes the action on every call; in an evaluation episode that is most of the
    policy's time (issue 21: 1.2 ms of a 4.7 ms evaluation step on ``SitUpJoint-v0``). This
    keeps what ``predict`` computes and drops what it repeats: it sets the evaluation mode only
    when the network is in training mode (``learn`` switches it back between evaluations),
    then runs the same ``policy._predict`` under ``torch.no_grad`` on the same tensor and clips
    (or unscales, for a squashed policy) the action the same way. Any other observation space (a
    ``Dict``) calls ``model.predict``. ``tests/baselines/test_sb3.py`` checks the identity.
    """

    def __init__(self, model: Any) -> None:
        self.model = model
        self._policy = model.policy
        self._lean = isinstance(self._policy.observation_space, gym.spaces.Box)

    def __call__(self, obs: Any) -> Any:
        if not self._lean:
            return self.model.predict(obs, deterministic=True)[0]
        import torch

        policy = self._policy
        if policy.training:
            policy.set_training_mode(False)
        space = policy.action_space
        with torch.no_grad():
            out = policy._predict(torch.as_tensor(np.asarray(obs)[None]), deterministic=True)
        action = out.numpy().reshape(space.shape)
        if isinstance(space, gym.spaces.Box):
            if policy.squash_output:
                return policy.unscale_action(action)
            return np.clip(action, space.low, space.high)
        return action
