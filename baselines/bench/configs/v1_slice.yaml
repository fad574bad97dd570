# The v1 slice (issue 35): each v1 id (rewards, success tests and progress whose optimum is the
# task: lfd_gym.exploits, results/exploits) unshaped, with PPO and with PI² started from the
# demonstration (the papers' start), 10 seeds, the graded score (lfd_gym.scores, the v1 score
# references of results/score_reference_v1):
#   lfd-bench run v1_slice --workers 2 --resume-committed   # writes results/v1_slice/
# It shows the v1 numbers until the headline leaderboard is rerun on the v1 ids (the
# leaderboard-instrument issue's last step).
#
# Budgets. PPO: the v0 id's tuned entry (baselines/hyperparams/ppo.yml: the v1 ids alias it,
# not re-tuned on v1) at the v0 leaderboard's budgets, WalkJoint 8000 steps, AppleReach 10000,
# BoxLift 8000. PI²: K = 10 roll-outs an update (the apple paper), the failed roll-outs scored by
# the grid's early-end rule (baselines.bench.episodic, early_end: worst), 20 updates on
# WalkJoint-v1 (20 x 10 x 100 steps) and AppleReach-v1 (20 x 10 x 200), 10 on BoxLift-v1
# (10 x 10 x 400). Evaluation: 5 episodes at each of the 4 points and at step 0.
#
# Compute, priced from the v0 cells of results/leaderboard (same envs, same step costs): PPO ~60
# CPU s a cell on WalkJoint, ~110 s AppleReach, ~230 s BoxLift; PI² ~220 env steps a CPU s on
# WalkJoint, ~700 on AppleReach, ~100 on BoxLift (with its evaluations): 2.6 CPU h, BoxLift-v1
# 60 % of it. Its raw cells are committed as it goes (results/v1_slice/cells.jsonl.gz), so that
# it spans sessions.
experiment: v1_slice
description: >-
  The v1 ids unshaped: PPO (the v0 tuned entries) and PI² started from the demonstration,
  10 seeds, graded score
output: results/v1_slice
tasks:                       # cheapest first
  - id: lfd_gym/WalkJoint-v1
  - id: lfd_gym/AppleReach-v1
  - id: lfd_gym/BoxLift-v1
shapings:
  - name: none
learners:
  - name: ppo
    steps: {lfd_gym/WalkJoint-v1: 8000, lfd_gym/AppleReach-v1: 10000, lfd_gym/BoxLift-v1: 8000}
  - name: pi2
    kwargs: {init: demo}
    steps: {lfd_gym/WalkJoint-v1: 20000, lfd_gym/AppleReach-v1: 40000, lfd_gym/BoxLift-v1: 40000}
seeds: 10
evaluation: {episodes: 5, points: 4}
reference: {n_demos: 10, demo_seed: 0}
cpu_hours: 2.6
