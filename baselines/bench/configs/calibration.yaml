# Calibration of the headline budgets (issue 21, item 2): the tuned PPO entry of each id
# (baselines/hyperparams/ppo.yml, marked "tuned"), unshaped, a longer budget than a headline
# cell's, 5 seeds, 10 evaluation points; then
#   lfd-bench run calibration --workers 2
#   python -m baselines.bench.calibrate results/calibration   # budgets.md: the point nearest 0.5
# Ids are added here as their studies finish (SitUpJoint-v0 and WalkJoint-v0 so far; the Box
# ids AppleReach-v0 and BoxLift-v0 still have rl-zoo3's untuned HalfCheetah entry). Cost measured: see results/calibration/meta.json.
experiment: calibration
description: >-
  The tuned PPO baseline without shaping, 5 seeds, 10 evaluation points over a long budget:
  the learning curves the headline budgets are chosen from.
output: results/calibration
tasks:
  - id: lfd_gym/SitUpJoint-v0
  - id: lfd_gym/WalkJoint-v0
  - id: lfd_gym/AppleReach-v0
shapings:
  - name: none
learners:
  - name: ppo
    steps: {lfd_gym/SitUpJoint-v0: 5000, lfd_gym/WalkJoint-v0: 20000, lfd_gym/AppleReach-v0: 20000}
seeds: 5
evaluation: {episodes: 5, points: 10}
