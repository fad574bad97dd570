"""Test configuration: headless MuJoCo rendering before anything imports mujoco's GL layer."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
