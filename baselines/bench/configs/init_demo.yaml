# Issue 20, item 2: PI² and REPS started from the DMP imitated from a demonstration in action space
# (init: demo, the papers' procedure) against today's start at θ = 0 (init: zero), on the Box ids
# but the box lift (configs/init_demo_boxlift.yaml), without shaping, 10 seeds (seed s imitates
# demonstration s of lfd_gym.demos.action_demos(id, 10, 0)).
#   lfd-bench run init_demo --workers 3      # writes results/init_demo/
#   python -m baselines.experiments.init_demo  # then: results/init_demo/init/init.md
# Budgets from one measured cell per task (CPU s a cell at 600 steps and 5 evaluation episodes x
# 2 points: ~6 SitUpJoint, ~3.5 WalkJoint, ~4 AppleReach); at the budgets below (two PI²
# iterations with K = 10, one REPS iteration with K = 20) the cells measured ~5 CPU s on the
# humanoid ids, so the 120 cells cost ~1,000 CPU s (the grid's run took ~70 min wall on 2 cores
# shared with three other sessions). AppleReach-v0 with randomize_apple: false, the apple
# paper's single apple (the setting of baselines.apple_stages, whose simulation stage the note
# compares with).
experiment: init_demo
description: PI² and REPS, init demo against init zero, on the Box ids but BoxLift, no shaping, 10 seeds
output: results/init_demo
tasks:
  - id: lfd_gym/SitUpJoint-v0
  - id: lfd_gym/WalkJoint-v0
  - id: lfd_gym/AppleReach-v0
    kwargs: {randomize_apple: false}
shapings:
  - name: none
learners:
  - name: pi2
    steps: {lfd_gym/SitUpJoint-v0: 1200, lfd_gym/WalkJoint-v0: 1600,
            lfd_gym/AppleReach-v0: 4000}
    kwargs: {init: demo}
  - name: pi2
    steps: {lfd_gym/SitUpJoint-v0: 1200, lfd_gym/WalkJoint-v0: 1600,
            lfd_gym/AppleReach-v0: 4000}
    kwargs: {init: zero}
  - name: reps
    steps: {lfd_gym/SitUpJoint-v0: 1200, lfd_gym/WalkJoint-v0: 1600, lfd_gym/AppleReach-v0: 4000}
    kwargs: {init: demo}
  - name: reps
    steps: {lfd_gym/SitUpJoint-v0: 1200, lfd_gym/WalkJoint-v0: 1600, lfd_gym/AppleReach-v0: 4000}
    kwargs: {init: zero}
seeds: 10
evaluation: {episodes: 5, points: 1}
reference: {n_demos: 10, demo_seed: 0}
