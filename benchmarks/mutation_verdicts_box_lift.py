"""Verdicts on the survivors of ``python benchmarks/mutation.py`` in ``lfd_gym/envs/box_lift.py``
(``BoxLiftEnv._reward``, ``finger_contacts``, ``phase`` and ``phase_of_contacts``).

The format of ``benchmarks/mutation_verdicts.py`` (read there): each entry of ``VERDICTS`` gives
one reason for the mutants it lists (mutmut's names). ``"killed since"``: a test of
``tests/envs/test_mutation_box_lift.py`` fails under each listed mutant and passes without one,
checked in mutmut's ``mutants/`` copy with ``MUTANT_UNDER_TEST=<name>`` (and ``=none``);
``"equivalent"``: the mutants cannot change behaviour, ``why`` says why. These verdicts replace
the open ones of ``benchmarks/mutation_verdicts.py`` for the same mutants.
"""

from __future__ import annotations

from benchmarks.mutation_verdicts import names

_BOX = "lfd_gym.envs.box_lift.x"
_ENV = f"{_BOX}ǁBoxLiftEnvǁ"
_TESTS = "tests/envs/test_mutation_box_lift.py::"

VERDICTS: list[dict[str, object]] = [
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_phase_of_contacts_takes_one_vector_and_any_batch_shape: "
        "`phase_of_contacts` on a single (13,) vector (`axis=+1` raises on a 1-D array) and on "
        "a (2, n, 13) batch (`axis=+1` reduces the wrong axis), against the manual's phase "
        "table.",
        "mutants": names(f"{_BOX}_phase_of_contacts", 9, 14),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_phase_reads_each_contact_feature_of_the_given_vector: "
        "`BoxLiftEnv.phase(contacts)` with each of the 13 features alone and the two-hand "
        "combinations, at a reset state of phase 1 (so ignoring the given vector shows), "
        "against the manual's phases 1-5.",
        "mutants": names(f"{_ENV}phase", 3, 6, 7, 8, 19, 21),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_finger_contacts_read_the_given_distances_and_any_of_three_"
        "segments: all-zero distances give all 13 features at a reset without hand contact, "
        "and each of the 30 finger segments alone within 1 cm makes its finger's feature 1 "
        "(`|` turned into `&`, or a segment read twice, drop one).",
        "mutants": names(f"{_ENV}finger_contacts", 3, 30, 31, 32, 33),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_contact_at_exactly_1_cm_is_no_contact: distances of exactly "
        "0.01 m (hand geoms and table) give no contact, one float below gives contact. "
        "`finger_contacts(dists)` takes any distances; the strict test is what makes "
        "`object_distances`' bounding-sphere lower bounds (>= 1 cm) exact for the features.",
        "mutants": names(f"{_ENV}finger_contacts", 6, 47),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_control_cost_is_minus_weight_times_the_squared_action: "
        "`reward_ctrl` = -0.001 * 2.5 for a = 0.5 in all ten entries (the manual's "
        "`-ctrl_cost_weight |a|^2`).",
        "mutants": names(f"{_ENV}_reward", 101, 102),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_grasp_reach_term_is_minus_the_palms_distances_to_the_faces "
        "(`reward_reach` against the palms' distances to the box centre less 0.18 m, from "
        "MuJoCo's site and body positions), "
        f"{_TESTS}test_grasp_hold_reward_is_paid_in_phase_4_only (`reward_hold` 1 in phase 4, "
        f"0 in phases 1, 2, 3, 5) and {_TESTS}test_grasp_succeeds_on_the_150th_step_in_phase_"
        "4_and_pays_the_bonus_then (150 steps of 0.1 s = the 15 s hold: no success and "
        "`reward_success` 0 before, success and 10 at the 150th; `+ 1e-9` makes it the 151st).",
        "mutants": names(f"{_ENV}_reward", 26, 31, 32, 37, 38, 39, 40, 41, 45, 46, 47),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_an_object_15_cm_below_its_rest_has_fallen_and_5_cm_has_not: "
        "the fall flag `_reward` returns (and `step` terminates on) for the object set 15 cm "
        "below its resting height by `data.qpos`, in every task.",
        "mutants": names(f"{_ENV}_reward", 7, 105),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_move_left_succeeds_at_exactly_10_cm_left_on_the_table: the "
        "object set exactly 0.10 m left of its start 0.0 (the manual's '10 cm left', a float "
        "below is no success) and on the table (table distance from `object_distances`; "
        "exactly 0.01 m is off it, as in the contact feature).",
        "mutants": names(f"{_ENV}_reward", 78, 81),
    },
    {
        "verdict": "killed since",
        "why": f"{_TESTS}test_move_left_terms_are_the_leftward_travel_and_minus_the_height: "
        "the move-left terms are exactly `reward_left`, `reward_height`, `reward_ctrl`, with "
        "10 * 0.03 and -10 * 0.02 for the box set 3 cm left and 2 cm up, 0 below its rest.",
        "mutants": names(f"{_ENV}_reward", 88, 89, 91, 96),
    },
    {
        "verdict": "equivalent",
        "why": "The height tests `h >= 0.05` (lift success) as `h > 0.05` and `h < -0.10` (fall) "
        "as `h <= -0.10` differ only when h equals the float 0.05 or -0.1, which it never "
        "does. h = z - (0.75 + half_height) with z the object centre's float64 height; for "
        "every object half_height is 0.08-0.15, so the base 0.75 + half_height lies in "
        "[0.83, 0.90] and a z that brings h near 0.05 or -0.1 lies in [0.73, 0.95]: both in "
        "[0.5, 1), where floats are multiples of 2^-53, and within a factor 2 of each other, "
        "so the subtraction is exact (Sterbenz) and h is a multiple of 2^-53. The floats "
        "0.05 and 0.1 are not (their lowest set bits are 2^-56 and 2^-55), so h is never "
        "equal to either (checked for 2000 floats either side of each threshold and object).",
        "mutants": names(f"{_ENV}_reward", 9, 56),
    },
]
