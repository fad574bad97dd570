# Calibration of the headline budgets (issue 21, item 2): the tuned PPO entry of each id
# (baselines/hyperparams/ppo.yml, marked "tuned"), unshaped, a longer budget than a headline
# cell's, 5 seeds, 10 evaluation points; then
#   lfd-bench run calibration --workers 2
#   python -m baselines.bench.calibrate results/calibration   # budgets.md: the point nearest 0.5
# Ids were added as their studies finished; every Box id is here. The curves of each id are on
# its own store cells: adding an id reruns nothing of the others. Cost: results/calibration/
# meta.json and its leaderboard.md's "Compute" section.
experiment: calibration
description: >-
  The tuned PPO baseline without shaping, 5 seeds, 10 evaluation points over a long budget:
  the learning curves the headline budgets are chosen from.
output: results/calibration
tasks:
  - id: lfd_gym/SitUpJoint-v0
  - id: lfd_gym/WalkJoint-v0
  - id: lfd_gym/AppleReach-v0
  - id: lfd_gym/BoxLift-v0
shapings:
  - name: none
learners:
  - name: ppo
    steps: {lfd_gym/SitUpJoint-v0: 5000, lfd_gym/WalkJoint-v0: 20000, lfd_gym/AppleReach-v0: 20000,
            lfd_gym/BoxLift-v0: 16000}
seeds: 5
evaluation: {episodes: 5, points: 10}
