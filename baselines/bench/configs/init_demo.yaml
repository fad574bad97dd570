# Issue 20, item 2: PI² and REPS started from the DMP imitated from a demonstration in action space
# (init: demo, the papers' procedure) against today's start at θ = 0 (init: zero), on every Box id,
# without shaping, 10 seeds (seed s imitates demonstration s of lfd_gym.demos.action_demos(id, 10, 0)).
#   lfd-bench run init_demo --workers 2      # writes results/init_demo/
# Budgets from one measured cell per task (2 shared cores, CPU s per cell at these budgets and 5
# evaluation episodes x 2 points): ~6 SitUpJoint, ~3.5 WalkJoint, ~4 AppleReach at 600 steps (more
# at the budgets below, ~2x), ~41 BoxLift at 400 steps. So: two PI² iterations (K = 10) and one
# REPS iteration (K = 20) on the humanoid and apple ids (~120 cells, ~1,000 CPU s); on BoxLift-v0
# one training episode and no update (K x 400 steps would cost ~8 CPU min a cell), so its row
# compares the starts only, and only for PI²: REPS's start is the same θ0 and the evaluated
# policy is the deterministic mean, so its start row would be the same numbers (20 cells,
# ~820 CPU s). AppleReach-v0 with randomize_apple: false, the apple paper's single apple (the
# setting of baselines.apple_stages, whose simulation stage the note compares with).
experiment: init_demo
description: PI² and REPS, init demo against init zero, on every Box id, no shaping, 10 seeds
output: results/init_demo
tasks:
  - id: lfd_gym/SitUpJoint-v0
  - id: lfd_gym/WalkJoint-v0
  - id: lfd_gym/AppleReach-v0
    kwargs: {randomize_apple: false}
  - id: lfd_gym/BoxLift-v0
shapings:
  - name: none
learners:
  - name: pi2
    steps: {lfd_gym/SitUpJoint-v0: 1200, lfd_gym/WalkJoint-v0: 1600,
            lfd_gym/AppleReach-v0: 4000, lfd_gym/BoxLift-v0: 400}
    kwargs: {init: demo}
  - name: pi2
    steps: {lfd_gym/SitUpJoint-v0: 1200, lfd_gym/WalkJoint-v0: 1600,
            lfd_gym/AppleReach-v0: 4000, lfd_gym/BoxLift-v0: 400}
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
