"""Verdicts on the survivors of ``python benchmarks/mutation.py`` (read into results/mutation/).

Each entry of ``VERDICTS`` gives one reason for the mutants it lists (mutmut's names):
``"equivalent"``: the mutants cannot change behaviour, ``why`` says why; ``"open"``: real gaps
that no test closes yet, ``why`` says what test would; ``"killed since"``: a test added after
the run kills them (checked by hand), still counted as survivors until mutmut re-runs them. A
survivor without a verdict is reported as open. Mutant numbers follow the source: after a change
to a function in scope, check its verdicts again (the report lists a verdict whose mutant was
killed or no longer exists).
"""

from __future__ import annotations


def names(prefix: str, *numbers: int) -> list[str]:
    """mutmut's names of the mutants ``numbers`` of the function ``prefix``."""
    return [f"{prefix}__mutmut_{n}" for n in numbers]


_PI2 = "baselines.pi2.x_"
_REPORT = "baselines.bench.report.x_"
_POWER = "baselines.bench.power.x_"
_STORE = "baselines.bench.store.x"
_LCS = "reward_shaping.lcs.x"

VERDICTS: list[dict[str, object]] = [
    {
        "verdict": "equivalent",
        "why": "A conversion to float64 dropped (`dtype=None` or no dtype) on arrays that the "
        "function then only compares, sorts, resamples by index or combines in true division, "
        "sums with floats or matrix products with float arrays: for every numeric input (the "
        "documented ones: floats, ints, bools) each result is the same float64 value; only "
        "the exception raised for a non-numeric input could differ.",
        "mutants": [
            *names(f"{_PI2}pi2_update", 14, 16),
            *names(f"{_PI2}probability_weights", 3, 5),
            *names("baselines.reps.xǁREPSǁupdate", 3, 5),
            *names(f"{_POWER}mde", 7, 9),
            *names(f"{_POWER}pooled_residuals", 3, 5),
            *names(f"{_REPORT}episodes_to_convergence", 2),
            *names(f"{_REPORT}poi_ci", 5, 7, 9, 11),
            *names(f"{_REPORT}iqm_ci", 5, 7),
            *names("reward_shaping.rsst.x_n_essential", 3, 5),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "`zip(..., strict=True)` weakened (`strict=False`, `None` or dropped) over two "
        "sequences built from the same source, of equal length by construction: strict only "
        "raises on unequal lengths, which cannot occur.",
        "mutants": [
            *names(f"{_REPORT}episodes_to_convergence", 18, 21, 22),
            *names("reward_shaping.pts.xǁIncrementalPTSǁevents", 11, 14, 15),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "An SQL statement's keywords and names in another case: SQLite's keywords, table "
        "and column names are case-insensitive.",
        "mutants": [
            *names(f"{_STORE}ǁStoreǁattempts", 7, 8),
            *names(f"{_STORE}ǁStoreǁstatuses", 7, 8),
            *names(f"{_STORE}ǁStoreǁ_claim", 10, 11, 18, 19, 43, 44),
            *names(f"{_STORE}ǁStoreǁclaim_cell", 8, 9),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "REPS's dual solved the same way: `method=None` makes scipy choose L-BFGS-B for a "
        "bounded problem without constraints, scipy reads method names case-insensitively, "
        "`maxiter` 1001 instead of 1000 never binds (the solve stops after a few dozen "
        "iterations), and `r + r.max()` equals `r - r.max()` because `r` was shifted to a "
        "maximum of 0 three lines above. The start `x0 = 2` instead of 1: the dual is strictly "
        "convex in eta, so L-BFGS-B stops at the same minimiser (to its ftol 1e-15, gtol "
        "1e-12; the KL test holds to 2e-8 either way).",
        "mutants": names("baselines.reps.x_reps_weights", 24, 43, 46, 55, 63),
    },
    {
        "verdict": "equivalent",
        "why": "The MDE's simulation unchanged in effect: `float('NAN')` is NaN; `axis=+1` is "
        "`axis=-1` on the (reps, n) arrays it is applied to; `side='left'` is "
        "`searchsorted`'s default; `side='right'` -> default changes the count only where "
        "`c - delta` equals a simulated difference exactly, a point the bisection's limit does "
        "not depend on; the bracket's top `- 1e-12` or `+ 1.000000000001` and 61 instead of 60 "
        "halvings change the bisection's result only below double precision (60 halvings "
        "already shrink the bracket below one ulp of the MDE).",
        "mutants": [
            *names(f"{_POWER}mde", 22, 30, 67, 77, 86, 90, 92),
            *names(f"{_POWER}_iqm", 8),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "The Mann-Whitney shortcut for two samples of one common value only skips a call "
        "that gives the same answer: scipy's `mannwhitneyu` returns p = 1.0 for them (checked), "
        "so disabling the shortcut (`np.all(None)`, `x != x[0]`) changes nothing; "
        "`alternative='two-sided'` is scipy's default and scipy lower-cases it "
        "(`'TWO-SIDED'` gives the same p-value, checked).",
        "mutants": names(f"{_REPORT}_mwu", 2, 3, 5, 15, 17),
    },
    {
        "verdict": "equivalent",
        "why": "PI²'s weights when every roll-out costs the same: the span fallback (1.0 -> "
        "2.0) divides `S - min S`, which is 0 there, so `exp(0) = 1` for every roll-out "
        "whatever the divisor.",
        "mutants": names(f"{_PI2}_probabilities", 17),
    },
    {
        "verdict": "equivalent",
        "why": "`np.einsum('KC,KC->C', ...)`: einsum subscripts are any letters, upper case "
        "included; the contraction is the same.",
        "mutants": names("reward_shaping.wrappers.xǁEuclideanShapingǁ_update", 24),
    },
    {
        "verdict": "equivalent",
        "why": "Walk's fall monitor: `reshape(-2, 6, 4)`: NumPy infers a negative size "
        "whatever its value (checked: shape (1, 6, 4)); `rows[:, :5]` passes one column more "
        "to the numba kernel, which reads only columns 0-3 of each quaternion row (numba is a "
        "declared dependency; the numpy fallback is never used).",
        "mutants": [
            *names("lfd_gym.envs.walk.x__tilted", 11),
            *names("lfd_gym.envs.walk.xǁWalkBaseǁ_step_outcome", 3),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "Q-learning: `rng.random() <= epsilon` instead of `<` differs only when the "
        "draw equals epsilon exactly (probability 2^-53 per call for the paper's 0.5 and for "
        "0.0); `info.get('is_success', None)` and `.get('is_success')` are falsy exactly when "
        "`False` is; the successes list is never empty and holds Python bools, so "
        "`np.asarray` gives a bool array with or without `dtype=bool`.",
        "mutants": [
            *names("baselines.qlearning.x_epsilon_greedy", 1),
            *names("baselines.qlearning.xǁQLearningǁepisode", 52, 54),
            *names("baselines.qlearning.xǁQLearningǁrun", 53, 55),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "The store's stale test splits `host:pid` with `partition` instead of "
        "`rpartition`: the same split, since a host name (RFC 1123) holds no ':'.",
        "mutants": names(f"{_STORE}_stale", 13),
    },
    {
        "verdict": "killed since",
        "why": "LCS coding with the filler 'XXXX' between the codes: argued equivalent at "
        "first (the filler never matches a private-use code), which was wrong: the fillers of "
        "the two sequences match each other and lengthen the LCS. Killed by the tests written "
        "after the run (the check re-run of mutmut, the same diff: killed).",
        "mutants": names(f"{_LCS}ǁLabelCoderǁencode", 3),
    },
    {
        "verdict": "equivalent",
        "why": "`STARHMM.log_likelihood` with `want_stats` True or None: the E-step then also "
        "computes the sufficient statistics, but the total it returns first is the forward "
        "pass's sum either way (read: `_estep`).",
        "mutants": names("reward_shaping.starhmm.xǁSTARHMMǁlog_likelihood", 10, 12, 13),
    },
    {
        "verdict": "equivalent",
        "why": "WalkJoint's supported command `lambda: 0` instead of `lambda: None`: "
        "`_advance` calls it and ignores what it returns.",
        "mutants": names("lfd_gym.envs.walk_joint.xǁWalkJointEnvǁstep", 7),
    },
    {
        "verdict": "equivalent",
        "why": "The demonstrated phase order: adding 2 per visit halves every visited phase's "
        "mean time (the order is kept, and the unvisited phases' 2 + i still come after all "
        "of them); 3 + i instead of 2 + i for the unvisited keeps them last, by index; "
        "`argsort` without `kind='stable'` (NumPy's default introsort) sorts fewer than 17 "
        "values by insertion sort, which is stable.",
        "mutants": names("reward_shaping.wrappers.x_demonstrated_phase_order", 28, 45, 50, 52),
    },
    {
        "verdict": "equivalent",
        "why": "`IncrementalPTS.extend` passes the bank's own default name ('samples') "
        "explicitly or not; the subgoal wrapper's `info.get('is_success', None)` (or no "
        "default) is falsy exactly when the `False` default is.",
        "mutants": [
            *names("reward_shaping.pts.xǁIncrementalPTSǁextend", 17),
            *names("reward_shaping.wrappers.xǁSubgoalShapingǁstep", 23, 25),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "RSST's essential count when the largest singular value is 0 (`s[0] < 0` instead "
        "of `<= 0`): the input is sorted descending and non-negative, so all values are 0, and "
        "the count of values > 0 that follows is 0, the early return's value.",
        "mutants": names("reward_shaping.rsst.x_n_essential", 10),
    },
    {
        "verdict": "equivalent",
        "why": "`epsilon_greedy` drawing `rng.choice(best)` also for a single best action: "
        "NumPy's `Generator.choice` of one element draws `integers(0, 1)`, which returns 0 "
        "without consuming the bit stream (checked by the rng-state test, which passes), so "
        "the action and every later draw are the same; dropping `method='L-BFGS-B'` is "
        "`method=None` (see the REPS entry above).",
        "mutants": [
            *names("baselines.qlearning.x_epsilon_greedy", 9),
            *names("baselines.reps.x_reps_weights", 30),
        ],
    },
    {
        "verdict": "open",
        "why": "The store's claim: `stale(..., None)` reads the clock again after the "
        "transaction's lock wait instead of the `now` of the claim (differs by that wait); a "
        "`done` cell misspelled no longer counts as finished for a driver whose attempts "
        "match, and the default `attempts=1`: a test of `claim_cell` on a done cell with the "
        "default attempts would kill the last three.",
        "mutants": [
            *names(f"{_STORE}ǁStoreǁ_claim", 29, 33),
            *names(f"{_STORE}ǁStoreǁclaim_cell", 1, 15, 16),
        ],
    },
    {
        "verdict": "open",
        "why": "AppleReach's contact flags: no selected test checks which flag a contact "
        "sets (a test placing the apple against each finger and the palm by MuJoCo state, "
        "with `mj_geomDistance` as the oracle, would), nor their dtype.",
        "mutants": names(
            "lfd_gym.envs.apple_reach.xǁAppleReachEnvǁcontact_flags", 3, 12, 14, 15, 17, 19, 20, 21
        ),
    },
    {
        "verdict": "open",
        "why": "Boundaries no test reaches: a head angle of exactly 20 degrees (`>=` in the "
        "fall forms); RSST's rank and tie tolerances (1e-7 and 1e-9 of s_1) and the tie "
        "extension of the essential count, and `n_essential([])` (raises IndexError under "
        "`and`); a zero-row block in `IncrementalPTS.extend` (the early return). Tests with "
        "singular values built at those tolerances would kill the RSST ones.",
        "mutants": [
            *names("lfd_gym.envs.walk.x__tilted", 18),
            *names("reward_shaping.rsst.x_n_essential", 6, 14, 20, 21, 25, 31, 33, 37, 38),
            *names("reward_shaping.rsst.x_n_essential", 40, 41, 42, 45),
            *names("reward_shaping.pts.xǁIncrementalPTSǁextend", 11),
        ],
    },
    {
        "verdict": "open",
        "why": "STARHMM's online filter and transition probability: their tests pass float64 "
        "arrays, a model without actions and without features, and valid phases, so the "
        "float64 conversions, the zero-width action array, features (`f` dropped) and the "
        "phase range check are untested, and so are the filter's `predictive`/`filtered` "
        "attributes and `predict_proba` of a list; a test with a fitted model on features "
        "(tests/reward_shaping/test_starhmm.py has one, outside the selection) would kill "
        "most.",
        "mutants": [
            *names("reward_shaping.starhmm.xǁOnlineFilterǁupdate", 4, 6, 7, 15, 18, 20, 24),
            *names("reward_shaping.starhmm.xǁOnlineFilterǁupdate", 26, 28, 75, 78),
            *names("reward_shaping.starhmm.xǁSTARHMMǁpredict_proba", 14),
            *names("reward_shaping.starhmm.xǁSTARHMMǁtransition_prob", 3, 5, 13, 15, 17, 18),
            *names("reward_shaping.starhmm.xǁSTARHMMǁtransition_prob", 19, 20, 21, 24, 35),
            *names("reward_shaping.starhmm.xǁSTARHMMǁtransition_prob", 38, 48),
        ],
    },
    {
        "verdict": "open",
        "why": "The shaping wrappers: the phase-likelihood sub-goal's stride bookkeeping and "
        "clamp (tests/reward_shaping/test_phase_likelihood.py checks them but is not in the "
        "selection), `reset`'s `options` and `subgoal`, the [0, 1] check's upper bound and a "
        "termination without `is_success` (paper mode counts it a failure): a stub-env test "
        "per item would kill them.",
        "mutants": [
            *names("reward_shaping.wrappers.xǁPhaseLikelihoodShapingǁ_update", 1, 3, 4, 5),
            *names("reward_shaping.wrappers.xǁPhaseLikelihoodShapingǁ_update", 7, 8, 25, 26),
            *names("reward_shaping.wrappers.xǁSubgoalShapingǁ_checked", 7),
            *names("reward_shaping.wrappers.xǁSubgoalShapingǁreset", 3, 5, 24),
            *names("reward_shaping.wrappers.xǁSubgoalShapingǁstep", 28),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "`to_numpy(dtype=None)` of a map to Python bools is a bool array already; "
        "`allow_zero=None` is falsy exactly as `False` in `_check_fraction`'s two tests of it; "
        "NumPy reads `argsort`'s `kind` case-insensitively ('STABLE' sorts stably, checked); "
        "WalkJoint supported running the agent's command anyway: the reactive controller's "
        "physics hook sets the joint targets at every physics step, overwriting it (the "
        "supported-ignores-the-action test passes under this mutant: the same observations "
        "for actions -1 and +1).",
        "mutants": [
            *names(f"{_POWER}converged", 8),
            *names("reward_shaping.rsst.x_change_points", 4),
            *names("reward_shaping.wrappers.x_demonstrated_phase_order", 54),
            *names("lfd_gym.envs.walk_joint.xǁWalkJointEnvǁstep", 5),
        ],
    },
    {
        "verdict": "killed since",
        "why": "Killed by the MDE and interval tests of tests/baselines/test_mutation_oracles.py "
        "as rewritten after the run (continuous residuals and samples: with a few discrete "
        "values the MDE and the percentiles stayed on the same step); each mutant applied by "
        "hand, the test run and failed, the source restored. Not re-run by mutmut (its "
        "re-collection costs 8 minutes), so counted as survivors in the score.",
        "mutants": [
            *names(f"{_POWER}mde", 1, 2, 54, 101),
            *names(f"{_REPORT}iqm_ci", 31, 32),
            *names(f"{_REPORT}poi_ci", 52, 53),
        ],
    },
    {
        "verdict": "open",
        "why": "The MDE's power with `above - below`: equal to `above + below` wherever the power "
        "is near its target, since there delta > c and `below` counts simulated differences "
        "below -2c, none for these residuals; a test with heavy-tailed residuals at a low "
        "power target would separate them.",
        "mutants": names(f"{_POWER}mde", 83),
    },
    {
        "verdict": "open",
        "why": "Walk: the state of a head outside the grid (clipping bounds), a step that "
        "leaves the grid without a fall reported as left_grid, the episode's last decision "
        "(`>` lets one more step run), a physics error passed on, and an upright head at "
        "exactly 20 degrees: tests with the head set outside the grid by MuJoCo state and "
        "running a Walk-v0 episode to its last decision would kill all but the boundary one.",
        "mutants": [
            *names("lfd_gym.envs.walk.x__clip_cell", 12, 23, 24, 33, 34),
            *names("lfd_gym.envs.walk.xǁWalkBaseǁ_step_outcome", 15),
            *names("lfd_gym.envs.walk.xǁWalkBaseǁis_upright", 4),
            *names("lfd_gym.envs.walk.xǁWalkEnvǁstep", 22, 35),
            *names("lfd_gym.envs.walk_joint.xǁWalkJointEnvǁstep", 64),
        ],
    },
    {
        "verdict": "open",
        "why": "Error wording: `change_points`' error for a bad `min_separation`, "
        "`normalise_scores`' argument name and its non-negative message (no test matches "
        "these messages; `pytest.raises(..., match=...)` would kill them).",
        "mutants": [
            *names("reward_shaping.rsst.x_change_points", 16, 24, 25),
            *names("reward_shaping.rsst.x_normalise_scores", 18, 20, 21, 22, 27),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "`maximum_filter1d(..., cval=...)` dropped: its default `cval` is 0.0, the value "
        "given; `logsumexp`'s fallback shift for a non-finite maximum 1.0 instead of 0.0: such "
        "a row is all -inf (the result -inf either way) or holds +inf (+inf either way).",
        "mutants": [
            *names("reward_shaping.rsst.x_normalise_scores", 41),
            *names("reward_shaping.starhmm.x_logsumexp", 18),
        ],
    },
    {
        "verdict": "open",
        "why": "RSST at the edges: `maximum_filter1d`'s default mode 'reflect' instead of "
        "'constant' changes the local maximum within w + n samples of either end; an empty raw "
        "score (`raw.size == 1`); the scored range's end (`+ max(n, w - 1)`): a test of "
        "`normalise_scores` by hand on a short raw score with a peak at the edge would kill "
        "them.",
        "mutants": [
            *names("reward_shaping.rsst.x_normalise_scores", 32, 40),
            *names("reward_shaping.rsst.x_rsst_raw_scores", 19),
        ],
    },
    {
        "verdict": "open",
        "why": "STARHMM numerics: `logsumexp` without the max shift, with the shift of the "
        "global instead of the row maximum (underflow for rows far below it), squeezing every "
        "unit axis; the E-step's statistics (`gamma`, `neg`, the last-phase messages, "
        "`per_traj`, the break after one trajectory without statistics) and the phase terms' "
        "row normalisation. No selected test compares them with independent values (the fit "
        "tests check the recovered phases, which tolerate them). Not understood: `gamma = None` "
        "(NaN in NumPy) makes a plain `pytest tests/reward_shaping/test_starhmm.py` crash in "
        "the numba kernels, yet mutmut's worker reported it survived. A fast test of "
        "`logsumexp` on [1000, 1000] and on rows of different scale, and of the E-step's "
        "posteriors against hmmlearn on a tiny model, would kill them.",
        "mutants": [
            *names("reward_shaping.starhmm.x_logsumexp", 4, 7, 11, 34, 36),
            *names("reward_shaping.starhmm.xǁSTARHMMǁ_estep", 46, 60, 64, 77, 79, 89, 109),
            *names("reward_shaping.starhmm.xǁSTARHMMǁ_phase_terms", 11),
        ],
    },
    {
        "verdict": "equivalent",
        "why": "The grasp's hold test `>` instead of `>=` against `hold_time - 1e-9`: the held "
        "time is a sum of 0.1 s steps, which lands within rounding of a multiple of 0.1 and "
        "so never exactly on `hold_time - 1e-9` (the margin exists for that rounding).",
        "mutants": names("lfd_gym.envs.box_lift.xǁBoxLiftEnvǁ_reward", 25),
    },
    {
        "verdict": "open",
        "why": "BoxLift's grasp task and fall: no selected test checks the grasp's reach and "
        "hold terms by hand, that the grasp succeeds at the first step after `hold_time` s in "
        "phase 4 (`+ 1e-9` makes it one step later), or that an object knocked off the table "
        "ends the episode (tests/baselines/test_boxlift_falls.py, outside the selection) or "
        "exactly 10 cm below; `phase_of_contacts` on a single contact vector or a 3-D batch "
        "(`axis=+1` is `axis=-1` only in 2-D). Tests setting the state by MuJoCo (as "
        "tests/envs/test_success_oracles.py does for lift and move-left) would kill them.",
        "mutants": [
            *names("lfd_gym.envs.box_lift.xǁBoxLiftEnvǁ_reward", 7, 9, 26, 31, 32, 37, 38, 39),
            *names("lfd_gym.envs.box_lift.x_phase_of_contacts", 9, 14),
        ],
    },
    {
        "verdict": "open",
        "why": "SitUp's step info: `sitting` and a physics error passed on are not checked by "
        "a selected test; RSST's scored range for w > n + 1 (`max(n, w - 2)`): the tests use "
        "w <= n + 1.",
        "mutants": [
            *names("lfd_gym.envs.sit_up.xǁSitUpEnvǁstep", 33, 36, 42),
            *names("reward_shaping.rsst.x_rsst_raw_scores", 25),
        ],
    },
]
