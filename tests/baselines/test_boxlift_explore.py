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


def test_every_dimension_has_a_row_and_only_the_lifts_yaw_is_left_out(table):
    assert len(table) == sum(len(_dim_kinds(t)) for t in TRANSITIONS)
    out = table[~table.explored]
    assert sorted(out.dimension) == ["left yaw", "right yaw"]
    assert set(out.transition) == {"3->4"}
    assert (out.action_std == 0).all()  # the demonstrations never turn a hand in the lift
    assert (table[table.explored].action_std > 1e-3).all()


def test_a_folder_without_the_libraries_is_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="--libraries"):
        library_rows(str(tmp_path), quiet=True)
