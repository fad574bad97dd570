# Issue 20, item 2 on AppleReach-v0, longer: demo-started PI² and REPS (init: demo) at ten times
# results/init_demo's iterations, to see whether their drop from the start (success 0.16 -> 0.00
# after two PI² iterations there) is the budget's. AppleReach-v0 with randomize_apple: false, the
# apple paper's single apple (the setting of baselines.apple_stages). No shaping, 10 seeds (seed
# s imitates demonstration s of lfd_gym.demos.action_demos(id, 10, 0), as results/init_demo).
#   lfd-bench run init_demo_apple --workers 2      # writes results/init_demo_apple/
# Budget: 40000 steps, PI² 20 iterations of K = 10 episodes of 200 steps (REPS, K = 20: 10),
# the mean evaluated on 5 episodes at 5 points (every 8000 steps). Priced from results/init_demo
# (13.5 CPU s a cell at 4000 steps): ~100 CPU s a cell, ~2,000 CPU s for the 20 cells.
experiment: init_demo_apple
description: AppleReach-v0 (one apple), PI² and REPS started from the demonstrations, 40000 steps, 10 seeds
output: results/init_demo_apple
tasks:
  - id: lfd_gym/AppleReach-v0
    kwargs: {randomize_apple: false}
shapings:
  - name: none
learners:
  - name: pi2
    steps: 40000
    kwargs: {init: demo}
  - name: reps
    steps: 40000
    kwargs: {init: demo}
seeds: 10
evaluation: {episodes: 5, points: 5}
reference: {n_demos: 10, demo_seed: 0}
