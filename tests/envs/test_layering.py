"""The environment package imports none of the upper packages (``baselines``, ``reward_shaping``).

Checked in a fresh interpreter: in the test session other tests have imported the learners, which
would mask an import made by ``lfd_gym``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

_ROOT = Path(__file__).resolve().parents[2]
_UPPER = ("baselines", "reward_shaping")

_SCRIPT = """
import importlib, json, pkgutil, sys
upper = {upper!r}
def loaded():
    return sorted(m for m in sys.modules if m.split(".")[0] in upper)
import lfd_gym
after_package = loaded()
names = sorted(m.name for m in pkgutil.walk_packages(lfd_gym.__path__, "lfd_gym."))
for name in names:
    importlib.import_module(name)
import gymnasium as gym
for env_id in lfd_gym.ENV_IDS:
    gym.make(env_id).close()
print(json.dumps({{"package": after_package, "all": loaded(), "modules": names}}))
"""


@pytest.fixture(scope="module")
def imported() -> dict:
    env = {**os.environ, "PYTHONPATH": str(_ROOT), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    out = subprocess.run(
        [sys.executable, "-c", _SCRIPT.format(upper=_UPPER)],
        cwd=_ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_import_lfd_gym_loads_no_upper_package(imported):
    assert imported["package"] == []


def test_every_submodule_and_env_loads_no_upper_package(imported):
    # the walk found the modules (a wrong path would find none and check nothing)
    for name in (
        "lfd_gym.demos",
        "lfd_gym.human_demos",
        "lfd_gym.smoothing",
        "lfd_gym.teachers",
        "lfd_gym.wrappers",
        "lfd_gym.envs.child_humanoid",
        "lfd_gym.envs.sit_up",
        "lfd_gym.envs.walk",
        "lfd_gym.envs.apple_reach",
    ):
        assert name in imported["modules"]
    assert imported["all"] == []
