# The lfd-gym leaderboard, cluster tier (issue 21): the headline tier's grid (leaderboard.yaml)
# with four times its budgets, 20 seeds, every shaping in both forms for the papers' learners
# and the potential form for the SB3 learners, every SB3 learner that applies (PPO, A2C, SAC,
# TD3, DQN), RL with demonstrations (sac-demo) and BC, 10 evaluation episodes at 8 points.
#   ray start --head                   # or an existing cluster
#   lfd-bench run leaderboard_cluster --backend ray --address auto   # results/leaderboard_cluster/
# Its cells have their own keys (other budgets and seeds), so the two tiers share a store without
# mixing. Not run here: a 2-core machine would need about five days.
#
# Compute (cpu_hours below), extrapolated from the headline tier's per-cell costs (its header):
# twice the seeds, four times the steps, twice the evaluation episodes at 9 evaluations instead
# of 5 make its cells ~8x dearer, ~50 CPU h, and the conditions it adds (every shaping for PPO,
# both forms for PI²/REPS, REPS on the box, PPO on the walk) half as much again, ~75; A2C at
# PPO's rate ~25; SAC, TD3 and sac-demo at ~50 training steps a CPU second (SB3 updates once a
# step) plus their evaluation, ~50 CPU h each on the four Box ids (the box lift's 400-step
# evaluation episodes a third of it): ~260 CPU h in all. Once headline cells are measured,
# python -m baselines.bench.cost leaderboard_cluster --from results/leaderboard --rate sac=50
# --rate td3=50 --rate sac-demo=50 --rate a2c=300 prices it from them.
experiment: leaderboard_cluster
description: >-
  Cluster tier: the headline grid with 4x the budgets, 20 seeds, every shaping, every SB3
  learner, RL with demonstrations and BC
output: results/leaderboard_cluster
tasks: all
shapings:
  - name: none
  - name: pts-lcs
    modes: [paper, potential]
  - name: euclidean
    modes: [paper, potential]
  - name: time-warping
    modes: [paper, potential]
  - name: phase-likelihood
    modes: [paper, potential]
learners:
  - name: qlearning          # the paper's protocol; the Box ids are skipped with the reason
    steps: {lfd_gym/SitUp-v0: 80, lfd_gym/Walk-v0: 4000, lfd_gym/SitUpJoint-v0: 80,
            lfd_gym/WalkJoint-v0: 80, lfd_gym/AppleReach-v0: 80, lfd_gym/BoxLift-v0: 80}
    kwargs: {n_consecutive: 3}
  - name: ppo
    modes: [potential]
    steps: {lfd_gym/SitUp-v0: 800, lfd_gym/Walk-v0: 800, lfd_gym/SitUpJoint-v0: 10000,
            lfd_gym/WalkJoint-v0: 32000, lfd_gym/AppleReach-v0: 24000,
            lfd_gym/BoxLift-v0: 32000}
  - name: a2c
    modes: [potential]
    steps: {lfd_gym/SitUp-v0: 800, lfd_gym/Walk-v0: 800, lfd_gym/SitUpJoint-v0: 10000,
            lfd_gym/WalkJoint-v0: 32000, lfd_gym/AppleReach-v0: 24000,
            lfd_gym/BoxLift-v0: 32000}
  - name: dqn
    modes: [potential]
    steps: {lfd_gym/SitUp-v0: 800, lfd_gym/Walk-v0: 800}
  - name: sac
    modes: [potential]
    steps: {lfd_gym/SitUpJoint-v0: 10000, lfd_gym/WalkJoint-v0: 20000,
            lfd_gym/AppleReach-v0: 20000, lfd_gym/BoxLift-v0: 20000}
  - name: td3
    modes: [potential]
    steps: {lfd_gym/SitUpJoint-v0: 10000, lfd_gym/WalkJoint-v0: 20000,
            lfd_gym/AppleReach-v0: 20000, lfd_gym/BoxLift-v0: 20000}
  - name: sac-demo           # the demonstrations in the replay buffer, rewards of each shaping
    modes: [potential]
    steps: {lfd_gym/SitUpJoint-v0: 10000, lfd_gym/WalkJoint-v0: 20000,
            lfd_gym/AppleReach-v0: 20000, lfd_gym/BoxLift-v0: 20000}
  - name: pi2
    steps: {lfd_gym/SitUpJoint-v0: 9600, lfd_gym/WalkJoint-v0: 9600,
            lfd_gym/AppleReach-v0: 16000, lfd_gym/BoxLift-v0: 32000}
  - name: reps
    steps: {lfd_gym/SitUpJoint-v0: 9600, lfd_gym/WalkJoint-v0: 9600,
            lfd_gym/AppleReach-v0: 16000, lfd_gym/BoxLift-v0: 32000}
  - name: bc
    shapings: [none]
    steps: 4000
seeds: 20
evaluation: {episodes: 10, points: 8}
reference: {n_demos: 10, demo_seed: 0}
cpu_hours: 260
