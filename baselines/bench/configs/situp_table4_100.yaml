# The sit-up Table IV of the phase transfer sequence paper as an lfd-bench grid, at 100 runs:
# tabular Q-learning (Eq. (1), alpha 0.25, lambda 0.9, epsilon 0.5) on SitUp-v0, a run stops after
# 3 consecutive successful episodes or 40 episodes (80 keyframe decisions), sub-goal rewards in
# the paper's form from the medoid of 10 supported demonstrations (demo seed 0). The same seeds
# give the episodes of python -m baselines.experiments.situp_table4 (tests/baselines/
# test_bench_run.py checks it); the report adds, per reward, the probability that it needs fewer
# episodes than none (rliable) and the Mann-Whitney U p-value: the paper's claim as a number.
# The fifth row, phase-likelihood (ours, issue 11), fits a STARHMM on the same supported
# demonstrations (their whole episodes), g = expected progress along the demonstrated phases.
#   lfd-bench run situp_table4_100
experiment: situp_table4_100
description: Table IV of the PTS paper, 100 runs per reward
output: results/bench_situp_table4_100
tasks:
  - id: lfd_gym/SitUp-v0
shapings:
  - name: none
  - name: pts-lcs
  - name: euclidean
  - name: time-warping
  - name: phase-likelihood
learners:
  - name: qlearning
    steps: 80
    kwargs: {n_consecutive: 3}
seeds: 100
evaluation: {episodes: 1, points: 1}
reference: {n_demos: 10, demo_seed: 0}
