# Issue 20, item 2 on BoxLift-v0: PI² and REPS started from the DMP imitated from the box
# teacher's impedance-target changes (init: demo) against θ = 0 (init: zero), 10 seeds, no
# shaping, at the leaderboard's budget of the box (8000 steps: PI² 2 iterations of K = 10 x 400
# steps, REPS 1 of K = 20) and its evaluation (5 episodes x 4 points plus step 0).
#   lfd-bench run init_demo_boxlift --workers 2      # writes results/init_demo_boxlift/
# Measured before the run: PI² init demo, unshaped, ~40 CPU s a cell (the leaderboard's first 10
# box cells), so ~0.45 CPU h for the 40 cells. (Before this change the grid compared the starts
# only, 400 steps, PI² alone.)
experiment: init_demo_boxlift
description: BoxLift-v0, PI² and REPS, init demo against init zero, 8000 steps, no shaping, 10 seeds
output: results/init_demo_boxlift
tasks:
  - id: lfd_gym/BoxLift-v0
shapings:
  - name: none
learners:
  - name: pi2
    steps: 8000
    kwargs: {init: demo}
  - name: pi2
    steps: 8000
    kwargs: {init: zero}
  - name: reps
    steps: 8000
    kwargs: {init: demo}
  - name: reps
    steps: 8000
    kwargs: {init: zero}
seeds: 10
evaluation: {episodes: 5, points: 4}
reference: {n_demos: 10, demo_seed: 0}
cpu_hours: 0.45
