"""Vector environments of the lfd-gym ids: ``gym.make_vec(id, n)``.

Every lfd-gym env reports its sensor traces in one shape, zero-padded to ``max_trace_samples``
rows with their lengths in ``info["sensor_trace_len"]`` (issue 19), so Gymnasium's vector envs
stack them however they are built: ``gym.make_vec`` in any mode, or by hand
(``gym.vector.SyncVectorEnv([lambda: gym.make(id)] * n)``, ``AsyncVectorEnv`` likewise, with
any wrappers), and ``unpad_traces(info)`` gives back exactly the single-environment traces,
across autoresets.

Every id is registered with a ``vector_entry_point`` (:class:`PaddedVectorEntryPoint`, by name,
so that specs serialise), which Gymnasium's default vectorization mode calls: a
``SyncVectorEnv`` of plain sub-environments (:func:`make_padded_vec`; they were wrapped in
:class:`lfd_gym.wrappers.PadSensorTrace` before the envs padded their traces themselves).
Gymnasium refuses the ``wrappers=`` argument in that mode ("Cannot use `vector_entry_point`
vectorization mode with the wrappers argument"): name the mode::

    gym.make_vec(id, n, vectorization_mode="async", wrappers=[MyWrapper])

Example
-------
>>> import gymnasium as gym
>>> import lfd_gym
>>> from lfd_gym.wrappers import unpad_traces
>>> envs = gym.make_vec("lfd_gym/Walk-v0", 2)
>>> _, info = envs.reset(seed=0)
>>> [t.shape for t in unpad_traces(info)]
[(1, 7), (1, 7)]
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym

__all__ = ["PaddedVectorEntryPoint", "entry_point_name", "make_padded_vec"]


def make_padded_vec(
    env_id: str,
    num_envs: int,
    *,
    vectorization_mode: str = "sync",
    max_episode_steps: int | None = None,
    **env_kwargs: Any,
) -> gym.vector.VectorEnv:
    """A vector env of ``num_envs`` sub-envs ``gym.make(env_id, **env_kwargs)``.

    Parameters
    ----------
    env_id : str
        A registered lfd-gym id.
    num_envs : int
        Number of sub-environments (>= 1).
    vectorization_mode : {"sync", "async"}
        Gymnasium's ``SyncVectorEnv`` (one process) or ``AsyncVectorEnv`` (one per sub-env).
    max_episode_steps : int, optional
        ``TimeLimit`` of each sub-env (default: the registered one).
    **env_kwargs
        Passed to ``gym.make`` (validated by the env: a typo raises ``TypeError``).
    """
    if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
        raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
    vectors = {"sync": gym.vector.SyncVectorEnv, "async": gym.vector.AsyncVectorEnv}
    if vectorization_mode not in vectors:
        raise ValueError(
            f"vectorization_mode must be 'sync' or 'async', got {vectorization_mode!r}"
        )
    if max_episode_steps is not None:
        env_kwargs["max_episode_steps"] = max_episode_steps

    def make_one() -> gym.Env:
        return gym.make(env_id, **env_kwargs)

    return vectors[vectorization_mode]([make_one for _ in range(num_envs)])


class PaddedVectorEntryPoint:
    """The ``vector_entry_point`` of one id: ``gym.make_vec(id, n, **kwargs)`` calls it.

    Registered by name (``"lfd_gym.vector:SitUp_v0"``, see :func:`entry_point_name`), since
    Gymnasium serialises specs (Minari datasets store them) only with string entry points.

    Parameters
    ----------
    env_id : str
        The id it builds.
    """

    def __init__(self, env_id: str) -> None:
        self.env_id = env_id

    def __call__(self, num_envs: int = 1, **kwargs: Any) -> gym.vector.VectorEnv:
        return make_padded_vec(self.env_id, num_envs, **kwargs)

    def __repr__(self) -> str:
        return f"lfd_gym.vector.PaddedVectorEntryPoint({self.env_id!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, PaddedVectorEntryPoint) and other.env_id == self.env_id

    def __hash__(self) -> int:
        return hash((PaddedVectorEntryPoint, self.env_id))


def entry_point_name(env_id: str) -> str:
    """The registered ``vector_entry_point`` string of an lfd-gym id.

    >>> entry_point_name("lfd_gym/SitUp-v0")
    'lfd_gym.vector:SitUp_v0'
    """
    namespace, _, name = env_id.partition("/")
    if namespace != "lfd_gym" or not name:
        raise ValueError(f"env_id must be an 'lfd_gym/<Name>-v<N>' id, got {env_id!r}")
    return f"{__name__}:{name.replace('-', '_')}"


def __getattr__(name: str) -> PaddedVectorEntryPoint:
    """``lfd_gym.vector.SitUp_v0`` and the like: the entry point of each registered id."""
    import lfd_gym

    for env_id in lfd_gym.REGISTERED_IDS:
        if entry_point_name(env_id) == f"{__name__}:{name}":
            return PaddedVectorEntryPoint(env_id)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
