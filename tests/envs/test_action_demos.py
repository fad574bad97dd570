"""Demonstrations in action space (``lfd_gym.demos.action_demos``): replay, files, bad input."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from lfd_gym.action_space_demos import action_demos_with_references, tracked
from lfd_gym.demos import DemoSet, action_demos, check_action_demos
from lfd_gym.wrappers import make_traced


def _replay(env_id: str, demos: DemoSet) -> list[np.ndarray]:
    """Observations of each demo's actions played again from its reset seed."""
    env = make_traced(env_id, None, **demos.env_kwargs)
    out = []
    for d in demos:
        obs, _ = env.reset(seed=d.seed)
        seen = [obs]
        for a in d.actions:
            obs, *_ = env.step(a)
            seen.append(obs)
        out.append(np.array(seen))
    env.close()
    return out


@pytest.mark.parametrize("env_id", ["SitUp-v0", "SitUpJoint-v0", "AppleReach-v0"])
def test_actions_replay_to_the_recorded_observations(env_id):
    demos = action_demos(env_id, 2, seed=3)
    assert demos.env_id == f"lfd_gym/{env_id}" and demos.env_kwargs == {}
    env = gym.make(demos.env_id)
    check_action_demos(demos, env.action_space)
    for d, seen in zip(demos, _replay(demos.env_id, demos), strict=True):
        np.testing.assert_array_equal(seen, d.observations)
        assert all(
            env.action_space.contains(np.asarray(a, env.action_space.dtype)) for a in d.actions
        )


def test_joint_path_actions_follow_the_kinesthetic_path_better_than_holding_home():
    """Replayed with the teacher (demonstrated condition), the joint-target actions reproduce
    the demonstrated joint path; the recorded action of ``collect`` (hold home) does not."""
    demos, refs = action_demos_with_references("SitUpJoint-v0", 2, 0, "demonstrated")
    for d, ref in zip(demos, refs, strict=True):
        replay = tracked("SitUpJoint-v0", d.observations)
        env = gym.make("lfd_gym/SitUpJoint-v0")
        home = env.unwrapped.home_action()
        home_q = env.unwrapped._act_mid + home * env.unwrapped._act_half
        err = np.sqrt(np.mean((replay - ref) ** 2))
        err_home = np.sqrt(np.mean((home_q - ref) ** 2))
        assert err < 0.5 * err_home


@pytest.mark.slow
def test_box_teacher_actions_replay_exactly_without_the_teacher():
    """The box teacher only computes targets (the physics is the teacher-free one), so its
    actions replayed in the learner's condition give the demonstrated trajectory exactly."""
    demos, refs = action_demos_with_references("BoxLift-v0", 1, 0, "learner")
    np.testing.assert_array_equal(demos[0].observations, refs[0])
    assert demos[0].success


def test_apple_path_is_retargeted_to_the_robot_and_the_apple():
    demos, refs = action_demos_with_references("AppleReach-v0", 1, 0, "demonstrated")
    d, ref = demos[0], refs[0]
    np.testing.assert_allclose(ref[0], d.observations[0, 12:15])  # grasp site at reset
    env = gym.make("lfd_gym/AppleReach-v0")
    _, info = env.reset(seed=d.seed)
    np.testing.assert_allclose(ref[-1], info["apple_position"])  # ends at the apple centre
    assert d.teacher["demonstrator"] == "A" and demos.env_kwargs == {"supported": True}


def test_keyframe_choices_of_the_sit_up_lift_to_sitting():
    demos = action_demos("lfd_gym/SitUp-v0", 3, seed=0, condition="demonstrated")
    for d in demos:
        assert d.actions[0] == 1  # the teacher lifts towards the sitting keyframe first
        assert d.success


def test_save_load_and_minari_round_trip(tmp_path, monkeypatch):
    demos = action_demos("SitUpJoint-v0", 1, seed=1)
    demos.save(tmp_path / "a.npz")
    back = DemoSet.load(tmp_path / "a.npz")
    assert back.source == demos.source and "joint" in back.source
    np.testing.assert_array_equal(back[0].actions, demos[0].actions)
    pytest.importorskip("minari")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    demos.to_minari("lfd_gym/situpjoint/actions-v0")
    again = DemoSet.from_minari("lfd_gym/situpjoint/actions-v0")
    np.testing.assert_array_equal(again[0].actions, demos[0].actions)
    assert again.source == demos.source


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="env_id"):
        action_demos("Hopper-v5", 1)
    with pytest.raises(ValueError, match="n_episodes"):
        action_demos("SitUp-v0", 0)
    with pytest.raises(ValueError, match="condition"):
        action_demos("SitUp-v0", 1, condition="supported")
    with pytest.raises(ValueError, match="seed"):
        action_demos("SitUp-v0", 1, seed=1.5)  # type: ignore[arg-type]


def test_bad_demonstrations_are_named():
    demos = action_demos("SitUpJoint-v0", 1, seed=2)
    space = gym.make("lfd_gym/SitUpJoint-v0").action_space
    with pytest.raises(ValueError, match=r"demos\[0\]\.actions has shape"):
        check_action_demos(demos, gym.spaces.Box(-1, 1, (3,)))
    bad = DemoSet(**{**demos.__dict__, "demos": [demos[0]]})
    bad.demos[0].actions = bad.demos[0].actions.copy()
    bad.demos[0].actions[5, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        check_action_demos(bad, space)
    bad.demos[0].actions[5, 0] = 2.0
    with pytest.raises(ValueError, match="not in the action space"):
        check_action_demos(bad, space)
    with pytest.raises(ValueError, match="empty"):
        check_action_demos(DemoSet(**{**demos.__dict__, "demos": []}), space)
    with pytest.raises(ValueError, match="must be a DemoSet"):
        check_action_demos([1, 2], space, name="demonstrations")
