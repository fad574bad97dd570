"""lfd-gym: robot learning-from-demonstration tasks on MuJoCo, as Gymnasium environments.

Importing ``lfd_gym`` registers every task id (Gymnasium 1.x has no plugin discovery; without
the import use ``gym.make("lfd_gym:lfd_gym/SitUp-v0")``). ``ENV_IDS`` lists them all.

Example:
    >>> import gymnasium as gym
    >>> import lfd_gym
    >>> env = gym.make("lfd_gym/SitUp-v0", supported=True)
    >>> obs, info = env.reset(seed=0)
    >>> info["sensor_trace"].shape, info["sensor_trace_len"]
    ((140, 11), 1)

Every sensor trace is padded with 0.0 (``lfd_gym.wrappers.TRACE_PAD``; not NaN, so that equal
infos compare equal under Gymnasium's ``data_equivalence``) to the env's ``max_trace_samples``
rows, the first ``info["sensor_trace_len"]`` of them recorded (``lfd_gym.wrappers.valid_trace``),
so that vector envs, ``gym.make_vec`` or built by hand, stack them; envs and wrappers pickle and
deep-copy exactly (a copy continues as the original would).
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from lfd_gym.vector import entry_point_name

__version__ = "0.1.0"

#: The v0 ids: the ids of the committed benchmark results, which tests and the benchmark
#: iterate over. Each stays registered, bit for bit, after a later version supersedes it.
ENV_IDS: tuple[str, ...] = (
    "lfd_gym/SitUp-v0",
    "lfd_gym/SitUpJoint-v0",
    "lfd_gym/Walk-v0",
    "lfd_gym/WalkJoint-v0",
    "lfd_gym/AppleReach-v0",
    "lfd_gym/BoxLift-v0",
)
#: The v1 ids (the task-design issue): a reward, success test or progress that no exploit of
#: ``lfd_gym.exploits`` beats; each env's manual says what changed from its v0.
V1_IDS: tuple[str, ...] = ("lfd_gym/WalkJoint-v1", "lfd_gym/AppleReach-v1", "lfd_gym/BoxLift-v1")
#: Every registered id.
REGISTERED_IDS: tuple[str, ...] = ENV_IDS + V1_IDS

_ENTRY_POINTS: dict[str, tuple[str, int]] = {
    "lfd_gym/SitUp-v0": ("lfd_gym.envs.sit_up:SitUpEnv", 2),
    "lfd_gym/SitUpJoint-v0": ("lfd_gym.envs.sit_up_joint:SitUpJointEnv", 60),
    "lfd_gym/Walk-v0": ("lfd_gym.envs.walk:WalkEnv", 4),
    "lfd_gym/WalkJoint-v0": ("lfd_gym.envs.walk_joint:WalkJointEnv", 80),
    "lfd_gym/AppleReach-v0": ("lfd_gym.envs.apple_reach:AppleReachEnv", 200),
    "lfd_gym/BoxLift-v0": ("lfd_gym.envs.box_lift:BoxLiftEnv", 400),
    "lfd_gym/WalkJoint-v1": ("lfd_gym.envs.walk_joint:WalkJointV1Env", 100),
    "lfd_gym/AppleReach-v1": ("lfd_gym.envs.apple_reach:AppleReachV1Env", 200),
    "lfd_gym/BoxLift-v1": ("lfd_gym.envs.box_lift:BoxLiftV1Env", 400),
}

for _env_id, (_entry_point, _max_steps) in _ENTRY_POINTS.items():
    if _env_id not in registry:
        register(
            id=_env_id,
            entry_point=_entry_point,
            vector_entry_point=entry_point_name(_env_id),
            max_episode_steps=_max_steps,
        )

__all__ = ["ENV_IDS", "REGISTERED_IDS", "V1_IDS", "__version__"]
