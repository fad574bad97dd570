# PI² started from the demonstration on BoxLift-v0, unshaped: does a smaller exploration noise
# σ (noise_std, pre-squash action units; the default 0.5) keep the demonstration's start? A
# tuning study on its own seeds (100-102, starting from demonstrations 0-2), not the
# leaderboard's, at the leaderboard's budget and evaluation of the box.
#   lfd-bench run pi2_sigma_boxlift --workers 2      # writes results/pi2_sigma_boxlift/
# ~57 CPU s a cell, 12 cells.
experiment: pi2_sigma_boxlift
description: PI² started from the demonstration on BoxLift-v0 (unshaped), exploration noise sigma, tuning seeds 100-102
output: results/pi2_sigma_boxlift
tasks:
  - id: lfd_gym/BoxLift-v0
shapings:
  - name: none
learners:
  - name: pi2
    steps: 8000
    kwargs: {init: demo, noise_std: 0.5}
  - name: pi2
    steps: 8000
    kwargs: {init: demo, noise_std: 0.2}
  - name: pi2
    steps: 8000
    kwargs: {init: demo, noise_std: 0.1}
  - name: pi2
    steps: 8000
    kwargs: {init: demo, noise_std: 0.05}
seeds: [100, 101, 102]
evaluation: {episodes: 5, points: 4}
reference: {n_demos: 10, demo_seed: 0}
cpu_hours: 0.2
