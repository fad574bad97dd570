"""The BoxLift-v0 fall diagnostic of issue 21 (``baselines.experiments.boxlift_falls``): which
training cell it replays, and the summary's counts."""

import pandas as pd
import pytest

from baselines.experiments.boxlift_falls import cell_of, committed, summary


def test_it_replays_the_leaderboards_box_pi2_cell():
    cell = cell_of(0)
    assert (cell.task, cell.learner, cell.shaping, cell.seed) == ("lfd_gym/BoxLift-v0", "pi2",
                                                                   "none", 0)  # fmt: skip
    # the committed raw cell of that key: 2 PI² updates of K = 10, then 2 more roll-outs
    assert committed(0) == {"episodes": 22, "steps": 8069}
    with pytest.raises(ValueError, match="seed must be one of the leaderboard"):
        cell_of(999)


def test_the_summary_counts_falls_and_their_ranks():
    rows = [  # seed 0, iteration 0: a fall with the best return, one time-limit roll-out
        {"seed": 0, "iteration": 0, "return": -40.0, "ended": "fall", "rank": 1, "steps": 90},
        {"seed": 0, "iteration": 0, "return": -400.0, "ended": "time limit", "rank": 2,
         "steps": 400},
    ]  # fmt: skip
    text = summary(pd.DataFrame(rows), {0: {"episodes": 2, "steps": 490}})
    assert "| 0 | 0 | 2 | 1 | -40.0 | -400.0 | 1 | 1 |" in text
    assert "(K = 2): 1 of 2 roll-outs ended with the box off the table; 1 of them" in text
    assert "the committed cell's: 2 and 490 (the same)" in text
