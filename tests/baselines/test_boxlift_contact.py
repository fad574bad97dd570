"""Issue 22: the box-lift approach primitives make contact, not the 1 cm threshold.

The imitated 1->2 and 1->5 DMPs reproduce their demonstrations' end, and the primitives of the
committed Fig. 4 libraries (``results/boxlift_fig4/library_<variant>_reps0.npz``, REPS run 0 on the
contact-kernel model) end with the moving hand touching the object, on the box and on a round
object (the drum), by ``MARGIN_MM`` inside the env's 1 cm contact test.
"""

from __future__ import annotations

import os

import gymnasium as gym
import numpy as np
import pytest

import lfd_gym  # noqa: F401
from baselines.experiments.boxlift_fig4 import (
    approach_end_error_mm,
    base_library,
    end_gap_mm,
    geometry,
)
from baselines.library import N_BASIS, TRANSITIONS, _box_pose, to_frame

#: The nearest geom of the moving hand ends at most this far from the object (mm): 8 mm inside
#: the env's contact test (10 mm); <= 0 is touching.
MARGIN_MM = 2.0
LIBRARIES = os.path.join(os.path.dirname(__file__), "..", "..", "results", "boxlift_fig4")
SEEDS = (10_000, 10_001, 10_002)  # Fig. 4's first execution poses


@pytest.fixture(scope="module")
def lib():
    return base_library()


@pytest.mark.slow
def test_imitated_approach_reproduces_the_demonstrated_end(lib):
    """The approach segments end at rest and the DMP fit ends within 1 mm of them along the
    approach (10 basis functions left about 14 mm on 1->2, the defect of issue 22)."""
    for t in ((1, 2), (1, 5)):
        for obs, _ in lib.segments(t):
            assert np.abs(np.diff(obs[-2:, 27:35], axis=0)).max() < 1e-3  # m per step: at rest
    now = approach_end_error_mm(lib, N_BASIS)
    assert max(abs(v) for v in now.values()) < 1.0
    assert approach_end_error_mm(lib, 10)["1->2"] > 5.0  # the old fit: short of the end


@pytest.mark.slow
def test_approach_frames_take_the_demonstrated_offset_on_ties(lib):
    """Candidates that score alike (to round-off) give the first, the demonstrations' mean
    offset along the face, for every approach; 5->3 took a candidate 4 cm off (issue 22)."""
    env = gym.make("lfd_gym/BoxLift-v0")
    obs, _ = env.reset(seed=SEEDS[0])
    state, targets, _ = lib.state_of(obs)
    centre, yaw = _box_pose(state)
    for t in ((1, 2), (1, 5), (2, 3), (5, 3)):
        frame = lib.frames_for(t, state, targets)[0]
        along = to_frame(frame, np.r_[centre, yaw])[0]
        assert abs(along - lib.geometry["along"]) < 1e-9, t


def _end_gaps(lib, transition, object_name: str) -> list[float]:
    lib.geometry.update(geometry(object_name))
    gaps = []
    for seed in SEEDS:
        env = gym.make("lfd_gym/BoxLift-v0", object=object_name)
        obs, _ = env.reset(seed=seed)
        _, info, _ = lib.execute(env, obs, transition)
        gaps.append(end_gap_mm(env, TRANSITIONS[transition]))
        env.close()
    lib.geometry.update(geometry("box"))
    return gaps


@pytest.mark.slow
@pytest.mark.parametrize("object_name", ["box", "drum"])
@pytest.mark.parametrize("transition", [(1, 2), (1, 5)])
def test_imitation_primitives_end_in_contact(lib, transition, object_name):
    assert max(_end_gaps(lib, transition, object_name)) <= MARGIN_MM


@pytest.mark.slow
@pytest.mark.parametrize(
    ("variant", "transition", "object_name"),
    [
        ("stochastic", (1, 2), "box"),
        ("stochastic", (1, 2), "drum"),
        ("stochastic", (1, 5), "box"),
        ("stochastic", (1, 5), "drum"),
        ("map", (1, 2), "box"),
        ("map", (1, 2), "drum"),
        ("map", (1, 5), "box"),
        ("map", (1, 5), "drum"),
    ],
)
def test_learned_primitives_end_in_contact(lib, variant, transition, object_name):
    path = os.path.join(LIBRARIES, f"library_{variant}_reps0.npz")
    if not os.path.exists(path):
        pytest.skip(f"{path} not there (python -m baselines.experiments.boxlift_fig4)")
    learned = base_library().load_primitives(path)
    assert max(_end_gaps(learned, transition, object_name)) <= MARGIN_MM


@pytest.mark.slow
def test_a_reps_run_is_its_seed(lib):
    """One REPS seed is one learning run: the same seed learns the same library, another seed
    another one, no seed is the library's own; a bad seed is named."""
    from baselines.experiments.boxlift_fig4 import start_states

    starts = start_states(lib, 1)
    kw = dict(goal_updates=1, goal_episodes=4, weight_updates=1, weight_episodes=4)

    def goals(seed):
        learned = base_library().learn("map", starts, seed=seed, **kw)
        return np.concatenate([p.goal for p in learned.primitives.values()])

    assert np.array_equal(goals(3), goals(3))
    assert not np.allclose(goals(3), goals(4))
    assert np.array_equal(goals(None), goals(lib.seed))
    with pytest.raises(ValueError, match="seed"):
        base_library().learn("map", starts, seed=-1, **kw)


def test_executions_cycle_through_the_reps_runs(tmp_path):
    """Execution i of a learned variant runs REPS run i mod N (imitation: none, -1), and an
    executions file from before several runs reads as run 0's."""
    import pandas as pd

    from baselines.experiments.boxlift_fig4 import read_executions, run_of

    assert [run_of("stochastic", i, 5) for i in range(7)] == [0, 1, 2, 3, 4, 0, 1]
    assert run_of("imitation", 3, 5) == -1
    old = tmp_path / "executions_map_1-2-3-4.csv"
    pd.DataFrame({"variant": ["map", "imitation"], "sequence": ["1-2-3-4"] * 2,
                  "seed": [1, 2], "lifted": [True, False]}).to_csv(old, index=False)  # fmt: skip
    assert [r["reps_run"] for r in read_executions(str(old))] == [0, -1]
    assert read_executions(str(tmp_path / "missing.csv")) == []


def test_a_resume_keeps_the_planned_trials_and_nothing_else_is_lost(tmp_path):
    """A trials file without a ``variant`` column (Fig. 5, sequencing) reads as the named
    library's; a resume keeps rows whose REPS run is the plan's for their seed and those of
    seeds the plan lacks, a summary (``only``) keeps just the plan's."""
    import pandas as pd

    from baselines.experiments.boxlift_fig4 import execution_plan, planned, read_executions

    trials = tmp_path / "trials.csv"
    pd.DataFrame({"seed": [10, 11, 12, 99], "reps_run": [0, 0, 2, 4],
                  "lifted": [1, 0, 1, 1]}).to_csv(trials, index=False)  # fmt: skip
    plan = execution_plan("stochastic", [10, 11, 12], 5)
    assert plan == {10: 0, 11: 1, 12: 2}
    rows = read_executions(str(trials), "stochastic")
    assert [r["seed"] for r in planned(rows, plan)] == [10, 12, 99]  # 11 ran run 0, not 1
    assert [r["seed"] for r in planned(rows, plan, only=True)] == [10, 12]
    old = tmp_path / "old.csv"
    pd.DataFrame({"seed": [10, 11], "lifted": [1, 0]}).to_csv(old, index=False)
    assert [r["reps_run"] for r in read_executions(str(old), "imitation")] == [-1, -1]
    assert [r["reps_run"] for r in read_executions(str(old), "map")] == [0, 0]


def test_a_resume_reruns_the_rows_another_library_made(tmp_path):
    """After a relearning the rows of the old libraries are not resumed as the new ones':
    every row names its library (``library_digest``), a resume keeps those of the library
    there now; a row naming none (a file from before) is rerun, and so is an imitation row
    named before the imitation library's digest named its primitives (the pooled dynamics
    prior changed them, issue 22). Summaries do not check."""
    import numpy as np
    import pandas as pd

    from baselines.experiments.boxlift_fig4 import (
        library_digest,
        library_path,
        planned,
        read_executions,
    )

    np.savez(library_path(str(tmp_path), "map", 0), goal_12=np.zeros(4))
    old = library_digest(str(tmp_path), "map", 0)
    assert old.startswith("sha256:") and len(old) == 7 + 16
    # the imitation library is rebuilt from the demonstrations: its rows name its primitives, so
    # a row from before (named "imitation") is rerun, and the digest is the same on every call
    imit = library_digest(str(tmp_path), "imitation", -1)
    assert imit.startswith("imitation:sha256:") and imit == library_digest(
        "elsewhere", "imitation", -1
    )
    rows = [{"seed": 1, "reps_run": -1, "library": "imitation"},
            {"seed": 2, "reps_run": -1, "library": imit}]  # fmt: skip
    assert [r["seed"] for r in planned(rows, {1: -1, 2: -1}, digests={-1: imit})] == [2]
    trials = tmp_path / "trials.csv"
    pd.DataFrame({"seed": [10, 11, 12], "reps_run": [0, 0, 0],
                  "library": [old, old, None]}).to_csv(trials, index=False)  # fmt: skip
    rows = read_executions(str(trials), "map")
    plan = {10: 0, 11: 0, 12: 0}
    assert [r["seed"] for r in planned(rows, plan, digests={0: old})] == [10, 11]
    np.savez(library_path(str(tmp_path), "map", 0), goal_12=np.ones(4))  # relearned
    new = library_digest(str(tmp_path), "map", 0)
    assert new != old
    assert planned(rows, plan, digests={0: new}) == []
    assert len(planned(rows, plan, only=True)) == 3


def test_a_partial_report_plots_a_variant_that_has_one_sequence_only(tmp_path):
    """A report written while one variant's second sequence has not started draws no bars
    there instead of failing (it did once, between two runs sharing a folder)."""
    import pandas as pd

    from baselines.experiments.boxlift_fig4 import _plot, _summary

    rows = [{"variant": "imitation", "sequence": seq, "reps_run": -1, "seed": s,
             f"1->{m}": True, f"{m}->3": True, "3->4": s % 2 == 0, "lifted": s % 2 == 0}
            for seq, m in (("1-2-3-4", 2), ("1-5-3-4", 5)) for s in range(4)]  # fmt: skip
    rows += [{"variant": "map", "sequence": "1-2-3-4", "reps_run": 0, "seed": s, "1->2": True,
              "2->3": True, "3->4": True, "lifted": True} for s in range(4)]  # fmt: skip
    text, table = _summary(pd.DataFrame(rows))
    assert "REPS, MAP model | 1-2-3-4 | overall (lift 15 s) | 4/4" in text
    path = tmp_path / "fig4.png"
    _plot(str(path), table)
    assert path.stat().st_size > 10_000


def test_the_meta_names_the_command_of_the_folders_own_options():
    """``run_command``: the Fig. 4 folder's command, with the options that differ from the
    defaults (a ten-run folder's meta must not name the default five-run command)."""
    import argparse

    from baselines.experiments.boxlift_fig4 import (
        EXECUTIONS_COMMAND,
        REPS_RUNS,
        VARIANTS,
        run_command,
    )

    args = argparse.Namespace(variants=list(VARIANTS), reps_runs=REPS_RUNS, executions=25,
                              out="results/boxlift_fig4")  # fmt: skip
    assert run_command(args) == EXECUTIONS_COMMAND
    args = argparse.Namespace(variants=["map"], reps_runs=10, executions=50, out="elsewhere")
    assert run_command(args, "--model-returns") == (
        "python -m baselines.experiments.boxlift_fig4 --variants map --reps-runs 10 "
        "--executions 50 --out elsewhere --model-returns --quiet"
    )
