"""Verdicts on the STARHMM and shaping-wrapper survivors of ``python benchmarks/mutation.py``.

Same format as :mod:`benchmarks.mutation_verdicts` (read with it into results/mutation/):
``"killed since"``: a test added after the run kills them, each checked by running the new test
file in mutmut's working copy with ``MUTANT_UNDER_TEST=<name>`` (fails) and
``MUTANT_UNDER_TEST=none`` (passes); ``"equivalent"``: the mutants cannot change behaviour,
``why`` says why. These replace the ``"open"`` verdicts of the same mutants there.
"""

from __future__ import annotations

from benchmarks.mutation_verdicts import names

_STARHMM = "reward_shaping.starhmm.x"
_WRAPPERS = "reward_shaping.wrappers.x"

VERDICTS: list[dict[str, object]] = [
    {
        "verdict": "killed since",
        "why": "tests/reward_shaping/test_mutation_starhmm.py (verified per mutant with "
        "MUTANT_UNDER_TEST in mutmut's working copy): `logsumexp` against scipy on rows of "
        "scale 1000, 0 and -1000 and on unit axes (shift per row, squeeze of the reduced axis "
        "only); the E-step's `neg` and `log_likelihood` of two trajectories against a "
        "brute-force sum over every phase path and termination sequence; `predict_proba` of a "
        "list; `transition_prob` with features unlike the states, long-double input (float64 "
        "out), phases -1 and n_phases; the online filter against a probability-space forward "
        "filter with actions and features, without actions (intercepts), with float16 and "
        "long-double states/actions/features (the numba kernel takes neither), its "
        "`predictive`/`filtered` attributes and a states array of the wrong width.",
        "mutants": [
            *names(f"{_STARHMM}_logsumexp", 4, 7, 11, 34, 36),
            *names(f"{_STARHMM}ǁOnlineFilterǁupdate", 4, 6, 7, 15, 18, 20, 24, 26, 28, 75, 78),
            *names(f"{_STARHMM}ǁSTARHMMǁ_estep", 64, 109),
            *names(f"{_STARHMM}ǁSTARHMMǁpredict_proba", 14),
            *names(f"{_STARHMM}ǁSTARHMMǁtransition_prob", 3, 5, 13, 15, 17, 18, 19, 20, 21),
            *names(f"{_STARHMM}ǁSTARHMMǁtransition_prob", 24, 35, 38, 48),
        ],
    },
    {
        "verdict": "killed since",
        "why": "tests/reward_shaping/test_mutation_wrappers.py (verified per mutant with "
        "MUTANT_UNDER_TEST in mutmut's working copy), on a scripted stub env: `reset`'s "
        "`options` reach the env and `subgoal` is set; g = 1.5 is rejected; a paper-mode "
        "termination without `is_success` pays no shaping; the phase-likelihood progress at "
        "stride 3 over steps of 4, 4, 2 and 1 samples equals a hand-written forward filter of "
        "samples 0, 3, 6, 9 (reset's g included, a step without a model sample keeps g), and "
        "a filtered distribution that rounds to 1 + 4e-16 is clamped to 1.0.",
        "mutants": [
            *names(f"{_WRAPPERS}ǁPhaseLikelihoodShapingǁ_update", 1, 3, 4, 5, 7, 8, 25, 26),
            *names(f"{_WRAPPERS}ǁSubgoalShapingǁ_checked", 7),
            *names(f"{_WRAPPERS}ǁSubgoalShapingǁreset", 3, 5, 24),
            *names(f"{_WRAPPERS}ǁSubgoalShapingǁstep", 28),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "The E-step's `lm = np.full(b - a, +inf)` instead of -inf: the forward kernel "
        "writes `log_m[t]` for every t >= 1 and never reads `log_m[0]`, and the E-step reads "
        "only `lm[1:]`, so the initial value of entry 0 is never used. `per_traj.append(None)`: "
        "the per-trajectory list is returned only with `want_stats=False`, and both callers "
        "(`log_likelihood` and the BIC) take element [0], the total, which is still summed "
        "from `ll`.",
        "mutants": names(f"{_STARHMM}ǁSTARHMMǁ_estep", 46, 60),
    },
    {
        "verdict": "equivalent",
        "why": "`logsumexp(..., axis=1)` replaced by the default `axis=-1` on 2-d arrays (the "
        "same axis): the E-step's `li_n[1:] + e` has shape (N - 1, kappa) and the phase terms' "
        "logits `phi @ initiation.T` have shape (n, kappa), always 2-d (`phi` is stacked "
        "with a bias column by `_std_features`).",
        "mutants": [
            *names(f"{_STARHMM}ǁSTARHMMǁ_estep", 89),
            *names(f"{_STARHMM}ǁSTARHMMǁ_phase_terms", 11),
        ],
    },
    {
        "verdict": "killed since",
        "why": "The only survivor of the run from scratch (results/mutation_fresh, its "
        "numbering): the range error names `type(None)` instead of the wrapper. "
        "tests/reward_shaping/test_mutation_wrappers.py::test_a_subgoal_above_one_is_rejected "
        "now matches the whole message (verified: fails under MUTANT_UNDER_TEST, passes "
        "without).",
        "mutants": ["reward_shaping.wrappers.xǁSubgoalShapingǁ_checked__mutmut_9"],
    },
]
