# Issue 20, item 2 on BoxLift-v0: PI² started from the DMP imitated from the box teacher's
# impedance-target changes (init: demo) against θ = 0 (init: zero), 10 seeds, no shaping.
#   lfd-bench run init_demo_boxlift --workers 2      # writes results/init_demo_boxlift/
# Sized to the CPU this session had (2 cores shared with three other sessions): one measured
# cell (400 steps, 5 evaluation episodes x 2 points) took 41 CPU s; a PI² iteration (K = 10 x 400
# steps) would add ~36 CPU s a cell. So this grid compares the *starts* only: one training
# episode (no update; the unchanged mean is evaluated once, at step 0, and that evaluation is
# also the final point), 3 evaluation episodes, ~15-21 CPU s a cell, ~360 CPU s for its 20
# cells. REPS is left out: its start is the same θ0 and the evaluated policy the deterministic
# mean, so its start row would repeat PI²'s numbers.
experiment: init_demo_boxlift
description: BoxLift-v0, PI² init demo against init zero (the starts), no shaping, 10 seeds
output: results/init_demo_boxlift
tasks:
  - id: lfd_gym/BoxLift-v0
shapings:
  - name: none
learners:
  - name: pi2
    steps: 400
    kwargs: {init: demo}
  - name: pi2
    steps: 400
    kwargs: {init: zero}
seeds: 10
evaluation: {episodes: 3, points: 1}
reference: {n_demos: 10, demo_seed: 0}
