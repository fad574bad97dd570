"""NPDP policy iteration (Section III-C of the bimanual paper) on a toy chain."""

from __future__ import annotations

import numpy as np
import pytest

from baselines.sequencing import NPDP, Outcome, run_sequence


def _chain(gamma: float) -> NPDP:
    """Prototypes at x = 0, 1, 2 (phase 0); "step" moves one right (from 2 it ends with reward
    10), "stop" ends the trial with reward 1."""
    X = np.array([[0.0], [1.0], [2.0]])
    outcomes = []
    for i in range(3):
        nxt = np.array([[i + 1.0]])
        last = i == 2
        outcomes.append({
            "stop": Outcome(1.0, nxt, np.array([0]), np.array([True])),
            "step": Outcome(10.0 if last else 0.0, nxt, np.array([0]), np.array([last])),
        })  # fmt: skip
    return NPDP(X, np.zeros(3, dtype=int), outcomes, gamma=gamma, bandwidth=0.05)


def test_policy_iteration_finds_the_delayed_reward():
    far = _chain(0.9).solve()
    assert far.policy_ == ["step", "step", "step"]
    # V = 10 at x = 2, 9 at 1, 8.1 at 0 (the kernel is narrow: exact lookup)
    np.testing.assert_allclose(far.theta_, [8.1, 9.0, 10.0], rtol=1e-6)
    assert far.act(np.array([0.1]), 0) == "step"
    near = _chain(0.05).solve()  # myopic: stop early, except at the end
    assert near.policy_ == ["stop", "stop", "step"]
    np.testing.assert_allclose(near.value(np.array([[2.0]]), np.array([0])), [10.0])


def test_kernel_respects_the_phase_and_bad_input():
    npdp = _chain(0.9)
    k = npdp.kernel(np.array([[1.0], [1.0]]), np.array([0, 3]))
    np.testing.assert_allclose(k[0], [0, 1, 0], atol=1e-12)
    np.testing.assert_array_equal(k[1], 0.0)  # no prototype of phase 3
    with pytest.raises(ValueError, match="gamma"):
        NPDP(npdp.X, npdp.phases, npdp.outcomes, gamma=1.0, bandwidth=1.0)
    with pytest.raises(ValueError, match="outcomes"):
        NPDP(npdp.X, npdp.phases, npdp.outcomes[:2], gamma=0.5, bandwidth=1.0)
    with pytest.raises(ValueError, match="bandwidth"):
        NPDP(npdp.X, npdp.phases, npdp.outcomes, gamma=0.5, bandwidth=0.0)
    with pytest.raises(ValueError, match="prototypes"):
        NPDP(np.zeros(3), npdp.phases, npdp.outcomes, gamma=0.5, bandwidth=1.0)


def test_task_primitives_match_the_env():
    import gymnasium as gym

    import lfd_gym  # noqa: F401
    from baselines.experiments.boxlift_sequencing import kernel_coords, task_actions

    env = gym.make("lfd_gym/BoxLift-v0")
    env.reset(seed=0)
    for name in ("raise", "move-left"):
        np.testing.assert_allclose(task_actions(name, np.zeros(2)),
                                   env.unwrapped.task_primitive(name))  # fmt: skip
    s = np.arange(45.0)
    np.testing.assert_allclose(kernel_coords(s), [0, 1, 2, 7, 7, 7, 10, 10, 10])


TRANSITIONS = [(1, 2), (1, 5), (2, 3), (5, 3), (3, 4)]
TASKS = ["raise", "move-left"]


def _prefer_transitions(phase: int, allowed: list[str]) -> str:
    """A policy that always prefers a transition primitive (the one that loops in issue 22)."""
    return next((m for m in allowed if m not in TASKS), allowed[-1])


def test_the_papers_move_left_sequence_as_a_policy():
    from baselines.experiments.boxlift_sequencing import paper_move_left

    assert paper_move_left(1, ["1->2", "1->5", *TASKS]) == "1->2"
    assert paper_move_left(1, ["1->5", *TASKS]) == "move-left"  # 1->2 used up its attempts
    assert paper_move_left(2, ["2->3", *TASKS]) == "move-left"
    run = run_sequence(paper_move_left, lambda p: (2, False),
                       start_phase=1, transitions=TRANSITIONS, task_primitives=TASKS,
                       max_primitives=6)  # fmt: skip
    assert run.primitives == ["1->2", "move-left"] and run.end == "absorbing"


def test_a_trial_needs_a_policy():
    from baselines.experiments.boxlift_sequencing import trial

    with pytest.raises(ValueError, match="needs an npdp policy or a policy callable"):
        trial(None, None, "move-left", 400, box_left=True)  # type: ignore[arg-type]


def test_a_transition_that_keeps_failing_ends_the_trial_in_bounded_primitives():
    calls = []

    def never(prim: str) -> tuple[int, bool]:  # no transition ever happens
        calls.append(prim)
        return (1, False)

    run = run_sequence(_prefer_transitions, never, start_phase=1, transitions=TRANSITIONS,
                       task_primitives=TASKS, max_primitives=50)  # fmt: skip
    # each of phase 1's two transitions is tried once, then a task primitive absorbs
    assert run.primitives == ["1->2", "1->5", "move-left"]
    assert run.end == "absorbing" and len(calls) == 3
    assert run.phases == [1, 1, 1]


def test_a_failed_transition_is_retried_at_most_attempts_times():
    calls = []

    def second_time(prim: str) -> tuple[int, bool]:  # 1->2 shows only on its second run
        calls.append(prim)
        if prim == "1->2":
            return (2 if calls.count("1->2") == 2 else 1, False)
        return (int(prim.split("->")[1]) if "->" in prim else 4, False)

    run = run_sequence(_prefer_transitions, second_time, start_phase=1, transitions=TRANSITIONS,
                       task_primitives=TASKS, max_primitives=10, attempts=2)  # fmt: skip
    assert run.primitives == ["1->2", "1->2", "2->3", "3->4", "move-left"]
    assert run.phases == [1, 2, 3, 4, 4]
    calls.clear()
    never = run_sequence(_prefer_transitions, lambda p: (1, False), start_phase=1,
                         transitions=TRANSITIONS, task_primitives=TASKS, max_primitives=50,
                         attempts=3)  # fmt: skip
    # a transition that never shows: 3 runs of each of phase 1's two, then absorbing
    assert never.primitives == ["1->2"] * 3 + ["1->5"] * 3 + ["move-left"]
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="attempts must be an int >= 1"):
            run_sequence(_prefer_transitions, lambda p: (1, False), start_phase=1,
                         transitions=TRANSITIONS, task_primitives=TASKS, max_primitives=3,
                         attempts=bad)  # fmt: skip


def test_successful_transitions_run_through_and_the_hard_bound_holds():
    def works(prim: str) -> tuple[int, bool]:
        return (int(prim.split("->")[1]) if "->" in prim else 4, False)

    run = run_sequence(_prefer_transitions, works, start_phase=1, transitions=TRANSITIONS,
                       task_primitives=TASKS, max_primitives=6)  # fmt: skip
    assert run.primitives == ["1->2", "2->3", "3->4", "move-left"] and run.end == "absorbing"
    short = run_sequence(_prefer_transitions, works, start_phase=1, transitions=TRANSITIONS,
                         task_primitives=TASKS, max_primitives=2)  # fmt: skip
    assert short.primitives == ["1->2", "2->3"] and short.end == "max primitives"


def test_run_sequence_bad_input():
    def ok(prim: str) -> tuple[int, bool]:
        return (1, False)

    with pytest.raises(ValueError, match="max_primitives"):
        run_sequence(_prefer_transitions, ok, start_phase=1, transitions=TRANSITIONS,
                     task_primitives=TASKS, max_primitives=0)  # fmt: skip
    with pytest.raises(ValueError, match="task_primitives"):
        run_sequence(_prefer_transitions, ok, start_phase=1, transitions=TRANSITIONS,
                     task_primitives=[], max_primitives=3)  # fmt: skip
    with pytest.raises(ValueError, match="choose returned"):
        run_sequence(lambda p, a: "2->3", ok, start_phase=1, transitions=TRANSITIONS,
                     task_primitives=TASKS, max_primitives=3)  # fmt: skip


def test_move_left_rewards_every_primitive_for_the_box_travel_it_makes():
    """Issue 22: in move-left a transition DMP earns the box's leftward travel it makes (10 per
    m, the mean over its samples), so a DMP that pushes the box right costs the trial; in lift
    the DMPs earn 0 (the final state is rewarded)."""
    from baselines.experiments.boxlift_sequencing import transition_reward

    s0 = np.zeros(45)
    s0[1] = 0.10
    ends = np.zeros((3, 45))
    ends[:, 1] = [0.05, 0.04, 0.06]  # pushed 5 cm right on average
    assert transition_reward("move-left", s0, ends) == pytest.approx(-0.5)
    assert transition_reward("lift", s0, ends) == 0.0


def test_a_resume_keeps_only_the_trials_of_the_policy_there_now():
    """``policy_digest`` names the code and settings of the high-level policy: the same on every
    call, another for other settings, so a resume reruns trials a changed policy would not run
    the same (issue 22: after the move-left reward changed, the old trials were kept)."""
    import argparse

    from baselines.experiments.boxlift_sequencing import policy_digest

    args = argparse.Namespace(starts=20, samples=10, attempts=2)
    first = policy_digest(args)
    assert first.startswith("sha256:") and len(first) == 7 + 16
    assert policy_digest(argparse.Namespace(starts=20, samples=10, attempts=2)) == first
    assert policy_digest(argparse.Namespace(starts=20, samples=5, attempts=2)) != first
