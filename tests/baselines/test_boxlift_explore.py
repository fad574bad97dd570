"""``boxlift_explore`` (issue 22): what the demonstrations move, per transition and dimension."""

from __future__ import annotations

import warnings

import pytest

from baselines.experiments.boxlift_explore import action_table, library_rows
from baselines.experiments.boxlift_fig4 import base_library
from baselines.library import TRANSITIONS, _dim_kinds


@pytest.fixture(scope="module")
def table():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return action_table(base_library())


def test_the_yaw_is_left_out_and_the_demonstrations_show_why(table):
    assert len(table) == sum(len(_dim_kinds(t)) for t in TRANSITIONS)
    yaw = table.dimension.str.endswith("yaw")
    assert (~table[yaw].explored).all() and table[~yaw].explored.all()
    lift = table.transition == "3->4"
    assert (table[yaw & lift].action_std == 0).all()  # never turned in the lift
    # on an approach the yaw steps are the position steps' linear function
    assert (table[yaw & ~lift].yaw_r2_on_positions > 0.999).all()
    assert (table[~yaw].action_std > 1e-3).all()


def test_a_folder_without_the_libraries_is_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="--libraries"):
        library_rows(str(tmp_path), quiet=True)
