# Learning from the demonstrations, not only shaping with them (issue 20, items 3, 4, 6): behaviour
# cloning (bc) and SAC with the demonstrations in its replay buffer (sac-demo, RLPD's symmetric
# sampling), beside the learners without demonstrations (shaping none), 10 seeds.
#   lfd-bench run demo_learners --workers 3      # writes results/demo_learners/
# Demonstrations: lfd_gym.demos.action_demos(id, n_demos, seed=0, condition="learner"), the id's
# own demonstrator in its action space (10 episodes; 5 on BoxLift-v0, whose sac-demo cells replay
# each one, 400 steps, through the cell's env). P(improve): `replay` over sac's `none` (same yml
# entry, same kwargs: the rows differ in the replay buffer only); `bc` over sac's `none` on the Box
# ids and ppo's on SitUp-v0 (baselines.bench.report.DEMO_USES). Sized for a 2-core machine
# shared by four sessions (cells ran at a sixth to a tenth of a core each), so every budget is short:
# - sac, sac-demo: 300 environment steps, learning_starts 100 (sac.yml: 1000, more than the
#   budget): 200 SAC updates, on batches of 64 (sac.yml: SB3's 256); half of sac-demo's are
#   demonstration transitions.
# - bc: 300 gradient steps (batch 256, MLP 256-256), no environment step.
# - ppo on SitUp-v0 only (the Discrete id where SAC does not apply), 200 steps (100 episodes).
#   Walk-v0 (0.7 s a keyframe decision) runs bc only: its row has no P(improve) here
#   (results/leaderboard has ppo and dqn on it at 800 steps).
# - evaluation: 3 episodes at step 0 and at the end (points: 1); on BoxLift-v0 an episode is
#   up to 400 steps, and evaluation was most of a cell's cost.
# Cost, measured (CPU s a cell, per row in results/demo_learners/leaderboard.md): bc 3-7, on
# BoxLift-v0 33 (evaluation); sac 7 (WalkJoint) to 29 (BoxLift); sac-demo 10 to 49 (the replay
# of the demonstrations and, once a worker, making them); ppo on SitUp-v0 21. All 150 cells:
# 2,207 CPU s (the store, resumed twice on the same config). Those cells ran on sac.yml's
# untuned entries; SAC is now tuned per id (issue 21, sac.yml "tuned"), and a cell's key holds
# its yml entry, so a rerun (--resume-committed) makes the sac and sac-demo cells of the tuned
# ids anew and keeps the rest.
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
    steps: {lfd_gym/SitUpJoint-v0: 300, lfd_gym/WalkJoint-v0: 300,
            lfd_gym/AppleReach-v0: 300, lfd_gym/BoxLift-v0: 300}
    kwargs: {learning_starts: 100, batch_size: 64}
  - name: sac-demo
    steps: {lfd_gym/SitUpJoint-v0: 300, lfd_gym/WalkJoint-v0: 300,
            lfd_gym/AppleReach-v0: 300, lfd_gym/BoxLift-v0: 300}
    kwargs: {learning_starts: 100, batch_size: 64}
  - name: bc                 # gradient steps; the keyframe ids too (Discrete: cross-entropy)
    steps: 300
seeds: 10
evaluation: {episodes: 3, points: 1}
reference: {n_demos: 10, demo_seed: 0}
