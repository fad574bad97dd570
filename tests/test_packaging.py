"""The wheel holds everything the packages hold: code, MJCF assets, configs, hyperparameters."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("lfd_gym", "reward_shaping", "baselines")


@pytest.mark.slow
def test_the_wheel_holds_every_file_of_the_packages(tmp_path: Path) -> None:
    tracked = subprocess.run(
        ["git", "ls-files", *PACKAGES], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    if not tracked:
        pytest.skip("not a git checkout")
    build = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stdout + build.stderr
    (wheel,) = tmp_path.glob("lfd_gym-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    missing = sorted(set(tracked) - names)
    assert not missing, f"in the checkout but not in the wheel: {missing}"
    # the shipped configs and the SB3 hyperparameters are data files, not modules
    assert "baselines/bench/configs/quick.yaml" in names
    assert "baselines/hyperparams/ppo.yml" in names
