# lfd-bench quick slice: the paper's sit-up learner (tabular Q, Table IV protocol) and SB3 PPO on
# the joint-torque sit-up, without and with each sub-goal shaping. About 2-3 minutes on 2 cores:
#   lfd-bench run quick
experiment: quick
description: >-
  Sit-up slice: tabular Q-learning on SitUp-v0 (40 episodes of 2 keyframe decisions, stop after
  3 consecutive successes: the paper's protocol) and PPO on SitUpJoint-v0 (2048 steps, the
  tuned entry), every shaping in the paper's form, 5 seeds.
output: results/quick
tasks:
  - id: lfd_gym/SitUp-v0
  - id: lfd_gym/SitUpJoint-v0
shapings:
  - name: none
  - name: pts-lcs
  - name: euclidean
  - name: time-warping
learners:
  - name: qlearning
    steps: {lfd_gym/SitUp-v0: 80}   # 40 episodes x 2 decisions (the paper's max_episodes = 40)
    kwargs: {n_consecutive: 3}
  - name: ppo                # the tuned entry of baselines/hyperparams/ppo.yml (n_steps 256)
    # 2048 steps: on the tuned baseline's slope (results/calibration/budgets.md: mean score
    # 0.51 at 2500 steps, 0.80 at 5000), rounded down to 8 rollouts to keep the slice short
    steps: {lfd_gym/SitUpJoint-v0: 2048}
seeds: 5
evaluation: {episodes: 5, points: 4}
reference: {n_demos: 10, demo_seed: 0}
