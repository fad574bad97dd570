"""LCS length and the Eq. (7) PTS sub-goal index."""

from __future__ import annotations

import doctest

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import reward_shaping.lcs
from reward_shaping.lcs import LabelCoder, g_pts, lcs_length

# Paper-style single-character labels plus multi-character ones, which must not be split.
LABELS = st.sampled_from(["0", "1", "2", "a", "b", "10", "11", "ab"])
SEQS = st.lists(LABELS, max_size=12)


def brute_lcs(a: list[str], b: list[str]) -> int:
    """Textbook O(n*m) dynamic programme."""
    table = [[0] * (len(b) + 1) for _ in range(len(a) + 1)]
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            if x == y:
                table[i + 1][j + 1] = table[i][j] + 1
            else:
                table[i + 1][j + 1] = max(table[i][j + 1], table[i + 1][j])
    return table[-1][-1]


def test_hand_examples():
    assert lcs_length(list("abcde"), list("ace")) == 3
    assert lcs_length(["0", "1", "8", "a"], ["1", "a", "0"]) == 2
    assert lcs_length([], ["0"]) == 0
    # "10" is one label: it shares nothing with the labels "1" and "0".
    assert lcs_length(["10"], ["1", "0"]) == 0
    assert lcs_length(["10", "1"], ["1", "0", "10", "1"]) == 2


def test_g_pts_hand_examples():
    assert g_pts(["0", "1", "0"], ["0"]) == pytest.approx(1 / 3)
    assert g_pts(["0", "1", "0"], ["1", "0", "1", "0"]) == 1.0
    assert g_pts(["0", "1", "0"], ["b"]) == 0.0


def test_g_pts_empty_reference_is_zero():
    assert g_pts([], []) == 0.0
    assert g_pts([], ["0", "1"]) == 0.0


def test_bare_string_rejected():
    with pytest.raises(TypeError, match="not a str"):
        lcs_length("abc", ["a"])
    with pytest.raises(TypeError, match="reference"):
        g_pts("ab", ["a"])


def test_label_coder_unknown_labels_never_match():
    coder = LabelCoder(["0", "1"])
    assert coder.lcs(["x", "y", "0", "z", "1"]) == 2
    assert coder.lcs(["x", "y"]) == 0


@settings(max_examples=300, deadline=None)
@given(SEQS, SEQS)
def test_lcs_properties(a, b):
    n = lcs_length(a, b)
    assert n == lcs_length(b, a)
    assert 0 <= n <= min(len(a), len(b))
    assert n == brute_lcs(a, b)
    assert lcs_length(a, a) == len(a)


@settings(max_examples=200, deadline=None)
@given(SEQS, SEQS)
def test_g_pts_in_unit_interval(reference, current):
    g = g_pts(reference, current)
    assert 0.0 <= g <= 1.0
    if reference:
        assert g_pts(reference, reference) == 1.0
        assert g_pts(reference, reference + current) == 1.0


def test_doctests():
    assert doctest.testmod(reward_shaping.lcs).failed == 0
