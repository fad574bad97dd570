"""Verdicts on the env survivors of ``python benchmarks/mutation.py`` closed by
``tests/envs/test_mutation_envs.py`` (same format as ``benchmarks/mutation_verdicts.py``).

Each entry of ``VERDICTS`` gives one reason for the mutants it lists (mutmut's names):
``"killed since"``: a test added after the run kills them, checked by running that test file
in mutmut's ``mutants/`` tree with ``MUTANT_UNDER_TEST=<name>`` (it fails) and with
``MUTANT_UNDER_TEST=none`` (it passes); they stay counted as survivors until mutmut re-runs
them. These later non-open verdicts replace the open ones of ``mutation_verdicts.py``.
"""

from __future__ import annotations

from benchmarks.mutation_verdicts import names

_TESTS = "tests/envs/test_mutation_envs.py"
_WALK = "lfd_gym.envs.walk.x"

VERDICTS: list[dict[str, object]] = [
    {
        "verdict": "killed since",
        "why": f"AppleReach's contact flags: {_TESTS}::"
        "test_apple_contact_flags_name_the_one_geom_the_apple_touches places the apple 5 mm into "
        "the left finger, the right finger or the palm alone (mj_geomDistance < 0 to it, > 0 to "
        "every other gripper and tree geom, one MuJoCo contact) and asserts the float64 flags "
        "[1,0,0,0], [0,1,0,0], [0,0,1,0] (the dtype kills `dtype=None` / no dtype, which give "
        "a bool array; `ncon == 1` returns zeros for the single contact; `!=`, `&` for `|` and "
        "`c | _TREE` set wrong flags); the both-fingers and twig-through-finger tests pin "
        "[1,1,0,0] and [0,0,0,1]. Verified by MUTANT_UNDER_TEST, each mutant.",
        "mutants": names(
            "lfd_gym.envs.apple_reach.xǁAppleReachEnvǁcontact_flags", 3, 12, 14, 15, 17, 19, 20, 21
        ),
    },
    {
        "verdict": "killed since",
        "why": f"SitUp's sitting test: {_TESTS}::test_sitting_test_boundaries_are_inclusive sets "
        "the head orientation (data.xquat, a pure pitch found to be exactly -0.35 or 0.52 rad), "
        "both hip encoders (qpos, exactly 1.22 rad) and the head height (data.xpos, exactly "
        "0.25 m above the reset's) and asserts each boundary counts as sitting (kills `<` for "
        "`<=` and `>` for `>=`), and that a head only 0.1 m up is not sitting (kills the rise "
        "as head + lying height). Verified by MUTANT_UNDER_TEST, each mutant.",
        "mutants": names("lfd_gym.envs.sit_up.xǁSitUpBaseǁis_sitting", 6, 11, 12, 14, 15),
    },
    {
        "verdict": "killed since",
        "why": f"SitUp's step info: {_TESTS}::test_sit_up_step_info_reports_sitting compares "
        "info['sitting'] (a bool) with the sitting test computed by hand from the MuJoCo state "
        "after each step of (1, 1) and (0, 0) from seed 0 (kills `sitting=None` and the key "
        "dropped); test_physics_blow_up_is_reported_in_info[SitUpEnv] (qvel = 1e12) asserts "
        "info['physics_error'] (kills `None` for `error`). Verified by MUTANT_UNDER_TEST.",
        "mutants": names("lfd_gym.envs.sit_up.xǁSitUpEnvǁstep", 33, 36, 42),
    },
    {
        "verdict": "killed since",
        "why": f"Walk's grid outside its bounds: {_TESTS}::"
        "test_walk_state_of_a_head_outside_the_grid_is_the_nearest_cell translates the robot "
        "(free-joint qpos, mj_forward) so that its head is beyond x 0.5, beyond y 0.25, in the "
        "last y row, above z 1.0, in the lower z band (and below each lower bound) and checks "
        "state_index() and head_cell() against the nearest cell computed from the manual's "
        "literal ranges (kills the clip bounds nx + 1, ny + 1, ny - 2, max(iz, 1), nz + 1). "
        "Verified by MUTANT_UNDER_TEST, each mutant.",
        "mutants": names(f"{_WALK}__clip_cell", 12, 23, 24, 33, 34),
    },
    {
        "verdict": "killed since",
        "why": f"Walk's fall boundaries: {_TESTS}::test_walk_fall_form_is_strict_at_its_float_tie "
        "calls `_tilted` (the numba kernel's numpy reference and fallback) on q = (1, 0, y, 0) "
        "at the y where 2 y == sin(20 deg) |q|^2 in the forms' float arithmetic (not tilted: "
        "'beyond 20 degrees') and one ulp further (tilted), killing `>=`; "
        "test_walk_upright_test_includes_exactly_20_degrees writes a head quaternion whose pitch "
        "is exactly radians(20) to data.xquat: upright, and not one ulp further (kills `<`). "
        "Verified by MUTANT_UNDER_TEST.",
        "mutants": [
            *names(f"{_WALK}__tilted", 18),
            *names("lfd_gym.envs.walk.xǁWalkBaseǁis_upright", 4),
        ],
    },
    {
        "verdict": "killed since",
        "why": f"Walk's step: {_TESTS}::test_walk_step_leaving_the_grid_upright_is_left_grid_not_"
        "fell (gravity off, robot lifted 0.2 m: head upright above the grid) asserts failure "
        "'left_grid', not 'fell' (kills `or True`); test_walk_episode_ends_after_the_fourth_"
        "decision (gravity off, keyframe 0: no fall, no goal) asserts steps 1-3 continue and "
        "the fourth terminates (kills `>` for `>=`); test_physics_blow_up_is_reported_in_info "
        "[WalkEnv] and [WalkJointEnv] (qvel = 1e12) assert info['physics_error'] (kill `None` "
        "for `error`). Verified by MUTANT_UNDER_TEST, each mutant.",
        "mutants": [
            *names("lfd_gym.envs.walk.xǁWalkBaseǁ_step_outcome", 15),
            *names("lfd_gym.envs.walk.xǁWalkEnvǁstep", 22, 35),
            *names("lfd_gym.envs.walk_joint.xǁWalkJointEnvǁstep", 43),
        ],
    },
]
