"""Mutation-gap tests of RSST's step 3 and step 7, its error messages, and the LCS label code.

Each test pins one documented rule with hand-built inputs and literal expectations (the
tolerances 1e-7 and 1e-9 of ``s_1`` are the numbers the module docstring states, written here as
literals, not read from the package). See benchmarks/mutation_verdicts_rsst_learners_store.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from reward_shaping.lcs import LabelCoder
from reward_shaping.rsst import change_points, n_essential, normalise_scores


def test_n_essential_of_no_singular_values_is_zero() -> None:
    """An empty spectrum (no matrix) has no essential vector: 0, not an IndexError."""
    assert n_essential([]) == 0
    assert n_essential(np.zeros(0)) == 0
    assert n_essential([0.0, 0.0]) == 0


@pytest.mark.parametrize("scale", [1.0, 2.0, 1e3])
def test_n_essential_drops_values_below_the_rank_tolerance(scale: float) -> None:
    """Values below 1e-7 s_1 count as 0 *before* the mean is taken (numerical rank).

    s = c (1, 0.5, 0.9e-7): with the tiny value dropped the mean is 0.5 c, so 0.5 c is
    essential (l = 2); kept, the mean is 0.5 c + 3e-8 c, more than 1e-9 s_1 above 0.5 c (l = 1).
    The scale c checks that the tolerance is relative to s_1.
    """
    s = scale * np.array([1.0, 0.5, 0.9e-7])
    assert np.mean([1.0, 0.5, 0.0]) == 0.5  # the oracle's mean, by numpy
    assert n_essential(s) == 2


def test_n_essential_keeps_a_value_exactly_at_the_rank_tolerance() -> None:
    """A value of exactly 1e-7 s_1 is *not* below the rank tolerance: it is kept, raises the
    mean to 0.5 + 3.3e-8 and so makes 0.5 inessential (l = 1; dropped it would give 2)."""
    assert n_essential([1.0, 0.5, 1e-7]) == 1


@pytest.mark.parametrize("scale", [1.0, 1e3])
def test_n_essential_tie_with_the_mean_is_relative_to_s1(scale: float) -> None:
    """Within 1e-9 s_1 below the mean counts as a tie with it (essential).

    s = c (1, 0.5 - 4e-10, 0): mean = c (0.5 - 1.33e-10), so s_2 is 2.7e-10 c below the mean,
    inside the tie 1e-9 c: l = 2 at every scale c (a tie of 1e-9 / c would miss it for c > 1).
    """
    s = scale * np.array([1.0, 0.5 - 4e-10, 0.0])
    gap = np.mean(s) - s[1]
    assert 0.0 < gap < 1e-9 * s[0]
    assert n_essential(s) == 2


def test_n_essential_counts_a_value_exactly_one_tie_below_the_mean() -> None:
    """``s_i >= mean - tie`` is inclusive: with s_1 = 1e9 the tie is exactly 1.0, and
    s = (1e9, 499999998.5, 0) has mean 499999999.5 (exact in binary), so s_2 = mean - tie
    exactly and l = 2."""
    s = np.array([1e9, 499999998.5, 0.0])
    assert 1e-9 * 1e9 == 1.0 and np.mean(s) - 1.0 == s[1]  # the exact tie, checked by numpy
    assert n_essential(s) == 2


def test_n_essential_keeps_a_cluster_below_one_whole() -> None:
    """A cluster that the mean cuts is kept whole (values within 1e-9 s_1 of their neighbour).

    s = (1, 1 - 3e-9, 1 - 3.5e-9): mean - tie = 1 - 3.17e-9, so s_2 counts and s_3 does not,
    but s_2 - s_3 = 5e-10 <= 1e-9: s_3 joins the cluster, l = 3 (all values below 1).
    """
    s = np.array([1.0, 1.0 - 3e-9, 1.0 - 3.5e-9])
    assert s[2] < np.mean(s) - 1e-9 <= s[1] and s[1] - s[2] <= 1e-9
    assert n_essential(s) == 3


def test_n_essential_cluster_step_exactly_one_tie() -> None:
    """The cluster rule ``s_{i-1} - s_i <= tie`` is inclusive: s = (1e9, 1e9 - 3, 1e9 - 4) has
    tie 1.0, mean - tie = 1e9 - 3.33 (s_2 counts, s_3 not), and s_2 - s_3 = 1.0 exactly: l = 3.
    """
    s = np.array([1e9, 1e9 - 3.0, 1e9 - 4.0])
    assert s[2] < np.mean(s) - 1.0 <= s[1] and s[1] - s[2] == 1.0
    assert n_essential(s) == 3
    assert n_essential(np.array([1e9, 1e9 - 3.0, 1e9 - 4.5])) == 2  # a step over the tie


def test_normalise_scores_errors_name_raw() -> None:
    """``normalise_scores``' input errors name its argument ``raw``, with the documented text."""
    with pytest.raises(ValueError, match=r"^raw must be finite; found NaN or inf at sample 1$"):
        normalise_scores([0.0, np.nan, 1.0], 3, 2)
    with pytest.raises(ValueError, match=r"^raw must be a 1-D array of floats, shape"):
        normalise_scores(np.zeros((2, 2)), 3, 2)
    with pytest.raises(
        ValueError, match=r"^raw must be non-negative \(x_tilde of rsst_raw_scores\)$"
    ):
        normalise_scores([0.0, -1.0], 3, 2)


def test_normalise_scores_of_empty_and_one_sample() -> None:
    """No samples give no scores; one positive sample is its own local maximum: score 1."""
    empty = normalise_scores([], 3, 2)
    assert empty.shape == (0,) and empty.dtype == np.float64
    np.testing.assert_array_equal(normalise_scores([5.0], 3, 2), [1.0])
    np.testing.assert_array_equal(normalise_scores([0.0], 3, 2), [0.0])


def test_change_points_min_separation_error_message() -> None:
    """A bad ``min_separation`` is reported with its meaning."""
    with pytest.raises(
        ValueError,
        match=r"^min_separation must be an integer >= 1 "
        r"\(minimum distance between peaks, in samples\), got 0$",
    ):
        change_points(np.zeros(5), min_separation=0)


def _private_use(text: str) -> bool:
    return all(0xE000 <= ord(ch) <= 0xF8FF for ch in text)


def test_label_coder_one_private_use_character_per_label() -> None:
    """The reference is encoded one character per label, all in the private-use area
    U+E000..U+F8FF (so valid UTF-8, no surrogates), and unknown labels share one further
    private-use character outside the reference's code."""
    ref = ["a", "b", "c", "a", "b"]
    coder = LabelCoder(ref)
    assert len(coder.reference) == len(ref)
    assert _private_use(coder.reference)
    assert len(set(coder.reference)) == 3
    assert coder.reference[0] == coder.reference[3] and coder.reference[1] == coder.reference[4]
    coder.reference.encode("utf-8")  # no lone surrogate
    filler = coder.encode(["zzz", "yyy"])
    assert len(filler) == 2 and filler[0] == filler[1]
    assert _private_use(filler) and filler[0] not in coder.reference
    filler.encode("utf-8")
    assert coder.encode(ref) == coder.reference
    assert coder.lcs(["b", "zzz", "a", "b"]) == 3
