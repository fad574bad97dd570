"""Verdicts on survivors of RSST, the LCS coder, PTS, Q-learning, the store and the MDE.

Same format as :mod:`benchmarks.mutation_verdicts` (read with it): each entry of ``VERDICTS``
gives one reason for the mutants it lists (mutmut's names). ``"killed since"``: the tests named
fail with ``MUTANT_UNDER_TEST=<mutant>`` and pass with ``MUTANT_UNDER_TEST=none`` in mutmut's
``mutants/`` copy (checked for every mutant listed); ``"equivalent"``: the mutant cannot change
behaviour for a valid input, ``why`` says why. These replace the open verdicts of
``benchmarks/mutation_verdicts.py`` for the same mutants.
"""

from __future__ import annotations

from benchmarks.mutation_verdicts import names

_RSST = "reward_shaping.rsst.x_"
_LCS = "reward_shaping.lcs.xǁLabelCoderǁ__init__"
_STORE = "baselines.bench.store.xǁStoreǁ"
_Q = "baselines.qlearning.xǁQLearningǁ"
_RSST_TESTS = "tests/reward_shaping/test_mutation_rsst_lcs.py"
_LEARN_TESTS = "tests/baselines/test_mutation_learners_store.py"

VERDICTS: list[dict[str, object]] = [
    {
        "verdict": "killed since",
        "why": f"{_RSST_TESTS}: n_essential of an empty spectrum (6); the rank tolerance at "
        "scales 1, 2, 1e3 (14, 21) and a value exactly at 1e-7 s_1 (20); the tie with the mean "
        "at scale 1e3 (25) and exactly one tie below the mean with s_1 = 1e9, tie 1.0 (31); a "
        "cluster below 1 kept whole (41, 42) and a cluster step of exactly one tie (45, 25). "
        "Verified by MUTANT_UNDER_TEST.",
        "mutants": names(f"{_RSST}n_essential", 6, 14, 20, 21, 25, 31, 41, 42, 45),
    },
    {
        "verdict": "killed since",
        "why": f"{_RSST_TESTS}: test_normalise_scores_errors_name_raw (the messages' argument "
        "name 'raw' and the non-negative text, by pytest.raises(match=...)), "
        "test_normalise_scores_of_empty_and_one_sample (raw.size == 1 returns zeros for one "
        "sample, and fails on an empty one), test_change_points_min_separation_error_message. "
        "Verified by MUTANT_UNDER_TEST.",
        "mutants": [
            *names(f"{_RSST}normalise_scores", 18, 20, 21, 22, 27, 32),
            *names(f"{_RSST}change_points", 16, 24, 25),
        ],
    },
    {
        "verdict": "killed since",
        "why": f"{_RSST_TESTS}::test_label_coder_one_private_use_character_per_label: one "
        "character per reference label (the 'XXXX' join), all codes and the filler in the "
        "private-use area U+E000..U+F8FF and UTF-8-encodable (`_CODE_BASE - i` reaches the "
        "surrogates U+DFFF...). Verified by MUTANT_UNDER_TEST. (The equivalent verdict of "
        "benchmarks/mutation_verdicts.py on LabelCoder.__init__ 13, 16, 19 names mutants that "
        "were killed; its diffs are those of 14, 17, 20.)",
        "mutants": names(_LCS, 14, 17, 20),
    },
    {
        "verdict": "killed since",
        "why": f"{_LEARN_TESTS}: test_greedy_episode_takes_the_greedy_action_and_does_not_learn "
        "(episode 17: action None; 24: epsilon 1 in evaluation), "
        "test_greedy_convergence_evaluations_do_not_update_the_table (run 37, 39: the "
        "evaluation episode learns); test_mde_is_zero_below_the_tests_own_rejection_rate "
        "(mde 83: `above - below` is about 0 at delta = 0, so the MDE at power 0.02 is no longer "
        "0); test_claim_cell_done_and_written_cells_are_finished (claim_cell 1, 15, 16), "
        "test_claim_judges_staleness_at_the_claims_own_time (_claim 29, 33: a clock read after "
        "`now`). Verified by MUTANT_UNDER_TEST.",
        "mutants": [
            *names(f"{_Q}episode", 17, 24),
            *names(f"{_Q}run", 37, 39),
            *names("baselines.bench.power.x_mde", 83),
            *names(f"{_STORE}claim_cell", 1, 15, 16),
            *names(f"{_STORE}_claim", 29, 33),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "n_essential's cluster loop and zero test, for finite input (non-negative, sorted "
        "descending: singular values). 37 (`1 < count`): at count 1 the loop needs "
        "s_1 - s_2 <= tie and s_2 < mean - tie, but mean <= (s_1 + (m-1) s_2) / m gives "
        "s_2 < s_1 - m tie, a contradiction with a margin of (m-1) 1e-9 s_1, far above rounding. "
        "38 (`0 <= count`): count >= 1 whenever s_1 > 0, since s_1 >= mean > mean - tie. "
        "40 (`s[count] >= 0`): a zero s[count] would need s[count-1] <= tie = 1e-9 s_1, but "
        "every positive value left after the rank cut is >= 1e-7 s_1. 33 (`s >= 0` in the "
        "count): a zero counts only if mean <= tie, i.e. sum(s) <= 1e-9 m s_1, which needs "
        "m >= 1e9 singular values (RSST's m = min(w, n)). A random probe of 20000 spectra near "
        "the tolerances gave identical counts under each mutant.",
        "mutants": names(f"{_RSST}n_essential", 33, 37, 38, 40),
    },
    {
        "verdict": "equivalent",
        "why": "normalise_scores' `maximum_filter1d` in scipy's default mode 'reflect' instead "
        "of 'constant' 0: the input is checked non-negative and each window holds raw[t] >= 0, "
        "so 0 padding never raises a maximum; a reflected index (-k -> k-1, and likewise at the "
        "end, repeatedly only when the window covers the whole signal) lies inside the same "
        "window, so it adds no new value either. rsst_raw_scores' `stop` (`arr.size + max(...)`, "
        "`max(n, w - 2)`) only sizes the ring passed to `_extend_channels`, which computes its "
        "own end `n_x - max(n, w - 1)` and only needs the ring at least that large; both "
        "mutants make it larger or equal, never smaller. A bitwise probe (3000 short raw "
        "scores, 200 signals with w up to 8 > n + 2) agreed under each mutant.",
        "mutants": [
            *names(f"{_RSST}normalise_scores", 40),
            *names(f"{_RSST}rsst_raw_scores", 19, 25),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "`IncrementalPTS.extend`'s early return tested on `arr.shape[1] == 0` (never, "
        "n_channels >= 1 is checked just above) instead of `shape[0]`: a zero-row block then "
        "reaches `_RSSTBank.extend`, which for k = 0 only zeroes its `_n_new` (which "
        "IncrementalPTS never reads) and returns, and `_events = None` drops a cache that "
        "`events()` rebuilds from the unchanged bank (the same list).",
        "mutants": names("reward_shaping.pts.xǁIncrementalPTSǁextend", 11),
    },
    {
        "verdict": "equivalent",
        "why": "Q-learning: `learn=None` in the evaluation call is read only by the two "
        "`if learn:` tests, where None is False; `bool(info.get('is_success', None))` and "
        "`.get('is_success')` are False exactly when the `False` default gives False; "
        "`successes` is never empty (max_episodes >= 1 is checked, one append per episode) and "
        "holds the Python bools `episode` returns, so `np.asarray` gives a bool array with or "
        "without `dtype=bool`.",
        "mutants": [
            *names(f"{_Q}episode", 60, 62),
            *names(f"{_Q}run", 34, 65, 67),
        ],
    },
]
