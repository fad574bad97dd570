# Learning from the demonstrations, not only shaping with them (issue 20, items 3, 4, 6): behaviour
# cloning (bc) and SAC with the demonstrations in its replay buffer (sac-demo, RLPD's symmetric
# sampling), beside the learners without demonstrations (shaping none), 10 seeds.
#   lfd-bench run demo_learners --workers 2 --resume-committed   # writes results/demo_learners/
# Demonstrations: lfd_gym.demos.action_demos(id, n_demos, seed=0, condition="learner"), the id's
# own demonstrator in its action space (10 episodes; 5 on BoxLift-v0, whose sac-demo cells replay
# each one, 400 steps, through the cell's env). P(improve): `replay` over sac's `none` (same yml
# entry, same kwargs: the rows differ in the replay buffer only); `bc` over sac's `none` on the Box
# ids and ppo's on SitUp-v0 (baselines.bench.report.DEMO_USES). Score: the graded normalised
# score (lfd_gym.scores), as in results/leaderboard.
# - sac, sac-demo: the tuned entry of each id (sac.yml "tuned", issue 21: one Optuna study per
#   id on the unshaped task; learning_starts 100, on BoxLift-v0 1000), 1500 environment steps.
#   SB3's SAC trains at ~50 steps/s on one core, so 1500 is what 80 cells afford in about an
#   hour on 2 cores; the SitUpJoint-v0 study reached 0.99 at 4000 steps (AUC 0.77), so 1500 lies
#   on its slope; on the other ids no trial of the studies got far from the random policy at
#   4000 (WalkJoint 0.14, AppleReach 0.43 with one seed, BoxLift 0.15).
# - bc: 1000 gradient steps (batch 256, MLP 256-256), no environment step, as results/leaderboard.
# - ppo on SitUp-v0 only (the Discrete id where SAC does not apply), 200 steps (100 episodes), its
#   tuned entry. Walk-v0 (0.7 s a keyframe decision) runs bc only: its row has no P(improve) here
#   (results/leaderboard has bc beside tabular Q on it).
# - evaluation: 3 episodes at step 0, halfway and at the end (points: 2).
# Cost, measured on this config's first run (CPU s a cell, mean over the seeds): sac 124
# SitUpJoint, 72 BoxLift, 81 AppleReach; sac-demo 108, 95, 88 (the replay of the demonstrations
# included); bc 14, on BoxLift-v0 56 (its evaluation's 400-step episodes); ppo on SitUp-v0 28.
# About 3.3 CPU h for the 150 cells: more than one session on 2 cores shared with other runs, so
# the raw cells are committed and --resume-committed continues.
# The committed results before this config (300 SAC steps on the untuned entries, learning_starts
# 100 and batch 64 by kwargs, bc 300 steps, evaluation points 1) found every sac and sac-demo row
# at 0 and are replaced.
experiment: demo_learners
description: bc and sac-demo (replay) beside sac and ppo without demonstrations, every id, 10 seeds
output: results/demo_learners
tasks:                       # in the order the cells run (the costly keyframe walk last)
  - id: lfd_gym/SitUp-v0
  - id: lfd_gym/SitUpJoint-v0
  - id: lfd_gym/BoxLift-v0
    reference: {n_demos: 5, demo_seed: 0}
  - id: lfd_gym/AppleReach-v0
  - id: lfd_gym/WalkJoint-v0
  - id: lfd_gym/Walk-v0
shapings:
  - name: none
learners:
  - name: ppo
    steps: {lfd_gym/SitUp-v0: 200}
  - name: sac
    steps: {lfd_gym/SitUpJoint-v0: 1500, lfd_gym/WalkJoint-v0: 1500,
            lfd_gym/AppleReach-v0: 1500, lfd_gym/BoxLift-v0: 1500}
  - name: sac-demo
    steps: {lfd_gym/SitUpJoint-v0: 1500, lfd_gym/WalkJoint-v0: 1500,
            lfd_gym/AppleReach-v0: 1500, lfd_gym/BoxLift-v0: 1500}
  - name: bc                 # gradient steps; the keyframe ids too (Discrete: cross-entropy)
    steps: 1000
seeds: 10
evaluation: {episodes: 3, points: 2}
reference: {n_demos: 10, demo_seed: 0}
